"""The compiled loops of :mod:`.composite`: one block of samples at a time, the samples innermost.

The algorithm, per block of BLOCK samples (the sums of :mod:`.composite`'s docstring, in its symbols), in two
entry points, each compiled and cached on its own::

  mass_core (M alone needs no other)
    root row n: the root's pose (the placement, times the free-flyer's pose with a chart)     _root
    every joint i: cos x_i, sin x_i (revolute) or the slide x_i (prismatic), x = gain q + offset   _trig
    outward i:  R_i, p_i = pose_parent X_i Rot(x_i);  s_i;  Ic_i = I_i about the world origin   _body
    inward i:   Ic_parent += Ic_i                                                             subtree_sum
    every j:    F_j = Ic_j s_j;  M_ab = s_a . F_b over the supporting pairs a <= b             _mass_matrix
  energy_core (on the workspaces mass_core kept, block by block)
    [g]         Ga_j = Ic_j a0;  g_j = s_j . Ga_j;  V = a0 . h_root
    [dg]        U_j = a0 x s_j;  dg from P's sums with (U, Ga)                                  _pairs
    [qd]        outward i: V_i = V_parent + s_i qd_i;  T = sum_i 1/2 V_i . I_i V_i (+ armature)
    [R, P, Mdot] sdot_j = V_parent x s_j;  inward Hc_j = sum I_k V_k, Id_j = sum Idot_k;
                G_j = Id_j s_j + Ic_j sdot_j;  R_ab = s_a . G_b + sdot_a . F_b (Mdot: the time route's);
                P from (sdot, Hc)                                                               _pairs

Each loop runs over the samples b of a block for one body (or one supporting pair), so that the compiler
vectorises it; the block's quantities live in one flat workspace D (the layout :data:`.workspace.WORK`,
compile-time strides), read and written only by :mod:`.workspace`'s accessors (``get``, ``put``, ``get10``,
``apply``, ``stage``, ...) while the algebra works on values (6-tuples, angular part first,
:mod:`.spatial_tuples`). A loop that needs another body's row (the parent's) reads a copy (``stage``), so
that no loop touches two rows of D whose distance the compiler cannot see. The entry points take three named
records (:data:`CoreTables`, :data:`Batch`, :data:`Outputs`), not positional arrays: a swapped field is a name,
not a silently wrong number.

Two entry points, not one (issue 21): the compile is numba's typing and lowering of every function (about 60 %
of it, the rest LLVM's), so that a caller of M alone compiles mass_core only (8.4 s of CPU against 13.7 s for
the one core, ur5's first call, loaded), and where both are needed and a second processor is free, energy_core
compiles in a child process meanwhile (:func:`.jit_cache.fill_in_background`). Between them the workspaces of
a chunk of blocks are kept (:data:`.composite.WORK_BYTES`).

Only large value functions in loops over samples are always inlined (:data:`.spatial_tuples.INLINED`; LLVM inlines
the others at its own judgement, :data:`_JIT`); slot offsets are ``np.int64``: numba types a Python int constant
passed to a jitted function as a literal and compiles the function once per value (13 specialisations of
``put``, measured).
"""

from __future__ import annotations

from collections import namedtuple

import numba as nb
import numpy as np

from .sincos import cos_sin
from .spatial_tuples import (
    HELPER,
    INLINED,
    body_inertias,
    crf,
    crm,
    cross3,
    dot,
    inertia_rate,
    mul33,
    plus,
    plus3,
    rotate,
    scale,
)
from .tables import JOINT
from .workspace import BLOCK, WORK, apply, at, clear, get, get3, get9, put, put3, put9, put10, stage, subtree_sum

#: ``contract``: a * b + c may be one fused multiply-add (no reassociation); no ``cache``: :mod:`.composite` gives
#: the core its checked disk cache. On ur5's first call (2 shared cores, loaded) the core compiled in 58 s of CPU
#: with every helper IR-inlined, 33 s with none, 21 s with np.int64 slots too and four inlined (:data:`INLINED`);
#: 23.4 -> 19.6 s (side by side, loaded) with the helpers' wrappers dropped and the four LLVM-forceinlined
#: (:data:`.spatial_tuples.HELPER`); of what is left, LLVM's passes take about 60 % (the core's optimisation and
#: code generation of the inlined whole about 5 s: LLVM_PASS_TIMINGS), numba's typing and lowering the rest. No
#: C wrapper (a cfunc): only Python calls the entry points
_JIT = {"nogil": True, "error_model": "numpy", "fastmath": {"contract"}, "no_cfunc_wrapper": True}


_A, _B, _CC, _AXIS, _ORIGIN, _COM, _INERTIA, _MASS, _REV, _ARMATURE = (JOINT.offset(b[0]) for b in JOINT.blocks)
(_R, _P, _S, _CW, _IW, _IB, _IC, _F, _GA, _V, _HC, _ID, _SD, _SDT, _G, _GT, _Z, _U, _GJ, _TK) = (
    WORK.offset(b[0]) for b in WORK.blocks)
_ND, _POSE = np.int64(WORK.width), WORK.span("R", "p")
_SIX, _TEN = np.int64(6), np.int64(10)  # a twist's and a spatial inertia's slots
_W0 = np.int64(0)  # the scratch array W read as row 0, slot 0 of D (the same strides, W[e BLOCK + b]; stage)
_u = np.uint64  # array indices in the loops over samples: unsigned, so no negative-index wraparound
_AS_IS, _MIRRORED, _OFF_DIAGONAL = np.int64(0), np.int64(1), np.int64(2)  # _scatter's modes


#: the core's records: the model's tables (:class:`.composite.Tables`), a batch's inputs and flags, the outputs
CoreTables = namedtuple("CoreTables", "parent joint pair_a pair_b pair_chart chart column gain offset stores adds "
                                      "pair_weight pair_armature revolute")
Batch = namedtuple("Batch", "q qd placement a0 derivatives gravity_jacobian")
Outputs = namedtuple("Outputs", "M g V T R P Mdot dg")
# (an edit to sincos.py or spatial_tuples.py renews the core's cache key: jit_cache stamps the modules it imports)


# ----------------------------------------------------------------------------- joint functions and the root
@nb.njit(**HELPER)
def _trig(q, chart, revolute, column, gain, offset, b0, count, trig):
    """The block's joint functions into trig[(e n + i) BLOCK + b]: e = 0, 1, 2 are cos x, sin x, 0 for a revolute
    joint and 1, 0, x for a prismatic one, x = gain_i q_column_i + offset_i at sample b0 + b (a chart coordinate
    is 0 at every sample); returns the largest |x| of a revolute joint, beyond which (SINCOS_LIMIT) cos_sin is
    inexact: :mod:`.composite` then computes the batch with numpy (no libm branch here: 0.4 s less compile)."""
    n = revolute.shape[0]
    far = 0.0
    for i in range(n):
        ci, si, di = _u(i * BLOCK), _u((n + i) * BLOCK), _u((2 * n + i) * BLOCK)
        if i < chart:
            for b in range(count):
                trig[ci + _u(b)], trig[si + _u(b)], trig[di + _u(b)] = 1.0, 0.0, 0.0
            continue
        col, a, c0 = _u(column[i] + 1 if chart else column[i]), gain[i], offset[i]  # q: 7 columns for 6
        if not revolute[i]:
            for b in range(count):
                trig[ci + _u(b)], trig[si + _u(b)], trig[di + _u(b)] = 1.0, 0.0, a * q[_u(b0 + b), col] + c0
            continue
        for b in range(count):
            x = a * q[_u(b0 + b), col] + c0
            far = max(far, abs(x))
            c, s = cos_sin(x)
            trig[ci + _u(b)], trig[si + _u(b)], trig[di + _u(b)] = c, s, 0.0
    return far


@nb.njit(**HELPER)
def _root(D, n, q, chart, placement, b0, count):
    """The block's root row n: pose R (row-major) and origin p. Without a floating base, the root frame's
    placement (12,) (R then p) at every sample; with one, the placement times the free-flyer's pose: origin
    q[:, 0:3] and rotation ``(w^2 - |u|^2) 1 + 2 u u^T + 2 w [u]x`` of the unit quaternion q[:, 3:7] = (u, w)."""
    X = (placement[0], placement[1], placement[2], placement[3], placement[4], placement[5], placement[6],
         placement[7], placement[8])
    x0, x1, x2 = placement[9], placement[10], placement[11]
    if not chart:
        for e in range(_POSE):
            for b in range(count):
                D[at(n, _R + e, b)] = placement[e]
        return
    for b in range(count):
        r = _u(b0 + b)
        p0, p1, p2, u0, u1, u2, w = q[r, 0], q[r, 1], q[r, 2], q[r, 3], q[r, 4], q[r, 5], q[r, 6]
        d = w * w - (u0 * u0 + u1 * u1 + u2 * u2)
        Q = (d + 2.0 * u0 * u0, 2.0 * (u0 * u1 - w * u2), 2.0 * (u0 * u2 + w * u1),
             2.0 * (u1 * u0 + w * u2), d + 2.0 * u1 * u1, 2.0 * (u1 * u2 - w * u0),
             2.0 * (u2 * u0 - w * u1), 2.0 * (u2 * u1 + w * u0), d + 2.0 * u2 * u2)
        put9(D, n, _R, b, mul33(X, Q))
        put3(D, n, _P, b, plus3((x0, x1, x2), rotate(X, p0, p1, p2)))


# ----------------------------------------------------------------------------- the workspace's rows
@nb.njit(**HELPER)
def _nine(J, i, slot):
    """J[i, slot:slot + 9] as a tuple (constants held in registers across a loop over samples; element by element:
    unpacking a slice compiles an iterator)."""
    return (J[i, slot], J[i, slot + 1], J[i, slot + 2], J[i, slot + 3], J[i, slot + 4], J[i, slot + 5],
            J[i, slot + 6], J[i, slot + 7], J[i, slot + 8])


# ----------------------------------------------------------------------------- the core, one block at a time
@nb.njit(**HELPER)
def _body(D, W, i, k, J, trig, n, count, rates):
    """Body i's pose ``T_i = T_k X_i Rot(q_i)`` (k its parent's row), its joint twist s_i, its CoM and
    ``R I R^T`` in world axes, and its spatial inertia about the world origin, Ibar = R I R^T + m (|c|^2 1 - c c^T)
    (:func:`_inertias`): the spatial inertia into Ic's slot, where the composite starts, and with ``rates`` all
    of them into their own slots too."""
    m, r_ = J[i, _MASS], J[i, _REV]
    A, B, C = _nine(J, i, _A), _nine(J, i, _B), _nine(J, i, _CC)
    I = _nine(J, i, _INERTIA)
    a0, a1, a2 = J[i, _AXIS], J[i, _AXIS + 1], J[i, _AXIS + 2]
    o0, o1, o2 = J[i, _ORIGIN], J[i, _ORIGIN + 1], J[i, _ORIGIN + 2]
    k0, k1, k2 = J[i, _COM], J[i, _COM + 1], J[i, _COM + 2]
    stage(D, k, _R, _POSE, W, count)  # the parent's pose R_k, p_k
    for b in range(count):
        c, s, d = trig[_u(i * BLOCK + b)], trig[_u((n + i) * BLOCK + b)], trig[_u((2 * n + i) * BLOCK + b)]
        u = 1.0 - c
        L = (A[0] + s * B[0] + u * C[0], A[1] + s * B[1] + u * C[1], A[2] + s * B[2] + u * C[2],
             A[3] + s * B[3] + u * C[3], A[4] + s * B[4] + u * C[4], A[5] + s * B[5] + u * C[5],
             A[6] + s * B[6] + u * C[6], A[7] + s * B[7] + u * C[7], A[8] + s * B[8] + u * C[8])
        Rk, pk = get9(W, _W0, _W0, b), get3(W, _W0, _P - _R, b)
        put9(D, i, _R, b, mul33(Rk, L))  # R_i = R_k L
        z0, z1, z2 = rotate(Rk, a0, a1, a2)  # z = R_k (X_R a)
        o = rotate(Rk, o0, o1, o2)  # p_i = p_k + R_k X_p + z d
        p0, p1, p2 = pk[0] + o[0] + z0 * d, pk[1] + o[1] + z1 * d, pk[2] + o[2] + z2 * d
        put3(D, i, _P, b, (p0, p1, p2))
        pz = cross3(p0, p1, p2, z0, z1, z2)
        t_ = 1.0 - r_
        put(D, i, _S, b, (r_ * z0, r_ * z1, r_ * z2, r_ * pz[0] + t_ * z0, r_ * pz[1] + t_ * z1,
                           r_ * pz[2] + t_ * z2))
    if rates:  # body i's CoM and inertias, from its own pose only; the rates' route needs c, R I R^T and I too
        for b in range(count):
            c, Iw, Ib = _inertias(D, i, b, m, I, k0, k1, k2)
            put3(D, i, _CW, b, c)
            put(D, i, _IW, b, Iw)
            put10(D, i, _IB, b, Ib)
            put10(D, i, _IC, b, Ib)  # where the composite starts
    else:  # the configuration's terms: the spatial inertia alone, straight into the composite's slot
        for b in range(count):
            put10(D, i, _IC, b, _inertias(D, i, b, m, I, k0, k1, k2)[2])


@nb.njit(**INLINED)
def _inertias(D, i, b, m, I, k0, k1, k2):
    """Body i's CoM, R I R^T and spatial inertia at sample b (:func:`.spatial_tuples.body_inertias`)."""
    return body_inertias(get9(D, i, _R, b), get3(D, i, _P, b), m, I, (k0, k1, k2))


@nb.njit(**HELPER)
def _inertia_rate(D, i, J, count):
    """Idot_i = V_i x* I_i - I_i V_i x (:func:`.spatial_tuples.inertia_rate`) into D[i, _ID]."""
    m = J[i, _MASS]
    for b in range(count):
        put10(D, i, _ID, b, inertia_rate(get(D, i, _V, b), get3(D, i, _CW, b), get(D, i, _IW, b), m))


@nb.njit(**HELPER)
def _scatter(O, rows, cols, column, gain, b0, count, out, mode):
    """Add O[e, b] into out[b0 + b] at the independent coordinates of tree pair (rows[e], cols[e]): entry
    (column[r], column[c]) gets gain[r] gain[c] O (mimic joints, x = G q + b: G^T X G; identity without).
    ``mode`` _MIRRORED adds the transposed entry too (off the diagonal), _OFF_DIAGONAL skips the diagonal pairs."""
    for b in range(count):
        for e in range(rows.shape[0]):
            r, c = rows[e], cols[e]
            if mode == _OFF_DIAGONAL and r == c:
                continue
            x = O[e * BLOCK + b] * gain[r] * gain[c]
            out[b0 + b, column[r], column[c]] += x
            if mode == _MIRRORED and r != c:
                out[b0 + b, column[c], column[r]] += x


@nb.njit(**HELPER)
def _pairs(D, O, O2, pair_a, pair_b, pair_chart, column, gain, slot_u, slot_h, b0, count, out):
    """The contraction P of dM/dq with qd over the supporting pairs a <= b (module docstring), given
    U_j = sdot_j (D[:, slot_u]) and the subtree momenta H_j (D[:, slot_h]); or dg/dq, given U_j = a0 x s_j
    and H_j = Ic_j a0:

        out[b, a] = Ic_b s_b . U_a - E_ab,    out[a, b] = s_a . (s_b x* H_b + Ic_b U_b) - E_ab,

    with ``E_ab = 1/2 (s_a x s_b) . H_b`` between two chart coordinates, else 0."""
    for j in range(D.shape[0] // (_ND * BLOCK) - 1):
        for b in range(count):
            put(D, j, _Z, b, plus(crf(get(D, j, _S, b), get(D, j, slot_h, b)),
                                    apply(D, j, _IC, get(D, j, slot_u, b), b)))
    for e in range(pair_a.shape[0]):
        i, j = pair_a[e], pair_b[e]
        half = 0.5 * pair_chart[e]
        for b in range(count):
            Si = get(D, i, _S, b)
            E = half * dot(crm(Si, get(D, j, _S, b)), get(D, j, slot_h, b))
            O[e * BLOCK + b] = dot(get(D, j, _F, b), get(D, i, slot_u, b)) - E
            O2[e * BLOCK + b] = dot(Si, get(D, j, _Z, b)) - E
    _scatter(O, pair_b, pair_a, column, gain, b0, count, out, _AS_IS)
    _scatter(O2, pair_a, pair_b, column, gain, b0, count, out, _OFF_DIAGONAL)  # a == b: the same number again


@nb.njit(**HELPER)
def _mass_matrix(D, O, pair_a, pair_b, stores, adds, pair_weight, pair_armature, b0, count, M):
    """M_ab = s_a . F_b over the supporting pairs: the products for the whole block first, vectorised over the
    samples into O[e BLOCK + b], then written one sample at a time into that sample's matrix: ``stores`` (S, 2)
    (flat index, pair) each entry's first value, ``adds`` (A, 2) those added to it (mimic joints sharing an
    entry); weights and armature as :class:`.composite.Tables`. M (N, nv nv): each sample's matrix flat (a
    view of the (N, nv, nv) result)."""
    for e in range(pair_a.shape[0]):
        i, j = pair_a[e], pair_b[e]
        w, arm = pair_weight[e], pair_armature[e]
        for b in range(count):
            O[e * BLOCK + b] = dot(get(D, i, _S, b), get(D, j, _F, b)) * w + arm
    for b in range(count):
        row = _u(b0 + b)
        for k in range(stores.shape[0]):
            M[row, _u(stores[k, 0])] = O[_u(stores[k, 1] * BLOCK + b)]
        for k in range(adds.shape[0]):
            M[row, _u(adds[k, 0])] += O[_u(adds[k, 1] * BLOCK + b)]


@nb.njit(**_JIT)
def mass_core(tab, batch, out, work, first, last, keep):
    """The poses, composite inertias and M of samples first ... last - 1, block by block: M into the
    :data:`Outputs` ``out`` (out.M (N, nv nv), each sample's matrix flat; empty when not asked for; zeroed
    where no pair writes), from the :data:`CoreTables` ``tab`` and the :data:`Batch` ``batch``: the states q (N,
    nv), with a floating base (N, nv + 1) (the free-flyer's 7 columns, position and quaternion, for the chart's 6),
    qd (N, nv) (N, 0 without velocities), the root frame's placement (12,) (see :func:`_root`), a0 = (0, -g), each
    tree coordinate r being gain[r] times independent coordinate column[r] plus offset[r] (and counted there in
    the outputs). ``work`` (blocks, (n + 1) WORK.width BLOCK), zeroed, the blocks' workspaces D: with ``keep``
    (:func:`energy_core` follows) block k of the range in work[k] (blocks >= the range's), else all in work[0].
    Returns the largest |angle| of a revolute joint (:func:`_trig`: the results hold below SINCOS_LIMIT)."""
    parent, J, chart, revolute = tab.parent, tab.joint, tab.chart, tab.revolute
    q, placement, M = batch.q, batch.placement, out.M
    n = revolute.shape[0]
    velocities = batch.qd.shape[1] > 0
    O = np.empty(tab.pair_a.shape[0] * BLOCK)  # one value per pair and sample
    W = np.empty(_POSE * BLOCK)  # scratch: a parent's row (see stage)
    trig = np.empty(3 * n * BLOCK)  # the block's cos q, sin q, slide (see _trig)
    far = 0.0
    for b0 in range(first, last, BLOCK):
        count = BLOCK if last - b0 > BLOCK else last - b0
        D = work[(b0 - first) // BLOCK if keep else 0]
        _root(D, n, q, chart, placement, b0, count)
        far = max(far, _trig(q, chart, revolute, tab.column, tab.gain, tab.offset, b0, count, trig))
        for i in range(n):  # kinematics and body inertias, outward
            _body(D, W, i, parent[i], J, trig, n, count, velocities)
        # composite inertias Ic_j; F_j = Ic_j s_j; M_ij = s_i . F_j (i <= j)
        clear(D, n, _IC, _TEN)
        subtree_sum(D, parent, _IC, _TEN, count)
        for j in range(n):
            for b in range(count):
                put(D, j, _F, b, apply(D, j, _IC, get(D, j, _S, b), b))
        if M.shape[0] > 0:  # M asked for (the energies' terms alone do not need it)
            _mass_matrix(D, O, tab.pair_a, tab.pair_b, tab.stores, tab.adds, tab.pair_weight, tab.pair_armature, b0,
                         count, M)
    return far


@nb.njit(**_JIT)
def energy_core(tab, batch, out, work, first, last):
    """The energies' terms of samples first ... last - 1 from :func:`mass_core`'s workspaces ``work`` (run with
    ``keep``): g and V (when out.g is not empty), dg (with ``batch.gravity_jacobian``), T (with velocities), R, P
    and Mdot (with ``batch.derivatives``), into the :data:`Outputs` ``out`` (as :func:`mass_core`'s)."""
    parent, J, pair_a, pair_b, pair_chart, chart = tab.parent, tab.joint, tab.pair_a, tab.pair_b, tab.pair_chart, \
        tab.chart
    column, gain = tab.column, tab.gain
    qd, a0 = batch.qd, batch.a0
    g, Vpot, T, Rm, P, Mdot, dg = out.g, out.V, out.T, out.R, out.P, out.Mdot, out.dg
    n = tab.revolute.shape[0]
    gravity_terms, velocities = g.shape[0] > 0, qd.shape[1] > 0
    O, O2 = np.empty(pair_a.shape[0] * BLOCK), np.empty(pair_a.shape[0] * BLOCK)  # one value per pair and sample
    W = np.empty(_POSE * BLOCK)  # scratch: a parent's row (see stage)
    base = chart - 1
    gravity = (a0[0], a0[1], a0[2], a0[3], a0[4], a0[5])
    for b0 in range(first, last, BLOCK):
        count = BLOCK if last - b0 > BLOCK else last - b0
        D = work[(b0 - first) // BLOCK]
        if gravity_terms or batch.gravity_jacobian:  # Ga_j = Ic_j a0, g_j = s_j . Ga_j
            for j in range(n):
                for b in range(count):
                    put(D, j, _GA, b, apply(D, j, _IC, gravity, b))
        if gravity_terms:  # g and V asked for (M alone does not need them)
            for j in range(n):
                for b in range(count):
                    D[at(j, _GJ, b)] = dot(get(D, j, _S, b), get(D, j, _GA, b))
            for b in range(count):
                for j in range(n):
                    g[b0 + b, column[j]] += gain[j] * D[at(j, _GJ, b)]
            for b in range(count):  # V = -g . sum_k m_k c_k = a0 . h of the whole tree
                h = get3(D, n, _IC + 1, b)
                Vpot[_u(b0 + b)] = a0[3] * h[0] + a0[4] * h[1] + a0[5] * h[2]
        if batch.gravity_jacobian:  # dg/dq: P's sums with U_j = a0 x s_j and H_j = Ic_j a0
            for j in range(n):
                for b in range(count):
                    put(D, j, _U, b, crm(gravity, get(D, j, _S, b)))
            _pairs(D, O, O2, pair_a, pair_b, pair_chart, column, gain, _U, _GA, b0, count, dg)
        if not velocities:
            continue
        # twists V_i = V_parent + s_i qd_i (row n: the fixed root, zero), T = 1/2 sum_k V_k . I_k V_k
        for i in range(n):
            armature, a, col = J[i, _ARMATURE], gain[i], _u(column[i])
            stage(D, parent[i], _V, _SIX, W, count)
            for b in range(count):
                r = a * qd[_u(b0 + b), col]
                Vk, Si = get(W, _W0, _W0, b), get(D, i, _S, b)
                Vi = (Vk[0] + Si[0] * r, Vk[1] + Si[1] * r, Vk[2] + Si[2] * r, Vk[3] + Si[3] * r, Vk[4] + Si[4] * r,
                      Vk[5] + Si[5] * r)
                put(D, i, _V, b, Vi)
                D[at(i, _TK, b)] = 0.5 * (dot(Vi, apply(D, i, _IB, Vi, b)) + armature * r * r)
        for b in range(count):
            T[_u(b0 + b)] = 0.0
        for i in range(n):
            for b in range(count):
                T[_u(b0 + b)] += D[at(i, _TK, b)]
        if not batch.derivatives:
            continue
        # sdot_j = V_parent(j) x s_j, the time route's; the partial route's is h_j times it (h_j = 1/2 in a chart)
        for j in range(n):
            stage(D, base if j < chart else parent[j], _V, _SIX, W, count)
            h = 0.5 if j < chart else 1.0
            for b in range(count):
                x = crm(get(W, _W0, _W0, b), get(D, j, _S, b))
                put(D, j, _SD, b, scale(h, x))
                put(D, j, _SDT, b, x)
        # subtree momenta Hc_j = sum_k I_k V_k and inertia rates Id_j = sum_k Idot_k, inward
        for i in range(n):
            _inertia_rate(D, i, J, count)
            for b in range(count):
                put(D, i, _HC, b, apply(D, i, _IB, get(D, i, _V, b), b))
        clear(D, n, _HC, _SIX)
        clear(D, n, _ID, _TEN)
        subtree_sum(D, parent, _HC, _SIX, count)
        subtree_sum(D, parent, _ID, _TEN, count)
        # R_ij = s_i . G_j + sdot_i . F_j with G_j = Id_j s_j + Ic_j sdot_j; Mdot likewise with the time route's
        for j in range(n):
            h = 0.5 if j < chart else 1.0
            for b in range(count):
                x, y = apply(D, j, _ID, get(D, j, _S, b), b), apply(D, j, _IC, get(D, j, _SDT, b), b)
                put(D, j, _G, b, plus(x, scale(h, y)))
                put(D, j, _GT, b, plus(x, y))
        for e in range(pair_a.shape[0]):
            i, j = pair_a[e], pair_b[e]
            for b in range(count):
                Si, Fj = get(D, i, _S, b), get(D, j, _F, b)
                O[e * BLOCK + b] = dot(Si, get(D, j, _G, b)) + dot(get(D, i, _SD, b), Fj)
                O2[e * BLOCK + b] = dot(Si, get(D, j, _GT, b)) + dot(get(D, i, _SDT, b), Fj)
        _scatter(O, pair_a, pair_b, column, gain, b0, count, Rm, _MIRRORED)
        _scatter(O2, pair_a, pair_b, column, gain, b0, count, Mdot, _MIRRORED)
        _pairs(D, O, O2, pair_a, pair_b, pair_chart, column, gain, _SD, _HC, b0, count, P)
