"""jaxtaxi: a differentiable JAX simulator for aircraft taxi ride-comfort design studies.

Units SI; body axes x forward, y starboard, z up, origin at the airframe CG (see
`jaxtaxi.physics.airframe`). jaxtaxi needs float64: call ``jax.config.update("jax_enable_x64", True)``
before building models (the CLI does this itself).

The names below are imported on first use (PEP 562), so ``import jaxtaxi.cli`` stays light and
the ``jaxtaxi`` command handles Ctrl-C from its first moment (`jaxtaxi.solver.interrupts`).
"""

from .lazy import exports

__version__ = "0.1.0"

_EXPORTS = {
    "Airframe": "physics.airframe",
    "Case": "config",
    "example_case_path": "config",
    "load_case": "config",
    "STANDARD_GRAVITY": "constants",
    "equilibrium": "solver.equilibrium",
    "static_equilibrium": "solver.equilibrium",
    "ParameterError": "errors",
    "SimulationError": "errors",
    "Gear": "physics.gear",
    "stack": "physics.gear",
    "Response": "solver.integrate",
    "SolverOptions": "solver.integrate",
    "simulate": "solver.integrate",
    "solve": "solver.integrate",
    "Leg": "physics.leg",
    "ground_modes": "solver.linear",
    "Maneuver": "physics.maneuver",
    "CHANNELS": "physics.model",
    "TaxiModel": "physics.model",
    "TaxiState": "physics.model",
    "Runway": "runway.surface",
    "Strut": "physics.strut",
    "SweepResult": "sweep.speeds",
    "sweep_speeds": "sweep.speeds",
    "Tire": "physics.tire",
}
"""Public name -> the submodule that defines it."""

__getattr__, __dir__, __all__ = exports(__name__, _EXPORTS)
