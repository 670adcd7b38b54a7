"""ISO 2631-1:1997 Wk weighting (checked against ISO 8041-1 Annex B) and the derived metrics."""

from pathlib import Path

import numpy as np
import pytest

from jaxtaxi.comfort.iso2631 import comfort_reaction, iso2631_metrics, weight_wk, wk_response

DATA = Path(__file__).resolve().parents[1] / "data" / "standards"


def test_wk_matches_iso_8041_annex_b_factors_and_phases():
    ref = np.loadtxt(DATA / "iso8041_1_annex_b_wk.csv", delimiter=",", comments="#", skiprows=5)
    w = wk_response(10.0 ** (ref[:, 0] / 10.0))
    np.testing.assert_allclose(np.abs(w), ref[:, 2], rtol=6e-4)  # 4 significant figures
    half_last_digit = 0.5 * 10.0 ** (np.floor(np.log10(np.abs(ref[:, 3]))) - 3)
    assert np.all(np.abs(np.degrees(np.angle(w)) - ref[:, 3]) <= half_last_digit + 1e-3)


def _sine(amplitude, freq, duration, fs, fade=0.0):
    """Sine with a raised-cosine fade-in of ``fade`` seconds (no broadband onset transient)."""
    t = np.arange(int(duration * fs)) / fs
    ramp = np.where(t < fade, 0.5 - 0.5 * np.cos(np.pi * t / max(fade, 1e-12)), 1.0)
    return amplitude * ramp * np.sin(2 * np.pi * freq * t)


def test_weighted_sine_rms_crest_factor_vdv_mtvv():
    """A slowly faded-in sine is weighted by the factor |Wk(f)|: a_w, VDV scale by it, CF = peak/rms."""
    fs, f, duration = 512.0, 6.0, 60.0  # whole periods in the 1 s MTVV window
    x = _sine(1.2, f, duration, fs, fade=2.0)
    wk = abs(wk_response(f))
    m = iso2631_metrics(x, fs)
    rms = np.sqrt(np.mean(x**2))
    assert m.weighted_rms == pytest.approx(wk * rms, rel=2e-3)
    assert m.crest_factor == pytest.approx(np.abs(x).max() / rms, rel=5e-3)
    assert m.mtvv == pytest.approx(1.2 * wk / np.sqrt(2), rel=2e-3)
    assert m.vdv == pytest.approx(wk * (np.sum(x**4) / fs) ** 0.25, rel=2e-3)
    assert m.basic_method_adequate
    assert m.comfort == "fairly uncomfortable / uncomfortable"  # a_w = 0.88 m/s²


def test_weighting_is_causal_up_to_band_limiting_ringing_and_linear():
    """An impulse at 20 s: the response before it is only the slight pre-ringing of truncating the
    analogue response at the Nyquist frequency (< 1 % of the peak, < 1e-4 of the energy)."""
    fs = 256.0
    x = np.zeros(int(40 * fs))
    x[int(20 * fs)] = 1.0
    y = weight_wk(x, fs)
    before = y[: int(20 * fs)]
    assert np.abs(before).max() < 0.01 * np.abs(y).max()
    assert np.sum(before**2) < 1e-4 * np.sum(y**2)
    z = np.random.default_rng(0).standard_normal(x.size)
    np.testing.assert_allclose(weight_wk(2 * x + z, fs), 2 * y + weight_wk(z, fs), atol=1e-12)


def test_short_burst_needs_the_additional_methods():
    fs = 512.0
    x = np.zeros(int(60 * fs))
    x[int(30 * fs) : int(32 * fs)] = _sine(2.0, 6.3, 2.0, fs)
    m = iso2631_metrics(x, fs)
    assert m.mtvv / m.weighted_rms > 1.5
    assert not m.basic_method_adequate


@pytest.mark.parametrize(
    "aw, expected",
    [
        (0.2, "not uncomfortable"),
        (0.315, "a little uncomfortable"),
        (0.55, "a little uncomfortable / fairly uncomfortable"),
        (1.3, "uncomfortable / very uncomfortable"),
        (2.2, "very uncomfortable / extremely uncomfortable"),
        (3.0, "extremely uncomfortable"),
    ],
)
def test_comfort_reaction_scale_of_annex_c(aw, expected):
    assert comfort_reaction(aw) == expected
