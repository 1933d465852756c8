"""The Pinocchio model of the linkage: the tree from the URDF, gravity in the plane, and the
two pedal loops as point-anchor constraints (each spindle pinned to its crank pin).

Ids are looked up by name, never by position; q and v indices come from each joint's idx_q and
idx_v (the crank is a continuous joint: nq = 2, nv = 1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..config import Config
from .urdf import urdf_text

JOINTS = ("crank", "hip_R", "knee_R", "ankle_R", "hip_L", "knee_L", "ankle_L")
LEGS = {"R": ("hip_R", "knee_R", "ankle_R"), "L": ("hip_L", "knee_L", "ankle_L")}
IN_PLANE = [0, 1]  # rows x, y of a point constraint; z is identically zero in this model


@dataclass
class PedalingModel:
    """`model` (pin.Model) with gravity (0, −g, 0), `constraints` (right, left pedal loops),
    joint ids `joint_id[name]`, and `S_absolute` (7 × nv), the map from v to the absolute
    rates (q̇1, q̇2, q̇3, θ̇4..θ̇7); its first three rows `S` give S v = q̇_in."""

    model: pin.Model
    constraints: list
    joint_id: dict
    S_absolute: np.ndarray

    @property
    def S(self) -> np.ndarray:
        return self.S_absolute[:3]

    def idx_q(self, name: str) -> int:
        return self.model.joints[self.joint_id[name]].idx_q

    def idx_v(self, name: str) -> int:
        return self.model.joints[self.joint_id[name]].idx_v

    def joint_angle(self, q: np.ndarray, name: str) -> float:
        """The joint's rotation [rad] from its configuration (cos, sin for a continuous joint)."""
        joint = self.model.joints[self.joint_id[name]]
        if joint.nq == 2:
            return float(np.arctan2(q[joint.idx_q + 1], q[joint.idx_q]))
        return float(q[joint.idx_q])

    def configuration(self, angles: dict) -> np.ndarray:
        """q from joint rotations [rad] keyed by joint name."""
        q = pin.neutral(self.model)
        for name, value in angles.items():
            joint = self.model.joints[self.joint_id[name]]
            if joint.nq == 2:
                q[joint.idx_q:joint.idx_q + 2] = np.cos(value), np.sin(value)
            else:
                q[joint.idx_q] = value
        return q


def joint_angles_from_absolute(q1, q2, q3, t4, t5, t6, t7) -> dict:
    """CONVENTIONS absolute angles → joint rotations (counter-clockwise, child vs parent)."""
    return {"crank": -q1, "hip_R": -t5, "knee_R": t5 - t4, "ankle_R": t4 - q2,
            "hip_L": -t7, "knee_L": t7 - t6, "ankle_L": t6 - q3}


def absolute_from_joint_angles(j: dict):
    """Joint rotations → (q1, q2, q3, theta4, theta5, theta6, theta7), not wrapped."""
    t5 = -j["hip_R"]
    t4 = t5 - j["knee_R"]
    t7 = -j["hip_L"]
    t6 = t7 - j["knee_L"]
    return -j["crank"], t4 - j["ankle_R"], t6 - j["ankle_L"], t4, t5, t6, t7


def build(config: Config) -> PedalingModel:
    """The model of a config: tree from `urdf_text`, gravity, the pedal-loop constraints."""
    model = pin.buildModelFromXML(urdf_text(config))
    model.gravity.linear = np.array([0.0, -config.gravity, 0.0])
    joint_id = {name: model.getJointId(name) for name in JOINTS}
    constraints = []
    for s in ("R", "L"):
        pin_frame = model.frames[model.getFrameId(f"pin_{s}")]
        spindle = model.frames[model.getFrameId(f"spindle_{s}")]
        assert pin_frame.parentJoint == joint_id["crank"] and spindle.parentJoint == joint_id[f"ankle_{s}"]
        # joint1 = crank at its pin, joint2 = foot at its spindle: the residual is the spindle
        # seen from the pin in the crank's frame, λ acts on the foot in the crank's frame.
        c = pin.PointAnchorConstraintModel(model, pin_frame.parentJoint, pin_frame.placement,
                                           spindle.parentJoint, spindle.placement)
        c.name = f"pedal_{s}"
        constraints.append(c)
    # Absolute angles are minus the sums of joint rotations from the ground (model docstring).
    sums = {0: ["crank"], 1: list(LEGS["R"]), 2: list(LEGS["L"]), 3: ["hip_R", "knee_R"],
            4: ["hip_R"], 5: ["hip_L", "knee_L"], 6: ["hip_L"]}
    S_absolute = np.zeros((7, model.nv))
    for row, names in sums.items():
        for name in names:
            S_absolute[row, model.joints[joint_id[name]].idx_v] = -1.0
    return PedalingModel(model, constraints, joint_id, S_absolute)
