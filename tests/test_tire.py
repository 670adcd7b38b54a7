"""Radial-spring tire: single-spring limit, monotonicity, flat-spot dips and harmonics, lift-off."""

import math

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest
from helpers import tire

from jaxtaxi import ParameterError
from jaxtaxi.physics.tire import contact_force, free_radius, unbalance_force
from jaxtaxi.runway import Runway

FLAT = Runway.flat(length=200.0, start=-100.0)


@eqx.filter_jit
def vertical_force(t, z, angle=0.0, x=0.0):
    return contact_force(t, (x, z), (0.0, 0.0), angle, 0.0, FLAT.elevation_at)[1]


def test_single_spring_equals_a_linear_spring():
    t = tire(n_springs=1, spring_stiffness=1.2e6)
    for z in (0.515, 0.50, 0.48, 0.45, 0.6):
        assert float(vertical_force(t, z)) == pytest.approx(1.2e6 * max(0.0, 0.515 - z), abs=1e-6)
    # with a flat spot the single spring sees the flat radius R - h when it is at the bottom
    flat = tire(n_springs=1, spring_stiffness=1.2e6, flat_spot_depth=0.01)
    assert float(vertical_force(flat, 0.48, angle=0.0)) == pytest.approx(1.2e6 * (0.505 - 0.48), rel=1e-12)


def test_multi_spring_force_is_monotone_in_deflection_on_flat_ground():
    t = tire()
    z = jnp.linspace(0.515, 0.40, 400)
    f = eqx.filter_jit(jax.vmap(vertical_force, in_axes=(None, 0)))(t, z)
    assert float(f[0]) == 0.0
    assert bool(jnp.all(jnp.diff(f) >= 0)) and float(f[-1]) > 1e5
    # a round tire on level ground gives no fore-aft force (symmetric fan)
    fx = contact_force(t, (0.0, 0.48), (0.0, 0.0), 0.3, 0.0, FLAT.elevation_at)[0]
    assert abs(float(fx)) < 1e-9


def test_sharp_flat_spot_is_a_chord_cut():
    t = tire(flat_spot_depth=0.04)
    half_angle = math.acos(1 - 0.04 / 0.515)
    assert float(free_radius(t, 0.0)) == pytest.approx(0.475, rel=1e-14)
    assert float(free_radius(t, half_angle + 1e-3)) == pytest.approx(0.515, rel=1e-14)
    psi = 0.5 * half_angle
    assert float(free_radius(t, psi)) == pytest.approx(0.475 / math.cos(psi), rel=1e-13)
    # the sharp profile's slope jumps at the edge
    slope = jax.grad(lambda p: free_radius(t, p))
    assert float(slope(half_angle - 1e-7) - slope(half_angle + 1e-7)) > 0.1


def _fillet_points(radius, depth, rho, n=2001):
    """Points (x, y) of the filleted outline built as a curve, independently of the polar form:
    the flat from the centre to the fillet's tangent point, the fillet arc, then the tread."""
    d = radius - depth
    xc = math.sqrt((radius - rho) ** 2 - (d - rho) ** 2)
    yc = -(d - rho)
    start = -math.pi / 2  # the fillet arc runs from straight below C (on the flat)
    end = math.atan2(yc, xc)  # to the direction of C from the wheel centre (on the tread)
    phi = np.linspace(start, end, n)
    arc = np.stack([xc + rho * np.cos(phi), yc + rho * np.sin(phi)], axis=1)
    return arc, (xc, -d), (radius * math.cos(end), radius * math.sin(end))


@pytest.mark.parametrize("radius, depth, rho", [(0.515, 0.04, 0.084), (0.300, 0.015, 0.06), (0.515, 0.001, 0.2), (0.515, 0.2, 0.3)])
def test_filleted_flat_spot_matches_the_tangent_circle_construction(radius, depth, rho):
    t = tire(radius=radius, rolling_radius=radius, flat_spot_depth=depth, flat_spot_fillet_radius=rho)
    arc, on_flat, on_tread = _fillet_points(radius, depth, rho)
    # every constructed arc point lies on the polar profile at its own angle (psi from the
    # downward vertical, positive towards +x)
    psi = np.arctan2(arc[:, 0], -arc[:, 1])
    r = np.hypot(arc[:, 0], arc[:, 1])
    np.testing.assert_allclose(np.asarray(free_radius(t, jnp.asarray(psi))), r, rtol=0, atol=2e-15)
    np.testing.assert_allclose(np.asarray(free_radius(t, -jnp.asarray(psi))), r, rtol=0, atol=2e-15)  # symmetric
    # the flat keeps the full depth at the centre, and the tread is untouched beyond the fillet
    assert float(free_radius(t, 0.0)) == pytest.approx(radius - depth, rel=1e-15)
    psi_2 = math.atan2(on_tread[0], -on_tread[1])
    for p in (psi_2 + 1e-9, psi_2 + 0.3, math.pi, 3.0):
        assert float(free_radius(t, p)) == pytest.approx(radius, rel=1e-15)
    psi_1 = math.atan2(on_flat[0], -on_flat[1])
    for p in np.linspace(0, psi_1, 7):
        assert float(free_radius(t, p)) == pytest.approx((radius - depth) / math.cos(p), rel=1e-14)
    # C1: the slope is continuous at both tangent points (and equals its finite difference)
    slope = jax.grad(lambda p: free_radius(t, p))
    for p in (psi_1, psi_2):
        assert float(slope(p + 1e-9)) == pytest.approx(float(slope(p - 1e-9)), abs=1e-6)
    for p in (0.3 * psi_1, 0.5 * (psi_1 + psi_2), psi_2 + 0.1):
        fd = (float(free_radius(t, p + 1e-6)) - float(free_radius(t, p - 1e-6))) / 2e-6
        assert float(slope(p)) == pytest.approx(fd, abs=1e-8)


def test_fillets_round_off_the_corners_and_vanish_with_the_depth():
    sharp, filleted = tire(flat_spot_depth=0.04), tire(flat_spot_depth=0.04, flat_spot_fillet_radius=0.084)
    psi = jnp.linspace(-math.pi, math.pi, 4001)
    r_sharp, r_fillet = np.asarray(free_radius(sharp, psi)), np.asarray(free_radius(filleted, psi))
    # a fillet at a convex corner cuts the corner off: never outside the sharp cut
    assert np.all(r_fillet <= r_sharp + 1e-15) and (r_sharp - r_fillet).max() > 1e-3
    round_tire = tire(flat_spot_depth=0.0, flat_spot_fillet_radius=0.084)  # valid default at zero depth
    np.testing.assert_array_equal(np.asarray(free_radius(round_tire, psi)), 0.515)


@pytest.mark.parametrize("depth, rho", [(0.04, 0.084), (0.01, 0.2), (0.04, 0.2)])
def test_filleted_profile_has_weaker_high_harmonics_decaying_one_order_faster(depth, rho):
    """The sharp cut has slope jumps, so its radius harmonics fall as n^-2; the C1 filleted
    profile's fall one order faster. The fillet removes a little more material than the sharp
    chord, so the lowest harmonics rise slightly (< 5 % here); above the order set by the
    fillet's angular width the harmonics are lower (compared by octave: the sharp spectrum has
    nulls)."""
    psi = jnp.linspace(-math.pi, math.pi, 2**16, endpoint=False)
    sharp = np.abs(np.fft.rfft(np.asarray(free_radius(tire(flat_spot_depth=depth), psi))))[1:200]
    fillet = np.abs(np.fft.rfft(np.asarray(free_radius(tire(flat_spot_depth=depth, flat_spot_fillet_radius=rho), psi))))[1:200]
    assert np.all(fillet[:3] / sharp[:3] < 1.05)
    octaves = [slice(2**k - 1, 2 ** (k + 1) - 1) for k in range(3, 8)]  # harmonics 8-15, ..., 128-255
    band = lambda a: np.array([np.sum(a[o] ** 2) for o in octaves])  # noqa: E731 (the sharp spectrum has nulls)
    assert np.all(band(fillet) < band(sharp))
    slope = lambda a: np.log(band(a)[4] / band(a)[2]) / (2 * np.log(4.0))  # amplitude ~ n^slope, n ~ 45 -> 180  # noqa: E731
    print(f"{depth * 1e3:g} mm, fillet {rho} m: harmonic decay n^{slope(sharp):.2f} sharp, n^{slope(fillet):.2f} filleted")
    assert slope(fillet) < slope(sharp) - 0.8


def _force_over_revolutions(t, revolutions=3, per_rev=720, z=0.483):
    angles = jnp.arange(revolutions * per_rev, dtype=float) * 2 * math.pi / per_rev
    return np.asarray(_forces_at_angles(t, z, angles))


@eqx.filter_jit
def _forces_at_angles(t, z, angles):
    return jax.vmap(lambda a: contact_force(t, (0.0, z), (0.0, 0.0), a, 0.0, FLAT.elevation_at)[1])(angles)


def test_flat_spot_gives_one_dip_per_revolution():
    f = _force_over_revolutions(tire(flat_spot_depth=0.01, flat_spot_fillet_radius=0.1), revolutions=4)
    nominal = np.median(f)
    low = f < nominal - 0.5 * (nominal - f.min())
    starts = np.flatnonzero(low & ~np.roll(low, 1))  # dips, counted around the circle
    assert len(starts) == 4
    np.testing.assert_allclose(np.diff(starts), 720, atol=1)  # one per revolution
    assert f.min() < 0.9 * nominal


def _harmonics(f):
    """Amplitudes of the harmonics 1, 2, ... of the rotation frequency in one revolution of force."""
    return np.abs(np.fft.rfft(f - f.mean()))[1:]


def test_fillets_lower_the_high_harmonic_force_on_a_blocked_axle():
    """Quasi-static rolling at a fixed axle height (32 mm static deflection of a 0.515 m tire):
    the same 51-spring tire with the paper's 40 mm flat spot, sharp against filleted edges;
    and the paper's two tire models (simulation 1: one spring, sharp; simulation 2: 51
    springs, filleted) at 40 mm. (With a flat shallower than the deflection, 10 mm, the fillets
    are narrower than the 2 deg spring spacing and the force harmonics barely change.)"""
    for depth, rho in ((0.04, 0.084), (0.04, 0.2)):
        sharp = _harmonics(_force_over_revolutions(tire(flat_spot_depth=depth), 1, 4096))
        filleted = _harmonics(_force_over_revolutions(tire(flat_spot_depth=depth, flat_spot_fillet_radius=rho), 1, 4096))
        ratio = filleted[2:12] / sharp[2:12]  # harmonics 3 to 12
        energy = (filleted[2:] ** 2).sum() / (sharp[2:] ** 2).sum()
        print(f"{depth * 1e3:g} mm, fillet {rho} m: filleted/sharp harmonics 3-12 {np.round(ratio, 3)}, energy >= 3: {energy:.3f}")
        assert np.all(ratio[2:6] < 1.0) and energy < 1.001  # harmonics 5-8 lower
    sim1 = _harmonics(_force_over_revolutions(tire(flat_spot_depth=0.04, n_springs=1, spring_stiffness=1.2e6), 1, 4096))
    sim2 = _harmonics(_force_over_revolutions(tire(flat_spot_depth=0.04, flat_spot_fillet_radius=0.084), 1, 4096))
    paper = (sim2[2:] ** 2).sum() / (sim1[2:] ** 2).sum()
    print(f"harmonics >= 3 energy, paper sim2/sim1 40 mm {paper:.3f}")
    assert paper < 0.65


def test_lifted_tire_carries_nothing_and_has_finite_gradients():
    t = tire(flat_spot_depth=0.04, flat_spot_fillet_radius=0.084, spring_damping=60.0)
    force = contact_force(t, (0.0, 0.7), (1.0, -2.0), 0.0, 30.0, FLAT.elevation_at)
    assert float(force[0]) == 0.0 and float(force[1]) == 0.0
    grads = jax.grad(lambda z, k: vertical_force(t.__class__(**{**t.__dict__, "spring_stiffness": k}), z), argnums=(0, 1))(0.7, 8.9e4)
    assert all(np.isfinite(float(g)) and float(g) == 0.0 for g in grads)
    # contact with a flat spot at the bottom: gradient w.r.t. depth is finite
    g = jax.grad(lambda h: vertical_force(tire(flat_spot_depth=h, flat_spot_fillet_radius=0.05), 0.48))(0.01)
    assert np.isfinite(float(g))
    g0 = jax.grad(lambda r: vertical_force(tire(radius=r), 0.48))(0.515)
    assert np.isfinite(float(g0))


@pytest.mark.parametrize("field, value", [
    ("flat_spot_depth", 0.012), ("flat_spot_fillet_radius", 0.08), ("radius", 0.515), ("spring_stiffness", 8.9e4),
    ("spring_damping", 60.0), ("flat_spot_phase", 0.05), ("damping_transition", 0.02),
])
def test_tire_force_gradients_match_central_differences(field, value):
    """Rolling and sinking axle with the filleted flat spot's edge in the contact patch: the
    derivatives of both force components equal central differences (kinks aside: the check
    point has no spring exactly at touch-down or on a branch junction)."""
    base = dict(flat_spot_depth=0.012, flat_spot_fillet_radius=0.08, spring_damping=60.0, damping_transition=0.02)

    def forces(v):
        t = tire(**{**base, field: v})
        fx, fz, _ = contact_force(t, (0.0, 0.49), (18.0, -0.3), 0.21, 35.0, FLAT.elevation_at)
        return jnp.stack([fx, fz])

    grad = np.asarray(jax.jacfwd(forces)(jnp.asarray(value)))
    h = 1e-6 * max(abs(value), 1e-3)
    fd = (np.asarray(forces(value + h)) - np.asarray(forces(value - h))) / (2 * h)
    assert np.all(np.isfinite(grad)) and np.abs(grad).max() > 0
    np.testing.assert_allclose(grad, fd, rtol=2e-5, atol=1e-6 * np.abs(fd).max())


def test_unbalance_force_rotates_with_magnitude_m_e_omega_squared():
    t = tire(unbalance=0.012, unbalance_phase=0.3)
    omega = 40.0
    for angle in (0.0, 1.0, 2.5):
        fx, fz = unbalance_force(t, angle, omega, 0.0)
        assert math.hypot(float(fx), float(fz)) == pytest.approx(0.012 * omega**2, rel=1e-13)
    fx, fz = unbalance_force(t, 0.3, omega, 0.0)  # mass at the bottom: pulls the axle down
    assert float(fz) == pytest.approx(-0.012 * omega**2, rel=1e-13) and abs(float(fx)) < 1e-9


@pytest.mark.parametrize(
    "changes, field",
    [
        (dict(n_springs=50), "n_springs"),
        (dict(n_springs=0), "n_springs"),
        (dict(n_springs=101, spring_spacing=math.radians(2)), "spring_spacing"),
        (dict(flat_spot_depth=0.515), "flat_spot_depth"),
        (dict(flat_spot_depth=0.6), "flat_spot_depth"),
        (dict(radius=0.0), "radius"),
        (dict(radius=-0.5), "radius"),
        (dict(rolling_radius=0.6), "rolling_radius"),
        (dict(spring_stiffness=0.0), "spring_stiffness"),
        (dict(flat_spot_depth=0.04, flat_spot_fillet_radius=0.48), "flat_spot_fillet_radius"),
        (dict(flat_spot_fillet_radius=-0.01), "flat_spot_fillet_radius"),
        (dict(rolling_radius_law="from the moon"), "rolling_radius_law"),
    ],
)
def test_bad_tire_input_names_field_value_and_range(changes, field):
    with pytest.raises(ParameterError) as err:
        tire(**changes)
    assert err.value.field == field
    assert "is invalid: expected" in str(err.value)


def _fan_arguments(depth, fillet, z_axle, beta, d_rate_scale=1.0):
    """Arguments of `jaxtaxi.physics.tire.fan_forces` for a tire whose axle is ``z_axle`` above a level
    runway, rolling at 35 rad/s and sinking, with the flat spot at ``beta`` from the bottom."""
    t = tire(flat_spot_depth=depth, flat_spot_fillet_radius=fillet, spring_damping=600.0, damping_transition=0.02)
    cos_a, sin_a = (jnp.asarray(v) for v in t.spring_directions())
    d = z_axle / cos_a
    d_rate = d_rate_scale * (-0.3 + 0.05 * sin_a) / cos_a
    return (cos_a, sin_a, t.spring_stiffness, t.spring_damping, t.damping_transition, t.radius, t.flat_spot_depth,
            t.flat_spot_fillet_radius, jnp.asarray(beta), jnp.asarray(35.0), d, d_rate)


def _autodiff_fan(*args):
    """The fan's forces and deflections differentiated by JAX itself (no hand-written rule)."""
    from jaxtaxi.physics.tire import _fan_sum, _springs

    force, delta, *_ = _springs(*args)
    return (*_fan_sum(args[1], args[0], force), delta)


@pytest.mark.parametrize("depth, fillet, z_axle, beta, d_rate_scale", [
    (0.012, 0.08, 0.49, 0.21, 1.0),   # fillet and flat in the contact patch, damper engaging
    (0.04, 0.0, 0.46, 0.05, 1.0),     # sharp flat spot at the bottom, deep contact
    (0.012, 0.08, 0.505, 1.5, 1.0),   # flat spot away: round tread, light contact (damper ramp only)
    (0.012, 0.08, 0.49, -0.12, -10.0),  # fast extension: the damper pulls some springs off (clipped)
])
def test_fan_force_rule_equals_jax_derivative(depth, fillet, z_axle, beta, d_rate_scale):
    """The hand-written JVP of `fan_forces` (forward mode) and its transpose (reverse mode)
    equal JAX's own derivative of the per-spring expression, for random tangents of every
    input, in contact regimes that exercise each branch."""
    from jaxtaxi.physics.tire import _springs, fan_forces

    args = _fan_arguments(depth, fillet, z_axle, beta, d_rate_scale)
    force, delta, _, engaged, touching, *_ = _springs(*args)
    assert int(touching.sum()) > 0 and int((~touching).sum()) > 0  # a contact edge in the patch
    if d_rate_scale < 0:
        assert int(((delta > 0) & ~touching).sum()) > 0  # springs in contact that the damper clips
    rng = np.random.default_rng(int(1e3 * z_axle))
    for trial in range(3):
        tangents = tuple(jnp.zeros_like(a) if i < 2 else jnp.asarray(rng.standard_normal(np.shape(a)) * 1e-2)
                         for i, a in enumerate(args))
        primal, ours = jax.jvp(fan_forces, args, tangents)
        reference_primal, theirs = jax.jvp(_autodiff_fan, args, tangents)
        for a, b in zip(primal, reference_primal):
            np.testing.assert_array_equal(np.asarray(a), np.asarray(b))
        for a, b in zip(ours, theirs):
            np.testing.assert_allclose(np.asarray(a), np.asarray(b), rtol=1e-10, atol=1e-10 * float(np.abs(b).max() + 1))
    cotangents = (jnp.asarray(1.3), jnp.asarray(-0.7), jnp.asarray(rng.standard_normal(51)))
    ours = jax.vjp(fan_forces, *args)[1](cotangents)
    theirs = jax.vjp(_autodiff_fan, *args)[1](cotangents)
    for i, (a, b) in enumerate(zip(ours, theirs)):
        if i >= 2:  # the ray directions are constants
            np.testing.assert_allclose(np.asarray(a), np.asarray(b), rtol=1e-10, atol=1e-10 * float(np.abs(b).max() + 1))


def test_fan_force_rule_skips_unperturbed_inputs_and_handles_a_round_tire():
    """Only perturbed inputs enter the rule (a gradient w.r.t. the stiffness alone is the sum
    of delta_j along the rays in contact), and a round tire's derivatives w.r.t. its flat-spot
    depth and radius are finite and equal one-sided differences (depth >= 0)."""
    from jaxtaxi.physics.tire import _springs, fan_forces

    args = _fan_arguments(0.012, 0.08, 0.49, 0.21)
    force, delta, _, _, touching, *_ = _springs(*args)
    by_stiffness = jax.grad(lambda k: fan_forces(*args[:2], k, *args[3:])[1])(args[2])
    assert float(by_stiffness) == pytest.approx(float(jnp.sum(jnp.where(touching, delta, 0.0) * args[0])), rel=1e-12)
    round_args = list(_fan_arguments(0.0, 0.0, 0.49, 0.0))  # the centre spring at psi = 0, the others 2 deg apart

    def vertical(radius, depth):
        return fan_forces(*round_args[:5], radius, depth, *round_args[7:])[1]

    by_radius, by_depth = jax.grad(vertical, argnums=(0, 1))(round_args[5], round_args[6])
    h = 1e-7
    fd_radius = (vertical(round_args[5] + h, 0.0) - vertical(round_args[5] - h, 0.0)) / (2 * h)
    fd_depth = (vertical(round_args[5], h) - vertical(round_args[5], 0.0)) / h
    assert np.isfinite(float(by_radius)) and np.isfinite(float(by_depth))
    assert float(by_radius) == pytest.approx(float(fd_radius), rel=1e-6)
    assert float(by_depth) < 0 and float(by_depth) == pytest.approx(float(fd_depth), rel=1e-4)


def test_profile_curvature_equals_the_derivative_of_its_slope():
    """d2R/dpsi2 of `jaxtaxi.physics.tire._profile` (used by the derivative rule) against central
    differences of its slope dR/dpsi, on the flat, both fillets and the tread."""
    from jaxtaxi.physics.tire import _profile

    psi = np.concatenate([np.linspace(-0.6, -0.01, 300), np.linspace(0.01, 0.6, 300)])
    for depth, fillet in ((0.012, 0.08), (0.04, 0.0), (0.04, 0.3)):
        slope = lambda p: _profile(0.515, depth, fillet, jnp.cos(p), jnp.sin(p))[1]  # noqa: E731
        curvature = np.asarray(_profile(0.515, depth, fillet, jnp.cos(psi), jnp.sin(psi))[2])
        h = 1e-6
        fd = (np.asarray(slope(psi + h)) - np.asarray(slope(psi - h))) / (2 * h)
        keep = np.abs(np.asarray(slope(psi + h)) - np.asarray(slope(psi - h))) < 1e-3  # not astride a junction
        assert keep.mean() > 0.95 and np.abs(curvature).max() > 0.1
        np.testing.assert_allclose(curvature[keep], fd[keep], rtol=1e-5, atol=1e-6)
