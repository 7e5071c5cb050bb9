"""The joint-space inertia matrix M(q) and its analytic partial derivatives dM/dq.

M = sum_k (m_k Jv_k^T Jv_k + Jw_k^T R_k I_k R_k^T Jw_k) + diag(armature)
(Spong et al. Eq 7.50). The partials come from differentiating the Jacobian columns:
for joint l supporting joint j (l <= j in the tree), moving q_l turns everything
beyond it rigidly, so ``dJ[k, j]/dq_l = z_l x J[k, j]`` (l revolute); for l strictly
beyond a revolute j, only the CoM moves: ``dJv[k, j]/dq_l = z_j x Jv[k, l]``. The
world inertia changes as ``d(R I R^T)/dq_l = [w_l]x Iw - Iw [w_l]x`` with ``w_l = Jw[k, l]``.
No finite differences anywhere.

The engine never forms the (N, n, n, n) tensor dM/dq: Lagrange's equation and the Christoffel
symbols only need it contracted with qd once, ``R_ij = sum_l dM_ij/dq_l qd_l`` and
``P_ij = sum_l dM_il/dq_j qd_l`` (:func:`mass_matrix_partials_along`), which the Jacobian-column
partials give in O(n^3) per state instead of O(n^4), by contracting with qd before summing over the
bodies. :func:`mass_matrix_partials` (the whole tensor) is kept only as the reference the tests
compare the contracted route against.
"""

from __future__ import annotations

import numpy as np

from ...foundation import spatial
from ...model import Model
from .kinematics import State, com_jacobian_partials, com_jacobian_rates, state_of


def mass_matrix(model: Model, q: np.ndarray, *, state: State | None = None) -> np.ndarray:
    """M(q), q (N, n) -> (N, n, n) in kg m^2 / kg (armature on the diagonal)."""
    s = state_of(model, q, state=state)
    return _assemble(model, s.Jv, s.Jw, s.Iw)


def _assemble(model: Model, Jv, Jw, Iw) -> np.ndarray:
    M = np.einsum("k,nkia,nkja->nij", model.mass, Jv, Jv)
    M += np.einsum("nkia,nkab,nkjb->nij", Jw, Iw, Jw, optimize=True)
    M += np.diag(model.armature)
    return M


def mass_matrix_partials(model: Model, q: np.ndarray, *, state: State | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(M, dM): M (N, n, n) and ``dM[:, i, j, l] = dM_ij / dq_l``, (N, n, n, n)."""
    s = state_of(model, q, state=state)
    kin, Jv, Jw, Iw = s.kin, s.Jv, s.Jw, s.Iw
    M = _assemble(model, Jv, Jw, Iw)

    dJv = com_jacobian_partials(model, kin, Jv, linear=True)  # [n, k, j, l, :] = dJv[k, j]/dq_l
    dJw = com_jacobian_partials(model, kin, Jw, linear=False)

    A = np.einsum("k,nkila,nkja->nijl", model.mass, dJv, Jv, optimize=True)
    B = np.einsum("nkila,nkab,nkjb->nijl", dJw, Iw, Jw, optimize=True)
    D = np.einsum("nkia,nklab,nkbc,nkjc->nijl", Jw, spatial.skew(Jw), Iw, Jw, optimize=True)
    # dM_ij/dq_l = A_ijl + A_jil + B_ijl + B_jil + Jw_i^T ([w_l]x Iw - Iw [w_l]x) Jw_j,
    # and the last term equals D_ijl + D_jil, D_ijl = Jw_i^T [w_l]x Iw Jw_j
    dM = A + B + D
    return M, dM + np.swapaxes(dM, 1, 2)


def mass_matrix_rate(model: Model, q: np.ndarray, qd: np.ndarray, *, state: State | None = None) -> np.ndarray:
    """Mdot(q, qd) = dM/dt along the motion, (N, n, n), by differentiating M in time:

    Mdot = sum_k m_k (Jvdot^T Jv + Jv^T Jvdot) + Jwdot^T Iw Jw + Jw^T Iw Jwdot
           + Jw^T ([w_k]x Iw - Iw [w_k]x) Jw,

    with the Jacobian rates of :func:`~dynval.engines.lagrange.kinematics.com_jacobian_rates`.
    A route independent of :func:`mass_matrix_partials` (no dM/dq).
    """
    s = state_of(model, q, qd, state=state)
    kin, vel, Jv, Jw, Iw = s.kin, s.vel, s.Jv, s.Jw, s.Iw
    Jv_rate, Jw_rate = com_jacobian_rates(model, kin, vel, Jv)
    A = np.einsum("k,nkia,nkja->nij", model.mass, Jv_rate, Jv)
    A += np.einsum("nkia,nkab,nkjb->nij", Jw_rate, Iw, Jw, optimize=True)
    S = spatial.skew(vel.w)
    Iw_rate = S @ Iw - Iw @ S
    return A + np.swapaxes(A, 1, 2) + np.einsum("nkia,nkab,nkjb->nij", Jw, Iw_rate, Jw, optimize=True)


def mass_matrix_partials_along(model: Model, q: np.ndarray, qd: np.ndarray, *,
                               state: State | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(M, R, P), each (N, n, n): M, and dM/dq contracted with qd on its derivative index and on one of its
    matrix indices,

        R_ij = sum_l dM_ij/dq_l qd_l,        P_ij = sum_l dM_il/dq_j qd_l,

    the two contractions the Christoffel symbols and dT/dq need (:mod:`.coriolis`, :mod:`.dynamics`).
    With dM_ijl = A_ijl + A_jil + B_ijl + B_jil + D_ijl + D_jil as in :func:`mass_matrix_partials`
    (A from the linear Jacobian partials, B from the angular ones, D from the rotating world inertia),
    each term is contracted with qd before the sum over bodies k, using v_ck = Jv[k] qd and w_k = Jw[k] qd:
    O(n_bodies n^2) after the (N, n_bodies, n, n, 3) Jacobian partials, which cost O(n^3).
    """
    s = state_of(model, q, qd, state=state)
    kin, Jv, Jw, Iw = s.kin, s.Jv, s.Jw, s.Iw
    m = model.mass
    M = _assemble(model, Jv, Jw, Iw)
    dJv = com_jacobian_partials(model, kin, Jv, linear=True)  # [n, k, j, l, :] = dJv[k, j]/dq_l
    dJw = com_jacobian_partials(model, kin, Jw, linear=False)
    vc = np.einsum("nkja,nj->nka", Jv, qd)  # CoM velocities
    w = np.einsum("nkja,nj->nka", Jw, qd)  # angular velocities
    Iw_w = np.einsum("nkab,nkb->nka", Iw, w)
    dJv_l = np.einsum("nkjla,nl->nkja", dJv, qd)  # sum_l dJv[k, j]/dq_l qd_l
    dJw_l = np.einsum("nkjla,nl->nkja", dJw, qd)
    dJv_j = np.einsum("nkjla,nj->nkla", dJv, qd)  # sum_j qd_j dJv[k, j]/dq_l
    dJw_j = np.einsum("nkjla,nj->nkla", dJw, qd)
    IwJw = np.einsum("nkab,nkjb->nkja", Iw, Jw)
    Wx = spatial.skew(w)
    # R = X + X^T, X_ij = sum_l (A + B + D)_ijl qd_l (the transposed terms only swap i and j)
    X = np.einsum("k,nkia,nkja->nij", m, dJv_l, Jv) + np.einsum("nkia,nkja->nij", dJw_l, IwJw)
    X += np.einsum("nkia,nkab,nkjb->nij", Jw, Wx, IwJw, optimize=True)
    R = X + np.swapaxes(X, 1, 2)
    # P_ij = sum_l (A_ilj + A_lij + B_ilj + B_lij + D_ilj + D_lij) qd_l
    P = np.einsum("k,nkija,nka->nij", m, dJv, vc) + np.einsum("k,nkja,nkia->nij", m, dJv_j, Jv)
    P += np.einsum("nkija,nka->nij", dJw, Iw_w) + np.einsum("nkja,nkia->nij", dJw_j, IwJw)
    P += np.einsum("nkia,nkjab,nkb->nij", Jw, spatial.skew(Jw), Iw_w, optimize=True)
    P += np.einsum("nka,nkjab,nkib->nij", w, spatial.skew(Jw), IwJw, optimize=True)
    return M, R, P
