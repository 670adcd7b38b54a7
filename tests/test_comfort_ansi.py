"""ANSI S3.18-1979 boundaries and the exposure-time check on sines and broadband noise."""

from pathlib import Path

import numpy as np
import pytest

from jaxtaxi.comfort.ansi import limit_level, load_az_table
from jaxtaxi.comfort.bands import third_octave_bands
from jaxtaxi.comfort.check import check_comfort
from jaxtaxi.comfort.errors import ComfortError
from jaxtaxi.data_files import data_file

DATA = Path(__file__).resolve().parents[1] / "data" / "standards"
TIMES = np.array([60, 960, 1500, 3600, 9000, 14400, 28800, 57600, 86400], dtype=float)


def _sine(rms, freq, duration, fs):
    t = np.arange(int(round(duration * fs))) / fs
    return t, rms * np.sqrt(2.0) * np.sin(2 * np.pi * freq * t + 0.3)


def _csv_row(band):
    """FDP row of the data/standards CSV, sorted to ascending exposure time (independent parse)."""
    lines = [ln for ln in (DATA / "iso2631_1978_az_fdp.csv").read_text().splitlines() if not ln.startswith("#")]
    rows = np.loadtxt(lines[1:], delimiter=",")
    return rows[band, 1:][::-1]


def test_table_is_the_data_standards_table_with_the_standard_shape():
    table = load_az_table()
    np.testing.assert_array_equal(table.fdp, np.stack([_csv_row(b) for b in range(20)]))
    np.testing.assert_array_equal(table.time, TIMES)
    np.testing.assert_array_equal(table.nominal, third_octave_bands().nominal)
    anchors = np.array([2.8, 2.12, 1.8, 1.18, 0.71, 0.53, 0.315, 0.212, 0.14])
    for band in (6, 7, 8, 9):  # 4-8 Hz
        np.testing.assert_array_equal(table.fdp[band], anchors)
    f = table.nominal[:, None]
    shape = np.where(f < 4, np.sqrt(4 / f), np.where(f <= 8, 1.0, f / 8))
    np.testing.assert_allclose(20 * np.log10(table.fdp / (shape * anchors)), 0.0, atol=0.3)
    np.testing.assert_allclose(table.level(8, "EL"), 2 * anchors)
    np.testing.assert_allclose(table.level(8, "RC"), anchors / 3.15)


def test_bad_boundary_and_table_errors_name_what_is_wrong(tmp_path):
    with pytest.raises(ComfortError, match=r"boundary = 'XX' is invalid: expected one of \['FDP', 'EL', 'RC'\]"):
        limit_level(load_az_table(), 0, 60.0, "XX")
    text = (DATA / "iso2631_1978_az_fdp.csv").read_text()
    header = next(ln for ln in text.splitlines() if not ln.startswith("#"))
    flat = tmp_path / "flat.csv"
    flat.write_text(text.replace("\n6.3,0.14,0.212,", "\n6.3,0.212,0.212,"))  # 24 h value = 16 h value
    bad_column = tmp_path / "column.csv"
    bad_column.write_text(text.replace(header, header.replace("24h", "24d")))
    with pytest.raises(ComfortError, match=r"FDP row 6.3 Hz = .* levels falling strictly with exposure time"):
        load_az_table(flat)
    with pytest.raises(ComfortError, match=r"table column = '24d' is invalid"):
        load_az_table(bad_column)
    with pytest.raises(FileNotFoundError, match=r"data/standards/none.csv is not installed"):
        data_file("standards/none.csv")


def _loglog_row(row, exposure):
    """The boundary of a CSV row (ascending time) at ``exposure`` [s], written independently: log-log
    interpolation inside 1 min - 24 h, the end values outside (clamped, never extrapolated)."""
    at = np.clip(exposure, TIMES[0], TIMES[-1])
    return np.exp(np.interp(np.log(at), np.log(TIMES), np.log(row)))


def test_log_log_interpolation_hits_the_nodes_and_clamps_outside_the_table():
    """(Was: ... and inverts. The inverse, allowed time per level, is gone: margins are level ratios at
    the clamped exposure, so nothing needs a time read off the boundary, and above the 1-min value
    the standard gives none.)"""
    table = load_az_table()
    for band in (0, 8, 19):
        np.testing.assert_allclose(limit_level(table, band, TIMES), table.fdp[band], rtol=1e-12)
        mid = np.sqrt(TIMES[3] * TIMES[4])
        np.testing.assert_allclose(
            limit_level(table, band, mid), np.sqrt(table.fdp[band, 3] * table.fdp[band, 4]), rtol=1e-12
        )
        short = limit_level(table, band, np.array([1.0, 30.0, 59.9]))
        np.testing.assert_allclose(short, table.fdp[band, 0], rtol=1e-14)  # shorter than 1 min: the 1-min value
        np.testing.assert_allclose(limit_level(table, band, 2 * 86400.0), table.fdp[band, -1], rtol=1e-14)
        np.testing.assert_allclose(limit_level(table, band, 7200.0, "RC"), _loglog_row(_csv_row(band), 7200.0) / 3.15,
                                   rtol=1e-12)


@pytest.mark.parametrize("band", [0, 5, 8, 13, 19])
def test_sine_on_the_one_minute_fdp_boundary(band):
    """rms = 1-min FDP value, 60 s at 1024 Hz: margin 0 dB within 0.1 dB; half amplitude: -6.02 dB
    against FDP and -12.04 dB against EL (= 2 FDP), a level ratio read at the same exposure."""
    fs, centre = 1024.0, third_octave_bands().centre[band]
    row = _csv_row(band)
    t, x = _sine(row[0], centre, 60.0, fs)
    on = check_comfort(t, x).bands[band]
    assert on.margin_db["FDP"] == pytest.approx(0.0, abs=0.1)
    assert on.rms == pytest.approx(row[0], rel=1e-3)
    half = check_comfort(t, x / 2).bands[band]
    assert half.margin_db["FDP"] == pytest.approx(20 * np.log10(0.5), abs=0.1)
    assert half.margin_db["EL"] == pytest.approx(20 * np.log10(0.25), abs=0.1)
    assert half.margin_time["FDP"] == pytest.approx(60.0, rel=0.02)


def test_steady_sine_margins_in_db_against_a_hand_calculation():
    """A 10-minute sine of 0.315 m/s^2 rms at 6.3 Hz (the 8-h FDP value): its exposure is the record
    (10 min), or the declared daily exposure; margin = 20 log10(0.315 / L(T)) with L read off the
    CSV here, T clamped to 1 min - 24 h."""
    fs = 256.0
    t, x = _sine(0.315, third_octave_bands().centre[8], 600.0, fs)
    row = _csv_row(8)
    for daily, expected_time in ((None, 600.0), (8 * 3600.0, 8 * 3600.0), (30.0, 60.0), (86400.0, 86400.0)):
        band = check_comfort(t, x, daily_exposure=daily).bands[8]
        for key, factor in (("FDP", 1.0), ("EL", 2.0), ("RC", 1 / 3.15)):
            hand = 20 * np.log10(0.315 / (factor * _loglog_row(row, expected_time)))
            assert band.margin_db[key] == pytest.approx(hand, abs=0.05), (daily, key)
            assert band.rms_margin_db[key] == pytest.approx(hand, abs=0.01), (daily, key)
        assert band.margin_time["FDP"] == pytest.approx(expected_time, rel=0.01)
    eight_hours = check_comfort(t, x, daily_exposure=8 * 3600.0).bands[8]
    assert abs(eight_hours.margin_db["FDP"]) < 0.05  # on the 8-h boundary
    assert eight_hours.passes("FDP") == (eight_hours.margin_db["FDP"] <= 0.0)


@pytest.fixture(scope="module")
def noise_report():
    fs = 256.0
    t = np.arange(int(600 * fs)) / fs
    return check_comfort(t, 0.3 * np.random.default_rng(11).standard_normal(t.size), gate_db=None)


def test_broadband_noise_summed_exposure_is_close_to_the_record_length(noise_report):
    """Every cycle counted (no gate): the counting adds up to the record length. With the default
    gate the low-level cycles of the quiet bands are dropped (see test_comfort_exposure)."""
    ratio = np.array([b.total_exposure for b in noise_report.bands]) / noise_report.duration
    print("summed exposure / record length per band:", np.round(ratio, 3))
    np.testing.assert_allclose(ratio, 1.0, atol=0.10)


def test_cycle_energy_equivalent_rms_matches_band_rms_for_noise(noise_report):
    """The amplitude/sqrt(2) convention: sqrt(sum t_i a_i^2 / sum t_i) reproduces the band rms."""
    for band in noise_report.bands:
        time_at = np.diff(np.concatenate(([0.0], band.exposure)))
        equivalent = np.sqrt(np.sum(time_at * band.levels**2) / np.sum(time_at))
        assert equivalent == pytest.approx(band.rms, rel=0.06), band.nominal


def test_tone_in_the_6_3_hz_band_is_the_only_band_exceeding_fdp():
    fs = 256.0
    t, tone = _sine(2.4, third_octave_bands().centre[8], 600.0, fs)
    x = tone + 0.05 * np.random.default_rng(5).standard_normal(t.size)
    report = check_comfort(t, x)
    assert report.exceeding("FDP") == [6.3]
    assert report.worst("FDP").nominal == 6.3
    assert report.exceeding("EL") == []
    assert 6.3 in report.exceeding("RC")
