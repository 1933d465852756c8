"""Joint powers and the rate of change of the linkage's energy: the power balance of
CONVENTIONS.md, Σ_j P_j = d/dt (kinetic + potential energy), holds for any correct solver."""

from __future__ import annotations

import numpy as np

from .linkage import CRANK, LEG_BODIES, SIDE_SUFFIX, Linkage
from .points import Points
from .result import ANGLE_NAMES, JOINT_BODIES, JOINT_NAMES, Result


def joint_powers(result: Result) -> dict[str, np.ndarray]:
    """P_j = M_j (ω_distal − ω_proximal) [W] per joint, with ω = −φ̇ (clockwise angles)."""
    def omega(body):  # the ground (body 0) is still
        return -result["d" + ANGLE_NAMES[body - 1]] if body else 0.0

    return {j: result[f"M_{j}"] * (omega(JOINT_BODIES[j][1]) - omega(JOINT_BODIES[j][0]))
            for j in JOINT_NAMES}


def energy_rate(linkage: Linkage, result: Result) -> np.ndarray:
    """d/dt (kinetic + potential energy) [W] of bodies 1..7 from the result's kinematics:
    Σ_b m_b v_b·a_b + I_b ω_b α_b + m_b g v_b,y (the crank's centre of mass is on its axis)."""
    phi, dphi, ddphi = result.angles(), result.angles("d"), result.angles("dd")
    rate = linkage.I[CRANK] * dphi[:, CRANK] * ddphi[:, CRANK]
    points = Points(linkage, phi, dphi, ddphi)
    for side, bodies in LEG_BODIES.items():
        for body, name in zip(bodies, ("com_thigh", "com_shank", "com_foot")):
            p = points[f"{name}_{SIDE_SUFFIX[side]}"]
            rate = rate + linkage.m[body] * (np.einsum("ni,ni->n", p.v, p.a) + linkage.g * p.v[:, 1])
            rate = rate + linkage.I[body] * dphi[:, body] * ddphi[:, body]
    return rate
