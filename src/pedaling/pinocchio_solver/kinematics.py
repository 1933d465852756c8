"""Closing the loops with Pinocchio: configuration, velocity and acceleration of the tree.

Given the inputs q_in = (q1, q2, q3) (absolute, CONVENTIONS), the joint configuration q
solves c(q) = 0 (both pedal loops, the in-plane rows of each point-anchor constraint) and
s(q) = q_in (the absolute crank and foot angles, linear in the joint rotations, S = ∂s/∂v).
Newton-Raphson steps dv = −[Jc; S]⁻¹ [c; s − q_in] are taken with pin.integrate. Then
[Jc; S] v = [0; q̇_in] and [Jc; S] a = [−drift; q̈_in], the drift J̇c v being Pinocchio's
constraint acceleration error at a = 0. Frames are looped over only for Pinocchio's calls;
the 7×7 solves are batched over all frames.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from ..errors import ConvergenceError
from .model import IN_PLANE_ROWS, PedalingModel, absolute_from_joint_angles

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
        self.loops = (self.model, self.data, *pm.constraints, *self.cdata)

    def absolute_angles(self, q: np.ndarray) -> np.ndarray:
        """(..., 7): q1, q2, q3, theta4..theta7 [rad] of configuration(s) q (not wrapped)."""
        return np.stack(absolute_from_joint_angles(self.pm.joint_angles(q)), axis=-1)

    def loop_rows(self, q: np.ndarray, error: np.ndarray, jacobian: np.ndarray) -> None:
        """Both loops at q: their 3-D residuals into `error` (2, 3) [m] and Jacobians into
        `jacobian` (2, 3, nv). The z rows are identically zero in this planar model."""
        model, data, c0, c1, d0, d1 = self.loops  # the solver's hot path: no lookups
        pin.computeJointJacobians(model, data, q)  # also places the joints (forward kinematics)
        c0.calc(model, data, d0)
        c1.calc(model, data, d1)
        error[0], error[1] = d0.constraint_position_error, d1.constraint_position_error
        jacobian[0], jacobian[1] = c0.jacobian(model, data, d0), c1.jacobian(model, data, d1)

    def constraint_rows(self, q: np.ndarray):
        """In-plane residual c(q) (4,) [m] and Jacobian Jc (4, nv) of both loops, stacked."""
        error, jacobian = np.empty((2, 3)), np.empty((2, 3, self.model.nv))
        self.loop_rows(q, error, jacobian)
        return error[:, :IN_PLANE_ROWS].reshape(4), jacobian[:, :IN_PLANE_ROWS].reshape(4, -1)

    def _residual(self, c, q, q_in):
        return np.concatenate((c, _wrap_pi(self.absolute_angles(q)[:3] - q_in)))

    def close(self, q: np.ndarray, q_in: np.ndarray, where: str = ""):
        """Newton-Raphson from `q` to the closed configuration with inputs `q_in` (3,) [rad]."""
        for _ in range(MAX_ITERATIONS + 1):
            c, Jc = self.constraint_rows(q)
            residual = self._residual(c, q, q_in)
            if np.abs(residual).max() < TOLERANCE:
                return q
            q = pin.integrate(self.model, q, -np.linalg.solve(np.vstack((Jc, self.pm.S)), residual))
        raise ConvergenceError(
            f"Newton-Raphson on the pedal-loop constraints did not converge{where}"
            f" (residual {np.abs(residual).max():.3g} after {MAX_ITERATIONS} iterations)"
        )

    def solve(self, Q, q_in, dq_in, ddq_in, angles_deg):
        """Close every frame from the starting configurations `Q` (N, nq), then velocities and
        accelerations. Returns Q, V, A ((N, nq), (N, nv), (N, nv)) and Jc (N, 4, nv)."""
        model, data, c0, c1, d0, d1 = self.loops
        n, nv = len(Q), model.nv
        Q = np.array(Q)
        # Pass 1: residuals and Jacobians of both loops at every frame; Newton-Raphson where the
        # starting configuration does not already close the loops.
        error, jacobian = np.empty((n, 2, 3)), np.empty((n, 2, 3, nv))
        rows = self.loop_rows
        for q, e, J in zip(Q, error, jacobian):
            rows(q, e, J)
        inputs = _wrap_pi(self.absolute_angles(Q)[:, :3] - q_in)
        for k in np.flatnonzero(np.maximum(np.abs(error).max((1, 2)), np.abs(inputs).max(1)) >= TOLERANCE):
            Q[k] = self.close(Q[k], q_in[k], where=f" at crank angle {angles_deg[k]:g}°")
            self.loop_rows(Q[k], error[k], jacobian[k])
        Jc = jacobian[:, :, :IN_PLANE_ROWS].reshape(n, 4, nv)
        system = np.concatenate((Jc, np.broadcast_to(self.pm.S, (n, 3, nv))), axis=1)  # [Jc; S]
        V = np.linalg.solve(system, np.concatenate((np.zeros((n, 4)), dq_in), axis=1)[..., None])[..., 0]
        # Pass 2: the drift J̇c v, the constraint acceleration error at a = 0.
        drift = np.empty((n, 2, 3))
        for q, v, b in zip(Q, V, drift):
            pin.forwardKinematics(model, data, q, v, self.zero_a)
            c0.calc(model, data, d0)
            c1.calc(model, data, d1)
            b[0], b[1] = d0.constraint_acceleration_error, d1.constraint_acceleration_error
        drift = drift[:, :, :IN_PLANE_ROWS].reshape(n, 4)
        A = np.linalg.solve(system, np.concatenate((-drift, ddq_in), axis=1)[..., None])[..., 0]
        return Q, V, A, Jc
