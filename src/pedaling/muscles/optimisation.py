"""Static optimisation as a batched box-constrained quadratic programme.

Per frame: minimise Σ_m a_m² + Σ_j (τ_j / τ_opt)² subject to A a + τ = b, 0 ≤ a ≤ 1, with A
(3, 9) the moment of each muscle at full activation about each joint and b the joint moments
less the passive muscle moments. Eliminating the reserves τ = b − A a leaves a box-constrained
least-squares problem in a alone, min ½ aᵀ H a + gᵀ a with H = I + AᵀA / τ_opt² (positive
definite) and g = −Aᵀ b / τ_opt².

It is solved for all frames at once by the primal-dual active-set method (Hintermüller, Ito
and Kunisch 2002, SIAM J. Optim. 13:865-888; Bergounioux, Ito and Kunisch 1999): from the
unconstrained answer, each sweep guesses each bound's activity from a − ∇f, solves the
remaining equality-constrained problem of every frame as one batched 9×9 linear solve, and
stops when no frame's guess changes; a frame is then exactly optimal (the KKT conditions
hold to rounding). Why this and not a general QP solver: nine variables and box bounds only,
at thousands of frames, is a batch of tiny dense systems that numpy solves in one call per
sweep (a few sweeps in practice), where OSQP or proxsuite would be called frame by frame. The
method can cycle in theory; a frame not settled after MAX_SWEEPS sweeps is solved exactly by
bounded-variable least squares (scipy's BVLS, Stark and Parker 1995), and counted.
tests/test_muscles.py checks every frame against OSQP.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import lsq_linear

MAX_SWEEPS = 30
TOLERANCE = 1e-12  # KKT residual, relative to 1 + |g|
ARMIJO = 1e-4
BOUND_SLACK = 1e-12  # an activation this close to a bound is on it


def box_qp(A: np.ndarray, b: np.ndarray, reserve_optimal: float, lower=0.0, upper=1.0):
    """(a (N, n), τ (N, k), sweeps, fallbacks) minimising Σ a² + Σ (τ/τ_opt)² with A a + τ = b
    and lower ≤ a ≤ upper, for A (N, k, n) [N·m per unit activation], b (N, k) [N·m]."""
    N, k, n = A.shape
    w2 = 1.0 / reserve_optimal**2
    H, g = objective_terms(A, b, reserve_optimal)
    lower = np.broadcast_to(np.asarray(lower, dtype=float), (N, n))
    upper = np.broadcast_to(np.asarray(upper, dtype=float), (N, n))
    f = lambda x: np.einsum("fi,fij,fj->f", x, H, x) / 2 + np.einsum("fi,fi->f", g, x)
    a = np.clip(np.linalg.solve(H, -g[..., None])[..., 0], lower, upper)
    identity = np.eye(n)[None]
    settled = np.zeros(N, dtype=bool)
    sweeps = 0
    for sweep in range(1, MAX_SWEEPS + 1):
        sweeps = sweep
        gradient = np.einsum("fij,fj->fi", H, a) + g
        settled = kkt_holds(H, g, a, lower, upper, TOLERANCE)
        if settled.all():
            break
        # the bounds that hold a: at a bound with the gradient pushing outwards (eq. 32 of Bertsekas 1982)
        held = ((a <= lower) & (gradient > 0)) | ((a >= upper) & (gradient < 0))
        M = np.where(held[:, :, None] | held[:, None, :], identity, H)
        direction = -np.linalg.solve(M, np.where(held, 0.0, gradient)[..., None])[..., 0]
        step, base, todo, new = np.ones(N), f(a), ~settled, a.copy()
        for _ in range(60):  # Armijo along the projection arc
            trial = np.clip(a + step[:, None] * direction, lower, upper)
            accepted = todo & (f(trial) <= base + ARMIJO * np.einsum("fi,fi->f", gradient, trial - a))
            new[accepted] = trial[accepted]
            todo &= ~accepted
            if not todo.any():
                break
            step = np.where(todo, step / 2, step)
        a = new
    unsettled = np.flatnonzero(~settled | ~kkt_holds(H, g, a, lower, upper))
    for f in unsettled:
        C = np.vstack([np.eye(n), np.sqrt(w2) * A[f]])
        d = np.concatenate([np.zeros(n), np.sqrt(w2) * b[f]])
        x = lsq_linear(C, d, bounds=(lower[f], upper[f]), method="bvls", tol=1e-14).x
        a[f] = np.where(x <= lower[f] + BOUND_SLACK, lower[f], np.where(x >= upper[f] - BOUND_SLACK, upper[f], x))
    tau = b - np.einsum("fki,fi->fk", A, a)
    return a, tau, sweeps, len(unsettled)


def kkt_residual(H, g, a, lower, upper) -> np.ndarray:
    """(N,) the largest violation of the KKT conditions of min ½aᵀHa + gᵀa on the box, per frame:
    the gradient where a is free, its wrong-signed part at a bound, and any bound crossed."""
    gradient = np.einsum("fij,fj->fi", H, a) + g
    scale = 1.0 + np.abs(g)
    on_lower, on_upper = a <= lower + BOUND_SLACK, a >= upper - BOUND_SLACK
    violation = np.where(~on_lower & ~on_upper, np.abs(gradient), 0.0)
    violation = np.maximum(violation, np.where(on_lower, np.maximum(-gradient, 0.0), 0.0))
    violation = np.maximum(violation, np.where(on_upper, np.maximum(gradient, 0.0), 0.0))
    return np.max(np.maximum(violation / scale, np.maximum(lower - a, a - upper).clip(0)), axis=1)


def kkt_holds(H, g, a, lower, upper, tolerance=1e-10) -> np.ndarray:
    return kkt_residual(H, g, a, lower, upper) <= tolerance


def objective_terms(A: np.ndarray, b: np.ndarray, reserve_optimal: float):
    """(H, g) of the eliminated problem (module doc), for checks."""
    w2 = 1.0 / reserve_optimal**2
    return np.eye(A.shape[2])[None] + w2 * np.einsum("fki,fkj->fij", A, A), -w2 * np.einsum("fki,fk->fi", A, b)
