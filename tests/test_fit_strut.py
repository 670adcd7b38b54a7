"""Strut tuning (constraints, objective, exact check), sensitivities against central finite
differences, and the fit commands' errors on bad input."""

import json

import numpy as np
import pytest

import jaxtaxi as jt
from jaxtaxi.cli import main
from jaxtaxi.errors import ParameterError
from jaxtaxi.fit.sensitivity import measures_at, sensitivities
from jaxtaxi.fit.strut import (
    StrutConstraints,
    check_constraints,
    critical_speed,
    exact_margins,
    strut_parameters,
    tune_struts,
)
from jaxtaxi.params import put, select
from jaxtaxi.testing.small_case import small_case_raw, write_small_case

FAST = jt.SolverOptions(max_step=1 / 1024)


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    return write_small_case(tmp_path_factory.mktemp("strut") / "small.toml", flat_spot_depth=0.012)


def test_static_stroke_constraint_matches_the_solved_equilibrium(small):
    # eq. 7 at the hand-balance load is the stroke of the solved equilibrium on a level runway
    model = jt.load_case(jt.config.example_case_path()).model
    runway = jt.Runway.flat(100.0, -50.0)
    man = jt.Maneuver.constant(1.0, 0.01)
    r = jt.simulate(model, runway, man, channels=("strut_stroke",))
    strokes = np.asarray(model.gears.strut.stroke)
    got = check_constraints(model, StrutConstraints((0.0, 1.0), 1.0))
    for k, name in enumerate(model.gear_names):
        # round tires would match exactly; the flat spots and leg terms move it by < 2 %
        assert got[name]["static_stroke_fraction"] == pytest.approx(r.channels["strut_stroke"][0, k] / strokes[k], rel=0.02)
    # a soft strut (low pressure) violates the static-stroke window, a high load factor bottoming
    soft = put(model, select(model, "gears.strut.extended_pressure[nose]"), 4e5)
    assert not check_constraints(soft, StrutConstraints((0.3, 0.9), 2.0))["nose"]["holds"]
    assert not check_constraints(model, StrutConstraints((0.0, 1.0), 50.0))["nose"]["holds"]


@pytest.mark.slow
def test_exact_margins_are_each_speeds_worst_band_margin(small):
    # the per-speed margin is the worst band's dB margin of the exact check on that run
    case = jt.load_case(small.source)
    runway = jt.Runway.flat(700.0, -50.0)
    got = exact_margins(case.model, runway, [15.0, 17.0], duration=31.5, lead_in=0.5, solver=FAST)
    assert got["margin"].shape == (2,) and np.all(np.isfinite(got["margin"]))
    for k, report in enumerate(got["reports"]):
        worst = report.worst("FDP")
        assert got["margin"][k] == worst.margin_db["FDP"] and got["band_hz"][k] == worst.nominal
        assert got["margin"][k] == max(b.margin_db["FDP"] for b in report.bands)
    assert critical_speed(got) == got["speeds"][int(np.argmax(got["margin"]))]


@pytest.mark.slow
@pytest.mark.acceptance
def test_tuning_lowers_the_surrogate_cost_without_raising_any_speed_and_keeps_constraints(small):
    model = small.model
    runway = jt.Runway.flat(400.0, -30.0)
    speeds = [16.0, 18.5, 21.0]
    tuning = tune_struts(model, runway, gears=["main_left", "main_right"],
                         fields=["orifice_area_compression", "orifice_area_extension"], speeds=speeds,
                         duration=2.0, lead_in=1.0, max_iter=4, solver=FAST)
    assert tuning.objective_after < tuning.objective_before
    assert np.all(tuning.cost_after <= tuning.cost_before + 1e-9)
    assert all(v["holds"] for v in tuning.constraints_after.values())
    tuned = np.asarray(tuning.model.gears.strut.orifice_area_compression)
    assert tuned[1] == tuned[2] and tuned[1] != float(model.gears.strut.orifice_area_compression[1])  # tied mains
    assert tuned[0] == float(model.gears.strut.orifice_area_compression[0])  # the nose untouched
    assert len(tuning.result.history) >= 2


def test_sensitivities_match_central_finite_differences(small):
    model = small.model
    runway = jt.Runway.flat(300.0, -30.0)
    paths = ["gears.strut.extended_pressure[main_left]", "airframe.elastic_damping[0]", "gears.tires.flat_spot_depth[nose, 1]"]
    kw = dict(duration=1.0, lead_in=0.5, solver=FAST)
    sens = sensitivities(model, runway, [17.0, 20.0], paths=paths, **kw)
    assert sens.normalised.shape == (2, 3)
    # central differences in ln p, all 2 x 3 points in one compiled forward call
    h = 1e-4
    points = np.repeat(sens.values[None, :], 6, axis=0)
    for k in range(3):
        points[2 * k, k] *= 1 + h
        points[2 * k + 1, k] *= 1 - h
    js = measures_at(model, runway, [17.0, 20.0], points, paths=paths, **kw)
    fd = (np.log(js[0::2]) - np.log(js[1::2])).T / (np.log1p(h) - np.log1p(-h))
    # smooth parameters (gas pressure, modal damping) agree to 2e-3; the flat-spot depth moves
    # where tire springs enter and leave contact, so its finite difference sees those kinks
    # (measured: 7e-4 apart in d ln J / d ln p)
    np.testing.assert_allclose(sens.normalised[:, :2], fd[:, :2], rtol=2e-3, atol=1e-5)
    np.testing.assert_allclose(sens.normalised[:, 2], fd[:, 2], atol=2e-3)
    fig = sens.tornado(title="a long title " * 12)
    bars = fig.axes[0].patches  # from zero to the value at the worst speed, for every row
    worst = int(np.argmax(sens.measure))
    order = sens.ranking()[::-1]
    assert [b.get_x() for b in bars] == [0.0] * len(order)
    np.testing.assert_allclose([b.get_width() for b in bars], sens.normalised[worst, order])
    assert "\n" in fig.axes[0].get_title() and fig.axes[0].get_title().replace("\n", " ").count("a long title") == 12
    assert "d ln J" in sens.format_table()
    assert json.loads(json.dumps(sens.to_dict()))["parameters"][0]["path"] in sens.labels


def test_bad_input_is_refused_before_any_work(small, tmp_path, capsys):
    model = small.model
    with pytest.raises(ParameterError, match="one of: airframe.mass"):
        select(model, "gears.strut.orifice_size[main]")
    with pytest.raises(ParameterError, match="initial value"):
        strut_parameters(model, ["main_left"], ["extended_pressure"], bounds={"extended_pressure": (3e6, 4e6)})
    with pytest.raises(ParameterError, match="fields of Strut"):
        strut_parameters(model, ["main_left"], ["pressure"])
    # records: too short, below 256 Hz, NaN; a speed history the runway cannot hold
    case_path = str(small.source)
    for name, n, rate, bad in (("short", 20 * 256, 256.0, None), ("slow", 40 * 200, 200.0, None), ("nan", 40 * 256, 256.0, 17)):
        t = np.arange(n) / rate
        a = 0.1 * np.sin(2 * np.pi * 5 * t)
        if bad is not None:
            a[bad] = np.nan
        path = tmp_path / f"{name}.csv"
        np.savetxt(path, np.column_stack([t, a]), delimiter=",", header="time [s],pilot_az [m/s^2]", comments="")
        assert main(["fit", "damping", case_path, str(path), "--speed", "15"]) == 2
        err = capsys.readouterr().err
        assert {"short": "31.2 s", "slow": "256 Hz", "nan": "finite samples"}[name] in err, err
    good = tmp_path / "good.csv"
    t = np.arange(40 * 256) / 256.0
    np.savetxt(good, np.column_stack([t, np.sin(t)]), delimiter=",", header="time [s],pilot_az [m/s^2]", comments="")
    raw = small_case_raw()
    raw["runway"] = {"type": "profile", "file": "short_runway.csv"}
    np.savetxt(tmp_path / "short_runway.csv", np.column_stack([np.arange(0, 200.0, 0.5), np.zeros(400)]), delimiter=",")
    import tomli_w

    (tmp_path / "short.toml").write_text(tomli_w.dumps(raw))
    assert main(["fit", "damping", str(tmp_path / "short.toml"), str(good), "--speed", "15"]) == 2
    assert "a profile covering" in capsys.readouterr().err
    assert main(["fit", "damping", case_path, str(good)]) == 2
    assert "--speed V" in capsys.readouterr().err
    assert main(["fit", "damping", case_path, str(good), "--speed", "15", "--scatter-seeds", "2,3"]) == 2
    assert "used with --rough-seeds" in capsys.readouterr().err
    assert main(["fit", "damping", case_path, str(good), "--speed", "15", "--rough-seeds", "1", "--scatter-seeds", "1,2"]) == 2
    assert "seeds other than the --rough-seeds [1]" in capsys.readouterr().err
    assert main(["sensitivity", case_path, "--speeds", "15,18", "--params", "gears.strut.nope"]) == 2
    assert "gears.strut.orifice_area_compression" in capsys.readouterr().err
    assert main(["fit", "strut", case_path, "--gear", "main_left", "--params", "stroke_x", "--speeds", "15,18"]) == 2
    assert "fields of Strut" in capsys.readouterr().err
    with pytest.raises(ParameterError, match="speeds"):
        from jaxtaxi.sweep.grid import parse_speeds

        parse_speeds("12:24")
