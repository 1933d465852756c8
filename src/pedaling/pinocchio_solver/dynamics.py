"""Inverse dynamics with Pinocchio: RNEA with the pedal forces as external forces.

The foot receives −F at its spindle and the crank +F at its pin (F: force of the foot on the
pedal). With these in `fext`, tau = rnea(q, v, a, fext) equals rnea(q, v, a) − Jcᵀ λ, λ the
force on the foot in the crank's frame (tested), and data.f[j] is the spatial force that
joint j's parent exerts on its child, whose linear part is the CONVENTIONS reaction force.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .model import JOINTS, PedalingModel


class PedalForceMap:
    """Pedal forces (world, 2-D) → Pinocchio external forces on the joints (local frames)."""

    def __init__(self, pm: PedalingModel):
        model = pm.model
        self.pm = pm
        self.points = []  # (joint id, point in joint frame, sign of F, side column)
        for s, col in (("R", 0), ("L", 2)):
            for frame, sign in ((f"pin_{s}", 1.0), (f"spindle_{s}", -1.0)):
                fr = model.frames[model.getFrameId(frame)]
                self.points.append((fr.parentJoint, fr.placement.translation.copy(), sign, col))
        self.fext = pin.StdVec_Force()
        for _ in range(model.njoints):
            self.fext.append(pin.Force.Zero())

    def external_forces(self, data: pin.Data, forces: np.ndarray) -> pin.StdVec_Force:
        """`forces` (4,) = Fx_R, Fy_R, Fx_L, Fy_L [N] → fext (per joint, local frame)."""
        totals = {}
        for joint, point, sign, col in self.points:
            R = data.oMi[joint].rotation
            f_local = R.T @ np.array([sign * forces[col], sign * forces[col + 1], 0.0])
            lin, ang = totals.get(joint, (np.zeros(3), np.zeros(3)))
            totals[joint] = (lin + f_local, ang + np.cross(point, f_local))
        for j in range(len(self.fext)):
            lin, ang = totals.get(j, (np.zeros(3), np.zeros(3)))
            self.fext[j] = pin.Force(lin, ang)
        return self.fext


def joint_moments_and_reactions(pm: PedalingModel, data: pin.Data, tau: np.ndarray):
    """Per CONVENTIONS joint: the moment tau [N·m] and the reaction force (2,) [N] in world
    components, proximal on distal (data.f after RNEA, rotated from the joint's frame)."""
    moments, reactions = {}, {}
    for name in JOINTS:
        jid = pm.joint_id[name]
        moments[name] = tau[pm.model.joints[jid].idx_v]
        reactions[name] = (data.oMi[jid].rotation @ data.f[jid].linear)[:2]
    return moments, reactions
