"""The Coriolis matrix C(q, qd) from the Christoffel symbols of M.

c_ijl = 1/2 (dM_ij/dq_l + dM_il/dq_j - dM_jl/dq_i),  C_ij = sum_l c_ijl qd_l
(Spong et al. Eq 7.60; Kelly et al. ch. 3). This C satisfies Mdot = C + C^T, so
Mdot - 2C is skew-symmetric. Contracted with qd, the three terms are

    C = 1/2 (R + P - P^T),   R_ij = sum_l dM_ij/dq_l qd_l,   P_ij = sum_l dM_il/dq_j qd_l,

which the engine takes from its compiled core (:mod:`.composite`: analytic, O(n d) per state for tree
depth d; the numpy reference :func:`~dynval.engines.lagrange.mass_matrix.mass_matrix_partials_along` computes the
same); :func:`christoffel` of the whole tensor is the reference the tests compare them with. The skew
check uses Mdot from the time route (the axes' own rates).
"""

from __future__ import annotations

import numpy as np


def christoffel(dM: np.ndarray) -> np.ndarray:
    """Christoffel symbols of the first kind, ``c[:, i, j, l]``, (N, n, n, n), from dM (N, n, n, n)."""
    return 0.5 * (dM + np.swapaxes(dM, 2, 3) - np.transpose(dM, (0, 3, 1, 2)))


def coriolis_matrix(R: np.ndarray, P: np.ndarray) -> np.ndarray:
    """C(q, qd) = sum_l c_ijl qd_l = 1/2 (R + P - P^T), (N, n, n) in kg m^2/s, from the contractions
    R, P (N, n, n) of dM/dq with qd (see the module docstring); C qd is the Coriolis/centrifugal force."""
    return 0.5 * (R + P - np.swapaxes(P, 1, 2))
