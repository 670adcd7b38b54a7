"""ANSI S3.18-1979 / ISO 2631-1978 a_z boundaries and the exposure-time comparison.

Boundaries (rms acceleration per one-third-octave band, m/s²): fatigue-decreased proficiency (FDP,
Table 1, exposure 1 min … 24 h), exposure limit EL = 2 × FDP and reduced comfort RC = FDP / 3.15.
Between tabulated times the boundary is interpolated linearly in log(level)–log(time). It is never
extrapolated: an exposure shorter than 1 minute is read at the 1-minute value (the standard gives
no boundary below 1 min; the boundaries rise as exposures shorten, so this is conservative) and
one longer than 24 hours at the 24-hour value. "Discomfort" means exceeding the reduced-comfort
boundary (`DISCOMFORT_BOUNDARY`) unless another is chosen.

Amplitude vs rms convention: a rainflow cycle of amplitude A (half its range) in a band is treated
as a stretch of sinusoid, whose rms is A/√2, and it is this rms-equivalent level that is compared
with the rms limits. A steady sine therefore gets exactly the classic rms verdict. The exposure
time at or above a level is the summed duration of the cycles at or above it (see
`jaxtaxi.comfort.check` for how long a cycle lasts), and the margin is a level ratio: the worst
20·log10(a / L(E(a))) [dB] over the levels a, L(E) the boundary at the (clamped) exposure E(a).
"""

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..data_files import data_file
from .errors import ComfortError

#: Boundary name -> (factor on the FDP table, long name).
BOUNDARIES = {
    "FDP": (1.0, "fatigue-decreased proficiency"),
    "EL": (2.0, "exposure limit"),
    "RC": (1.0 / 3.15, "reduced comfort"),
}
#: The boundary a verdict of "discomfort" refers to unless the user picks another.
DISCOMFORT_BOUNDARY = "RC"
#: The FDP a_z table shipped in ``data/standards/`` (relative to the data folder).
AZ_TABLE = "standards/iso2631_1978_az_fdp.csv"
_UNIT_SECONDS = {"h": 3600.0, "min": 60.0}


@dataclass(frozen=True)
class BoundaryTable:
    """The FDP a_z table.

    **Arguments:**

    - ``nominal``: nominal band centres [Hz], shape (20,).
    - ``time``: exposure times [s], ascending, shape (9,).
    - ``fdp``: fatigue-decreased proficiency boundary [m/s² rms], shape (20, 9).
    """

    nominal: np.ndarray
    time: np.ndarray
    fdp: np.ndarray

    def level(self, band: int, boundary: str) -> np.ndarray:
        """Boundary levels of ``band`` at `time` [m/s² rms], shape (9,)."""
        return self.fdp[band] * boundary_factor(boundary)

    def clamp(self, exposure) -> np.ndarray:
        """Exposure time(s) [s] clamped to the tabulated range 1 min … 24 h, an array of the
        shape of ``exposure`` (0-d for a scalar)."""
        return np.asarray(np.clip(np.asarray(exposure, dtype=float), self.time[0], self.time[-1]))


def boundary_factor(boundary: str) -> float:
    """Factor of ``boundary`` ("FDP", "EL" or "RC") on the FDP table."""
    if boundary not in BOUNDARIES:
        raise ComfortError("boundary", boundary, f"one of {list(BOUNDARIES)}")
    return BOUNDARIES[boundary][0]


def _seconds(label: str) -> float:
    """Exposure-time column label such as ``"2.5h"`` or ``"25min"`` in seconds [s]."""
    for unit, seconds in _UNIT_SECONDS.items():
        if label.endswith(unit):
            return float(label[: -len(unit)]) * seconds
    raise ComfortError("table column", label, "an exposure time in h or min, e.g. '2.5h' or '25min'")


@lru_cache(maxsize=1)
def load_az_table(path: Path | None = None) -> BoundaryTable:
    """Read the FDP a_z table (CSV, ``#`` comments; default the shipped `AZ_TABLE`) and sort
    its columns by ascending time."""
    path = data_file(AZ_TABLE) if path is None else path
    with open(path, encoding="utf-8") as fh:
        rows = [line.strip() for line in fh if line.strip() and not line.startswith("#")]
    header = rows[0].split(",")
    values = np.array([[float(v) for v in row.split(",")] for row in rows[1:]])
    time = np.array([_seconds(label) for label in header[1:]])
    order = np.argsort(time)
    table = BoundaryTable(nominal=values[:, 0], time=time[order], fdp=values[:, 1:][:, order])
    rising = np.any(np.diff(table.fdp, axis=1) >= 0.0, axis=1)
    if rising.any():
        band = int(np.argmax(rising))
        raise ComfortError(f"{path}: FDP row {table.nominal[band]:g} Hz", table.fdp[band],
                           "levels falling strictly with exposure time")
    return table


def _loglog(x: np.ndarray | float, xp: np.ndarray, fp: np.ndarray) -> np.ndarray:
    """Piecewise-linear interpolation of log fp over log xp at x, xp[0] <= x <= xp[-1]; an
    array of the shape of x (0-d for a scalar)."""
    lx, lxp, lfp = np.log(x), np.log(xp), np.log(fp)
    i = np.clip(np.searchsorted(lxp, lx), 1, lxp.size - 1)
    slope = (lfp[i] - lfp[i - 1]) / (lxp[i] - lxp[i - 1])
    return np.asarray(np.exp(lfp[i - 1] + slope * (lx - lxp[i - 1])))


def limit_level(table: BoundaryTable, band: int, exposure, boundary: str = "FDP") -> np.ndarray:
    """Boundary level [m/s² rms] of ``band`` for exposure time(s) ``exposure`` [s] (> 0), read
    at the exposure clamped to 1 min … 24 h (never extrapolated; see the module docstring); an
    array of the shape of ``exposure`` (0-d for a scalar)."""
    return _loglog(table.clamp(exposure), table.time, table.level(band, boundary))


def exposure_curve(amplitude: np.ndarray, duration: np.ndarray, scale: float = 1.0):
    """Cumulative exposure time at or above each distinct rms-equivalent level.

    **Arguments:**

    - ``amplitude``: rainflow cycle amplitudes (range / 2) [m/s²], shape (m,).
    - ``duration``: how long each cycle lasts [s], shape (m,) (half of it for a half cycle).
    - ``scale``: factor on every duration (daily exposure / analysed duration).

    Returns ``(levels, exposure)``: the rms-equivalent levels A/√2 [m/s²], descending, shape
    (k,), and the time spent at or above each level [s], shape (k,).
    """
    levels, inverse = np.unique(amplitude / np.sqrt(2.0), return_inverse=True)
    time_at = np.bincount(inverse, weights=duration * scale, minlength=levels.size)
    return levels[::-1], np.cumsum(time_at[::-1])


def level_margin(
    table: BoundaryTable, band: int, levels: np.ndarray, exposure: np.ndarray, boundary: str
) -> tuple[float, float, float]:
    """Worst level ratio over an exposure curve against ``boundary``.

    Returns ``(margin_db, level, time)``: max over the positive levels a of
    20·log10(a / L(E(a))) [dB] (> 0 exceeds), the level a [m/s²] where it occurs and the
    clamped exposure time [s] at which the boundary was read there; ``(-inf, 0.0, 0.0)`` when
    no cycle has a positive level.
    """
    positive = levels > 0.0
    if not positive.any():
        return -np.inf, 0.0, 0.0
    at = table.clamp(exposure[positive])
    ratio = 20.0 * np.log10(levels[positive] / limit_level(table, band, at, boundary))
    worst = int(np.argmax(ratio))
    return float(ratio[worst]), float(levels[positive][worst]), float(at[worst])
