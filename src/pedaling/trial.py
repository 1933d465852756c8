"""Measured trials: a time series from instrumented pedals turned into the model's inputs.

A trial CSV has `time_s` [s], `crank_angle_deg` [deg] (the right crank's q1, wrapped to
0..360 or unwrapped), the pedal forces of both sides (global `Fx_R, Fy_R, Fx_L, Fy_L` or
pedal-frame `Fn_R, Ft_R, Fn_L, Ft_L`, eqs. 19-22) [N], and optionally each side's measured
angle: the foot angle `foot_angle_R_deg` / `foot_angle_L_deg` (q2, q3 of CONVENTIONS, in
degrees) or the pedal angle `pedal_angle_R_deg` / `pedal_angle_L_deg` (heel-to-toe line to the
horizontal, toes down +), with q = 90° + pedal angle + [trial] pedal_offset_deg. A side with
no angle follows the eq. 5 curve (the left half a turn later, eq. 8) of the measured q1.

The measured angles are low-passed (zero-lag Butterworth, [trial] cutoff_hz) and differentiated
by central differences; the forces are low-passed at the same cutoff unless
[trial] filter_forces = false (Kristianslund et al. 2012: the same cutoff for both).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from .config import Config
from .errors import InputDataError
from .forces import FORCE_COLUMNS, PEDAL_FRAME_COLUMNS, pedal_frame_to_global
from .motion import Motion, foot_angle_curve
from .signals import derivatives, lowpass
from .tables import read_numeric_csv

GAP_FACTOR = 1.5  # a time step this many times the median is a gap
NYQUIST_MARGIN = 0.45  # the (two-pass corrected) cutoff must stay below this fraction of the rate
SIDES = (("R", 1), ("L", 2))


def _header(path: Path) -> list[str]:
    if not path.is_file():
        raise InputDataError(f"{path}: file not found")
    with path.open(newline="", encoding="utf-8-sig") as stream:
        first = next(csv.reader(stream), None)
    if not first:
        raise InputDataError(f"{path}: empty file (expected a header row and data rows)")
    return [h.strip() for h in first]


def read_trial(path: str | Path, config: Config) -> dict[str, np.ndarray]:
    """The trial's columns by standard name (see the module doc), every cell checked."""
    path = Path(path)
    rename = config.trial.columns  # standard name -> the file's name
    header = _header(path)
    name = lambda std: rename.get(std, std)
    wanted = ["time_s", "crank_angle_deg"]
    for group in (FORCE_COLUMNS, PEDAL_FRAME_COLUMNS):
        if all(name(c) in header for c in group):
            wanted += list(group)
            break
    else:
        missing = next(c for c in FORCE_COLUMNS if name(c) not in header)
        raise InputDataError(f"{path}: missing column '{name(missing)}' (expected the pedal forces"
                             f" {', '.join(map(name, FORCE_COLUMNS))} or {', '.join(map(name, PEDAL_FRAME_COLUMNS))})")
    for s, _ in SIDES:
        for kind in ("foot_angle", "pedal_angle"):
            if name(f"{kind}_{s}_deg") in header:
                wanted.append(f"{kind}_{s}_deg")
                break
    for std in wanted[:2]:
        if name(std) not in header:
            raise InputDataError(f"{path}: missing column '{name(std)}' (columns: {', '.join(header)})")
    files = [name(std) for std in wanted]
    try:  # the fast path; the careful reader names the row and column of any bad cell
        data = np.loadtxt(path, delimiter=",", skiprows=1, usecols=[header.index(f) for f in files],
                          ndmin=2, encoding="utf-8-sig")
    except ValueError:
        columns = read_numeric_csv(path, files)
        return {std: columns[f] for std, f in zip(wanted, files)}
    if data.shape[0] == 0:
        raise InputDataError(f"{path}: no data rows below the header")
    bad = ~np.isfinite(data)
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise InputDataError(f"{path}: row {r + 2}, column '{files[c]}': {data[r, c]} is not finite")
    return {std: data[:, j] for j, std in enumerate(wanted)}


def trial_motion(columns: dict, config: Config, path: str | Path = "trial"):
    """(Motion, pedal forces (N, 4) [N]) of a trial's columns, after the checks of the samples."""
    t = columns["time_s"]
    if t.size < 3:
        raise InputDataError(f"{path}: only {t.size} samples")
    dt = np.diff(t)
    if (dt <= 0).any():
        r = int(np.argmax(dt <= 0))
        kind = "repeats" if dt[r] == 0 else "decreases"
        raise InputDataError(f"{path}: row {r + 3}: time_s {kind} ({t[r + 1]:g} s after {t[r]:g} s)")
    step = float(np.median(dt))
    if (dt > GAP_FACTOR * step).any():
        r = int(np.argmax(dt > GAP_FACTOR * step))
        raise InputDataError(f"{path}: gap of {dt[r]:g} s in time_s at row {r + 3} (t = {t[r]:g} s;"
                             f" the samples are {step:g} s apart elsewhere): split the trial there")
    rate, cutoff = 1.0 / step, config.trial.cutoff_hz
    if cutoff / 0.802 > NYQUIST_MARGIN * rate:
        raise InputDataError(f"{path}: sample rate {rate:.4g} Hz is too low for the filter cutoff"
                             f" {cutoff:g} Hz (needs more than {cutoff / 0.802 / NYQUIST_MARGIN:.3g} Hz;"
                             " lower [trial] cutoff_hz)")
    q1_raw = np.unwrap(np.radians(columns["crank_angle_deg"]))
    if q1_raw[-1] <= q1_raw[0]:
        raise InputDataError(f"{path}: the crank runs backwards (crank_angle_deg decreases over the trial)")
    q1 = lowpass(q1_raw, rate, cutoff)
    dq1, ddq1 = derivatives(q1, t)
    if (dq1 <= 0).any():
        r = int(np.argmax(dq1 <= 0))
        raise InputDataError(f"{path}: the crank stops or turns backwards at t = {t[r]:g} s (row {r + 2})")
    if math.floor(q1[-1] / (2 * math.pi)) - math.ceil(q1[0] / (2 * math.pi)) < 1:
        raise InputDataError(f"{path}: too short: it holds no full revolution from one top dead centre"
                             f" of the right pedal to the next ({np.degrees(q1[-1] - q1[0]):.0f}° in all)")
    q, dq, ddq = [q1], [dq1], [ddq1]
    for s, col in SIDES:
        angle = _measured_foot_angle(columns, s, config, path)
        if angle is None:
            shift = 0.0 if s == "R" else math.pi  # eq. 5 (right), eq. 8 (left)
            beta, dbeta, ddbeta = foot_angle_curve(config.motion.foot_angle, q1 + shift, dq1, ddq1)
        else:
            beta = lowpass(angle, rate, cutoff)
            dbeta, ddbeta = derivatives(beta, t)
        q.append(beta), dq.append(dbeta), ddq.append(ddbeta)
    motion = Motion(np.degrees(q1), t, np.column_stack(q), np.column_stack(dq), np.column_stack(ddq))
    return motion, _trial_forces(columns, motion, rate, config)


def _measured_foot_angle(columns, side, config, path):
    if f"foot_angle_{side}_deg" in columns:
        return np.unwrap(np.radians(columns[f"foot_angle_{side}_deg"]))
    if f"pedal_angle_{side}_deg" in columns:
        offset = config.trial.pedal_offset_deg
        if offset is None:
            raise InputDataError(f"{path}: pedal_angle_{side}_deg needs [trial] pedal_offset_deg in the config"
                                 " (the angle from the pedal line down to the ankle-spindle line)")
        return np.unwrap(np.radians(90.0 + columns[f"pedal_angle_{side}_deg"] + offset))
    return None


def _trial_forces(columns, motion: Motion, rate: float, config: Config) -> np.ndarray:
    if "Fx_R" in columns:
        forces = np.column_stack([columns[c] for c in FORCE_COLUMNS])
    else:
        fn_ft = np.column_stack([columns[c] for c in PEDAL_FRAME_COLUMNS])
        forces = np.column_stack((*pedal_frame_to_global(fn_ft[:, 0], fn_ft[:, 1], motion.q[:, 1]),
                                  *pedal_frame_to_global(fn_ft[:, 2], fn_ft[:, 3], motion.q[:, 2])))
    if config.trial.filter_forces:
        forces = lowpass(forces, rate, config.trial.cutoff_hz)
    return forces
