"""Cycle summaries of a result: extremes of the anatomical moments, mean crank torque and power."""

from __future__ import annotations

import numpy as np

from .metrics import SIDES, crank_power, cycle_mean, joint_work, summary
from .result import ANATOMICAL, Result


def summary_rows(result: Result) -> list[tuple[str, float, float, float, float]]:
    """(moment, max [N·m], its crank angle [deg], min [N·m], its crank angle [deg]) per moment."""
    rows = []
    angle = result["crank_angle_deg"]
    for side in ("R", "L"):
        for name in ANATOMICAL:
            v = result[f"{name}_{side}"]
            hi, lo = int(np.argmax(v)), int(np.argmin(v))
            rows.append((f"{name}_{side}", float(v[hi]), float(angle[hi]), float(v[lo]), float(angle[lo])))
    return rows


def format_summary(result: Result) -> str:
    lines = [f"{'moment [N·m]':<26}{'max':>9}{'at':>7}{'min':>9}{'at':>7}"]
    for name, hi, at_hi, lo, at_lo in summary_rows(result):
        lines.append(f"{name:<26}{hi:9.2f}{at_hi:6.0f}°{lo:9.2f}{at_lo:6.0f}°")
    lines.append(f"mean crank torque  {cycle_mean(result, result['M_crank']):8.2f} N·m")
    lines.append(f"mean crank power   {cycle_mean(result, crank_power(result)):8.2f} W")
    return "\n".join(lines)


def format_metrics(result: Result) -> str:
    """Work per joint and the pedalling metrics of one cycle, as a short table."""
    m = summary(result)
    lines = [f"{'work per cycle [J]':<26}{'positive':>9}{'negative':>9}{'share':>7}"]
    for joint, row in joint_work(result).items():
        share = f"{100 * row['share']:6.1f}%" if row["share"] == row["share"] else "      -"  # nan: no work
        lines.append(f"{joint:<26}{row['positive']:9.2f}{row['negative']:9.2f}{share}")
    lines.append(f"crank work         {m['crank_work_J']:8.2f} J per cycle")
    for s in SIDES:
        lines.append(f"pedal {s}: index of effectiveness {m[f'index_of_effectiveness_{s}']:.3f}, torque"
                     f" effectiveness {m[f'torque_effectiveness_{s}']:.3f}, smoothness {m[f'pedal_smoothness_{s}']:.3f}")
    lines.append(f"balance R/L        {100 * m['balance_R']:.1f} / {100 * m['balance_L']:.1f} %")
    lines.append(f"moment cost        {m['moment_cost_Nm']:8.2f} N·m (Gonzalez and Hull 1989)")
    return "\n".join(lines)
