"""`pedaling.solve`: one call from a config to the result table, with either solver."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .config import Config, load_config
from .errors import PedalingError
from .forces import default_pedal_forces, pedal_forces_from_csv
from .motion import Motion, constant_cadence
from .result import Result

SOLVERS = ("pinocchio", "reference")
DEFAULT_SOLVER = "pinocchio"


def pedal_forces_for(config: Config, motion: Motion, forces=None) -> np.ndarray:
    """Pedal forces (N, 4) [N] on the motion's frames: `forces` (a CSV path or an (N, 4)
    array) if given, else the config's file, else the embedded default."""
    if forces is None:
        forces = config.pedal_forces_file
    if forces is None:
        return default_pedal_forces(motion.q[:, 0])
    if isinstance(forces, (str, Path)):
        return pedal_forces_from_csv(forces, motion)
    forces = np.asarray(forces, dtype=float)
    if forces.shape != (len(motion), 4) or not np.isfinite(forces).all():
        raise PedalingError(f"pedal forces: expected a finite ({len(motion)}, 4) array, got {forces.shape}")
    return forces


def solve(config: Config | None = None, solver: str = DEFAULT_SOLVER, *, forces=None,
          motion: Motion | None = None) -> Result:
    """Joint angles, rates, accelerations, moments and reaction forces over the grid.

    `config` defaults to the embedded default case; `solver` is "pinocchio" or "reference";
    `forces` overrides the pedal forces (CSV path or (N, 4) array [N]); `motion` overrides
    the constant-cadence sweep of the config (for measured trials).
    """
    config = config if config is not None else load_config()
    if solver not in SOLVERS:
        raise PedalingError(f"unknown solver {solver!r} (expected one of {', '.join(SOLVERS)})")
    motion = motion if motion is not None else constant_cadence(config)
    pedal_forces = pedal_forces_for(config, motion, forces)
    if solver == "reference":
        from .reference import solve as run
    else:
        from .pinocchio_solver import solve as run
    return run(config, motion, pedal_forces)
