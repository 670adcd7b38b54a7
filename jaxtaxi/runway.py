"""Runway elevation profile h(X) on a uniform distance grid, with C1 cubic interpolation.

X is the distance along the runway [m] (the direction of travel), h the elevation [m], up
positive. Between grid points the profile is a Catmull-Rom cubic (C1, exact for quadratics),
evaluated by index arithmetic so a look-up costs a handful of flops and no search. The
profile is defined on [start, end] only: `simulate` refuses a run whose wheels would leave
it, so nothing is ever extrapolated.
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from .errors import ParameterError, check_positive, check_range
from .leaves import float_field


class Runway(eqx.Module):
    """Elevation samples ``elevation[i]`` [m] at X = start + i*spacing [m]."""

    start: Float[Array, ""] = float_field()
    spacing: Float[Array, ""] = float_field()
    elevation: Float[Array, " n_points"] = float_field()

    def __check_init__(self):
        check_positive("spacing", self.spacing)
        check_range("start", self.start)
        check_range("elevation", self.elevation)
        if self.elevation.ndim != 1 or self.elevation.shape[0] < 2:
            raise ParameterError("elevation.shape", self.elevation.shape, "(n,) with n >= 2")

    @property
    def end(self) -> Float[Array, ""]:
        """Distance of the last sample [m]."""
        return self.start + self.spacing * (self.elevation.shape[0] - 1)

    @classmethod
    def flat(cls, length: float, start: float = -50.0) -> Runway:
        """A level runway of ``length`` metres starting at X = ``start``."""
        check_positive("length", length)
        return cls(start=start, spacing=length, elevation=np.zeros(2))

    @classmethod
    def from_samples(cls, distance, elevation) -> Runway:
        """A runway from samples at uniformly spaced, increasing distances [m]."""
        distance = np.asarray(distance, dtype=float)
        elevation = np.asarray(elevation, dtype=float)
        if distance.ndim != 1 or distance.shape != elevation.shape or distance.size < 2:
            raise ParameterError(
                "distance/elevation shapes", (distance.shape, elevation.shape), "equal (n,), n >= 2"
            )
        step = np.diff(distance)
        if np.any(step <= 0):
            i = int(np.argmax(step <= 0))
            raise ParameterError(f"distance[{i + 1}]", distance[i + 1], f"> distance[{i}] = {distance[i]}")
        if not np.allclose(step, step[0], rtol=1e-9, atol=0.0):
            raise ParameterError("distance spacing", (step.min(), step.max()), "uniform (equal steps)")
        return cls(start=distance[0], spacing=step.mean(), elevation=elevation)

    def elevation_at(self, x):
        """Elevation h(x) [m] by Catmull-Rom interpolation (any array shape)."""
        n = self.elevation.shape[0]
        u = (x - self.start) / self.spacing
        i = jnp.clip(jnp.floor(u), 0, n - 2)
        t = u - i
        i = i.astype(jnp.int32)
        p0 = self.elevation[jnp.clip(i - 1, 0, n - 1)]
        p1 = self.elevation[i]
        p2 = self.elevation[i + 1]
        p3 = self.elevation[jnp.clip(i + 2, 0, n - 1)]
        # one-sided end tangents: the stencil mirrors the end slope instead of flattening it
        p0 = jnp.where(i == 0, 2 * p1 - p2, p0)
        p3 = jnp.where(i == n - 2, 2 * p2 - p1, p3)
        return p1 + 0.5 * t * (
            (p2 - p0) + t * ((2 * p0 - 5 * p1 + 4 * p2 - p3) + t * (3 * (p1 - p2) + p3 - p0))
        )
