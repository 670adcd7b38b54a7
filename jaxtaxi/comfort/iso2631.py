"""ISO 2631-1:1997 vertical (z, seat) metrics: Wk-weighted rms, crest factor, MTVV, VDV, comfort.

The Wk weighting is the analogue transfer function of ISO 2631-1:1997 Annex A / ISO 8041-1:2017
(band limits 0.4–100 Hz, a–v transition and upward step). It is applied exactly, magnitude and
phase, in the frequency domain on a zero-padded FFT: equivalent to an analogue weighting filter
starting at rest at the first sample (up to slight pre-ringing from band-limiting at the Nyquist
frequency, < 1 % of the impulse-response peak at 256 Hz), with no bilinear warping near 100 Hz.
"""

from dataclasses import dataclass

import numpy as np
import scipy.fft

#: Wk parameters of ISO 2631-1:1997 Annex A (= ISO 8041-1:2017): frequencies Hz, quality factors.
WK = {"f1": 0.4, "f2": 100.0, "f3": 12.5, "f4": 12.5, "q4": 0.63, "f5": 2.37, "q5": 0.91,
      "f6": 3.35, "q6": 0.91}
#: Zero padding, s, after the record: the 0.4 Hz high-pass has decayed by far more than 1e-6.
PAD_SECONDS = 10.0
#: Integration time of the running rms behind MTVV (linear integration), s.
MTVV_WINDOW = 1.0
#: ISO 2631-1:1997 Annex C reactions: (name, lower, upper) weighted rms, m/s² (ranges overlap).
COMFORT_SCALE = (
    ("not uncomfortable", 0.0, 0.315),
    ("a little uncomfortable", 0.315, 0.63),
    ("fairly uncomfortable", 0.5, 1.0),
    ("uncomfortable", 0.8, 1.6),
    ("very uncomfortable", 1.25, 2.5),
    ("extremely uncomfortable", 2.0, np.inf),
)
#: Limits beyond which ISO 2631-1:1997 asks for the additional methods (MTVV, VDV) beside a_w.
CREST_FACTOR_LIMIT = 9.0
MTVV_RATIO_LIMIT = 1.5
VDV_RATIO_LIMIT = 1.75


def wk_response(freqs) -> np.ndarray:
    """Complex Wk weighting W(j2πf) at ``freqs`` [Hz], dimensionless, an array of the shape of
    ``freqs`` (0-d for a scalar)."""
    s = 2j * np.pi * np.asarray(freqs, dtype=float)
    w1, w2, w3, w4, w5, w6 = (2 * np.pi * WK[k] for k in ("f1", "f2", "f3", "f4", "f5", "f6"))
    high_pass = s**2 / (s**2 + np.sqrt(2.0) * w1 * s + w1**2)
    low_pass = w2**2 / (s**2 + np.sqrt(2.0) * w2 * s + w2**2)
    transition = (1 + s / w3) / (1 + s / (WK["q4"] * w4) + (s / w4) ** 2)
    step = (s**2 + w5 * s / WK["q5"] + w5**2) / (s**2 + w6 * s / WK["q6"] + w6**2)
    return np.asarray(high_pass * low_pass * transition * step)


def weight_wk(accel: np.ndarray, fs: float) -> np.ndarray:
    """Wk-weighted acceleration [m/s²], shape (n,), of ``accel`` [m/s²], shape (n,), sampled at
    ``fs`` [Hz]."""
    n = accel.size
    n_fft = scipy.fft.next_fast_len(n + int(np.ceil(PAD_SECONDS * fs)), real=True)
    spectrum = scipy.fft.rfft(accel, n_fft) * wk_response(scipy.fft.rfftfreq(n_fft, 1.0 / fs))
    return scipy.fft.irfft(spectrum, n_fft)[:n]


def comfort_reaction(weighted_rms: float) -> str:
    """Likely reaction(s) of ISO 2631-1:1997 Annex C at ``weighted_rms`` [m/s²], joined by " / "."""
    names = [name for name, lo, hi in COMFORT_SCALE if lo <= weighted_rms < hi]
    return " / ".join(names)


@dataclass(frozen=True)
class Iso2631Metrics:
    """ISO 2631-1:1997 z-axis seat metrics (k_z = 1). Ratios are NaN for an all-zero record.

    **Arguments:**

    - ``weighted_rms``: a_w, Wk-weighted rms over the record [m/s²].
    - ``crest_factor``: peak |a_w(t)| / a_w.
    - ``mtvv``: maximum transient vibration value, max 1 s running rms [m/s²].
    - ``vdv``: vibration dose value (∫ a_w⁴ dt)^¼ [m/s^1.75].
    - ``comfort``: Annex C likely reaction(s) at a_w.
    - ``basic_method_adequate``: crest factor ≤ 9, MTVV/a_w ≤ 1.5 and VDV/(a_w T^¼) ≤ 1.75.
    """

    weighted_rms: float
    crest_factor: float
    mtvv: float
    vdv: float
    comfort: str
    basic_method_adequate: bool


def running_rms_max(weighted: np.ndarray, fs: float, window: float = MTVV_WINDOW) -> float:
    """Largest rms [m/s²] over any ``window``-second stretch (linear integration)."""
    m = max(1, int(round(window * fs)))
    energy = np.concatenate(([0.0], np.cumsum(weighted**2)))
    return float(np.sqrt(np.max(energy[m:] - energy[:-m]) / m))


def iso2631_metrics(accel: np.ndarray, fs: float) -> Iso2631Metrics:
    """ISO 2631-1:1997 metrics of the vertical seat acceleration ``accel`` [m/s²], shape (n,), at
    ``fs`` [Hz]."""
    weighted = weight_wk(accel, fs)
    duration = accel.size / fs
    aw = float(np.sqrt(np.mean(weighted**2)))
    mtvv = running_rms_max(weighted, fs)
    vdv = float(np.sum(weighted**4) / fs) ** 0.25
    if aw > 0.0:
        crest = float(np.max(np.abs(weighted)) / aw)
        adequate = (
            crest <= CREST_FACTOR_LIMIT
            and mtvv / aw <= MTVV_RATIO_LIMIT
            and vdv / (aw * duration**0.25) <= VDV_RATIO_LIMIT
        )
    else:
        crest, adequate = float("nan"), True
    return Iso2631Metrics(aw, crest, mtvv, vdv, comfort_reaction(aw), adequate)
