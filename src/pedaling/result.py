"""The result table: one row per frame, the CONVENTIONS.md columns in their order, SI units."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .closure import wrap
from .linkage import CRANK, FOOT_L, FOOT_R, SHANK_L, SHANK_R, THIGH_L, THIGH_R
from .tables import write_csv_atomic

JOINT_NAMES = ("crank", "hip_R", "knee_R", "ankle_R", "hip_L", "knee_L", "ankle_L")
# (proximal, distal) body of each named joint.
JOINT_BODIES = {
    "crank": (0, CRANK), "hip_R": (0, THIGH_R), "knee_R": (THIGH_R, SHANK_R),
    "ankle_R": (SHANK_R, FOOT_R), "hip_L": (0, THIGH_L), "knee_L": (THIGH_L, SHANK_L),
    "ankle_L": (SHANK_L, FOOT_L),
}
ANGLE_NAMES = ("q1", "q2", "q3", "theta4", "theta5", "theta6", "theta7")  # bodies 1..7
# Anatomical names, extensor positive, and the sign that maps the joint moment to them.
ANATOMICAL = {"hip_extension": ("hip", -1.0), "knee_extension": ("knee", 1.0),
              "ankle_plantarflexion": ("ankle", -1.0)}
COLUMNS = (
    "crank_angle_deg", "time_s", *ANGLE_NAMES,
    *(f"d{a}" for a in ANGLE_NAMES), *(f"dd{a}" for a in ANGLE_NAMES),
    "Fx_R", "Fy_R", "Fx_L", "Fy_L",
    *(f"M_{j}" for j in JOINT_NAMES),
    *(f"{name}_{s}" for s in ("R", "L") for name in ANATOMICAL),
    *(f"{axis}_{j}" for j in JOINT_NAMES for axis in ("Rx", "Ry")),
)


@dataclass
class Result:
    """Solver output over the grid: ``result["M_knee_R"]`` is a (N,) array [SI units]."""

    columns: dict[str, np.ndarray]
    solver: str = ""

    @classmethod
    def from_solution(cls, crank_angle_deg, time_s, phi, dphi, ddphi, pedal_forces,
                      moments: dict, reactions: dict, solver: str) -> "Result":
        """Assemble the table from body-indexed angles (N, 8) and per-joint moments (N,) and
        reactions (N, 2), keyed by JOINT_NAMES."""
        cols: dict[str, np.ndarray] = {"crank_angle_deg": np.asarray(crank_angle_deg, float),
                                       "time_s": np.asarray(time_s, float)}
        wrapped = wrap(phi[:, CRANK + 1:])  # the crank's q1 is kept as given (continuous)
        for body, name in enumerate(ANGLE_NAMES, start=1):
            cols[name] = phi[:, body] if body == CRANK else wrapped[:, body - CRANK - 1]
        for prefix, rates in (("d", dphi), ("dd", ddphi)):
            for body, name in enumerate(ANGLE_NAMES, start=1):
                cols[prefix + name] = rates[:, body]
        for k, name in enumerate(("Fx_R", "Fy_R", "Fx_L", "Fy_L")):
            cols[name] = pedal_forces[:, k]
        for joint in JOINT_NAMES:
            cols[f"M_{joint}"] = moments[joint]
        for side in ("R", "L"):
            for name, (joint, sign) in ANATOMICAL.items():
                cols[f"{name}_{side}"] = sign * moments[f"{joint}_{side}"]
        for joint in JOINT_NAMES:
            cols[f"Rx_{joint}"], cols[f"Ry_{joint}"] = reactions[joint][:, 0], reactions[joint][:, 1]
        return cls({name: np.ascontiguousarray(cols[name]) for name in COLUMNS}, solver)

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.columns[name]
        except KeyError:
            raise KeyError(f"no column {name!r}; columns: {', '.join(self.columns)}") from None

    def __len__(self) -> int:
        return len(self.columns["crank_angle_deg"])

    @property
    def names(self) -> list[str]:
        return list(self.columns)

    def angles(self, prefix: str = "") -> np.ndarray:
        """Body-indexed (N, 8) array of the angles (prefix ""), rates ("d") or accelerations ("dd")."""
        out = np.zeros((len(self), 8))
        for body, name in enumerate(ANGLE_NAMES, start=1):
            out[:, body] = self.columns[prefix + name]
        return out

    def to_csv(self, path: str | Path, progress=None) -> None:
        """Write the table (header + one row per frame); atomic: all or nothing.
        `progress(done, total)` is called as the rows are written."""
        write_csv_atomic(path, self.names, list(self.columns.values()), progress)
