"""Cycle metrics of a result: joint power and work, crank power, pedal-force effectiveness,
smoothness, left/right balance and the moment cost. Each takes a Result over one cycle
(a periodic solution or a trial's cycle mean)."""

from __future__ import annotations

import numpy as np

from .energy import joint_powers
from .result import JOINT_NAMES, Result

LEG_JOINTS = ("hip", "knee", "ankle")
SIDES = ("R", "L")


def cycle_mean(result: Result, values: np.ndarray) -> float:
    """Mean over the cycle [unit of values]: the integral over crank angle divided by its span."""
    angle = result["crank_angle_deg"]
    return float(np.trapezoid(values, angle) / (angle[-1] - angle[0]))


def crank_power(result: Result) -> np.ndarray:
    """Propulsive crank power M_crank·q̇1 [W], positive when the pedal forces drive the crank
    (= −P_crank, the crank joint's power of CONVENTIONS)."""
    return result["M_crank"] * result["dq1"]


def work(result: Result, power: np.ndarray) -> tuple[float, float]:
    """(positive, negative) work [J] of a power [W] over the cycle: ∫ max(P, 0) dt and
    ∫ min(P, 0) dt (Winter 2009, ch. 6: joint work from the time integral of joint power)."""
    t = result["time_s"]
    return float(np.trapezoid(np.maximum(power, 0.0), t)), float(np.trapezoid(np.minimum(power, 0.0), t))


def joint_work(result: Result) -> dict[str, dict[str, float]]:
    """Per joint of both legs: positive and negative work [J] and the share of the positive
    work of all six leg joints each contributes (Ericson 1986 style work partition)."""
    powers = joint_powers(result)
    rows = {f"{j}_{s}": dict(zip(("positive", "negative"), work(result, powers[f"{j}_{s}"])))
            for s in SIDES for j in LEG_JOINTS}
    total = sum(r["positive"] for r in rows.values())
    for r in rows.values():
        r["share"] = r["positive"] / total if total > 0 else float("nan")
    return rows


def pedal_tangent(result: Result, side: str) -> np.ndarray:
    """Unit vector (N, 2) along which the pedal spindle moves when q1 increases: ±e'(q1)."""
    q1 = result["q1"]
    sign = 1.0 if side == "R" else -1.0
    return sign * np.column_stack((np.cos(q1), -np.sin(q1)))


def effective_force(result: Result, side: str) -> np.ndarray:
    """F_eff [N]: the pedal force's component perpendicular to the crank, positive propulsive."""
    F = np.column_stack((result[f"Fx_{side}"], result[f"Fy_{side}"]))
    return np.einsum("ni,ni->n", F, pedal_tangent(result, side))


def index_of_effectiveness(result: Result, side: str) -> float:
    """IE = ∫ F_eff dθ / ∫ |F| dθ over the cycle, |F| the resultant pedal force
    (Lafortune, M. A., Cavanagh, P. R. 1983, Effectiveness and efficiency during bicycle riding,
    Biomechanics VIII-B, 928-936)."""
    F = cycle_mean(result, np.hypot(result[f"Fx_{side}"], result[f"Fy_{side}"]))
    return cycle_mean(result, effective_force(result, side)) / F if F > 0 else float("nan")


def torque_effectiveness(result: Result, side: str) -> float:
    """TE = (P⁺ + P⁻) / P⁺ of one pedal's crank torque over the cycle: the net over the positive
    part (ANT+ Bicycle Power device profile; per crank angle, so the crank length cancels)."""
    torque = effective_force(result, side)
    positive = cycle_mean(result, np.maximum(torque, 0.0))
    return cycle_mean(result, torque) / positive if positive > 0 else float("nan")


def pedal_smoothness(result: Result, side: str | None = None) -> float:
    """PS = mean / peak power over the cycle (ANT+ Bicycle Power device profile), of one pedal's
    crank torque, or of the crank (both pedals) when `side` is None."""
    torque = result["M_crank"] if side is None else effective_force(result, side)
    peak = float(np.max(torque))
    return cycle_mean(result, torque) / peak if peak > 0 else float("nan")


def left_right_balance(result: Result) -> tuple[float, float]:
    """Shares (right, left) of the crank work done by each pedal's force."""
    right, left = (cycle_mean(result, effective_force(result, s)) for s in SIDES)
    total = right + left
    return (right / total, left / total) if total != 0 else (float("nan"), float("nan"))


def moment_cost(result: Result) -> float:
    """The moment cost of Gonzalez and Hull (1989) [N·m]: the root of the sum of squared
    cycle-mean absolute moments of hip, knee and ankle, sqrt(Σ_j M̄_j²), averaged over the
    two legs (sqrt(½ Σ_sides Σ_j M̄_j²); one leg's value when the legs are alike).
    Gonzalez, H., Hull, M. L. (1989), J. Biomech. 22(11-12):1151-1161."""
    total = 0.0
    for side in SIDES:
        total += sum(cycle_mean(result, np.abs(result[f"M_{j}_{side}"])) ** 2 for j in LEG_JOINTS)
    return float(np.sqrt(total / 2.0))


def power_columns(result: Result) -> dict[str, np.ndarray]:
    """Columns to add to a result table: P_<joint> [W] (CONVENTIONS) and crank_power [W]."""
    powers = joint_powers(result)
    return {**{f"P_{j}": powers[j] for j in JOINT_NAMES}, "crank_power": crank_power(result)}


def summary(result: Result) -> dict[str, float]:
    """Every scalar metric of the cycle, by name (units in the names)."""
    out = {"mean_crank_torque_Nm": cycle_mean(result, result["M_crank"]),
           "mean_crank_power_W": cycle_mean(result, crank_power(result)),
           "crank_work_J": sum(work(result, crank_power(result))),
           "moment_cost_Nm": moment_cost(result),
           "pedal_smoothness": pedal_smoothness(result)}
    for s in SIDES:
        out[f"index_of_effectiveness_{s}"] = index_of_effectiveness(result, s)
        out[f"torque_effectiveness_{s}"] = torque_effectiveness(result, s)
        out[f"pedal_smoothness_{s}"] = pedal_smoothness(result, s)
    out["balance_R"], out["balance_L"] = left_right_balance(result)
    for joint, row in joint_work(result).items():
        out[f"positive_work_{joint}_J"] = row["positive"]
        out[f"negative_work_{joint}_J"] = row["negative"]
        out[f"share_positive_work_{joint}"] = row["share"]
    return out
