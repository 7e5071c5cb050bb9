"""Forward kinematics, CoM Jacobians and body velocities of a :class:`~dynval.model.Model`.

Batched over a leading axis N; a Python loop runs over joints only. Frames: body i's
frame is joint i's frame after its motion; all outputs are in the world (root) frame.
Source: Spong, Hutchinson & Vidyasagar, Robot Modeling and Control, sec. 4.6 and 7.2.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ...foundation import spatial
from ...model import Model


@dataclass(frozen=True)
class Kinematics:
    """World-frame kinematics of every body, batched.

    R (N, n, 3, 3) body rotations; p (N, n, 3) body (joint) origins in m;
    z (N, n, 3) unit joint axes; c (N, n, 3) CoM positions in m.
    """

    R: np.ndarray
    p: np.ndarray
    z: np.ndarray
    c: np.ndarray


def forward_kinematics(model: Model, q: np.ndarray, root: tuple | None = None,
                       rotations: dict | None = None) -> Kinematics:
    """Body poses for q (N, n): ``T_i = T_parent(i) X_i motion_i(q_i)``.

    ``motion_i`` is a rotation ``axis_angle(axis_i, q_i)`` (revolute, continuous) or a
    translation ``axis_i q_i`` (prismatic), in joint i's frame. ``root`` = (R (N, 3, 3),
    p (N, 3)) is the pose of the root frame in the world per sample (a floating base's
    pose, :mod:`.floating`); default the identity. ``rotations`` {joint i: (N, 3, 3)} turns
    joint i's frame by a rotation per sample, ``X_i R_i`` (a ball joint's, :mod:`.ball`).
    """
    N, n = q.shape
    R = np.empty((N, n, 3, 3))
    p = np.empty((N, n, 3))
    z = np.empty((N, n, 3))
    revolute = model.revolute
    R_root, p_root = (np.eye(3), np.zeros(3)) if root is None else root
    for i in range(n):
        X = model.placement[i]
        a = model.joints[i].axis
        k = model.parent[i]
        Rp = R_root if k < 0 else R[:, k]
        pp = p_root if k < 0 else p[:, k]
        R0 = Rp @ X[:3, :3]  # joint frame before the motion, (N, 3, 3) or (3, 3)
        if rotations is not None and i in rotations:
            R0 = R0 @ rotations[i]
        o = pp + Rp @ X[:3, 3]
        z[:, i] = R0 @ a
        if revolute[i]:
            R[:, i] = R0 @ spatial.axis_angle(a, q[:, i])
            p[:, i] = o
        else:
            R[:, i] = R0
            p[:, i] = o + z[:, i] * q[:, i, None]
    c = p + np.einsum("nkab,kb->nka", R, model.com)
    return Kinematics(R, p, z, c)


def com_jacobians(model: Model, kin: Kinematics) -> tuple[np.ndarray, np.ndarray]:
    """Linear and angular CoM Jacobians, each (N, n_bodies, n_joints, 3).

    ``Jv[k, j] = z_j x (c_k - p_j)`` (revolute) or ``z_j`` (prismatic) and
    ``Jw[k, j] = z_j`` (revolute) or 0, for joints j supporting body k, else 0.
    The last axis holds the x, y, z components: ``v_ck = sum_j Jv[k, j] qd_j``.
    """
    A = model.ancestors().T[None, :, :, None]  # [k, j]: joint j supports body k
    rev = model.revolute[None, None, :, None]
    lever = kin.c[:, :, None, :] - kin.p[:, None, :, :]
    zj = np.broadcast_to(kin.z[:, None, :, :], lever.shape)
    Jv = np.where(rev, spatial.cross(zj, lever), zj) * A
    Jw = np.where(rev, zj, 0.0) * A
    return Jv, Jw


@dataclass(frozen=True)
class Velocities:
    """World-frame velocities of every body, batched (N, n, 3): ``w`` angular (rad/s),
    ``v`` of the body origin and ``vc`` of the CoM (m/s)."""

    w: np.ndarray
    v: np.ndarray
    vc: np.ndarray


def body_velocities(model: Model, kin: Kinematics, qd: np.ndarray) -> Velocities:
    """Body velocities by the outward recursion ``w_i = w_p + z_i qd_i`` (revolute),
    ``v_i = v_p + w_p x (p_i - p_p) + z_i qd_i`` (prismatic term), ``v_ci = v_i + w_i x (c_i - p_i)``.

    This route does not use the Jacobians, so ``T = 1/2 qd^T M qd`` is a real check.
    """
    N, n = qd.shape
    w = np.zeros((N, n, 3))
    v = np.zeros((N, n, 3))
    for i in range(n):
        k = model.parent[i]
        wp = 0.0 if k < 0 else w[:, k]
        vp = 0.0 if k < 0 else v[:, k] + spatial.cross(w[:, k], kin.p[:, i] - kin.p[:, k])
        joint_rate = kin.z[:, i] * qd[:, i, None]
        if model.revolute[i]:
            w[:, i], v[:, i] = wp + joint_rate, vp
        else:
            w[:, i], v[:, i] = wp + np.zeros(3), vp + joint_rate
    return Velocities(w, v, v + spatial.cross(w, kin.c - kin.p))


def com_jacobian_rates(model: Model, kin: Kinematics, vel: Velocities, Jv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Time derivatives of the CoM Jacobians along the motion, each (N, n_bodies, n_joints, 3).

    Joint j's axis is fixed in its parent body, so ``zdot_j = w_parent(j) x z_j`` (a floating
    base's six axes and origin are fixed in the base body: its own w and v); then
    ``d/dt Jv[k, j] = zdot_j x (c_k - p_j) + z_j x (v_ck - v_j)`` (revolute) or ``zdot_j``
    (prismatic), and ``d/dt Jw[k, j] = zdot_j`` (revolute). Velocities come from
    :func:`body_velocities`, not from dM/dq, so ``Mdot`` built from these is a second
    route to the one through the Christoffel symbols.
    """
    N, n = kin.z.shape[:2]
    w_parent = np.zeros((N, n, 3))
    for j in range(n):
        if model.parent[j] >= 0:
            w_parent[:, j] = vel.w[:, model.parent[j]]
    v_origin = vel.v
    if model.charts:
        v_origin = vel.v.copy()
    for first, stop in model.charts:  # a chart's axes and origin are fixed in its last body (the base, the ball's)
        w_parent[:, first:stop] = vel.w[:, stop - 1, None]
        v_origin[:, first:stop] = vel.v[:, stop - 1, None]
    zdot = spatial.cross(w_parent, kin.z)  # (N, j, 3)
    A = model.ancestors().T[None, :, :, None]  # [k, j]
    rev = model.revolute[None, None, :, None]
    lever = kin.c[:, :, None, :] - kin.p[:, None, :, :]
    lever_rate = vel.vc[:, :, None, :] - v_origin[:, None, :, :]
    zd = np.broadcast_to(zdot[:, None, :, :], lever.shape)
    zj = np.broadcast_to(kin.z[:, None, :, :], lever.shape)
    Jv_rate = np.where(rev, spatial.cross(zd, lever) + spatial.cross(zj, lever_rate), zd) * A
    Jw_rate = np.where(rev, zd, 0.0) * A
    return Jv_rate, Jw_rate


def com_jacobian_partials(model: Model, kin: Kinematics, J: np.ndarray, linear: bool = True) -> np.ndarray:
    """Partial derivatives of a CoM Jacobian, ``dJ[:, k, j, l] = dJ[:, k, j] / dq_l``, (N, n, n, n, 3).

    For joint l supporting joint j (l <= j in the tree), moving q_l turns everything
    beyond it rigidly: ``dJ[k, j]/dq_l = z_l x J[k, j]`` (l revolute, else 0). For the
    linear Jacobian and l strictly beyond a revolute j only the CoM moves:
    ``dJv[k, j]/dq_l = z_j x Jv[k, l]``. ``J`` is Jv (``linear``) or Jw from :func:`com_jacobians`.
    Each rule is weighted by :func:`support_weights` (1 in a tree; 1/2 between two coordinates of
    a floating base's exponential chart).
    """
    anc = support_weights(model)  # [l, j]: l supports j
    rev = model.revolute
    rate_l = (anc * rev[:, None]).T[None, None, :, :, None]  # [j, l]: l <= j and l revolute
    dJ = rate_l * spatial.cross(kin.z[:, None, None, :, :], J[:, :, :, None, :])
    if linear:
        beyond = anc * ~np.eye(model.n, dtype=bool)  # [j, l]: j strictly supports l
        rate_j = (beyond * rev[:, None])[None, None, :, :, None]
        dJ = dJ + rate_j * spatial.cross(kin.z[:, None, :, None, :], J[:, :, None, :, :])
    return dJ


def support_weights(model: Model) -> np.ndarray:
    """(n, n) weights ``[l, j]`` of "coordinate l moves what coordinate j moves" in the partial derivatives.

    In a tree, 1 when joint l supports joint j (l == j included), else 0. Among the six
    coordinates of a floating base's exponential chart (``model.chart``; :mod:`.floating`), the
    second derivatives of ``pose0 exp(delta)`` at delta = 0 are the average of both orders,
    ``1/2 ([e_l] [e_j] + [e_j] [e_l])`` (the chart is symmetric, a serial chain is not): weight
    1/2 both ways, 1 on the diagonal; the base's coordinates support every joint (weight 1).
    """
    W = model.ancestors().astype(float)
    for first, stop in model.charts:
        W[first:stop, first:stop] = 0.5  # a ball joint's three rotations likewise (:mod:`.ball`)
        W[np.arange(first, stop), np.arange(first, stop)] = 1.0
    return W


def world_inertias(model: Model, kin: Kinematics) -> np.ndarray:
    """Body inertias about their CoMs in world axes, ``R_i I_i R_i^T``, (N, n, 3, 3)."""
    return kin.R @ model.inertia[None] @ np.swapaxes(kin.R, -1, -2)


class State:
    """What every quantity of one batch of states shares, each computed on first use.

    ``State(model, q, qd, root)`` holds q (N, n), qd (N, n) (or None), the root pose (see
    :func:`forward_kinematics`) and, lazily, ``kin``
    (:func:`forward_kinematics`), ``Jv``, ``Jw`` (:func:`com_jacobians`), ``Iw``
    (:func:`world_inertias`) and ``vel`` (:func:`body_velocities`, needs qd). The
    algorithm modules take it as ``state=`` so that M, dM/dq, Mdot, g, T and V of the
    same states share one forward-kinematics pass and one set of Jacobians.

    >>> import dynval
    >>> s = State(dynval.load("pendulum").model, np.zeros((1, 1)))
    >>> s.Jv.shape, s.kin is s.kin
    ((1, 1, 1, 3), True)
    """

    def __init__(self, model: Model, q: np.ndarray, qd: np.ndarray | None = None, root: tuple | None = None):
        self.model, self.q, self.qd, self.root = model, q, qd, root

    @cached_property
    def kin(self) -> Kinematics:
        return forward_kinematics(self.model, self.q, self.root)

    @cached_property
    def _jacobians(self) -> tuple[np.ndarray, np.ndarray]:
        return com_jacobians(self.model, self.kin)

    @property
    def Jv(self) -> np.ndarray:
        return self._jacobians[0]

    @property
    def Jw(self) -> np.ndarray:
        return self._jacobians[1]

    @cached_property
    def Iw(self) -> np.ndarray:
        return world_inertias(self.model, self.kin)

    @cached_property
    def vel(self) -> Velocities:
        if self.qd is None:
            raise ValueError("State without qd has no velocities")
        return body_velocities(self.model, self.kin, self.qd)


def state_of(model: Model, q: np.ndarray, qd: np.ndarray | None = None, state: State | None = None) -> State:
    """``state`` when given (shared with other quantities), else a new :class:`State` of (q, qd)."""
    return State(model, q, qd) if state is None else state


def link_poses(model: Model, kin: Kinematics, root: tuple | None = None, offset: int = 0) -> np.ndarray:
    """World pose of every link of ``model.frames`` (in its order), (N, L, 4, 4), from the bodies' kinematics.

    ``kin`` is the kinematics of the tree whose body ``offset + b`` is ``model``'s body b (a floating base's chart
    puts six bodies first, the last of them the root body); a link on the root body (index -1) is at ``root`` =
    (R (N, 3, 3), p (N, 3)), the world for a fixed base (None). ``T_link = T_body X_link``, ``X_link`` the link
    frame in its body's (``Model.frames``).
    """
    N = kin.p.shape[0]
    out = np.zeros((N, len(model.frames), 4, 4))
    out[..., 3, 3] = 1.0
    R_root, p_root = (np.broadcast_to(np.eye(3), (N, 3, 3)), np.zeros((N, 3))) if root is None else root
    for k, (b, X) in enumerate(model.frames.values()):
        R, p = (R_root, p_root) if b < 0 else (kin.R[:, offset + b], kin.p[:, offset + b])
        out[:, k, :3, :3] = R @ X[:3, :3]
        out[:, k, :3, 3] = p + R @ X[:3, 3]
    return out
