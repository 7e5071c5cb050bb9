"""Exact numbers for the symbolic derivation: model floats as rationals, exact rotations.

A URDF file or a catalogue build gives floats; the derivation needs exact SymPy numbers
so that ``cos^2 + sin^2 = 1`` cancels exactly (see :mod:`dynval.engines.symbolic.ring`). A float
becomes the rational of its shortest decimal text (0.3 -> 3/10, the value the URDF file
prints), snapped to 0 or an integer within :data:`dynval.tolerances.SYMBOLIC_SNAP`; a
numeric rotation becomes an exactly orthogonal rational matrix, a signed permutation
(within :data:`dynval.tolerances.ROTATION_SNAP`) or the rotation of a rational
quaternion (the usual quaternion-to-matrix formula divided by the quaternion's squared
norm, orthogonal for any rational quaternion).
URDF conventions (roll-pitch-yaw ``Rz Ry Rx``, the inertia's six components) are the
URDF specification's, as in :mod:`dynval.foundation.spatial`.
"""

from __future__ import annotations

import math

import numpy as np
import sympy as sp

from ... import tolerances as tol
from ...errors import ParameterError
from ...foundation import spatial


def number(x):
    """A model number as an exact SymPy number: |x| < SYMBOLIC_SNAP as 0, integers as integers,
    any other float as the exact rational of its shortest decimal text (0.0983 ->
    983/10000; the value a URDF file prints). SymPy input is returned with its Floats
    rationalised the same way."""
    if isinstance(x, sp.Basic):
        floats = x.atoms(sp.Float)
        return x.xreplace({f: number(float(f)) for f in floats}) if floats else x
    x = float(x)
    if not math.isfinite(x):
        raise ParameterError(f"non-finite number {x!r} in the model")
    if abs(x) < tol.SYMBOLIC_SNAP:
        return sp.S.Zero
    r = round(x)
    if abs(x - r) <= tol.SYMBOLIC_SNAP * max(1.0, abs(x)):
        return sp.Integer(r)
    return sp.Rational(repr(x))


def vector(values) -> sp.Matrix:
    """A column (k, 1) of :func:`number`."""
    return sp.Matrix([number(v) for v in values])


def unit(values) -> sp.Matrix:
    """An exactly normalised axis (SymPy square root where the rational norm is not 1)."""
    a = vector(values)
    norm2 = sum((x**2 for x in a), sp.S.Zero)
    return a if norm2 == 1 else a / sp.sqrt(norm2)


def exact_rotation(R) -> sp.Matrix:
    """An exactly orthogonal rational matrix for the numeric rotation ``R`` (3, 3).

    A rotation that is a signed permutation up to ROTATION_SNAP (multiples of 90 degrees, as
    in DH tables) becomes that permutation; any other becomes the rotation of its
    quaternion with rationalised components, ``R(w, x, y, z) / (w^2 + x^2 + y^2 + z^2)``,
    which is orthogonal for any rational quaternion and within ~1e-16 of ``R``. Exact
    orthogonality is what lets cos^2 + sin^2 cancel exactly in the energies.
    """
    R = np.asarray(R, dtype=float)
    eps = tol.ROTATION_SNAP
    snap = np.where(np.abs(R) < eps, 0.0, np.where(np.abs(np.abs(R) - 1.0) < eps, np.sign(R), R))
    if np.all(np.isin(snap, (-1.0, 0.0, 1.0))) and np.allclose(snap @ snap.T, np.eye(3), rtol=0.0, atol=0.0):
        return sp.Matrix(3, 3, [sp.Integer(int(v)) for v in snap.ravel()])
    from scipy.spatial.transform import Rotation

    x, y, z, w = (number(v) for v in Rotation.from_matrix(R).as_quat())
    n2 = w * w + x * x + y * y + z * z
    return sp.Matrix([
        [w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z],
    ]) / n2


def rotation(rpy) -> sp.Matrix:
    """URDF roll-pitch-yaw to a rotation matrix, ``Rz(y) Ry(p) Rx(r)``: numbers through
    :func:`exact_rotation`, symbols with SymPy's cos and sin."""
    if not any(isinstance(a, sp.Basic) and not a.is_number for a in rpy):
        return exact_rotation(spatial.rpy_to_matrix([float(a) for a in rpy]))
    r, p, y = (sp.sympify(a) for a in rpy)
    Rx = sp.Matrix([[1, 0, 0], [0, sp.cos(r), -sp.sin(r)], [0, sp.sin(r), sp.cos(r)]])
    Ry = sp.Matrix([[sp.cos(p), 0, sp.sin(p)], [0, 1, 0], [-sp.sin(p), 0, sp.cos(p)]])
    Rz = sp.Matrix([[sp.cos(y), -sp.sin(y), 0], [sp.sin(y), sp.cos(y), 0], [0, 0, 1]])
    return Rz * Ry * Rx


def transform(R: sp.Matrix, p: sp.Matrix) -> sp.Matrix:
    """The homogeneous transform (4, 4) of rotation ``R`` (3, 3) and translation ``p`` (3, 1)."""
    T = sp.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def inertia_matrix(i6) -> sp.Matrix:
    """The symmetric (3, 3) inertia matrix of URDF's ``(ixx, ixy, ixz, iyy, iyz, izz)``, kg m^2."""
    ixx, ixy, ixz, iyy, iyz, izz = (number(v) for v in i6)
    return sp.Matrix([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
