"""Gas-oil strut: paper eqs. 4-8 against hand formulas, inverse round trip, gradients vs FD."""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from helpers import strut

from jaxtaxi import ParameterError
from jaxtaxi.physics.strut import (
    breakout_factor,
    friction_level,
    friction_state_rate,
    gas_stroke,
    hydraulic_force,
    pneumatic_force,
    pneumatic_force_at_stroke,
    stop_force,
    stored_energy,
    stroke_at_pneumatic_force,
    strut_force,
)


def test_eq4_polytropic_law_by_hand():
    s = strut()
    for s_gas in (-0.01, 0.0, 0.1, 0.2456, 0.29):
        by_hand = 2.75e6 * 7.1e-3 * (2.32e-3 / (2.32e-3 - 7.1e-3 * s_gas)) ** 1.1
        assert float(pneumatic_force(s, s_gas)) == pytest.approx(by_hand, rel=1e-14)
    # eq. 5 inverts eq. 4
    f = pneumatic_force(s, 0.2)
    assert float(gas_stroke(s, f)) == pytest.approx(0.2, rel=1e-13)


def test_eq7_inverse_round_trip():
    s = strut()
    # from past the top stop to 2.5 cm into the bottoming stop (1.8 mm short of the gas limit)
    strokes = jnp.linspace(-0.005, 0.325, 67)
    forces = jax.vmap(lambda x: pneumatic_force_at_stroke(s, x))(strokes)
    back = jax.vmap(lambda f: stroke_at_pneumatic_force(s, f))(forces)
    assert float(jnp.max(jnp.abs(back - strokes))) <= 1e-10
    # and the oil part is the paper's eq. 6: F*V_oil/(beta*Aa^2)
    f = forces[45]
    oil = float(stroke_at_pneumatic_force(s, f) - gas_stroke(s, f))
    assert oil == pytest.approx(float(f) * 3.0e-3 / (1.5e9 * 7.1e-3**2), rel=1e-12)


def test_isothermal_static_stroke_matches_closed_form():
    # n = 1 and no oil compliance: Boyle's law gives s = V0/Aa*(1 - p0*Aa/F).
    s = strut(polytropic_exponent=1.0, oil_bulk_modulus=1e30)
    f = 78_000.0
    expected = 2.32e-3 / 7.1e-3 * (1 - 2.75e6 * 7.1e-3 / f)
    assert float(stroke_at_pneumatic_force(s, f)) == pytest.approx(expected, rel=1e-12)


def test_hydraulic_force_is_odd_with_equal_orifices_and_scaled_otherwise():
    v = jnp.linspace(-2.0, 2.0, 41)
    equal = strut(orifice_area_extension=1.19e-4)
    f = hydraulic_force(equal, v)
    np.testing.assert_allclose(f, -f[::-1], rtol=0, atol=1e-9)
    k = 850.0 * 7.1e-3**3 / (2 * (0.8 * 1.19e-4) ** 2)
    assert float(hydraulic_force(equal, 0.3)) == pytest.approx(k * 0.09, rel=1e-13)
    two = strut()
    ratio = float(-hydraulic_force(two, -0.3) / hydraulic_force(two, 0.3))
    assert ratio == pytest.approx((1.19e-4 / 4.8e-5) ** 2, rel=1e-12)


def test_stops_are_silent_inside_the_stroke_and_push_back_outside():
    s = strut()
    inside = jnp.linspace(0.0, 0.30, 31)
    assert float(jnp.max(jnp.abs(stop_force(s, inside, 0.0)))) == 0.0
    assert float(stop_force(s, 0.302, 0.0)) > 0  # bottoming resists further compression
    assert float(stop_force(s, -0.002, 0.0)) < 0  # top-out resists further extension
    # stored energy is the potential of the elastic force (gas + oil + stops)
    for x in (-0.003, 0.1, 0.25, 0.3004, 0.303):
        dE = jax.grad(lambda y: stored_energy(s, y))(x)
        f = pneumatic_force_at_stroke(s, x) + stop_force(s, x, 0.0)
        assert float(dE) == pytest.approx(float(f), rel=1e-9)


@pytest.mark.parametrize(
    "field", ["extended_pressure", "extended_volume", "polytropic_exponent", "discharge_coefficient", "orifice_area_compression"]
)
def test_gradients_match_central_differences(field):
    base = strut()

    def force(value):
        s = strut(**{field: value})
        total, _, _ = strut_force(s, 0.21, 0.35, 0.0, 0.0)
        return total

    x0 = float(getattr(base, field))
    grad = float(jax.grad(force)(x0))
    h = 1e-5 * x0
    fd = (float(force(x0 + h)) - float(force(x0 - h))) / (2 * h)
    assert grad == pytest.approx(fd, rel=1e-6)


@pytest.mark.parametrize(
    "field, value",
    [
        ("extended_pressure", 0.0),
        ("extended_pressure", -1e6),
        ("extended_volume", 0.0),
        ("pneumatic_area", -1e-3),
        ("hydraulic_area", 0.0),
        ("orifice_area_extension", 0.0),
        ("oil_volume", -1.0),
        ("polytropic_exponent", 0.9),
        ("polytropic_exponent", 1.5),
        ("discharge_coefficient", 1.2),
        ("stroke", 0.4),  # V0/Aa = 0.327 m: the gas volume would vanish
        ("orifice_area_compression", 1.0),  # larger than the hydraulic area
        ("stroke", math.nan),
    ],
)
def test_bad_strut_input_names_field_value_and_range(field, value):
    with pytest.raises(ParameterError) as err:
        strut(**{field: value})
    assert err.value.field == field
    assert "is invalid: expected" in str(err.value)


def test_friction_is_off_by_default_and_is_the_running_level_times_the_seal_deflection():
    off = strut()
    f_no, _, _ = strut_force(off, 0.2, 0.1, 3e3, 0.8)
    f_ref = pneumatic_force_at_stroke(off, 0.2) + hydraulic_force(off, 0.1)
    assert float(f_no) == pytest.approx(float(f_ref), rel=1e-14)  # the paper's model by default
    on = strut(seal_friction=0.03, bearing_friction=0.05, seal_preload=400.0, bearing_spacing=0.2, axle_arm=0.6)
    gas = float(pneumatic_force_at_stroke(on, 0.2))
    side = 3e3
    # bearings at b = b0 + s = 0.4 m, axle arm l = l0 - s = 0.4 m: N_u + N_l = F (2 l + b) / b
    running = 0.03 * gas + 0.05 * side * (2 * 0.4 + 0.4) / 0.4 + 400.0
    assert float(friction_level(on, 0.2, gas, -side)) == pytest.approx(running, rel=1e-14)
    for w in (0.7, -1.3, 0.0):
        total, _, f_hyd = strut_force(on, 0.2, 0.1, side, w)
        assert float(total - gas - f_hyd) == pytest.approx(w * running, rel=1e-12, abs=1e-9)


def test_seal_deflection_law_sticks_near_rest_slides_at_the_breakout_curve_and_stays_bounded():
    """dw/dt = (v - |v| w / beta(v)) / (delta_p + tau |v|): at rest w' = v / delta_p (the seals'
    elastic deflection), sliding w settles on beta(v) sign(v) (r near rest, 1 far above v_s),
    and its relaxation rate never exceeds 1 / tau, so the law is not stiff at any speed."""
    s = strut(seal_friction=0.02, breakout_ratio=2.5, breakout_velocity=0.01, presliding_displacement=1e-4,
              friction_lag=2.5e-4)
    assert float(breakout_factor(s, 0.0)) == 2.5
    assert float(breakout_factor(s, 0.2)) == pytest.approx(1.0, rel=1e-15)  # exp(-400)
    assert float(breakout_factor(s, 0.004)) == pytest.approx(1 + 1.5 * np.exp(-0.16), rel=1e-14)
    for v in (1e-7, -3e-6):  # stuck: w' = v / delta_p at w = 0
        assert float(friction_state_rate(s, v, 0.0)) == pytest.approx(v / 1e-4, rel=1e-3)
    for v in (-0.3, -0.004, 0.0007, 0.02, 2.0):  # the sliding curve is the fixed point
        w_star = float(np.sign(v) * breakout_factor(s, v))
        assert abs(float(friction_state_rate(s, v, w_star))) < 1e-9
        assert float(friction_state_rate(s, v, w_star + 0.1)) < 0 < float(friction_state_rate(s, v, w_star - 0.1))
    relax = jax.vmap(jax.grad(lambda v, w: friction_state_rate(s, v, w), argnums=1), in_axes=(0, None))
    rates = -np.asarray(relax(jnp.geomspace(1e-5, 1e3, 200), 0.3))
    assert np.all(rates > 0) and rates.max() < 1 / 2.5e-4
    assert rates.max() > 0.99 / 2.5e-4  # the bound is reached at high speed, with beta -> 1


def _friction_cycle(s, amplitude, frequency, w0=0.0, cycles=3, points=4000):
    """Stroke s(t) = A sin(omega t) imposed on the seal-deflection law (scipy, tight tolerance):
    the friction force F_c w over the last cycle, and the stroke."""
    from scipy.integrate import solve_ivp

    omega = 2 * np.pi * frequency
    running = float(s.seal_preload)  # no pressure or side load: F_c = F_0

    def rhs(t, w):
        return [float(friction_state_rate(s, amplitude * omega * np.cos(omega * t), w[0]))]

    period = 1 / frequency
    t = np.linspace((cycles - 1) * period, cycles * period, points)
    sol = solve_ivp(rhs, (0.0, cycles * period), [w0], t_eval=t, rtol=1e-10, atol=1e-12, method="LSODA",
                    max_step=period / 400)  # no step over a velocity reversal
    return running * sol.y[0], amplitude * np.sin(omega * t)


def test_friction_dissipates_coulombs_four_f_a_per_cycle_and_is_elastic_in_presliding():
    """Imposed stroke cycles of amplitude A: sliding (A >> delta_p, no breakout) the loop encloses
    the Coulomb energy 4 F_c A less the presliding corners (of order delta_p / A); within the
    presliding displacement (A << delta_p) the seals act as the spring F_c / delta_p with Dahl's
    small-amplitude loop, (4/3) F_c A^3 / delta_p^2 per cycle (w = x/delta_p - sign(v) x^2 / (2 delta_p^2) + ...)."""
    s = strut(seal_preload=1000.0, breakout_ratio=1.0, presliding_displacement=1e-4, friction_lag=2.5e-4)
    force, stroke = _friction_cycle(s, 5e-3, 2.0)
    loop = float(np.trapezoid(force, stroke))  # counter-clockwise positive: work done on the friction
    assert loop == pytest.approx(4 * 1000.0 * 5e-3, rel=0.05)
    assert loop < 4 * 1000.0 * 5e-3
    force, stroke = _friction_cycle(s, 2e-6, 2.0)
    assert np.polyfit(stroke, force, 1)[0] == pytest.approx(1000.0 / 1e-4, rel=0.03)
    assert float(np.trapezoid(force, stroke)) == pytest.approx(4 / 3 * 1000.0 * (2e-6) ** 3 / 1e-4**2, rel=0.03)


def test_bleed_adds_linear_damping_to_the_orifice():
    s, bled = strut(), strut(bleed_damping=4e3)
    for rate in (-0.05, 0.001, 0.3):
        assert float(hydraulic_force(bled, rate) - hydraulic_force(s, rate)) == pytest.approx(4e3 * rate, rel=1e-12)
    # at small rates the quadratic orifice does almost nothing, the bleed dominates
    assert abs(float(hydraulic_force(s, 1e-3))) < 0.05 * abs(float(hydraulic_force(bled, 1e-3)))
