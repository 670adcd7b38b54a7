"""Public names imported on first use (PEP 562): every package of jaxtaxi re-exports its names
this way, so importing a package (and the command line, which imports every command's module to
build its parser) loads none of its modules until a name is used.

A package's ``__init__`` holds its table of public names and::

    __all__ = sorted(_EXPORTS)

    def __getattr__(name):
        return load(__name__, _EXPORTS, name)
"""

from __future__ import annotations

import importlib
import sys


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
