"""Closing the loops with Pinocchio: configuration, velocity and acceleration of the tree.

Given the inputs q_in = (q1, q2, q3) (absolute, CONVENTIONS), the joint configuration q
solves c(q) = 0 (both pedal loops, the in-plane rows of each point-anchor constraint) and
s(q) = q_in (the absolute crank and foot angles, linear in the joint rotations, S = ∂s/∂v).
Newton-Raphson steps dv = −[Jc; S]⁻¹ [c; s − q_in] are taken with pin.integrate. Then
[Jc; S] v = [0; q̇_in] and [Jc; S] a = [−drift; q̈_in], the drift J̇c v being Pinocchio's
constraint acceleration error at a = 0.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from ..errors import ConvergenceError
from .model import IN_PLANE, JOINTS, PedalingModel, absolute_from_joint_angles

TOLERANCE = 1e-13  # [m] and [rad]: largest loop residual and input-angle error accepted
MAX_ITERATIONS = 30


def _wrap_pi(x):
    return (x + math.pi) % (2 * math.pi) - math.pi


class LoopKinematics:
    """Pinocchio data and constraint data for one model, reused frame after frame."""

    def __init__(self, pm: PedalingModel):
        self.pm = pm
        self.model = pm.model
        self.data = pm.model.createData()
        self.cdata = [c.createData() for c in pm.constraints]
        self.zero_a = np.zeros(pm.model.nv)

    def absolute_angles(self, q: np.ndarray) -> np.ndarray:
        """(q1, q2, q3, theta4..theta7) [rad] of a configuration (not wrapped)."""
        return np.array(absolute_from_joint_angles({n: self.pm.joint_angle(q, n) for n in JOINTS}))

    def constraint_rows(self, q: np.ndarray):
        """Stacked in-plane residual c(q) (4,) [m] and Jacobian Jc (4, nv) of both loops."""
        model, data = self.model, self.data
        pin.computeJointJacobians(model, data, q)  # also places the joints (forward kinematics)
        residual, jacobian = [], []
        for c, cd in zip(self.pm.constraints, self.cdata):
            c.calc(model, data, cd)
            residual.append(cd.constraint_position_error[IN_PLANE])
            jacobian.append(c.jacobian(model, data, cd)[IN_PLANE])
        return np.concatenate(residual), np.vstack(jacobian)

    def close(self, q: np.ndarray, q_in: np.ndarray, where: str = ""):
        """Newton-Raphson from `q` to the closed configuration with inputs `q_in` (3,) [rad].

        Returns (q, A) with A = [Jc; S] at the solution.
        """
        S = self.pm.S
        for _ in range(MAX_ITERATIONS + 1):
            c, Jc = self.constraint_rows(q)
            inputs = _wrap_pi(self.absolute_angles(q)[:3] - q_in)
            residual = np.concatenate((c, inputs))
            A = np.vstack((Jc, S))
            if np.abs(residual).max() < TOLERANCE:
                return q, A
            q = pin.integrate(self.model, q, -np.linalg.solve(A, residual))
        raise ConvergenceError(
            f"Newton-Raphson on the pedal-loop constraints did not converge{where}"
            f" (residual {np.abs(residual).max():.3g} after {MAX_ITERATIONS} iterations)"
        )

    def rates(self, q, A, dq_in, ddq_in):
        """Joint velocity v and acceleration a (each (nv,)) for input rates (3,) [rad/s, rad/s²]."""
        nc = A.shape[0] - 3
        v = np.linalg.solve(A, np.concatenate((np.zeros(nc), dq_in)))
        pin.forwardKinematics(self.model, self.data, q, v, self.zero_a)
        drift = []
        for c, cd in zip(self.pm.constraints, self.cdata):
            c.calc(self.model, self.data, cd)
            drift.append(cd.constraint_acceleration_error[IN_PLANE])  # J̇c v at a = 0
        a = np.linalg.solve(A, np.concatenate((-np.concatenate(drift), ddq_in)))
        return v, a
