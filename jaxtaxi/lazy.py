"""Public names imported on first use (PEP 562): every package of jaxtaxi re-exports its names
this way, so importing a package (and the command line, which imports every command's module to
build its parser) loads none of its modules until a name is used.

A package's ``__init__`` holds its table of public names (name -> the submodule that defines
it) and one line::

    __getattr__, __dir__, __all__ = exports(__name__, _EXPORTS)
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable
from typing import Any


def load(package: str, exports: dict[str, str], name: str):
    """The attribute ``name`` of ``package``: a public name (``exports``: name -> the submodule,
    relative to ``package``, that defines it), cached in the package once loaded, or a
    submodule; else `AttributeError`."""
    if name in exports:
        value = getattr(importlib.import_module(f".{exports[name]}", package), name)
        setattr(sys.modules[package], name, value)
        return value
    try:  # a submodule, e.g. jaxtaxi.config
        return importlib.import_module(f".{name}", package)
    except ModuleNotFoundError as err:
        if err.name != f"{package}.{name}":
            raise
        raise AttributeError(f"module {package!r} has no attribute {name!r}") from None


def exports(package: str, table: dict[str, str]) -> tuple[Callable[[str], Any], Callable[[], list[str]], list[str]]:
    """The module-level ``__getattr__`` (PEP 562, `load`), ``__dir__`` and ``__all__`` of
    ``package`` with the public names ``table``."""
    names = sorted(table)
    return (lambda name: load(package, table, name)), (lambda: list(names)), names
