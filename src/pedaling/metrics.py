"""Cycle metrics of a result: means over the cycle, crank power, the moment cost."""

from __future__ import annotations

import numpy as np

from .result import Result

LEG_JOINTS = ("hip", "knee", "ankle")


def cycle_mean(result: Result, values: np.ndarray) -> float:
    """Mean over the cycle [unit of values]: the integral over crank angle divided by its span."""
    angle = result["crank_angle_deg"]
    return float(np.trapezoid(values, angle) / (angle[-1] - angle[0]))


def crank_power(result: Result) -> np.ndarray:
    """Propulsive crank power M_crank·q̇1 [W], positive when the pedal forces drive the crank."""
    return result["M_crank"] * result["dq1"]


def moment_cost(result: Result) -> float:
    """The moment cost of Gonzalez and Hull (1989) [N·m]: the root of the sum of squared
    cycle-mean absolute moments of hip, knee and ankle, sqrt(Σ_j M̄_j²), averaged over the
    two legs (sqrt(½ Σ_sides Σ_j M̄_j²); one leg's value when the legs are alike).
    Gonzalez, H., Hull, M. L. (1989), J. Biomech. 22(11-12):1151-1161."""
    total = 0.0
    for side in ("R", "L"):
        total += sum(cycle_mean(result, np.abs(result[f"M_{j}_{side}"])) ** 2 for j in LEG_JOINTS)
    return float(np.sqrt(total / 2.0))
