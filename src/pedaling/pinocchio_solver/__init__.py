"""The Pinocchio solver: the seven-segment tree, the pedal loops as constraints, RNEA."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..closure import assemble_leg
from ..config import Config
from ..linkage import Linkage
from ..motion import Motion
from ..result import JOINT_NAMES, Result
from .dynamics import PedalForceMap, joint_moments_and_reactions
from .kinematics import LoopKinematics
from .model import PedalingModel, build, joint_angles_from_absolute

__all__ = ["PedalingModel", "build", "solve", "solve_model"]


def solve(config: Config, motion: Motion, pedal_forces: np.ndarray) -> Result:
    """Solve every frame of `motion` with the Pinocchio model of the config."""
    return solve_model(build(config), motion, pedal_forces, Linkage.from_config(config))


def solve_model(pm: PedalingModel, motion: Motion, pedal_forces: np.ndarray, linkage: Linkage) -> Result:
    n = len(motion)
    kin = LoopKinematics(pm)
    force_map = PedalForceMap(pm)
    q_in, dq_in, ddq_in = motion.q, motion.dq, motion.ddq
    # Starting guess: the closed-form assembly on the knee-forward branch (closure.py).
    t4, t5 = assemble_leg(linkage, "right", q_in[:, 0], q_in[:, 1], motion.crank_angle_deg)
    t6, t7 = assemble_leg(linkage, "left", q_in[:, 0], q_in[:, 2], motion.crank_angle_deg)
    phi, dphi, ddphi = (np.zeros((n, 8)) for _ in range(3))
    moments = {j: np.empty(n) for j in JOINT_NAMES}
    reactions = {j: np.empty((n, 2)) for j in JOINT_NAMES}
    for k in range(n):
        guess = pm.configuration(joint_angles_from_absolute(*q_in[k], t4[k], t5[k], t6[k], t7[k]))
        q, A = kin.close(guess, q_in[k], where=f" at crank angle {motion.crank_angle_deg[k]:g}°")
        v, a = kin.rates(q, A, dq_in[k], ddq_in[k])
        tau = pin.rnea(pm.model, kin.data, q, v, a, force_map.external_forces(kin.data, pedal_forces[k]))
        m, r = joint_moments_and_reactions(pm, kin.data, tau)
        for j in JOINT_NAMES:
            moments[j][k], reactions[j][k] = m[j], r[j]
        angles = kin.absolute_angles(q)
        angles[0] = q_in[k, 0] + (angles[0] - q_in[k, 0] + np.pi) % (2 * np.pi) - np.pi  # continuous q1
        phi[k, 1:] = angles
        dphi[k, 1:] = pm.S_absolute @ v
        ddphi[k, 1:] = pm.S_absolute @ a
    return Result.from_solution(motion.crank_angle_deg, motion.time_s, phi, dphi, ddphi,
                                pedal_forces, moments, reactions, solver="pinocchio")
