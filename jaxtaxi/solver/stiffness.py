"""Before a fixed-step run: is every stiff term of the model inside Tsit5's stability region?

The elastic-mode check of `jaxtaxi.solver.run_budget` sees the airframe only. Tire and strut
damping, end stops, oil compressibility and strut friction add eigenvalues of their own (the
seals' stick stiffness F_c/delta_p on the axle mass; the friction state's relaxation rate, up to
1/friction_lag while sliding; the orifice's 2 k |v| while the strut moves), so here the whole
vector field is linearised, by `jax.jacfwd`, at four states of the run's start: the static
equilibrium, the same state with every strut pushed ``2 * stop_transition`` into its bottoming
stop and into its top-out stop, and with every strut compressing at `SLIDING_RATE` with its
seals sliding. For each eigenvalue lambda of each Jacobian the
step h is judged by Tsit5's stability polynomial R(z) (diffrax's tableau; explicit, so R is a
polynomial of degree 7): the *instability factor* s is the smallest factor by which the step
could grow before |R(s lambda h)| exceeds max(1, |exp(s lambda h)|) by 1e-6 (a growth the
exact solution does not have). A run is refused when some s is below ``1 / max_ratio``
(default ``max_ratio`` 0.7: 30 % headroom), naming the state component the eigenvector lives in
and the largest stable step. On the negative real axis Tsit5 is stable up to |lambda h| = 3.51;
near the imaginary axis it is weakly unstable beyond about 0.5, where the damping of a mode
decides.

Nonlinear terms stiffen with the state (the orifice's v|v| with the rate, the stops with their
engagement), so this is a check at the states listed, not a proof for every state a run visits.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import diffrax
import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ..errors import ParameterError
from ..physics.model import TaxiState, evaluate, vector_field

GROWTH_TOLERANCE = 1e-6
"""Relative excess of |R| over the exact amplification per step that counts as unstable."""
MAX_STIFFNESS_RATIO = 0.7
"""Default largest accepted 1 / instability factor (the step may grow by 1/0.7 before instability)."""
SLIDING_RATE = 0.5
"""Stroke rate [m/s] of the sliding state checked: above the stroke rates of taxiing on the
shipped runways (0.1-0.3 m/s peak), far below those of a landing."""


@functools.cache
def _tsit5_polynomial() -> np.ndarray:
    """Coefficients c_0..c_s of Tsit5's stability polynomial R(z) = sum c_k z^k (c_0 = 1)."""
    t = diffrax.Tsit5.tableau
    s = len(t.a_lower) + 1
    a = np.zeros((s, s))
    for i, row in enumerate(t.a_lower):
        a[i + 1, : len(row)] = row
    b, ones = np.asarray(t.b_sol, float), np.ones(s)
    coeffs, power = [1.0], ones
    for _ in range(s):
        coeffs.append(float(b @ power))
        power = a @ power
    return np.asarray(coeffs)


def amplification(z) -> np.ndarray:
    """|R(z)|, Tsit5's amplification per step of y' = lambda y at z = lambda h (any shape)."""
    z = np.asarray(z, complex)
    return np.asarray(np.abs(np.polynomial.polynomial.polyval(z, _tsit5_polynomial())))


_FACTORS = np.geomspace(1e-3, 1e3, 1201)


def instability_factor(z) -> np.ndarray:
    """Per z = lambda h (shape (n,)): the smallest factor s in [1e-3, 1e3] at which Tsit5's
    |R(s z)| exceeds max(1, |exp(s z)|) (1 + `GROWTH_TOLERANCE`); inf when none does."""
    z = np.atleast_1d(np.asarray(z, complex))
    sz = np.outer(z, _FACTORS)
    exact = np.maximum(1.0, np.exp(sz.real))
    bad = amplification(sz) > exact * (1.0 + GROWTH_TOLERANCE)
    first = np.argmax(bad, axis=1)
    return np.where(bad.any(axis=1), _FACTORS[first], np.inf)


@dataclasses.dataclass(frozen=True)
class StiffnessReport:
    """The stiffest eigenvalue of the linearised model for a fixed step.

    ``step`` [s]; ``ratio`` = 1 / instability factor of the worst eigenvalue (<= 1: stable at
    this step); ``eigenvalue`` [1/s] (complex); ``component``: the state component (a
    `TaxiState.labels` name) with the largest share of its eigenvector; ``state``: where it was
    linearised ("static equilibrium", "struts in the bottoming stops", "struts in the top-out
    stops"); ``max_ratio``: the limit asked for; ``stable_step`` [s]: the largest step with
    ``ratio`` <= ``max_ratio``.
    """

    step: float
    ratio: float
    eigenvalue: complex
    component: str
    state: str
    max_ratio: float
    stable_step: float
    suspect: str = ""

    def describe(self) -> str:
        lam = self.eigenvalue
        where = f" ({self.suspect})" if self.suspect else ""
        return (f"eigenvalue {lam.real:.4g}{lam.imag:+.4g}j 1/s (|lambda| h = {abs(lam) * self.step:.3g}) at the "
                f"{self.state}, in {self.component}{where}")


@eqx.filter_jit
def linearisations(model, runway, maneuver, y0: TaxiState):
    """Jacobians (4, n, n) of the flat state derivative at t = 0 of ``model`` on ``runway`` (a
    `jaxtaxi.runway.surface.Surface`) under ``maneuver``: at ``y0``, with every strut 2
    transition widths into its bottoming and its top-out stop, and compressing at
    `SLIDING_RATE` with its seals sliding (w = 1). Pure and traceable, so they can be vmapped
    over sweep members (`report_from_jacobians` judges each member's)."""
    _, gears = evaluate(jnp.asarray(0.0), y0, model, runway, maneuver)
    strut = model.gears.strut
    into_bottom = strut.stroke + 2 * strut.stop_transition - gears.stroke
    into_top = -2 * strut.stop_transition - gears.stroke
    flat = y0.ravel()
    n_q, g = 2 * model.airframe.n_modes, model.n_gears  # then axle_z, axle_z_rate, axle_x, axle_x_rate, strut_friction
    shifts = jnp.zeros((4, flat.size)).at[1, n_q : n_q + g].set(into_bottom)
    shifts = shifts.at[2, n_q : n_q + g].set(into_top)
    shifts = shifts.at[3, n_q + g : n_q + 2 * g].set(SLIDING_RATE)
    shifts = shifts.at[3, n_q + 4 * g : n_q + 5 * g].set(1.0 - y0.strut_friction)

    def derivative(y):
        return vector_field(jnp.asarray(0.0), TaxiState.unravel(y, model), (model, runway, maneuver)).ravel()

    return jax.vmap(jax.jacfwd(derivative))(flat[None, :] + shifts)


_STATES = ("static equilibrium", "struts in the bottoming stops", "struts in the top-out stops",
           f"struts compressing at {SLIDING_RATE:g} m/s")


def stiffness_report(model, runway, maneuver, y0: TaxiState, step: float, max_ratio: float = MAX_STIFFNESS_RATIO
                     ) -> StiffnessReport:
    """The `StiffnessReport` of a fixed ``step`` [s] for ``model`` on ``runway`` under
    ``maneuver`` from the state ``y0`` (the run's start: its static equilibrium)."""
    from ..runway.surface import as_surface

    jacs = np.asarray(linearisations(model, as_surface(runway), maneuver, y0))
    return report_from_jacobians(jacs, model, step, max_ratio)


def suspect(model, component: str) -> str:
    """The parameters behind the state ``component`` (a `TaxiState.labels` name) with their
    values, to name in a refusal: the axle mass for an axle coordinate, the seal parameters for
    a friction state, the mode's frequency and damping for a modal coordinate."""
    field, _, label = component.partition("[")
    label = label.rstrip("]")
    if field.startswith("q"):
        names = list(model.airframe.mode_names)
        k = names.index(label) - 3 if label in names else -1
        if k < 0:
            return ""
        return (f"airframe mode {label}: {float(model.airframe.elastic_frequency[k]):.4g} Hz, "
                f"damping {float(model.airframe.elastic_damping[k]):.3g}")
    if label not in model.gear_names:
        return ""
    g = list(model.gear_names).index(label)
    if field.startswith("axle"):
        return (f"gears.{label}.axle_mass = {float(model.gears.axle_mass[g]):.4g} kg, the unsprung mass the tire, "
                "strut and stop forces act on: a light axle (or one in the wrong unit) is a stiff term")
    strut = model.gears.strut
    return (f"gears.{label}.strut: presliding_displacement = {float(strut.presliding_displacement[g]):.3g} m, "
            f"friction_lag = {float(strut.friction_lag[g]):.3g} s")


def report_from_jacobians(jacs, model, step: float, max_ratio: float = MAX_STIFFNESS_RATIO) -> StiffnessReport:
    """The `StiffnessReport` of a fixed ``step`` [s] for ``model`` from the Jacobians ``jacs``
    (4, n, n) of `linearisations` (numpy)."""
    labels = TaxiState.labels(model)
    worst = None
    for k, jac in enumerate(jacs):
        values, vectors = np.linalg.eig(jac)
        factors = instability_factor(values * step)
        i = int(np.argmin(factors))
        if worst is None or factors[i] < worst[0]:
            # participation factors |v_j w_j| (right and left eigenvectors): unlike |v_j| they do
            # not depend on the units of the state components (metres, rates, seal deflections)
            left = np.linalg.pinv(vectors)[i]
            component = labels[int(np.argmax(np.abs(vectors[:, i] * left)))]
            worst = (float(factors[i]), complex(values[i]), component, _STATES[k])
    assert worst is not None
    factor, lam, component, state = worst
    ratio = 0.0 if math.isinf(factor) else 1.0 / factor
    stable = math.inf if math.isinf(factor) else step * factor * max_ratio
    return StiffnessReport(step, ratio, lam, component, state, max_ratio, stable, suspect(model, component))


_CAUSES = ("the stiff terms are the gear dampers on the axle masses (tire spring damping, the orifice at speed, bleed "
           "and stop damping), the stops' and the seals' stick stiffness (running friction / presliding_displacement), "
           "the friction state's relaxation (up to 1 / friction_lag), and high or heavily damped elastic modes")


def check_stiffness(report: StiffnessReport) -> None:
    """Raise `ParameterError` when ``report.ratio`` exceeds ``report.max_ratio``, with the
    eigenvalue, where it lives, the stiff terms that can cause it and the largest stable step."""
    max_ratio = report.max_ratio
    if report.ratio <= max_ratio:
        return
    raise ParameterError(
        "fixed step [s]", report.step,
        f"<= {report.stable_step:.3g} s for this model: the fixed step does not integrate its stiffest term stably "
        f"({report.describe()}; 1/instability factor {report.ratio:.3g}, at most {max_ratio:g}); "
        f"{_CAUSES}. Use a smaller step (SolverOptions(max_step=...), jaxtaxi simulate "
        "--auto-step) or the adaptive solver, or make the term less stiff",
    )


def stable_step(model, runway, maneuver, step: float = 1.0 / 2048.0, max_ratio: float = MAX_STIFFNESS_RATIO) -> float:
    """The largest fixed step [s] that integrates every stiff term of ``model`` stably with
    ``max_ratio`` headroom, from its linearisation at the static equilibrium at the start of
    ``maneuver`` on ``runway`` (``step``: the step the report is computed at)."""
    from ..physics.statics import resolve_rolling_radius
    from .equilibrium import equilibrium

    model = resolve_rolling_radius(model)
    y0, _ = equilibrium(model, runway, maneuver.start_distance)
    return stiffness_report(model, runway, maneuver, y0, step, max_ratio).stable_step
