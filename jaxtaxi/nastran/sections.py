"""Cross-section properties of the PBARL/PBEAML beam-library shapes jaxtaxi supports.

Each function returns ``(A, I1, I2, J, K1, K2)`` in the deck's units. The shear factors are the
ones Nastran assigns when it converts the library section to an equivalent PBAR/PBEAM: ROD uses
K1 = K2 = 0.9 (checked against Nastran eigenvalues); TUBE uses 0.5, the thin-wall value
(not checked against a Nastran run). Other library shapes raise an error rather than guess
Nastran's orientation and shear conventions.
"""

from __future__ import annotations

import math

from .errors import NastranInputError

SUPPORTED_SECTIONS = ("ROD", "TUBE")


def section_properties(card_name: str, pid: int, beam_type: str, dims: list[float]):
    """Area, inertias, torsion constant and shear factors of a beam-library section.

    ``card_name`` and ``pid`` only label error messages; ``dims`` are DIM1, DIM2, ... .
    """
    label = f"{card_name} {pid}"
    dims = [float(d) for d in dims]
    if any(not math.isfinite(d) or d < 0.0 for d in dims):
        raise NastranInputError(f"{label}: section dimensions must be finite and >= 0, got {dims}")
    if beam_type == "ROD":
        if len(dims) != 1 or dims[0] <= 0.0:
            raise NastranInputError(f"{label}: ROD needs DIM1 = radius > 0, got {dims}")
        r = dims[0]
        inertia = math.pi * r**4 / 4.0
        return math.pi * r**2, inertia, inertia, 2.0 * inertia, 0.9, 0.9
    if beam_type == "TUBE":
        if len(dims) != 2 or not dims[0] > dims[1] >= 0.0:
            raise NastranInputError(
                f"{label}: TUBE needs DIM1 = outer radius > DIM2 = inner radius >= 0, got {dims}"
            )
        ro, ri = dims
        inertia = math.pi * (ro**4 - ri**4) / 4.0
        return math.pi * (ro**2 - ri**2), inertia, inertia, 2.0 * inertia, 0.5, 0.5
    raise NastranInputError(
        f"{label}: beam-library section TYPE={beam_type!r} is not supported "
        f"(supported: {', '.join(SUPPORTED_SECTIONS)}; use PBAR/PBEAM for other sections)"
    )
