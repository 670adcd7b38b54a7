"""Set-up physics (`jaxtaxi.solver.setup_checks`), the run budget (`jaxtaxi.solver.run_budget`) and the
failure diagnosis (`jaxtaxi.solver.failures`), against hand calculations."""

from __future__ import annotations

import math
import warnings

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest
from helpers import G, example_model, rigid_single_spring_case, set_leaf

import jaxtaxi as jt
from jaxtaxi.errors import JaxtaxiWarning, ParameterError, SimulationError
from jaxtaxi.physics.statics import static_tire_deflection, static_wheel_loads
from jaxtaxi.solver.run_budget import RunLimits, adequate_step, check_budget, estimate_run
from jaxtaxi.solver.setup_checks import check_equilibrium, check_gear_loads


def test_springs_per_step_and_flat_spot_passage_are_the_hand_formulas():
    model = example_model()
    est = estimate_run(model, jt.Maneuver.constant(18.0, 2.0), 1024.0, jt.SolverOptions())
    dt = 1 / 2048
    nose = model.gears.tires
    r_roll, h, r = float(nose.rolling_radius[0, 0]), float(nose.flat_spot_depth[0, 0]), float(nose.radius[0, 0])
    assert est.step == dt and est.n_steps == 2 * 2048 and est.n_samples == 2049
    assert est.springs_gear == "nose" and est.springs_per_step == pytest.approx(18 * dt / (r_roll * math.radians(2)), rel=1e-12)
    assert est.flat_spot_gear == "nose"
    assert est.flat_spot_steps == pytest.approx(2 * math.acos(1 - h / r) * r_roll / 18 / dt, rel=1e-12)
    fastest = float(np.max(model.airframe.elastic_frequency))
    assert est.omega_dt == pytest.approx(2 * math.pi * fastest * dt)
    assert est.memory_bytes == 2049 * 4 * 8 * 3


def test_the_adequate_step_meets_the_limits_it_was_chosen_for():
    model = example_model()
    man = jt.Maneuver.constant(2000.0, 0.1)
    step = adequate_step(model, man)
    est = estimate_run(model, man, 1024.0, jt.SolverOptions(max_step=step))
    check_budget(est)  # passes: no error
    limits = RunLimits()
    assert est.springs_per_step <= limits.max_springs_per_step and est.flat_spot_steps >= limits.min_flat_spot_steps
    tightest = max(est.springs_per_step / limits.max_springs_per_step, limits.min_flat_spot_steps / est.flat_spot_steps)
    assert tightest == pytest.approx(1.0, rel=0.06)  # rounded to whole steps per sample
    with pytest.raises(ParameterError, match=r"speed = 2000.0 is invalid: expected <= 42.\d m/s"):
        check_budget(estimate_run(model, man, 1024.0, jt.SolverOptions()), adequate=step)


def test_the_wall_time_limit_is_a_setting():
    model = example_model()
    est = estimate_run(model, jt.Maneuver.constant(18.0, 3600.0), 1024.0, jt.SolverOptions())
    assert 600 < est.wall_s < 36000  # an hour of taxi: the order of the measured 0.6 s/s
    check_budget(est, RunLimits(max_wall_s=None))
    with pytest.raises(ParameterError, match=r"duration = 3600.0 is invalid: .* wall on a 2-core CPU .*the limit is 1 s"):
        check_budget(est, RunLimits(max_wall_s=1.0))


def test_static_loads_balance_the_weight_and_warn_about_the_papers_flat_spots():
    model = example_model()
    with pytest.warns(JaxtaxiWarning, match="flat spot is deeper than the static tire deflection") as record:
        loads = check_gear_loads(model)
    assert len(record) == 3
    assert loads.sum() == pytest.approx(float(model.airframe.mass) * G, rel=1e-12)
    deflection = np.asarray(jax.vmap(jax.vmap(static_tire_deflection))(model.gears.tires, static_wheel_loads(model)))
    np.testing.assert_allclose(deflection[:, 0], [9.57e-3, 32.3e-3, 32.3e-3], rtol=2e-3)  # docs/cases.md's 9.5 / 32 mm


def test_a_strut_preloaded_above_its_load_is_warned_and_one_too_weak_refused():
    model = set_leaf(example_model(), lambda m: m.gears.tires.flat_spot_depth, 0.0)
    strong = set_leaf(model, lambda m: m.gears.strut.extended_pressure, 2e7)
    with pytest.warns(JaxtaxiWarning, match="gears.nose: the strut preload 50 kN .* exceeds its static load 15.16 kN"):
        check_gear_loads(strong)
    weak = set_leaf(model, lambda m: m.gears.strut.extended_pressure, 1e5)
    with pytest.raises(ParameterError, match=r"gears.nose.strut.extended_pressure = 100000.0 is invalid: expected >= about"):
        check_gear_loads(weak)


def test_the_equilibrium_check_is_relative_to_the_forces(tmp_path):
    model = jt.load_case(rigid_single_spring_case(tmp_path)).model
    runway = jt.Runway.flat(100.0, -50.0)
    state, residual = jt.equilibrium(model, runway, 0.0)
    check_equilibrium(model, runway, state)  # converged: relative residual at rounding level
    assert float(residual) < 1e-9 * G
    shifted = eqx.tree_at(lambda s: s.axle_z, state, state.axle_z + jnp.array([1e-7, 0.0, 0.0]))
    with pytest.raises(SimulationError, match=r"residual acceleration of axle_z_rate\[nose\] is .*of the forces in its equation"):
        check_equilibrium(model, runway, shifted)


@pytest.mark.slow
def test_a_failed_integration_names_its_first_non_finite_step_and_the_fastest_mode(tmp_path):
    modes = ("[[mode]]\nname = 'stiff panel'\nfrequency = 3000.0\ndamping = 0.0\n"
             "shape = { pilot = [0, 0, 0.01], nose_gear = [0, 0, 0.01] }\n")
    model = jt.load_case(rigid_single_spring_case(tmp_path, modes)).model
    man = jt.Maneuver.constant(10.0, 0.25)
    runway = jt.Runway.flat_for(model, man)
    with pytest.raises(ParameterError, match="airframe mode 'stiff panel' frequency"):
        jt.simulate(model, runway, man, output_rate=256.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", JaxtaxiWarning)
        with pytest.raises(SimulationError) as err:
            jt.simulate(model, runway, man, output_rate=256.0, limits=None)  # past the stability check: it blows up
    text = str(err.value)
    start, end = (float(x) for x in text.split("between t = ")[1].split(" s;")[0].split(" s and t = "))
    assert 0 < start < end <= 0.25 and end - start == pytest.approx(jt.SolverOptions().max_step, rel=1e-4)  # one fixed step
    assert "stiff panel" in text.split("running away at the last finite step: ")[1].split(";")[0]
    omega_dt = 2 * math.pi * 3000.0 * jt.SolverOptions().max_step
    assert f"'stiff panel' at 3000 Hz, has omega*dt = {omega_dt:.3g}" in text
