"""Revolutions of a trial: split at the right pedal's top dead centre (q1 = 2πk), each resampled
onto the crank-angle grid, then the mean and standard deviation across cycles of every column.
Only complete revolutions count: the partial ones at the start and end are left out."""

from __future__ import annotations

import math

import numpy as np

from .motion import crank_grid
from .result import Result
from .table import Table


class CycleTable(Table):
    """Per grid angle (column `crank_angle_deg`): `<column>_mean` and `<column>_sd` of every
    result column across `count` cycles, whose cadences [rpm] are `cadence_rpm` (one per cycle).
    `mean` and `sd` give them by the result's column names."""

    kind = "CycleTable"

    def __init__(self, crank_angle_deg, mean: dict, sd: dict, count: int, cadence_rpm: np.ndarray):
        columns = {"crank_angle_deg": crank_angle_deg}
        for c in mean:
            if c != "crank_angle_deg":
                columns[f"{c}_mean"], columns[f"{c}_sd"] = mean[c], sd[c]
        super().__init__(columns)
        self.count, self.cadence_rpm = count, np.asarray(cadence_rpm)
        self._names = [c for c in mean if c != "crank_angle_deg"]

    @property
    def crank_angle_deg(self) -> np.ndarray:
        return self.columns["crank_angle_deg"]

    @property
    def mean(self) -> dict:
        return {"crank_angle_deg": self.crank_angle_deg, **{c: self.columns[f"{c}_mean"] for c in self._names}}

    @property
    def sd(self) -> dict:
        return {"crank_angle_deg": np.zeros_like(self.crank_angle_deg),
                **{c: self.columns[f"{c}_sd"] for c in self._names}}

    def _details(self) -> str:
        return f", {self.count} cycles"

    def mean_result(self) -> Result:
        """The cycle mean as a Result (same columns as a periodic solution)."""
        return Result(dict(self.mean), solver="cycle mean")

    def describe(self) -> str:
        c = self.cadence_rpm
        return (f"{self.count} cycles, cadence {c.min():.1f} to {c.max():.1f} rpm"
                f" (mean {c.mean():.1f})")


def lagrange_weights(x: np.ndarray, targets: np.ndarray):
    """Indices (M, 4) and weights (M, 4) of four-point (cubic) Lagrange interpolation at
    `targets` in the increasing samples `x`: the two samples each side of every target."""
    i = np.clip(np.searchsorted(x, targets) - 1, 1, len(x) - 3)
    index = i[:, None] + np.arange(-1, 3)
    nodes = x[index]
    weights = np.ones_like(nodes)
    for j in range(4):
        for m in range(4):
            if m != j:
                weights[:, j] *= (targets - nodes[:, m]) / (nodes[:, j] - nodes[:, m])
    return index, weights


def cycle_table(samples: Result, step_deg: float = 1.0) -> CycleTable:
    """Split the per-sample result into revolutions and average them on the grid: every column
    is resampled at q1 = 2πk + grid angle by cubic Lagrange interpolation in q1."""
    q1 = samples["q1"]
    grid = np.radians(crank_grid(step_deg))
    first, last = math.ceil(q1[0] / (2 * math.pi)), math.floor(q1[-1] / (2 * math.pi))
    turns = np.arange(first, last)
    targets = (2 * math.pi * turns[:, None] + grid).ravel()
    index, weights = lagrange_weights(q1, targets)
    shape = (turns.size, grid.size)
    ddof = 1 if turns.size > 1 else 0
    degrees = crank_grid(step_deg)
    mean, sd = {"crank_angle_deg": degrees}, {"crank_angle_deg": np.zeros_like(degrees)}
    for c in samples.names:  # one column at a time: the working memory is one (cycles, grid) array
        if c == "crank_angle_deg":
            continue
        resampled = np.einsum("mj,mj->m", samples[c][index], weights).reshape(shape)
        if c == "time_s":  # time since each cycle's top dead centre
            t_start, t_end = resampled[:, 0].copy(), resampled[:, -1].copy()
            resampled -= t_start[:, None]
        elif c == "q1":  # q1 from 0 to 2π in every cycle
            resampled -= 2 * math.pi * turns[:, None]
        mean[c], sd[c] = resampled.mean(axis=0), resampled.std(axis=0, ddof=ddof)
    return CycleTable(degrees, mean, sd, int(turns.size), 60.0 / (t_end - t_start))
