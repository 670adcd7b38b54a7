"""Flat-spot and unbalance phases as a studied uncertainty: random draws and their envelope.

Where each wheel's flat spot and unbalance mass sit when the run starts is unknowable, and a
verdict can double with it (every wheel's flat spot at the same angle excites the airframe in
phase). With equal rolling radii the relative phases stay locked for the whole run; real
tires differ slightly (wear, pressure), so the phases drift. This module

- draws phases uniformly in [0, 2 pi) for every wheel (seeded: `numpy.random.default_rng`),
  and optionally a per-wheel rolling-radius spread (each wheel's R_roll times 1 + e with e
  uniform in [-spread, spread]) that lets them drift (`random_phases`);
- runs one batch of such draws (vmapped, in chunks) and gives the envelope of the comfort
  verdict: per draw the peak and rms pilot a_z and the exact-check worst margin for a
  boundary, then the worst, median and best over the draws (`phase_envelope`).
"""

from __future__ import annotations

import dataclasses
import math

import equinox as eqx
import jax
import numpy as np

from ..comfort import check_comfort
from ..comfort.bands import design_filter_bank
from ..constants import DEFAULT_OUTPUT_RATE, STANDARD_GRAVITY
from ..errors import ParameterError, check_range
from ..physics.gear import stack
from ..physics.maneuver import Maneuver
from ..physics.model import TaxiModel
from ..physics.statics import resolve_rolling_radius
from ..runway import Runway
from ..solver.integrate import SolverOptions, check_run, output_times, solve
from .checks import check_members


@dataclasses.dataclass(frozen=True)
class PhaseDraw:
    """One draw: ``flat_spot_phase`` and ``unbalance_phase`` [rad] and ``rolling_radius`` [m],
    each (n_gears, n_wheels)."""

    flat_spot_phase: np.ndarray
    unbalance_phase: np.ndarray
    rolling_radius: np.ndarray

    def to_dict(self) -> dict:
        return {k: np.asarray(v).round(6).tolist() for k, v in dataclasses.asdict(self).items()}


def current_phases(model: TaxiModel) -> PhaseDraw:
    """The phases and rolling radii the model holds."""
    tires = resolve_rolling_radius(model).gears.tires
    return PhaseDraw(np.asarray(tires.flat_spot_phase), np.asarray(tires.unbalance_phase), np.asarray(tires.rolling_radius))


def random_phases(model: TaxiModel, seed: int, radius_spread: float = 0.0) -> tuple[TaxiModel, PhaseDraw]:
    """``model`` with every wheel's flat-spot and unbalance phase drawn uniformly in
    [0, 2 pi) and, with ``radius_spread`` > 0, its rolling radius (the value the model would
    use, see `jaxtaxi.physics.statics.resolve_rolling_radius`) times 1 + e, e uniform in
    [-radius_spread, radius_spread] (then held as given). Returns the model and the draw."""
    check_range("radius_spread", radius_spread, 0.0, 0.1)
    rng = np.random.default_rng(seed)
    tires = resolve_rolling_radius(model).gears.tires
    shape = np.asarray(tires.radius).shape
    draw = PhaseDraw(
        rng.uniform(0.0, 2 * math.pi, shape),
        rng.uniform(0.0, 2 * math.pi, shape),
        np.asarray(tires.rolling_radius) * (1 + rng.uniform(-radius_spread, radius_spread, shape)),
    )
    return with_phases(model, draw, given_radius=radius_spread > 0), draw


def with_phases(model: TaxiModel, draw: PhaseDraw, given_radius: bool = False) -> TaxiModel:
    """``model`` holding ``draw``'s phases (and its rolling radii, as given values, when
    ``given_radius``)."""
    tires = model.gears.tires
    if given_radius and tires.rolling_radius_law != "given":
        per = [[jax.tree.map(lambda a, g=g, w=w: a[g, w], tires) for w in range(tires.radius.shape[1])]
               for g in range(tires.radius.shape[0])]
        rebuilt = [[dataclasses.replace(t, rolling_radius_law="given") for t in gear] for gear in per]
        tires = stack([stack(gear) for gear in rebuilt])
    tires = eqx.tree_at(lambda t: (t.flat_spot_phase, t.unbalance_phase), tires,
                        (np.asarray(draw.flat_spot_phase, float), np.asarray(draw.unbalance_phase, float)))
    if given_radius:
        tires = eqx.tree_at(lambda t: t.rolling_radius, tires, np.asarray(draw.rolling_radius, float))
    return eqx.tree_at(lambda m: m.gears.tires, model, tires)


@dataclasses.dataclass(frozen=True)
class PhaseEnvelope:
    """Per draw (n_draws,): ``peak_g``, ``rms_g`` of the pilot a_z, ``worst_margin_db`` (the exact
    check's largest margin over bands against ``boundary`` [dB], > 0 exceeds) and ``worst_band`` [Hz]; the
    ``draws``; and the run's description."""

    peak_g: np.ndarray
    rms_g: np.ndarray
    worst_margin_db: np.ndarray
    worst_band: np.ndarray
    draws: tuple[PhaseDraw, ...]
    boundary: str
    radius_spread: float
    seed: int

    def summary(self) -> dict:
        """Worst, median and best over the draws of each figure, and the draw of the worst."""
        worst = int(np.argmax(self.worst_margin_db))
        figures = {"peak_g": self.peak_g, "rms_g": self.rms_g, "worst_margin_dB": self.worst_margin_db}
        return {
            "draws": len(self.draws),
            "seed": self.seed,
            "radius_spread": self.radius_spread,
            "boundary": self.boundary,
            **{name: {"worst": float(np.max(v)), "median": float(np.median(v)), "best": float(np.min(v))}
               for name, v in figures.items()},
            "worst_draw": {"index": worst, "band_hz": float(self.worst_band[worst]), **self.draws[worst].to_dict()},
        }


def phase_envelope(
    model: TaxiModel,
    runway: Runway,
    maneuver: Maneuver,
    *,
    draws: int = 32,
    seed: int = 0,
    radius_spread: float = 0.0,
    boundary: str = "RC",
    output_rate: float = DEFAULT_OUTPUT_RATE,
    solver: SolverOptions = SolverOptions(),
    chunk_size: int = 16,
) -> PhaseEnvelope:
    """Run ``draws`` random phase draws (seeds ``seed``, ``seed + 1``, ...) of ``model`` on
    ``maneuver`` in vmapped chunks and check each with the exact comfort check (the run must
    last at least 31.2 s for the 1 Hz band)."""
    if not (isinstance(draws, int) and draws >= 1):
        raise ParameterError("draws", draws, "integers >= 1")
    check_run(model, runway, maneuver, output_rate)
    needed = design_filter_bank(output_rate).required_duration
    if not float(maneuver.duration) >= needed:
        raise ParameterError("duration [s]", float(maneuver.duration),
                             f">= {needed:.3g} s: every draw gets the exact comfort check, whose 1 Hz band needs that long")
    # the draws move phases and rolling radii only: the base case's checks stand for them all
    refused = check_members(model, runway, (), [maneuver.start_speed], [maneuver.end_speed], (), float(maneuver.duration),
                            float(maneuver.start_distance), output_rate, solver).diagnosis[0]
    if refused:
        raise ParameterError("phase envelope", f"{float(maneuver.start_speed):g} m/s", f"a run simulate accepts: {refused}")
    samples = [random_phases(model, seed + k, radius_spread) for k in range(draws)]
    ts = output_times(maneuver.duration, output_rate)
    pilot_chunks = []
    for start in range(0, draws, chunk_size):
        chunk = [m for m, _ in samples[start : start + chunk_size]]
        batch = jax.tree.map(lambda *leaves: np.stack(leaves), *chunk)
        saved, _, _ = _batched(batch, runway, maneuver, output_rate, solver)
        pilot_chunks.append(np.asarray(saved["pilot_az"]))
    pilot = np.concatenate(pilot_chunks)
    if not np.all(np.isfinite(pilot)):
        bad = np.flatnonzero(~np.all(np.isfinite(pilot), axis=1)).tolist()
        raise ParameterError("phase draws", bad, "runs that integrate (rerun one with jaxtaxi.simulate for a diagnosis)")
    reports = [check_comfort(ts, az) for az in pilot]
    worst = [r.worst(boundary) for r in reports]
    return PhaseEnvelope(
        peak_g=np.max(np.abs(pilot), axis=1) / STANDARD_GRAVITY,
        rms_g=np.sqrt(np.mean(pilot**2, axis=1)) / STANDARD_GRAVITY,
        worst_margin_db=np.array([b.margin_db[boundary] for b in worst]),
        worst_band=np.array([b.nominal for b in worst]),
        draws=tuple(d for _, d in samples),
        boundary=boundary,
        radius_spread=radius_spread,
        seed=seed,
    )


@eqx.filter_jit
def _batched(models, runway, maneuver, output_rate, solver):
    return eqx.filter_vmap(lambda m: solve(m, runway, maneuver, output_rate=output_rate, solver=solver))(models)

