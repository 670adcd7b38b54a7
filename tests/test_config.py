"""Case files: the example loads as documented; bad files give errors naming the place."""

import numpy as np
import pytest
from helpers import replace_runway

import jaxtaxi as jt
from jaxtaxi.config import ConfigError, example_case_path, load_case


def _write(tmp_path, text):
    path = tmp_path / "case.toml"
    path.write_text(text)
    (tmp_path / "gbj18_modes.toml").write_text((example_case_path().parent / "gbj18_modes.toml").read_text())
    return path


def test_example_case_loads_with_its_documented_values():
    case = load_case(example_case_path())
    m = case.model
    assert m.gear_names == ("nose", "main_left", "main_right")
    np.testing.assert_allclose(m.gears.tires.radius, [[0.3, 0.3], [0.515, 0.515], [0.515, 0.515]])
    np.testing.assert_allclose(m.gears.tires.flat_spot_depth[:, 0], [0.015, 0.04, 0.04])
    assert m.gears.tires.n_springs == 51
    f = dict(zip(m.airframe.elastic_names, np.asarray(m.airframe.elastic_frequency)))
    assert f["fuselage 1st vertical bending"] == 5.7
    pilot = m.airframe.station_index("pilot")
    k = m.airframe.elastic_names.index("fuselage 1st vertical bending")
    assert float(m.airframe.elastic_shapes[pilot, 2, k]) == pytest.approx(1.1 / np.sqrt(1500.0))
    # the typical runway preset, seed 0 (data/README.md "Runway presets")
    from jaxtaxi.runway import runway_preset

    expected = runway_preset("typical").profile(seed=0, start=-100.0).track
    np.testing.assert_array_equal(np.asarray(case.runway.elevation), np.asarray(expected.elevation))


@pytest.mark.parametrize(
    "old, new, where",
    [
        ("pitch_inertia = 1.88e5", "pitch_inertia = 1.88e5\nwingspan = 20.0", "aircraft.wingspan"),
        ("mass = 17180.0 ", "# no mass ", "aircraft.mass"),
        ("polytropic_exponent = 1.1\noil_volume = 1.0e-3", "polytropic_exponent = 1.6\noil_volume = 1.0e-3", "gears.nose.strut.polytropic_exponent"),
        ("radius = 0.300", "radius = -0.3", "gears.nose.tire.radius"),
        ("n_springs = 51", "n_springs = 50", "gears.nose.tire.n_springs"),
        ("flat_spot_depth = 0.015", "flat_spot_depth = 0.35", "gears.nose.tire.flat_spot_depth"),
        ("extended_volume = 6.8e-4", "extended_volume = 0.0", "gears.nose.strut.extended_volume"),
        ('attachment = "nose_gear"', 'attachment = "nose_gearr"', "station"),
        ('type = "preset"', 'type = "bumpy"', "runway.type"),
        ("flat_spot_phase = [0.7, 3.0]", "flat_spot_phase = [0.7, 3.0, 1.0]", "gears.nose.tire.flat_spot_phase"),
    ],
)
def test_bad_case_files_name_the_field(tmp_path, old, new, where):
    text = example_case_path().read_text()
    assert old in text
    with pytest.raises(jt.ParameterError) as err:
        load_case(_write(tmp_path, text.replace(old, new, 1)))
    assert err.value.field.startswith(where) or where in str(err.value)
    assert "is invalid: expected" in str(err.value)


def test_unknown_key_lists_the_valid_ones(tmp_path):
    text = example_case_path().read_text().replace("stroke = 0.25", "stroke = 0.25\nstrokes = 0.3", 1)
    with pytest.raises(ConfigError) as err:
        load_case(_write(tmp_path, text))
    assert err.value.field == "gears.nose.strut.strokes" and "extended_pressure" in str(err.value)


def test_malformed_and_missing_files(tmp_path):
    with pytest.raises(ConfigError, match="existing TOML file"):
        load_case(tmp_path / "nope.toml")
    with pytest.raises(ConfigError, match="valid TOML"):
        load_case(_write(tmp_path, "[aircraft\nmass = 1"))


def test_profile_runway_from_csv(tmp_path):
    x = np.arange(0.0, 100.0, 0.5)
    np.savetxt(tmp_path / "profile.csv", np.stack([x - 20, 0.01 * np.sin(x)], axis=1), delimiter=",", header="distance_m,elevation_m")
    text = replace_runway(example_case_path().read_text(), 'type = "profile"\nfile = "profile.csv"')
    runway = load_case(_write(tmp_path, text)).runway
    assert float(runway.start) == -20.0 and float(runway.spacing) == 0.5
    assert float(runway.elevation_at(-20.0 + 3 * 0.5)) == pytest.approx(0.01 * np.sin(1.5), abs=1e-15)


def test_preset_runway_is_the_seeded_preset_profile(tmp_path):
    from jaxtaxi.runway import runway_preset

    text = replace_runway(example_case_path().read_text(), 'type = "preset"\npreset = "typical"\nseed = 3\nlength = 800.0')
    runway = load_case(_write(tmp_path, text)).runway
    expected = runway_preset("typical").profile(seed=3, length=800.0, start=-100.0).track
    assert float(runway.start) == -100.0 and float(runway.end) == pytest.approx(700.0)
    np.testing.assert_array_equal(np.asarray(runway.elevation), np.asarray(expected.elevation))
    for bad, field in [('preset = "cobbles"', "runway.preset"), ('preset = "typical"\nseed = -1', "runway.seed"),
                       ('preset = "typical"\nseed = 1.5', "runway.seed"), ('preset = "typical"\nlength = "1 km"', "runway.length"),
                       ('preset = "typical"\nlength = -5.0', "runway.length"), ('preset = "typical"\nfile = "x.csv"', "runway")]:
        text = replace_runway(example_case_path().read_text(), 'type = "preset"\n' + bad)
        with pytest.raises(ConfigError) as err:
            load_case(_write(tmp_path, text))
        assert err.value.field.startswith(field), (bad, err.value.field, str(err.value))


def _with_residual_table(tmp_path, table: str):
    path = _write(tmp_path, example_case_path().read_text())
    modes = tmp_path / "gbj18_modes.toml"
    modes.write_text(modes.read_text() + "\n" + table)
    return path


def test_residual_flexibility_table_fills_the_listed_stations(tmp_path):
    rows = np.diag([1e-8, 2e-8, 3e-8, 4e-8, 5e-8, 6e-8])
    table = ('[residual_flexibility]\nstations = ["main_gear_right", "nose_gear"]\nmatrix = [\n'
             + "".join(f"  [{', '.join(repr(float(v)) for v in row)}],\n" for row in rows) + "]\n")
    airframe = load_case(_with_residual_table(tmp_path, table)).model.airframe
    g, names = np.asarray(airframe.residual_flexibility), list(airframe.station_names)
    right, nose = names.index("main_gear_right"), names.index("nose_gear")
    np.testing.assert_array_equal(np.diag(g[right, :, right, :]), [1e-8, 2e-8, 3e-8])
    np.testing.assert_array_equal(np.diag(g[nose, :, nose, :]), [4e-8, 5e-8, 6e-8])
    assert np.count_nonzero(g) == 6


@pytest.mark.parametrize(
    "table, field",
    [
        ('[residual_flexibility]\nstations = ["tail"]\nmatrix = [[1e-8, 0, 0], [0, 1e-8, 0], [0, 0, 1e-8]]',
         "gbj18_modes.toml.residual_flexibility.stations"),
        ('[residual_flexibility]\nstations = ["pilot"]\nmatrix = [[1e-8, 0], [0, 1e-8]]',
         "gbj18_modes.toml.residual_flexibility.matrix"),
        ('[residual_flexibility]\nstations = ["pilot"]\nmatrix = [[-1e-8, 0, 0], [0, 1e-8, 0], [0, 0, 1e-8]]',
         "modes.residual_flexibility lowest eigenvalue"),
        ('[residual_flexibility]\nstations = ["pilot"]', "gbj18_modes.toml.residual_flexibility.matrix"),
    ],
)
def test_bad_residual_flexibility_tables_name_the_field(tmp_path, table, field):
    with pytest.raises(ConfigError) as err:
        load_case(_with_residual_table(tmp_path, table))
    assert err.value.field == field
