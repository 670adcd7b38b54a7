"""Modal-damping identification from a measured pilot a_z record at a known speed history.

What a record can determine. The excitation is a set of speed-locked flat-spot (and unbalance)
harmonics, f_k = k V / (2 pi R_roll), plus broadband runway roughness. A mode's damping shows
as the height (~1/zeta) and width of its resonance when a harmonic crosses it during a ramp, or
as its share of the broadband energy in its band. The test runway is not the simulated one, so
the loss compares spectra, not time histories: log band mean squares per time window
(`jaxtaxi.fit.spectra`) of the record against the mean over the fit's runway realisations,
plus a fitted white measurement-noise floor, each residual weighted by its expected scatter
from one roughness realisation to another, plus a 2 % floor. That scatter is measured where
the fit is given further realisations (``scatter_runways``: the starting model simulated once
on each); otherwise it is that of a Gaussian random signal with the record's spectrum, about
1/sqrt(lines), which is right where roughness dominates a feature and overstates it where the
deterministic flat-spot harmonics dominate (on the example aircraft 2-3 dB modelled against
0.15-0.4 dB measured in the fuselage band's windows after a crossing), which discounts the
features that show a mode's damping best. A mode that barely moves the
pilot seat, a band that holds no mode, or one hidden under the noise floor leaves the loss flat
in its direction: the identifiability report (`jaxtaxi.fit.identify`) says so rather than
reporting a value.

Parameterisations: per frequency band (the paper's Table 1 form with user band edges; every
mode in a band shares one ratio) or per mode; ratios bounded by a logit transform in
(0.1 %, 90 %) by default. The fit is Levenberg-Marquardt (`jaxtaxi.fit.optimize.least_squares`)
by default.
"""

from __future__ import annotations

import dataclasses
import math
import time
from fractions import Fraction

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ..comfort.record import make_record
from ..errors import ParameterError
from ..params import Parameter, ParameterSet, put, select
from ..physics.model import TaxiModel
from ..runway import Runway
from .identify import Identifiability, ParameterReport, identifiability
from .losses import log_energy_residuals, mean_band_energies
from .optimize import OptimizeResult, SplitResiduals, least_squares, minimize
from .runs import DEFAULT_LEAD_IN, FIT_SOLVER, RunSet, simulate_runs
from .spectra import SpectralFeatures, band_energies, effective_lines, make_features

FIT_RATE = 256.0
"""Sample rate of the fit [Hz]: enough for the bands up to 80 Hz (upper edge 89 Hz)."""
DEFAULT_BOUNDS = (1e-3, 0.9)
DEFAULT_INITIAL = 0.015
MODEL_ERROR_FLOOR = 0.02
"""Relative scatter added to every feature's expected scatter (numerical and model error)."""
CONVERGED_EDM = 1e-3
"""Levenberg-Marquardt stops when the residuals' chi-square/2 can fall by no more than this
(`jaxtaxi.fit.optimize.least_squares` ``edm``): every residual is weighted by its expected
scatter, so smaller gains move the ratios by a few hundredths of their uncertainty."""
SPEED_TOLERANCE = 0.02
"""Largest deviation of a speed column from a straight line, as a fraction of its mean."""
POOR_FIT_CHI2 = 4.0
"""Reduced chi-square above which a fit's residuals are poor: the features miss the record by
twice their expected scatter (rms). Measured on the small aircraft's 10 s synthetic record
(tests/test_fit_damping.py): 0.22 for the right units, 42 for the record in g read as m/s^2,
8.9 for m/s^2 read as g."""
LEVEL_MISMATCH_DB = 6.0
"""Median offset [dB] of the fitted model's band energies from the record's above which the
record's level cannot be the case's (a factor 2 in rms); a record in g read as m/s^2 is 19.8 dB
low."""
AT_BOUND = 0.02
"""A fitted ratio within this relative distance of a bound is at the bound."""


@dataclasses.dataclass(frozen=True)
class MeasuredRecord:
    """A pilot a_z record at a known speed history (constant or a linear ramp).

    **Arguments:**

    - ``accel``: pilot vertical acceleration, gravity removed [m/s^2], shape (n,), at ``fs``.
    - ``fs``: sample rate [Hz].
    - ``start_speed``, ``end_speed``: speed at the first and last sample [m/s].
    """

    accel: np.ndarray
    fs: float
    start_speed: float
    end_speed: float

    @property
    def duration(self) -> float:
        """Time from the first to the last sample [s]."""
        return (self.accel.size - 1) / self.fs


def measured_record(time, accel, units: str = "m/s2", *, speed=None, speed_range=None, rate: float = FIT_RATE) -> MeasuredRecord:
    """Validate a record and bring it to ``rate`` Hz.

    **Arguments:**

    - ``time`` [s], ``accel`` (in ``units``, ``"m/s2"`` or ``"g"``): shape (n,) each; checked
      by `jaxtaxi.comfort.make_record` (uniform, finite, >= 256 Hz, >= 31.2 s).
    - ``speed``: a speed column [m/s], shape (n,), constant or a straight line (within 2 % of
      its mean), or ``speed_range = (V0, V1)`` [m/s]; exactly one of them.
    - ``rate``: the fit's sample rate; the record is resampled to it (polyphase, anti-aliased).
    """
    import scipy.signal

    rec = make_record(time, accel, units)
    t = np.asarray(time, dtype=float)
    if (speed is None) == (speed_range is None):
        raise ParameterError("speed", "both or neither", "a speed column in the record, or --speed V / --ramp V0 V1")
    if speed is not None:
        v = np.asarray(speed, dtype=float)
        if v.shape != t.shape or not np.all(np.isfinite(v)):
            raise ParameterError("speed column", v.shape, f"{t.shape}, finite values [m/s]")
        slope, offset = np.polyfit(t - t[0], v, 1)
        worst = float(np.max(np.abs(offset + slope * (t - t[0]) - v)))
        if worst > SPEED_TOLERANCE * float(np.mean(np.abs(v))):
            raise ParameterError("speed column: deviation from a straight line [m/s]", worst,
                                 f"<= {SPEED_TOLERANCE:.0%} of the mean speed: jaxtaxi simulates constant speeds and linear ramps")
        v0, v1 = float(offset), float(offset + slope * (t[-1] - t[0]))
    else:
        v0, v1 = (float(x) for x in speed_range)
    for name, value in (("start speed [m/s]", v0), ("end speed [m/s]", v1)):
        if not (math.isfinite(value) and value > 0):
            raise ParameterError(name, value, "(0, inf) m/s")
    a = rec.accel
    if abs(rec.fs - rate) > 1e-6 * rate:
        ratio = Fraction(rate / rec.fs).limit_denominator(1000)
        a = scipy.signal.resample_poly(a, ratio.numerator, ratio.denominator)
    return MeasuredRecord(np.asarray(a, dtype=float), float(rate), v0, v1)


@dataclasses.dataclass(frozen=True)
class DampingGroup:
    """Modes sharing one fitted ratio: a band [lower_hz, upper_hz) or one mode (``frequency_hz``).
    ``modes``: elastic-mode indices; ``parameter``: None when the group holds no mode."""

    label: str
    lower_hz: float
    upper_hz: float
    frequency_hz: float | None
    modes: tuple[int, ...]
    parameter: Parameter | None


def damping_groups(model: TaxiModel, edges=None, *, per_mode: bool = False, bounds=DEFAULT_BOUNDS,
                   initial: float = DEFAULT_INITIAL) -> tuple[DampingGroup, ...]:
    """The fitted groups: per band, with upper ``edges`` [Hz] (increasing; the last band goes to
    infinity, as in the paper's Table 1: edges 4, 5.5, 8, 12 give five bands), or ``per_mode``."""
    freq = np.asarray(model.airframe.elastic_frequency)
    names = model.airframe.mode_names[3:]
    lo, hi = (float(b) for b in bounds)
    if not (0 < lo < initial < hi < 1):
        raise ParameterError("damping initial value", initial, f"({lo:g}, {hi:g}) within the bounds (0 < lower < upper < 1)")
    if per_mode:
        if edges is not None:
            raise ParameterError("bands", edges, "omitted with per-mode damping")
        return tuple(
            DampingGroup(f"{names[k]} ({freq[k]:.3f} Hz)", float(freq[k]), float(freq[k]), float(freq[k]), (k,),
                         Parameter(f"airframe.elastic_damping[{k}]", "logit", lo, hi, initial))
            for k in range(freq.size)
        )
    edges = [float(e) for e in (edges if edges is not None else (4.0, 5.5, 8.0, 12.0))]
    if not edges or any(not (e > 0 and math.isfinite(e)) for e in edges) or any(b <= a for a, b in zip(edges, edges[1:])):
        raise ParameterError("band edges [Hz]", edges, "increasing positive finite upper edges, e.g. 4,5.5,8,12")
    lowers, uppers = [0.0] + edges, edges + [math.inf]
    groups = []
    for a, b in zip(lowers, uppers):
        modes = tuple(int(k) for k in np.flatnonzero((freq >= a) & (freq < b)))
        label = f"{a:g}-{b:g} Hz" if math.isfinite(b) else f"above {a:g} Hz"
        path = f"airframe.elastic_damping[{a:g}:{'' if not math.isfinite(b) else f'{b:g}'}Hz]"
        groups.append(DampingGroup(label, a, b, None, modes,
                                   Parameter(path, "logit", lo, hi, initial) if modes else None))
    return tuple(groups)


def rough_runways(seeds, length: float, start: float = -60.0, roughness: str = "typical") -> list[Runway]:
    """Runway realisations, one per seed, ``length`` [m] from ``start`` [m], of a roughness
    preset (`jaxtaxi.runway.PRESET_NAMES`: ``"typical"`` in-service runway, ``"smooth"``,
    ``"rough"``, ``"unpaved"``, ISO 8608 classes ``"iso-a"`` ... ``"iso-h"``), random-phase
    sinusoids over 0.5-300 m wavelengths (the longest cut to ``length``) at 0.125 m spacing."""
    from ..runway import runway_preset

    preset = runway_preset(roughness)
    return [preset.profile(seed=int(s), length=float(length), start=float(start)).track for s in seeds]


@dataclasses.dataclass
class DampingFit:
    """Result of `fit_damping`.

    ``groups`` and ``damping`` (fitted ratio per group, None for an empty group); ``reports``
    (one `jaxtaxi.fit.identify.ParameterReport` per group, None for an empty group);
    ``noise_rms`` [m/s^2], the fitted measurement noise; ``model``, the fitted model;
    ``identifiability`` (all coordinates, noise last); ``result`` (`OptimizeResult`);
    ``initial_loss``, ``final_loss``, ``wall_time`` [s]; ``chi2`` (reduced chi-square of the
    weighted residuals, about 1 for a fit within the expected scatter), ``level_db`` (median
    offset of the fitted model's band energies from the record's [dB]) and ``failure`` (why the
    result must not be used, see `fit_failure`; None for a usable fit).
    """

    groups: tuple[DampingGroup, ...]
    damping: list
    reports: list
    noise_rms: float
    model: TaxiModel
    identifiability: Identifiability
    result: OptimizeResult
    initial_loss: float
    final_loss: float
    wall_time: float
    method: str
    chi2: float = math.nan
    level_db: float = math.nan
    failure: str | None = None

    def mode_damping(self) -> np.ndarray:
        """Fitted ratio of every elastic mode (n_elastic,)."""
        return np.asarray(self.model.airframe.elastic_damping)

    def to_dict(self) -> dict:
        bands = []
        for g, z, rep in zip(self.groups, self.damping, self.reports):
            entry = {"label": g.label, "modes": list(g.modes), "damping": z}
            if g.frequency_hz is not None:
                entry["frequency_hz"] = g.frequency_hz
            else:
                entry["lower_hz"] = g.lower_hz
                entry["upper_hz"] = g.upper_hz if math.isfinite(g.upper_hz) else None
            if rep is None:
                entry.update(identifiable=False, relative_uncertainty=None, interval=None, reason="no mode in this band",
                             response_db_per_10_percent=None, records_needed=None)
            else:
                d = rep.to_dict()
                entry.update(identifiable=d["identifiable"], relative_uncertainty=d["relative_uncertainty"],
                             interval=d["interval"], reason=d["reason"], response_db_per_10_percent=d["response"],
                             records_needed=d["records_needed"])
            bands.append(entry)
        return {
            "method": self.method,
            "bands": bands,
            "noise_rms_m_s2": self.noise_rms,
            "initial_loss": self.initial_loss,
            "final_loss": self.final_loss,
            "iterations": self.result.iterations,
            "converged": self.result.converged,
            "message": self.result.message,
            "identifiability": self.identifiability.to_dict(),
            "reduced_chi2": self.chi2,
            "level_offset_db": self.level_db,
            "failed": self.failure is not None,
            "failure": self.failure,
            "wall_time_s": self.wall_time,
        }


class DampingProblem(eqx.Module):
    """The weighted least-squares problem of a damping fit (pure; see `fit_damping`)."""

    model: TaxiModel
    params: ParameterSet
    runs: RunSet
    features: object
    target_log: jax.Array
    sigma: jax.Array
    floor: float = eqx.field(static=True)

    def simulate(self, theta_damping):
        """Damping coordinates -> (mean band energies (n_windows, n_bands), ok)."""
        out, ok = simulate_runs(self.params.apply(self.model, theta_damping), self.runs)
        return mean_band_energies(self.features, out["pilot_az"]), jnp.all(ok)

    def combine(self, energies, theta_noise):
        """Band energies and (log noise variance,) -> weighted residuals (m,)."""
        return log_energy_residuals(energies, self.target_log, self.sigma, jnp.exp(theta_noise[0]),
                                    self.features.white_noise, self.floor)

    def residuals(self) -> SplitResiduals:
        """The residual function theta = (damping coordinates..., log noise variance) ->
        (residuals (m,), ok), split so that only the damping coordinates are simulated."""
        return SplitResiduals(self.simulate, self.combine, len(self.params.parameters))


def fit_damping(
    model: TaxiModel,
    record: MeasuredRecord,
    runways,
    *,
    edges=None,
    per_mode: bool = False,
    bounds=DEFAULT_BOUNDS,
    initial: float = DEFAULT_INITIAL,
    window: float | None = 8.0,
    bins_per_octave: float | None = None,
    fine_range=(3.0, 50.0),
    lead_in: float = DEFAULT_LEAD_IN,
    scatter_runways=None,
    method: str = "lm",
    max_iter: int = 30,
    tolerance: float = 0.10,
    solver=FIT_SOLVER,
    progress=None,
) -> DampingFit:
    """Fit modal damping ratios so that the simulated pilot a_z spectra match ``record``.

    **Arguments:**

    - ``model``: the aircraft (every other parameter as in the case).
    - ``record``: a `MeasuredRecord` (see `measured_record`).
    - ``runways``: the runway realisations the fit simulates on (a list of `Runway`s of one
      length; their mean spectrum is compared with the record).
    - ``edges``, ``per_mode``, ``bounds``, ``initial``: the parameterisation (`damping_groups`).
    - ``window``, ``bins_per_octave``, ``fine_range``: the features (`make_features`).
    - ``lead_in``: seconds simulated before the record's first sample and dropped.
    - ``scatter_runways``: further realisations of the fit's runway (same length), on which the
      starting model is simulated once to measure each feature's scatter from one realisation
      to another (with ``runways``, at least 3 in all); None: the Gaussian random-signal scatter
      (see the module docstring).
    - ``method``: ``"lm"`` (Levenberg-Marquardt, default), ``"lbfgs"`` or ``"adam"``.
    - ``max_iter``: iteration cap; ``tolerance``: 2-sigma relative uncertainty under which a
      ratio counts as identifiable.
    - ``progress``: ``progress(iteration, loss, grad_norm)`` callback.
    """
    start = time.perf_counter()
    accel = np.asarray(record.accel, dtype=float)
    if not (np.all(np.isfinite(accel)) and np.ptp(accel) > 0):
        raise ParameterError("record pilot_az", f"{accel.size} samples, min {np.min(accel):.4g}, max {np.max(accel):.4g}",
                             "a finite, varying acceleration record: a constant or all-zero record holds no spectrum to fit")
    groups = damping_groups(model, edges, per_mode=per_mode, bounds=bounds, initial=initial)
    fitted = [g.parameter for g in groups if g.parameter is not None]
    if not fitted:
        raise ParameterError("damping bands", [g.label for g in groups], "at least one band holding a mode")
    params = ParameterSet.build(model, fitted)
    # every other mode (none in a band fit; none per mode) keeps the case's value
    runs = RunSet.build(model, [(record.start_speed, record.end_speed)] * len(runways), list(runways),
                        duration=record.duration, lead_in=lead_in, output_rate=record.fs, solver=solver)
    if runs.n_samples != record.accel.size:
        raise AssertionError((runs.n_samples, record.accel.size))
    features = make_features(record.accel.size, record.fs, window=window, bins_per_octave=bins_per_octave,
                             fine_range=fine_range)
    rec_energy = np.asarray(band_energies(features, jnp.asarray(record.accel)))
    mean_square = float(np.mean(record.accel**2))
    floor = 1e-10 * mean_square
    target = np.log(rec_energy + floor)
    theta0 = np.append(np.asarray(params.initial_theta(model)), math.log(1e-4 * mean_square))
    if scatter_runways:
        variance = realisation_variance(params.apply(model, jnp.asarray(theta0[:-1])), record,
                                        list(runways) + list(scatter_runways), features, floor, lead_in=lead_in,
                                        solver=solver)
    else:
        variance = 1.0 / effective_lines(features, record.accel)
    # the record and the mean of the fit's realisations both scatter
    sigma = np.sqrt((1.0 + 1.0 / len(runways)) * variance + MODEL_ERROR_FLOOR**2)
    problem = DampingProblem(model, params, runs, features, jnp.asarray(target), jnp.asarray(sigma), floor)
    noise_param = Parameter("measurement noise variance [m^2/s^4]", "log")
    names = [g.label for g in groups if g.parameter is not None] + ["noise variance"]
    all_params = list(fitted) + [noise_param]

    def to_values(theta):
        theta = np.asarray(theta)
        return np.append(np.asarray(params.values(jnp.asarray(theta[:-1]))), math.exp(theta[-1]))

    residuals = problem.residuals()
    if method == "lm":
        result = least_squares(residuals, theta0, max_iter=max_iter, edm=CONVERGED_EDM, names=names,
                               to_values=to_values, progress=progress)
    elif method in ("lbfgs", "adam"):
        loss = lambda th: 0.5 * jnp.sum(residuals(th)[0] ** 2)  # noqa: E731
        result = minimize(loss, theta0, method=method, max_iter=max_iter, names=names, to_values=to_values,
                          progress=progress)
        lm = least_squares(residuals, result.theta, max_iter=0, names=names, to_values=to_values)
        result = dataclasses.replace(result, residuals=lm.residuals, jacobian=lm.jacobian)
    else:
        raise ParameterError("method", method, "'lm', 'lbfgs' or 'adam'")
    if result.jacobian is None:
        raise ParameterError("damping fit", result.message, "finite residuals at the start (check the case and record)")
    # the Jacobian of the log features themselves (unweighted), in dB, for the report's response
    db_scale = 10.0 / math.log(10.0) * sigma.ravel()
    ident = identifiability(result.jacobian, result.residuals, result.theta, all_params, names=names, tolerance=tolerance,
                            physical_jacobian=db_scale[:, None] * np.asarray(result.jacobian),
                            physical_scatter=float(np.median(db_scale)), unit="dB")
    fitted_model = params.apply(model, jnp.asarray(result.theta[:-1]))
    values = to_values(result.theta)
    damping: list[float | None] = []
    reports: list[ParameterReport | None] = []
    k = 0
    for g in groups:
        if g.parameter is None:
            damping.append(None)
            reports.append(None)
        else:
            damping.append(float(values[k]))
            reports.append(ident.parameters[k])
            k += 1
    r = np.asarray(result.residuals, dtype=float)
    chi2 = float(r @ r / max(r.size - len(result.theta), 1))
    level_db = float(np.median(r * sigma.ravel()) * 10.0 / math.log(10.0))
    labels = [g.label for g in groups if g.parameter is not None]
    at_bound = [(name, v, bound) for name, v in zip(labels, values[:-1]) for bound in bounds
                if abs(v / bound - 1.0) <= AT_BOUND]
    return DampingFit(
        groups=groups, damping=damping, reports=reports, noise_rms=float(math.sqrt(values[-1])), model=fitted_model,
        identifiability=ident, result=result, initial_loss=float(result.history.loss[0]) if len(result.history) else math.nan,
        final_loss=float(result.loss), wall_time=time.perf_counter() - start, method=method, chi2=chi2, level_db=level_db,
        failure=fit_failure(result.finite, chi2, level_db, at_bound),
    )


def fit_failure(finite: bool, chi2: float, level_db: float, at_bound) -> str | None:
    """Why a damping fit must not be used, or None: a simulation that failed; a median level
    offset beyond `LEVEL_MISMATCH_DB` (the record's level is not the case's: units?); or a poor
    residual (reduced chi-square ``chi2`` above `POOR_FIT_CHI2`) with ratios ending at their
    bounds (``at_bound``: (band, value, bound) triples), where damping alone cannot match the
    record. A poor residual inside the bounds is reported (``chi2``) but not a failure: the
    ratios there are the best match, and the identifiability report gives their uncertainty."""
    if not finite:
        return "a simulation failed (non-finite values); the ratios are where it stopped"
    units = ("; check the record's units (a record in g read as m/s^2 is 19.8 dB low, one in m/s^2 read as g "
             "19.8 dB high) and that the case is the tested aircraft")
    if abs(level_db) > LEVEL_MISMATCH_DB:
        where = "above" if level_db > 0 else "below"
        return (f"the fitted model's band energies are a median {abs(level_db):.1f} dB {where} the record's "
                f"(more than {LEVEL_MISMATCH_DB:g} dB): no damping within the bounds gives the record's level" + units)
    if chi2 > POOR_FIT_CHI2 and at_bound:
        ends = ", ".join(f"{name} at {bound:g}" for name, _, bound in at_bound)
        return (f"the fit ends with {ends} (a bound) and residuals {math.sqrt(chi2):.1f} times their expected scatter "
                f"(reduced chi-square {chi2:.3g} > {POOR_FIT_CHI2:g}): damping alone cannot match the record" + units)
    return None


SCATTER_POOL = 3
"""Neighbouring windows whose measured feature variances are averaged (more degrees of freedom
from few realisations: the scatter changes slowly along a record)."""


def realisation_variance(model: TaxiModel, record: MeasuredRecord, runways, features: SpectralFeatures, floor: float, *,
                         lead_in: float, solver) -> np.ndarray:
    """Variance of each log feature (n_windows, n_bands) over roughness realisations: ``model``
    simulated along the speed history of ``record`` on every runway of ``runways`` (at least 3),
    the variance over runways (one degree of freedom fewer than runways) averaged over
    `SCATTER_POOL` neighbouring windows."""
    if len(runways) < 3:
        raise ParameterError("runways and scatter_runways", len(runways), ">= 3 realisations in all to measure a scatter")
    runs = RunSet.build(model, [(record.start_speed, record.end_speed)] * len(runways), list(runways),
                        duration=record.duration, lead_in=lead_in, output_rate=record.fs, solver=solver)
    out, ok = eqx.filter_jit(simulate_runs)(model, runs)
    if not bool(jnp.all(ok)):
        raise ParameterError("scatter_runways: runs that succeed", [bool(o) for o in ok],
                             "every realisation simulated with the starting damping")
    energies = jax.vmap(lambda a: band_energies(features, a))(out["pilot_az"])
    variance = np.log(np.asarray(energies) + floor).var(axis=0, ddof=1)
    half = SCATTER_POOL // 2
    return np.stack([variance[max(w - half, 0) : w + half + 1].mean(axis=0) for w in range(variance.shape[0])])


def set_group_damping(model: TaxiModel, groups, ratios) -> TaxiModel:
    """``model`` with every mode of each group set to its ratio (None: left as it is)."""
    for g, z in zip(groups, ratios):
        if g.parameter is not None and z is not None:
            model = put(model, select(model, g.parameter.path), float(z))
    return model
