"""``.mat`` results (Matlab v5 format via `scipy.io.savemat`, compressed).

Variables: ``time`` [s] (a column) and one per channel under its name, shape (n_t, *dims);
structs ``units`` (name -> units text, ``time`` included), ``long_name`` (name -> description),
``dims`` (name -> its dims after time, comma-separated, ``''`` for a time series) and ``coords``
(dim -> labels: a cell array of names, or wheel numbers); ``meta_json`` (the run metadata as
JSON text) and ``format_version``.

Files from other tools read too: every numeric variable with more than one element is a
channel (row or column vectors alike; fields of a 1 x 1 struct as ``struct.field``), the one
named ``t`` or ``time...`` is the time axis, and a ``units`` struct, where present, gives the
units. Text and cell variables are ignored.
"""

from __future__ import annotations

import io
import json
import re

import numpy as np
import scipy.io

from ..physics.model import Channel
from ..strict_json import json_text
from .errors import ResultsFileError
from .run import FORMAT_VERSION, TIME_UNITS, Run, as_vector, check_lengths, from_layout, split_time

_STRUCTS = ("units", "long_name", "dims", "coords")
_RESERVED = {"time", *_STRUCTS, "meta_json", "format_version"}
_MATLAB_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,62}")


def to_bytes(run: Run) -> bytes:
    """The ``.mat`` file of ``run`` (channel names must be Matlab variable names)."""
    for name in [*run.channels, *run.coords]:
        if not _MATLAB_NAME.fullmatch(name) or name in _RESERVED:
            raise ResultsFileError(
                "channel name for .mat", name,
                f"a Matlab variable name (a letter, then letters, digits or _, at most 63) other than {sorted(_RESERVED)}",
            )
    specs = run.specs
    variables = {
        "time": run.time,
        **run.channels,
        "units": {"time": TIME_UNITS, **{n: s.units for n, s in specs.items() if s.units is not None}},
        "long_name": {n: s.description for n, s in specs.items()},
        "dims": {n: ",".join(s.dims) for n, s in specs.items()},
        "meta_json": json_text(run.meta),
        "format_version": FORMAT_VERSION,
    }
    if run.coords:  # savemat writes an empty struct as an unreadable [[None]]
        variables["coords"] = {d: _cell(labels) for d, labels in run.coords.items()}
    buffer = io.BytesIO()
    scipy.io.savemat(buffer, variables, do_compression=True, oned_as="column")
    return buffer.getvalue()


def _cell(labels) -> np.ndarray:
    """Text labels as a cell array, integer labels as a numeric vector."""
    if all(isinstance(label, str) for label in labels):
        return np.array(labels, dtype=object)
    return np.asarray(labels, dtype=np.int64)


def read(path) -> Run:
    """Read a jaxtaxi ``.mat`` results file or another tool's ``.mat`` (v5/v7)."""
    try:
        variables = scipy.io.loadmat(path, squeeze_me=False, chars_as_strings=True)
    except NotImplementedError:  # scipy's answer to v7.3 (HDF5) files
        raise ResultsFileError(f"{path}: file", "Matlab v7.3 (HDF5)", "Matlab v5/v7 (save with -v7)") from None
    except Exception as err:  # scipy's parser raises many types (ValueError, IndexError, zlib.error, ...)
        raise ResultsFileError(f"{path}: file", f"{type(err).__name__}: {err}", "a complete Matlab v5/v7 .mat file; it is truncated or corrupt") from None
    variables = {k: v for k, v in variables.items() if not k.startswith("__")}
    structs = {k: _fields(variables.pop(k), k, path) for k in _STRUCTS if k in variables}
    units = {k: _text(v, f"{path}: units.{k}") for k, v in structs.get("units", {}).items()}
    meta = json.loads(_text(variables.pop("meta_json"), f"{path}: meta_json")) if "meta_json" in variables else {}
    if "dims" in structs and "format_version" in variables:
        return _jaxtaxi_run(variables, structs, units, meta, path)
    time, arrays = split_time(_numeric(variables, "", path), units, path)
    arrays = {n: as_vector(a, f"{path}: {n}.shape") for n, a in arrays.items()}
    specs = {n: Channel("", units.get(n)) for n in arrays}
    return check_lengths(Run(time, arrays, specs, {}, meta), path)


def _jaxtaxi_run(variables: dict, structs: dict, units: dict, meta: dict, path) -> Run:
    long_names = structs.get("long_name", {})
    layout = {
        "channels": {
            name: {
                "units": units.get(name),
                "dims": [d for d in _text(dims, f"{path}: dims.{name}").split(",") if d],
                "long_name": _text(long_names[name], f"{path}: long_name.{name}") if name in long_names else "",
            }
            for name, dims in structs["dims"].items()
        },
        "coords": {d: _labels(v, f"{path}: coords.{d}") for d, v in structs.get("coords", {}).items()},
    }
    if "time" not in variables:
        raise ResultsFileError(f"{path}: variables", sorted(variables), "a 'time' variable in a jaxtaxi .mat")
    time = as_vector(variables["time"], f"{path}: time.shape")
    return from_layout(layout, time, variables, meta, path)


def _fields(value, name: str, path) -> dict:
    """The fields of a 1 x 1 struct ``value``."""
    if not (isinstance(value, np.ndarray) and value.dtype.names):
        raise ResultsFileError(f"{path}: {name}", type(value).__name__ if not isinstance(value, np.ndarray) else str(value.dtype), "a struct")
    if value.shape != (1, 1):
        raise ResultsFileError(f"{path}: struct {name!r} shape", value.shape, "(1, 1): one struct, not a struct array")
    return {field: value[0, 0][field] for field in value.dtype.names}


def _numeric(variables: dict, prefix: str, path) -> dict:
    """Numeric arrays with more than one element, by (dotted) name; 1 x 1 structs recursed."""
    arrays = {}
    for name, value in variables.items():
        full = prefix + name
        if not isinstance(value, np.ndarray):
            raise ResultsFileError(f"{path}: {full}", type(value).__name__, "a numeric array, text, cell or struct")
        if value.dtype.names:
            arrays.update(_numeric(_fields(value, full, path), full + ".", path))
        elif value.dtype.kind in "fiu" and value.size > 1:
            arrays[full] = value
        elif value.dtype.kind == "c":
            raise ResultsFileError(f"{path}: {full}", "complex", "real values")
    return arrays


def _text(value, field: str) -> str:
    """A Matlab char row as str (``''`` when empty)."""
    if isinstance(value, np.ndarray) and value.dtype.kind == "U" and value.size <= 1:
        return str(value.reshape(-1)[0]) if value.size else ""
    raise ResultsFileError(field, getattr(value, "shape", type(value).__name__), "one row of text")


def _labels(value, field: str) -> list:
    """Coordinate labels: a cell array of text, or a numeric vector of integers."""
    if value.dtype == object:
        return [_text(v, field) for v in value.reshape(-1)]
    if value.dtype.kind in "iu":
        return [int(v) for v in value.reshape(-1)]
    raise ResultsFileError(field, str(value.dtype), "a cell array of names or integer labels")
