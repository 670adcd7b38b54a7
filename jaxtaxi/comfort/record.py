"""Validated acceleration record: the one entry point that turns user arrays into SI samples."""

from dataclasses import dataclass

import numpy as np

from jaxtaxi.comfort.bands import MIN_ANALYSIS_PERIODS, design_filter_bank

#: Standard gravity, m/s² (ISO 80000-3), used for the ``"g"`` unit.
STANDARD_GRAVITY = 9.80665
#: Accepted ``units`` flags and their factor to m/s².
UNITS = {"m/s2": 1.0, "g": STANDARD_GRAVITY}
#: Lowest accepted sample rate, Hz: keeps the 80 Hz band's upper edge (89 Hz) and the Wk
#: weighting's 100 Hz band limit below the Nyquist frequency.
MIN_SAMPLE_RATE = 256.0
#: Largest accepted relative deviation of any time step from the mean step.
TIME_STEP_RTOL = 1e-3


@dataclass(frozen=True)
class Record:
    """Uniformly sampled pilot vertical acceleration.

    Attributes:
        accel: (n,) acceleration relative to the 1 g static state, m/s².
        fs: sample rate, Hz.
    """

    accel: np.ndarray
    fs: float

    @property
    def duration(self) -> float:
        """Record length n / fs, s (each sample stands for one time step)."""
        return self.accel.size / self.fs


def units_factor(units: str) -> float:
    """Factor from ``units`` (``"m/s2"`` or ``"g"``) to m/s²; anything else raises ValueError."""
    if units not in UNITS:
        raise ValueError(f"units={units!r} is not supported; valid choices: {sorted(UNITS)}")
    return UNITS[units]


def check_sample_rate(fs: float) -> None:
    """Raise ValueError unless ``fs`` (Hz) is finite and at least :data:`MIN_SAMPLE_RATE`."""
    if not np.isfinite(fs) or fs < MIN_SAMPLE_RATE:
        raise ValueError(
            f"sample rate fs={fs:g} Hz is out of range; need fs >= {MIN_SAMPLE_RATE:g} Hz "
            "(bands up to 89 Hz and the Wk weighting up to 100 Hz)"
        )


def _time_step(time: np.ndarray) -> float:
    """Mean step of a strictly increasing, uniform time vector (s); raise ValueError otherwise."""
    steps = np.diff(time)
    if np.any(steps <= 0.0):
        i = int(np.argmax(steps <= 0.0))
        raise ValueError(
            f"time must be strictly increasing; time[{i + 1}]={time[i + 1]!r} s follows "
            f"time[{i}]={time[i]!r} s"
        )
    dt = (time[-1] - time[0]) / (time.size - 1)
    deviation = np.abs(steps - dt) / dt
    worst = int(np.argmax(deviation))
    if deviation[worst] > TIME_STEP_RTOL:
        raise ValueError(
            f"time is not uniformly sampled: step time[{worst + 1}]-time[{worst}]={steps[worst]!r} s "
            f"differs from the mean step {dt!r} s by {deviation[worst]:.3g} (relative); "
            f"valid range: within {TIME_STEP_RTOL:g} of the mean step. Resample the record first."
        )
    return float(dt)


def make_record(time, accel, units: str = "m/s2") -> Record:
    """Validate ``time`` (n,) s and ``accel`` (n,) in ``units`` and return the record in m/s².

    Raises ValueError naming the field, its value and the valid range for: an unknown units flag,
    non-1-D or mismatched arrays, non-finite samples, a non-increasing or non-uniform time vector,
    a sample rate below 256 Hz, or a record shorter than the lowest band needs.
    """
    factor = units_factor(units)
    time = np.asarray(time, dtype=float)
    accel = np.asarray(accel, dtype=float)
    for name, arr in (("time", time), ("acceleration", accel)):
        if arr.ndim != 1 or arr.size < 2:
            raise ValueError(f"{name} must be a 1-D array of at least 2 samples; got shape {arr.shape}")
        bad = ~np.isfinite(arr)
        if bad.any():
            i = int(np.argmax(bad))
            raise ValueError(
                f"{name} has {int(bad.sum())} non-finite sample(s), first {name}[{i}]={arr[i]!r}; "
                "all samples must be finite"
            )
    if time.size != accel.size:
        raise ValueError(
            f"time has {time.size} samples but acceleration has {accel.size}; they must match"
        )
    fs = 1.0 / _time_step(time)
    check_sample_rate(fs)
    record = Record(accel=accel * factor, fs=fs)
    bank = design_filter_bank(fs)
    needed = bank.required_duration
    if record.duration < needed:
        raise ValueError(
            f"record duration {record.duration:.3g} s is too short for the lowest (1 Hz) band; "
            f"need at least {needed:.1f} s ({bank.settle_time.max():.1f} s filter settling + "
            f"{MIN_ANALYSIS_PERIODS:g} periods of 1 Hz analysed) at fs={fs:g} Hz"
        )
    return record
