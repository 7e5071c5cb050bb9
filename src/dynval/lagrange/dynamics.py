"""Inverse and forward dynamics from Lagrange's equation (step 4 of the lecture).

tau = M(q) qdd + Mdot qd - dT/dq + g(q) + B qd + K q   (lecture Eq 2.3 written out,
with damping B and springs K as their own terms; equal to M qdd + C qd + g + ...). Forward dynamics solves M qdd = tau - C qd - g - B qd - K q
by Cholesky (M symmetric positive definite).
"""

from __future__ import annotations

import numpy as np

from ..errors import DynvalError
from .gravity import gravity
from .mass_matrix import mass_matrix_partials, mass_matrix_rate


def bias_forces(model, q, qd, gravity_vector) -> tuple[np.ndarray, np.ndarray]:
    """(M, h) with h the velocity and gravity terms of Lagrange's equation (Eq 2.3):

    d/dt dL/dqd - dL/dq = M qdd + Mdot qd - dT/dq + dV/dq, so
    h = Mdot qd - 1/2 [qd^T (dM/dq_i) qd]_i + g.

    Mdot comes from the time route (:func:`mass_matrix_rate`), dT/dq from dM/dq; the
    Christoffel C (:mod:`.coriolis`) is not used here, so ``h = C qd + g`` is a check.
    """
    M, dM = mass_matrix_partials(model, q)
    Mdot = mass_matrix_rate(model, q, qd)
    dT_dq = 0.5 * np.einsum("ni,nijl,nj->nl", qd, dM, qd)
    return M, np.einsum("nij,nj->ni", Mdot, qd) - dT_dq + gravity(model, q, gravity_vector)


def inverse_dynamics(model, q, qd, qdd, gravity_vector, passive) -> np.ndarray:
    """tau (N, n) = M qdd + C qd + g + passive, ``passive`` = B qd + K q (N, n)."""
    M, h = bias_forces(model, q, qd, gravity_vector)
    return np.einsum("nij,nj->ni", M, qdd) + h + passive


def cholesky_solve(M: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve M x = b for SPD M (N, n, n), b (N, n) via M = L L^T."""
    try:
        L = np.linalg.cholesky(M)
    except np.linalg.LinAlgError:
        raise DynvalError("mass matrix is not positive definite (massless subtree?): forward dynamics undefined") from None
    y = np.linalg.solve(L, b[..., None])
    return np.linalg.solve(np.swapaxes(L, -1, -2), y)[..., 0]


def forward_dynamics(model, q, qd, tau, gravity_vector, passive) -> np.ndarray:
    """qdd (N, n) = M^{-1} (tau - C qd - g - passive)."""
    M, h = bias_forces(model, q, qd, gravity_vector)
    return cholesky_solve(M, tau - h - passive)
