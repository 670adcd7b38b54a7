"""Element matrices (numpy, float64) in the deck's consistent units.

Local DOF order at each node: ux, uy, uz, rx, ry, rz (element axes). Beam plane 1 is the
element x-y plane (bending inertia I1, shear factor K1), plane 2 the x-z plane (I2, K2),
as for Nastran CBAR/CBEAM.
"""

from __future__ import annotations

import numpy as np


def skew(v: np.ndarray) -> np.ndarray:
    """Cross-product matrix (3, 3): ``skew(a) @ b == np.cross(a, b)``."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def rigid_offset(offset: np.ndarray) -> np.ndarray:
    """(6, 6) map from a grid's (u, theta) to those of a point rigidly offset by ``offset``."""
    e = np.eye(6)
    e[:3, 3:] = -skew(offset)
    return e


def beam_stiffness(e, g, area, i1, i2, j, length, k1, k2) -> np.ndarray:
    """Timoshenko beam stiffness (12, 12), local axes.

    Shear flexibility in plane p uses phi = 12 E I / (K A G L^2); K <= 0 or None means
    no shear flexibility (Nastran's blank K on PBAR, 0.0 on PBEAM).
    """
    k = np.zeros((12, 12))
    ea, gj = e * area / length, g * j / length
    k[np.ix_([0, 6], [0, 6])] = ea * np.array([[1.0, -1.0], [-1.0, 1.0]])
    k[np.ix_([3, 9], [3, 9])] = gj * np.array([[1.0, -1.0], [-1.0, 1.0]])
    for inertia, kshear, (w, r), sign in ((i1, k1, (1, 5), 1.0), (i2, k2, (2, 4), -1.0)):
        if inertia == 0.0:
            continue
        phi = 12.0 * e * inertia / (kshear * area * g * length**2) if kshear and kshear > 0 else 0.0
        a = e * inertia / (length**3 * (1.0 + phi))
        s, L = sign, length
        block = a * np.array(
            [
                [12.0, s * 6 * L, -12.0, s * 6 * L],
                [s * 6 * L, (4 + phi) * L**2, -s * 6 * L, (2 - phi) * L**2],
                [-12.0, -s * 6 * L, 12.0, -s * 6 * L],
                [s * 6 * L, (2 - phi) * L**2, -s * 6 * L, (4 + phi) * L**2],
            ]
        )
        idx = [w, r, w + 6, r + 6]
        k[np.ix_(idx, idx)] += block
    return k


def beam_mass(mass_per_length, torsion_inertia_per_length, length, coupled: bool) -> np.ndarray:
    """Beam mass (12, 12), local axes.

    Lumped (Nastran default): half the mass on each node's translations and half the torsional
    inertia on each node's rx. Coupled (PARAM,COUPMASS): consistent Euler-Bernoulli mass
    (linear axial and torsion, cubic Hermite bending).
    """
    m = np.zeros((12, 12))
    mt, it, L = mass_per_length * length, torsion_inertia_per_length * length, length
    if not coupled:
        for d in (0, 1, 2, 6, 7, 8):
            m[d, d] = mt / 2.0
        m[3, 3] = m[9, 9] = it / 2.0
        return m
    link = np.array([[2.0, 1.0], [1.0, 2.0]]) / 6.0
    m[np.ix_([0, 6], [0, 6])] = mt * link
    m[np.ix_([3, 9], [3, 9])] = it * link
    for (w, r), s in (((1, 5), 1.0), ((2, 4), -1.0)):
        block = (mt / 420.0) * np.array(
            [
                [156.0, s * 22 * L, 54.0, -s * 13 * L],
                [s * 22 * L, 4 * L**2, s * 13 * L, -3 * L**2],
                [54.0, s * 13 * L, 156.0, -s * 22 * L],
                [-s * 13 * L, -3 * L**2, -s * 22 * L, 4 * L**2],
            ]
        )
        idx = [w, r, w + 6, r + 6]
        m[np.ix_(idx, idx)] += block
    return m


def rod_mass(mass_per_length, length, coupled: bool) -> np.ndarray:
    """Rod mass (12, 12): translations only (all three directions), lumped or coupled."""
    m = np.zeros((12, 12))
    mt = mass_per_length * length
    link = np.array([[0.5, 0.0], [0.0, 0.5]]) if not coupled else np.array([[2.0, 1.0], [1.0, 2.0]]) / 6.0
    for d in range(3):
        m[np.ix_([d, d + 6], [d, d + 6])] = mt * link
    return m


def release_dofs(k: np.ndarray, released: list[int]) -> np.ndarray:
    """Condense pin-flag-released local DOFs out of an element stiffness (12, 12)."""
    if not released:
        return k
    keep = [i for i in range(12) if i not in released]
    krr = k[np.ix_(released, released)]
    kkr = k[np.ix_(keep, released)]
    out = np.zeros_like(k)
    out[np.ix_(keep, keep)] = k[np.ix_(keep, keep)] - kkr @ np.linalg.solve(krr, kkr.T)
    return out


def point_mass(mass: float, offset: np.ndarray, inertia: np.ndarray) -> np.ndarray:
    """(6, 6) mass at a grid of a body of ``mass`` whose CG is at ``offset`` (3,) from it,
    with inertia tensor ``inertia`` (3, 3) about its CG; all in one frame."""
    s = skew(offset)
    out = np.zeros((6, 6))
    out[:3, :3] = mass * np.eye(3)
    out[:3, 3:] = -mass * s
    out[3:, :3] = mass * s
    out[3:, 3:] = inertia - mass * s @ s
    return out
