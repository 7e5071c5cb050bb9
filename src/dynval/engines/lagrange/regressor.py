"""The joint-force regressor from the energies: tau_rigid = Y(q, qd, qdd) pi (Atkeson, An & Hollerbach 1986).

A body's kinetic and potential energy are linear in its ten inertial parameters pi_k
(:mod:`dynval.model.inertial`: m, h = m c, I_o about the body origin, body axes). With the body origin's
world velocity v and the body's angular velocity w (world axes), r = R h and I_w = R I_o R^T::

    T_k = 1/2 m |v|^2  +  v . (w x r)  +  1/2 w^T I_w w,          V_k = -g . (m p + r),

three shares: a point mass m at the origin, the cross term of the first moment, the rotation. Lagrange's
equation (lecture Eq 2.3) applied to each share, with v = J_o qd and w = J_w qd (the origin's and the
body's Jacobians, columns J_o,i = z_i x (p - p_i), J_w,i = z_i for a revolute joint i supporting the body,
J_o,i = z_i, J_w,i = 0 for a prismatic one), gives the share's joint force as the projection of one
wrench (f, n) about the body origin, tau_i = z_i . (n + (p - p_i) x f) (revolute) or z_i . f (prismatic):

    m:    f = a - g,                         n = 0                          (a point mass: J^T (a - g))
    h:    f = alpha x r + w x (w x r),       n = r x (a - g)                (per unit h along a body axis)
    I_o:  f = 0,                             n = I_w alpha + w x (I_w w)    (Euler's equation)

with a and alpha the origin's and the body's accelerations, from the kinematics below. Each column of
Y is one parameter's share (the wrench of a unit parameter). The tests compare Y with Pinocchio's
``computeJointTorqueRegressor`` (spatial algebra in body frames, Newton-Euler) and Y pi with this
package's tau from the compiled core (:mod:`.composite`).

Kinematics, outward over the joints (parents first): z_i = R_parent X_R,i a_i; a revolute joint turns
its body, w_i = w_parent + z_i qd_i, alpha_i = alpha_parent + z_i qdd_i + w_parent x z_i qd_i; the origin
moves with its parent, d = p_i - p_parent (d' = w_parent x d, + z_i qd_i prismatic),
a_i = a_parent + alpha_parent x d + w_parent x (w_parent x d) (+ z_i qdd_i + 2 w_parent x z_i qd_i,
prismatic). A floating base's body moves with the base twist (v_b, w_b) in its own frame: w = R w_b,
alpha = R wdot_b, v = R v_b, a = R (vdot_b + w_b x v_b); its six columns are the twist's (J_o = R e_j
for the linear ones; z = R e_j about the base origin for the angular ones), Pinocchio's free-flyer basis.

Columns: the bodies that move, in the order of :func:`bodies` (a floating base's root body first), ten
each in :data:`dynval.model.inertial.NAMES` order; rows: the engine's velocity coordinates (mimic joints
projected, G^T Y). Armature, damping and springs are not rigid-body parameters: Y pi is
tau - B qd - K q - armature qdd.
"""

from __future__ import annotations

import numpy as np

from ...foundation import spatial
from ...foundation.inputs import batch_state, unbatch
from ...model import Body, Model, inertial
from . import ball


def bodies(model: Model, floating: bool) -> tuple[Body, ...]:
    """The moving bodies of ``model``, one regressor block each: the root body first with a floating base,
    then one per joint (fixed links merged in, :class:`dynval.model.Body`) but the massless two inside a ball
    joint's chain (:attr:`dynval.model.Model.file_bodies`: the file's bodies, the other engines')."""
    return ((model.root_body,) if floating else ()) + tuple(model.bodies[i] for i in model.file_bodies)


def parameters(model: Model, floating: bool) -> np.ndarray:
    """pi (10 n_bodies,) of the URDF, in :func:`bodies` order (:func:`dynval.model.inertial.parameters`)."""
    return np.concatenate([inertial.parameters(b.mass, b.com, b.inertia) for b in bodies(model, floating)] or
                          [np.zeros(0)])


def _kinematics(model: Model, x, xd, xdd, base=None, rotations=None):
    """World-frame R (N, n, 3, 3), p, z, w, alpha, a (N, n, 3) of every joint's body (module docstring; the
    origins' velocities enter a only through w x d); ``base`` = (R, p, w, alpha, a) of the root body per
    sample (a floating base), else at rest at the origin; ``rotations`` {joint: (N, 3, 3)} each ball's R0 on its
    first joint (:func:`.ball.rotations`). Among a ball's three (its chart, :mod:`.ball`) the rate term of alpha
    is the ball parent's w x z_i qd_i: alpha_ball = alpha_parent + R wdot + w_parent x (R w), the exponential's
    (a chain of three would add the pairs' (z_i qd_i) x (z_j qd_j))."""
    N, n = x.shape
    R, p, z, w, al, acc = (np.zeros((N, n, 3, 3)),) + tuple(np.zeros((N, n, 3)) for _ in range(5))
    if base is None:
        root = (np.broadcast_to(np.eye(3), (N, 3, 3)),) + tuple(np.zeros((N, 3)) for _ in range(4))
    else:
        root = base
    group = {b + k: b for b in model.ball_groups for k in (1, 2)}  # a ball's 2nd and 3rd joints: its first
    for i, k in enumerate(model.parent):
        Rk, pk, wk, alk, ak = root if k < 0 else (R[:, k], p[:, k], w[:, k], al[:, k], acc[:, k])
        X = model.placement[i]
        axis = model.joints[i].axis
        XR = X[:3, :3] if rotations is None or i not in rotations else X[:3, :3] @ rotations[i]
        z[:, i] = Rk @ (XR @ axis) if XR.ndim == 2 else Rk @ XR @ axis
        o = pk + Rk @ X[:3, 3]
        if model.revolute[i]:
            R[:, i] = Rk @ XR @ spatial.axis_angle(axis, x[:, i])
            p[:, i] = o
            w[:, i] = wk + z[:, i] * xd[:, i, None]
            wr = wk if i not in group else (root[2] if model.parent[group[i]] < 0 else w[:, model.parent[group[i]]])
            al[:, i] = alk + z[:, i] * xdd[:, i, None] + spatial.cross(wr, z[:, i]) * xd[:, i, None]
        else:
            R[:, i] = Rk @ X[:3, :3]
            p[:, i] = o + z[:, i] * x[:, i, None]
            w[:, i], al[:, i] = wk, alk
        d = p[:, i] - pk
        acc[:, i] = ak + spatial.cross(alk, d) + spatial.cross(wk, spatial.cross(wk, d))
        if not model.revolute[i]:
            acc[:, i] += z[:, i] * xdd[:, i, None] + 2.0 * spatial.cross(wk, z[:, i] * xd[:, i, None])
    return R, p, z, w, al, acc


def _wrenches(R, w, al, a, g) -> np.ndarray:
    """(N, 10, 6): the wrench (n, f) about the body origin of each unit parameter (module docstring)."""
    N = R.shape[0]
    out = np.zeros((N, 10, 6))
    out[:, 0, 3:] = a - g
    for k in range(3):
        r = R[..., :, k]
        out[:, 1 + k, 3:] = spatial.cross(al, r) + spatial.cross(w, spatial.cross(w, r))
        out[:, 1 + k, :3] = spatial.cross(r, a - g)
    for k, E in enumerate(_UNIT_INERTIAS):
        Iw = R @ E @ np.swapaxes(R, -1, -2)
        out[:, 4 + k, :3] = np.einsum("nab,nb->na", Iw, al) + spatial.cross(w, np.einsum("nab,nb->na", Iw, w))
    return out


#: I_o of a unit Ixx, Ixy, Iyy, Ixz, Iyz, Izz (dynval.model.inertial's order)
_UNIT_INERTIAS = tuple(inertial.rotational_inertia(np.eye(10)[4 + k]) for k in range(6))


def regressor(engine, q, qd, qdd) -> np.ndarray:
    """Y (N, nv, 10 n_bodies) of a :class:`~dynval.engines.lagrange.LagrangianDynamics` on states (N, nq), (N, nv),
    (N, nv): tau - B qd - K q - armature qdd = Y pi, pi as :func:`parameters`.

    >>> import dynval
    >>> robot = dynval.load("pendulum")            # a point mass of 1 kg at 1 m below the joint
    >>> Y = robot.lagrangian.regressor([0.5], [0.0], [0.0])
    >>> Y.shape, round(float((Y @ robot.lagrangian.inertial_parameters())[0]), 6)
    ((1, 10), 4.703165)
    """
    (q, qd, qdd), single = batch_state(engine.nq, engine.nv, q=q, qd=qd, qdd=qdd)
    model, floating = engine.model, engine.floating
    x, xd, root = engine.tree_state(q, qd)
    xdd = engine.tree_state(q, qdd)[1]
    nb = 6 if floating else 0
    base = None
    if floating:
        Rb, pb = root
        wb, wdb = (np.einsum("nab,nb->na", Rb, u) for u in (xd[:, 3:6], xdd[:, 3:6]))
        ab = np.einsum("nab,nb->na", Rb, xdd[:, :3] + spatial.cross(xd[:, 3:6], xd[:, :3]))  # R (vdot_b + w_b x v_b)
        base = (Rb, pb, wb, wdb, ab)
    R, p, z, w, al, a = _kinematics(model, x[:, nb:], xd[:, nb:], xdd[:, nb:], base,
                                    ball.rotations(model, engine.layout, q))
    N, n = x.shape[0], model.n
    g = engine.gravity_vector
    # joint twists about the world origin (angular, linear), the base's six first
    S = np.zeros((N, nb + n, 6))
    if floating:
        for j in range(3):
            S[:, j, 3:] = Rb[..., :, j]
            S[:, 3 + j, :3] = Rb[..., :, j]
            S[:, 3 + j, 3:] = spatial.cross(pb, Rb[..., :, j])
    rev = model.revolute
    S[:, nb:][:, rev, :3] = z[:, rev]
    S[:, nb:][:, rev, 3:] = spatial.cross(p[:, rev], z[:, rev])
    S[:, nb:][:, ~rev, 3:] = z[:, ~rev]
    # each body's ten wrenches about the world origin: n_O = n + p x f
    poses = [base] if floating else []
    poses += [(R[:, k], p[:, k], w[:, k], al[:, k], a[:, k]) for k in model.file_bodies]
    support = _support(model, floating)[:, list(range(1 if floating else 0)) + [k + (1 if floating else 0)
                                                                                for k in model.file_bodies]]
    Y = np.zeros((N, nb + n, 10 * len(poses)))
    for k, (Rk, pk, wk, alk, ak) in enumerate(poses):
        W = _wrenches(Rk, wk, alk, ak, g)
        W[..., :3] += spatial.cross(pk[:, None, :], W[..., 3:])
        rows = support[:, k]
        Y[:, rows, 10 * k:10 * k + 10] = np.einsum("nid,npd->nip", S[:, rows], W)
    if engine.G is not None:
        Y = np.einsum("ia,nip->nap", engine.G, Y)
    return unbatch(Y, single)


def _support(model: Model, floating: bool) -> np.ndarray:
    """(coordinates, bodies) bool: coordinate i moves body k (its joint or an ancestor's; a base's six move
    every body)."""
    nb = 6 if floating else 0
    bodies_ = (1 if floating else 0) + model.n
    out = np.zeros((nb + model.n, bodies_), dtype=bool)
    out[:nb, :] = True
    first = 1 if floating else 0
    for k in range(model.n):
        j = k
        while j >= 0:
            out[nb + j, first + k] = True
            j = model.parent[j]
    return out
