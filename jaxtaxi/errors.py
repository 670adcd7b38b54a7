"""Errors raised by jaxtaxi and the checks that raise them.

Every physical input is checked where it enters (a module constructor or the config loader).
A failed check names the field, the value and the valid range. Checks run only on concrete
values: inside `jax.jit` / `jax.vmap` the leaves are tracers and are not inspected.
"""

from __future__ import annotations

import math
import sys

import numpy as np


class ParameterError(ValueError):
    """An input value outside its valid range. ``field`` is the dotted name of the input."""

    def __init__(self, field: str, value, valid: str):
        self.field, self.value, self.valid = field, value, valid
        super().__init__(f"{field} = {_show(value)} is invalid: expected {valid}")

    def within(self, prefix: str) -> ParameterError:
        """The same error with ``prefix.`` put in front of the field name."""
        return ParameterError(f"{prefix}.{self.field}", self.value, self.valid)


class SimulationError(RuntimeError):
    """A solve that did not reach its end time, or whose state became non-finite."""


class JaxtaxiWarning(UserWarning):
    """An input jaxtaxi accepts but that is probably not what the user meant (a flat spot
    deeper than the tire's static deflection, a record whose magnitude suggests a unit
    mistake); the message says why and what to check."""


class FlatSpotWarning(JaxtaxiWarning):
    """A flat spot deeper than its tire's static deflection: the wheel unloads once per
    revolution (the paper's literal depths do this; flat spots of real tires are a few
    millimetres; or a depth or tire stiffness in the wrong unit)."""


def _plain(value):
    if isinstance(value, list | tuple):
        return type(value)(_plain(v) for v in value)
    return value.item() if isinstance(value, np.generic) else value


def _show(value) -> str:
    if type(value) in (list, tuple, dict, str, bool, int, float, type(None)):
        return repr(_plain(value))  # as the user wrote it (a TOML list stays a list)
    arr = np.asarray(value)
    if arr.ndim == 0:
        return repr(arr.item())
    return np.array2string(arr, precision=6, threshold=8)


def _is_tracer(value) -> bool:
    """Whether ``value`` is a JAX tracer (never, while JAX is not imported: this module imports
    no JAX, so that the command line starts light)."""
    jax = sys.modules.get("jax")
    return jax is not None and isinstance(value, jax.core.Tracer)


def _concrete(value, field: str) -> np.ndarray | None:
    if _is_tracer(value):
        return None
    arr = np.asarray(value)
    if arr.dtype.kind in "USOb":  # text or booleans: refused, never coerced
        raise ParameterError(field, value, "a number (not text or a boolean)")
    return arr.astype(float)


def is_concrete(*values) -> bool:
    """True when none of ``values`` is a JAX tracer (so cross-field checks can run)."""
    return not any(_is_tracer(v) for v in values)


def check_range(
    field: str,
    value,
    low: float = -math.inf,
    high: float = math.inf,
    *,
    low_open: bool = False,
    high_open: bool = False,
) -> None:
    """Raise `ParameterError` unless every element of ``value`` is finite and in the range."""
    arr = _concrete(value, field)
    if arr is None:
        return
    lo_ok = arr > low if low_open else arr >= low
    hi_ok = arr < high if high_open else arr <= high
    if not (np.all(np.isfinite(arr)) and np.all(lo_ok) and np.all(hi_ok)):
        lb = "(" if low_open else "["
        rb = ")" if high_open else "]"
        raise ParameterError(field, value, f"{lb}{low:g}, {high:g}{rb}")


def check_positive(field: str, value) -> None:
    """Raise unless ``value`` is finite and > 0."""
    check_range(field, value, 0.0, math.inf, low_open=True, high_open=True)


def check_nonnegative(field: str, value) -> None:
    """Raise unless ``value`` is finite and >= 0."""
    check_range(field, value, 0.0, math.inf, high_open=True)
