"""TOML case files -> parameter PyTrees, with validation and clear errors.

A case file describes one aircraft on its gears and the runway (see ``data/gbj18.toml``):

* ``[aircraft]``: ``name``, ``mass``, ``roll_inertia``, ``pitch_inertia``, ``pilot_station``,
  optional ``gravity``;
* ``[stations]``: ``name = [x, y, z]`` in body axes [m];
* ``[modes]``: ``file`` (a modes TOML, relative to the case file) or inline ``[[modes.mode]]``
  tables with ``name``, ``frequency`` [Hz], ``damping``, ``generalized_mass`` [kg] (default 1,
  i.e. shapes already mass-normalised) and ``shape = {station = [x, y, z]}``, optionally with
  a ``[residual_flexibility]`` table (``stations``, ``matrix``: 3 s x 3 s [m/N], the static
  flexibility of modes treated quasi-statically; stations not listed get none); or ``bdf`` (a
  Nastran deck whose modes jaxtaxi computes at load time) with ``damping`` (one ratio, a list
  per mode, or bands ``[[upper_hz, ratio], ...]``) and optional ``n_modes`` (default 50),
  ``max_frequency`` [Hz], ``quasi_static_above`` [Hz] (modes above it leave the ODE; their
  static flexibility stays, see `jaxtaxi.physics.airframe`), ``interface`` (station names given static
  modes) and
  ``basic_to_body`` (3x3 signed permutation; default diag(1, -1, 1)). The deck then supplies
  the airframe mass, inertias and station positions; values also given in the case file must
  agree with it. Or ``op2`` and/or ``f06`` (the results of the user's own SOL 103 run of any
  model, shells and solids included; see `jaxtaxi.nastran.sol103`) with ``damping``, optional
  ``bdf`` (the run's deck, for geometry and ``$ station:`` comments), ``subcase``, ``units``
  ("m-kg-s" default, "mm-t-s", "in-lbf-s", "ft-lbf-s"), ``rigid_below`` [Hz] (default 0.1: roots
  below are the rigid-body modes), ``max_frequency``, ``quasi_static_above`` and
  ``basic_to_body``; ``[stations]`` then names grids: ``pilot = { grid = 1234 }``;
* ``[gears.NAME]``: ``attachment`` (a station), ``axle_mass``, ``wheel_offsets`` and the
  sub-tables ``strut``, ``leg`` and ``tire`` whose keys are the fields of `Strut`, `Leg` and
  `Tire` (a tire value may be one number for every wheel or a list with one per wheel; the
  tire's ``rolling_radius`` is a number [m], or omitted / ``"static-load"`` for R - delta_s/3
  at the static load); the tire table may also say ``model = "single-spring"`` (every gear
  alike): the radial-spring fan it describes is replaced by the single spring with the same
  static deflection at the tire's static load (`jaxtaxi.physics.single_spring`);
* ``[runway]``: ``type = "flat"`` (long enough for any run), ``type = "preset"`` with
  ``preset`` (a roughness preset of `jaxtaxi.runway.PRESET_NAMES`, e.g. ``"typical"``) and
  optional ``seed`` (integer, default 0), ``length`` [m] (default 3600) and ``start`` [m]
  (distance of its first sample, default -100), or ``type = "profile"`` with
  ``file`` (a profile CSV as ``jaxtaxi runway`` writes it, read by
  `jaxtaxi.runway.files.read_profile`: units in its header, or a headerless CSV of distance,
  elevation in metres unless ``units = [DIST, ELEV]``; ``#`` comments) and, for a left/right
  file, ``track_offsets = [y_left, y_right]`` [m].

Unknown keys are errors that list the valid ones; missing required keys are errors; types are
checked, never coerced (text, booleans or lists where a number belongs, a number where a file
name belongs, NaN or inf are errors); every value is range-checked by the module it builds,
and the error names its place in the file.
"""

from __future__ import annotations

import dataclasses
import tomllib
from pathlib import Path

import numpy as np

from .constants import STANDARD_GRAVITY
from .data_files import data_file
from .errors import ParameterError
from .leaves import as_float
from .physics.airframe import Airframe
from .physics.gear import Gear, stack
from .physics.leg import Leg
from .physics.model import TaxiModel
from .physics.single_spring import TIRE_MODELS, with_single_spring_tires
from .physics.strut import Strut
from .physics.tire import Tire
from .runway import Runway


class ConfigError(ParameterError):
    """A case file that cannot be read or does not match the schema."""


@dataclasses.dataclass(frozen=True)
class Case:
    """A loaded case: the model, the runway (``None`` for a level one) and where it came from."""

    name: str
    model: TaxiModel
    runway: Runway | None
    source: Path
    raw: dict

    def runway_for(self, *maneuvers, spans=()) -> Runway:
        """The runway of runs of the case's model under ``maneuvers`` (and of runs whose tires
        reach the distances ``spans``, (first, last) pairs [m] as `TaxiModel.runway_span`
        gives them, e.g. of models with varied radii): the case's own, refused unless it covers
        every run (jaxtaxi never extrapolates a runway), or a level one covering them all with
        1 m to spare at each end."""
        reach = [tuple(float(x) for x in self.model.runway_span(m)) for m in maneuvers]
        reach += [(float(a), float(b)) for a, b in spans]
        if not reach:
            raise ParameterError("runway_for", "no runs", "at least one maneuver or span")
        low, high = min(a for a, _ in reach), max(b for _, b in reach)
        if self.runway is None:
            return Runway.flat(length=high - low + 2.0, start=low - 1.0)
        if low < float(self.runway.start) or high > float(self.runway.end):
            raise ParameterError(
                "runway", f"[{float(self.runway.start):.2f}, {float(self.runway.end):.2f}] m",
                f"a profile covering at least [{low:.2f}, {high:.2f}] m for every run (jaxtaxi never extrapolates a runway)",
            )
        return self.runway


def _keys(table: dict, where: str, required: set[str], optional: set[str] | frozenset[str] = frozenset()) -> None:
    if not isinstance(table, dict):
        raise ConfigError(where, type(table).__name__, "a TOML table")
    unknown = sorted(set(table) - required - set(optional))
    if unknown:
        raise ConfigError(f"{where}.{unknown[0]}", table[unknown[0]], f"known keys {sorted(required | set(optional))}")
    missing = sorted(required - set(table))
    if missing:
        raise ConfigError(f"{where}.{missing[0]}", "missing", f"a required key (required: {sorted(required)})")


def _type_name(value) -> str:
    return {str: "text", bool: "a boolean", list: "a list", dict: "a table"}.get(type(value), type(value).__name__)


def _is_number(value) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _number(value, where: str, valid: str = "a number", *, integer: bool = False, finite: bool = True):
    """``value`` itself when it is a TOML number (an integer when ``integer``; finite when
    ``finite``); otherwise a `ConfigError`. Text, booleans and lists are refused, never coerced."""
    ok = isinstance(value, int) and not isinstance(value, bool) if integer else _is_number(value)
    if not ok:
        raise ConfigError(where, value, f"{valid} ({'an integer' if integer else 'a number'}, not {_type_name(value)})")
    if finite and not np.isfinite(value):
        raise ConfigError(where, value, f"{valid} (a finite number)")
    return value


def _optional_number(table: dict, key: str, where: str, valid: str = "a number", **kw):
    return _number(table[key], f"{where}.{key}", valid, **kw) if key in table else None


def _text(value, where: str, valid: str = "text"):
    """``value`` when it is a TOML string; otherwise a `ConfigError`."""
    if not isinstance(value, str) or not value.strip():
        raise ConfigError(where, value, f"{valid} (a non-empty string, not {_type_name(value)})")
    return value


def _numbers_only(table: dict, where: str, integers: frozenset = frozenset()) -> None:
    """Every value of a parameter table is a number (integers for the keys in ``integers``)."""
    for key, value in table.items():
        _number(value, f"{where}.{key}", "a number" if key not in integers else "an integer", integer=key in integers,
                finite=False)  # the module's own range check names the valid range of a non-finite value


def _module_fields(cls) -> tuple[set[str], set[str]]:
    """(required, optional) constructor fields of an equinox Module class."""
    required: set[str] = set()
    optional: set[str] = set()
    for f in dataclasses.fields(cls):
        has_default = f.default is not dataclasses.MISSING or f.default_factory is not dataclasses.MISSING
        (optional if has_default else required).add(f.name)
    return required, optional


_INTEGER_KEYS = frozenset({"n_springs"})
_NON_SCALAR_KEYS = frozenset({"wheel_offsets"})  # checked by the caller


def _build(cls, table: dict, where: str, **extra):
    required, optional = _module_fields(cls)
    required -= set(extra)
    _keys(table, where, required, optional)
    _numbers_only({k: v for k, v in table.items() if k not in _NON_SCALAR_KEYS}, where, integers=_INTEGER_KEYS)
    try:
        return cls(**table, **extra)
    except ParameterError as err:
        raise ConfigError(f"{where}.{err.field}", err.value, err.valid) from None
    except (TypeError, ValueError) as err:
        raise ConfigError(where, table, f"numbers of the right shape ({err})") from None


def _vector3(value, where: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float) if _is_numeric_list(value) else None
    if arr is None or arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ConfigError(where, value, "a list of three finite numbers [x, y, z] in metres")
    return arr


def _is_numeric_list(value) -> bool:
    return isinstance(value, list) and all(_is_number(v) for v in value)


def _read_toml(path: Path) -> dict:
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise ConfigError("file", str(path), "an existing TOML file") from None
    except tomllib.TOMLDecodeError as err:
        raise ConfigError(str(path), "malformed TOML", f"valid TOML ({err})") from None


def _residual_flexibility(table: dict | None, where: str, stations: list[str]):
    """``[residual_flexibility]``: ``stations`` (names) and ``matrix`` (3 s x 3 s) [m/N], or None."""
    if table is None:
        return None
    _keys(table, where, {"stations", "matrix"})
    names, rows = table["stations"], table["matrix"]
    unknown = [n for n in names if n not in stations] if isinstance(names, list) else names
    if not isinstance(names, list) or unknown or len(set(names)) != len(names):
        raise ConfigError(f"{where}.stations", names, f"distinct names among the stations {stations}")
    n = 3 * len(names)
    if not isinstance(rows, list) or len(rows) != n or not all(_is_numeric_list(r) and len(r) == n for r in rows):
        raise ConfigError(f"{where}.matrix", "a table", f"{n} rows of {n} numbers [m/N] (x, y, z per station)")
    given = np.asarray(rows, dtype=float).reshape(len(names), 3, len(names), 3)
    index = [stations.index(name) for name in names]
    full = np.zeros((len(stations), 3, len(stations), 3))
    full[np.ix_(index, range(3), index, range(3))] = given
    return full


def _modes(table: dict, base: Path, stations: list[str]):
    if not isinstance(table, dict):
        raise ConfigError("modes", table, "a [modes] table (file = ..., [[modes.mode]] tables, bdf = ... or op2 = ...)")
    if "file" in table:
        _keys(table, "modes", {"file"})
        path = base / _text(table["file"], "modes.file", "a modes TOML file name")
        table = _read_toml(path)
        where = path.name
        _keys(table, where, set(), {"mode", "residual_flexibility"})
    else:
        where = "modes"
        _keys(table, where, set(), {"mode", "residual_flexibility"})
    residual = _residual_flexibility(table.get("residual_flexibility"), f"{where}.residual_flexibility", stations)
    entries = table.get("mode", [])
    if not isinstance(entries, list):
        raise ConfigError(f"{where}.mode", entries, "[[mode]] tables (an array of tables)")
    n = len(entries)
    freq, damp, names = np.zeros(n), np.zeros(n), []
    shapes = np.zeros((len(stations), 3, n))
    rotations = np.zeros((len(stations), 2, n))
    any_rotation = False
    for k, entry in enumerate(entries):
        where = f"modes.mode[{k}]"
        _keys(entry, where, {"frequency", "damping", "shape"}, {"name", "generalized_mass", "rotation"})
        freq[k] = _number(entry["frequency"], f"{where}.frequency", "(0, inf) Hz")
        damp[k] = _number(entry["damping"], f"{where}.damping", "[0, 1] of critical damping")
        names.append(_text(entry["name"], f"{where}.name", "a mode name") if "name" in entry else f"elastic {k + 1}")
        m_gen = _number(entry.get("generalized_mass", 1.0), f"{where}.generalized_mass", "(0, inf) kg")
        if not m_gen > 0:
            raise ConfigError(f"{where}.generalized_mass", m_gen, "(0, inf) kg")
        shape = entry["shape"]
        _keys(shape, f"{where}.shape", set(), set(stations))
        for station, vec in shape.items():
            shapes[stations.index(station), :, k] = _vector3(vec, f"{where}.shape.{station}") / np.sqrt(m_gen)
        rotation = entry.get("rotation", {})
        _keys(rotation, f"{where}.rotation", set(), set(stations))
        for station, vec in rotation.items():
            if not (_is_numeric_list(vec) and len(vec) == 2):
                raise ConfigError(f"{where}.rotation.{station}", vec, "a list of two numbers [roll, pitch] in rad per unit modal coordinate")
            rotations[stations.index(station), :, k] = np.asarray(vec, dtype=float) / np.sqrt(m_gen)
            any_rotation = True
    return freq, damp, shapes, tuple(names), residual, rotations if any_rotation else None


def _tire_model(table: dict, where: str) -> str:
    """The ``model`` key of a ``[gears.NAME.tire]`` table (default the multi-spring fan as given)."""
    model = table.get("model", TIRE_MODELS[0])
    if model not in TIRE_MODELS:
        raise ConfigError(f"{where}.model", model, f"one of {list(TIRE_MODELS)}")
    return model


def _tires(table: dict, where: str, n_wheels: int) -> Tire:
    """The wheels' tires; ``rolling_radius`` omitted or ``"static-load"``: R - delta_s/3 at the
    static load (resolved when the model is built), a number: that value. The ``model`` key is
    read by `_tire_model`."""
    table = {key: value for key, value in table.items() if key != "model"}
    _keys(table, where, set(), set(table))
    per_wheel = []
    for w in range(n_wheels):
        wheel = {}
        for key, value in table.items():
            if isinstance(value, list):
                if len(value) != n_wheels:
                    raise ConfigError(f"{where}.{key}", value, f"one value or a list of {n_wheels} (one per wheel)")
                value = value[w]
            wheel[key] = value
        if "rolling_radius_law" in wheel:
            raise ConfigError(f"{where}.rolling_radius_law", wheel["rolling_radius_law"],
                              "not a case key: give rolling_radius as a number [m] or \"static-load\" (or omit it)")
        law = {}
        if wheel.get("rolling_radius", "static-load") == "static-load":
            wheel["rolling_radius"] = wheel.get("radius", 1.0)  # placeholder until the model is built
            law = {"rolling_radius_law": "static-load"}
        per_wheel.append(_build(Tire, wheel, where, **law))
    return stack(per_wheel)


def _gear(table: dict, where: str) -> tuple[str, Gear, str]:
    _keys(table, where, {"attachment", "axle_mass", "wheel_offsets", "strut", "leg", "tire"}, {"lever_arm"})
    offsets = table["wheel_offsets"]
    if not _is_numeric_list(offsets) or not offsets:
        raise ConfigError(f"{where}.wheel_offsets", offsets, "a non-empty list of lateral offsets [m] (numbers)")
    _text(table["attachment"], f"{where}.attachment", "a station name")
    _number(table["axle_mass"], f"{where}.axle_mass", "(0, inf) kg", finite=False)
    strut = _build(Strut, table["strut"], f"{where}.strut")
    leg = _build(Leg, table["leg"], f"{where}.leg")
    tires = _tires(table["tire"], f"{where}.tire", len(offsets))
    fields = {k: table[k] for k in ("axle_mass", "wheel_offsets", "lever_arm") if k in table}
    gear = _build(Gear, fields, where, strut=strut, leg=leg, tires=tires)
    return str(table["attachment"]), gear, _tire_model(table["tire"], f"{where}.tire")


def _preset_runway(table: dict) -> Runway:
    """``[runway] type = "preset"``: a seeded synthetic profile of a roughness preset."""
    from .runway.presets import PRESET_LENGTH, PRESET_NAMES, runway_preset

    _keys(table, "runway", {"type", "preset"}, {"seed", "length", "start"})
    name = _text(table["preset"], "runway.preset", f"one of {', '.join(PRESET_NAMES)}")
    if name not in PRESET_NAMES:
        raise ConfigError("runway.preset", name, f"one of {', '.join(PRESET_NAMES)}")
    seed = _number(table.get("seed", 0), "runway.seed", "a random seed >= 0", integer=True)
    length = _number(table.get("length", PRESET_LENGTH), "runway.length", "a length > 0 [m]")
    start = _number(table.get("start", -100.0), "runway.start", "a distance [m]")
    if seed < 0:
        raise ConfigError("runway.seed", seed, "an integer >= 0")
    try:
        return runway_preset(name).profile(seed=seed, length=float(length), start=float(start)).track
    except ParameterError as err:
        raise ConfigError(f"runway.{err.field}", err.value, err.valid) from None


def _runway(table: dict, base: Path) -> Runway | None:
    """``[runway]``: ``type = "flat"`` (None: a level runway long enough for any run),
    ``type = "preset"`` (`_preset_runway`) or ``type = "profile"`` with ``file`` (a profile CSV as `jaxtaxi runway` writes it, units in
    its header; a headerless file is in metres unless ``units = [DIST, ELEV]``) and, for a
    two-track file, ``track_offsets = [y_left, y_right]`` [m]."""
    from .runway.files import read_profile

    _keys(table, "runway", set(), set(table))
    kinds = "'flat', 'preset' or 'profile'"
    kind = _text(table.get("type", "flat"), "runway.type", kinds)
    if kind == "flat":
        _keys(table, "runway", set(), {"type"})
        return None
    if kind == "preset":
        return _preset_runway(table)
    if kind != "profile":
        raise ConfigError("runway.type", kind, kinds)
    _keys(table, "runway", {"type", "file"}, {"units", "track_offsets"})
    path = base / _text(table["file"], "runway.file", "a profile CSV file name")
    units = table.get("units")
    if units is not None and not (isinstance(units, list) and len(units) in (2, 3) and all(isinstance(u, str) for u in units)):
        raise ConfigError("runway.units", units, "[DISTANCE_UNIT, ELEVATION_UNIT], each one of 'm', 'mm', 'ft', 'in'")
    offsets = table.get("track_offsets")
    if offsets is not None and not (_is_numeric_list(offsets) and len(offsets) == 2):
        raise ConfigError("runway.track_offsets", offsets, "[y_left, y_right] in metres (two numbers)")
    if not path.is_file():
        raise ConfigError("runway.file", str(path), "an existing profile CSV (distance, elevation)")
    try:
        profile = read_profile(path, units, default_units=None if units is not None else ("m", "m"))
        return profile.runway(None if offsets is None else tuple(float(v) for v in offsets))
    except ParameterError as err:
        raise ConfigError(f"runway.file {err.field}", err.value, err.valid) from None
    except OSError as err:
        raise ConfigError("runway.file", str(path), f"a readable profile CSV ({err.strerror or err})") from None


def _airframe_from_bdf(table: dict, base: Path, aircraft: dict, stations: dict) -> Airframe:
    from .nastran import NastranInputError, read_fe_model
    from .nastran.airframe import DECK_X_FORWARD_Y_PORT, airframe_from_fe

    _keys(table, "modes", {"bdf", "damping"},
          {"n_modes", "max_frequency", "quasi_static_above", "interface", "basic_to_body"})
    deck = base / _text(table["bdf"], "modes.bdf", "a Nastran deck file name")
    n_modes = _number(table.get("n_modes", 50), "modes.n_modes", "integers >= 1", integer=True)
    if n_modes < 1:
        raise ConfigError("modes.n_modes", n_modes, "integers >= 1")
    interface = table.get("interface")
    if interface is not None and not (isinstance(interface, list) and all(isinstance(n, str) for n in interface)):
        raise ConfigError("modes.interface", interface, "a list of station names")
    _modal_options(table)
    try:
        fe = read_fe_model(deck)
        airframe = airframe_from_fe(
            fe,
            table["damping"],
            n_modes=n_modes,
            max_frequency_hz=table.get("max_frequency"),
            quasi_static_above_hz=table.get("quasi_static_above"),
            interface=table.get("interface"),
            basic_to_body=table.get("basic_to_body", DECK_X_FORWARD_Y_PORT),
        )
    except (NastranInputError, ValueError) as err:
        if isinstance(err, ParameterError):
            raise ConfigError(f"modes (from {table['bdf']}): {err.field}", err.value, err.valid) from None
        raise ConfigError("modes.bdf", table["bdf"], f"a deck jaxtaxi can read ({err})") from None
    _agree_with_aircraft(airframe, aircraft)
    for name, vec in stations.items():
        if name not in airframe.station_names:
            raise ConfigError(f"stations.{name}", vec, f"a station named in the deck ({list(airframe.station_names)})")
        deck = np.asarray(airframe.station_xyz[airframe.station_index(name)])
        if not np.allclose(_vector3(vec, f"stations.{name}"), deck, atol=1e-3):
            raise ConfigError(f"stations.{name}", vec, f"{deck.round(4).tolist()} +- 1 mm (the deck's position)")
    return airframe


def _modal_options(table: dict) -> None:
    """Types of the [modes] keys shared by the deck and the results routes."""
    _optional_number(table, "max_frequency", "modes", "(0, inf) Hz", finite=False)
    _optional_number(table, "quasi_static_above", "modes", "(0, inf) Hz")
    _damping_spec(table["damping"], "modes.damping")
    if "basic_to_body" in table:
        rows = table["basic_to_body"]
        if not (isinstance(rows, list) and len(rows) == 3 and all(_is_numeric_list(r) and len(r) == 3 for r in rows)):
            raise ConfigError("modes.basic_to_body", rows, "a 3 x 3 list of numbers (a signed permutation matrix)")


def _damping_spec(spec, where: str) -> None:
    """A modal damping spec is one number, a list of numbers or a list of [upper_hz, ratio] pairs."""
    valid = "one ratio, a list with one ratio per mode, or bands [[upper_hz, ratio], ...] (numbers)"
    if _is_number(spec):
        return
    if isinstance(spec, list) and spec and all(_is_number(v) for v in spec):
        return
    if isinstance(spec, list) and spec and all(isinstance(r, list) and len(r) == 2 and _is_numeric_list(r) for r in spec):
        return
    raise ConfigError(where, spec, valid)


def _agree_with_aircraft(airframe: Airframe, aircraft: dict) -> None:
    """Mass and inertias given in [aircraft] must equal the model's within 0.5 %."""
    for key in ("mass", "roll_inertia", "pitch_inertia"):
        if key in aircraft and not np.isclose(aircraft[key], float(getattr(airframe, key)), rtol=5e-3):
            raise ConfigError(f"aircraft.{key}", aircraft[key], f"{float(getattr(airframe, key)):.6g} +- 0.5 % (the deck's value)")


def _station_grids(stations: dict) -> dict[str, int]:
    """[stations] of a results case: ``name = { grid = ID }``."""
    grids = {}
    for name, entry in stations.items():
        where = f"stations.{name}"
        if not isinstance(entry, dict):
            raise ConfigError(where, entry, "a table { grid = ID } naming the station's grid in the Nastran model")
        _keys(entry, where, {"grid"})
        grid = entry["grid"]
        if not isinstance(grid, int) or isinstance(grid, bool) or grid < 1:
            raise ConfigError(f"{where}.grid", grid, "a grid id (integer >= 1)")
        grids[name] = grid
    return grids


def _airframe_from_results(table: dict, base: Path, aircraft: dict, stations: dict) -> Airframe:
    """[modes] op2 and/or f06 (a SOL 103 run), optional bdf (geometry and station comments)."""
    from .nastran import NastranInputError
    from .nastran.airframe import DECK_X_FORWARD_Y_PORT, airframe_from_sol103
    from .nastran.sol103 import read_sol103

    _keys(table, "modes", {"damping"}, {"op2", "f06", "bdf", "subcase", "units", "rigid_below", "max_frequency",
                                        "quasi_static_above", "basic_to_body"})
    files = {key: base / _text(table[key], f"modes.{key}", f"a file name (the run's {key})")
             for key in ("op2", "f06", "bdf") if key in table}
    if "subcase" in table:
        _number(table["subcase"], "modes.subcase", "a subcase id (integer >= 1)", integer=True)
    if "units" in table:
        _text(table["units"], "modes.units", "a unit system such as 'm-kg-s'")
    _optional_number(table, "rigid_below", "modes", "[0, inf) Hz")
    _modal_options(table)
    label = " + ".join(str(table[key]) for key in files)
    grids = _station_grids(stations)
    try:
        run = read_sol103(files.get("op2"), files.get("f06"), files.get("bdf"), subcase=table.get("subcase"))
        airframe = airframe_from_sol103(
            run,
            table["damping"],
            stations=grids,
            units=table.get("units", "m-kg-s"),
            rigid_below_hz=table.get("rigid_below", 0.1),
            max_frequency_hz=table.get("max_frequency"),
            quasi_static_above_hz=table.get("quasi_static_above"),
            basic_to_body=table.get("basic_to_body", DECK_X_FORWARD_Y_PORT),
        )
    except (NastranInputError, ValueError) as err:
        if isinstance(err, ParameterError):
            raise ConfigError(f"modes (from {label}): {err.field}", err.value, err.valid) from None
        key = next(iter(files), "op2")
        raise ConfigError(f"modes.{key}", label, f"SOL 103 results jaxtaxi can use ({err})") from None
    _agree_with_aircraft(airframe, aircraft)
    return airframe


def _airframe_from_table(raw: dict, base: Path, aircraft: dict, stations: dict) -> Airframe:
    _keys(aircraft, "aircraft", {"mass", "roll_inertia", "pitch_inertia"}, {"name", "pilot_station", "gravity"})
    names = list(stations)
    xyz = np.stack([_vector3(stations[n], f"stations.{n}") for n in names]) if names else np.zeros((0, 3))
    freq, damp, shapes, mode_names, residual, rotations = _modes(raw["modes"], base, names)
    try:
        return Airframe(
            mass=aircraft["mass"],
            roll_inertia=aircraft["roll_inertia"],
            pitch_inertia=aircraft["pitch_inertia"],
            station_names=tuple(names),
            station_xyz=as_float(xyz),
            elastic_frequency=freq,
            elastic_damping=damp,
            elastic_shapes=shapes,
            elastic_names=mode_names,
            elastic_rotations=rotations,
            residual_flexibility=residual,
        )
    except ParameterError as err:
        field = (err.field.replace("elastic_frequency", "modes.mode.frequency").replace("elastic_damping", "modes.mode.damping")
                 .replace("residual_flexibility", "modes.residual_flexibility"))
        raise ConfigError(field if field.startswith("modes") else f"aircraft.{field}", err.value, err.valid) from None


def load_case(path) -> Case:
    """Read a case TOML file and build the `TaxiModel` (and runway) it describes."""
    path = Path(path)
    raw = _read_toml(path)
    modes = raw.get("modes")
    from_results = isinstance(modes, dict) and ("op2" in modes or "f06" in modes)
    from_bdf = isinstance(modes, dict) and "bdf" in modes and not from_results
    _keys(raw, "case", {"aircraft", "modes", "gears"} | (set() if from_bdf or from_results else {"stations"}),
          {"runway", "stations"})
    aircraft = raw["aircraft"]
    _keys(aircraft, "aircraft", set(), set(aircraft) if isinstance(aircraft, dict) else set())
    for key, valid in (("mass", "(0, inf) kg"), ("roll_inertia", "(0, inf) kg m^2"), ("pitch_inertia", "(0, inf) kg m^2"),
                       ("gravity", "(0, inf) m/s^2")):
        _optional_number(aircraft, key, "aircraft", valid)
    for key in ("name", "pilot_station"):
        if key in aircraft:
            _text(aircraft[key], f"aircraft.{key}")
    stations = raw.get("stations", {})
    _keys(stations, "stations", set(), set(stations))
    if from_results:
        _keys(aircraft, "aircraft", set(), {"name", "pilot_station", "gravity", "mass", "roll_inertia", "pitch_inertia"})
        airframe = _airframe_from_results(raw["modes"], path.parent, aircraft, stations)
    elif from_bdf:
        _keys(aircraft, "aircraft", set(), {"name", "pilot_station", "gravity", "mass", "roll_inertia", "pitch_inertia"})
        airframe = _airframe_from_bdf(raw["modes"], path.parent, aircraft, stations)
    else:
        airframe = _airframe_from_table(raw, path.parent, aircraft, stations)
    gears = raw["gears"]
    if not isinstance(gears, dict) or not gears:
        raise ConfigError("gears", gears, "one or more [gears.NAME] tables")
    built = [_gear(table, f"gears.{name}") for name, table in gears.items()]
    tire_models = {name: tire_model for name, (_, _, tire_model) in zip(gears, built)}
    if len(set(tire_models.values())) > 1:
        odd = next(name for name, m in tire_models.items() if m != built[0][2])
        raise ConfigError(f"gears.{odd}.tire.model", tire_models[odd],
                          f"{built[0][2]!r} as on gears.{next(iter(gears))}: every gear uses the same tire model "
                          "(the spring count is shared by the stacked gears)")
    try:
        model = TaxiModel.build(
            airframe,
            [g for _, g, _ in built],
            list(gears),
            [a for a, _, _ in built],
            pilot_station=aircraft.get("pilot_station", "pilot"),
            gravity=aircraft.get("gravity", STANDARD_GRAVITY),
        )
    except ParameterError as err:
        raise ConfigError(f"gears/aircraft {err.field}", err.value, err.valid) from None
    if built[0][2] == "single-spring":
        model = with_single_spring_tires(model)
    runway = _runway(raw.get("runway", {}), path.parent)
    return Case(str(aircraft.get("name", path.stem)), model, runway, path, raw)


def example_case_path(name: str = "gbj18.toml") -> Path:
    """Path of a shipped example case: ``gbj18.toml`` (modal set given as data),
    ``gbj18_fe.toml`` (modes computed from the Nastran stick model ``gbj18.bdf``), or the
    paper-like jet's ``paper_jet.toml`` (the paper's Sim 2) and ``paper_jet_sim1.toml`` (Sim 1)
    on ``paper_jet.bdf`` (see ``data/README.md``)."""
    return data_file(name)
