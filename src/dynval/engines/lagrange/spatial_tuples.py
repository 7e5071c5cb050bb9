"""Spatial algebra on 6-tuples for the compiled core (Featherstone 2008, sec. 2.9): a twist is (w, v) and a
wrench (n, f), angular part first, each a tuple of six floats, so that numba keeps them in registers.

An edit here is a new cache entry for the core (:func:`.jit_cache.source_stamp` covers every module the core
imports), never stale machine code.
"""

from __future__ import annotations

import numba as nb

#: the options of every helper the core calls, the core's own arithmetic flags (:data:`.composite_loops._JIT`): a
#: helper compiled without them keeps unfused multiply-adds once LLVM inlines it into the core (M measured 1.2 to
#: 1.6 times slower, 2 shared cores); and no wrappers: a helper is only called from compiled code, and numba
#: otherwise builds a CPython and a C wrapper for each of them (the core's compile 20.6 -> 18.5 s of CPU, measured)
HELPER = {"error_model": "numpy", "fastmath": {"contract"}, "no_cpython_wrapper": True, "no_cfunc_wrapper": True}
#: HELPER, always inlined by LLVM (``forceinline``: LLVM's alwaysinline): the large value functions the core's loops
#: over samples call, which LLVM's inliner leaves out at its size threshold, so that the loop would not vectorise
#: (ur5's M 1.7 times slower). Not numba's IR-level ``inline="always"``: that types and lowers the function again at
#: every call site (the core's compile 18.5 -> 15.9 s of CPU with forceinline, the same machine code speed; every
#: helper forceinline: 19.8 s, measured)
INLINED = {**HELPER, "forceinline": True}


@nb.njit(**HELPER)
def dot(x, y):
    """x . y of two 6-tuples."""
    return x[0] * y[0] + x[1] * y[1] + x[2] * y[2] + x[3] * y[3] + x[4] * y[4] + x[5] * y[5]


@nb.njit(**HELPER)
def cross3(a0, a1, a2, b0, b1, b2):
    """a x b of 3-vectors given by their components."""
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@nb.njit(**HELPER)
def crm(x, y):
    """Motion cross product x x y of twists (w, v): (wx x wy, wx x vy + vx x wy)."""
    w = cross3(x[0], x[1], x[2], y[0], y[1], y[2])
    u = cross3(x[0], x[1], x[2], y[3], y[4], y[5])
    t = cross3(x[3], x[4], x[5], y[0], y[1], y[2])
    return w[0], w[1], w[2], u[0] + t[0], u[1] + t[1], u[2] + t[2]


@nb.njit(**HELPER)
def crf(x, f):
    """Force cross product x x* f of a twist x = (w, v) and a wrench f = (n, f): (w x n + v x f, w x f)."""
    a = cross3(x[0], x[1], x[2], f[0], f[1], f[2])
    c = cross3(x[3], x[4], x[5], f[3], f[4], f[5])
    d = cross3(x[0], x[1], x[2], f[3], f[4], f[5])
    return a[0] + c[0], a[1] + c[1], a[2] + c[2], d[0], d[1], d[2]


@nb.njit(**HELPER)
def plus(x, y):
    """x + y of two 6-tuples."""
    return x[0] + y[0], x[1] + y[1], x[2] + y[2], x[3] + y[3], x[4] + y[4], x[5] + y[5]


@nb.njit(**HELPER)
def scale(a, x):
    """a x of a number a and a 6-tuple x."""
    return a * x[0], a * x[1], a * x[2], a * x[3], a * x[4], a * x[5]


@nb.njit(**HELPER)
def rotate(R, x, y, z):
    """R (x, y, z) for a row-major 9-tuple R."""
    return (R[0] * x + R[1] * y + R[2] * z, R[3] * x + R[4] * y + R[5] * z, R[6] * x + R[7] * y + R[8] * z)


@nb.njit(**INLINED)
def mul33(A, B):
    """The product A B of two 3 x 3 matrices given as row-major 9-tuples, row-major."""
    return (A[0] * B[0] + A[1] * B[3] + A[2] * B[6], A[0] * B[1] + A[1] * B[4] + A[2] * B[7],
            A[0] * B[2] + A[1] * B[5] + A[2] * B[8], A[3] * B[0] + A[4] * B[3] + A[5] * B[6],
            A[3] * B[1] + A[4] * B[4] + A[5] * B[7], A[3] * B[2] + A[4] * B[5] + A[5] * B[8],
            A[6] * B[0] + A[7] * B[3] + A[8] * B[6], A[6] * B[1] + A[7] * B[4] + A[8] * B[7],
            A[6] * B[2] + A[7] * B[5] + A[8] * B[8])


@nb.njit(**INLINED)
def body_inertias(R, p, m, I, k):
    """A body's CoM c = p + R k (world), its inertia about the CoM in world axes R I R^T (xx yy zz xy xz yz) and
    its spatial inertia about the world origin (m, m c, R I R^T + m (|c|^2 1 - c c^T)), from its pose (R
    row-major 9-tuple, origin p), mass m (kg), inertia I about the CoM in body axes (9-tuple, kg m^2), CoM k."""
    R00, R01, R02, R10, R11, R12, R20, R21, R22 = R
    c0, c1, c2 = plus3(p, rotate(R, k[0], k[1], k[2]))
    Y00 = R00 * I[0] + R01 * I[3] + R02 * I[6]  # Y = R I, then Y R^T
    Y01 = R00 * I[1] + R01 * I[4] + R02 * I[7]
    Y02 = R00 * I[2] + R01 * I[5] + R02 * I[8]
    Y10 = R10 * I[0] + R11 * I[3] + R12 * I[6]
    Y11 = R10 * I[1] + R11 * I[4] + R12 * I[7]
    Y12 = R10 * I[2] + R11 * I[5] + R12 * I[8]
    Y20 = R20 * I[0] + R21 * I[3] + R22 * I[6]
    Y21 = R20 * I[1] + R21 * I[4] + R22 * I[7]
    Y22 = R20 * I[2] + R21 * I[5] + R22 * I[8]
    xx, yy, zz = Y00 * R00 + Y01 * R01 + Y02 * R02, Y10 * R10 + Y11 * R11 + Y12 * R12, \
        Y20 * R20 + Y21 * R21 + Y22 * R22
    xy, xz, yz = Y00 * R10 + Y01 * R11 + Y02 * R12, Y00 * R20 + Y01 * R21 + Y02 * R22, \
        Y10 * R20 + Y11 * R21 + Y12 * R22
    cc = c0 * c0 + c1 * c1 + c2 * c2
    return (c0, c1, c2), (xx, yy, zz, xy, xz, yz), (m, m * c0, m * c1, m * c2, xx + m * (cc - c0 * c0),
                                                    yy + m * (cc - c1 * c1), zz + m * (cc - c2 * c2),
                                                    xy - m * c0 * c1, xz - m * c0 * c2, yz - m * c1 * c2)


@nb.njit(**HELPER)
def plus3(x, y):
    """x + y of two 3-tuples."""
    return x[0] + y[0], x[1] + y[1], x[2] + y[2]


@nb.njit(**INLINED)
def inertia_rate(V, c, Iw, m):
    """Idot = V x* I - I V x of a body's spatial inertia, in its ten numbers (m, h, Ibar xx yy zz xy xz yz):
    mdot = 0, hdot = m vc and Ibar' = [w] Iw - Iw [w] + m (2 (c . vc) 1 - vc c^T - c vc^T), vc = v + w x c the
    CoM velocity; from the twist V = (w, v), the CoM c and the inertia about it Iw (xx yy zz xy xz yz), mass m."""
    w0, w1, w2 = V[0], V[1], V[2]
    c0, c1, c2 = c
    v0, v1, v2 = plus3((V[3], V[4], V[5]), cross3(w0, w1, w2, c0, c1, c2))
    xx, yy, zz, xy, xz, yz = Iw
    X00, X11, X22 = w1 * xz - w2 * xy, w2 * xy - w0 * yz, w0 * yz - w1 * xz  # X = [w] Iw; X + X^T
    X01, X10 = w1 * yz - w2 * yy, w2 * xx - w0 * xz
    X02, X20 = w1 * zz - w2 * yz, w0 * xy - w1 * xx
    X12, X21 = w2 * xz - w0 * zz, w0 * yy - w1 * xy
    cv = 2.0 * (c0 * v0 + c1 * v1 + c2 * v2)
    return (0.0, m * v0, m * v1, m * v2, 2.0 * X00 + m * (cv - 2.0 * c0 * v0), 2.0 * X11 + m * (cv - 2.0 * c1 * v1),
            2.0 * X22 + m * (cv - 2.0 * c2 * v2), X01 + X10 - m * (v0 * c1 + c0 * v1),
            X02 + X20 - m * (v0 * c2 + c0 * v2), X12 + X21 - m * (v1 * c2 + c1 * v2))
