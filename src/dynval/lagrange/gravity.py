"""The gravity vector g(q) = dV/dq, analytic.

V = -sum_k m_k g^T c_k, so ``g_j = -sum_k m_k g^T Jv[k, j]`` (Spong et al. Eq 7.56).
"""

from __future__ import annotations

import numpy as np

from .kinematics import com_jacobian_partials, com_jacobians, forward_kinematics


def gravity(model, q: np.ndarray, gravity_vector: np.ndarray) -> np.ndarray:
    """g(q), q (N, n) -> (N, n) in N m or N; ``gravity_vector`` (3,) in m/s^2."""
    kin = forward_kinematics(model, q)
    Jv, _ = com_jacobians(model, kin)
    return -np.einsum("k,a,nkja->nj", model.mass, gravity_vector, Jv)


def gravity_jacobian(model, q: np.ndarray, gravity_vector: np.ndarray) -> np.ndarray:
    """dg/dq (the Hessian of V), q (N, n) -> (N, n, n) with ``[:, j, l] = dg_j/dq_l``,
    in N m/rad or N/m: ``-sum_k m_k g^T dJv[k, j]/dq_l``, analytic."""
    kin = forward_kinematics(model, q)
    Jv, _ = com_jacobians(model, kin)
    dJv = com_jacobian_partials(model, kin, Jv, linear=True)
    return -np.einsum("k,a,nkjla->njl", model.mass, gravity_vector, dJv)
