"""Atomic file writes: a crash never leaves a half-written file under the final name, and a
file the user could not overwrite is never replaced.

The bytes go to a temporary file beside the target (``.NAME.<pid>.<random>.tmp``, ``pid`` the
writing process), are flushed to disk and renamed over the target. A new file gets the
permissions a plain ``open(..., "w")`` would give (0o666 less the user's umask); a replaced file
keeps its mode (and, for the superuser, its owner). A write killed before the rename (SIGKILL,
power loss) leaves its temporary file behind; the next write of the same target removes every
such leftover whose process is gone.

A rename replaces any file the folder lets us replace, so the target is checked first
(`replace_refusal`): a read-only file (no write bit), a file the user may not write, a file of
another user (a rename would make it the writer's), an immutable or append-only file, or
something that is not a regular file is refused with `ParameterError` naming the target.
"""

from __future__ import annotations

import errno
import glob
import os
import stat
import tempfile
from collections.abc import Callable
from pathlib import Path

from .errors import ParameterError


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    return True


def remove_stale_temporaries(path) -> list[Path]:
    """Remove the temporary files of earlier, killed writes of ``path`` (``.NAME.*.tmp`` beside
    it whose writing process no longer runs); returns the removed paths."""
    path = Path(path)
    prefix = f".{path.name}."
    removed = []
    for name in glob.glob(os.path.join(glob.escape(str(path.parent)), glob.escape(prefix) + "*.tmp")):
        tag = os.path.basename(name)[len(prefix):].split(".", 1)[0]
        if tag.isdigit() and (int(tag) == os.getpid() or _alive(int(tag))):
            continue  # a write in progress
        try:
            os.unlink(name)
            removed.append(Path(name))
        except OSError:
            pass
    return removed


def replace_refusal(path) -> str | None:
    """Why the existing file ``path`` must not be replaced, or ``None`` (also when it does not
    exist). Symbolic links are followed: the file they name is the target."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return None
    if not stat.S_ISREG(st.st_mode):
        return "it exists and is not a regular file"
    mode = stat.filemode(st.st_mode)
    if not st.st_mode & (stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH):
        return f"it is read-only ({mode})"
    euid = os.geteuid()
    if euid != 0 and st.st_uid != euid:
        return f"it belongs to another user (uid {st.st_uid}, {mode}); replacing it would make it yours"
    try:
        os.close(os.open(path, os.O_WRONLY | os.O_APPEND))  # opening writes nothing; refused for immutable files
    except OSError as err:
        if err.errno == errno.EPERM:
            return "it is immutable or append-only (see lsattr)"
        return f"it cannot be written ({err.strerror or err})"
    return None


def check_replaceable(path, field: str = "output file") -> None:
    """Raise `ParameterError` naming ``field`` and ``path`` when ``path`` exists and must not be
    replaced (see `replace_refusal`)."""
    reason = replace_refusal(path)
    if reason is not None:
        raise ParameterError(field, str(path), f"a file jaxtaxi may replace, or a new name ({reason})")


def atomic_write(path, write: Callable[[str], None], field: str = "output file") -> None:
    """Make ``path`` by calling ``write(temporary_path)`` and renaming the result over it (see
    the module docstring); ``field`` names the target in a refusal."""
    path = Path(os.path.realpath(path))
    check_replaceable(path, field)
    path.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_temporaries(path)
    try:
        old = os.stat(path)
    except FileNotFoundError:
        old = None
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.{os.getpid()}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        write(tmp)
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.chmod(tmp, stat.S_IMODE(old.st_mode) if old else 0o666 & ~_umask())
        if old is not None and os.geteuid() == 0:
            os.chown(tmp, old.st_uid, old.st_gid)
        try:
            os.replace(tmp, path)
        except OSError as err:
            raise ParameterError(field, str(path), f"a file jaxtaxi may replace ({err.strerror or err})") from None
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_write_bytes(path, data: bytes, field: str = "output file") -> None:
    """Write ``data`` to ``path`` via a temporary file and an atomic rename."""

    def write(tmp: str) -> None:
        with open(tmp, "wb") as fh:
            fh.write(data)

    atomic_write(path, write, field)
