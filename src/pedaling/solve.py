"""`pedaling.solve`: one call from a config to the result table, with either solver."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .config import Config, load_config
from .errors import PedalingError
from .forces import default_pedal_forces, pedal_forces_from_csv
from .metrics import power_columns
from .motion import Motion, constant_cadence
from .cycles import CycleTable, cycle_table
from .result import COLUMNS, Result
from .trial import read_trial, trial_motion

SOLVERS = ("pinocchio", "reference")
DEFAULT_SOLVER = "pinocchio"
CHUNK_FRAMES = 5_000  # frames solved at once: bounds the working memory and keeps the
# temporaries in cache (measured: 370k and 140k frames/s at 5,000 against 330k and 100k at 20,000)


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


def make_solver(config: Config, solver: str = DEFAULT_SOLVER):
    """A function (motion, pedal_forces) → Result for the config, its models built once."""
    if solver not in SOLVERS:
        raise PedalingError(f"unknown solver {solver!r} (expected one of {', '.join(SOLVERS)})")
    if solver == "reference":
        from .reference import solve as reference

        return lambda motion, pedal_forces: reference(config, motion, pedal_forces)
    from .pinocchio_solver import Solver

    return Solver(config).solve


def solve(config: Config | None = None, solver: str = DEFAULT_SOLVER, *, forces=None,
          motion: Motion | None = None) -> Result:
    """Joint angles, rates, accelerations, moments and reaction forces over the grid.

    `config` defaults to the embedded default case; `solver` is "pinocchio" or "reference";
    `forces` overrides the pedal forces (CSV path or (N, 4) array [N]); `motion` overrides
    the constant-cadence sweep of the config (for measured trials).
    """
    config = config if config is not None else load_config()
    run = make_solver(config, solver)
    motion = motion if motion is not None else constant_cadence(config)
    return with_powers(solve_in_chunks(run, motion, pedal_forces_for(config, motion, forces)))


def solve_in_chunks(run, motion: Motion, pedal_forces: np.ndarray, chunk: int = CHUNK_FRAMES,
                    progress=None) -> Result:
    """`run(motion, pedal_forces)` over `chunk` frames at a time, gathered into one Result;
    `progress(done, total)` is called after each chunk."""
    n = len(motion)
    if n <= chunk:
        result = run(motion, pedal_forces)
        if progress:
            progress(n, n)
        return result
    columns = {name: np.empty(n) for name in COLUMNS}
    for start in range(0, n, chunk):
        frames = slice(start, min(start + chunk, n))
        part = run(motion[frames], pedal_forces[frames])
        for name in COLUMNS:
            columns[name][frames] = part[name]
        if progress:
            progress(frames.stop, n)
    return Result(columns, solver=part.solver)


def with_powers(result: Result) -> Result:
    """The result with its joint powers P_<joint> and crank_power [W] appended as columns."""
    result.columns.update(power_columns(result))
    return result


@dataclass
class TrialResult:
    """A measured trial solved: `samples` (one row per sample) and `cycles` (mean and SD per
    grid angle across the complete revolutions)."""

    samples: Result
    cycles: CycleTable


def solve_trial(config: Config, path: str | Path, solver: str = DEFAULT_SOLVER, *,
                chunk: int = CHUNK_FRAMES, progress=None) -> TrialResult:
    """Solve a measured trial (trial.py) sample by sample, in chunks of `chunk` samples so that
    the working memory stays bounded; `progress(done, total)` is called after each chunk."""
    motion, pedal_forces = trial_motion(read_trial(path, config), config, path)
    samples = with_powers(solve_in_chunks(make_solver(config, solver), motion, pedal_forces, chunk, progress))
    return TrialResult(samples, cycle_table(samples, config.motion.step_deg))
