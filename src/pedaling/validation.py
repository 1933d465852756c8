"""Checks of config values: each raises ConfigError naming the file, the table and the key."""

from __future__ import annotations

import difflib
import math

from .errors import ConfigError

MAX_STEP_DEG = 10.0  # coarser grids do not resolve the cycle
LENGTH_IN_MM_ABOVE = 3.0  # [m] a length above this was surely given in millimetres


def check_bike(bike, where: str) -> None:
    for key in ("crank_length", "hip_height"):
        positive(getattr(bike, key), where, f"[bike] {key}")
    for key in ("crank_inertia", "crank_mass"):
        if getattr(bike, key) < 0:
            raise ConfigError(f"{where}: [bike] {key} = {getattr(bike, key)}: must not be negative")
    for key in ("crank_length", "hip_height", "hip_setback"):
        value = getattr(bike, key)
        if abs(value) > LENGTH_IN_MM_ABOVE:
            raise ConfigError(
                f"{where}: [bike] {key} = {value}: lengths are in metres"
                f" (did you give millimetres? {value} mm = {value / 1000:g} m)"
            )


def check_segment(seg, where: str, name: str) -> None:
    for key in ("length", "mass", "com", "inertia"):
        positive(getattr(seg, key), where, f"{name} {key}")
    if seg.length > LENGTH_IN_MM_ABOVE:
        raise ConfigError(
            f"{where}: {name} length = {seg.length}: lengths are in metres"
            f" (did you give millimetres? {seg.length} mm = {seg.length / 1000:g} m)"
        )
    if seg.com > seg.length:
        raise ConfigError(
            f"{where}: {name} com = {seg.com} m lies outside the segment (length {seg.length} m)"
        )


def check_motion(motion, where: str) -> None:
    if motion.cadence_rpm < 0:
        raise ConfigError(f"{where}: [motion] cadence_rpm = {motion.cadence_rpm}: must be >= 0")
    if motion.cadence_rpm > 300:
        raise ConfigError(f"{where}: [motion] cadence_rpm = {motion.cadence_rpm}: above 300 rpm")
    step = motion.step_deg
    if not step > 0:
        raise ConfigError(f"{where}: [motion] step_deg = {step}: must be > 0")
    if step > MAX_STEP_DEG:
        hint = " (it looks like a cadence in rpm: the cadence is cadence_rpm)" if step >= 20 else ""
        raise ConfigError(f"{where}: [motion] step_deg = {step}: at most {MAX_STEP_DEG:g}°{hint}")
    n = 360.0 / step
    if abs(n - round(n)) > 1e-9 * n:
        raise ConfigError(
            f"{where}: [motion] step_deg = {step}: must divide 360 (e.g. 0.5, 1, 2, 5)"
        )
    if not all(math.isfinite(a) for a in motion.foot_angle):
        raise ConfigError(f"{where}: [motion] foot_angle: values must be finite")


def subtable(raw: dict, key: str, where: str, required=False, prefix="") -> dict:
    if key not in raw:
        if required:
            raise ConfigError(f"{where}: missing table [{prefix}{key}]")
        return {}
    if not isinstance(raw[key], dict):
        raise ConfigError(f"{where}: [{prefix}{key}] must be a table, not a value")
    return raw[key]


def check_keys(table: dict, allowed, where: str, label: str) -> None:
    for key in table:
        if key not in allowed:
            close = difflib.get_close_matches(key, allowed, n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else f" (expected one of {', '.join(allowed)})"
            raise ConfigError(f"{where}: {label}unknown key '{key}'{hint}")


def number(table: dict, key: str, where: str, name: str, default=None) -> float:
    if key not in table:
        if default is None:
            raise ConfigError(f"{where}: [{name}] missing key '{key}'")
        return float(default)
    value = table[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{where}: [{name}] {key} = {value!r}: expected a number")
    if not math.isfinite(value):
        raise ConfigError(f"{where}: [{name}] {key} = {value}: must be finite")
    return float(value)


def triple(table: dict, key: str, where: str, default) -> tuple[float, float, float]:
    if key not in table:
        return default
    value = table[key]
    if (
        not isinstance(value, list)
        or len(value) != 3
        or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value)
    ):
        raise ConfigError(f"{where}: [motion] {key} = {value!r}: expected [A1, A2, A3] in rad")
    return tuple(float(v) for v in value)


def positive(value: float, where: str, label: str) -> None:
    if not value > 0:
        raise ConfigError(f"{where}: {label} = {value}: must be > 0")
