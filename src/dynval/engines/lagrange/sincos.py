"""Cosine and sine for the compiled core, branch-free so that a loop of them vectorises (libm's are scalar calls).

Cody-Waite reduction x = n pi/2 + r, |r| <= pi/4, with pi/2 in three parts, then the polynomial kernels of
fdlibm's __kernel_sin and __kernel_cos (within about 1 ulp), then the quadrant n mod 4. The reduction is
exact while each n pi/2 part is, |x| < SINCOS_LIMIT; a batch with an angle beyond is computed with numpy
(libm's cos and sin, :func:`.composite.terms`).
An edit here is a new cache entry for the core (:func:`.jit_cache.source_stamp` covers every module the core
imports), never stale machine code.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .spatial_tuples import HELPER

#: |x| below which cos_sin's reduction is exact enough (n pi/2 with n < 2^19: each n pio2_k exact)
SINCOS_LIMIT = 2.0 ** 19
_INVPIO2 = 6.36619772367581382433e-01  # 2 / pi
# pi / 2 in three parts (fdlibm's pio2_1, pio2_2, pio2_3: 33 bits each), and the polynomial kernels of
# fdlibm's __kernel_sin and __kernel_cos on |r| <= pi / 4 (Sun Microsystems, freely distributable)
_PIO2 = (1.57079632673412561417e+00, 6.07710050630396597660e-11, 2.02226624871116645580e-21)
_SIN_POLY = (-1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04,
      2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10)
_COS_POLY = (4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05,
      -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11)


@nb.njit(**HELPER)
def cos_sin(x):
    """(cos x, sin x) for |x| < SINCOS_LIMIT, branch-free so that a loop of them vectorises (libm's are scalar
    calls): x = n pi/2 + r by Cody-Waite reduction, |r| <= pi/4, the fdlibm polynomials for sin r and cos r
    (within about 1 ulp), then the quadrant n mod 4."""
    n = np.rint(x * _INVPIO2)
    r = ((x - n * _PIO2[0]) - n * _PIO2[1]) - n * _PIO2[2]
    z = r * r
    S, C = _SIN_POLY, _COS_POLY
    s = r + r * z * (S[0] + z * (S[1] + z * (S[2] + z * (S[3] + z * (S[4] + z * S[5])))))
    c = 1.0 - 0.5 * z + z * z * (C[0] + z * (C[1] + z * (C[2] + z * (C[3] + z * (C[4] + z * C[5])))))
    quadrant = np.int64(n) & 3
    swap = (quadrant & 1) == 1
    sin_k, cos_k = (c if swap else s), (s if swap else c)
    return (-cos_k if ((quadrant + 1) & 2) == 2 else cos_k), (-sin_k if (quadrant & 2) == 2 else sin_k)


@nb.njit(nogil=True, error_model="numpy", fastmath={"contract"})  # as the core's (cached by .composite)
def cos_sin_array(x, cos_out, sin_out):
    """cos and sin of every element of x (1-d, |x| < SINCOS_LIMIT), by :func:`cos_sin` (the core computes
    them block by block, :func:`.composite_loops._trig`; this form is what the tests hold to libm)."""
    for k in range(x.shape[0]):
        cos_out[k], sin_out[k] = cos_sin(x[k])
