"""``SymbolicDynamics``: the derived equations of motion as a numeric engine (a third implementation).

:class:`SymbolicDynamics` implements :class:`dynval.engines.interface.Dynamics` by evaluating the
expressions of an :class:`~dynval.engines.symbolic.eom.EquationsOfMotion`, lambdified with numpy
(``sympy.lambdify(..., cse=True)``), parameter values put in; ``forward_dynamics`` solves
``M qdd = tau - h - B qd - K q`` (lecture notes Eq 2.8 in matrix form) with numpy. It uses
neither of the other two engines, so :func:`dynval.validate` can cross-check them with it.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from ...errors import DynvalError, ParameterError
from ...foundation.inputs import batch, unbatch
from ..interface import QUANTITIES, terms_by_methods
from .derive import derive
from .eom import EquationsOfMotion

#: the lambdified quantities that are (n, n) matrices per state
_MATRICES = ("M", "C", "Mdot", "dg")


class SymbolicDynamics:
    """The derived model as a batched numeric engine, :class:`dynval.engines.interface.Dynamics`.

    Shapes as in :mod:`dynval.engines.interface`: one state (n,) or a batch (N, n) in, (n, n) or
    (N, n, n), (n,) or (N, n), float or (N,) out; an empty batch (0, n) gives (0, n, n),
    (0, n) or (0,). ``nonlinear_effects`` is Lagrange's equation with qdd = 0 (not
    C qd + g, so ``h = C qd + g`` stays a check); ``inverse_dynamics`` is ``eom.tau``.

    Parameters
    ----------
    eom : EquationsOfMotion or dynval.Robot or str
        Anything else is passed to :func:`~dynval.engines.symbolic.derive` first.
    values : dict, optional
        Parameter values (SI units) overriding ``eom.values``.

    Attributes
    ----------
    name : str
        ``"symbolic"``, the engine's name in reports.
    eom : EquationsOfMotion
    n, nq, nv : int
        Number of joints (= entries of q, qd, qdd, tau); ``joint_names`` their names.
    values : dict[str, float]
        The parameter values used.
    damping : ndarray (n,)
        Joint damping B, N m s/rad or N s/m: ``d (B qd)_i / d qd_i`` of ``eom.B_qd``.
    stiffness : ndarray (n,)
        Joint spring stiffness K, N m/rad or N/m: ``d (K q)_i / d q_i`` of ``eom.K_q``.

    Examples
    --------
    >>> engine = SymbolicDynamics(derive("pendulum"))
    >>> round(float(engine.gravity([0.5])[0]), 6)  # m g l sin q = 9.81 sin 0.5
    4.703165
    >>> engine.name, round(float(engine.gravity_jacobian([0.0])[0, 0]), 6)  # dg/dq = m g l cos 0
    ('symbolic', 9.81)
    """

    name = "symbolic"

    def __init__(self, eom, values=None):
        if not isinstance(eom, EquationsOfMotion):
            eom = derive(eom)
        self.eom = eom
        self.n = self.nq = self.nv = eom.n
        self.joint_names = tuple(eom.joint_names)
        vals = dict(eom.values) | dict(values or {})
        missing = [k for k in eom.params if k not in vals]
        if missing:
            raise ParameterError(f"{eom.name}: no value for parameter(s) {', '.join(missing)}")
        self.values = {k: float(vals[k]) for k in eom.params}
        self._p = [self.values[k] for k in eom.params]
        numbers = {eom.params[k]: v for k, v in self.values.items()}
        self.damping = np.array([float(sp.diff(eom.B_qd[i], eom.qd[i]).xreplace(numbers)) for i in range(self.n)])
        self.stiffness = np.array([float(sp.diff(eom.K_q[i], eom.q[i]).xreplace(numbers)) for i in range(self.n)])

    def _fn(self, key: str):
        cache = self.eom._numeric
        if key not in cache:
            e = self.eom
            exprs = {
                "M": lambda: e.M, "C": lambda: e.C, "Mdot": lambda: e.Mdot, "g": lambda: e.g,
                "dg": lambda: e.g.jacobian(sp.Matrix(e.q)), "T": lambda: sp.Matrix([e.T]),
                "V": lambda: sp.Matrix([e.V_gravity]), "passive": lambda: e.passive, "tau": lambda: e.tau,
                "h": lambda: (e.tau - e.passive).xreplace({x: 0 for x in e.qdd}),
            }[key]()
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
        elif key in _MATRICES:
            a = a.reshape(N, *shape)
        else:
            a = a.reshape(N, shape[0])
        return unbatch(a, single)

    def mass_matrix(self, q):
        """M(q), the joint-space inertia matrix (armature included).

        Parameters
        ----------
        q : array_like (n,) or (N, n)
            Joint positions, rad or m.

        Returns
        -------
        ndarray (n, n) or (N, n, n)
            kg m^2 (revolute) or kg (prismatic).
        """
        return self._eval("M", q)

    def coriolis_matrix(self, q, qd):
        """C(q, qd), the Christoffel C of the symbolic M (``Mdot = C + C^T``).

        Parameters
        ----------
        q, qd : array_like (n,) or (N, n)
            Joint positions (rad or m) and velocities (rad/s or m/s).

        Returns
        -------
        ndarray (n, n) or (N, n, n)
            kg m^2/s.
        """
        return self._eval("C", q, qd)

    def mass_matrix_derivative(self, q, qd):
        """dM/dt(q, qd) = ``sum_k dM/dq_k qd_k``, symbolic.

        Parameters
        ----------
        q, qd : array_like (n,) or (N, n)
            Joint positions (rad or m) and velocities (rad/s or m/s).

        Returns
        -------
        ndarray (n, n) or (N, n, n)
            kg m^2/s.
        """
        return self._eval("Mdot", q, qd)

    def gravity(self, q):
        """g(q) = dV_gravity/dq, gravity only (springs are in :meth:`passive_forces`).

        Parameters
        ----------
        q : array_like (n,) or (N, n)
            Joint positions, rad or m.

        Returns
        -------
        ndarray (n,) or (N, n)
            N m or N.
        """
        return self._eval("g", q)

    def gravity_jacobian(self, q):
        """dg/dq, the Hessian of V_gravity: the symbolic Jacobian of ``eom.g``, lambdified.

        Parameters
        ----------
        q : array_like (n,) or (N, n)
            Joint positions, rad or m.

        Returns
        -------
        ndarray (n, n) or (N, n, n)
            ``[j, l] = dg_j/dq_l``, N m/rad or N/m (mixed units for mixed joint types).
        """
        return self._eval("dg", q)

    def nonlinear_effects(self, q, qd):
        """h(q, qd) = C qd + g, as Lagrange's equation at qdd = 0 without B qd + K q.

        Parameters
        ----------
        q, qd : array_like (n,) or (N, n)
            Joint positions (rad or m) and velocities (rad/s or m/s).

        Returns
        -------
        ndarray (n,) or (N, n)
            N m or N.
        """
        return self._eval("h", q, qd)

    def inverse_dynamics(self, q, qd, qdd):
        """tau(q, qd, qdd) = ``eom.tau`` = M qdd + C qd + g + B qd + K q.

        Parameters
        ----------
        q, qd, qdd : array_like (n,) or (N, n)
            Joint positions (rad or m), velocities (rad/s or m/s), accelerations (rad/s^2 or m/s^2).

        Returns
        -------
        ndarray (n,) or (N, n)
            Joint forces, N m or N.
        """
        return self._eval("tau", q, qd, qdd)

    def forward_dynamics(self, q, qd, tau):
        """qdd(q, qd, tau) = M^-1 (tau - h - B qd - K q), a batched linear solve.

        Parameters
        ----------
        q, qd : array_like (n,) or (N, n)
            Joint positions (rad or m) and velocities (rad/s or m/s).
        tau : array_like (n,) or (N, n)
            Joint forces, N m or N.

        Returns
        -------
        ndarray (n,) or (N, n)
            Joint accelerations, rad/s^2 or m/s^2.

        Raises
        ------
        dynval.errors.DynvalError
            A singular mass matrix.
        """
        (q, qd, tau), single = batch(self.n, q=q, qd=qd, tau=tau)
        M = self._eval("M", q)
        rhs = tau - self._eval("h", q, qd) - self._eval("passive", q, qd)
        try:
            qdd = np.linalg.solve(M, rhs[..., None])[..., 0]
        except np.linalg.LinAlgError:
            raise DynvalError(f"{self.eom.name}: mass matrix is singular, forward dynamics undefined") from None
        return unbatch(qdd, single)

    def kinetic_energy(self, q, qd):
        """T(q, qd), ``eom.T``.

        Parameters
        ----------
        q, qd : array_like (n,) or (N, n)
            Joint positions (rad or m) and velocities (rad/s or m/s).

        Returns
        -------
        float or ndarray (N,)
            J.
        """
        return self._eval("T", q, qd, scalar=True)

    def potential_energy(self, q):
        """V_gravity(q), ``eom.V_gravity`` (springs are in :meth:`passive_forces`, as on the other engines).

        Parameters
        ----------
        q : array_like (n,) or (N, n)
            Joint positions, rad or m.

        Returns
        -------
        float or ndarray (N,)
            J, zero at the base frame's origin.
        """
        return self._eval("V", q, scalar=True)

    def integrate(self, q, v):
        """q (+) v = q + v, (n,) or (N, n): joint coordinates form a vector space (fixed base only)."""
        (q, v), single = batch(self.n, q=q, v=v)
        return unbatch(q + v, single)

    def passive_forces(self, q, qd):
        """B qd + K q: joint damping and catalogue springs, ``eom.passive``.

        Parameters
        ----------
        q, qd : array_like (n,) or (N, n)
            Joint positions (rad or m) and velocities (rad/s or m/s).

        Returns
        -------
        ndarray (n,) or (N, n)
            N m or N.
        """
        return self._eval("passive", q, qd)

    def terms(self, q, qd, qdd, tau, quantities=tuple(QUANTITIES)) -> dict:
        """:meth:`dynval.engines.interface.Dynamics.terms` by :func:`dynval.engines.interface.terms_by_methods`:
        ``q``, ``qd``,
        ``qdd``, ``tau`` (N, n) in (``qdd`` feeds "tau", ``tau`` feeds "qdd"), {quantity: (N, ...)} out, for
        the keys of :data:`dynval.engines.interface.QUANTITIES` in ``quantities``, in the units given there."""
        return terms_by_methods(self, q, qd, qdd, tau, quantities)
