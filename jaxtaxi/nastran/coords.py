"""Rectangular coordinate systems (CORD2R) resolved to the basic frame.

A resolved system is an origin ``o`` (3,) and a rotation ``R`` (3, 3) whose columns are the
system's unit axes expressed in basic, so that ``x_basic = o + R @ x_local`` and a vector
``v_basic = R @ v_local``.
"""

from __future__ import annotations

import numpy as np

from .errors import NastranInputError


def _axes_from_points(a: np.ndarray, b: np.ndarray, c: np.ndarray, cid: int) -> np.ndarray:
    """Axes (columns) from CORD2R points: origin A, z-axis point B, xz-plane point C (basic)."""
    z = b - a
    nz = np.linalg.norm(z)
    if nz == 0.0:
        raise NastranInputError(f"CORD2R {cid}: points A and B coincide; the z axis is undefined")
    z = z / nz
    x = (c - a) - np.dot(c - a, z) * z
    nx = np.linalg.norm(x)
    if nx <= 1e-12 * max(np.linalg.norm(c - a), 1.0):
        raise NastranInputError(f"CORD2R {cid}: point C lies on the z axis; the x axis is undefined")
    x = x / nx
    y = np.cross(z, x)
    return np.column_stack([x, y, z])


def resolve_coords(coord_cards: dict) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """Resolve pyNastran coordinate cards to ``{cid: (origin (3,), R (3, 3))}`` in basic.

    Only CORD2R is supported (``cid`` 0 is basic); chains of reference systems (RID) are followed.
    """
    resolved: dict[int, tuple[np.ndarray, np.ndarray]] = {0: (np.zeros(3), np.eye(3))}
    unsupported = sorted({c.type for cid, c in coord_cards.items() if cid != 0 and c.type != "CORD2R"})
    if unsupported:
        raise NastranInputError(f"unsupported coordinate system cards: {', '.join(unsupported)} (only CORD2R)")

    def resolve(cid: int, trail: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
        if cid in resolved:
            return resolved[cid]
        if cid in trail:
            raise NastranInputError(f"CORD2R {cid}: circular reference chain {trail + (cid,)}")
        if cid not in coord_cards:
            raise NastranInputError(f"coordinate system {cid} is referenced but not defined")
        card = coord_cards[cid]
        o_ref, r_ref = resolve(int(card.rid), trail + (cid,))
        pts = [o_ref + r_ref @ np.asarray(p, dtype=np.float64) for p in (card.e1, card.e2, card.e3)]
        resolved[cid] = (pts[0], _axes_from_points(*pts, cid=cid))
        return resolved[cid]

    for cid in coord_cards:
        resolve(int(cid), ())
    return resolved
