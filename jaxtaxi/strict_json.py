"""Strict JSON (RFC 8259: no NaN or Infinity) for everything jaxtaxi writes: ``--json`` output,
results-file metadata, sweep-store attributes, fit histories. A non-finite float becomes
``null``."""

from __future__ import annotations

import json
import math


def finite_json(value):
    """``value`` with numpy scalars and arrays as Python numbers and lists, tuples as lists
    and every non-finite float (NaN, +-inf) as ``None``."""
    if isinstance(value, dict):
        return {str(k): finite_json(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [finite_json(v) for v in value]
    if hasattr(value, "tolist") and not isinstance(value, str | bytes):  # numpy arrays and scalars
        return finite_json(value.tolist())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def json_text(value, **dumps) -> str:
    """Strict JSON for ``value`` (see `finite_json`); ``dumps``: `json.dumps` options such as
    ``indent`` or ``sort_keys``."""
    return json.dumps(finite_json(value), allow_nan=False, **dumps)
