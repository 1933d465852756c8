"""Positions, velocities and accelerations of the joints and centres of mass.

Angles are absolute, clockwise from the upward vertical, with ``e(φ) = (sin φ, cos φ)``
(CONVENTIONS.md). Angle arrays ``phi`` have shape (N, 8), one column per body (column 0, the
ground, is zero), so ``phi[:, 4]`` is theta4; ``dphi`` and ``ddphi`` are their rates.
A point ``p = H + Σ l_k e(φ_k)``, built segment by segment down the leg, has ``ṗ = Σ l_k e'(φ_k) φ̇_k`` and
``p̈ = Σ l_k (e'(φ_k) φ̈_k − e(φ_k) φ̇_k²)``, with ``e'(φ) = (cos φ, −sin φ)``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .linkage import CRANK, CRANK_SIGN, LEG_BODIES, Linkage


class PointKinematics(NamedTuple):
    """Position [m], velocity [m/s] and acceleration [m/s²], each (N, 2)."""

    p: np.ndarray
    v: np.ndarray
    a: np.ndarray


def unit(phi: np.ndarray) -> np.ndarray:
    """e(φ) = (sin φ, cos φ), shape (..., 2)."""
    return np.stack((np.sin(phi), np.cos(phi)), axis=-1)


class SegmentTerms:
    """The unit vectors of every body, computed once: e(φ), e'(φ), and the rate products that
    a term l·e(φ_b) adds to a point's velocity (l e' φ̇) and acceleration (l (e' φ̈ − e φ̇²))."""

    def __init__(self, phi, dphi, ddphi):
        s, c = np.sin(phi), np.cos(phi)
        self.e, ep = np.stack((s, c), axis=-1), np.stack((c, -s), axis=-1)  # (N, 8, 2)
        w = dphi[..., None]
        self.ev = ep * w
        self.ea = ep * ddphi[..., None] - self.e * w**2

    def fixed(self, origin) -> PointKinematics:
        """A point of the ground [m]."""
        n = self.e.shape[0]
        still = np.zeros((n, 2))
        return PointKinematics(np.broadcast_to(np.asarray(origin, dtype=float), (n, 2)), still, still)

    def along(self, start: PointKinematics, body: int, length: float) -> PointKinematics:
        """The point `length` [m] along body `body` from the point `start`: start + l e(φ)."""
        return PointKinematics(start.p + length * self.e[:, body], start.v + length * self.ev[:, body],
                               start.a + length * self.ea[:, body])


def crank_pin(linkage: Linkage, side: str, terms: SegmentTerms) -> PointKinematics:
    """The pedal spindle as a point of the crank: ±(L1/2) e(q1)."""
    half = CRANK_SIGN[side] * 0.5 * linkage.L[CRANK]
    return terms.along(terms.fixed((0.0, 0.0)), CRANK, half)


def leg_points(linkage: Linkage, side: str, terms: SegmentTerms) -> dict[str, PointKinematics]:
    """Hip, knee, ankle, spindle and the three centres of mass of one leg, down from the hip."""
    thigh, shank, foot = LEG_BODIES[side]
    L, d = linkage.L, linkage.d
    hip = terms.fixed(linkage.hip)
    knee = terms.along(hip, thigh, L[thigh])
    ankle = terms.along(knee, shank, L[shank])
    return {
        "hip": hip, "knee": knee, "ankle": ankle, "spindle": terms.along(ankle, foot, L[foot]),
        "com_thigh": terms.along(hip, thigh, d[thigh]),
        "com_shank": terms.along(knee, shank, d[shank]),
        "com_foot": terms.along(ankle, foot, d[foot]),
    }


def cross(r: np.ndarray, f: np.ndarray) -> np.ndarray:
    """z component of r × f for (N, 2) arrays."""
    return r[:, 0] * f[:, 1] - r[:, 1] * f[:, 0]
