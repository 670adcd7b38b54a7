"""``.npz`` results (numpy ``savez``): one array per channel, read without pickle.

Arrays ``time`` [s] and one per channel under its name, ``meta_json`` (a 0-d string: the run
metadata as JSON) and ``layout_json`` (a 0-d string: `Run.layout`, units, dims and labels).
Format-1 files (no ``layout_json``; ``format_version`` 1 in ``meta_json``) and plain ``.npz``
records (e.g. ``time`` and ``acceleration``) read too (see `legacy_run`); a plain record's
arrays carry no units, even under jaxtaxi's channel names (a foreign ``pilot_az`` may be in g),
so they must be declared (``jaxtaxi comfort --units``). Object arrays are refused, never
unpickled.
"""

from __future__ import annotations

import io
import json
import zipfile

import numpy as np

from ..strict_json import json_text
from .errors import ResultsFileError
from .run import Run, check_lengths, from_layout, legacy_run, split_time

_TEXT_KEYS = ("meta_json", "layout_json")


def to_bytes(run: Run) -> bytes:
    """The ``.npz`` file of ``run``."""
    assert run.time is not None  # write_run refuses a run without a time axis
    buffer = io.BytesIO()
    np.savez(
        buffer,
        time=run.time,
        **run.channels,
        meta_json=np.asarray(json_text(run.meta)),
        layout_json=np.asarray(json_text(run.layout())),
    )
    return buffer.getvalue()


def read(path) -> Run:
    """Read an ``.npz`` results file or plain record."""
    try:
        with open(path, "rb") as fh, np.load(fh, allow_pickle=False) as data:  # own handle: np.load leaks it on a bad zip
            arrays = {k: data[k] for k in data.files}
        for key, array in arrays.items():
            wanted = "U" if key in _TEXT_KEYS else "biuf"
            if array.dtype.kind not in wanted:
                raise ResultsFileError(f"{path}: array {key}", f"dtype {array.dtype}",
                                       "text (a JSON string)" if key in _TEXT_KEYS else "a numeric array")
        texts = {k: json.loads(str(arrays.pop(k))) for k in _TEXT_KEYS if k in arrays}
    except json.JSONDecodeError as err:
        raise ResultsFileError(f"{path}: metadata", f"{type(err).__name__}: {err}", "JSON as jaxtaxi writes it") from None
    except ValueError as err:
        if "allow_pickle" in str(err):
            raise ResultsFileError(f"{path}: arrays", "object arrays", "numeric arrays (jaxtaxi never unpickles)") from None
        raise _corrupt(path, err) from None
    except (OSError, EOFError, zipfile.BadZipFile) as err:
        raise _corrupt(path, err) from None
    meta = texts.get("meta_json", {})
    if "layout_json" in texts:
        return from_layout(texts["layout_json"], arrays.pop("time"), arrays, meta, path)
    jaxtaxi_file = meta.pop("format_version", None) is not None  # a format-1 jaxtaxi file, not another tool's arrays
    time, arrays = split_time(arrays, {}, path)
    return check_lengths(legacy_run(time, arrays, meta, path, known_units=jaxtaxi_file), path)


def _corrupt(path, err: Exception) -> ResultsFileError:
    return ResultsFileError(f"{path}: file", f"{type(err).__name__}: {err}", "a complete .npz file (numpy savez); it is truncated or corrupt")

