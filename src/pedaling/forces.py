"""Pedal forces on the grid: the embedded default (a Fourier series of Park et al. 2022) or a
CSV of global (Fx, Fy) or pedal-frame (Fn, Ft) components, resampled by a periodic spline.

Columns are the force the foot exerts on the pedal [N], CONVENTIONS order Fx_R, Fy_R, Fx_L, Fy_L.
"""

from __future__ import annotations

import functools
import math
import tomllib
from pathlib import Path

import numpy as np

from .config import MODELS_DIR
from .errors import InputDataError
from .motion import Motion
from .tables import read_numeric_csv

FORCE_COLUMNS = ("Fx_R", "Fy_R", "Fx_L", "Fy_L")
PEDAL_FRAME_COLUMNS = ("Fn_R", "Ft_R", "Fn_L", "Ft_L")
DEFAULT_FORCES = MODELS_DIR / "park2022_pedal_forces.toml"
MAX_GAP_DEG = 30.0  # a larger hole in the crank angles does not describe the cycle


def fourier_series(coeffs: dict, angle) -> np.ndarray:
    """a0 + Σ_k (a_k cos kθ + b_k sin kθ) at `angle` [rad]."""
    angle = np.asarray(angle, dtype=float)
    total = np.full_like(angle, coeffs["a0"])
    for k, (a, b) in enumerate(zip(coeffs["a"], coeffs["b"]), start=1):
        total += a * np.cos(k * angle) + b * np.sin(k * angle)
    return total


@functools.lru_cache(maxsize=1)
def _default_series() -> dict:
    return tomllib.loads(DEFAULT_FORCES.read_text(encoding="utf-8"))


def default_pedal_forces(q1) -> np.ndarray:
    """The embedded Park et al. (2022) mean pedal force at the right crank angle `q1` [rad]:
    the right pedal at its own angle, the left half a turn later. Shape (N, 4) [N]."""
    series = _default_series()
    q1 = np.asarray(q1, dtype=float)
    own = {"R": q1, "L": q1 + math.pi}
    return np.column_stack(
        [fourier_series(series[c[:2]], own[c[-1]]) for c in FORCE_COLUMNS]
    )


def pedal_frame_to_global(fn, ft, q_foot):
    """Eqs. 19-22: (Fn, Ft) in the pedal frame of a foot at angle `q_foot` → (Fx, Fy) [N]."""
    alpha = math.pi / 2 - np.asarray(q_foot)
    return fn * np.sin(alpha) + ft * np.cos(alpha), -fn * np.cos(alpha) + ft * np.sin(alpha)


def global_to_pedal_frame(fx, fy, q_foot):
    """The inverse of eqs. 19-22: (Fx, Fy) → (Fn, Ft) [N]."""
    alpha = math.pi / 2 - np.asarray(q_foot)
    return fx * np.sin(alpha) - fy * np.cos(alpha), fx * np.cos(alpha) + fy * np.sin(alpha)


def pedal_forces_from_csv(path: str | Path, motion: Motion) -> np.ndarray:
    """Forces of a periodic CSV profile resampled onto the motion's crank angles, (N, 4) [N]."""
    from scipy.interpolate import CubicSpline  # here, not at import: it takes 0.8 s to load

    path = Path(path)
    columns = read_numeric_csv(path, ["crank_angle_deg"], [FORCE_COLUMNS, PEDAL_FRAME_COLUMNS])
    frame = "global" if FORCE_COLUMNS[0] in columns else "pedal"
    names = FORCE_COLUMNS if frame == "global" else PEDAL_FRAME_COLUMNS
    angles = columns["crank_angle_deg"]
    values = np.column_stack([columns[c] for c in names])
    angles, values = _one_period(path, angles, values)
    spline = CubicSpline(np.append(angles, angles[0] + 360.0),
                         np.vstack((values, values[:1])), bc_type="periodic")
    on_grid = spline(np.mod(motion.crank_angle_deg - angles[0], 360.0) + angles[0])
    if frame == "global":
        return on_grid
    fx_r, fy_r = pedal_frame_to_global(on_grid[:, 0], on_grid[:, 1], motion.q[:, 1])
    fx_l, fy_l = pedal_frame_to_global(on_grid[:, 2], on_grid[:, 3], motion.q[:, 2])
    return np.column_stack((fx_r, fy_r, fx_l, fy_l))


def _one_period(path: Path, angles: np.ndarray, values: np.ndarray):
    """Check that the samples describe one cycle in [0, 360] and drop a closing 360° row."""
    steps = np.diff(angles)
    if (steps <= 0).any():
        r = int(np.argmax(steps <= 0)) + 3
        kind = "repeats" if steps[r - 3] == 0 else "decreases"
        raise InputDataError(f"{path}: row {r}: crank_angle_deg {kind} ({angles[r - 2]:g})")
    if angles[0] < 0 or angles[-1] > 360:
        raise InputDataError(
            f"{path}: crank_angle_deg runs {angles[0]:g} to {angles[-1]:g}; expected one cycle in 0..360"
        )
    if angles[-1] - angles[0] >= 360.0 - 1e-9:
        if not np.allclose(values[-1], values[0], rtol=1e-6, atol=1e-6):
            raise InputDataError(
                f"{path}: the last row (crank angle {angles[-1]:g}°) must repeat the first one"
                f" ({angles[0]:g}°): the profile is periodic"
            )
        angles, values = angles[:-1], values[:-1]
    gaps = np.diff(np.append(angles, angles[0] + 360.0))
    if angles.size < 4 or gaps.max() > MAX_GAP_DEG:
        raise InputDataError(
            f"{path}: the crank angles do not cover the cycle (largest gap {gaps.max():g}°,"
            f" at most {MAX_GAP_DEG:g}° allowed, at least 4 samples)"
        )
    return angles, values
