"""jaxtaxi: a differentiable JAX simulator for aircraft taxi ride-comfort design studies.

Units SI; body axes x forward, y starboard, z up, origin at the airframe CG (see
`jaxtaxi.airframe`). jaxtaxi needs float64: call ``jax.config.update("jax_enable_x64", True)``
before building models (the CLI does this itself).
"""

from .airframe import Airframe as Airframe
from .config import Case as Case
from .config import load_case as load_case
from .equilibrium import static_equilibrium as static_equilibrium
from .errors import ParameterError as ParameterError
from .errors import SimulationError as SimulationError
from .gear import Gear as Gear
from .gear import stack as stack
from .leg import Leg as Leg
from .maneuver import Maneuver as Maneuver
from .model import CHANNELS as CHANNELS
from .model import TaxiModel as TaxiModel
from .model import TaxiState as TaxiState
from .runway import Runway as Runway
from .simulate import Response as Response
from .simulate import SolverOptions as SolverOptions
from .simulate import simulate as simulate
from .simulate import solve as solve
from .strut import Strut as Strut
from .tire import Tire as Tire

__version__ = "0.1.0"
