"""The gravity vector g(q) = dV/dq, analytic.

V = -sum_k m_k g^T c_k, so ``g_j = -sum_k m_k g^T Jv[k, j]`` (Spong et al. Eq 7.56).
"""

from __future__ import annotations

import numpy as np

from ...model import Model
from .kinematics import State, com_jacobian_partials, state_of


def gravity(model: Model, q: np.ndarray, gravity_vector: np.ndarray, *, state: State | None = None) -> np.ndarray:
    """g(q), q (N, n) -> (N, n) in N m or N; ``gravity_vector`` (3,) in m/s^2."""
    s = state_of(model, q, state=state)
    return -np.einsum("k,a,nkja->nj", model.mass, gravity_vector, s.Jv)


def gravity_jacobian(model: Model, q: np.ndarray, gravity_vector: np.ndarray, *,
                     state: State | None = None) -> np.ndarray:
    """dg/dq (the Hessian of V), q (N, n) -> (N, n, n) with ``[:, j, l] = dg_j/dq_l``,
    in N m/rad or N/m: ``-sum_k m_k g^T dJv[k, j]/dq_l``, analytic, with the Jacobian-column
    rates of :func:`~dynval.engines.lagrange.kinematics.com_jacobian_partials` (the same as for dM/dq)."""
    s = state_of(model, q, state=state)
    dJv = com_jacobian_partials(model, s.kin, s.Jv, linear=True)
    return -np.einsum("k,a,nkjla->njl", model.mass, gravity_vector, dJv)
