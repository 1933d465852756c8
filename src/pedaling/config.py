"""Config: the rider, the bike, the motion and the pedal forces, read from TOML (CONVENTIONS.md).

``load_config()`` with no argument loads the embedded default case ``models/default.toml``.
Every value is checked where it is read; a mistake raises :class:`ConfigError` naming the file,
the table and the key.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path

from .errors import ConfigError
from .validation import (check_bike, check_keys, check_motion, check_segment, number, subtable,
                         triple)

_PACKAGE_DIR = Path(__file__).resolve().parent
# In a wheel the models travel inside the package; in the source tree they sit at the top.
MODELS_DIR = next(
    (p for p in (_PACKAGE_DIR / "models", _PACKAGE_DIR.parents[1] / "models") if p.is_dir()),
    _PACKAGE_DIR.parents[1] / "models",
)
DEFAULT_CONFIG = MODELS_DIR / "default.toml"

# eq. 7 of the paper, in radians (its "[rad/s]" is a typo): A1, A2, A3 of eq. 5.
PAPER_FOOT_ANGLE = (-7 * math.pi / 45, -math.pi / 45, 11 * math.pi / 18)

SEGMENTS = ("thigh", "shank", "foot")
SIDES = ("right", "left")
_SEGMENT_KEYS = ("length", "mass", "com", "inertia")
_BIKE_REQUIRED = ("crank_length", "hip_height", "hip_setback")
_BIKE_OPTIONAL = ("crank_inertia", "crank_mass")  # default: the Bike dataclass's
_MOTION_KEYS = ("cadence_rpm", "step_deg", "foot_angle")  # default: the Motion dataclass's
_TOP_TABLES = ("bike", *SEGMENTS, *SIDES, "motion", "pedal_forces", "environment", "trial")


@dataclass(frozen=True)
class Segment:
    """One rigid segment: `length` [m] proximal to distal joint, `mass` [kg], `com` [m] from
    the proximal joint along the segment line, `inertia` [kg·m²] centroidal about z."""

    length: float
    mass: float
    com: float
    inertia: float


@dataclass(frozen=True)
class Leg:
    thigh: Segment
    shank: Segment
    foot: Segment


@dataclass(frozen=True)
class Bike:
    """`crank_length` [m] axis to spindle (L1/2); `hip_height` D1 [m] and `hip_setback` D2 [m]
    locate the hip at (-D2, D1); `crank_inertia` [kg·m²]; `crank_mass` [kg] (on the axis)."""

    crank_length: float
    hip_height: float
    hip_setback: float
    crank_inertia: float = 0.0
    crank_mass: float = 0.0


@dataclass(frozen=True)
class Motion:
    """`cadence_rpm` [rev/min] (0: a static case), `step_deg` [deg] of the crank grid,
    `foot_angle` = (A1, A2, A3) [rad] of eq. 5 for the right foot."""

    cadence_rpm: float = 60.0
    step_deg: float = 1.0
    foot_angle: tuple[float, float, float] = PAPER_FOOT_ANGLE


TRIAL_COLUMNS = ("time_s", "crank_angle_deg", "Fx_R", "Fy_R", "Fx_L", "Fy_L", "Fn_R", "Ft_R",
                 "Fn_L", "Ft_L", "foot_angle_R_deg", "foot_angle_L_deg", "pedal_angle_R_deg",
                 "pedal_angle_L_deg")


@dataclass(frozen=True)
class TrialSettings:
    """How measured trials are read and smoothed ([trial] table).

    `cutoff_hz` [Hz]: the zero-lag Butterworth low-pass applied to the measured angles before
    differentiation (and to the forces when `filter_forces`); `pedal_offset_deg` [deg]: the
    angle from the pedal (heel-to-toe) line down to this rider's ankle-to-spindle line, needed
    for pedal-angle columns; `columns`: this file's names for the standard trial columns."""

    cutoff_hz: float = 10.0
    filter_forces: bool = True
    pedal_offset_deg: float | None = None
    columns: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Config:
    bike: Bike
    right: Leg
    left: Leg
    motion: Motion = field(default_factory=Motion)
    pedal_forces_file: Path | None = None  # None: the embedded default forces
    gravity: float = 9.81  # [m/s²]
    source: Path | None = None  # the file it was read from
    trial: TrialSettings = field(default_factory=TrialSettings)

    def leg(self, side: str) -> Leg:
        return self.right if side == "right" else self.left

    def with_motion(self, **changes) -> "Config":
        """A copy with some `Motion` fields changed (validated like the file's)."""
        where = "command line"
        motion = replace(self.motion, **changes)
        check_motion(motion, where)
        return replace(self, motion=motion)


def load_config(path: str | Path | None = None) -> Config:
    """Read and validate a config file; the embedded default case when `path` is None."""
    path = Path(path) if path is not None else DEFAULT_CONFIG
    return config_from_dict(read_toml(path), source=path)


def read_toml(path: str | Path) -> dict:
    """The tables of a TOML file, unvalidated (ConfigError if missing or unreadable)."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: config file not found")
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML: {exc}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: cannot read: {exc}") from None


def config_from_dict(raw: dict, source: Path | None = None) -> Config:
    """Build a `Config` from the parsed TOML tables (relative files are taken from `source`)."""
    where = str(source) if source is not None else "config"
    check_keys(raw, _TOP_TABLES, where, "")
    bike_raw = subtable(raw, "bike", where, required=True)
    check_keys(bike_raw, (*_BIKE_REQUIRED, *_BIKE_OPTIONAL), where, "[bike] ")
    bike = Bike(**{k: number(bike_raw, k, where, "bike") for k in _BIKE_REQUIRED})
    bike = replace(bike, **{k: number(bike_raw, k, where, "bike", getattr(bike, k)) for k in _BIKE_OPTIONAL})
    check_bike(bike, where)
    legs = {side: _leg(raw, side, where) for side in SIDES}

    motion_raw = subtable(raw, "motion", where)
    check_keys(motion_raw, _MOTION_KEYS, where, "[motion] ")
    default = Motion()
    motion = Motion(
        cadence_rpm=number(motion_raw, "cadence_rpm", where, "motion", default.cadence_rpm),
        step_deg=number(motion_raw, "step_deg", where, "motion", default.step_deg),
        foot_angle=triple(motion_raw, "foot_angle", where, default.foot_angle),
    )
    check_motion(motion, where)

    forces_raw = subtable(raw, "pedal_forces", where)
    check_keys(forces_raw, ("file",), where, "[pedal_forces] ")
    forces_file = None
    if "file" in forces_raw:
        if not isinstance(forces_raw["file"], str):
            raise ConfigError(f"{where}: [pedal_forces] file: expected a path string")
        forces_file = Path(forces_raw["file"])
        if not forces_file.is_absolute() and source is not None:
            forces_file = source.parent / forces_file
        if not forces_file.is_file():
            raise ConfigError(f"{where}: [pedal_forces] file: {forces_file} not found")

    env_raw = subtable(raw, "environment", where)
    check_keys(env_raw, ("gravity",), where, "[environment] ")
    gravity = number(env_raw, "gravity", where, "environment", Config.gravity)
    if not 0.0 <= gravity < 100.0:
        raise ConfigError(f"{where}: [environment] gravity = {gravity}: expected 0 to 100 m/s²")
    return Config(bike, legs["right"], legs["left"], motion, forces_file, gravity, source,
                  _trial(raw, where))


def _trial(raw: dict, where: str) -> TrialSettings:
    table = subtable(raw, "trial", where)
    check_keys(table, ("cutoff_hz", "filter_forces", "pedal_offset_deg", "columns"), where, "[trial] ")
    cutoff = number(table, "cutoff_hz", where, "trial", TrialSettings.cutoff_hz)
    if not cutoff > 0:
        raise ConfigError(f"{where}: [trial] cutoff_hz = {cutoff}: must be > 0")
    filter_forces = table.get("filter_forces", True)
    if not isinstance(filter_forces, bool):
        raise ConfigError(f"{where}: [trial] filter_forces = {filter_forces!r}: expected true or false")
    offset = number(table, "pedal_offset_deg", where, "trial") if "pedal_offset_deg" in table else None
    columns = subtable(table, "columns", where, prefix="trial.")
    check_keys(columns, TRIAL_COLUMNS, where, "[trial.columns] ")
    for key, name in columns.items():
        if not isinstance(name, str):
            raise ConfigError(f"{where}: [trial.columns] {key} = {name!r}: expected the file's column name")
    return TrialSettings(cutoff, filter_forces, offset, dict(columns))


def _leg(raw: dict, side: str, where: str) -> Leg:
    side_raw = subtable(raw, side, where)
    check_keys(side_raw, SEGMENTS, where, f"[{side}] ")
    segments = {}
    for name in SEGMENTS:
        shared = subtable(raw, name, where)
        own = subtable(side_raw, name, where, prefix=f"{side}.")
        check_keys(shared, _SEGMENT_KEYS, where, f"[{name}] ")
        check_keys(own, _SEGMENT_KEYS, where, f"[{side}.{name}] ")
        merged = {**shared, **own}
        table = f"{side}.{name}" if own else name
        values = {k: number(merged, k, where, table) for k in _SEGMENT_KEYS}
        segment = Segment(**values)
        check_segment(segment, where, f"{side} {name}")
        segments[name] = segment
    return Leg(**segments)


