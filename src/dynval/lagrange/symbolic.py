"""Closed-form equations of motion in SymPy, by the lecture's four steps.

``eom = derive(name_or_robot)`` follows chapter 2 of the lecture notes
(Perez-Cisneros, *Dynamics for Robotic Manipulators*, 2005) literally, energies first,
then differentiation:

1. kinetic energy: symbolic forward kinematics of every centre of mass ``p_c(q)``;
   ``v_c = d/dt p_c`` (the total time derivative, q = q(t)); body angular velocity
   ``w`` from ``[w]x = R^T dR/dt``; ``T = sum 1/2 m v_c^T v_c + 1/2 w^T I w`` plus
   ``1/2 armature qd^2`` per joint (Eq 2.1, 2.4);
2. potential energy: ``V = V_gravity + V_spring`` with ``V_gravity = -sum m g^T p_c``
   (Eq 2.5) and ``V_spring = sum 1/2 k q^2`` (springs at rest at q = 0);
3. the Lagrangian ``L = T - V`` (Eq 2.2, 2.6);
4. Lagrange's equation ``d/dt dL/dqd - dL/dq = tau + Q`` (Eq 2.3, 2.7) with the
   non-conservative damping force ``Q = -B qd``; written out, ``tau`` (Eq 2.8).

From ``tau`` the matrix form ``M qdd + C qd + g + B qd + K q = tau`` is read off:
``M = d tau / d qdd``, ``g = dV_gravity/dq`` (gravity only), ``K q = dV_spring/dq``,
``C`` from the Christoffel symbols of M (Kelly, Santibanez & Loria 2005, ch. 3,
Spong et al. 2006, Eq 7.50), so that ``Mdot - 2C`` is skew-symmetric. Nothing here
uses the numeric engine (:mod:`dynval.lagrange`) or Pinocchio; a URDF file is read
through :mod:`dynval.model` (numbers only), a catalogue robot through its build with
SymPy symbols for its parameters.

Symbols: joint coordinates ``q1..qn`` (``eom.q``), velocities ``qd1..qdn``,
accelerations ``qdd1..qddn``, joint forces ``tau1..taun``; catalogue parameters
under their catalogue names (``eom.params["m2"]``; plain SymPy symbols without
assumptions, so ``sympy.Symbol("m2")`` is the same symbol).

The arithmetic is exact. Every number in the model becomes the rational of its
decimal text (0.3 -> 3/10: the value the URDF file prints), a numeric rotation an
exactly orthogonal rational matrix (:func:`_exact_rotation`), and the four steps run
on polynomials in ``cos q_i, sin q_i`` reduced modulo ``sin^2 + cos^2 = 1``
(:class:`_Ring`), a canonical form: cancellations are exact and need no general
simplifier, which keeps the cost low (see ``benchmarks/bench_symbolic.py``). Results
are written as sines and cosines of sums of joint angles; :func:`render` prints long
rationals (from irrational rotations) as Floats. :class:`SymbolicDynamics` turns an
``eom`` into a batched numeric engine with the methods of
:class:`dynval.lagrange.LagrangianDynamics` (a third implementation).

Cost grows quickly with the number of joints; models with more than
:data:`MAX_DOF` joints are refused. Derivations are cached per catalogue name (the
symbolic result does not depend on parameter values) or URDF content.

>>> eom = derive("lecture_example1")
>>> eom.T
l2**2*m2*qd1**2*cos(phi)**2/2
>>> eom.equations()[0]
Eq(l2**2*m2*qdd1*cos(phi)**2, tau1)
"""

from __future__ import annotations

import functools
import hashlib
import math
from dataclasses import dataclass, field, replace

import numpy as np
import sympy as sp

from .. import catalogue, spatial
from .. import tolerances as tol
from ..errors import DynvalError, ParameterError, UnsupportedModelError
from ..inputs import batch, unbatch

#: largest number of joints :func:`derive` accepts (cost grows ~ exponentially beyond)
MAX_DOF = 4


# --------------------------------------------------------------------------- numbers


def _number(x):
    """A model number as an exact SymPy number: |x| < SYMBOLIC_SNAP as 0, integers as integers,
    any other float as the exact rational of its shortest decimal text (0.0983 ->
    983/10000; the value a URDF file prints). SymPy input is returned with its Floats
    rationalised the same way."""
    if isinstance(x, sp.Basic):
        floats = x.atoms(sp.Float)
        return x.xreplace({f: _number(float(f)) for f in floats}) if floats else x
    x = float(x)
    if not math.isfinite(x):
        raise ParameterError(f"non-finite number {x!r} in the model")
    if abs(x) < tol.SYMBOLIC_SNAP:
        return sp.S.Zero
    r = round(x)
    if abs(x - r) <= tol.SYMBOLIC_SNAP * max(1.0, abs(x)):
        return sp.Integer(r)
    return sp.Rational(repr(x))


def _vector(values) -> sp.Matrix:
    return sp.Matrix([_number(v) for v in values])


def _unit(values) -> sp.Matrix:
    """An exactly normalised axis (SymPy square root where the rational norm is not 1)."""
    a = _vector(values)
    norm2 = sum((x**2 for x in a), sp.S.Zero)
    return a if norm2 == 1 else a / sp.sqrt(norm2)


def _exact_rotation(R) -> sp.Matrix:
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

    x, y, z, w = (_number(v) for v in Rotation.from_matrix(R).as_quat())
    n2 = w * w + x * x + y * y + z * z
    return sp.Matrix([
        [w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z],
    ]) / n2


def _rotation(rpy) -> sp.Matrix:
    """URDF roll-pitch-yaw to a rotation matrix, ``Rz(y) Ry(p) Rx(r)``: numbers through
    :func:`_exact_rotation`, symbols with SymPy's cos and sin."""
    if not any(isinstance(a, sp.Basic) and not a.is_number for a in rpy):
        return _exact_rotation(spatial.rpy_to_matrix([float(a) for a in rpy]))
    r, p, y = (sp.sympify(a) for a in rpy)
    Rx = sp.Matrix([[1, 0, 0], [0, sp.cos(r), -sp.sin(r)], [0, sp.sin(r), sp.cos(r)]])
    Ry = sp.Matrix([[sp.cos(p), 0, sp.sin(p)], [0, 1, 0], [-sp.sin(p), 0, sp.cos(p)]])
    Rz = sp.Matrix([[sp.cos(y), -sp.sin(y), 0], [sp.sin(y), sp.cos(y), 0], [0, 0, 1]])
    return Rz * Ry * Rx


def _transform(R: sp.Matrix, p: sp.Matrix) -> sp.Matrix:
    T = sp.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def _inertia_matrix(i6) -> sp.Matrix:
    ixx, ixy, ixz, iyy, iyz, izz = (_number(v) for v in i6)
    return sp.Matrix([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


# --------------------------------------------------------------------------- the tree


@dataclass(frozen=True)
class _Part:
    """A rigid piece fixed to moving body ``body``: mass, CoM (3x1) and inertia about
    the CoM (3x3), both in the body frame."""

    body: int
    name: str
    mass: sp.Expr
    com: sp.Matrix
    inertia: sp.Matrix


@dataclass(frozen=True)
class _Tree:
    """A fixed-base kinematic tree in SymPy; joint i moves body i (depth-first order)."""

    name: str
    joint_names: tuple
    joint_types: tuple
    parent: tuple
    placement: tuple  # 4x4 joint frame in the parent body's frame
    axis: tuple  # 3x1 unit axis in the joint frame
    damping: tuple
    armature: tuple
    stiffness: tuple
    input_gain: tuple
    parts: tuple
    gravity: sp.Matrix  # 3x1, world frame


def _tree_from_spec(spec, springs: dict, gains: dict, gravity: sp.Matrix) -> _Tree:
    """Walk a catalogue :class:`~dynval.catalogue.urdf_writer.RobotSpec` (possibly holding
    SymPy symbols) depth-first in document order, as :func:`dynval.model.load_model`
    walks a URDF: fixed joints fold into their parent body."""
    links = {link.name: link for link in spec.links}
    children = {name: [] for name in links}
    child_of = set()
    for j in spec.joints:
        children[j.parent].append(j)
        child_of.add(j.child)
    roots = [name for name in links if name not in child_of]
    armature = {}
    for t in spec.transmissions:
        armature[t.joint] = armature.get(t.joint, 0) + _number(t.rotor_inertia) * _number(t.gear_ratio) ** 2
    moving, parent, placement, parts = [], [], [], []
    todo = [(roots[0], -1, sp.eye(4), None)]
    while todo:
        link_name, body, T, via = todo.pop()
        if via is not None:
            X = _transform(_rotation(via.rpy), _vector(via.xyz))
            if via.type == "fixed":
                T = T * X
            else:
                moving.append(via)
                parent.append(body)
                placement.append(T * X)
                body, T = len(moving) - 1, sp.eye(4)
        ine = links[link_name].inertial
        if ine is not None and body >= 0 and _number(ine.mass) != 0:
            R_in = _rotation(ine.rpy)
            R = T[:3, :3]
            com = R * _vector(ine.xyz) + T[:3, 3]
            inertia = R * R_in * _inertia_matrix(ine.inertia) * R_in.T * R.T
            parts.append(_Part(body, link_name, _number(ine.mass), com, inertia))
        todo.extend((j.child, body, T, j) for j in reversed(children[link_name]))
    axes = [_unit(j.axis) for j in moving]
    return _Tree(
        name=spec.name, joint_names=tuple(j.name for j in moving), joint_types=tuple(j.type for j in moving),
        parent=tuple(parent), placement=tuple(placement), axis=tuple(axes),
        damping=tuple(_number(j.damping or 0.0) for j in moving),
        armature=tuple(armature.get(j.name, sp.S.Zero) for j in moving),
        stiffness=tuple(_number(springs.get(j.name, 0.0)) for j in moving),
        input_gain=tuple(_number(gains.get(j.name, 1.0)) for j in moving),
        parts=tuple(parts), gravity=gravity,
    )


def _tree_from_model(model, stiffness, gravity: sp.Matrix) -> _Tree:
    """A :class:`dynval.model.Model` (a URDF read through yourdfpy; numbers only)."""
    parts = []
    for i, b in enumerate(model.bodies):
        if _number(b.mass) != 0:
            I = sp.Matrix(3, 3, [_number(v) for v in np.asarray(b.inertia).ravel()])
            parts.append(_Part(i, b.name, _number(b.mass), _vector(b.com), (I + I.T) / 2))
    return _Tree(
        name=model.name, joint_names=model.joint_names, joint_types=tuple(j.type for j in model.joints),
        parent=tuple(model.parent),
        placement=tuple(_transform(_exact_rotation(X[:3, :3]), _vector(X[:3, 3])) for X in model.placement),
        axis=tuple(_unit(j.axis) for j in model.joints),
        damping=tuple(_number(j.damping) for j in model.joints),
        armature=tuple(_number(j.armature) for j in model.joints),
        stiffness=tuple(_number(k) for k in stiffness), input_gain=tuple(sp.S.One for _ in model.joints),
        parts=tuple(parts), gravity=gravity,
    )


# --------------------------------------------------------------------------- the trig ring


def _factor(expr):
    """``sympy.factor_terms`` that pulls out common symbolic factors (``g (...)``) but
    leaves a long rational (from an irrational rotation) distributed over the sum."""
    f = sp.factor_terms(expr)
    c, rest = f.as_coeff_Mul()
    if c.is_Rational and (c.q > 10**6 or abs(c.p) > 10**6):
        factors = sp.Mul.make_args(rest)
        sums = [x for x in factors if x.is_Add]
        if len(sums) != 1:
            return sp.expand(expr)
        return sp.Mul(*(x for x in factors if not x.is_Add)) * sp.expand(c * sums[0])
    return f


class _Ring:
    """Exact arithmetic on the equations: polynomials in c_i = cos q_i, s_i = sin q_i
    (revolute joints) or q_i (prismatic), the velocities and accelerations, with
    coefficients in the parameters.

    Every result is reduced modulo ``s_i^2 + c_i^2 - 1`` (each ``s_i^k``, k >= 2,
    rewritten with ``(1 - c_i^2)``), a canonical form: an expression that is zero is
    reduced to 0, so cancellations (``cos^2 + sin^2 = 1``) happen exactly, without a
    general simplifier. ``diff_q`` and ``ddt`` are the chain rule with
    ``d c_i/d q_i = -s_i``, ``d s_i/d q_i = c_i``; :meth:`to_trig` writes a result as
    sines and cosines of sums of joint angles (its Fourier form, also canonical).
    """

    def __init__(self, joint_types):
        n = len(joint_types)
        self.n = n
        self.q = tuple(sp.Symbol(f"q{i + 1}") for i in range(n))
        self.qd = tuple(sp.Symbol(f"qd{i + 1}") for i in range(n))
        self.qdd = tuple(sp.Symbol(f"qdd{i + 1}") for i in range(n))
        self.revolute = tuple(t != "prismatic" for t in joint_types)
        self.c = tuple(sp.Dummy(f"c{i + 1}") if r else None for i, r in enumerate(self.revolute))
        self.s = tuple(sp.Dummy(f"s{i + 1}") if r else None for i, r in enumerate(self.revolute))
        self.sines = tuple(x for x in self.s if x is not None)
        self.cosines = tuple(x for x in self.c if x is not None)
        self.rev_index = tuple(i for i in range(n) if self.revolute[i])
        self._series_cache = {}

    # ----- ring arithmetic
    def reduce(self, expr):
        """Expanded, with every ``s_i^k`` (k >= 2) replaced by ``s_i^(k mod 2) (1 - c_i^2)^(k // 2)``."""
        expr = sp.expand(sp.sympify(expr))
        if not self.sines or expr == 0 or not any(expr.has(x) for x in self.sines):
            return expr
        poly = sp.Poly(expr, *self.sines)
        if poly.total_degree() < 2 or all(max(m) < 2 for m in poly.monoms()):
            return expr
        out = []
        for monom, coeff in poly.terms():
            term = coeff
            for x, c, k in zip(self.sines, self.cosines, monom):
                term *= x ** (k % 2) * (1 - c**2) ** (k // 2)
            out.append(term)
        return sp.expand(sp.Add(*out))

    def matrix(self, M):
        return M.applyfunc(self.reduce)

    def _partial_q(self, expr, i):
        """d expr / d q_i, unreduced: through c_i = cos q_i and s_i = sin q_i for a revolute
        joint, and through q_i itself wherever it appears bare (a spring's 1/2 k q_i^2)."""
        dq = sp.diff(expr, self.q[i])
        if self.revolute[i]:
            dq += sp.diff(expr, self.c[i]) * -self.s[i] + sp.diff(expr, self.s[i]) * self.c[i]
        return dq

    def diff_q(self, expr, i):
        """d expr / d q_i."""
        return self.reduce(self._partial_q(expr, i))

    def ddt(self, expr):
        """Total time derivative along q(t): ``sum_i d/dq_i qd_i + d/dqd_i qdd_i``."""
        out = sp.S.Zero
        for i in range(self.n):
            out += self._partial_q(expr, i) * self.qd[i] + sp.diff(expr, self.qd[i]) * self.qdd[i]
        return self.reduce(out)

    # ----- back to sines and cosines
    def _series(self, monom):
        """cos/sin monomial ``prod c_i^a_i s_i^b_i`` as a Fourier sum {freq: (cos coeff, sin coeff)}."""
        if monom in self._series_cache:
            return self._series_cache[monom]
        k = len(self.rev_index)
        series = {(0,) * k: (sp.S.One, sp.S.Zero)}
        half = sp.Rational(1, 2)

        def add(acc, f, a, b):
            nz = next((x for x in f if x != 0), 0)
            if nz < 0:
                f, b = tuple(-x for x in f), -b
            if all(x == 0 for x in f):
                b = sp.S.Zero
            A, B = acc.get(f, (sp.S.Zero, sp.S.Zero))
            acc[f] = (A + a, B + b)

        for j in range(k):
            for power, is_sin in ((monom[j], False), (monom[k + j], True)):
                for _ in range(power):
                    acc = {}
                    for f, (A, B) in series.items():
                        up = tuple(x + (1 if m == j else 0) for m, x in enumerate(f))
                        dn = tuple(x - (1 if m == j else 0) for m, x in enumerate(f))
                        if not is_sin:  # A cos f cos x + B sin f cos x
                            add(acc, up, half * A, half * B)
                            add(acc, dn, half * A, half * B)
                        else:  # A cos f sin x + B sin f sin x
                            add(acc, up, -half * B, half * A)
                            add(acc, dn, half * B, -half * A)
                    series = {f: ab for f, ab in acc.items() if ab != (0, 0)}
        self._series_cache[monom] = series
        return series

    def _angle(self, f):
        return sp.Add(*(x * self.q[i] for x, i in zip(f, self.rev_index)))

    def to_trig(self, expr, rates=()):
        """``expr`` (reduced) with c_i, s_i written back as sines and cosines of sums of
        joint angles, each coefficient factored; grouped by the monomials of ``rates``."""
        expr = self.reduce(expr)
        if expr == 0:
            return sp.S.Zero
        groups = sp.Poly(expr, *rates).terms() if rates else [((), expr)]
        out = []
        for rmon, coeff in groups:
            rate = sp.Mul(*(r**k for r, k in zip(rates, rmon)))
            coeff = sp.expand(coeff)
            if not self.sines:
                out.append(rate * _factor(coeff))
                continue
            acc = {}
            for monom, c in sp.Poly(coeff, *self.cosines, *self.sines).terms():
                for f, (A, B) in self._series(monom).items():
                    a0, b0 = acc.get(f, (sp.S.Zero, sp.S.Zero))
                    acc[f] = (a0 + c * A, b0 + c * B)
            terms = []
            for f in sorted(acc):
                A, B = (_factor(sp.expand(x)) for x in acc[f])
                angle = self._angle(f)
                if A != 0:
                    terms.append(A * sp.cos(angle))
                if B != 0:
                    terms.append(B * sp.sin(angle))
            out.append(rate * _factor(sp.Add(*terms)))
        return sp.Add(*out)

    def trig_matrix(self, M, rates=()):
        return M.applyfunc(lambda e: self.to_trig(e, rates))


# --------------------------------------------------------------------------- the result

_FIELDS = ("T", "V_gravity", "V_spring", "V", "L", "dL_dqd", "ddt_dL_dqd", "dL_dq", "Q", "tau", "M", "C",
           "Mdot", "g", "K_q", "B_qd", "input_gain")


@dataclass(frozen=True, eq=False)
class EquationsOfMotion:
    """The symbolic model of one robot, step by step (SymPy objects, simplified, exact).

    Attributes
    ----------
    name, summary, source : str
    joint_names, joint_types : tuple of str
        Joint i has coordinate ``q[i]`` (rad, or m for a prismatic joint).
    q, qd, qdd, tau_symbols : tuple of sympy.Symbol, each of length n
        ``q1..qn``, ``qd1..qdn``, ``qdd1..qddn``, ``tau1..taun`` (N m or N).
    params : dict[str, sympy.Symbol]
        Catalogue parameters by name (for a URDF file only ``g``, the gravity magnitude).
    values : dict[str, float]
        The parameters' values (SI), used by :class:`SymbolicDynamics`.
    units : dict[str, str]
        The parameters' units.
    T : sympy.Expr
        Kinetic energy, J (step 1, Eq 2.4).
    V_gravity, V_spring, V : sympy.Expr
        Potential energy of gravity (zero at the base frame's origin) and of the springs,
        and ``V = V_gravity + V_spring``, J (step 2, Eq 2.5).
    L : sympy.Expr
        ``T - V`` (step 3, Eq 2.6).
    dL_dqd, ddt_dL_dqd, dL_dq : sympy.Matrix (n, 1)
        The terms of Lagrange's equation (step 4, Eq 2.7).
    Q : sympy.Matrix (n, 1)
        Non-conservative generalised force of the joint damping, ``-B qd``.
    tau : sympy.Matrix (n, 1)
        ``d/dt dL/dqd - dL/dq - Q``: the joint forces of the motion (Eq 2.3, 2.8).
    M, C, Mdot : sympy.Matrix (n, n)
        Inertia matrix ``d tau / d qdd``; Coriolis matrix from the Christoffel symbols
        of M, ``C_kj = sum_i 1/2 (dM_kj/dq_i + dM_ki/dq_j - dM_ij/dq_k) qd_i``; ``dM/dt``.
    g : sympy.Matrix (n, 1)
        Gravity vector ``dV_gravity/dq`` (gravity only, no springs).
    K_q, B_qd : sympy.Matrix (n, 1)
        Spring force ``dV_spring/dq = K q`` and damping force ``B qd``.
    input_gain : sympy.Matrix (n, 1)
        Catalogue input gains p (``tau = p u``), 1 where none is given.
    """

    name: str
    joint_names: tuple
    joint_types: tuple
    q: tuple
    qd: tuple
    qdd: tuple
    tau_symbols: tuple
    params: dict
    values: dict
    T: sp.Expr
    V_gravity: sp.Expr
    V_spring: sp.Expr
    V: sp.Expr
    L: sp.Expr
    dL_dqd: sp.Matrix
    ddt_dL_dqd: sp.Matrix
    dL_dq: sp.Matrix
    Q: sp.Matrix
    tau: sp.Matrix
    M: sp.Matrix
    C: sp.Matrix
    Mdot: sp.Matrix
    g: sp.Matrix
    K_q: sp.Matrix
    B_qd: sp.Matrix
    input_gain: sp.Matrix
    summary: str = ""
    source: str = ""
    units: dict = field(default_factory=dict)
    _numeric: dict = field(default_factory=dict, repr=False)  # lambdified functions, shared by copies

    @property
    def n(self) -> int:
        """Number of joints (DOF)."""
        return len(self.q)

    @property
    def passive(self) -> sp.Matrix:
        """``B qd + K q`` (n, 1), N m or N."""
        return self.B_qd + self.K_q

    @property
    def h(self) -> sp.Matrix:
        """``C qd + g`` (n, 1): the velocity and gravity terms of the equations of motion."""
        return (self.C * sp.Matrix(self.qd) + self.g).applyfunc(sp.expand)

    def equations(self) -> list:
        """The equations of motion, one ``sympy.Eq(tau_i expression, tau_i)`` per joint (Eq 2.8)."""
        return [sp.Eq(self.tau[i], self.tau_symbols[i]) for i in range(self.n)]

    def substitute(self, values: dict) -> "EquationsOfMotion":
        """A copy with some parameters replaced by numbers, e.g. ``{"phi": 0}``; text is
        taken exactly (``"0.3" -> 3/10``). Unknown names or non-numbers raise
        :class:`~dynval.errors.ParameterError`."""
        sub = {}
        for key, raw in values.items():
            if key not in self.params:
                raise ParameterError(f"{self.name!r} has no symbolic parameter {key!r}; "
                                     f"parameters: {', '.join(self.params) or '(none)'}")
            try:
                num = sp.Rational(str(raw).strip()) if isinstance(raw, str) else _number(raw)
            except (TypeError, ValueError, SyntaxError, sp.SympifyError):
                raise ParameterError(f"parameter {key!r} must be a number, got {raw!r}") from None
            sub[self.params[key]] = num
        changes = {}
        for f in _FIELDS:
            value = getattr(self, f).xreplace(sub)
            changes[f] = value.applyfunc(_resimplify) if isinstance(value, sp.MatrixBase) else _resimplify(value)
        return replace(self, params={k: v for k, v in self.params.items() if k not in values},
                       values={k: v for k, v in self.values.items() if k not in values}, _numeric={}, **changes)


def _resimplify(expr):
    """Tidy an expression after substituting numbers (cos(0) -> 1 happens on its own)."""
    return _factor(sp.expand(expr)) if expr.is_Add or expr.is_Mul else expr


# --------------------------------------------------------------------------- derivation


def _axis_rotation(axis: sp.Matrix, c, s) -> sp.Matrix:
    """Rodrigues' formula ``I + s K + (1 - c) K^2`` with ``K = [axis]x``, c = cos q, s = sin q."""
    x, y, z = axis
    K = sp.Matrix([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    return (sp.eye(3) + s * K + (1 - c) * K * K).applyfunc(sp.expand)


def _derive_tree(tree: _Tree) -> dict:
    """The four steps on a tree, in the exact ring; returns the terms (trig form)."""
    ring = _Ring(tree.joint_types)
    n, q, qd, qdd = ring.n, ring.q, ring.qd, ring.qdd
    # forward kinematics: world pose (R_i, p_i) of each body frame
    R, p = [], []
    for i in range(n):
        k = tree.parent[i]
        Rp, pp = (sp.eye(3), sp.zeros(3, 1)) if k < 0 else (R[k], p[k])
        X = tree.placement[i]
        R0 = ring.matrix(Rp * X[:3, :3])
        o = ring.matrix(pp + Rp * X[:3, 3])
        if ring.revolute[i]:
            R.append(ring.matrix(R0 * _axis_rotation(tree.axis[i], ring.c[i], ring.s[i])))
            p.append(o)
        else:
            R.append(R0)
            p.append(ring.matrix(o + R0 * tree.axis[i] * q[i]))
    # step 1: kinetic energy, v_c = d/dt p_c and [w]x = R^T dR/dt (body frame)
    w = []
    for i in range(n):
        S = ring.matrix(R[i].T * R[i].applyfunc(ring.ddt))
        w.append(sp.Matrix([S[2, 1] - S[1, 2], S[0, 2] - S[2, 0], S[1, 0] - S[0, 1]]) / 2)
    T = sp.S.Zero
    V_gravity = sp.S.Zero
    for part in tree.parts:
        i = part.body
        c = ring.matrix(p[i] + R[i] * part.com)
        v = c.applyfunc(ring.ddt)
        T += part.mass * (v.T * v)[0, 0] / 2 + (w[i].T * part.inertia * w[i])[0, 0] / 2
        V_gravity -= part.mass * (tree.gravity.T * c)[0, 0]
    T += sum((a * x**2 / 2 for a, x in zip(tree.armature, qd)), sp.S.Zero)
    T = ring.reduce(T)
    # step 2: potential energy
    V_gravity = ring.reduce(V_gravity)
    V_spring = sum((k * x**2 / 2 for k, x in zip(tree.stiffness, q)), sp.S.Zero)
    V = V_gravity + V_spring
    # step 3: the Lagrangian
    L = ring.reduce(T - V)
    # step 4: Lagrange's equation d/dt dL/dqd - dL/dq = tau + Q, damping Q = -B qd
    dL_dqd = [ring.reduce(sp.diff(L, x)) for x in qd]
    ddt = [ring.ddt(e) for e in dL_dqd]
    dL_dq = [ring.diff_q(L, i) for i in range(n)]
    Q = [-b * x for b, x in zip(tree.damping, qd)]
    tau = [ring.reduce(ddt[i] - dL_dq[i] - Q[i]) for i in range(n)]
    # matrix form: M from tau, g and K q from the energies, C from Christoffel symbols of M
    M = sp.Matrix(n, n, lambda a, b: ring.reduce(sp.diff(tau[a], qdd[b])))
    dM = [M.applyfunc(lambda e, i=i: ring.diff_q(e, i)) for i in range(n)]
    C = sp.Matrix(n, n, lambda k, j: ring.reduce(
        sum(((dM[i][k, j] + dM[j][k, i] - dM[k][i, j]) * qd[i] / 2 for i in range(n)), sp.S.Zero)))
    g = [ring.diff_q(V_gravity, i) for i in range(n)]
    Mdot = M.applyfunc(ring.ddt)
    vel, acc = qd, qd + qdd
    col = lambda xs, rates=(): sp.Matrix([ring.to_trig(x, rates) for x in xs])  # noqa: E731
    return dict(
        q=q, qd=qd, qdd=qdd, tau_symbols=tuple(sp.Symbol(f"tau{i + 1}") for i in range(n)),
        T=ring.to_trig(T, vel), V_gravity=ring.to_trig(V_gravity), V_spring=_factor(V_spring),
        V=ring.to_trig(V_gravity) + _factor(V_spring), L=ring.to_trig(L, vel),
        dL_dqd=col(dL_dqd, vel), ddt_dL_dqd=col(ddt, acc), dL_dq=col(dL_dq, vel), Q=sp.Matrix(Q),
        tau=col(tau, acc), M=ring.trig_matrix(M), C=ring.trig_matrix(C, vel), Mdot=ring.trig_matrix(Mdot, vel),
        g=col(g), K_q=sp.Matrix([sp.diff(V_spring, x) for x in q]), B_qd=sp.Matrix([-x for x in Q]),
        input_gain=sp.Matrix(tree.input_gain),
    )


def _too_large(name: str, n: int) -> UnsupportedModelError:
    return UnsupportedModelError(f"{name}: too large for symbolic derivation ({n} DOF > {MAX_DOF})")


@functools.lru_cache(maxsize=None)
def _derive_catalogue(name: str) -> EquationsOfMotion:
    """The symbolic model of catalogue robot ``name``; parameter values do not enter."""
    d = catalogue.get(name)
    params = {par.name: sp.Symbol(par.name) for par in d.parameters}
    spec = d.build(params)
    n = sum(j.type != "fixed" for j in spec.joints)
    if n > MAX_DOF:
        raise _too_large(name, n)
    clash = [k for k in params if k.rstrip("0123456789") in ("q", "qd", "qdd", "tau", "u") and k[-1:].isdigit()]
    if clash:
        raise ParameterError(f"{name}: parameter name(s) {', '.join(clash)} clash with the symbols q_i, qd_i, qdd_i, tau_i, u_i")
    g = params.get("g", sp.Rational("9.81"))
    tree = _tree_from_spec(spec, d.springs(params), d.input_gains(params), sp.Matrix([0, 0, -g]))
    return EquationsOfMotion(
        name=name, joint_names=tree.joint_names, joint_types=tree.joint_types, params=params,
        values={par.name: float(par.default) for par in d.parameters}, summary=d.summary, source=d.source,
        units={par.name: par.unit for par in d.parameters}, **_derive_tree(tree))


@functools.lru_cache(maxsize=32)
def _derive_urdf(path: str, digest: str, name: str, stiffness: tuple, gravity: tuple) -> EquationsOfMotion:
    """The symbolic model of a URDF file (``digest`` of its bytes keys the cache)."""
    from ..model import load_model

    model = load_model(path)
    if model.n > MAX_DOF:
        raise _too_large(name, model.n)
    gvec = np.asarray(gravity, dtype=float)
    magnitude = float(np.linalg.norm(gvec))
    params, values = {}, {}
    if magnitude > 0:
        params["g"] = sp.Symbol("g")
        values["g"] = magnitude
        gravity_m = params["g"] * _unit(gvec / magnitude)
    else:
        gravity_m = sp.zeros(3, 1)
    tree = _tree_from_model(model, stiffness, gravity_m)
    return EquationsOfMotion(
        name=name, joint_names=tree.joint_names, joint_types=tree.joint_types, params=params, values=values,
        summary=f"URDF model {model.name!r}", source=path, units={"g": "m/s^2"} if params else {},
        **_derive_tree(tree))


def _derive_robot_urdf(robot) -> EquationsOfMotion:
    if robot.model.n > MAX_DOF:  # refuse before hashing or deriving anything
        raise _too_large(robot.name, robot.model.n)
    path = str(robot.urdf_path)
    digest = hashlib.sha256(robot.urdf_path.read_bytes()).hexdigest()
    return _derive_urdf(path, digest, robot.name, tuple(float(k) for k in robot.stiffness),
                        tuple(float(x) for x in robot.gravity))


def derive(name_or_robot, **params) -> EquationsOfMotion:
    """Derive the closed-form equations of motion, step by step (lecture ch. 2).

    Parameters
    ----------
    name_or_robot : str, path or dynval.Robot
        A catalogue name (its parameters become SymPy symbols), a URDF path or
        example-robot-data name (numbers become exact rationals, gravity the symbol ``g``),
        or a loaded robot (a catalogue robot keeps its parameter values in ``eom.values``).
    **params : float
        Catalogue parameter values (SI units) for ``eom.values``; the equations stay
        symbolic (use :meth:`EquationsOfMotion.substitute` for numbers in them).

    Returns
    -------
    EquationsOfMotion
        Cached: deriving the same catalogue robot again costs nothing.

    Raises
    ------
    dynval.errors.UnsupportedModelError
        More than :data:`MAX_DOF` joints ("too large for symbolic derivation").
    dynval.errors.DynvalError
        An unknown name, bad parameters, an unreadable URDF.

    Examples
    --------
    >>> eom = derive("pendulum", l=0.8)
    >>> eom.M, eom.g.T, eom.values["l"]
    (Matrix([[l**2*m]]), Matrix([[g*l*m*sin(q1)]]), 0.8)
    """
    from ..robot import Robot, load

    defs = catalogue.definitions()
    if isinstance(name_or_robot, Robot):
        robot = name_or_robot
        if params:
            raise ParameterError("derive(robot) takes no parameters: pass them to dynval.load")
        d = defs.get(robot.name)
        if d is not None and robot.params and set(robot.params) == {p.name for p in d.parameters}:
            eom = replace(_derive_catalogue(robot.name), values=dict(robot.params))
        else:
            eom = _derive_robot_urdf(robot)
        if tuple(eom.joint_names) != tuple(robot.joint_names):
            raise DynvalError(f"{robot.name}: symbolic joint order {eom.joint_names} differs from the "
                              f"robot's {robot.joint_names}")
        return eom
    name = str(name_or_robot)
    if name in defs:
        return replace(_derive_catalogue(name), values=defs[name].resolve(params))
    return _derive_robot_urdf(load(name_or_robot, **params))


# --------------------------------------------------------------------------- numeric engine


class SymbolicDynamics:
    """The derived model as a batched numeric engine (a third implementation).

    The same methods as :class:`dynval.lagrange.LagrangianDynamics` and the Pinocchio
    adapter, each taking (n,) or (N, n) arrays: ``M``, ``C``, ``Mdot``, ``g``, ``T``,
    ``V`` (gravity only) and ``B qd + K q`` are the lambdified (numpy) expressions of
    ``eom``; ``nonlinear_effects`` is Lagrange's equation with qdd = 0 (not C qd + g,
    so ``h = C qd + g`` stays a check); ``inverse_dynamics`` is ``eom.tau``;
    ``forward_dynamics`` solves ``M qdd = tau - h - B qd - K q``.

    Parameters
    ----------
    eom : EquationsOfMotion or dynval.Robot or str
        Anything else is passed to :func:`derive` first.
    values : dict, optional
        Parameter values overriding ``eom.values``.

    Examples
    --------
    >>> engine = SymbolicDynamics(derive("pendulum"))
    >>> round(float(engine.gravity([0.5])[0]), 6)  # m g l sin q = 9.81 sin 0.5
    4.703165
    """

    def __init__(self, eom, values=None):
        if not isinstance(eom, EquationsOfMotion):
            eom = derive(eom)
        self.eom = eom
        self.n = eom.n
        vals = dict(eom.values) | dict(values or {})
        missing = [k for k in eom.params if k not in vals]
        if missing:
            raise ParameterError(f"{eom.name}: no value for parameter(s) {', '.join(missing)}")
        self.values = {k: float(vals[k]) for k in eom.params}
        self._p = [self.values[k] for k in eom.params]

    def _fn(self, key: str):
        cache = self.eom._numeric
        if key not in cache:
            e = self.eom
            exprs = {
                "M": e.M, "C": e.C, "Mdot": e.Mdot, "g": e.g, "T": sp.Matrix([e.T]), "V": sp.Matrix([e.V_gravity]),
                "passive": e.passive, "tau": e.tau,
                "h": (e.tau - e.passive).xreplace({x: 0 for x in e.qdd}),
            }[key]
            args = [*e.q, *e.qd, *e.qdd, *e.params.values()]
            cache[key] = (exprs.shape, sp.lambdify(args, list(exprs), modules="numpy", cse=True))
        return cache[key]

    def _eval(self, key: str, q, qd=None, qdd=None, scalar=False):
        arrays = {"q": q} | ({} if qd is None else {"qd": qd}) | ({} if qdd is None else {"qdd": qdd})
        rows, single = batch(self.n, **arrays)
        N = rows[0].shape[0]
        zeros = np.zeros((N, self.n))
        qv, qdv, qddv = rows[0], rows[1] if qd is not None else zeros, rows[2] if qdd is not None else zeros
        shape, f = self._fn(key)
        with np.errstate(all="ignore"):
            out = f(*qv.T, *qdv.T, *qddv.T, *self._p)
        a = np.stack([np.broadcast_to(np.asarray(o, dtype=float), (N,)) for o in out], axis=-1)
        if scalar:
            a = a.reshape(N)
        elif key in ("M", "C", "Mdot"):
            a = a.reshape(N, *shape)
        else:
            a = a.reshape(N, shape[0])
        return unbatch(a, single)

    def mass_matrix(self, q):
        """M(q): q (n,) or (N, n) -> (n, n) or (N, n, n), kg m^2 (revolute) / kg (prismatic)."""
        return self._eval("M", q)

    def coriolis_matrix(self, q, qd):
        """C(q, qd) -> (n, n) or (N, n, n), kg m^2/s: the Christoffel C of the symbolic M."""
        return self._eval("C", q, qd)

    def mass_matrix_derivative(self, q, qd):
        """dM/dt(q, qd) -> (n, n) or (N, n, n), kg m^2/s: ``sum_k dM/dq_k qd_k``, symbolic."""
        return self._eval("Mdot", q, qd)

    def gravity(self, q):
        """g(q) = dV_gravity/dq -> (n,) or (N, n), N m or N (gravity only)."""
        return self._eval("g", q)

    def nonlinear_effects(self, q, qd):
        """h(q, qd) -> (n,) or (N, n), N m or N: Lagrange's equation at qdd = 0 without B qd + K q."""
        return self._eval("h", q, qd)

    def inverse_dynamics(self, q, qd, qdd):
        """tau(q, qd, qdd) -> (n,) or (N, n), N m or N: ``eom.tau`` = M qdd + C qd + g + B qd + K q."""
        return self._eval("tau", q, qd, qdd)

    def forward_dynamics(self, q, qd, tau):
        """qdd(q, qd, tau) -> (n,) or (N, n), rad/s^2 or m/s^2: M^{-1} (tau - h - B qd - K q), batched solve."""
        (q, qd, tau), single = batch(self.n, q=q, qd=qd, tau=tau)
        M = self._eval("M", q)
        rhs = tau - self._eval("h", q, qd) - self._eval("passive", q, qd)
        try:
            qdd = np.linalg.solve(M, rhs[..., None])[..., 0]
        except np.linalg.LinAlgError:
            raise DynvalError(f"{self.eom.name}: mass matrix is singular, forward dynamics undefined") from None
        return unbatch(qdd, single)

    def kinetic_energy(self, q, qd):
        """T(q, qd) -> float or (N,), J."""
        return self._eval("T", q, qd, scalar=True)

    def potential_energy(self, q):
        """V_gravity(q) -> float or (N,), J (springs are in passive_forces, as on the other engines)."""
        return self._eval("V", q, scalar=True)

    def passive_forces(self, q, qd):
        """B qd + K q -> (n,) or (N, n), N m or N: joint damping and catalogue springs."""
        return self._eval("passive", q, qd)


# --------------------------------------------------------------------------- printing


def _display(expr):
    """Long rationals (from irrational rotations) as 15-digit Floats, for printing only."""
    big = {r: sp.Float(r, 15) for r in expr.atoms(sp.Rational) if r.q > 10**6 or abs(r.p) > 10**9}
    return expr.xreplace(big) if big else expr


def _names(eom) -> dict:
    out = {}
    for i in range(eom.n):
        out[eom.qd[i]] = rf"\dot{{q}}_{{{i + 1}}}"
        out[eom.qdd[i]] = rf"\ddot{{q}}_{{{i + 1}}}"
        out[eom.tau_symbols[i]] = rf"\tau_{{{i + 1}}}"
    return out


def state_space(eom) -> dict:
    """The state-space form of a 1-DOF model (lecture Eq 2.9 and 2.12-2.15).

    Returns
    -------
    dict
        ``x`` (q1, qd1), ``xdot`` (the right-hand side, with tau1 = p u1 when the
        catalogue gives an input gain p), ``input`` (tau1 or u1) and, when the system
        is linear in (x, input), ``A`` (2, 2) and ``B`` (2, 1) with ``xdot = A x + B input``.
    """
    if eom.n != 1:
        raise UnsupportedModelError(f"{eom.name}: the state-space form is printed for 1 DOF only, not {eom.n}")
    q, qd, qdd, tau = eom.q[0], eom.qd[0], eom.qdd[0], eom.tau_symbols[0]
    m = eom.M[0, 0]
    rest = sp.expand(eom.tau[0] - m * qdd)
    gain = eom.input_gain[0]
    u = tau if gain == 1 else sp.Symbol("u1")
    acc = sp.factor_terms(sp.expand((gain * u - rest) / m))
    x = sp.Matrix([q, qd])
    xdot = sp.Matrix([qd, acc])
    out = {"x": x, "xdot": xdot, "input": u, "tau": gain * u}
    A, B = xdot.jacobian(x), xdot.jacobian([u])
    if not (A.has(q, qd, u) or B.has(q, qd, u)):
        out["A"], out["B"] = A.applyfunc(sp.factor_terms), B.applyfunc(sp.factor_terms)
    return out


def render(eom, latex: bool = False) -> str:
    """The derivation as text, step by step, as the lecture writes Example 1 (Eq 2.4-2.9).

    Each step (kinetic energy, potential energy, Lagrangian, Lagrange's equation) gives
    its expressions, then the equations of motion, their matrix form and, for one DOF,
    the state-space form. ``latex=True`` writes the expressions in LaTeX (one
    equation per line, headings as ``%`` comments).
    """
    names = _names(eom)

    def fx(e):
        e = _display(e)
        if latex:
            return sp.latex(e, symbol_names=names)
        if isinstance(e, sp.MatrixBase):
            return sp.sstr(e.tolist(), full_prec=False)
        return sp.sstr(e, full_prec=False)

    def sym(s):
        return sp.latex(s, symbol_names=names) if latex else str(s)

    head = "% " if latex else ""
    eq = (lambda lhs, rhs: f"{lhs} = {rhs}") if latex else (lambda lhs, rhs: f"  {lhs} = {rhs}")
    n = eom.n
    lines = [f"{head}Equations of motion of {eom.name}" + (f": {eom.summary}" if eom.summary else "")]
    if eom.source:
        lines.append(f"{head}source: {eom.source}")
    coords = ", ".join(f"q{i + 1}: joint {j!r} ({t}, {'m' if t == 'prismatic' else 'rad'})"
                       for i, (j, t) in enumerate(zip(eom.joint_names, eom.joint_types)))
    lines.append(f"{head}coordinates: {coords}; velocities qd_i, accelerations qdd_i, joint forces tau_i")
    if eom.params:
        lines.append(f"{head}parameters: " + ", ".join(
            f"{k}" + (f" [{eom.units[k]}]" if eom.units.get(k) else "") for k in eom.params))
    dL = r"\frac{\partial L}{\partial %s}" if latex else "dL/d%s"
    ddt = r"\frac{d}{dt} \frac{\partial L}{\partial %s}" if latex else "d/dt dL/d%s"
    lines += ["", f"{head}Step 1. Kinetic energy (Eq 2.1, 2.4): T = sum 1/2 m v_c^T v_c + 1/2 w^T I w",
              eq("T", fx(eom.T)),
              "", f"{head}Step 2. Potential energy (Eq 2.5): V = -sum m g^T p_c" + (" + sum 1/2 k q^2" if eom.V_spring != 0 else "")]
    if eom.V_spring != 0:
        lines += [eq(r"V_{\mathrm{gravity}}" if latex else "V_gravity", fx(eom.V_gravity)),
                  eq(r"V_{\mathrm{spring}}" if latex else "V_spring", fx(eom.V_spring))]
    lines += [eq("V", fx(eom.V)),
              "", f"{head}Step 3. Lagrangian (Eq 2.2, 2.6)", eq("L = T - V" if not latex else "L", fx(eom.L)),
              "", f"{head}Step 4. Lagrange's equation (Eq 2.3, 2.7): d/dt dL/dqd_i - dL/dq_i = tau_i"
              + (" + Q_i, Q_i = -b_i qd_i the damping (non-conservative)" if any(x != 0 for x in eom.Q) else "")]
    for i in range(n):
        lines += [eq(dL % sym(eom.qd[i]), fx(eom.dL_dqd[i])), eq(ddt % sym(eom.qd[i]), fx(eom.ddt_dL_dqd[i])),
                  eq(dL % sym(eom.q[i]), fx(eom.dL_dq[i]))]
        if eom.Q[i] != 0:
            lines.append(eq(f"Q_{{{i + 1}}}" if latex else f"Q{i + 1}", fx(eom.Q[i])))
    lines += ["", f"{head}Equations of motion (Eq 2.8)"]
    lines += [eq(fx(eom.tau[i]), sym(eom.tau_symbols[i])) for i in range(n)]
    passive = any(x != 0 for x in eom.passive)
    lines += ["", f"{head}Matrix form: M(q) qdd + C(q, qd) qd + g(q)" + (" + B qd + K q" if passive else "") + " = tau"]
    for i in range(n):
        for j in range(n):
            lines.append(eq(f"M_{{{i + 1}{j + 1}}}" if latex else f"M[{i + 1},{j + 1}]", fx(eom.M[i, j])))
    for i in range(n):
        for j in range(n):
            lines.append(eq(f"C_{{{i + 1}{j + 1}}}" if latex else f"C[{i + 1},{j + 1}]", fx(eom.C[i, j])))
    for i in range(n):
        lines.append(eq(f"g_{{{i + 1}}}" if latex else f"g[{i + 1}]", fx(eom.g[i])))
    if passive:
        for i in range(n):
            lines.append(eq(rf"(B \dot{{q}} + K q)_{{{i + 1}}}" if latex else f"(B qd + K q)[{i + 1}]",
                            fx(eom.passive[i])))
    if n == 1:
        ss = state_space(eom)
        x1, x2 = (sym(v) for v in ss["x"])
        lines += ["", f"{head}State space (Eq 2.9), x = ({x1}, {x2})" + (
            f", {sym(eom.tau_symbols[0])} = {fx(ss['tau'])}" if ss["input"] != eom.tau_symbols[0] else "")]
        lines += [eq(r"\frac{d}{dt} " + x1 if latex else f"d/dt {x1}", fx(ss["xdot"][0])),
                  eq(r"\frac{d}{dt} " + x2 if latex else f"d/dt {x2}", fx(ss["xdot"][1]))]
        if "A" in ss:
            lines += [f"{head}linear (Eq 2.15): d/dt x = A x + B {sym(ss['input'])}",
                      eq("A", fx(ss["A"])), eq("B", fx(ss["B"]))]
    return "\n".join(lines) + "\n"
