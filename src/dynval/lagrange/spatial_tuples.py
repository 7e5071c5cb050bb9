"""Spatial algebra on 6-tuples for the compiled core (Featherstone 2008, sec. 2.9): a twist is (w, v) and a
wrench (n, f), angular part first, each a tuple of six floats, so that numba keeps them in registers.

numba caches the core keyed to composite_loops.py alone: after editing this file, touch that one.
"""

from __future__ import annotations

import numba as nb


@nb.njit(inline="always")
def dot(x, y):
    """x . y of two 6-tuples."""
    return x[0] * y[0] + x[1] * y[1] + x[2] * y[2] + x[3] * y[3] + x[4] * y[4] + x[5] * y[5]


@nb.njit(inline="always")
def cross3(a0, a1, a2, b0, b1, b2):
    """a x b of 3-vectors given by their components."""
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@nb.njit(inline="always")
def crm(x, y):
    """Motion cross product x x y of twists (w, v): (wx x wy, wx x vy + vx x wy)."""
    w = cross3(x[0], x[1], x[2], y[0], y[1], y[2])
    u = cross3(x[0], x[1], x[2], y[3], y[4], y[5])
    t = cross3(x[3], x[4], x[5], y[0], y[1], y[2])
    return w[0], w[1], w[2], u[0] + t[0], u[1] + t[1], u[2] + t[2]


@nb.njit(inline="always")
def crf(x, f):
    """Force cross product x x* f of a twist x = (w, v) and a wrench f = (n, f): (w x n + v x f, w x f)."""
    a = cross3(x[0], x[1], x[2], f[0], f[1], f[2])
    c = cross3(x[3], x[4], x[5], f[3], f[4], f[5])
    d = cross3(x[0], x[1], x[2], f[3], f[4], f[5])
    return a[0] + c[0], a[1] + c[1], a[2] + c[2], d[0], d[1], d[2]


@nb.njit(inline="always")
def plus(x, y):
    """x + y of two 6-tuples."""
    return x[0] + y[0], x[1] + y[1], x[2] + y[2], x[3] + y[3], x[4] + y[4], x[5] + y[5]


@nb.njit(inline="always")
def rotate(R, x, y, z):
    """R (x, y, z) for a row-major 9-tuple R."""
    return (R[0] * x + R[1] * y + R[2] * z, R[3] * x + R[4] * y + R[5] * z, R[6] * x + R[7] * y + R[8] * z)
