"""Positions, velocities and accelerations of the joints and centres of mass.

Angles are absolute, clockwise from the upward vertical, with ``e(φ) = (sin φ, cos φ)``
(CONVENTIONS.md). Angle arrays ``phi`` have shape (N, 8), one column per body (column 0, the
ground, is zero), so ``phi[:, 4]`` is theta4; ``dphi`` and ``ddphi`` are their rates.
A point ``p = H + Σ l_k e(φ_k)`` has ``ṗ = Σ l_k e'(φ_k) φ̇_k`` and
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


def unit_prime(phi: np.ndarray) -> np.ndarray:
    """de/dφ = (cos φ, −sin φ), shape (..., 2)."""
    return np.stack((np.cos(phi), -np.sin(phi)), axis=-1)


def chain_point(origin, terms, phi, dphi, ddphi) -> PointKinematics:
    """The point ``origin + Σ l e(φ_body)`` for `terms` = [(body, l), ...]."""
    n = phi.shape[0]
    p = np.broadcast_to(np.asarray(origin, dtype=float), (n, 2)).copy()
    v = np.zeros((n, 2))
    a = np.zeros((n, 2))
    for body, length in terms:
        e, ep = unit(phi[:, body]), unit_prime(phi[:, body])
        w = dphi[:, body, None]
        p += length * e
        v += length * ep * w
        a += length * (ep * ddphi[:, body, None] - e * w**2)
    return PointKinematics(p, v, a)


def crank_pin(linkage: Linkage, side: str, phi, dphi, ddphi) -> PointKinematics:
    """The pedal spindle as a point of the crank: ±(L1/2) e(q1)."""
    half = CRANK_SIGN[side] * 0.5 * linkage.L[CRANK]
    return chain_point((0.0, 0.0), [(CRANK, half)], phi, dphi, ddphi)


def leg_points(linkage: Linkage, side: str, phi, dphi, ddphi) -> dict[str, PointKinematics]:
    """Hip, knee, ankle, spindle and the three centres of mass of one leg, down from the hip."""
    thigh, shank, foot = LEG_BODIES[side]
    L, d, hip = linkage.L, linkage.d, linkage.hip

    def at(*terms):
        return chain_point(hip, terms, phi, dphi, ddphi)

    return {
        "hip": at(),
        "knee": at((thigh, L[thigh])),
        "ankle": at((thigh, L[thigh]), (shank, L[shank])),
        "spindle": at((thigh, L[thigh]), (shank, L[shank]), (foot, L[foot])),
        "com_thigh": at((thigh, d[thigh])),
        "com_shank": at((thigh, L[thigh]), (shank, d[shank])),
        "com_foot": at((thigh, L[thigh]), (shank, L[shank]), (foot, d[foot])),
    }


def cross(r: np.ndarray, f: np.ndarray) -> np.ndarray:
    """z component of r × f for (N, 2) arrays."""
    return r[:, 0] * f[:, 1] - r[:, 1] * f[:, 0]
