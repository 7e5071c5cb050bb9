"""The compiled core's workspace D: the layout of a block's rows, and the few helpers that read and write it.

D is one flat float64 array per block of BLOCK samples, (n + 1) rows (one per body; row n the fixed root) of
:data:`WORK`'s slots, each slot BLOCK samples long: D[at(k, slot, b)]. The loops of :mod:`.composite_loops` touch
it only through these helpers, which give and take values (tuples of floats, :mod:`.spatial_tuples`), so that the
algebra there works on values and every index is computed here, with compile-time strides.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .spatial_tuples import HELPER, INLINED, cross3
from .tables import Layout

#: samples per block: the block's body terms stay in the core's caches, its inner loops vectorise
BLOCK = 32
#: the block's workspace D (n + 1, WORK.width, BLOCK) flat, one row per body (row n: the fixed root), all in
#: world axes; spatial inertias as ten numbers (m, h = m c, Ibar xx yy zz xy xz yz). One array for all of them
#: keeps the compiler's aliasing checks few, so that the loops over b vectorise
WORK = Layout(
    ("R", 9, "the body's rotation, row-major"), ("p", 3, "its origin (R then p: the pose)"),
    ("s", 6, "the joint twist"), ("c", 3, "the CoM"), ("Iw", 6, "rotational inertia about the CoM, xx yy zz xy xz yz"),
    ("Ib", 10, "the body's spatial inertia about the world origin"), ("Ic", 10, "the composite inertia"),
    ("F", 6, "Ic s"), ("Ga", 6, "Ic a0"), ("V", 6, "the body's twist"), ("Hc", 6, "the subtree momentum"),
    ("Id", 10, "the composite inertia rate"), ("sd", 6, "sdot, the partial route's"),
    ("sdt", 6, "sdot, the time route's"), ("G", 6, "Id s + Ic sdot"), ("Gt", 6, "G with the time route's sdot"),
    ("Z", 6, "s x* H + Ic U (:func:`_pairs`)"), ("U", 6, "a0 x s (the gravity Jacobian)"),
    ("gj", 1, "g_j = s_j . Ga_j"), ("Tk", 1, "the body's kinetic energy"))
_ND, _ZERO = np.int64(WORK.width), np.int64(0)  # (a Python 0 would be a literal: another specialisation of at)
_u = np.uint64  # array indices in the loops over samples: unsigned, so no negative-index wraparound
_E = tuple(_u(e * BLOCK) for e in range(10))  # slot e of a row and sample, from slot 0 (the accessors, get...)


@nb.njit(**HELPER)
def at(k, slot, b):
    """Index of row k, slot, sample b in the flat workspace D (compile-time strides, so the compiler sees
    that two slots of one row never overlap; unsigned, so that no negative-index wraparound hides the stride)."""
    return _u((k * _ND + slot) * BLOCK + b)


@nb.njit(**HELPER)
def get3(D, k, slot, b):
    """Row k's slots slot ... slot + 2 at sample b, a 3-tuple (each accessor finds its first slot once, the
    others at the constant distances :data:`_E`)."""
    a = at(k, slot, b)
    return D[a], D[a + _E[1]], D[a + _E[2]]


@nb.njit(**HELPER)
def get(D, k, slot, b):
    """Row k's slots slot ... slot + 5 at sample b, a 6-tuple (a twist or a wrench)."""
    a = at(k, slot, b)
    return D[a], D[a + _E[1]], D[a + _E[2]], D[a + _E[3]], D[a + _E[4]], D[a + _E[5]]


@nb.njit(**HELPER)
def get9(D, k, slot, b):
    """Row k's slots slot ... slot + 8 at sample b, a 9-tuple (a rotation, row-major)."""
    a = at(k, slot, b)
    return (D[a], D[a + _E[1]], D[a + _E[2]], D[a + _E[3]], D[a + _E[4]], D[a + _E[5]], D[a + _E[6]],
            D[a + _E[7]], D[a + _E[8]])


@nb.njit(**HELPER)
def get10(D, k, slot, b):
    """Row k's slots slot ... slot + 9 at sample b, a 10-tuple (a spatial inertia: m, h, Ibar xx yy zz xy xz yz)."""
    a = at(k, slot, b)
    return (D[a], D[a + _E[1]], D[a + _E[2]], D[a + _E[3]], D[a + _E[4]], D[a + _E[5]], D[a + _E[6]],
            D[a + _E[7]], D[a + _E[8]], D[a + _E[9]])


@nb.njit(**HELPER)
def put3(D, k, slot, b, x):
    a = at(k, slot, b)
    D[a], D[a + _E[1]], D[a + _E[2]] = x[0], x[1], x[2]


@nb.njit(**HELPER)
def put(D, k, slot, b, x):
    a = at(k, slot, b)
    D[a], D[a + _E[1]], D[a + _E[2]], D[a + _E[3]], D[a + _E[4]], D[a + _E[5]] = x[0], x[1], x[2], x[3], x[4], x[5]


@nb.njit(**HELPER)
def put9(D, k, slot, b, x):
    a = at(k, slot, b)
    D[a], D[a + _E[1]], D[a + _E[2]], D[a + _E[3]], D[a + _E[4]] = x[0], x[1], x[2], x[3], x[4]
    D[a + _E[5]], D[a + _E[6]], D[a + _E[7]], D[a + _E[8]] = x[5], x[6], x[7], x[8]


@nb.njit(**HELPER)
def put10(D, k, slot, b, x):
    a = at(k, slot, b)
    D[a], D[a + _E[1]], D[a + _E[2]], D[a + _E[3]], D[a + _E[4]] = x[0], x[1], x[2], x[3], x[4]
    D[a + _E[5]], D[a + _E[6]], D[a + _E[7]], D[a + _E[8]], D[a + _E[9]] = x[5], x[6], x[7], x[8], x[9]


@nb.njit(**INLINED)
def apply(D, k, slot, x, b):
    """The spatial inertia in D[k, slot:slot + 10, b] (m, h, Ibar xx yy zz xy xz yz) times twist x:
    (Ibar w + h x v, m v - h x w)."""
    m, h0, h1, h2, xx, yy, zz, xy, xz, yz = get10(D, k, slot, b)
    hv = cross3(h0, h1, h2, x[3], x[4], x[5])
    hw = cross3(h0, h1, h2, x[0], x[1], x[2])
    return (xx * x[0] + xy * x[1] + xz * x[2] + hv[0], xy * x[0] + yy * x[1] + yz * x[2] + hv[1],
            xz * x[0] + yz * x[1] + zz * x[2] + hv[2], m * x[3] - hw[0], m * x[4] - hw[1], m * x[5] - hw[2])


@nb.njit(**HELPER)
def stage(D, k, slot, width, W, count):
    """Copy row k's slots slot ... slot + width - 1 into the scratch array, W[e * BLOCK + b]: a loop that
    reads another body's row (the parent's) then reads W, so the compiler sees no two rows of D in one loop."""
    for e in range(width):
        for b in range(count):
            W[_u(e * BLOCK + b)] = D[at(k, slot + e, b)]


@nb.njit(**HELPER)
def clear(D, k, slot, width):
    """Zero row k's slots slot ... slot + width - 1."""
    for e in range(at(k, slot, _ZERO), at(k, slot + width, _ZERO)):
        D[e] = 0.0


@nb.njit(**HELPER)
def subtree_sum(D, parent, slot, width, count):
    """D[j, slot:slot + width] summed over each subtree, inward (row n collects the whole tree)."""
    for i in range(parent.shape[0] - 1, -1, -1):
        k = parent[i]
        for e in range(slot, slot + width):
            for b in range(count):
                D[at(k, e, b)] += D[at(i, e, b)]
