"""The paper's Newton-Euler inverse dynamics (section 2.3, eqs. 16-18), per frame.

Step 2: centre-of-mass accelerations from the kinematics. Step 4: the 14×14 force system
(Σ Fx, Σ Fy = m a for bodies 1..7, eqs. 16-17). Step 5: the 7×7 moment system about each
centre of mass (eq. 18), with the joint forces of step 4 as inputs.

The fourteen joint-force unknowns, in the paper's order with its body numbering corrected:
R1 (ground-crank), R24 (right ankle), R36 (left ankle), R45 (right knee), R5 (right hip),
R7 (left hip), R67 (left knee), x components then y. (The paper lists R37 and R6; the left foot
3 joins the left shank 6, and the left hip joins ground and the left thigh 7.) Each R is the
force of the proximal body on the distal body, as in CONVENTIONS; the moment unknowns M1, M24,
M36, M45, M5, M7, M67 follow the same order and sign (proximal on distal, counter-clockwise).
"""

from __future__ import annotations

import numpy as np

from ..linkage import CRANK, FOOT_L, FOOT_R, GROUND, SHANK_L, SHANK_R, THIGH_L, THIGH_R, Linkage
from ..points import PointKinematics, SegmentTerms, cross, crank_pin, leg_points

# (proximal, distal) body of each joint, in the unknowns' order.
JOINTS = (
    ("R1", GROUND, CRANK), ("R24", SHANK_R, FOOT_R), ("R36", SHANK_L, FOOT_L),
    ("R45", THIGH_R, SHANK_R), ("R5", GROUND, THIGH_R), ("R7", GROUND, THIGH_L),
    ("R67", THIGH_L, SHANK_L),
)
BODIES = (CRANK, FOOT_R, FOOT_L, SHANK_R, THIGH_R, SHANK_L, THIGH_L)  # equation rows


def incidence() -> np.ndarray:
    """A[b, j] = +1 where body b is joint j's distal body, −1 where it is the proximal (7×7)."""
    A = np.zeros((7, 7))
    for j, (_, proximal, distal) in enumerate(JOINTS):
        A[BODIES.index(distal), j] = 1.0
        if proximal != GROUND:
            A[BODIES.index(proximal), j] = -1.0
    return A


# The systems' matrices are constant: A and [A 0; 0 A]. Their inverses (of a tree's incidence
# matrix: entries 0 and ±1) turn each solve into exact sums of right-hand sides, for all frames
# in one product (five times faster than a solve with N right-hand sides, same digits).
A_INV = np.linalg.inv(incidence())
SYSTEM14_INV = np.kron(np.eye(2), A_INV)  # [A 0; 0 A]⁻¹


def body_points(lk: Linkage, phi, dphi, ddphi):
    """Centres of mass of bodies 1..7 and the position of each joint, as PointKinematics."""
    terms = SegmentTerms(phi, dphi, ddphi)
    right, left = leg_points(lk, "right", terms), leg_points(lk, "left", terms)
    still = np.zeros((phi.shape[0], 2))
    zero = PointKinematics(still, still, still)  # the crank's centre of mass, on its axis
    com = {
        CRANK: zero, FOOT_R: right["com_foot"], FOOT_L: left["com_foot"],
        SHANK_R: right["com_shank"], THIGH_R: right["com_thigh"],
        SHANK_L: left["com_shank"], THIGH_L: left["com_thigh"],
    }
    joint_at = {
        "R1": zero.p, "R24": right["ankle"].p, "R36": left["ankle"].p, "R45": right["knee"].p,
        "R5": right["hip"].p, "R7": left["hip"].p, "R67": left["knee"].p,
    }
    pins = {"right": crank_pin(lk, "right", terms).p, "left": crank_pin(lk, "left", terms).p}
    spindles = {"right": right["spindle"].p, "left": left["spindle"].p}
    return com, joint_at, pins, spindles


def inverse_dynamics(lk: Linkage, phi, dphi, ddphi, pedal_forces):
    """Joint forces R (N, 7, 2) [N] and moments M (N, 7) [N·m] in the JOINTS order.

    `pedal_forces` (N, 4) = Fx_R, Fy_R, Fx_L, Fy_L, the force of each foot on its pedal.
    """
    n = phi.shape[0]
    com, joint_at, pins, spindles = body_points(lk, phi, dphi, ddphi)
    F = {"right": pedal_forces[:, 0:2], "left": pedal_forces[:, 2:4]}
    gravity = np.array([0.0, -lk.g])
    # External (pedal) forces and their points of application, per body.
    external = {CRANK: [(F["right"], pins["right"]), (F["left"], pins["left"])],
                FOOT_R: [(-F["right"], spindles["right"])], FOOT_L: [(-F["left"], spindles["left"])]}

    A = incidence()
    # Step 4, eqs. 16-17: [A 0; 0 A] {Rx; Ry} = {m(ẍ) − Σ F_ext,x; m(ÿ + g) − Σ F_ext,y}
    rhs14 = np.zeros((n, 14))
    for row, body in enumerate(BODIES):
        m_a = lk.m[body] * (com[body].a - gravity)
        ext = sum((f for f, _ in external.get(body, [])), np.zeros((n, 2)))
        rhs14[:, row] = m_a[:, 0] - ext[:, 0]
        rhs14[:, 7 + row] = m_a[:, 1] - ext[:, 1]
    solution = rhs14 @ SYSTEM14_INV.T
    R = np.stack((solution[:, :7], solution[:, 7:]), axis=-1)  # (N, 7, 2)

    # Step 5, eq. 18: A {M} = I α − Σ_j A_bj (r_j − c_b) × R_j − Σ (r_ext − c_b) × F_ext
    rhs7 = np.zeros((n, 7))
    for row, body in enumerate(BODIES):
        c = com[body].p
        alpha = -ddphi[:, body]  # ω = −φ̇ about +z (clockwise angles)
        moment = np.zeros(n)
        for j, (name, _, _) in enumerate(JOINTS):
            if A[row, j] != 0.0:
                moment += A[row, j] * cross(joint_at[name] - c, R[:, j])
        for f, point in external.get(body, []):
            moment += cross(point - c, f)
        rhs7[:, row] = lk.I[body] * alpha - moment
    M = rhs7 @ A_INV.T
    return R, M
