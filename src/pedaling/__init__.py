"""pedaling: net joint torques of seated bicycle pedalling by inverse dynamics of a planar
eight-bar, three-degree-of-freedom linkage (two solvers: Pinocchio and a hand-written reference)."""

from .config import Config, load_config
from .errors import ConfigError, GeometryError, InputDataError, PedalingError
from .result import COLUMNS, Result
from .solve import SOLVERS, TrialResult, solve, solve_trial

__all__ = ["COLUMNS", "Config", "ConfigError", "GeometryError", "InputDataError",
           "PedalingError", "Result", "SOLVERS", "TrialResult", "load_config", "solve",
           "solve_trial"]
__version__ = "0.1.0"
