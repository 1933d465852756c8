"""Inverse dynamics with Pinocchio: tau = rnea(q, v, a) − Jcᵀ λ, batched over frames.

λ is the force on each foot, expressed in its crank pin's frame (the frame of the constraint's
rows): the foot gets −F at its spindle and the crank +F at its pin (F: force of the foot on the
pedal). RNEA runs on the reaction model (augmented.py), the same tree with a massless slider
before every joint, held at rest: its generalized force is the force the parent exerts on the
child through the joint, in the parent's axes (the URDF's joints carry no rotation). The pedal forces add to
those what they push through the joint: +F_s at each joint of leg s (its subtree holds that
foot), −(F_R + F_L) at the crank. A test checks all of it against rnea with external forces
and data.f.
"""

from __future__ import annotations

import numpy as np

from .augmented import BatchRNEA
from .model import JOINTS, PedalingModel

# The parent body of each joint's slider, as its column in (q1, q2, q3, theta4..theta7);
# None for the ground.
PARENT_ANGLE = {"crank": None, "hip_R": None, "knee_R": 4, "ankle_R": 3,  # theta5, theta4
                "hip_L": None, "knee_L": 6, "ankle_L": 5}  # theta7, theta6


class ReactionRNEA(BatchRNEA):
    """RNEA over many frames on the reaction model; `moment_v` and `slider_v` are the columns
    of each joint's own generalized force and of its slider's x and y."""

    def __init__(self, pm: PedalingModel):
        super().__init__(pm.model, pm.reaction_model)
        self.moment_v = {name: self.idx_v(name) for name in JOINTS}
        self.slider_v = {name: self.idx_v(f"{name}_slider", rows=2) for name in JOINTS}
        self.plain_v = {name: pm.idx_v(name) for name in JOINTS}


def moments_and_reactions(rnea: ReactionRNEA, Q, V, A, Jc, q1, angles, pedal_forces):
    """Per CONVENTIONS joint: moments (N,) [N·m] and reaction forces (N, 2) [N], global
    components, proximal on distal. `angles` (N, 7) absolute, `pedal_forces` (N, 4) [N]."""
    tau_all = rnea(Q, V, A)
    # λ: force on each foot (−F) in its crank pin's frame, turned by −ψ_crank = q1.
    c, s = np.cos(q1), np.sin(q1)
    lam = np.empty((len(q1), 4))
    for col in (0, 2):
        fx, fy = -pedal_forces[:, col], -pedal_forces[:, col + 1]
        lam[:, col], lam[:, col + 1] = c * fx - s * fy, s * fx + c * fy
    JcT_lambda = np.einsum("nri,nr->ni", Jc, lam)
    moments, reactions = {}, {}
    for name in JOINTS:
        moments[name] = tau_all[:, rnea.moment_v[name]] - JcT_lambda[:, rnea.plain_v[name]]
        local = tau_all[:, rnea.slider_v[name]]
        parent = PARENT_ANGLE[name]
        psi = np.zeros(len(q1)) if parent is None else -angles[:, parent]
        cp, sp = np.cos(psi), np.sin(psi)
        world = np.column_stack((cp * local[:, 0] - sp * local[:, 1], sp * local[:, 0] + cp * local[:, 1]))
        if name == "crank":
            world -= pedal_forces[:, 0:2] + pedal_forces[:, 2:4]
        else:
            world += pedal_forces[:, 0:2] if name.endswith("_R") else pedal_forces[:, 2:4]
        reactions[name] = world
    return moments, reactions
