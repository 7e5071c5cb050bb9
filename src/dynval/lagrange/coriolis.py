"""The Coriolis matrix C(q, qd) from the Christoffel symbols of M, and Mdot.

c_ijl = 1/2 (dM_ij/dq_l + dM_il/dq_j - dM_jl/dq_i),  C_ij = sum_l c_ijl qd_l
(Spong et al. Eq 7.60; Kelly et al. ch. 3). This C satisfies Mdot = C + C^T, so
Mdot - 2C is skew-symmetric. dM is analytic (:func:`mass_matrix_partials`); the skew
check uses Mdot from the other route, :func:`~dynval.lagrange.mass_matrix.mass_matrix_rate`.
"""

from __future__ import annotations

import numpy as np

from .mass_matrix import mass_matrix_partials


def christoffel(dM: np.ndarray) -> np.ndarray:
    """Christoffel symbols of the first kind, ``c[:, i, j, l]``, (N, n, n, n), from dM."""
    return 0.5 * (dM + np.swapaxes(dM, 2, 3) - np.transpose(dM, (0, 3, 1, 2)))


def coriolis_matrix(model, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """C(q, qd), q, qd (N, n) -> (N, n, n); C qd is the Coriolis/centrifugal force."""
    _, dM = mass_matrix_partials(model, q)
    return np.einsum("nijl,nl->nij", christoffel(dM), qd)


