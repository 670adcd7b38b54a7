"""One-third-octave bands and filters: IEC table, -3 dB edges, sine energy, noise vs an independent analyser."""

from pathlib import Path

import numpy as np
import pytest

from jaxtaxi.comfort.bands import band_signals, design_filter_bank, power_response, third_octave_bands

DATA = Path(__file__).resolve().parents[1] / "data" / "standards"


def test_band_table_matches_iec_61260_reference():
    bands = third_octave_bands()
    ref = np.loadtxt(DATA / "third_octave_bands_1_80Hz.csv", delimiter=",", skiprows=2, usecols=(0, 2, 3, 4))
    np.testing.assert_array_equal(bands.nominal, ref[:, 0])
    np.testing.assert_allclose(bands.centre, 10.0 ** (np.arange(20) / 10.0), rtol=1e-15)
    np.testing.assert_allclose(bands.centre, ref[:, 1], rtol=6e-5)
    np.testing.assert_allclose(bands.lower, ref[:, 2], rtol=6e-5)
    np.testing.assert_allclose(bands.upper, ref[:, 3], rtol=6e-5)
    np.testing.assert_allclose(bands.upper[:-1], bands.lower[1:], rtol=1e-14)  # contiguous
    assert bands.label(8) == "6.3 Hz"  # the paper's "5.65-7.15 Hz" range


@pytest.mark.parametrize("fs", [256.0, 1024.0, 2000.0])
def test_band_edges_are_minus_3_dB(fs):
    bands, bank = third_octave_bands(), design_filter_bank(fs)
    for b in range(20):
        gain = 10 * np.log10(power_response(bank, np.array([bands.lower[b], bands.centre[b], bands.upper[b]]))[b])
        np.testing.assert_allclose(gain[[0, 2]], -3.0103, atol=0.1)
        np.testing.assert_allclose(gain[1], 0.0, atol=0.01)


def test_sine_at_each_band_centre_keeps_95_percent_of_its_energy_in_its_band():
    fs = 1024.0
    t = np.arange(int(60 * fs)) / fs
    bands, bank = third_octave_bands(), design_filter_bank(fs)
    start = int(np.ceil(bank.settle_time.max() * fs))
    for b in range(20):
        x = np.sin(2 * np.pi * bands.centre[b] * t)
        energy = np.mean(band_signals(bank, x)[:, start:] ** 2, axis=1)
        input_energy = np.mean(x[start:] ** 2)
        assert energy[b] / energy.sum() >= 0.95, (b, energy[b] / energy.sum())
        assert energy[b] / input_energy >= 0.95, (b, energy[b] / input_energy)


def test_start_up_transient_is_gone_after_the_settle_time():
    fs = 512.0
    t = np.arange(int(60 * fs)) / fs
    bank = design_filter_bank(fs)
    y = band_signals(bank, np.sin(2 * np.pi * 1.0 * t))[0]
    settled = y[int(np.ceil(bank.settle_time[0] * fs)) :]
    np.testing.assert_allclose(np.abs(settled).max(), 1.0, atol=2e-3)


def _independent_butterworth_band_rms(x, fs):
    """Direct FFT integration of |x|² times the analytic band-pass power response
    1 / (1 + q^(2N)), q = (W² - W1 W2) / (W (W2 - W1)), on bilinear-prewarped frequencies W."""
    n = x.size
    power = np.abs(np.fft.rfft(x)) ** 2
    f = np.fft.rfftfreq(n, 1 / fs)
    one_sided = np.where((f == 0) | (f == fs / 2), 1.0, 2.0)
    w = 2 * fs * np.tan(np.pi * f[1:] / fs)
    out, brick = [], []
    for k in range(20):
        fm = 10 ** (k / 10)
        w1, w2 = (2 * fs * np.tan(np.pi * fm * 10**s / fs) for s in (-0.05, 0.05))
        h2 = np.concatenate(([0.0], 1 / (1 + ((w**2 - w1 * w2) / (w * (w2 - w1))) ** 6)))
        out.append(np.sqrt(np.sum(one_sided * h2 * power)) / n)
        inside = (f >= fm * 10**-0.05) & (f < fm * 10**0.05)
        brick.append(np.sqrt(np.sum(one_sided[inside] * power[inside])) / n)
    return np.array(out), np.array(brick)


def test_noise_band_rms_agrees_with_independent_fft_analyser():
    """Reference: direct FFT integration (written here) of the analytic order-3 Butterworth response.
    Also an ideal brick-wall analyser: the order-3 filters' noise bandwidth is (pi/6)/sin(pi/6) = 1.047
    times the nominal one, so white-noise levels sit 0.20 dB above brick-wall levels."""
    fs = 256.0
    x = np.random.default_rng(3).standard_normal(int(600 * fs))
    bank = design_filter_bank(fs)
    y = band_signals(bank, x)
    ours = np.array([np.sqrt(np.mean(y[b, int(np.ceil(bank.settle_time[b] * fs)) :] ** 2)) for b in range(20)])
    ref, brick = _independent_butterworth_band_rms(x, fs)
    err = 20 * np.log10(ours / ref)
    print("band rms vs independent FFT analyser, dB:", np.round(err, 3))
    assert np.abs(err).max() <= 0.2
    enbw = 20 * np.log10(ours / brick)[5:]  # bands with >= 1000 noise degrees of freedom
    assert abs(enbw.mean() - 10 * np.log10((np.pi / 6) / np.sin(np.pi / 6))) <= 0.05
