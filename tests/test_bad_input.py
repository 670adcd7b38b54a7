"""Bad input, class by class, through every command and the Python API (issue 13).

Each command-line case runs ``jaxtaxi.cli.main`` in-process and asserts the error contract:
the exit code, one ``error:`` line on stderr naming the input, the field or row, the value and
the valid range, and no traceback. Most cases fail before any compilation; none integrates.
"""

from __future__ import annotations

import json
import shutil
import warnings

import numpy as np
import pytest
from helpers import replace_runway

import jaxtaxi as jt
from jaxtaxi.cli import main
from jaxtaxi.config import ConfigError, example_case_path, load_case
from jaxtaxi.constants import STANDARD_GRAVITY as G
from jaxtaxi.errors import ParameterError

DATA = example_case_path().parent
FS = 256.0


@pytest.fixture
def work(tmp_path, monkeypatch):
    """A folder holding copies of the example case, its modes file and its deck (cwd there)."""
    for name in ("gbj18.toml", "gbj18_modes.toml", "gbj18_fe.toml", "gbj18.bdf"):
        shutil.copy(DATA / name, tmp_path / name)
    monkeypatch.chdir(tmp_path)
    return tmp_path


def edited(folder, old: str, new: str, source: str = "gbj18.toml", name: str = "case.toml") -> str:
    """A copy of ``source`` in ``folder`` with its first ``old`` replaced by ``new``."""
    text = (folder / source).read_text()
    assert old in text, old
    (folder / name).write_text(text.replace(old, new, 1))
    return str(folder / name)


def simulate(case: str, *extra: str) -> list[str]:
    return ["simulate", case, "--speed", "18", "--duration", "1", "--out", "run.npz", *extra]


def record_csv(folder, accel, name="rec.csv", units="m/s^2") -> str:
    t = np.arange(accel.size) / FS
    path = folder / name
    rows = "\n".join(f"{a!r},{b!r}" for a, b in zip(t.tolist(), accel.tolist()))
    path.write_text(f"time [s],az [{units}]\n{rows}\n")
    return str(path)


def tone(amplitude=1.0, seconds=32.0, offset=0.0):
    t = np.arange(int(seconds * FS)) / FS
    return offset + amplitude * np.sin(2 * np.pi * 6.3 * t)


def profile_csv(folder, elevation, header="distance [m], elevation [m]", spacing=0.25, name="profile.csv") -> str:
    rows = "\n".join(f"{k * spacing!r},{float(z)!r}" for k, z in enumerate(elevation))
    (folder / name).write_text((header + "\n" if header else "") + rows + "\n")
    return name


def runway_case(folder, csv_name: str = "", extra: str = "", body: str | None = None) -> str:
    """A copy of gbj18.toml in ``folder`` on the profile ``csv_name`` (or the ``[runway]`` ``body``)."""
    body = f'type = "profile"\nfile = "{csv_name}"{extra}' if body is None else body
    (folder / "case.toml").write_text(replace_runway((folder / "gbj18.toml").read_text(), body))
    return str(folder / "case.toml")


def flat_case(folder) -> str:
    """gbj18.toml on a level runway as long as any run (the budget checks come before the runway's)."""
    return runway_case(folder, body='type = "flat"')


def deck(folder, old: str, new: str) -> str:
    return edited(folder, old, new, source="gbj18.bdf", name="deck.bdf")


def single_spring_case(folder) -> str:
    """The example with single-spring tires (stiffened to carry the same loads)."""
    text = (folder / "gbj18.toml").read_text().replace("n_springs = 51", "n_springs = 1")
    text = text.replace("spring_stiffness = 8.4e4", "spring_stiffness = 1.0e6").replace("spring_stiffness = 8.9e4", "spring_stiffness = 2.5e6")
    (folder / "single.toml").write_text(text)
    return str(folder / "single.toml")


# Each case: (id, argv builder (folder -> argv), expected exit code, fragments of the error line)
CASES = [
    # ---- case files: types are checked, never coerced
    ("mass-text", lambda w: simulate(edited(w, "mass = 17180.0", 'mass = "heavy"')), 2,
     ["aircraft.mass = 'heavy'", "(0, inf) kg", "not text"]),
    ("gravity-text", lambda w: simulate(edited(w, 'pilot_station = "pilot"', 'pilot_station = "pilot"\ngravity = "9.81"')), 2,
     ["aircraft.gravity = '9.81'", "m/s^2", "not text"]),
    ("inertia-list", lambda w: simulate(edited(w, "roll_inertia = 1.50e5", "roll_inertia = [1.50e5]")), 2,
     ["aircraft.roll_inertia = [150000.0]", "not a list"]),
    ("mass-boolean", lambda w: simulate(edited(w, "mass = 17180.0", "mass = true")), 2,
     ["aircraft.mass = True", "not a boolean"]),
    ("gravity-nan", lambda w: simulate(edited(w, 'pilot_station = "pilot"', 'pilot_station = "pilot"\ngravity = nan')), 2,
     ["aircraft.gravity = nan", "finite"]),
    ("pilot-station-number", lambda w: simulate(edited(w, 'pilot_station = "pilot"', "pilot_station = 3")), 2,
     ["aircraft.pilot_station = 3", "a non-empty string"]),
    ("modes-file-number", lambda w: simulate(edited(w, 'file = "gbj18_modes.toml"', "file = 42")), 2,
     ["modes.file = 42", "a modes TOML file name", "not int"]),
    ("modes-file-missing", lambda w: simulate(edited(w, 'file = "gbj18_modes.toml"', 'file = "nope.toml"')), 2,
     ["nope.toml", "an existing TOML file"]),
    ("station-z-nan", lambda w: simulate(edited(w, "pilot = [9.30, -0.45, 0.30]", "pilot = [9.30, -0.45, nan]")), 2,
     ["stations.pilot", "nan", "three finite numbers"]),
    ("station-two-numbers", lambda w: simulate(edited(w, "mid_cabin = [2.00, 0.0, 0.20]", "mid_cabin = [2.00, 0.0]")), 2,
     ["stations.mid_cabin = [2.0, 0.0]", "[x, y, z]"]),
    ("strut-pressure-text", lambda w: simulate(edited(w, "extended_pressure = 1.54e6", 'extended_pressure = "1.54e6"')), 2,
     ["gears.nose.strut.extended_pressure = '1.54e6'", "a number"]),
    ("tire-radius-text-in-list", lambda w: simulate(edited(w, "radius = 0.300", 'radius = [0.300, "0.300"]')), 2,
     ["gears.nose.tire.radius = '0.300'", "not text"]),
    ("tire-list-length", lambda w: simulate(edited(w, "flat_spot_phase = [0.7, 3.0]", "flat_spot_phase = [0.7, 3.0, 1.0]")), 2,
     ["gears.nose.tire.flat_spot_phase = [0.7, 3.0, 1.0]", "a list of 2 (one per wheel)"]),
    ("springs-float", lambda w: simulate(edited(w, "n_springs = 51", "n_springs = 51.0")), 2,
     ["gears.nose.tire.n_springs = 51.0", "an integer"]),
    ("axle-mass-text", lambda w: simulate(edited(w, "axle_mass = 40.0", 'axle_mass = "40"')), 2,
     ["gears.nose.axle_mass = '40'", "kg", "not text"]),
    ("wheel-offsets-text", lambda w: simulate(edited(w, "wheel_offsets = [-0.09, 0.09]", 'wheel_offsets = "wide"')), 2,
     ["gears.nose.wheel_offsets = 'wide'", "lateral offsets [m]"]),
    ("attachment-number", lambda w: simulate(edited(w, 'attachment = "nose_gear"', "attachment = 7")), 2,
     ["gears.nose.attachment = 7", "a station name"]),
    ("unknown-key", lambda w: simulate(edited(w, "axle_mass = 40.0", "axle_mass = 40.0\naxel_mass = 40.0")), 2,
     ["gears.nose.axel_mass = 40.0", "known keys"]),
    ("negative-axle-mass", lambda w: simulate(edited(w, "axle_mass = 40.0", "axle_mass = -40.0")), 2,
     ["gears.nose.axle_mass = -40.0", "(0, inf)"]),
    ("malformed-toml", lambda w: simulate(edited(w, "mass = 17180.0", "mass = = 17180.0")), 2,
     ["malformed TOML", "valid TOML"]),
    ("case-missing", lambda w: simulate("missing.toml"), 2, ["missing.toml", "an existing TOML file"]),
    ("mode-frequency-text", lambda w: simulate(edited(w, "frequency = 4.5", 'frequency = "4.5"', source="gbj18_modes.toml",
                                                      name="gbj18_modes.toml") and "gbj18.toml"), 2,
     ["modes.mode[0].frequency = '4.5'", "Hz", "not text"]),
    ("mode-damping-list", lambda w: simulate(edited(w, "damping = 0.20", "damping = [0.20]", source="gbj18_modes.toml",
                                                    name="gbj18_modes.toml") and "gbj18.toml"), 2,
     ["modes.mode[0].damping = [0.2]", "of critical damping", "not a list"]),
    ("mode-shape-nan", lambda w: simulate(edited(w, "pilot = [0, 0, -0.08]", "pilot = [0, 0, nan]", source="gbj18_modes.toml",
                                                 name="gbj18_modes.toml") and "gbj18.toml"), 2,
     ["modes.mode[0].shape.pilot", "nan", "finite numbers"]),
    ("mode-generalized-mass-text", lambda w: simulate(edited(w, "generalized_mass = 600.0", 'generalized_mass = "600"',
                                                             source="gbj18_modes.toml", name="gbj18_modes.toml") and "gbj18.toml"), 2,
     ["modes.mode[0].generalized_mass = '600'", "kg"]),
    ("deck-name-number", lambda w: simulate(edited(w, 'bdf = "gbj18.bdf"', "bdf = 42", source="gbj18_fe.toml")), 2,
     ["modes.bdf = 42", "a Nastran deck file name"]),
    ("deck-n-modes-text", lambda w: simulate(edited(w, "n_modes = 50", 'n_modes = "50"', source="gbj18_fe.toml")), 2,
     ["modes.n_modes = '50'", "integers >= 1"]),
    ("deck-n-modes-zero", lambda w: simulate(edited(w, "n_modes = 50", "n_modes = 0", source="gbj18_fe.toml")), 2,
     ["modes.n_modes = 0", "integers >= 1"]),
    ("deck-damping-text", lambda w: simulate(edited(w, "damping = [[4.0, 0.04]", 'damping = [["4.0", 0.04]', source="gbj18_fe.toml")), 2,
     ["modes.damping", "bands [[upper_hz, ratio], ...]"]),
    # ---- physical sanity at set-up
    ("strut-pressure-kpa", lambda w: simulate(edited(w, "extended_pressure = 2.75e6", "extended_pressure = 1e4")), 2,
     ["gears.main_left.strut.extended_pressure = 10000.0", "bottoming stop", "kPa or bar"]),
    ("tire-stiffness-n-per-mm", lambda w: simulate(edited(w, "spring_stiffness = 8.9e4", "spring_stiffness = 89.0")), 2,
     ["gears.main_left.tire.spring_stiffness (wheel 1) = 89.0", "bottoms on the rim", "N/mm"]),
    ("flat-spot-into-rim", lambda w: simulate(edited(w, "flat_spot_depth = 0.040", "flat_spot_depth = 0.2")), 2,
     ["gears.main_left.tire.flat_spot_depth (wheel 1) = 0.2", "rim", "Millimetres given as metres"]),
    ("flat-spot-deeper-than-radius", lambda w: simulate(edited(w, "flat_spot_depth = 0.040", "flat_spot_depth = 40.0")), 2,
     ["gears.main_left.tire.flat_spot_depth = 40.0", "[0, 0.515)"]),
    ("cg-outside-gears", lambda w: simulate(edited(w, "nose_gear = [7.826, 0.0, -1.00]", "nose_gear = [-0.5, 0.0, -1.00]")), 2,
     ["static load [N]", "CG", "inside the polygon"]),
    # ---- runway profiles (one reader: jaxtaxi.runway.files.read_profile)
    ("runway-nan-row", lambda w: simulate(runway_case(w, profile_csv(w, [0.0] * 5 + [float("nan")] + [0.0] * 20000))), 2,
     ["profile.csv:7 elevation = nan", "finite numbers"]),
    ("runway-mm-as-m", lambda w: simulate(runway_case(w, profile_csv(w, 5.0 * np.sin(np.arange(20000.0)), header=""))), 2,
     ["elevation slope (lines", "<= 1 m/m", "mm or inches"]),
    ("runway-type-number", lambda w: simulate(edited(w, 'type = "preset"', "type = 5")), 2,
     ["runway.type = 5", "'flat', 'preset' or 'profile'"]),
    ("runway-file-missing", lambda w: simulate(runway_case(w, "nope.csv")), 2, ["runway.file", "nope.csv", "an existing profile CSV"]),
    ("runway-too-short", lambda w: simulate(runway_case(w, profile_csv(w, [0.0] * 40))), 2,
     ["runway = ", "a profile covering at least", "never extrapolates"]),
    # ---- command line options
    ("speed-negative", lambda w: ["simulate", "gbj18.toml", "--speed", "-5", "--duration", "1"], 2,
     ["argument --speed: -5.0 is invalid: expected (0, inf)"]),
    ("speed-text", lambda w: ["simulate", "gbj18.toml", "--speed", "fast", "--duration", "1"], 2,
     ["argument --speed: 'fast' is invalid: expected a number"]),
    ("duration-zero", lambda w: ["simulate", "gbj18.toml", "--speed", "18", "--duration", "0"], 2,
     ["argument --duration: 0.0 is invalid: expected (0, inf)"]),
    ("duration-inf", lambda w: ["simulate", "gbj18.toml", "--speed", "18", "--duration", "inf"], 2,
     ["argument --duration: 'inf' is invalid: expected a finite number"]),
    ("ramp-nan", lambda w: ["simulate", "gbj18.toml", "--ramp", "10", "nan", "--duration", "1"], 2,
     ["argument --ramp: 'nan' is invalid"]),
    ("output-rate-low", lambda w: ["simulate", "gbj18.toml", "--speed", "18", "--duration", "1", "--output-rate", "100"], 2,
     ["argument --output-rate: 100.0 is invalid: expected [256, inf) Hz"]),
    ("unknown-option", lambda w: ["simulate", "gbj18.toml", "--speed", "18", "--duration", "1", "--sped", "3"], 2,
     ["unrecognized arguments: --sped 3"]),
    ("unknown-command", lambda w: ["simulte", "gbj18.toml"], 2, ["invalid choice: 'simulte'"]),
    # ---- resolution, stability and cost, before any compilation
    ("speed-unresolved", lambda w: ["simulate", "gbj18.toml", "--speed", "2000", "--duration", "1", "--out", "r.npz"], 2,
     ["speed = 2000.0", "springs per step", "--auto-step"]),
    ("flat-spot-unresolved", lambda w: ["simulate", single_spring_case(w), "--speed", "100", "--duration", "1", "--out", "r.npz"], 2,
     ["speed = 100.0", "flat spot of the nose tires passes in", "--auto-step"]),
    ("stiff-mode", lambda w: simulate(edited(w, "frequency = 4.5", "frequency = 4000.0", source="gbj18_modes.toml",
                                             name="gbj18_modes.toml") and "gbj18.toml"), 2,
     ["airframe mode 'wing 1st symmetric bending' frequency [Hz] = 4000.0", "omega*dt", "quasi_static_above"]),
    ("duration-hours", lambda w: ["simulate", flat_case(w), "--speed", "18", "--duration", "1e5", "--output-rate", "256",
                                  "--out", "r.npz"], 2,
     ["duration = 100000.0", "h wall on a 2-core CPU", "the limit is 2 h", "--max-hours"]),
    ("duration-memory", lambda w: ["simulate", flat_case(w), "--speed", "18", "--duration", "1e9", "--out", "r.npz"], 2,
     ["duration = 1000000000.0", "GB needed for 1.02e+12 output samples", "fit in memory"]),
    # ---- output paths, checked before any work
    ("out-is-folder", lambda w: ["simulate", "gbj18.toml", "--speed", "18", "--duration", "1", "--out", str(w)], 2,
     ["--out = ", "a file name, not a folder"]),
    ("out-folder-missing", lambda w: ["simulate", "gbj18.toml", "--speed", "18", "--duration", "1", "--out", "no/such/run.npz"], 2,
     ["--out = 'no/such/run.npz'", "an existing folder", "does not exist"]),
    ("out-extension", lambda w: ["simulate", "gbj18.toml", "--speed", "18", "--duration", "1", "--out", "run.xlsx"], 2,
     ["run.xlsx: extension = '.xlsx'", "['.npz', '.mat', '.nc', '.csv']"]),
    # ---- jaxtaxi modes
    ("n-modes-zero", lambda w: ["modes", "gbj18.bdf", "--n-modes", "0", "--no-plots"], 2,
     ["argument --n-modes: 0 is invalid: expected integers >= 1"]),
    ("rigid-below-negative", lambda w: ["modes", "gbj18.bdf", "--rigid-below", "-1"], 2,
     ["argument --rigid-below: -1.0 is invalid: expected [0, inf)"]),
    ("deck-missing", lambda w: ["modes", "nope.bdf", "--no-plots"], 2, ["nope.bdf does not exist"]),
    ("deck-duplicate-grid", lambda w: ["modes", deck(w, "GRID,126,,-9.6,0.,0.", "GRID,126,,-9.6,0.,0.\nGRID,126,,-9.7,0.,0."),
                                       "--no-plots"], 2,
     ["duplicate GRID 126", "'GRID 126 -9.6 0. 0.'", "unique"]),
    ("deck-binary", lambda w: ["modes", str((w / "bin.bdf").write_bytes(bytes(range(256)) * 8) and w / "bin.bdf"), "--no-plots"], 2,
     ["bin.bdf is a binary file", "not a Nastran bulk data deck"]),
    ("deck-disconnected-mass", lambda w: ["modes", deck(w, "ENDDATA", "GRID,9999,,3.,0.,5.\nCONM2,9999,9999,,100.\nENDDATA"),
                                          "--no-plots"], 2,
     ["grid 9999 carries mass (up to 100", "not connected to the structure", "missing element"]),
    ("deck-crod-hinge", lambda w: ["modes", deck(w, "RBE2,905,801,123456,106", "CROD,950,950,801,106\nPROD,950,1,0.01"),
                                   "--no-plots"], 2,
     ["station 'nose_gear' (grid 801)", "grid 801 T1", "a CROD carries axial load only"]),
    ("modes-out-is-file", lambda w: ["modes", "gbj18.bdf", "--out", "gbj18.toml"], 2, ["--out = 'gbj18.toml'", "a folder (this is a file)"]),
    # ---- jaxtaxi comfort
    ("record-with-gravity", lambda w: ["comfort", record_csv(w, tone(0.5, offset=G))], 2,
     ["acceleration mean [m/s2] = 9.80", "relative to the 1 g static state", "gravity included"]),
    ("record-constant-1g", lambda w: ["comfort", record_csv(w, np.full(int(32 * FS), 1.0), units="g")], 2,
     ["acceleration mean [g] = 1.0", "relative to the 1 g static state"]),
    ("record-1e300", lambda w: ["comfort", record_csv(w, 1e300 * np.where(np.arange(int(32 * FS)) % 2, 1.0, -1.0))], 2,
     ["acceleration peak [m/s2] = 1e+300", "50 g", "corrupt"]),
    ("record-si-declared-g", lambda w: ["comfort", record_csv(w, tone(50.0), units="g")], 2,
     ["acceleration Wk-weighted rms [g]", "m/s^2 declared as g", "--units m/s2"]),
    ("record-nan", lambda w: ["comfort", record_csv(w, np.where(np.arange(int(32 * FS)) == 7, np.nan, tone()))], 2,
     ["acceleration[7] = nan", "finite samples"]),
    ("record-too-short", lambda w: ["comfort", record_csv(w, tone(seconds=5.0))], 2, ["record duration [s]", ">= 31.2 s"]),
    ("record-rate-low", lambda w: ["comfort", record_csv(w, tone()), "--rate", "100"], 2,
     ["argument --rate: 100.0 is invalid: expected [256, inf) Hz"]),
    ("record-units-unknown", lambda w: ["comfort", record_csv(w, tone()), "--units", "furlong"], 2,
     ["argument --units: invalid choice: 'furlong'"]),
    ("record-foreign-npz-no-units", lambda w: ["comfort", foreign_npz(w)], 2,
     ["units of 'pilot_az' = None", "--units m/s2 or --units g"]),
    ("record-truncated-npz", lambda w: ["comfort", truncated_npz(w)], 2, ["cut.npz: file", "truncated or corrupt"]),
    ("comfort-out-is-file", lambda w: ["comfort", record_csv(w, tone()), "--out", "gbj18.toml"], 2,
     ["--out = 'gbj18.toml'", "a folder (this is a file)"]),
    # ---- jaxtaxi convert and runway
    ("convert-into-folder", lambda w: ["convert", record_csv(w, tone()), str(w)], 2, ["OUTPUT = ", "a file name, not a folder"]),
    ("convert-truncated-mat", lambda w: ["convert", truncated_mat(w), "x.npz"], 2, ["cut.mat: file", "truncated or corrupt"]),
    ("convert-extension", lambda w: ["convert", record_csv(w, tone()), "x.xlsx"], 2, ["extension = '.xlsx'"]),
    ("runway-length-negative", lambda w: ["runway", "--preset", "iso-c", "--length", "-1"], 2,
     ["argument --length: -1.0 is invalid: expected (0, inf)"]),
    ("runway-load-nan", lambda w: ["runway", "--load", profile_csv(w, [0.0, 0.0, float("nan"), 0.0]), "--out", "o.csv"], 2,
     ["profile.csv:4 elevation = nan"]),
    ("runway-load-mm-as-m", lambda w: ["runway", "--load", profile_csv(w, [0.0, 12.0, -7.0, 3.0]), "--out", "o.csv"], 2,
     ["elevation slope (lines 3-4) = 76.0", "mm or inches"]),
    ("runway-out-folder-missing", lambda w: ["runway", "--preset", "iso-c", "--out", "no/such/r.csv"], 2,
     ["--out = 'no/such/r.csv'", "does not exist"]),
]


def foreign_npz(folder) -> str:
    """Another tool's .npz: pilot_az in g under jaxtaxi's channel name, no metadata."""
    path = folder / "foreign.npz"
    np.savez(path, time=np.arange(int(32 * FS)) / FS, pilot_az=tone(4.5 / G))
    return str(path)


def truncated_npz(folder) -> str:
    whole = folder / "whole.npz"
    np.savez(whole, time=np.arange(int(32 * FS)) / FS, pilot_az=tone())
    data = whole.read_bytes()
    (folder / "cut.npz").write_bytes(data[: len(data) // 2])
    return str(folder / "cut.npz")


def truncated_mat(folder) -> str:
    import scipy.io

    scipy.io.savemat(folder / "whole.mat", {"t": np.arange(int(32 * FS)) / FS, "az": tone()})
    data = (folder / "whole.mat").read_bytes()
    (folder / "cut.mat").write_bytes(data[: len(data) // 3])
    return str(folder / "cut.mat")


def _error_line(err: str) -> str:
    lines = [line for line in err.splitlines() if ": error: " in line]
    assert len(lines) == 1, err
    return lines[0]


@pytest.mark.parametrize("build, code, fragments", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_command_line_error_contract(work, capsys, build, code, fragments):
    from jaxtaxi.solver.equilibrium import TRACE_COUNTS as EQUILIBRIUM_TRACES
    from jaxtaxi.solver.integrate import TRACE_COUNTS as SEGMENT_TRACES

    argv = build(work)
    traces = (EQUILIBRIUM_TRACES["equilibrium"], SEGMENT_TRACES["segment"])
    assert main(argv) == code
    assert (EQUILIBRIUM_TRACES["equilibrium"], SEGMENT_TRACES["segment"]) == traces  # refused before any compilation
    out, err = capsys.readouterr()
    line = _error_line(err)
    assert line.startswith(f"jaxtaxi {argv[0]}: error: ") or line.startswith("jaxtaxi: error: ") or "simulte" in argv
    for fragment in fragments:
        assert fragment in line, (fragment, line)
    assert "Traceback" not in err and out == ""


def _strict(text: str):
    def refuse(constant):
        raise ValueError(f"non-standard JSON constant {constant}")

    return json.loads(text, parse_constant=refuse)


JSON_CASES = ["mass-text", "speed-negative", "strut-pressure-kpa", "deck-duplicate-grid", "record-1e300",
              "duration-memory", "out-is-folder", "runway-nan-row", "n-modes-zero"]


@pytest.mark.parametrize("name", JSON_CASES)
def test_json_error_object_is_the_only_stdout(work, capsys, name):
    build, code, fragments = next(c[1:] for c in CASES if c[0] == name)
    argv = build(work) + ["--json"]
    assert main(argv) == code
    out, err = capsys.readouterr()
    error = _strict(out)["error"]
    assert out.count("\n") == 1 and set(error) == {"kind", "message", "where"}
    assert error["kind"] in ("input", "usage") and all(f in error["message"] for f in fragments)
    assert error["message"] in err and "Traceback" not in err


def test_the_where_of_a_json_error_names_the_field(work, capsys):
    assert main(simulate(edited(work, "mass = 17180.0", 'mass = "heavy"'), "--json")) == 2
    assert _strict(capsys.readouterr().out)["error"]["where"] == "aircraft.mass"


def test_a_foreign_npz_in_g_is_read_in_g_when_declared(work, capsys):
    """The audit's silent flip: pilot_az in g without metadata was taken as m/s^2 (and --units g refused)."""
    path = foreign_npz(work)
    assert main(["comfort", path, "--units", "g", "--json", "--out", "figs"]) == 0
    in_g = _strict(capsys.readouterr().out)
    np.savez(work / "si.npz", time=np.arange(int(32 * FS)) / FS, acceleration=tone(4.5 / G) * G)
    assert main(["comfort", str(work / "si.npz"), "--units", "m/s2", "--json", "--out", "figs"]) == 0
    in_si = _strict(capsys.readouterr().out)
    assert main(["comfort", path, "--units", "m/s2", "--json", "--out", "figs"]) == 0  # the audit's misreading
    misread = _strict(capsys.readouterr().out)
    assert in_g["exceeding"] == in_si["exceeding"] and 6.3 in in_g["exceeding"]["FDP"]
    assert misread["exceeding"]["FDP"] == []


def test_a_profile_written_by_jaxtaxi_runway_is_a_case_runway(work, capsys):
    assert main(["runway", "--preset", "iso-a", "--length", "400", "--spacing", "0.25", "--shortest", "1", "--out", "rw.csv"]) == 0
    capsys.readouterr()
    case = load_case(runway_case(work, "rw.csv"))
    written = jt.runway.read_profile(work / "rw.csv").track
    assert float(case.runway.end - case.runway.start) == pytest.approx(400.0)
    assert np.array_equal(np.asarray(case.runway.elevation), np.asarray(written.elevation))


def test_a_headerless_case_profile_is_in_metres_unless_its_units_say(work):
    name = profile_csv(work, 0.004 * np.sin(np.arange(4000.0) / 9), header="")
    in_m = load_case(runway_case(work, name)).runway
    in_mm = load_case(runway_case(work, profile_csv(work, 4.0 * np.sin(np.arange(4000.0) / 9), header="", name="mm.csv"),
                                  '\nunits = ["m", "mm"]')).runway
    np.testing.assert_allclose(np.asarray(in_mm.elevation), np.asarray(in_m.elevation), rtol=1e-12)


# ---- the Python API: the same checks where the values enter


def test_api_airframe_refuses_a_nan_mode_shape():
    shapes = np.zeros((2, 3, 1))
    shapes[1, 2, 0] = np.nan
    with pytest.raises(ParameterError, match=r"elastic_shapes\[b, z, mode 1\] = nan is invalid: expected finite"):
        jt.Airframe(mass=1e4, roll_inertia=1e5, pitch_inertia=1e5, station_names=("a", "b"),
                    station_xyz=np.zeros((2, 3)), elastic_frequency=[5.0], elastic_damping=[0.02], elastic_shapes=shapes)


def test_api_simulate_refuses_an_unresolved_speed_before_compiling():
    from helpers import example_model

    model = example_model()
    man = jt.Maneuver.constant(300.0, 0.5)
    with pytest.raises(ParameterError, match=r"speed = 300.0 is invalid: expected <= 42.\d m/s"):
        jt.simulate(model, jt.Runway.flat_for(model, man), man)


def test_api_load_case_refuses_text_numbers(work):
    with pytest.raises(ConfigError, match=r"gears.main_left.leg.stiffness = '1.3e6' is invalid"):
        load_case(edited(work, "stiffness = 1.3e6", 'stiffness = "1.3e6"'))


def test_api_comfort_refuses_a_record_holding_gravity():
    from jaxtaxi.comfort import check_comfort
    from jaxtaxi.comfort.errors import ComfortError

    t = np.arange(int(32 * FS)) / FS
    with pytest.raises(ComfortError, match="relative to the 1 g static state"):
        check_comfort(t, np.full(t.size, G), "m/s2")


def test_api_damping_spec_refuses_text():
    from jaxtaxi.physics.damping import modal_damping

    with pytest.raises(ValueError, match="damping spec '0.02' must be a number"):
        modal_damping([5.0], "0.02")
    with pytest.raises(ValueError, match="damping ratio of mode 1 = '0.02' must be a number"):
        modal_damping([5.0], ["0.02"])
    with pytest.raises(ValueError, match=r"upper edge '4' must be a number"):
        modal_damping([5.0], [["4", 0.02], [float("inf"), 0.1]])


def test_api_read_profile_names_the_row_of_a_nan(tmp_path):
    path = tmp_path / profile_csv(tmp_path, [0.0, 0.001, float("nan"), 0.0])
    with pytest.raises(ParameterError, match=r"profile.csv:4 elevation = nan"):
        jt.runway.read_profile(path)


def test_api_record_weighted_rms_between_one_and_three_g_is_warned_and_the_ansi_80_hz_tone_is_not():
    from jaxtaxi.comfort.record import make_record
    from jaxtaxi.errors import JaxtaxiWarning

    t = np.arange(int(32 * FS)) / FS
    with pytest.warns(JaxtaxiWarning, match="Wk-weighted rms is 2.1.* g, implausibly large for a pilot seat"):
        make_record(t, 2.0 * np.sqrt(2) * np.sin(2 * np.pi * 6.3 * t), "g")
    t = np.arange(int(32 * 1024)) / 1024
    with warnings.catch_warnings():
        warnings.simplefilter("error", JaxtaxiWarning)
        make_record(t, 2.86 * np.sqrt(2) * np.sin(2 * np.pi * 80 * t), "g")  # rms 2.86 g: the 80 Hz 1-minute FDP value


@pytest.mark.parametrize("value", ["2.75e6", True, [2.75e6, "1"]])
def test_api_modules_refuse_text_and_booleans(value):
    from helpers import strut

    with pytest.raises(TypeError, match="is not a number"):
        strut(extended_pressure=value)
