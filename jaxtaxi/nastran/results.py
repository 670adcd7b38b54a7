"""Nastran SOL 103 results: eigenvalues and eigenvectors from OP2 (pyNastran), the REAL
EIGENVALUES table from f06 text.

pyNastran 1.3.4's OP2 modules do ``from numpy import in1d``, which numpy 2.4 removed.
``_op2_reader`` therefore imports them with ``numpy.in1d`` defined for the duration of the import
only (as ``np.isin`` on the flattened input, which is what ``in1d`` computed) and removes it
again, so no other code sees a patched numpy. The OP2 code paths jaxtaxi uses (eigenvalue and
eigenvector tables) do not call ``in1d`` at run time.
"""

from __future__ import annotations

import contextlib
import logging
import re
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import NastranInputError

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class EigenvalueTable:
    """REAL EIGENVALUES table: mode numbers (n,), eigenvalues (n,) in rad^2/s^2,
    generalized_mass (n,) and generalized_stiffness (n,)."""

    modes: np.ndarray
    eigenvalues: np.ndarray
    generalized_mass: np.ndarray
    generalized_stiffness: np.ndarray

    @property
    def frequencies_hz(self) -> np.ndarray:
        return np.sqrt(np.clip(self.eigenvalues, 0.0, None)) / (2.0 * np.pi)


@dataclass(frozen=True)
class Sol103Modes:
    """SOL 103 modes from an OP2: eigenvalues (n,) rad^2/s^2, grid_ids (g,), shapes
    (n, g, 6) float64 [T1 T2 T3 R1 R2 R3] in each grid's output (global) frame, and
    generalized_mass (n,) when the OP2 holds a LAMA table, else None."""

    eigenvalues: np.ndarray
    grid_ids: np.ndarray
    shapes: np.ndarray
    generalized_mass: np.ndarray | None

    def mass_normalised(self, generalized_mass: np.ndarray | None = None, rtol: float = 1e-3) -> Sol103Modes:
        """Shapes scaled to unit generalised mass.

        Uses ``generalized_mass`` (e.g. from the f06 table) or the OP2's own; checks that both agree
        within ``rtol`` when both exist. Raises NastranInputError when neither is available.
        """
        own = self.generalized_mass
        gm = own if generalized_mass is None else np.asarray(generalized_mass, dtype=np.float64)
        if gm is None:
            raise NastranInputError("OP2 holds no generalized masses (no LAMA table): pass them, e.g. from the f06")
        if gm.shape != self.eigenvalues.shape:
            raise NastranInputError(f"generalized_mass has shape {gm.shape}, expected {self.eigenvalues.shape}")
        if not np.all(gm > 0):
            raise NastranInputError(f"generalized masses must be > 0, got min {gm.min()}")
        if own is not None and generalized_mass is not None and not np.allclose(own, gm, rtol=rtol):
            raise NastranInputError("generalized masses given disagree with the OP2's LAMA table")
        return Sol103Modes(self.eigenvalues, self.grid_ids, self.shapes / np.sqrt(gm)[:, None, None], np.ones_like(gm))


@contextlib.contextmanager
def _numpy_in1d():
    added = not hasattr(np, "in1d")
    if added:
        np.in1d = lambda ar1, ar2, assume_unique=False, invert=False: np.isin(  # type: ignore[attr-defined]
            np.ravel(ar1), ar2, assume_unique=assume_unique, invert=invert)
    try:
        yield
    finally:
        if added:
            del np.in1d


def _op2_reader():
    with _numpy_in1d():
        from cpylog import SimpleLogger  # pyNastran's logger package
        from pyNastran.op2.op2 import read_op2
    return read_op2, SimpleLogger


def read_op2_modes(path: str | Path, subcase: int | None = None) -> Sol103Modes:
    """Eigenvalues and eigenvectors of one subcase (default: the first) of a SOL 103 OP2.

    Eigenvalues come from the LAMA table when present, otherwise from the eigenvector object.
    """
    path = Path(path)
    if not path.is_file():
        raise NastranInputError(f"OP2 file {path} does not exist")
    read_op2, logger = _op2_reader()
    try:
        with warnings.catch_warnings():  # pyNastran 1.3.4 uses the deprecated np.chararray
            warnings.filterwarnings("ignore", message=".*chararray", category=DeprecationWarning)
            op2 = read_op2(str(path), build_dataframe=False, debug=False, log=logger(level="error"))
    except Exception as exc:  # pyNastran raises many exception types for unreadable files
        raise NastranInputError(f"{path} is not a readable Nastran OP2 file: {exc}") from exc
    if not op2.eigenvectors:
        raise NastranInputError(f"{path}: the OP2 holds no eigenvectors (not SOL 103 output with DISP=ALL?)")
    keys = sorted(op2.eigenvectors)
    key = keys[0] if subcase is None else subcase
    if key not in op2.eigenvectors:
        raise NastranInputError(f"{path}: subcase {subcase} not in the OP2 (has {keys})")
    vec = op2.eigenvectors[key]
    grid = vec.node_gridtype[:, 1] == 1
    if not grid.all():
        log.info("%s: %d non-GRID points (scalar/extra) dropped", path, int((~grid).sum()))
    eig = np.asarray(vec.eigns, dtype=np.float64)
    gen_mass = None
    for table in op2.eigenvalues.values():
        if len(table.eigenvalues) == len(eig):
            eig = np.asarray(table.eigenvalues, dtype=np.float64)
            gen_mass = np.asarray(table.generalized_mass, dtype=np.float64)
            break
    return Sol103Modes(eig, np.asarray(vec.node_gridtype[grid, 0], dtype=np.int64),
                       np.asarray(vec.data[:, grid, :6], dtype=np.float64), gen_mass)


_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE]?[-+]\d+)?"
_ROW = re.compile(rf"^\s*(\d+)\s+(\d+)\s+({_NUMBER})\s+({_NUMBER})\s+({_NUMBER})\s+({_NUMBER})\s+({_NUMBER})\s*$")


def _float(text: str) -> float:
    return float(re.sub(r"(?<=\d)([-+]\d+)$", r"E\1", text) if "E" not in text.upper() else text)


def _table_rows(lines: list[str], start: int) -> tuple[list[list[float]], int]:
    """Rows of the REAL EIGENVALUES table whose header is line ``start``, across page breaks;
    returns the rows and the index of the first line after the table."""
    rows: list[list[float]] = []
    in_page_header = False
    i = start + 1
    for i in range(start + 1, len(lines)):
        line = lines[i]
        if line.startswith("1"):  # form feed: page title lines follow until a '0' carriage control
            in_page_header = True
            continue
        if in_page_header:
            in_page_header = not line.startswith("0")
            continue
        match = _ROW.match(line)
        if match:
            values = [_float(g) for g in match.groups()]
            if rows and values[0] != rows[-1][0] + 1:
                return rows, i
            rows.append(values)
        elif not line.strip() or "R E A L   E I G E N V A L U E S" in line or re.search(
                r"\bMODE\b.*EXTRACTION|NO\..*ORDER", line):
            continue
        elif rows:
            return rows, i
    return rows, i + 1


def read_f06_eigenvalues(path: str | Path, occurrence: int = 0) -> EigenvalueTable:
    """REAL EIGENVALUES table (the ``occurrence``-th in the file, 0 = first) from f06 text.

    A table may continue over pages (its header repeated); rows are
    ``MODE ORDER EIGENVALUE RADIANS CYCLES GENMASS GENSTIFF``.
    """
    path = Path(path)
    try:
        lines = path.read_text(errors="replace").splitlines()
    except OSError as exc:
        raise NastranInputError(f"f06 file {path} cannot be read: {exc}") from exc
    heads = [i for i, line in enumerate(lines) if "R E A L   E I G E N V A L U E S" in line]
    tables = []
    for i in heads:
        if tables and i < tables[-1][1]:
            continue  # a continuation page of the previous table
        tables.append(_table_rows(lines, i))
    if len(tables) <= occurrence:
        raise NastranInputError(f"{path}: no REAL EIGENVALUES table number {occurrence} ({len(tables)} found)")
    rows = tables[occurrence][0]
    if not rows:
        raise NastranInputError(f"{path}: REAL EIGENVALUES table has no rows")
    data = np.array(rows)
    return EigenvalueTable(data[:, 0].astype(np.int64), data[:, 2], data[:, 5], data[:, 6])


def modal_model_from_op2(modes: Sol103Modes, fe=None, generalized_mass: np.ndarray | None = None,
                         rigid_below_hz: float = 0.01):
    """ModalModel (unit generalised mass, shapes in basic) from OP2 modes.

    ``generalized_mass``: per-mode generalised masses (e.g. from the f06) when the OP2 has no LAMA
    table. ``fe`` (FEModel of the same deck): rotates shapes from the grids' CD frames to basic and
    checks phi^T M phi = 1 (rtol 1e-3, single-precision OP2); without it the OP2's output frames
    are taken as basic (true when every CD is 0 or with PARAM,OUGCORD,BASIC). Modes below
    ``rigid_below_hz`` are marked rigid.
    """
    from .modes import ModalModel

    normed = modes.mass_normalised(generalized_mass)
    shapes: dict[int, np.ndarray] = {}
    full = None if fe is None else np.zeros((fe.n_dof, len(normed.eigenvalues)))
    for k, gid in enumerate(normed.grid_ids):
        block = normed.shapes[:, k, :].T  # (6, n)
        if fe is not None:
            i = fe.grid_index(int(gid), what="OP2 grid")
            full[6 * i : 6 * i + 6] = block
            rot = fe.cd_axes[i]
            block = np.vstack([rot @ block[:3], rot @ block[3:]])
        shapes[int(gid)] = block
    if full is not None:
        gen = np.einsum("ij,ij->j", full, fe.mass @ full)
        if not np.allclose(gen, 1.0, rtol=1e-3):
            worst = int(np.argmax(np.abs(gen - 1.0)))
            raise NastranInputError(f"OP2 mode {worst + 1}: generalised mass with the BDF's mass matrix is "
                                    f"{gen[worst]:.6g}, expected 1 (OP2 and BDF do not match?)")
    lam = normed.eigenvalues
    rigid = np.abs(lam) < (2 * np.pi * rigid_below_hz) ** 2
    lam = np.where(rigid, 0.0, lam)
    freq = np.sqrt(np.clip(lam, 0.0, None)) / (2 * np.pi)
    names = tuple(f"{'rigid' if r else 'mode'} {k + 1}" for k, r in enumerate(rigid))
    return ModalModel(freq, lam, shapes, rigid, names, "normal")
