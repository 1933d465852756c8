"""Parameter sweeps: every combination of some config values solved, one summary row each.

A `--vary` spec is ``table.key=start:stop:count`` (count values, both ends included),
``table.key=start:stop/step`` or ``table.key=v1,v2,...``; the key is any config key
(``bike.hip_height``, ``thigh.length``, ``right.shank.mass``, ``motion.cadence_rpm``). Values are
rounded to the precision they were typed in (0.60:0.70:11 gives 0.6, 0.61, ... 0.7). Every
combination has a row: `status` "ok", or "skipped" with the `reason` (a leg that cannot reach
the pedals) and empty values. The work runs on an executor (anything with `map`, as
concurrent.futures and Dask's client executor have), in batches.
"""

from __future__ import annotations

import itertools
import math
import re

import numpy as np

from .config import Config
from .energy import crank_power
from .errors import ConfigError, PedalingError
from .metrics import cycle_mean, moment_cost
from .table import Table
from .topology import JOINTS

ROW_METRICS = (
    "peak_M_crank", "mean_M_crank",
    *(f"{stat}_{j.kind}_{j.side}" for j in JOINTS if j.side for stat in ("peak_extensor", "peak_flexor")),
    *(f"mean_M_{j.name}" for j in JOINTS if j.side),
    "min_knee_flexion_R_deg", "min_knee_flexion_R_at_deg", "min_knee_flexion_L_deg", "min_knee_flexion_L_at_deg",
    "moment_cost", "mean_crank_power",
)
BATCH = 16  # combinations a task: one rider takes milliseconds, too little to ship alone


def _decimals(text: str) -> int:
    text = text.strip().lower()
    if "e" in text:
        mantissa, exponent = text.split("e")
        return max(0, _decimals(mantissa) - int(exponent))
    return len(text.split(".")[1]) if "." in text else 0


def _step_decimals(step: float) -> int:
    return max(0, -math.floor(math.log10(abs(float(f"{step:.12g}"))) + 1e-12)) if step else 0


def parse_vary(spec: str) -> tuple[str, list[float]]:
    """'bike.hip_height=0.60:0.70:21' → ('bike.hip_height', [0.6, 0.605, ..., 0.7]);
    'start:stop/step' and 'v1,v2' alike."""
    if "=" not in spec:
        raise ConfigError(f"--vary {spec!r}: expected table.key=start:stop:count, start:stop/step or v1,v2")
    key, values = (part.strip() for part in spec.split("=", 1))
    if key.count(".") not in (1, 2) or not all(key.split(".")):
        raise ConfigError(f"--vary {spec!r}: the key must be table.key or side.segment.key")
    try:
        if ":" in values:
            start, rest = values.split(":", 1)
            if "/" in rest:
                stop, step_text = rest.split("/")
                step = float(step_text)
                count = math.floor(round((float(stop) - float(start)) / step, 9)) + 1
                digits = max(_decimals(start), _decimals(step_text))
            else:
                stop, count_text = rest.split(":")
                count = int(count_text)
                step = (float(stop) - float(start)) / (count - 1) if count > 1 else 0.0
                digits = max(_decimals(start), _decimals(stop), _step_decimals(step))
            if count < 1:
                raise ValueError
            numbers = [round(float(start) + k * step, digits) for k in range(count)]
        else:
            numbers = [float(v) for v in values.split(",")]
    except (ValueError, ZeroDivisionError):
        raise ConfigError(f"--vary {spec!r}: values must be start:stop:count, start:stop/step or a"
                          " comma list of numbers") from None
    return key, numbers


def row_metrics(result) -> dict[str, float]:
    """The summary of one solved cycle that a sweep row holds (ROW_METRICS)."""
    row = {"peak_M_crank": float(np.abs(result["M_crank"]).max()),
           "mean_M_crank": cycle_mean(result, result["M_crank"])}
    for j in JOINTS:
        if j.side:
            anatomical = result[j.anatomical]
            row[f"peak_extensor_{j.kind}_{j.side}"] = float(anatomical.max())
            row[f"peak_flexor_{j.kind}_{j.side}"] = float(anatomical.min())
            row[f"mean_M_{j.name}"] = cycle_mean(result, result[f"M_{j.name}"])
    for s in ("R", "L"):
        flexion = result[f"knee_flexion_{s}_deg"]
        k = int(np.argmin(flexion))
        row[f"min_knee_flexion_{s}_deg"] = float(flexion[k])
        row[f"min_knee_flexion_{s}_at_deg"] = float(result["crank_angle_deg"][k])
    row["moment_cost"] = moment_cost(result)
    row["mean_crank_power"] = cycle_mean(result, crank_power(result))
    return row


def _label(point: dict) -> str:
    return ", ".join(f"{k}={v:g}" for k, v in point.items())


def _run_batch(job):
    """Solve a batch of combinations: [(point, row or None, reason, warnings)]."""
    import warnings

    from .solving import solve

    base, points, solver = job
    out = []
    for point in points:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                result = solve(base.with_values(point, f"--vary {_label(point)}"), solver, threads=1)
                row, reason = row_metrics(result), ""
            except PedalingError as exc:
                row, reason = None, str(exc)
        out.append((point, row, reason, [str(w.message) for w in caught]))
    return out


def sweep(base: Config, axes: list[tuple[str, list[float]]], solver: str = "pinocchio", executor=None,
          progress=None, on_warning=None) -> Table:
    """Solve every combination of the `axes` ((key, values) pairs) over `base`; a Table with a
    row per combination in the grid's order: the varied keys, `status`, `reason`, `warnings`
    (what the combination warned, joined by " | "), ROW_METRICS.
    `executor` (None: in this process) runs the batches; `progress(done, total)` as they finish;
    `on_warning(point, message)` for each warning a combination raised."""
    if not axes:
        raise ConfigError("sweep: give at least one --vary table.key=values")
    for key, values in axes:  # an unknown key or a bad value is an error once, before any solve
        base.with_values({key: values[0]}, f"--vary {key}")
    keys = [k for k, _ in axes]
    points = [dict(zip(keys, combo)) for combo in itertools.product(*(v for _, v in axes))]
    batches = [(base, points[i:i + BATCH], solver) for i in range(0, len(points), BATCH)]
    outputs = (executor.map if executor is not None else map)(_run_batch, batches)
    rows, warned, done = [], [], 0
    for batch in outputs:
        for point, row, reason, caught in batch:
            rows.append((point, row, reason))
            warned.append(" | ".join(caught))
            for message in caught:
                if on_warning:
                    on_warning(point, message)
        done += len(batch)
        if progress:
            progress(done, len(points))
    columns = {k: np.array([p[k] for p, _, _ in rows]) for k in keys}
    columns["status"] = np.array(["ok" if row else "skipped" for _, row, _ in rows], dtype=object)
    columns["reason"] = np.array([_short(reason) for _, _, reason in rows], dtype=object)
    columns["warnings"] = np.array(warned, dtype=object)
    for name in ROW_METRICS:
        columns[name] = np.array([row[name] if row else np.nan for _, row, _ in rows])
    return Table(columns, precision=6)


def _short(reason: str) -> str:
    """A skip reason without the config's own path (the same for every row)."""
    return re.sub(r"^[^:]*--vary [^:]*: ", "", reason)
