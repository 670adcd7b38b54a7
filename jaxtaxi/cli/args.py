"""Checked argument types for the ``jaxtaxi`` commands: a malformed or out-of-range number is
refused by the parser (exit 2, one line naming the option, the value and the valid range),
never coerced or silently replaced (``--n-modes 0`` is an error, not "the deck's count")."""

from __future__ import annotations

import argparse
import math


def _number(text: str, kind=float):
    try:
        value = kind(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is invalid: valid range is {'an integer' if kind is int else 'a number'}") from None
    if kind is float and not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is invalid: valid range is a finite number")
    return value


def positive_float(text: str) -> float:
    """A finite number > 0."""
    value = _number(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"{value!r} is invalid: valid range is (0, inf)")
    return value


def nonnegative_float(text: str) -> float:
    """A finite number >= 0."""
    value = _number(text)
    if not value >= 0:
        raise argparse.ArgumentTypeError(f"{value!r} is invalid: valid range is [0, inf)")
    return value


def positive_int(text: str) -> int:
    """An integer >= 1."""
    value = _number(text, int)
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value!r} is invalid: valid range is integers >= 1")
    return value


def nonnegative_int(text: str) -> int:
    """An integer >= 0."""
    value = _number(text, int)
    if value < 0:
        raise argparse.ArgumentTypeError(f"{value!r} is invalid: valid range is integers >= 0")
    return value


def sample_rate(text: str) -> float:
    """An output or sample rate [Hz] of at least `jaxtaxi.constants.MIN_SAMPLE_RATE`."""
    from ..constants import MIN_SAMPLE_RATE

    value = _number(text)
    if not value >= MIN_SAMPLE_RATE:
        raise argparse.ArgumentTypeError(
            f"{value!r} is invalid: valid range is [{MIN_SAMPLE_RATE:g}, inf) Hz (bands up to 89 Hz need it)")
    return value


def add_json_option(parser: argparse.ArgumentParser, what: str = "the result") -> None:
    """``--json``: print ``what`` as one JSON object on stdout (errors too, see `jaxtaxi.cli.errors`)."""
    parser.add_argument("--json", action="store_true", help=f"print {what} as one JSON object")


def add_output_rate_option(parser: argparse.ArgumentParser) -> None:
    """``--output-rate``: the output sample rate [Hz], checked by `sample_rate`."""
    from ..constants import DEFAULT_OUTPUT_RATE, MIN_SAMPLE_RATE

    parser.add_argument("--output-rate", type=sample_rate, default=DEFAULT_OUTPUT_RATE,
                        help=f"output sample rate [Hz] (>= {MIN_SAMPLE_RATE:g}; default {DEFAULT_OUTPUT_RATE:g})")
