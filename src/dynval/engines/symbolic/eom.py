"""The result of a derivation: :class:`EquationsOfMotion`, the lecture's four steps as SymPy objects.

One record per robot holds every intermediate of chapter 2 of the lecture notes
(Perez-Cisneros, *Dynamics for Robotic Manipulators*, 2005): the energies T and V
(Eq 2.4, 2.5), the Lagrangian (Eq 2.6), the terms of Lagrange's equation (Eq 2.7), the
joint forces (Eq 2.8), and the matrix form ``M qdd + C qd + g + B qd + K q = tau`` read
off them (C from the Christoffel symbols of M: Kelly, Santibanez & Loria 2005, ch. 3;
Spong et al. 2006, Eq 7.50). :meth:`EquationsOfMotion.substitute` puts numbers in.
The record is built by :func:`dynval.engines.symbolic.derive`.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import sympy as sp

from ...errors import ParameterError
from ...foundation.inputs import exact_number
from .exact import number
from .ring import factor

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
        The parameters' values (SI), used by :class:`~dynval.engines.symbolic.engine.SymbolicDynamics`.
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

    def substitute(self, values: dict) -> EquationsOfMotion:
        """A copy with some parameters replaced by numbers, e.g. ``{"phi": 0}``; text is
        taken exactly (``"0.3" -> 3/10``). Unknown names or non-numbers raise
        :class:`~dynval.errors.ParameterError`."""
        sub = {}
        for key, raw in values.items():
            if key not in self.params:
                raise ParameterError(f"{self.name!r} has no symbolic parameter {key!r}; "
                                     f"parameters: {', '.join(self.params) or '(none)'}")
            if isinstance(raw, str):  # bounded before SymPy sees it: 1e-99999 would be a 100k-digit rational
                exact = exact_number(raw, f"parameter {key!r}")
                num = sp.Rational(exact.numerator, exact.denominator)
            else:
                try:
                    num = number(raw)
                except (TypeError, ValueError):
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
    return factor(sp.expand(expr)) if expr.is_Add or expr.is_Mul else expr
