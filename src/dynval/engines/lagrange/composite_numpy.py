"""The core's sums in numpy, vectorised over the samples: every term of :mod:`.composite` with no compile.

The same algorithm as the compiled loops (:mod:`.composite_loops`; the equations are in :mod:`.composite`'s
docstring, in the same symbols), on the same :class:`~.tables.Tables`, written with numpy arrays whose
leading axis is the sample: a Python loop runs over the bodies outward (poses, twists) and inward (composite
sums), everything else is one array operation over all bodies or all supporting pairs at once. Spatial
inertias are 6x6 matrices about the world origin, angular part first,

    I_k = [[Ibar_k, [h_k]x], [[h_k]x^T, m_k 1]],     Ibar_k = R I R^T - m [c]x [c]x,   h_k = m_k c_k,

so that ``I_k (w, v) = (Ibar w + h x v, m v - h x w)`` as the core's ten numbers give it. Ball joints' charts
(:mod:`.ball`: each ball's rotation on its first joint, its three axes' rates) are read here only. g and V need only
the masses and CoMs: ``Ic_j a0 = sum_k (m_k c_k x a, m_k a)`` over the subtree, a0 = (0, a).

It costs no compile (numba is not imported): a few ms per call (numpy's per-operation overhead, per body)
and then 10-700 us per state for every term (pelican to talos, 2 cores of an AMD EPYC); the compiled core
costs a compile once per machine, then a few percent of that. The engine computes here unless the work a
command plans would pay for the compile (:mod:`.core_choice`). Both are dynval's own; the tests hold the
compiled one to the numpy reference modules (:mod:`.kinematics`, :mod:`.mass_matrix`, :mod:`.gravity`,
:mod:`.energy`, a different arrangement of the same sums), and this one to the compiled one.
"""

from __future__ import annotations

import numpy as np

from ...foundation.spatial import cross, skew
from .tables import JOINT, batch

#: samples per pass: a pass's (S, n, 6, 6) temporaries stay near 10 MB for a 38-body tree
SAMPLES_PER_PASS = 1024


def crm(x, y):
    """Motion cross product x x y of twists (..., 6) = (w, v): (wx x wy, wx x vy + vx x wy)."""
    w, v = x[..., :3], x[..., 3:]
    return np.concatenate([cross(w, y[..., :3]), cross(w, y[..., 3:]) + cross(v, y[..., :3])], axis=-1)


def crf(x, f):
    """Force cross product x x* f of twists x = (w, v) and wrenches f = (n, f) (..., 6): (w x n + v x f, w x f)."""
    w, v = x[..., :3], x[..., 3:]
    return np.concatenate([cross(w, f[..., :3]) + cross(v, f[..., 3:]), cross(w, f[..., 3:])], axis=-1)


def _motion_matrix(x):
    """crm(x) as a matrix (..., 6, 6): [[wx, 0], [vx, wx]], so that crm(x) y = x x y."""
    W, V = skew(x[..., :3]), skew(x[..., 3:])
    Z = np.zeros_like(W)
    return np.concatenate([np.concatenate([W, Z], axis=-1), np.concatenate([V, W], axis=-1)], axis=-2)


def _apply(I, x):
    """I x over the last axes: I (..., 6, 6), x (..., 6) (or (6,), one vector for all)."""
    return np.matmul(I, x[..., None])[..., 0]


def _dot(x, y):
    return np.einsum("...i,...i->...", x, y)


def _rotation(quat):
    """Rotations (S, 3, 3) of unit quaternions quat (S, 4) = (x, y, z, w): (w^2 - |u|^2) 1 + 2 u u^T + 2 w [u]x."""
    u, w = quat[:, :3], quat[:, 3]
    return ((w * w - _dot(u, u))[:, None, None] * np.eye(3) + 2.0 * u[:, :, None] * u[:, None, :]
            + 2.0 * w[:, None, None] * skew(u))


def _root(tab, q, placement):
    """Root poses (R (S, 3, 3), p (S, 3)): the placement, times the free-flyer's pose with a chart (position
    q[:, 0:3], unit quaternion q[:, 3:7] = (x, y, z, w), :func:`_rotation`)."""
    S = q.shape[0]
    X_R, X_p = placement[:3, :3], placement[:3, 3]
    if not tab.chart:
        return np.broadcast_to(X_R, (S, 3, 3)), np.broadcast_to(X_p, (S, 3))
    return X_R @ _rotation(q[:, 3:7]), X_p + q[:, :3] @ X_R.T


def _joint_functions(tab, q):
    """(cos x, sin x, slide) (S, n) each: x = gain q_column + offset; cos, sin of a revolute joint's x and 0,
    else 1, 0 and x (a prismatic joint; a chart coordinate, 0 at every sample)."""
    x = q[:, tab.q_column] * tab.gain + tab.offset
    x[:, :tab.chart] = 0.0
    for first, _ in tab.balls:  # a ball's chart coordinates, 0 at the sample (its rotation: _kinematics)
        x[:, first:first + 3] = 0.0
    rev = tab.revolute
    return np.where(rev, np.cos(x), 1.0), np.where(rev, np.sin(x), 0.0), np.where(rev, 0.0, x)


def _kinematics(tab, q, placement):
    """Body poses R (S, n + 1, 3, 3), origins p (S, n + 1, 3) (row n the root) and joint twists s (S, n, 6),
    outward: R_i = R_k X_R Rot(q_i), p_i = p_k + R_k X_p + z_i d_i, z_i = R_k X_R a_i,
    s_i = (z_i, p_i x z_i) (revolute) or (0, z_i) (prismatic). The outward loop holds the samples last,
    R (n + 1, 3, 3, S), so that each product is a few operations on contiguous rows of S numbers (numpy's
    stacked 3x3 matmul costs about 6 times more)."""
    S, n, J = q.shape[0], tab.revolute.shape[0], tab.joint
    c, s, d = _joint_functions(tab, q)
    # X_R Rot(a, q) = A + sin q B + (1 - cos q) C (Rodrigues), every joint at every sample at once: (n, 3, 3, S)
    L = (J[:, JOINT.slice("rotation"), None] + J[:, JOINT.slice("rotation_sin"), None] * s.T[:, None, :]
         + J[:, JOINT.slice("rotation_versin"), None] * (1.0 - c).T[:, None, :]).reshape(n, 3, 3, S)
    for first, c in tab.balls:  # a ball's first chart joint turns by the ball's rotation: X_R R0 (its chart at 0)
        L[first] = np.einsum("ab,sbc->acs", J[first, JOINT.slice("rotation")].reshape(3, 3), _rotation(q[:, c:c + 4]))
    R, p, z = np.empty((n + 1, 3, 3, S)), np.empty((n + 1, 3, S)), np.empty((n, 3, S))
    R_root, p_root = _root(tab, q, placement)
    R[n], p[n] = np.moveaxis(R_root, 0, -1), p_root.T
    axis, origin, slide = J[:, JOINT.slice("axis")], J[:, JOINT.slice("origin")], d.T
    for i in range(n):
        k = tab.parent[i]
        Rk, Li = R[k], L[i]
        R[i] = Rk[:, 0, None] * Li[0] + Rk[:, 1, None] * Li[1] + Rk[:, 2, None] * Li[2]
        z[i] = Rk[:, 0] * axis[i, 0] + Rk[:, 1] * axis[i, 1] + Rk[:, 2] * axis[i, 2]
        p[i] = p[k] + Rk[:, 0] * origin[i, 0] + Rk[:, 1] * origin[i, 1] + Rk[:, 2] * origin[i, 2] + z[i] * slide[i]
    for first, _ in tab.balls:  # the axis after the ball's rotation: the x axis of its first chart body
        z[first] = R[first][:, 0]
    # samples first, C-ordered (numpy's matmul takes another route, rounded otherwise, on strided views: a single
    # state's terms would differ in the last bit from its row in a batch)
    R, p, z = (np.ascontiguousarray(np.moveaxis(x, -1, 0)) for x in (R, p, z))
    r = J[:, JOINT.offset("revolute")][:, None]
    s_twist = np.concatenate([r * z, r * cross(p[:, :n], z) + (1.0 - r) * z], axis=-1)
    return R, p, s_twist


def _spatial_inertias(tab, R, c):
    """Spatial inertias about the world origin Ib (S, n, 6, 6), given the CoMs c (S, n, 3): the rotational
    inertia about the CoM in world axes R I R^T, then the parallel axis."""
    n, J = tab.revolute.shape[0], tab.joint
    m = J[:, JOINT.offset("mass")]
    Rb = R[:, :n]
    Iw = Rb @ J[:, JOINT.slice("inertia")].reshape(n, 3, 3) @ np.swapaxes(Rb, -1, -2)
    C = skew(c)
    mC = m[:, None, None] * C
    Ib = np.empty(c.shape[:2] + (6, 6))
    Ib[..., :3, :3] = Iw - mC @ C
    Ib[..., :3, 3:] = mC
    Ib[..., 3:, :3] = -mC
    Ib[..., 3:, 3:] = m[:, None, None] * np.eye(3)
    return Ib


def _composite(tab, X):
    """Subtree sums of X (S, n, ...) over each body's subtree, inward (a new array)."""
    X = X.copy()
    for i in range(tab.revolute.shape[0] - 1, -1, -1):
        k = tab.parent[i]
        if k < X.shape[1]:
            X[:, k] += X[:, i]
    return X


def _products(x, y, rows, cols):
    """x_r . y_c (S, pairs) for each pair (rows[e], cols[e]) of bodies: one batched matrix product x y^T
    (S, n, n) of all bodies' vectors, then the pairs' entries."""
    return np.matmul(x, np.swapaxes(y, -1, -2))[:, rows, cols]


def _scatter(tab, out, values, rows, cols, skip_diagonal=False, mirror=False):
    """Add per-pair values (S, pairs) into out (S, nv, nv) at the independent coordinates of (rows[e], cols[e]):
    entry (column[r], column[c]) gets gain[r] gain[c] times the value (mimic joints: G^T X G); ``mirror`` the
    transposed entry too off the diagonal, ``skip_diagonal`` no pair a == b."""
    keep = rows != cols if skip_diagonal else np.ones(rows.shape, dtype=bool)
    w = values[:, keep] * (tab.gain[rows] * tab.gain[cols])[keep]
    flat = out.reshape(out.shape[0], -1)
    _add(flat, (tab.column[rows] * tab.nv + tab.column[cols])[keep], w)
    if mirror:
        off = (rows != cols)[keep]
        _add(flat, (tab.column[cols] * tab.nv + tab.column[rows])[keep][off], w[:, off])


def _add(flat, index, values):
    """flat[:, index] += values, each repeated index counted (mimic joints share entries)."""
    if len(np.unique(index)) == len(index):
        flat[:, index] += values
    else:
        np.add.at(flat, (slice(None), index), values)


def _pairs(tab, s, F, Ic, U, H, out):
    """P (or dg/dq) over the supporting pairs a <= b, given U_j and H_j (:func:`.composite_loops._pairs`):
    out[b, a] += Ic_b s_b . U_a - E_ab,  out[a, b] += s_a . (s_b x* H_b + Ic_b U_b) - E_ab (a != b),
    E_ab = 1/2 (s_a x s_b) . H_b between two chart coordinates."""
    a, b = tab.pair_a, tab.pair_b
    Z = crf(s, H) + _apply(Ic, U)
    E = np.zeros((s.shape[0], len(a)))
    chart = np.flatnonzero(tab.pair_chart)
    if len(chart):
        ca, cb = a[chart], b[chart]
        E[:, chart] = 0.5 * tab.pair_chart[chart] * _dot(crm(s[:, ca], s[:, cb]), H[:, cb])
    _scatter(tab, out, _products(F, U, b, a) - E, b, a)
    _scatter(tab, out, _products(s, Z, a, b) - E, a, b, skip_diagonal=True)


def _mass_matrix(tab, s, F, M):
    """M_ab = s_a . F_b gain_a gain_b + armature over the supporting pairs, written as the core's stores and
    adds (:class:`.tables.Tables`)."""
    O = _products(s, F, tab.pair_a, tab.pair_b) * tab.pair_weight + tab.pair_armature
    flat = M.reshape(M.shape[0], -1)  # zeros where no pair writes
    flat[:, tab.stores[:, 0]] = O[:, tab.stores[:, 1]]
    if len(tab.adds):
        _add(flat, tab.adds[:, 0], O[:, tab.adds[:, 1]])


def _pass(tab, q, qd, a0, placement, derivatives, gravity_jacobian, out):
    """Every asked-for term of one pass of samples into the slices ``out`` (:func:`terms`' arrays)."""
    n, J = tab.revolute.shape[0], tab.joint
    m = J[:, JOINT.offset("mass")]
    R, p, s = _kinematics(tab, q, placement)
    c = p[:, :n] + np.einsum("snab,nb->sna", R[:, :n], J[:, JOINT.slice("com")])  # the CoMs
    mc, a = m[:, None] * c, a0[3:]
    if out["g"].shape[0] or gravity_jacobian:  # Ga_j = Ic_j a0 = sum_k I_k (0, a) = sum_k (m_k c_k x a, m_k a)
        Ga = _composite(tab, np.concatenate([cross(mc, a), np.broadcast_to(m[:, None] * a, mc.shape)], axis=-1))
    if out["g"].shape[0]:
        np.add.at(out["g"], (slice(None), tab.column), _dot(s, Ga) * tab.gain)
        out["V"][:] = mc.sum(axis=1) @ a  # V = -g . sum_k m_k c_k
    if not (out["M"].shape[0] or gravity_jacobian or qd is not None):
        return  # g and V need no rotational inertia
    Ib = _spatial_inertias(tab, R, c)
    Ic = _composite(tab, Ib)
    F = _apply(Ic, s)
    if out["M"].shape[0]:
        _mass_matrix(tab, s, F, out["M"])
    if gravity_jacobian:
        _pairs(tab, s, F, Ic, crm(a0, s), Ga, out["dg"])
    if qd is None:
        return
    r = qd[:, tab.column] * tab.gain  # the tree coordinates' rates
    V = np.zeros((q.shape[0], n + 1, 6))
    for i in range(n):
        V[:, i] = V[:, tab.parent[i]] + s[:, i] * r[:, i, None]
    V = V[:, :n]
    out["T"][:] = 0.5 * (_dot(V, _apply(Ib, V)) + r * r * J[:, JOINT.offset("armature")]).sum(axis=1)
    if not derivatives:
        return
    chart = tab.chart
    Vp = np.concatenate([V, np.zeros_like(V[:, :1])], axis=1)[:, tab.parent]  # the parent's twist
    sd = crm(Vp, s)
    sdt = sd.copy()
    if chart:  # among the chart's coordinates: the base body's twist, halved on the partial route
        sdt[:, :chart] = crm(V[:, chart - 1:chart], s[:, :chart])
        sd[:, :chart] = 0.5 * sdt[:, :chart]
    for first, _ in tab.balls:  # a ball's: its axes fixed in its last body; on the partial route the mean of
        last = slice(first + 2, first + 3)  # that body's twist and its parent's (:mod:`.ball`)
        sdt[:, first:first + 3] = crm(V[:, last], s[:, first:first + 3])
        sd[:, first:first + 3] = 0.5 * crm(V[:, last] + Vp[:, first:first + 1], s[:, first:first + 3])
    X = _motion_matrix(V)
    Idot = -np.swapaxes(X, -1, -2) @ Ib - Ib @ X  # V x* I - I V x
    Hc = _composite(tab, _apply(Ib, V))
    Id = _composite(tab, Idot)
    Ids = _apply(Id, s)
    G, Gt = Ids + _apply(Ic, sd), Ids + _apply(Ic, sdt)
    a, b = tab.pair_a, tab.pair_b
    _scatter(tab, out["R"], _products(s, G, a, b) + _products(sd, F, a, b), a, b, mirror=True)
    _scatter(tab, out["Mdot"], _products(s, Gt, a, b) + _products(sdt, F, a, b), a, b, mirror=True)
    _pairs(tab, s, F, Ic, sd, Hc, out["P"])


def terms(tab, q, qd, gravity, placement=None, derivatives: bool = False, gravity_jacobian: bool = False,
          mass_matrix: bool = True, gravity_terms: bool = True, out: np.ndarray | None = None) -> dict:
    """:func:`.composite.terms` (the same arguments and results, to rounding), computed with numpy."""
    q, qd, X, a0, out, wanted = batch(tab, q, qd, gravity, placement, derivatives=derivatives,
                                      gravity_jacobian=gravity_jacobian, mass_matrix=mass_matrix,
                                      gravity_terms=gravity_terms, out=out)
    N, velocities = q.shape[0], qd is not None
    for start in range(0, N, SAMPLES_PER_PASS):
        rows = slice(start, min(N, start + SAMPLES_PER_PASS))
        part = {k: v[rows] if v.shape[0] else v for k, v in out.items()}
        _pass(tab, q[rows], qd[rows] if velocities else None, a0, X, bool(derivatives), bool(gravity_jacobian),
              part)
    return {k: v for k, v in out.items() if wanted[k]}
