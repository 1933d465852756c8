"""Parameter sweeps: every combination of some config values solved, one summary row each.

A `--vary` spec is ``table.key=start:stop:count`` (count values, both ends included) or
``table.key=v1,v2,...``; the key path is any config key (``bike.hip_height``,
``thigh.length``, ``right.shank.mass``, ``motion.cadence_rpm``). Combinations whose legs cannot
reach the pedals (or are otherwise invalid) are reported and skipped.
"""

from __future__ import annotations

import copy
import itertools
import os
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from .config import DEFAULT_CONFIG, config_from_dict, read_toml
from .errors import ConfigError, PedalingError
from .metrics import crank_power, cycle_mean, moment_cost
from .result import JOINT_NAMES
from .solve import solve

SUMMARY_COLUMNS = (*(f"{stat}_M_{j}" for j in JOINT_NAMES for stat in ("peak", "mean")),
                   "moment_cost", "mean_crank_power")


def parse_vary(spec: str) -> tuple[str, list[float]]:
    """'bike.hip_height=0.60:0.70:21' → ('bike.hip_height', [0.60, 0.605, ..., 0.70])."""
    if "=" not in spec:
        raise ConfigError(f"--vary {spec!r}: expected table.key=start:stop:count or table.key=v1,v2")
    key, values = (part.strip() for part in spec.split("=", 1))
    try:
        if ":" in values:
            start, stop, count = values.split(":")
            count = int(count)
            if count < 1:
                raise ValueError
            numbers = list(np.linspace(float(start), float(stop), count))
        else:
            numbers = [float(v) for v in values.split(",")]
    except ValueError:
        raise ConfigError(f"--vary {spec!r}: values must be start:stop:count or a comma list of numbers") from None
    if key.count(".") not in (1, 2):
        raise ConfigError(f"--vary {spec!r}: the key must be table.key or side.segment.key")
    return key, numbers


def _set(raw: dict, key: str, value: float) -> None:
    *tables, name = key.split(".")
    node = raw
    for table in tables:
        node = node.setdefault(table, {})
    node[name] = value


def _run(job):
    raw, source, point, solver = job
    for key, value in point.items():
        _set(raw, key, value)
    try:
        result = solve(config_from_dict(raw, source=source), solver)
    except PedalingError as exc:
        return point, None, str(exc)
    row = {}
    for joint in JOINT_NAMES:
        moment = result[f"M_{joint}"]
        row[f"peak_M_{joint}"] = float(np.abs(moment).max())
        row[f"mean_M_{joint}"] = cycle_mean(result, moment)
    row["moment_cost"] = moment_cost(result)
    row["mean_crank_power"] = cycle_mean(result, crank_power(result))
    return point, row, ""


def _one_rnea_thread() -> None:
    """Worker start: RNEA on one thread, as the workers themselves fill the cores."""
    from .pinocchio_solver import augmented

    augmented.THREADS = 1


def sweep(config_path: str | Path | None, varies: list[str], solver: str = "pinocchio",
          workers: int | None = None, progress=None):
    """Solve every combination; yields (point, row or None, reason) in the grid's order."""
    source = Path(config_path) if config_path is not None else DEFAULT_CONFIG
    base = read_toml(source)
    axes = [parse_vary(v) for v in varies]
    if not axes:
        raise ConfigError("sweep: give at least one --vary table.key=values")
    config_from_dict(copy.deepcopy(base), source=source)  # the base itself must be valid
    points = [dict(zip((k for k, _ in axes), combo)) for combo in itertools.product(*(v for _, v in axes))]
    jobs = [(copy.deepcopy(base), source, point, solver) for point in points]
    workers = workers or min(2, os.cpu_count() or 1)
    done = 0
    if workers == 1:
        outputs = map(_run, jobs)
    else:
        pool = ProcessPoolExecutor(max_workers=workers, initializer=_one_rnea_thread)
        outputs = pool.map(_run, jobs, chunksize=max(1, len(jobs) // (8 * workers)))
    try:
        for output in outputs:
            done += 1
            if progress:
                progress(done, len(jobs))
            yield output
    finally:
        if workers != 1:
            pool.shutdown(cancel_futures=True)
