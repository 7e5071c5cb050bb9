"""Inverse and forward dynamics from Lagrange's equation (step 4 of the lecture).

tau = M(q) qdd + Mdot qd - dT/dq + g(q) + B qd + K q   (lecture Eq 2.3 written out,
with damping B and springs K as their own terms; equal to M qdd + C qd + g + ...).
Forward dynamics solves M qdd = tau - h - B qd - K q by Cholesky (M symmetric
positive definite). The functions here are arithmetic on the terms, which come from the compiled
core (:mod:`.composite`: M, dM/dq contracted with qd, Mdot, g).
"""

from __future__ import annotations

import numpy as np

from ...errors import DynvalError


def bias_force(qd: np.ndarray, P: np.ndarray, Mdot: np.ndarray, g: np.ndarray) -> np.ndarray:
    """h, the velocity and gravity terms of Lagrange's equation (Eq 2.3), (N, n) in N m or N:
    d/dt dL/dqd - dL/dq = M qdd + Mdot qd - dT/dq + dV/dq, so

        h = Mdot qd - 1/2 [qd^T (dM/dq_j) qd]_j + g = Mdot qd - 1/2 P^T qd + g,

    with ``P_ij = sum_l dM_il/dq_j qd_l`` (N, n, n) and ``Mdot`` (N, n, n) from the time route, both
    from the compiled core (:mod:`.composite`); the Christoffel C (:mod:`.coriolis`) is not used here,
    so ``h = C qd + g`` is a check.
    """
    dT_dq = 0.5 * np.einsum("nij,ni->nj", P, qd)
    return np.einsum("nij,nj->ni", Mdot, qd) - dT_dq + g


def inverse_dynamics(M: np.ndarray, h: np.ndarray, qdd: np.ndarray, passive: np.ndarray) -> np.ndarray:
    """tau (N, n) = M qdd + h + passive, ``passive`` = B qd + K q (N, n), in N m or N."""
    return np.einsum("nij,nj->ni", M, qdd) + h + passive


def cholesky_solve(M: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve M x = b for SPD M (N, n, n), b (N, n): Cholesky's M = L L^T tells that M is positive definite (else a
    one-line DynvalError), then one batched LU solve (numpy has no batched triangular solve: two general solves
    with L and L^T cost twice as much; both are backward stable for an SPD M)."""
    try:
        np.linalg.cholesky(M)
    except np.linalg.LinAlgError:
        raise DynvalError("mass matrix is not positive definite (massless subtree?): "
                          "forward dynamics undefined") from None
    return np.linalg.solve(M, b[..., None])[..., 0]


def forward_dynamics(M: np.ndarray, h: np.ndarray, tau: np.ndarray, passive: np.ndarray) -> np.ndarray:
    """qdd (N, n) = M^{-1} (tau - h - passive), rad/s^2 or m/s^2."""
    return cholesky_solve(M, tau - h - passive)
