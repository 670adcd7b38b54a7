"""Modes of the aircraft standing on its gears: the linearised taxi model at equilibrium.

The free-free airframe modes (`jaxtaxi.airframe`) are not the frequencies a flat spot
excites: on the ground the struts and tires add stiffness at the gear attachments and
couple the rigid and elastic modes. `ground_modes` linearises the vector field about the
static equilibrium (aircraft at rest) and returns the frequencies, damping ratios and the
dominant airframe mode of each oscillatory eigenpair.
"""

from __future__ import annotations

import dataclasses

import equinox as eqx
import jax
import numpy as np
from jax.flatten_util import ravel_pytree

from .equilibrium import _at_rest, static_equilibrium
from .maneuver import Maneuver
from .model import TaxiModel, vector_field
from .runway import Runway


@dataclasses.dataclass(frozen=True)
class GroundModes:
    """Oscillatory modes on the gears, sorted by frequency.

    ``frequency_hz`` (n,), ``damping_ratio`` (n,), ``dominant`` (n,): the airframe mode (or
    ``"axle"``) holding the largest kinetic energy of each eigenvector, and
    ``airframe_share`` (n, n_modes): each airframe mode's share of that kinetic energy.
    """

    frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    dominant: tuple[str, ...]
    airframe_share: np.ndarray


@eqx.filter_jit
def _jacobian(model, runway, maneuver):
    rest = _at_rest(maneuver)
    y0, residual = static_equilibrium(model, runway, maneuver)
    flat, unravel = ravel_pytree(y0)
    jac = jax.jacfwd(lambda y: ravel_pytree(vector_field(0.0, unravel(y), (model, runway, rest)))[0])(flat)
    return jac, residual


def ground_modes(model: TaxiModel, runway: Runway, maneuver: Maneuver) -> GroundModes:
    """Eigen-analysis of the linearised model at the static equilibrium of ``maneuver``'s start."""
    jac, _ = _jacobian(model, runway, Maneuver.constant(1.0, 1.0, maneuver.start_distance))
    values, vectors = np.linalg.eig(np.asarray(jac))
    n_modes = model.airframe.n_modes
    keep = values.imag > 1e-6
    values, vectors = values[keep], vectors[:, keep]
    order = np.argsort(np.abs(values))
    values, vectors = values[order], vectors[:, order]
    omega = np.abs(values)
    # kinetic-energy shares of each eigenvector: modal rates (mass-normalised) and axle rates
    n_g = model.n_gears
    rates = vectors[n_modes : 2 * n_modes, :]
    axle_rates = np.concatenate([vectors[2 * n_modes + n_g : 2 * n_modes + 2 * n_g], vectors[2 * n_modes + 3 * n_g :]])
    axle_mass = np.tile(np.asarray(model.gears.axle_mass), 2)[:, None]
    modal_ke = np.abs(rates) ** 2
    axle_ke = axle_mass * np.abs(axle_rates) ** 2
    total = modal_ke.sum(axis=0) + axle_ke.sum(axis=0)
    names = model.airframe.mode_names
    dominant = tuple(
        names[int(np.argmax(modal_ke[:, k]))] if modal_ke[:, k].max() >= axle_ke[:, k].max() else "axle"
        for k in range(values.size)
    )
    return GroundModes(omega / (2 * np.pi), -values.real / omega, dominant, (modal_ke / total).T)
