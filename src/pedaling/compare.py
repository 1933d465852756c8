"""Both solvers side by side: the largest difference of every result column over the cycle."""

from __future__ import annotations

import numpy as np

from .result import Result

# Tolerances of `pedaling compare` (issue 3), by the kind of column.
TOLERANCE = {"angle": 1e-10, "rate": 1e-9, "acceleration": 1e-8, "moment": 1e-8, "force": 1e-8,
             "power": 1e-8, "grid": 1e-12}
UNIT = {"angle": "rad", "rate": "rad/s", "acceleration": "rad/s²", "moment": "N·m", "force": "N",
        "power": "W", "grid": ""}


def column_kind(name: str) -> str:
    if name in ("crank_angle_deg", "time_s"):
        return "grid"
    if name.startswith("dd"):
        return "acceleration"
    if name.startswith("d") and (name[1:].startswith("q") or name[1:].startswith("theta")):
        return "rate"
    if name.startswith(("q", "theta")):
        return "angle"
    if name.startswith(("F", "Rx_", "Ry_")):
        return "force"
    if name.startswith("P_") or name == "crank_power":
        return "power"
    return "moment"


def differences(a: Result, b: Result) -> list[tuple[str, float, float]]:
    """(column, largest |a − b|, tolerance) for every column the two results share."""
    rows = []
    for name in a.names:
        if name in b.columns:
            diff = float(np.max(np.abs(a[name] - b[name])))
            rows.append((name, diff, TOLERANCE[column_kind(name)]))
    return rows


def format_differences(rows) -> str:
    lines = [f"{'column':<24}{'max |pinocchio - reference|':>28}{'tolerance':>12}"]
    for name, diff, tol in rows:
        unit = UNIT[column_kind(name)]
        flag = "" if diff <= tol else "   EXCEEDS"
        lines.append(f"{name:<24}{diff:>22.3e} {unit:<6}{tol:>11.0e}{flag}")
    return "\n".join(lines)
