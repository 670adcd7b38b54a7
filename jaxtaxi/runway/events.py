"""Discrete runway events added on top of a profile: 1-cosine bumps and dips, steps, ramps.

Each event is a callable: ``event(x)`` is its elevation [m] at distances ``x`` [m], an array of
the shape of ``x`` (0-d for a scalar)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, check_positive, check_range
from ..leaves import as_float
from .surface import Runway, grid, resample


@dataclass(frozen=True)
class CosineBump:
    """1-cosine bump of ``height`` [m] (negative: a dip) and full ``length`` [m] starting at
    ``position`` [m]: z = height/2 * (1 - cos(2 pi (x - position)/length)) on the bump."""

    position: float
    length: float
    height: float

    def __post_init__(self):
        check_range("position", self.position)
        check_positive("length", self.length)
        check_range("height", self.height)

    @property
    def extent(self) -> tuple[float, float]:
        return self.position, self.position + self.length

    def __call__(self, x) -> np.ndarray:
        u = (np.asarray(x, dtype=float) - self.position) / self.length
        return np.where((u >= 0) & (u <= 1), 0.5 * self.height * (1 - np.cos(2 * np.pi * u)), 0.0)


@dataclass(frozen=True)
class Step:
    """Step of ``height`` [m] rising as a half cosine over ``transition`` [m] from ``position``;
    the elevation stays raised beyond it."""

    position: float
    height: float
    transition: float

    def __post_init__(self):
        check_range("position", self.position)
        check_range("height", self.height)
        check_positive("transition", self.transition)

    @property
    def extent(self) -> tuple[float, float]:
        return self.position, self.position + self.transition

    def __call__(self, x) -> np.ndarray:
        u = np.clip((np.asarray(x, dtype=float) - self.position) / self.transition, 0.0, 1.0)
        return np.asarray(0.5 * self.height * (1 - np.cos(np.pi * u)))


@dataclass(frozen=True)
class Ramp:
    """Ramp rising by ``height`` [m] between ``position`` and ``position + length`` [m], its two
    slope changes spread over ``transition`` [m] each (0 < transition < length; parabolic, C1);
    the elevation stays raised beyond it."""

    position: float
    length: float
    height: float
    transition: float

    def __post_init__(self):
        check_range("position", self.position)
        check_positive("length", self.length)
        check_range("height", self.height)
        check_range("transition", self.transition, 0.0, float(self.length), low_open=True, high_open=True)

    @property
    def extent(self) -> tuple[float, float]:
        return self.position, self.position + self.length

    def __call__(self, x) -> np.ndarray:
        # box average (width T) of a straight ramp of length L - T starting at position + T/2
        t, run = self.transition, self.length - self.transition
        x0 = self.position + t / 2

        def antiderivative(u):
            s = u - x0
            return np.where(s < 0, 0.0, np.where(s <= run, s**2 / (2 * run), run / 2 + (s - run)))

        x = np.asarray(x, dtype=float)
        return np.asarray(self.height * (antiderivative(x + t / 2) - antiderivative(x - t / 2)) / t)


MIN_SAMPLES_PER_EVENT = 10


def add_events(runway: Runway, events: Sequence, spacing: float | None = None) -> Runway:
    """``runway`` plus the sum of discrete ``events`` (`CosineBump`, `Step`, `Ramp`).

    With ``spacing`` [m] the runway is first resampled (`resample`), e.g. to put bumps on
    `Runway.flat`. Each event must lie within the runway and span >= 10 samples.
    """
    if spacing is not None:
        runway = resample(runway, spacing)
    x = grid(runway)
    lo, hi, dx = x[0], x[-1], float(runway.spacing)
    z = np.asarray(runway.elevation).copy()
    for i, ev in enumerate(events):
        a, b = ev.extent
        name = f"events[{i}] ({type(ev).__name__})"
        if b - a > hi - lo:
            raise ParameterError(f"{name}.length", b - a, f"<= the runway length {hi - lo:g} m")
        if a < lo or b > hi:
            raise ParameterError(f"{name} extent", (a, b), f"within the runway [{lo:g}, {hi:g}] m")
        if b - a < MIN_SAMPLES_PER_EVENT * dx:
            raise ParameterError(f"{name} extent length", b - a, f">= {MIN_SAMPLES_PER_EVENT * dx:g} m "
                                 f"({MIN_SAMPLES_PER_EVENT} samples at spacing {dx:g} m)")
        z += ev(x)
    return Runway(start=runway.start, spacing=runway.spacing, elevation=as_float(z))
