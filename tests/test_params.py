"""Parameter paths: selection by name, band and wheel; get/put/scale; ties and bounded transforms."""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from helpers import example_model

import jaxtaxi as jt
from jaxtaxi.params import Parameter, ParameterSet, get, put, scale, select, valid_paths


def test_gear_group_selector_sets_both_mains_and_nothing_else():
    model = example_model()
    s = select(model, "gears.strut.extended_pressure[main]")
    assert s.labels == ("main_left", "main_right")
    changed = put(model, s, 3.1e6)
    p = np.asarray(changed.gears.strut.extended_pressure)
    np.testing.assert_array_equal(p[1:], [3.1e6, 3.1e6])
    assert p[0] == float(model.gears.strut.extended_pressure[0])
    # every other leaf is untouched
    same = jax.tree.map(lambda a, b: bool(np.array_equal(a, b)), changed.airframe, model.airframe)
    assert all(jax.tree.leaves(same))


def test_band_selector_picks_the_modes_in_the_band():
    model = example_model()
    freq = np.asarray(model.airframe.elastic_frequency)
    s = select(model, "airframe.elastic_damping[4:5.5Hz]")
    expected = np.flatnonzero((freq >= 4.0) & (freq < 5.5))
    assert expected.size >= 1
    np.testing.assert_array_equal(s.index[0], expected)
    above = select(model, "airframe.elastic_damping[12:Hz]")
    np.testing.assert_array_equal(above.index[0], np.flatnonzero(freq >= 12.0))
    by_name = select(model, f"airframe.elastic_damping[{model.airframe.mode_names[3 + 2]}]")
    np.testing.assert_array_equal(by_name.index[0], [2])


def test_tire_wheel_selector_and_scale():
    model = example_model()
    s = select(model, "gears.tires.flat_spot_depth[main, 2]")
    assert s.labels == ("main_left, 2", "main_right, 2")
    doubled = scale(model, s, 2.0)
    d0, d1 = np.asarray(model.gears.tires.flat_spot_depth), np.asarray(doubled.gears.tires.flat_spot_depth)
    np.testing.assert_allclose(d1[1:, 1], 2 * d0[1:, 1])
    np.testing.assert_array_equal(d1[:, 0], d0[:, 0])
    np.testing.assert_array_equal(d1[0], d0[0])


def test_station_axis_selector_and_scalars():
    model = example_model()
    z = select(model, "airframe.station_xyz[pilot, z]")
    assert float(get(model, z)[0]) == float(model.airframe.station_xyz[model.pilot_index, 2])
    g = select(model, "gravity")
    assert float(get(put(model, g, 9.0), g)[0]) == 9.0


@pytest.mark.parametrize("path, names", [
    ("gears.strut.no_such_field", "gears.strut.extended_pressure"),
    ("airframe.damping", "airframe.elastic_damping"),
    ("gears.strut.stroke[tail]", "nose"),
    ("gears.tires.radius[main, 3]", "1..2"),
    ("airframe.elastic_damping[200:300Hz]", "modes at"),
    ("airframe.mass[1]", "none (a scalar)"),
])
def test_bad_paths_list_the_valid_choices(path, names):
    with pytest.raises(jt.ParameterError) as err:
        select(example_model(), path)
    assert names in str(err.value)


def test_valid_paths_cover_every_float_leaf_with_axes():
    paths = valid_paths(example_model())
    assert paths["gears.strut.stroke"] == "[gear] (3,)"
    assert paths["gears.tires.flat_spot_depth"] == "[gear, wheel] (3, 2)"
    assert "gears.tires.n_springs" not in paths and "gears.tires.spring_spacing" not in paths  # static


def test_transforms_round_trip_and_respect_bounds():
    p = Parameter("airframe.elastic_damping", "logit", 0.001, 0.9)
    theta = p.to_theta(0.015)
    assert float(p.to_value(theta)) == pytest.approx(0.015, rel=1e-14)
    assert 0.001 < float(p.to_value(50.0)) <= 0.9 and 0.001 <= float(p.to_value(-50.0)) < 0.9
    q = Parameter("gears.strut.extended_pressure[main]", "log", 0.0)
    assert float(q.to_value(q.to_theta(2.75e6))) == pytest.approx(2.75e6, rel=1e-14)


def test_parameter_set_ties_and_is_differentiable():
    model = example_model()
    ps = ParameterSet.build(model, [
        Parameter("airframe.elastic_damping[4:5.5Hz]", "logit", 0.001, 0.9, initial=0.015),
        Parameter("gears.strut.extended_pressure[main]", "log"),
    ])
    theta = ps.initial_theta(model)
    np.testing.assert_allclose(ps.values(theta), [0.015, float(model.gears.strut.extended_pressure[1])], rtol=1e-14)
    applied = ps.apply(model, theta)
    band = ps.selections[0]
    np.testing.assert_allclose(get(applied, band), 0.015, rtol=1e-14)
    # d(pressure)/d(theta) = pressure for a log parameter, through jit and grad
    grad = jax.jit(jax.grad(lambda th: ps.apply(model, th).gears.strut.extended_pressure[2]))(theta)
    assert float(grad[1]) == pytest.approx(float(model.gears.strut.extended_pressure[2]), rel=1e-12)
    assert float(grad[0]) == 0.0
    # vmap over values, as a sweep does
    values = jnp.array([2.0e6, 2.5e6, 3.0e6])
    s = ps.selections[1]
    out = jax.vmap(lambda v: get(put(model, s, v), s))(values)
    np.testing.assert_array_equal(out, jnp.stack([values, values], axis=1))


def test_overlapping_or_out_of_bounds_parameters_are_refused():
    model = example_model()
    with pytest.raises(jt.ParameterError, match="not already set"):
        ParameterSet.build(model, [Parameter("gears.strut.stroke[main]"), Parameter("gears.strut.stroke[main_left]")])
    with pytest.raises(jt.ParameterError, match="initial value"):
        ParameterSet.build(model, [Parameter("airframe.elastic_damping", "logit", 0.01, 0.3, initial=0.5)])
    with pytest.raises(jt.ParameterError, match="lower < upper"):
        Parameter("gravity", "none", 1.0, 1.0)
    assert math.isinf(Parameter("gravity").upper)


def test_an_unknown_path_suggests_the_close_ones_and_lists_the_rest():
    model = jt.load_case(jt.config.example_case_path()).model
    with pytest.raises(jt.ParameterError) as err:
        select(model, "gears.strut.orifice_area_compresion[main]")
    message = str(err.value)
    assert "a parameter path (did you mean gears.strut.orifice_area_compression or " in message
    assert "one of: airframe.mass" in message
    with pytest.raises(jt.ParameterError) as err:
        select(model, "nonsense")
    assert "did you mean" not in str(err.value) and "a parameter path: one of: airframe.mass" in str(err.value)
