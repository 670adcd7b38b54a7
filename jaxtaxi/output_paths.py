"""Output paths checked before any work, so a long run is never lost to a bad ``--out``.

- An output **file** (``jaxtaxi simulate --out``, ``convert OUT``, ``runway --out``) must name
  a file in an existing, writable folder; a folder given where a file belongs is an error (the
  extension picks the format, so jaxtaxi does not invent a name inside it). An existing file
  there must be one the user could overwrite (`jaxtaxi.atomic.replace_refusal`).
- An output **folder** (``demo --out``, ``comfort --out``, ``modes --out``) is created when
  missing, below an existing writable folder; an existing file there is an error.

Writability is probed by creating and removing a file, which also holds for the superuser and
for read-only file systems (where permission bits alone would say "writable").
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from .atomic import check_replaceable
from .errors import ParameterError


def _probe(folder: Path) -> str | None:
    """None when a file can be created in ``folder``; else the operating system's reason."""
    try:
        fd, name = tempfile.mkstemp(prefix=".jaxtaxi-write-probe.", dir=folder)
    except OSError as err:
        return err.strerror or str(err)
    os.close(fd)
    os.unlink(name)
    return None


def check_output_file(path, field: str = "--out", *, replacing: bool = True) -> Path:
    """``path`` as a `Path` when a file can be written there (and, with ``replacing``, an
    existing file there may be replaced); else a `ParameterError` naming ``field``, the path and
    what is valid."""
    path = Path(path)
    if path.is_dir():
        raise ParameterError(field, str(path), f"a file name, not a folder (e.g. {path / ('run' + (path.suffix or '.npz'))})")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        what = "not a folder" if folder.exists() else "does not exist"
        raise ParameterError(field, str(path), f"a file in an existing folder ({folder} {what}; create it first)")
    reason = _probe(folder)
    if reason is not None:
        raise ParameterError(field, str(path), f"a file in a writable folder ({folder}: {reason})")
    if replacing:
        check_replaceable(path, field)
    return path


def check_output_folder(path, field: str = "--out") -> Path:
    """``path`` as a `Path` of an existing writable folder, created (with its parents) when
    missing; else a `ParameterError`."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ParameterError(field, str(path), "a folder (this is a file)")
    existing = path
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        raise ParameterError(field, str(path), f"a folder below an existing folder ({existing} is a file)")
    reason = _probe(existing)
    if reason is not None:
        raise ParameterError(field, str(path), f"a writable folder ({existing}: {reason})")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise ParameterError(field, str(path), f"a folder jaxtaxi can create ({err.strerror or err})") from None
    return path
