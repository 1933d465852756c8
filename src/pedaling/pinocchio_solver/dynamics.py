"""Inverse dynamics with Pinocchio: tau = rnea(q, v, a) − Jcᵀ λ, batched over frames.

λ is the force on each foot, expressed in its crank pin's frame (the frame of the constraint's
rows): the foot gets −F at its spindle and the crank +F at its pin (F: force of the foot on the
pedal). RNEA runs on the reaction model, the same tree with two massless sliders along the
parent's x and y before every joint, held at rest: their generalized forces are the force the
parent exerts on the child through the joint, in the parent's frame. The pedal forces add to
those what they push through the joint: +F_s at each joint of leg s (its subtree holds that
foot), −(F_R + F_L) at the crank. A test checks all of it against rnea with external forces
and data.f.
"""

from __future__ import annotations

import os

import numpy as np
import pinocchio as pin

from .model import JOINTS, PedalingModel

# The parent body of each joint's sliders, as its column in (q1, q2, q3, theta4..theta7);
# None for the ground.
PARENT_ANGLE = {"crank": None, "hip_R": None, "knee_R": 4, "ankle_R": 3,  # theta5, theta4
                "hip_L": None, "knee_L": 6, "ankle_L": 5}  # theta7, theta6
THREADS = max(1, min(2, os.cpu_count() or 1))


class ReactionRNEA:
    """RNEA over many frames on the reaction model (rneaInParallel on a model pool)."""

    def __init__(self, pm: PedalingModel):
        self.pm = pm
        model, rmodel = pm.model, pm.reaction_model
        self.pool = pin.ModelPool(rmodel, THREADS)
        self.q_index, self.v_index = [], []
        for name in JOINTS:
            plain, aug = model.joints[pm.joint_id[name]], rmodel.joints[rmodel.getJointId(name)]
            self.q_index += zip(range(plain.idx_q, plain.idx_q + plain.nq), range(aug.idx_q, aug.idx_q + aug.nq))
            self.v_index.append((plain.idx_v, aug.idx_v))
        self.slider_v = {name: [rmodel.joints[rmodel.getJointId(f"{name}_{a}")].idx_v for a in "xy"]
                         for name in JOINTS}
        self.neutral = pin.neutral(rmodel)

    def generalized_forces(self, Q, V, A):
        """(N, nv_reaction) generalized forces of the reaction model at rest in its sliders."""
        rmodel, n = self.pm.reaction_model, len(Q)
        q = np.tile(self.neutral, (n, 1))
        v, a = np.zeros((n, rmodel.nv)), np.zeros((n, rmodel.nv))
        for plain, aug in self.q_index:
            q[:, aug] = Q[:, plain]
        for plain, aug in self.v_index:
            v[:, aug], a[:, aug] = V[:, plain], A[:, plain]
        tau = np.empty((rmodel.nv, n), order="F")
        pin.rneaInParallel(THREADS, self.pool, np.asfortranarray(q.T), np.asfortranarray(v.T),
                           np.asfortranarray(a.T), tau)
        return tau.T


def moments_and_reactions(rnea: ReactionRNEA, Q, V, A, Jc, q1, angles, pedal_forces):
    """Per CONVENTIONS joint: moments (N,) [N·m] and reaction forces (N, 2) [N], global
    components, proximal on distal. `angles` (N, 7) absolute, `pedal_forces` (N, 4) [N]."""
    tau_all = rnea.generalized_forces(Q, V, A)
    # λ: force on each foot (−F) in its crank pin's frame, turned by −ψ_crank = q1.
    c, s = np.cos(q1), np.sin(q1)
    lam = np.empty((len(q1), 4))
    for col in (0, 2):
        fx, fy = -pedal_forces[:, col], -pedal_forces[:, col + 1]
        lam[:, col], lam[:, col + 1] = c * fx - s * fy, s * fx + c * fy
    JcT_lambda = np.einsum("nri,nr->ni", Jc, lam)
    moments, reactions = {}, {}
    for (plain, aug), name in zip(rnea.v_index, JOINTS):
        moments[name] = tau_all[:, aug] - JcT_lambda[:, plain]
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
