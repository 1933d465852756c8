"""Revolutions of a trial: split at the right pedal's top dead centre (q1 = 2πk), each resampled
onto the crank-angle grid, then the mean and standard deviation across cycles of every column."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from .motion import crank_grid
from .result import Result
from .tables import write_csv_atomic

MARGIN = 3  # samples kept beyond each end of a cycle for the spline


@dataclass
class CycleTable:
    """Per grid angle: `mean` and `sd` of every result column across `count` cycles, whose
    cadences [rpm] are `cadence_rpm` (one per cycle)."""

    crank_angle_deg: np.ndarray
    mean: dict
    sd: dict
    count: int
    cadence_rpm: np.ndarray

    def mean_result(self) -> Result:
        """The cycle mean as a Result (same columns as a periodic solution)."""
        return Result(dict(self.mean), solver="cycle mean")

    def to_csv(self, path) -> None:
        names = ["crank_angle_deg"] + [f"{c}_{stat}" for c in self.mean if c != "crank_angle_deg"
                                       for stat in ("mean", "sd")]
        data = [self.crank_angle_deg] + [getattr(self, stat)[c] for c in self.mean if c != "crank_angle_deg"
                                         for stat in ("mean", "sd")]
        write_csv_atomic(path, names, np.column_stack(data))

    def describe(self) -> str:
        c = self.cadence_rpm
        return (f"{self.count} cycles, cadence {c.min():.1f} to {c.max():.1f} rpm"
                f" (mean {c.mean():.1f})")


def cycle_table(samples: Result, step_deg: float = 1.0) -> CycleTable:
    """Split the per-sample result into revolutions and average them on the grid."""
    q1 = samples["q1"]
    grid = crank_grid(step_deg)
    first, last = math.ceil(q1[0] / (2 * math.pi)), math.floor(q1[-1] / (2 * math.pi))
    names = [c for c in samples.names if c != "crank_angle_deg"]
    table = np.column_stack([samples[c] for c in names])
    stacks, cadences = [], []
    for k in range(first, last):
        start, end = 2 * math.pi * k, 2 * math.pi * (k + 1)
        lo = max(int(np.searchsorted(q1, start)) - MARGIN, 0)
        hi = min(int(np.searchsorted(q1, end)) + MARGIN, len(q1))
        spline = CubicSpline(q1[lo:hi], table[lo:hi])
        values = spline(start + np.radians(grid))
        t_start, t_end = values[0, names.index("time_s")], values[-1, names.index("time_s")]
        values[:, names.index("time_s")] -= t_start  # time since this cycle's top dead centre
        values[:, names.index("q1")] -= start  # q1 from 0 to 2π in every cycle
        stacks.append(values)
        cadences.append(60.0 / (t_end - t_start))
    cycles = np.stack(stacks)  # (cycles, grid, columns)
    ddof = 1 if len(stacks) > 1 else 0
    mean = {"crank_angle_deg": grid, **{c: cycles[:, :, j].mean(axis=0) for j, c in enumerate(names)}}
    sd = {"crank_angle_deg": np.zeros_like(grid), **{c: cycles[:, :, j].std(axis=0, ddof=ddof) for j, c in enumerate(names)}}
    return CycleTable(grid, mean, sd, len(stacks), np.array(cadences))
