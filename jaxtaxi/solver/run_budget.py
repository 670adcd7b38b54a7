"""Before a run: does the fixed step resolve the tire contact and the airframe, and what will
the run cost in time and memory? (Used by `jaxtaxi.solver.integrate.simulate`; sweeps call it too.)

Resolution, for the fixed-step solver (step dt, highest ground speed V):

- springs crossed per step: a wheel turns by V*dt/R_roll per step, i.e. V*dt/(R_roll*d_alpha)
  spring spacings; beyond about one, springs enter and leave contact between steps. Measured on
  the example aircraft (0.25 s, pilot a_z against a step 16 times smaller): relative rms error
  1.3e-4 at 0.42 springs per step (18 m/s), 1.0e-3 at 0.94, 4.5e-3 at 1.9, 1.8e-2 at 3.8, 0.18
  at 9.4 and 0.36 at 47 (2000 m/s: 12.8 g peak where the fine step gives 7.8 g);
- flat-spot passage: the flat's chord (material angle 2*arccos(1 - h/R)) passes under the axle
  in 2*arccos(1 - h/R)*R_roll/V; fewer than ten steps per passage miss its shape;
- stability: Tsit5 stays stable for |lambda|*dt up to about 3.5; an elastic mode of
  circular frequency omega needs omega*dt <= 2.5 (with margin) or must leave the ODE
  (``max_frequency`` / ``quasi_static_above``).

Cost: the number of fixed steps times a per-step cost measured on a 2-core CPU (float64;
`SECONDS_PER_STEP_PER_SPRING`, `SECONDS_PER_STEP_PER_MODE`: an estimate good to a factor of
a few, faster machines run faster), and the output memory (every output sample of every
channel, held about three times over: device buffers, the assembled arrays and the results
file built in memory) against the memory available.
"""

from __future__ import annotations

import dataclasses
import math
import os

import numpy as np

from ..errors import ParameterError
from ..physics.model import CHANNELS

SECONDS_PER_STEP_PER_SPRING = 2.2e-7
"""Measured wall time per fixed step and per tire spring (all gears and wheels), 2-core CPU."""
SECONDS_PER_STEP_PER_MODE = 5.0e-6
"""Measured wall time per fixed step and per airframe mode in the ODE, 2-core CPU."""
OUTPUT_COPIES = 3
"""How many times the outputs are held in memory at the peak (device, numpy, file bytes)."""


@dataclasses.dataclass(frozen=True)
class RunLimits:
    """What `check_budget` accepts.

    **Arguments:**

    - ``max_springs_per_step``: tire springs a wheel may turn past in one fixed step.
    - ``min_flat_spot_steps``: fixed steps per flat-spot passage, at least.
    - ``max_omega_dt``: omega*dt of the fastest elastic mode in the ODE, at most.
    - ``max_wall_s``: estimated wall time [s], at most (``None``: no limit).
    - ``max_memory_fraction``: share of the available memory the outputs may take.
    - ``max_stiffness_ratio``: 1 / instability factor of the stiffest eigenvalue of the
      linearised model, at most (`jaxtaxi.solver.stiffness`; fixed steps only).
    """

    max_springs_per_step: float = 2.0
    min_flat_spot_steps: float = 5.0
    max_omega_dt: float = 2.5
    max_wall_s: float | None = 7200.0
    max_memory_fraction: float = 0.5
    max_stiffness_ratio: float = 0.7


@dataclasses.dataclass(frozen=True)
class RunEstimate:
    """Resolution and cost of one planned run (see the module docstring).

    - ``step``: fixed step [s] (``None`` for the adaptive solver); ``n_steps``, ``n_samples``;
      ``duration`` [s].
    - ``speed``: highest ground speed [m/s].
    - ``springs_per_step``, ``springs_gear``: the largest spring spacings turned per step and
      the gear whose tires turn them (0 and ``None`` for single-spring tires).
    - ``flat_spot_steps``, ``flat_spot_gear``: the fewest steps per flat-spot passage and
      its gear (inf and ``None`` without flat spots).
    - ``omega_dt``, ``fastest_mode``, ``fastest_hz``: omega*dt of the fastest elastic mode,
      its name and frequency [Hz].
    - ``wall_s``: estimated wall time [s] (fixed step; ``None`` when adaptive).
    - ``memory_bytes``: estimated peak memory of the outputs [B]; ``available_bytes`` the
      memory available now (``None`` when unknown).
    """

    step: float | None
    n_steps: int | None
    n_samples: int
    duration: float
    speed: float
    springs_per_step: float
    springs_gear: str | None
    flat_spot_steps: float
    flat_spot_gear: str | None
    omega_dt: float
    fastest_mode: str | None
    fastest_hz: float
    wall_s: float | None
    memory_bytes: float
    available_bytes: float | None

    def describe(self) -> str:
        """One line with the figures, for notes and errors."""
        parts = [f"{self.n_samples:.3g} samples"]
        if self.step is not None:
            parts.append(f"{self.n_steps:.3g} steps of {self.step:.3g} s")
            parts.append(f"{self.springs_per_step:.2g} springs per step")
            if math.isfinite(self.flat_spot_steps):
                parts.append(f"{self.flat_spot_steps:.3g} steps per flat-spot passage")
        if self.wall_s is not None:
            parts.append(f"about {format_duration(self.wall_s)} wall on a 2-core CPU")
        parts.append(f"{self.memory_bytes / 1e9:.3g} GB of outputs")
        return ", ".join(parts)


def format_duration(seconds: float) -> str:
    """``seconds`` as s, min or h text."""
    if seconds < 120:
        return f"{seconds:.3g} s"
    if seconds < 7200:
        return f"{seconds / 60:.3g} min"
    return f"{seconds / 3600:.3g} h"


def available_memory() -> float | None:
    """Memory available to a new allocation [B] (Linux MemAvailable), else ``None``."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024  # kB
    except OSError:
        pass
    try:
        return float(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return None


def _channel_size(model, name: str) -> int:
    sizes = {"gear": model.n_gears, "wheel": int(model.gears.wheel_offsets.shape[-1]),
             "station": len(model.airframe.station_names), "mode": model.airframe.n_modes}
    return int(np.prod([sizes[d] for d in CHANNELS[name].dims])) if name in CHANNELS else 1


def _tire_figures(model, speed: float):
    """Per gear: (R_roll * d_alpha [m] of the smallest tire, flat-spot chord [m] of its
    shortest flat or inf)."""
    tires = model.gears.tires
    r_roll = np.asarray(tires.rolling_radius, float).reshape(model.n_gears, -1)
    radius = np.asarray(tires.radius, float).reshape(model.n_gears, -1)
    depth = np.asarray(tires.flat_spot_depth, float).reshape(model.n_gears, -1)
    spacing = float(tires.spring_spacing) if tires.n_springs > 1 else math.inf
    pitch = (r_roll * spacing).min(axis=1)
    half_angle = np.arccos(np.clip(1.0 - depth / radius, -1.0, 1.0))
    chord = np.where(depth > 0, 2.0 * half_angle * r_roll, np.inf).min(axis=1)
    return pitch, chord


def steps_per_sample(output_rate: float, solver) -> int:
    """Fixed steps per output period: the smallest k with period/k <= ``solver.max_step``
    (``solver``: a `SolverOptions`)."""
    return max(1, math.ceil(1.0 / (output_rate * solver.max_step) - 1e-9))


def estimate_run(model, maneuver, output_rate: float, solver, channels=("pilot_az",), members: int = 1) -> RunEstimate:
    """The `RunEstimate` of ``members`` runs of ``maneuver`` (a `Maneuver`) of ``model`` (a
    `TaxiModel`) at ``output_rate`` [Hz] with ``solver`` (`SolverOptions`) and ``channels``."""
    duration = float(maneuver.duration)
    n_samples = int(math.floor(duration * output_rate + 1e-9)) + 1
    speed = float(max(np.max(maneuver.start_speed), np.max(maneuver.end_speed)))
    values = 3 + sum(_channel_size(model, c) for c in set(channels) | {"pilot_az"})  # + time, speed, distance
    memory = float(n_samples) * values * 8.0 * OUTPUT_COPIES * members
    freq = np.asarray(model.airframe.elastic_frequency, float)
    names = model.airframe.mode_names[3:]
    fastest = int(np.argmax(freq)) if freq.size else None
    fixed = solver.method == "fixed"
    step = 1.0 / (output_rate * steps_per_sample(output_rate, solver)) if fixed else None
    pitch, chord = _tire_figures(model, speed)
    springs = omega_dt = 0.0
    springs_gear = flat_gear = None
    flat = math.inf
    wall = n_steps = None
    if step is not None:  # fixed step
        per_step = speed * step / pitch
        if np.isfinite(per_step).any():
            k = int(np.nanargmax(np.where(np.isfinite(per_step), per_step, -1.0)))
            springs, springs_gear = float(per_step[k]), model.gear_names[k]
        passage = chord / speed / step
        if np.isfinite(passage).any():
            k = int(np.argmin(passage))
            flat, flat_gear = float(passage[k]), model.gear_names[k]
        if fastest is not None:
            omega_dt = 2 * math.pi * float(freq[fastest]) * step
        n_steps = (n_samples - 1) * steps_per_sample(output_rate, solver)
        springs_total = model.n_gears * int(model.gears.wheel_offsets.shape[-1]) * int(model.gears.tires.n_springs)
        per_step_s = SECONDS_PER_STEP_PER_SPRING * springs_total + SECONDS_PER_STEP_PER_MODE * model.airframe.n_modes
        wall = float(n_steps) * per_step_s * members
    return RunEstimate(
        step=step, n_steps=n_steps, n_samples=n_samples, duration=duration, speed=speed,
        springs_per_step=springs, springs_gear=springs_gear, flat_spot_steps=flat, flat_spot_gear=flat_gear,
        omega_dt=omega_dt, fastest_mode=None if fastest is None else names[fastest],
        fastest_hz=float(freq[fastest]) if fastest is not None else 0.0,
        wall_s=wall, memory_bytes=memory, available_bytes=available_memory(),
    )


def adequate_step(model, maneuver, limits: RunLimits = RunLimits()) -> float:
    """The largest fixed step [s] that meets ``limits``' resolution and stability figures for
    ``maneuver`` of ``model`` (before rounding to whole steps per output sample)."""
    speed = float(max(np.max(maneuver.start_speed), np.max(maneuver.end_speed)))
    pitch, chord = _tire_figures(model, speed)
    bounds = [pitch.min() * limits.max_springs_per_step / speed, chord.min() / speed / limits.min_flat_spot_steps]
    freq = np.asarray(model.airframe.elastic_frequency, float)
    if freq.size:
        bounds.append(limits.max_omega_dt / (2 * math.pi * float(freq.max())))
    return float(min(b for b in bounds if math.isfinite(b))) if any(math.isfinite(b) for b in bounds) else math.inf


def check_resolution(estimate: RunEstimate, limits: RunLimits = RunLimits(), *, adequate: float | None = None) -> None:
    """Raise `ParameterError` when the fixed step of ``estimate`` breaks ``limits``' resolution
    (springs per step, flat-spot steps) or stability (omega*dt of the fastest elastic mode)
    figures, with the figures and what to change; ``adequate`` is the largest adequate step [s]
    (`adequate_step`), for the advice. Nothing to check for the adaptive solver."""
    e = estimate
    fix = "" if adequate is None else f"; or a fixed step <= {adequate:.3g} s (SolverOptions(max_step=...), jaxtaxi simulate --auto-step)"
    if e.step is not None and e.springs_per_step > limits.max_springs_per_step:
        ok_speed = e.speed * limits.max_springs_per_step / e.springs_per_step
        raise ParameterError(
            "speed", e.speed,
            f"<= {ok_speed:.3g} m/s at the fixed step {e.step:.3g} s: the {e.springs_gear} tires turn past "
            f"{e.springs_per_step:.3g} springs per step (at most {limits.max_springs_per_step:g}, or the contact is not "
            f"resolved: rms error 1.0e-3 at 0.94, 4.5e-3 at 1.9, 0.36 at 47){fix}",
        )
    if e.step is not None and e.flat_spot_steps < limits.min_flat_spot_steps:
        ok_speed = e.speed * e.flat_spot_steps / limits.min_flat_spot_steps
        raise ParameterError(
            "speed", e.speed,
            f"<= {ok_speed:.3g} m/s at the fixed step {e.step:.3g} s: a flat spot of the {e.flat_spot_gear} tires passes in "
            f"{e.flat_spot_steps:.3g} steps (at least {limits.min_flat_spot_steps:g} resolve it){fix}",
        )
    if e.step is not None and e.omega_dt > limits.max_omega_dt:
        ok_hz = limits.max_omega_dt / (2 * math.pi * e.step)
        raise ParameterError(
            f"airframe mode {e.fastest_mode!r} frequency [Hz]", e.fastest_hz,
            f"<= {ok_hz:.4g} Hz at the fixed step {e.step:.3g} s (omega*dt = {e.omega_dt:.3g}; Tsit5 needs <= "
            f"{limits.max_omega_dt:g} to stay stable): leave such modes out of the ODE (modes max_frequency or "
            f"quasi_static_above){fix}",
        )


def check_budget(estimate: RunEstimate, limits: RunLimits = RunLimits(), *, adequate: float | None = None) -> None:
    """Raise `ParameterError` when ``estimate`` breaks ``limits`` (`check_resolution`, then the
    time and memory limits), with the figures and what to change; ``adequate`` is the largest
    adequate step [s] (`adequate_step`), for the advice."""
    check_resolution(estimate, limits, adequate=adequate)
    e = estimate
    too_big = e.available_bytes is not None and e.memory_bytes > limits.max_memory_fraction * e.available_bytes
    too_long = limits.max_wall_s is not None and e.wall_s is not None and e.wall_s > limits.max_wall_s
    if too_big or too_long:
        needs = []
        if too_long:
            assert e.wall_s is not None and limits.max_wall_s is not None  # too_long says so
            needs.append(f"about {format_duration(e.wall_s)} wall on a 2-core CPU ({e.n_steps:.3g} steps of {e.step:.3g} s; "
                         f"the limit is {format_duration(limits.max_wall_s)})")
        if too_big:
            assert e.available_bytes is not None  # too_big says so
            needs.append(f"{e.memory_bytes / 1e9:.3g} GB needed for {e.n_samples:.3g} output samples, "
                         f"{e.available_bytes / 1e9:.3g} GB available ({limits.max_memory_fraction:.0%} may be used)")
        raise ParameterError(
            "duration", e.duration,
            f"runs that finish in reasonable time and fit in memory: this one takes {' and '.join(needs)}; shorten it, "
            "lower the output rate or ask for fewer channels"
            + (", or allow the time (jaxtaxi simulate --max-hours H; RunLimits(max_wall_s=...))" if not too_big else ""),
        )
