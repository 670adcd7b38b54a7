"""``.csv`` results: one row per time sample, for spreadsheets and any tool that reads text.

Three ``#`` comment lines (the format version, ``meta_json: {...}`` and ``layout_json:
{...}``: `Run.layout` as JSON), then a header naming each column with its units,
``time [s],pilot_az [m/s^2],"tire_force_z[main_left,1] [N]",...`` (channels with dims
flattened by `flat_names`; names holding commas are quoted as CSV does), then the rows. Numbers
are written as Python's ``repr(float)``, the shortest text that reads back to the same double.

CSVs from other tools read too: an optional header (``name`` or ``name [units]``), optional
units row under it, ``#`` comment lines anywhere; without a header the first of several
columns is time and the others are ``column_2``, ...; one column alone is ``column_1``.
"""

from __future__ import annotations

import csv
import io
import json
import re
from pathlib import Path

import numpy as np

from ..physics.model import Channel
from ..strict_json import json_text
from .errors import ResultsFileError
from .run import FORMAT_VERSION, TIME_UNITS, Run, check_lengths, flat_names, from_layout, split_time

_META, _LAYOUT = "# meta_json: ", "# layout_json: "
_NAME_UNITS = re.compile(r"(.*\S)\s+[\[(]([^\[\]()]*)[\])]")


def to_bytes(run: Run) -> bytes:
    """The ``.csv`` file of ``run``."""
    assert run.time is not None  # write_run refuses a run without a time axis
    columns = run.flat_columns()
    header = [f"time [{TIME_UNITS}]"]
    for name in run.channels:
        units = run.specs[name].units
        suffix = "" if units is None else f" [{units}]"
        header += [column + suffix for column in flat_names(name, run.specs[name].dims, run.coords)]
    text = io.StringIO()
    text.write(f"# jaxtaxi results, format_version {FORMAT_VERSION}\n")
    text.write(_META + json_text(run.meta) + "\n")
    text.write(_LAYOUT + json_text(run.layout()) + "\n")
    csv.writer(text, lineterminator="\n").writerow(header)
    table = np.column_stack([run.time, *columns.values()])
    text.writelines(",".join(map(repr, row)) + "\n" for row in table.tolist())
    return text.getvalue().encode("utf-8")


def read(path) -> Run:
    """Read a jaxtaxi ``.csv`` results file or another tool's CSV."""
    try:
        lines = Path(path).read_text(encoding="utf-8-sig").splitlines()
    except UnicodeDecodeError as err:
        raise ResultsFileError(f"{path}: file", str(err), "UTF-8 text") from None
    texts = {prefix: line[len(prefix):] for line in lines for prefix in (_META, _LAYOUT) if line.startswith(prefix)}
    rows = [(number, line) for number, line in enumerate(lines, 1) if line.strip() and not line.lstrip().startswith("#")]
    if not rows:
        raise ResultsFileError(f"{path}: data rows", 0, ">= 1")
    header, units_row = None, None
    if not _numeric(rows[0][1]):
        header, rows = _cells(rows[0][1]), rows[1:]
        if rows and not _numeric(rows[0][1]):
            units_row, rows = [_strip_units(u) for u in _cells(rows[0][1])], rows[1:]
    table = _table(rows, header, path)
    n_columns = table.shape[1]
    if header is None:
        header = ["time", *(f"column_{k}" for k in range(2, n_columns + 1))] if n_columns > 1 else ["column_1"]
    if units_row is not None and len(units_row) != len(header):
        raise ResultsFileError(f"{path}: units row columns", len(units_row), f"{len(header)} (as in the header)")
    names, units = [], {}
    for k, cell in enumerate(header):
        match = _NAME_UNITS.fullmatch(cell.strip())
        name = match.group(1) if match else cell.strip()
        given = match.group(2).strip() if match else (units_row[k] if units_row else "")
        names.append(name)
        units[name] = given or None
    if len(set(names)) != len(names):
        raise ResultsFileError(f"{path}: header", names, "distinct column names")
    columns = dict(zip(names, table.T))
    if _LAYOUT in texts:
        meta = json.loads(texts.get(_META, "{}"))
        return _jaxtaxi_run(json.loads(texts[_LAYOUT]), columns, meta, path)
    time, columns = split_time(columns, units, path)
    specs = {n: Channel("", units[n]) for n in columns}
    meta = json.loads(texts[_META]) if _META in texts else {}
    return check_lengths(Run(time, columns, specs, {}, meta), path)


def _jaxtaxi_run(layout: dict, columns: dict, meta: dict, path) -> Run:
    arrays = {}
    for name, entry in layout["channels"].items():
        wanted = flat_names(name, tuple(entry["dims"]), layout["coords"])
        missing = [c for c in wanted if c not in columns]
        if missing:
            raise ResultsFileError(f"{path}: column", missing[0], f"present, as the file's layout_json lists it; found {sorted(columns)}")
        arrays[name] = np.column_stack([columns[c] for c in wanted])
    return from_layout(layout, columns["time"], arrays, meta, path)


def _cells(line: str) -> list:
    return next(csv.reader([line]))


def _numeric(line: str) -> bool:
    try:
        [float(cell) for cell in _cells(line)]
    except ValueError:
        return False
    return True


def _strip_units(cell: str) -> str:
    return cell.strip().strip("[]()").strip()


def _table(rows: list, header: list | None, path) -> np.ndarray:
    """The numeric rows (line number, text) as an (n, k) array, k the header's length (else the
    first row's); names the first bad line."""
    if not rows:
        raise ResultsFileError(f"{path}: data rows", 0, ">= 1 below the header")
    n_columns, like = (len(header), "the header") if header else (rows[0][1].count(",") + 1, "the first row")
    for number, line in rows:
        if line.count(",") + 1 != n_columns:
            raise ResultsFileError(f"{path}: line {number} columns", line.count(",") + 1, f"{n_columns}, as in {like}")
    try:
        return np.loadtxt([line for _, line in rows], delimiter=",", ndmin=2, dtype=float)
    except ValueError:
        number, line = next((n, ln) for n, ln in rows if not _numeric(ln))
        raise ResultsFileError(f"{path}: line {number}", line[:80], "comma-separated numbers") from None
