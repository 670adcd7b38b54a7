"""Airframes from SOL 103 results (OP2/f06), on runs that run everywhere: the example stick model
solved by jaxtaxi and written as Nastran would (see ``sol103_runs``), then read back through the
case-file route and compared with the BDF route and with the deck's own static flexibility."""

import json
import re

import numpy as np
import pytest
from helpers import flat_runway
from sol103_runs import elastic_flexibility, load_dofs, modes_and_residual_vectors, write_run

import jaxtaxi as jt
from jaxtaxi.config import example_case_path, load_case
from jaxtaxi.nastran import NastranInputError
from jaxtaxi.nastran.bdf import read_fe_model
from jaxtaxi.nastran.sol103 import modal_model, read_sol103

GEARS = ("nose_gear", "main_gear_left", "main_gear_right")
WTMASS = 0.25  # the GPWG prints the mass / WTMASS; the eigenvectors are normalised with the mass


@pytest.fixture(scope="module")
def fe():
    return read_fe_model(example_case_path("gbj18.bdf"))


@pytest.fixture(scope="module")
def bdf_case():
    return load_case(example_case_path("gbj18_fe.toml"))


def results_case(folder, op2="run.op2", f06="run.f06", extra="", stations="", max_frequency=True):
    """The example BDF case with its [modes] table pointing at a run's results."""
    (folder / "gbj18.bdf").write_text(example_case_path("gbj18.bdf").read_text())
    text = example_case_path("gbj18_fe.toml").read_text()
    files = "".join(f'{key} = "{name}"\n' for key, name in (("op2", op2), ("f06", f06)) if name)
    text = text.replace('bdf = "gbj18.bdf"\nn_modes = 50\n', files + 'bdf = "gbj18.bdf"\n' + extra)
    if stations:
        text = text.replace("[modes]", stations + "\n[modes]", 1)
    if not max_frequency:
        text = text.replace("max_frequency = 80.0\n", "")
    (folder / "case.toml").write_text(text)
    return folder / "case.toml"


@pytest.fixture(scope="module")
def normal_run(fe, tmp_path_factory):
    """50 free-free normal modes, NORM=MAX, PARAM,WTMASS = 0.25."""
    folder = tmp_path_factory.mktemp("normal_run")
    lam, vectors, static = modes_and_residual_vectors(fe, 50)
    write_run(folder, fe, lam, vectors, static, wtmass=WTMASS, norm_max=True, print_vectors=True)
    return folder


def test_results_route_equals_the_bdf_route(normal_run, bdf_case):
    """Mass properties from the GPWG (x WTMASS), generalised masses from the f06 (NORM=MAX),
    single-precision shapes: the airframe equals the BDF route's to float32 rounding, and so do
    the taxi responses."""
    case = load_case(results_case(normal_run))
    ours, ref = case.model.airframe, bdf_case.model.airframe
    assert ours.station_names == ref.station_names
    for key in ("mass", "roll_inertia", "pitch_inertia"):
        np.testing.assert_allclose(float(getattr(ours, key)), float(getattr(ref, key)), rtol=1e-6)
    np.testing.assert_allclose(ours.station_xyz, ref.station_xyz, atol=1e-9)
    np.testing.assert_allclose(ours.elastic_frequency, ref.elastic_frequency, rtol=1e-6)
    scale = np.abs(ref.elastic_shapes).max()
    np.testing.assert_allclose(ours.elastic_shapes, ref.elastic_shapes, atol=1e-6 * scale)
    np.testing.assert_array_equal(ours.elastic_damping, ref.elastic_damping)

    man = jt.Maneuver.constant(18.0, 1.0)
    runs = [jt.simulate(c.model, flat_runway(c.model, man), man, output_rate=256.0).pilot_az for c in (case, bdf_case)]
    peak = np.abs(runs[1]).max()
    print(f"results vs BDF route: mass {float(ours.mass / ref.mass - 1):.1e}, frequencies "
          f"{np.abs(ours.elastic_frequency / ref.elastic_frequency - 1).max():.1e}, shapes "
          f"{np.abs(ours.elastic_shapes - ref.elastic_shapes).max() / scale:.1e}, pilot a_z "
          f"{np.abs(runs[0] - runs[1]).max() / peak:.1e} of its peak {peak:.2f} m/s^2")
    assert peak > 0.1
    assert np.abs(runs[0] - runs[1]).max() < 1e-6 * peak


def test_wrong_wtmass_is_caught_by_the_rigid_modes(normal_run, tmp_path):
    """The rigid-body modes' generalised mass with the GPWG mass matrix must be 1: an f06 echo
    with another WTMASS (here none, i.e. 1.0) is refused."""
    (tmp_path / "run.op2").write_bytes((normal_run / "run.op2").read_bytes())
    text = (normal_run / "run.f06").read_text()
    (tmp_path / "run.f06").write_text("\n".join(line for line in text.splitlines() if "WTMASS" not in line))
    with pytest.raises(NastranInputError, match=r"rigid-body modes' generalised masses.*WTMASS = 1\b") as caught:
        modal_model(read_sol103(tmp_path / "run.op2", tmp_path / "run.f06", example_case_path("gbj18.bdf")))
    listed = re.search(r"are \[([^\]]*)\]", str(caught.value))
    assert listed, str(caught.value)
    # the run's WTMASS is 0.25, so reading it with WTMASS = 1 makes them 1 / 0.25 (to round-off)
    np.testing.assert_allclose([float(v) for v in listed.group(1).split(",")], 1 / WTMASS, rtol=1e-5)


@pytest.fixture(scope="module")
def resvec_run(fe, tmp_path_factory):
    """30 normal modes plus residual vectors for unit loads at the gear attachments (x, y, z)."""
    folder = tmp_path_factory.mktemp("resvec_run")
    loads = load_dofs(fe, [fe.stations[g] for g in GEARS])
    lam, vectors, static = modes_and_residual_vectors(fe, 30, loads)
    write_run(folder, fe, lam, vectors, static, norm_max=True)
    return folder, loads


def test_residual_vectors_are_static_modes_with_the_deck_flexibility(fe, resvec_run):
    """With every elastic mode quasi-static, the residual flexibility at the gear attachments is
    the deck's own free-free static flexibility there (computed from K with a 3-2-1 support and
    inertia relief) within 1e-6; the normal modes alone miss part of it."""
    folder, loads = resvec_run
    run = read_sol103(folder / "run.op2", folder / "run.f06", example_case_path("gbj18.bdf"))
    assert run.is_static.sum() == 9 and not run.is_static[:30].any()
    nose, left, right = (fe.stations[g] for g in GEARS)
    support = [fe.dof(nose, c) for c in (1, 2, 3)] + [fe.dof(left, c) for c in (2, 3)] + [fe.dof(right, 3)]
    deck = elastic_flexibility(fe, loads, support)
    t = np.diag([1.0, -1.0, 1.0])  # the deck's basic axes to body axes
    deck_body = np.einsum("ai,sitj,bj->satb", t, deck.reshape(3, 3, 3, 3), t).reshape(9, 9)
    scale = np.abs(deck).max()

    case = load_case(results_case(folder, extra="quasi_static_above = 0.01\n", max_frequency=False))
    af = case.model.airframe
    assert af.elastic_frequency.shape == (0,)
    gears = [af.station_index(g) for g in GEARS]
    ours = np.asarray(af.residual_flexibility)[np.ix_(gears, range(3), gears, range(3))].reshape(9, 9)
    err = np.abs(ours - deck_body).max() / scale
    print(f"gear-attachment flexibility: largest {scale:.4e} m/N, relative error {err:.2e}")
    assert err < 1e-6

    model = modal_model(run)
    phi = model.station_shapes({g: fe.stations[g] for g in GEARS}).reshape(9, -1)
    normal = ~model.is_rigid & ~run.is_static
    normal_only = (phi[:, normal] / model.eigenvalues[normal]) @ phi[:, normal].T
    missing = np.abs(normal_only - deck).max() / scale
    print(f"normal modes alone: relative error {missing:.2e}")
    assert missing > 1e-2  # the residual vectors carry a real part of the flexibility


def test_f06_route_equals_the_op2_route(normal_run):
    """Eigenvectors printed in the f06 (over page breaks) with the deck for geometry: the same
    modes as from the OP2, to the 7 printed digits."""
    bdf = example_case_path("gbj18.bdf")
    from_op2 = modal_model(read_sol103(normal_run / "run.op2", normal_run / "run.f06", bdf))
    from_f06 = modal_model(read_sol103(f06=normal_run / "run.f06", bdf=bdf))
    np.testing.assert_allclose(from_f06.frequencies_hz, from_op2.frequencies_hz, rtol=1e-6)
    scale = max(np.abs(s).max() for s in from_op2.shapes.values())
    assert max(np.abs(from_f06.shapes[g] - from_op2.shapes[g]).max() for g in from_op2.shapes) < 1e-6 * scale


def test_modes_command_on_results_prints_the_table_and_plots(normal_run, tmp_path, capsys):
    from jaxtaxi.cli import main

    args = ["modes", str(normal_run / "run.op2"), "--f06", str(normal_run / "run.f06"), "--bdf",
            str(example_case_path("gbj18.bdf")), "--out", str(tmp_path)]
    assert main(args + ["--json"]) == 0
    table = json.loads(capsys.readouterr().out)
    assert [m["rigid"] for m in table["modes"]] == [True] * 6 + [False] * 44
    assert table["mass"] == pytest.approx(17180.0, rel=1e-3) and table["wtmass"] == WTMASS
    assert len(table["plots"]) == 44 and (tmp_path / "mode_007.png").stat().st_size > 10000
    assert {"pilot", "nose_gear"} <= set(table["stations"])
    assert main(args + ["--no-plots"]) == 0
    text = capsys.readouterr().out
    assert "normal modes of" in text and "mass 17" in text and "rigid" in text
    assert main(args + ["--n-modes", "5"]) == 2
    assert "--interface and --n-modes are for a BDF" in capsys.readouterr().err


@pytest.fixture(scope="module")
def partial_run(fe, tmp_path_factory):
    """The normal run with only the gear-attachment grids in the eigenvector output set."""
    folder = tmp_path_factory.mktemp("partial_run")
    lam, vectors, static = modes_and_residual_vectors(fe, 20)
    write_run(folder, fe, lam, vectors, static, grids=sorted(fe.stations[g] for g in GEARS))
    return folder


def test_station_grid_outside_the_output_set(partial_run):
    with pytest.raises(jt.ParameterError) as err:
        load_case(results_case(partial_run))
    assert err.value.field == "modes.op2"
    assert "station 'pilot': grid" in err.value.valid and "DISPLACEMENT(PLOT) = ALL" in err.value.valid
    stations = "[stations]\n" + "".join(f"{g} = {{ grid = {fe_grid} }}\n" for g, fe_grid in (
        ("nose_gear", 801), ("main_gear_left", 802), ("main_gear_right", 803)))
    case = results_case(partial_run, stations=stations)
    case.write_text(case.read_text().replace('bdf = "gbj18.bdf"\n', "").replace('pilot_station = "pilot"', 'pilot_station = "nose_gear"'))
    model = load_case(case).model  # without the deck: the OP2's own geometry; three stations
    assert model.airframe.station_names == ("nose_gear", "main_gear_left", "main_gear_right")


def test_bad_results_input_is_named(normal_run, tmp_path):
    def error(**changes):
        case = results_case(normal_run, **changes.pop("args", {}))
        text = case.read_text()
        for old, new in changes.items():
            assert old.replace("_", " ") in text or old in text
            text = text.replace(old, new)
        case.write_text(text)
        with pytest.raises(jt.ParameterError) as err:
            load_case(case)
        return err.value

    e = error(**{'damping = [[4.0': 'units = "mm-t-s"\ndamping = [[4.0'})
    assert e.field == "modes.op2" and "implausible for an aircraft" in e.valid and "'mm-t-s'" in e.valid
    e = error(**{'damping = [[4.0': 'subcase = 2\ndamping = [[4.0'})
    assert "subcase 2 has no eigenvectors (subcases with eigenvectors: [1])" in e.valid
    e = error(**{'damping = [[4.0': 'dampingg = 0.0\ndamping = [[4.0'})
    assert e.field == "modes.dampingg"
    e = error(args={"stations": "[stations]\npilot = [1.0, 2.0, 3.0]\n"})
    assert e.field == "stations.pilot" and "{ grid = ID }" in e.valid
    e = error(args={"stations": "[stations]\npilot = { grid = 999999 }\n"})
    assert "grid 999999 in the case but grid" in e.valid
    e = error(args={"stations": "[stations]\nseat = { grid = -3 }\n"})
    assert e.field == "stations.seat.grid"
    e = error(args={"op2": "missing.op2"})
    assert e.field == "modes.op2" and "does not exist" in e.valid


def test_f06_of_another_run_is_refused(normal_run, partial_run):
    with pytest.raises(NastranInputError, match="not the same run|not from the run of these eigenvectors"):
        read_sol103(normal_run / "run.op2", partial_run / "run.f06")


def test_op2_without_eigenvectors(fe, tmp_path):
    """A static (SOL 101 style) displacement OP2 written by pyNastran is refused by name."""
    import warnings

    from jaxtaxi.nastran.results import _numpy_in1d, read_op2

    with _numpy_in1d(), warnings.catch_warnings():
        warnings.filterwarnings("ignore", category=DeprecationWarning)
        from pyNastran.op2.op2_geom import OP2Geom
        from pyNastran.op2.tables.oug.oug_displacements import RealDisplacementArray
    op2 = OP2Geom(debug=False, log=None)
    grids = np.array(fe.grid_ids[:3])
    node_gridtype = np.column_stack([grids, np.ones(3)]).astype(np.int32)
    op2.displacements[1] = RealDisplacementArray.add_static_case("OUGV1", node_gridtype, np.ones((1, 3, 6), np.float32),
                                                                 1, is_sort1=True, is_msc=True)
    op2.write_op2(str(tmp_path / "static.op2"), post=-1, endian=b"<", nastran_format="msc")
    with pytest.raises(NastranInputError, match=r"holds no eigenvectors.*DISPLACEMENT\(PLOT\) = ALL"):
        read_op2(tmp_path / "static.op2")
