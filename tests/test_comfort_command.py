"""``jaxtaxi comfort`` subcommand (through ``jaxtaxi.cli.main`` and ``register``/``run``), the demo hook and the figures."""

import argparse
import json

import numpy as np
import pytest
from matplotlib.figure import Figure

from jaxtaxi.cli import main
from jaxtaxi.comfort.ansi import limit_level, load_az_table
from jaxtaxi.comfort.check import check_comfort
from jaxtaxi.comfort.command import comfort_for_demo, load_input, parse_duration, run
from jaxtaxi.comfort.errors import ComfortError
from jaxtaxi.comfort.plots import plot_ansi_chart, plot_frequency_chart, plot_margins
from jaxtaxi.comfort.record import make_record
from jaxtaxi.constants import STANDARD_GRAVITY
from jaxtaxi.post.plots import spectrogram, time_history

FS = 256.0


@pytest.fixture(scope="module")
def signal():
    t = np.arange(int(40 * FS)) / FS
    az = 4.5 * np.sin(2 * np.pi * 10**0.8 * t) + 0.1 * np.random.default_rng(2).standard_normal(t.size)
    return t, az


def _run(argv):
    return main(argv)


def _pngs(folder):
    return sorted(p.name for p in folder.iterdir() if p.suffix == ".png")


def test_results_file_prints_table_and_writes_figures_atomically(tmp_path, signal, capsys):
    t, az = signal
    path = tmp_path / "run1.npz"
    np.savez(path, time=t, pilot_az=az, meta_json=json.dumps({"format_version": 1, "case": "flat spot"}), speed=np.ones_like(t))
    out = tmp_path / "figs"
    assert _run(["comfort", str(path), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "FDP (fatigue-decreased proficiency): exceeded in 6.3 Hz" in text
    assert _pngs(out) == [f"run1_comfort_{n}.png" for n in ("ansi", "frequency", "margins", "spectrogram", "time")]
    assert sorted(p.name for p in out.iterdir()) == _pngs(out)  # no temporary files left


def test_json_output_is_one_object_and_nothing_else(tmp_path, signal, capsys):
    t, az = signal
    path = tmp_path / "run2.npz"
    np.savez(path, time=t, pilot_az=az, meta_json=json.dumps({"format_version": 1, "case": "x"}))
    assert _run(["comfort", str(path), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["meta"] == {"case": "x"}
    assert len(data["bands"]) == 20
    assert data["exceeding"]["FDP"] == [6.3]
    assert data["worst"]["FDP"]["nominal_Hz"] == 6.3
    assert len(_pngs(tmp_path)) == 5  # default --out: beside the input


def test_csv_in_g_reads_the_same_record_as_si_npz(tmp_path, signal):
    t, az = signal
    csv = tmp_path / "rec.csv"
    np.savetxt(csv, np.column_stack([t, az / STANDARD_GRAVITY]), delimiter=",", header="time_s,az_g", fmt="%.12e")
    npz = tmp_path / "rec2.npz"
    np.savez(npz, time=t, acceleration=az)
    t_csv, a_csv, units_csv, _, _ = load_input(csv, units="g")
    t_npz, a_npz, units_npz, meta, _ = load_input(npz, units="m/s2")
    assert (units_csv, units_npz, meta) == ("g", "m/s2", {})
    np.testing.assert_allclose(make_record(t_csv, a_csv, "g").accel, make_record(t_npz, a_npz, "m/s2").accel, rtol=1e-11)


def test_input_errors_exit_2_with_a_message(tmp_path, signal, capsys):
    t, az = signal
    csv = tmp_path / "rec.csv"
    np.savetxt(csv, np.column_stack([t, az]), delimiter=",")
    assert _run(["comfort", str(csv)]) == 2
    assert "units of 'column_2' = None is invalid" in capsys.readouterr().err
    results = tmp_path / "res.npz"  # a format-1 jaxtaxi results file: its pilot_az is in m/s^2
    np.savez(results, time=t, pilot_az=az, meta_json=json.dumps({"format_version": 1}))
    assert _run(["comfort", str(results), "--units", "g"]) == 2
    assert "res.npz: --units = 'g' is invalid: expected 'm/s2' or omitted: the file gives pilot_az in m/s^2" in capsys.readouterr().err
    args = argparse.Namespace(input=str(csv), channel=None, units="mps", rate=None, out=None, json=False,
                              daily_exposure=None, boundary="RC")
    with pytest.raises(ComfortError, match=r"units = 'mps' is invalid: expected one of \['g', 'm/s2'\]"):
        run(args)
    assert _run(["comfort", str(tmp_path / "rec.txt"), "--units", "g"]) == 2
    assert "extension = '.txt' is invalid: expected one of ['.npz', '.mat', '.nc', '.csv']" in capsys.readouterr().err


def test_daily_exposure_and_boundary_options(tmp_path, signal, capsys):
    """--daily-exposure 8h: the 40 s record stands for 8 h a day, so the 6.3 Hz tone (3.2 m/s^2 rms
    in its band) is judged against the 8-h values; --boundary FDP makes FDP the verdict."""
    t, az = signal
    path = tmp_path / "run3.npz"
    np.savez(path, time=t, pilot_az=az, meta_json=json.dumps({"format_version": 1}))
    assert _run(["comfort", str(path), "--json", "--daily-exposure", "8h", "--boundary", "FDP"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["daily_exposure_s"] == 8 * 3600.0
    assert data["verdict_boundary"] == "FDP" and data["discomfort_bands"] == data["exceeding"]["FDP"]
    band = data["bands"][8]
    assert band["margin_time_s"]["FDP"] == pytest.approx(8 * 3600.0, rel=0.02)
    at = band["margin_time_s"]["FDP"]
    boundary = float(limit_level(load_az_table(), 8, at, "FDP"))
    assert boundary == pytest.approx(0.315, rel=0.02)  # the 8-h FDP value
    assert band["margin_dB"]["FDP"] == pytest.approx(20 * np.log10(band["margin_level_m_s2"]["FDP"] / boundary), abs=1e-9)
    assert _run(["comfort", str(path), "--out", str(tmp_path / "f")]) == 0
    text = capsys.readouterr().out
    assert "standing for a daily exposure of 40 s; verdict = RC (reduced comfort)" in text
    assert "RC (reduced comfort) [verdict]: exceeded in" in text and "e+" not in text
    assert _run(["comfort", str(path), "--daily-exposure", "2 days"]) == 2
    assert "--daily-exposure = '2 days' is invalid: expected a positive duration" in capsys.readouterr().err
    assert _run(["comfort", str(path), "--daily-exposure", "25h"]) == 2
    assert "daily exposure [s] = 90000.0 is invalid: expected (0, 86400] s" in capsys.readouterr().err


def test_parse_duration():
    assert parse_duration("45s") == 45.0 and parse_duration("90") == 90.0
    assert parse_duration("30min") == 1800.0 and parse_duration(" 2.5h ") == 9000.0 and parse_duration("1e2") == 100.0
    for bad in ("", "-5s", "0", "5 d", "h", "nan"):
        with pytest.raises(ComfortError, match=r"--daily-exposure = .* is invalid"):
            parse_duration(bad)


def test_comfort_for_demo_returns_json_ready_summary(tmp_path, signal):
    t, az = signal
    summary = comfort_for_demo(t, az, tmp_path / "demo")
    json.dumps(summary)
    assert summary["verdict_boundary"] == "RC" and summary["discomfort_bands"] == summary["exceeding"]["RC"]
    assert summary["exceeding"]["FDP"] == [6.3]
    assert set(summary["worst"]) == {"FDP", "EL", "RC"}
    assert len(summary["figures"]) == 3 and all((tmp_path / "demo" / p.split("/")[-1]).exists() for p in summary["figures"])
    assert any(p.endswith("demo_comfort_frequency.png") for p in summary["figures"])


def test_figures_are_figures(signal):
    t, az = signal
    report = check_comfort(t, az)
    ansi = plot_ansi_chart(report)
    assert isinstance(ansi, Figure) and len(ansi.axes) == 20
    chart = plot_frequency_chart(report, "FDP")
    lines = chart.axes[0].get_lines()
    table = load_az_table()
    own = next(line for line in lines if line.get_linewidth() > 2)  # the record's exposure, clamped to 1 min
    expected = [float(limit_level(table, i, report.daily_exposure, "FDP")) for i in range(20)]
    np.testing.assert_allclose(own.get_ydata(), expected)
    np.testing.assert_allclose(own.get_ydata(), [table.level(i, "FDP")[0] for i in range(20)])  # a 34 s record: 1 min
    record = next(line for line in lines if line.get_marker() == "o" and line.get_linestyle() == "-")
    np.testing.assert_allclose(record.get_ydata(), [b.rms for b in report.bands if b.rms > 0])
    assert len([line for line in lines if line.get_linewidth() == 0.9]) == table.time.size  # 1 min ... 24 h
    margins = plot_margins(report)
    assert len(margins.axes[0].patches) == 60  # 20 bands x 3 boundaries
    assert len(time_history(t, az, speed=np.linspace(0, 20, t.size)).axes) == 2
    assert isinstance(spectrogram(t, az), Figure)
