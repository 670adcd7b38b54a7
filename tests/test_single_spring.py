"""Single-spring tire equivalent to the multi-spring one: the same static deflection at the
static load, the case option, and the equilibrium of a model built with it."""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from helpers import example_case, set_leaf, tire

import jaxtaxi as jt
from jaxtaxi.config import ConfigError
from jaxtaxi.physics.single_spring import single_spring_equivalent, with_single_spring_tires
from jaxtaxi.physics.statics import static_wheel_loads
from jaxtaxi.physics.tire import spring_deflections, spring_stiffness_force
from jaxtaxi.solver.equilibrium import equilibrium


def _level(x):
    return 0.0 * x


def _static_deflection(t, load):
    """Deflection [m] of ``t`` at rest on level ground under ``load`` [N], by bisection on the
    model's own spring forces (independent of the closed form under test)."""
    lo, hi = 0.0, float(t.radius)  # axle height above ground: force(lo) > load > force(hi) = 0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        force = float(spring_stiffness_force(t, spring_deflections(t, 0.0, mid, 0.0, _level, level=True)))
        lo, hi = (mid, hi) if force > load else (lo, mid)
    return float(t.radius) - 0.5 * (lo + hi)


@pytest.mark.parametrize(
    "params, load",
    [
        (dict(), 39015.27),  # example main tire at its static load (32 mm)
        (dict(), 500.0),  # only the centre spring touches
        (dict(radius=0.515, spring_stiffness=40121.28), 70869.4),  # paper-like jet main tire (81.5 mm)
        (dict(radius=0.300, rolling_radius=0.29, spring_stiffness=23109.4), 13255.2),  # its nose tire
        (dict(n_springs=21, spring_spacing=math.radians(3.0), spring_stiffness=2.0e5), 9.0e4),
        (dict(n_springs=5, spring_spacing=math.radians(1.0), spring_stiffness=2.0e5), 2.0e5),  # all springs touch
    ],
)
def test_equivalent_has_the_multi_spring_static_deflection(params, load):
    fan = tire(spring_damping=40.0, **params)
    single = single_spring_equivalent(fan, load)
    expected = _static_deflection(fan, load)
    got = _static_deflection(single, load)
    print(f"{fan.n_springs} springs at {load:g} N: fan {expected * 1e3:.6f} mm, single spring {got * 1e3:.6f} mm, "
          f"k1 = {float(single.spring_stiffness):.6g} N/m")
    assert single.n_springs == 1
    assert abs(got - expected) < 1e-9
    assert float(single.spring_stiffness) * expected == pytest.approx(load, rel=1e-9)
    # the fan's vertical damping at that deflection: each engaged ray adds c (vertical share c*cos/cos)
    rays = spring_deflections(fan, 0.0, float(fan.radius) - expected, 0.0, _level, level=True)
    engagement = np.clip(np.asarray(rays) / float(fan.damping_transition), 0.0, 1.0)
    assert float(single.spring_damping) == pytest.approx(40.0 * engagement.sum(), rel=1e-12)
    for field in ("radius", "rolling_radius", "flat_spot_depth", "flat_spot_phase", "unbalance"):
        assert float(getattr(single, field)) == float(getattr(fan, field))


def test_equivalent_is_differentiable():
    """d k1 / d(k, load) against central differences (the closed form is piecewise smooth)."""
    def k1(k, load):
        return single_spring_equivalent(tire(spring_stiffness=k), load).spring_stiffness

    grad = jax.grad(k1, argnums=(0, 1))(8.9e4, 39015.27)
    for i, (args_plus, args_minus, h) in enumerate((((8.9e4 + 1.0, 39015.27), (8.9e4 - 1.0, 39015.27), 1.0),
                                                     ((8.9e4, 39015.27 + 1.0), (8.9e4, 39015.27 - 1.0), 1.0))):
        fd = (float(k1(*args_plus)) - float(k1(*args_minus))) / (2 * h)
        assert float(grad[i]) == pytest.approx(fd, rel=1e-6)


def test_equivalent_refuses_a_non_positive_load():
    with pytest.raises(jt.ParameterError, match=r"static_load = 0.0 is invalid"):
        single_spring_equivalent(tire(), 0.0)


def _single_spring_case(tmp_path, gears=("nose", "main_left", "main_right")):
    text = jt.config.example_case_path("gbj18.toml").read_text()
    for gear in gears:
        text = text.replace(f"[gears.{gear}.tire]", f"[gears.{gear}.tire]\nmodel = \"single-spring\"", 1)
    path = tmp_path / "single.toml"
    path.write_text(text.replace('file = "gbj18_modes.toml"', f'file = "{jt.config.example_case_path("gbj18_modes.toml")}"'))
    return path


def test_case_option_builds_the_equivalent_and_the_same_equilibrium(tmp_path):
    """``model = "single-spring"``: every tire becomes its equivalent at the static load of
    `static_wheel_loads`; at rest on level ground (round tires) each axle of the model built with it
    stands where the 51-spring tire would carry that load (R minus the fan's static deflection, by
    bisection on the fan), so the equilibrium loads are the static loads and the deflections agree."""
    fan_model = example_case().model
    single_model = jt.load_case(_single_spring_case(tmp_path)).model
    assert single_model.gears.tires.n_springs == 1
    expected = with_single_spring_tires(fan_model)
    np.testing.assert_array_equal(single_model.gears.tires.spring_stiffness, expected.gears.tires.spring_stiffness)
    round_single, round_fan = (set_leaf(m, lambda m: m.gears.tires.flat_spot_depth, 0.0) for m in (single_model, fan_model))
    state, residual = equilibrium(round_single, jt.Runway.flat(length=100.0, start=-50.0), 0.0)
    assert float(residual) < 1e-8
    loads = np.asarray(static_wheel_loads(fan_model))
    for g in range(3):
        fan = jax.tree.map(lambda leaf, g=g: leaf[g, 0], round_fan.gears.tires)
        fan_height = float(fan.radius) - _static_deflection(fan, float(loads[g, 0]))
        difference = abs(float(state.axle_z[g]) - fan_height)
        print(f"{fan_model.gear_names[g]}: axle at rest {float(state.axle_z[g]):.9f} m, 51-spring tire at the static "
              f"load {fan_height:.9f} m ({difference:.1e} m)")
        assert difference < 1e-9


def test_case_option_errors_name_the_field(tmp_path):
    with pytest.raises(ConfigError, match=r"gears.main_left.tire.model = 'single-spring' is invalid: expected "
                                          r"'multi-spring' as on gears.nose: every gear uses the same tire model"):
        jt.load_case(_single_spring_case(tmp_path, gears=("main_left", "main_right")))
    path = tmp_path / "bad.toml"
    path.write_text(_single_spring_case(tmp_path).read_text().replace('model = "single-spring"', 'model = "fiala"', 1))
    with pytest.raises(ConfigError, match=r"gears.nose.tire.model = 'fiala' is invalid: expected one of "
                                          r"\['multi-spring', 'single-spring'\]"):
        jt.load_case(path)


def test_static_wheel_loads_hold_the_aircraft():
    model = example_case().model
    loads = np.asarray(static_wheel_loads(model))
    weight = (float(model.airframe.mass) + float(jnp.sum(model.gears.axle_mass))) * float(model.gravity)
    assert loads.sum() == pytest.approx(weight, rel=1e-12)
    assert loads.shape == (3, 2)
