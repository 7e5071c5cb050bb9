"""Mimic joints: Lagrange's equations in the independent coordinates.

A mimic joint follows its source, ``q_mimic = multiplier q_source + offset`` (URDF ``<mimic>``), so
every tree coordinate is an affine function of the independent ones, ``x = G q + b`` and
``xd = G qd``, ``xdd = G qdd`` with G constant (:meth:`dynval.model.Model.mimic_map`). Putting that
into the energies, ``T = 1/2 qd^T (G^T M_x G) qd`` and ``V(G q + b)``, Lagrange's equation in q is
the tree's projected by G^T (virtual work; Murray, Li & Sastry 1994, sec. 6.1, constrained
coordinates):

    M = G^T M_x G,   C = G^T C_x(x, G qd) G,   g = G^T g_x,   h = G^T h_x,   tau = G^T tau_x,

and Mdot = G^T Mdot_x G. The Christoffel symbols project the same way (each is linear in dM/dx and
d/dq_l = sum_k G_kl d/dx_k), so the reduced C is the Christoffel C of the reduced M, and
Mdot = C + C^T still holds. Forward dynamics solves the reduced system, not the tree's.
"""

from __future__ import annotations

import numpy as np


def project_matrix(G: np.ndarray, X: np.ndarray) -> np.ndarray:
    """G^T X G for X (N, nx, nx) and G (nx, nq): a matrix of the tree in the independent coordinates
    (as two matrix products over the whole batch, (X G) then G^T (X G) = ((X G)^T G)^T)."""
    N, nx, nq = len(X), G.shape[0], G.shape[1]
    XG = (X.reshape(N * nx, nx) @ G).reshape(N, nx, nq)
    return np.ascontiguousarray((XG.transpose(0, 2, 1).reshape(N * nq, nx) @ G).reshape(N, nq, nq).transpose(0, 2, 1))


def project_vector(G: np.ndarray, x: np.ndarray) -> np.ndarray:
    """G^T x for x (N, nx): a generalised force of the tree in the independent coordinates."""
    return x @ G


def gather_map(G: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """G (nx, nq) as a gather: tree coordinate r is ``gain[r]`` times independent coordinate ``column[r]``
    (each row of G has one nonzero, a mimic joint's multiplier or 1), so x = G q is ``q[:, column] * gain``.

    >>> column, gain = gather_map(np.array([[1.0, 0.0], [0.0, 1.0], [0.0, -2.0]]))
    >>> column.tolist(), gain.tolist()
    ([0, 1, 1], [1.0, 1.0, -2.0])
    """
    column = np.argmax(np.abs(G), axis=1).astype(np.int64)
    return column, G[np.arange(G.shape[0]), column].astype(float)
