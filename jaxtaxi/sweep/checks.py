"""Every sweep member checked as `jaxtaxi.simulate` checks a run, before its chunk integrates.

`plan_sweep` checks the base case (early errors for bad input); here each member, the case's
model with its varied values at its speeds, goes through simulate's checks in simulate's order:

1. set-up (``check_run``): the runway and tracks, the gear loads
   (`jaxtaxi.solver.setup_checks.check_gear_loads`: struts that can carry the weight, plausible
   tire deflections, flat-spot depths);
2. the run budget: resolution and stability of the fixed step at the member's speeds
   (`jaxtaxi.solver.run_budget.check_resolution`; the sweep's own time and memory estimate
   stands in for the per-run limits);
3. set-up at rest: ``check_equilibrium`` (where the start equilibrium's residual is above its
   tolerance) and ``check_static_state`` (struts within their stroke);
4. the stiffness check at the member's parameters and speeds (fixed steps only, as in simulate:
   `jaxtaxi.solver.stiffness`).

The start equilibria and the stiffness Jacobians of a chunk are one compiled, vmapped call; the
rest is closed-form numpy per member. A refused member's diagnosis names the check and repeats
its `ParameterError` (field, value, valid range); it gets the status ``refused`` and is not
integrated (`jaxtaxi.sweep.study.integrate_chunk` puts a passing member in its place, as it
pads a chunk). The advisory warnings of the set-up checks are not repeated per member (the base
case has shown them).
"""

from __future__ import annotations

import dataclasses
import threading
import warnings

import equinox as eqx
import jax
import numpy as np

from ..errors import JaxtaxiWarning, ParameterError, SimulationError
from ..leaves import as_float
from ..physics.maneuver import Maneuver
from ..physics.statics import resolve_rolling_radius
from ..runway.surface import as_surface
from ..solver.equilibrium import static_equilibrium
from ..solver.integrate import EQUILIBRIUM_TOLERANCE, check_run
from ..solver.run_budget import RunLimits, adequate_step, check_resolution, estimate_run, steps_per_sample
from ..solver.setup_checks import check_equilibrium, check_static_state
from ..solver.stiffness import check_stiffness, linearisations, report_from_jacobians
from .batch import member_model

_QUIET = threading.Lock()
"""Held while the set-up checks run with their warnings silenced: `warnings.catch_warnings`
changes the process's filters, and chunks are checked in one thread per device."""


@dataclasses.dataclass(frozen=True)
class MemberChecks:
    """The checks of k members: ``diagnosis`` (k strings, ``""`` for a member that passed),
    ``errors`` (k: the `ParameterError` or `SimulationError` of each refused member, else
    ``None``) and ``residual`` (k,) [m/s^2], the largest residual acceleration of each member's
    start equilibrium (NaN where none was solved)."""

    diagnosis: list
    errors: list
    residual: np.ndarray

    @property
    def refused(self) -> np.ndarray:
        """Which members a check refused, (k,) bool."""
        return np.asarray([d != "" for d in self.diagnosis], dtype=bool)

    def stand_ins(self, members: np.ndarray) -> np.ndarray:
        """``members`` (k,) with each refused one replaced by the first that passed (what to
        integrate in their place); at least one must have passed."""
        refused = self.refused
        return np.where(refused, members[np.flatnonzero(~refused)[0]], members)


@eqx.filter_jit
def _resolved_member(model, changes, values):
    """The member's model (`member_model`) with its rolling radii resolved, as `jaxtaxi.solve` does."""
    return resolve_rolling_radius(member_model(model, changes, values))


@eqx.filter_jit
def _member_states(model, runway, changes, start_speeds, end_speeds, values, duration, start_distance, jacobians: bool):
    """Per member (vmapped: speeds (k,) [m/s], ``values`` one (k,) array per change): the start
    equilibrium (a `TaxiState` with a leading (k,) axis), its residual (k,) [m/s^2] and, with
    ``jacobians``, the stiffness check's Jacobians (k, 4, n, n) (else ``None``)."""
    surface = as_surface(runway)

    def one(v0, v1, member_values):
        member = resolve_rolling_radius(member_model(model, changes, member_values))
        y0, residual = static_equilibrium(member, surface, start_distance)
        jacs = linearisations(member, surface, Maneuver(v0, v1, duration, start_distance), y0) if jacobians else None
        return y0, residual, jacs

    return jax.vmap(one)(start_speeds, end_speeds, tuple(values))


def _first_refusal(checks) -> tuple[str, Exception | None]:
    """(``"NAME: message"``, the error) of the first of ``checks`` ((NAME, callable) pairs) that
    raises, or ``("", None)``."""
    for name, check in checks:
        try:
            check()
        except (ParameterError, SimulationError) as err:
            return f"{name}: {err}", err
    return "", None


def _before_equilibrium(member, runway, maneuver, output_rate, solver, limits) -> tuple[str, Exception | None]:
    """The diagnosis and error of the checks simulate runs before the equilibrium (``""``, None: passed)."""
    return _first_refusal([
        ("set-up check (check_run)", lambda: check_run(member, runway, maneuver, output_rate)),
        ("run budget (check_resolution)", lambda: check_resolution(
            estimate_run(member, maneuver, output_rate, solver), limits, adequate=adequate_step(member, maneuver, limits))),
    ])


def _at_rest(member, runway, maneuver, y0, residual, jacs, step, limits) -> tuple[str, Exception | None]:
    """The diagnosis and error of the checks of the start equilibrium ``y0`` (``""``, None: passed): its
    ``residual`` [m/s^2], its stiffness Jacobians ``jacs`` (4, n, n) at the fixed ``step`` [s]
    (``None``: adaptive steps, no stiffness check)."""
    tolerance = EQUILIBRIUM_TOLERANCE * float(member.gravity)
    checks = []
    if not residual <= tolerance:
        checks.append(("set-up check (check_equilibrium)",
                       lambda: check_equilibrium(member, runway, y0, maneuver.start_distance)))
    checks.append(("set-up check (check_static_state)", lambda: check_static_state(member, y0)))
    if jacs is not None:
        checks.append(("stiffness check (check_stiffness)", lambda: check_stiffness(
            report_from_jacobians(jacs, member, step, limits.max_stiffness_ratio))))
    return _first_refusal(checks)


def check_members(model, runway, changes, start_speeds, end_speeds, values, duration: float, start_distance: float,
                  output_rate: float, solver, *, size: int | None = None, limits: RunLimits = RunLimits()) -> MemberChecks:
    """Check k members as `jaxtaxi.simulate` checks a run (see the module docstring): ``model``
    with ``changes`` (`jaxtaxi.sweep.batch.Change`) made at ``values`` (one (k,) array per
    change), at ``start_speeds`` / ``end_speeds`` (k,) [m/s] over ``duration`` [s] from
    ``start_distance`` [m], output at ``output_rate`` [Hz] with ``solver`` (`SolverOptions`).
    The vmapped call is padded to ``size`` members (default k; one compilation per size)."""
    start_speeds, end_speeds = np.asarray(start_speeds, float), np.asarray(end_speeds, float)
    values = tuple(np.asarray(v, float) for v in values)
    k = start_speeds.size
    fixed = solver.method == "fixed"
    step = 1.0 / (output_rate * steps_per_sample(output_rate, solver)) if fixed else None
    members, maneuvers, found = [], [], []
    with _QUIET, warnings.catch_warnings():
        warnings.simplefilter("ignore", JaxtaxiWarning)
        for m in range(k):
            members.append(_resolved_member(model, changes, tuple(v[m] for v in values)))
            maneuvers.append(Maneuver(start_speeds[m], end_speeds[m], float(duration), as_float(start_distance)))
            found.append(_before_equilibrium(members[m], runway, maneuvers[m], output_rate, solver, limits))
    residual = np.full(k, np.nan)
    if all(d for d, _ in found):
        return MemberChecks([d for d, _ in found], [e for _, e in found], residual)
    pad = lambda x: np.pad(x, (0, (size or k) - k), mode="edge")  # noqa: E731
    y0s, res, jacs = _member_states(model, runway, changes, pad(start_speeds), pad(end_speeds), tuple(pad(v) for v in values),
                                    duration, start_distance, fixed)
    residual = np.asarray(res, float)[:k]
    jacs = None if jacs is None else np.asarray(jacs)
    for m in [m for m in range(k) if not found[m][0]]:
        y0 = jax.tree.map(lambda a: a[m], y0s)  # jax arrays, as the checks' type hints ask
        found[m] = _at_rest(members[m], runway, maneuvers[m], y0, residual[m], None if jacs is None else jacs[m], step, limits)
    return MemberChecks([d for d, _ in found], [e for _, e in found], residual)
