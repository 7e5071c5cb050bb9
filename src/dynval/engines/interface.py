"""The engine interface: what every dynamics engine of dynval answers, written down once.

Three engines implement it: the Pinocchio adapter (:mod:`dynval.engines.pinocchio`,
the reference), the hand-written Euler-Lagrange engine (:mod:`dynval.engines.lagrange`) and
the SymPy-derived closed form (:mod:`dynval.symbolic`). :func:`dynval.validate`
compares a *candidate* engine with a *reference* engine through this interface only;
:mod:`dynval.sim.statespace` builds x' = f(x, u) and its linearisation through it too.

Coordinates. ``q`` has ``nq`` entries, ``qd``, ``qdd`` and ``tau`` have ``nv``
(Pinocchio's v and a; Featherstone's q-dot, q-ddot). For a fixed-base tree of
revolute, continuous and prismatic joints nq = nv: one angle (rad) or displacement
(m) per joint, in ``joint_names`` order. A floating base makes nq = nv + 1 (a unit
quaternion in q, the base twist in qd), so every method states which size it takes.

Shapes. Every method takes one state, ``q`` (nq,) and ``qd``/``qdd``/``tau`` (nv,),
or a batch with a leading axis N, and returns the matching shape: a matrix
(nv, nv) or (N, nv, nv), a vector (nv,) or (N, nv), a scalar float or (N,). An
empty batch (0, nq) gives (0, nv, nv), (0, nv) or (0,).

The equations (lecture notes ch. 2, Eq 2.3 written in matrix form; Featherstone,
*Rigid Body Dynamics Algorithms*, 2008, Eq 1.1 with H = M and C-vector = h)::

    tau = M(q) qdd + C(q, qd) qd + g(q) + B qd + K q
    h   = C(q, qd) qd + g(q)                         (the bias force, Pinocchio's nle)
    Mdot = C + C^T                                   (C from the Christoffel symbols of M)

with B the joint damping and K the joint springs (rest at q = 0), the *passive
terms*, kept apart from the rigid-body terms on every engine.

Per-state sharing. Most quantities of one state share its kinematics and Jacobians.
:meth:`Dynamics.terms` asks for several quantities of one batch of states at once,
so that an engine can compute what they share once per batch, not once per method;
:func:`terms_by_methods` is the plain implementation that calls the methods one by
one (the Pinocchio adapter and the symbolic engine use it; the Lagrangian engine
shares its kinematics, Jacobians and dM/dq).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from ..errors import ParameterError
from ..foundation.inputs import batch_state, unbatch

#: the quantities :meth:`Dynamics.terms` can return, by report name, with their equation
QUANTITIES = {
    "M": "M(q), joint-space inertia matrix (armature included), kg m^2 or kg",
    "C": "C(q, qd), Coriolis matrix with Mdot = C + C^T, kg m^2/s",
    "Mdot": "dM/dt along the motion, kg m^2/s",
    "C qd": "C(q, qd) qd, Coriolis and centrifugal force, N m or N",
    "g": "g(q) = dV/dq, gravity force, N m or N",
    "h": "h = C qd + g, bias force, N m or N",
    "tau": "tau = M qdd + h + B qd + K q, inverse dynamics, N m or N",
    "qdd": "qdd = M^-1 (tau - h - B qd - K q), forward dynamics, rad/s^2 or m/s^2",
    "T": "T = 1/2 qd^T M qd, kinetic energy (from body velocities), J",
    "V": "V(q), gravitational potential energy (springs excluded), J",
    "B qd + K q": "joint damping and spring forces, N m or N",
}


@runtime_checkable
class Dynamics(Protocol):
    """A rigid-body dynamics engine for one robot.

    Attributes
    ----------
    name : str
        Short name used in reports ("pinocchio", "lagrangian", "symbolic", ...).
    nq, nv : int
        Sizes of q and of qd (= qdd = tau).
    joint_names : tuple of str
        One name per velocity coordinate, in dynval's order (a floating base's six first:
        base_vx, base_vy, base_vz, base_wx, base_wy, base_wz).
    damping : ndarray (nv,)
        Joint damping B (diagonal), N m s/rad or N s/m, as this engine read it.
    stiffness : ndarray (nv,)
        Joint spring stiffness K (diagonal), N m/rad or N/m, rest position q = 0.
    quantities : tuple of str, optional
        The keys of :data:`QUANTITIES` this engine computes, when not all (MuJoCo has no C or Mdot); read it
        with :func:`provided`. The methods of an absent quantity raise UnsupportedModelError.
    """

    name: str
    nq: int
    nv: int
    joint_names: tuple
    damping: np.ndarray
    stiffness: np.ndarray

    def mass_matrix(self, q):
        """M(q), (nv, nv) or (N, nv, nv), kg m^2 (revolute) or kg (prismatic); armature included."""

    def coriolis_matrix(self, q, qd):
        """C(q, qd), (nv, nv) or (N, nv, nv), kg m^2/s; C qd is the Coriolis and centrifugal force
        and Mdot = C + C^T with this engine's :meth:`mass_matrix_derivative`."""

    def mass_matrix_derivative(self, q, qd):
        """Mdot = dM/dt along the motion through q with velocity qd, (nv, nv) or (N, nv, nv), kg m^2/s."""

    def gravity(self, q):
        """g(q) = dV/dq, (nv,) or (N, nv), N m or N; gravity only (springs are passive terms)."""

    def gravity_jacobian(self, q):
        """dg/dq, the Hessian of V, (nv, nv) or (N, nv, nv) with ``[j, l] = dg_j/dq_l``, N m/rad or N/m."""

    def nonlinear_effects(self, q, qd):
        """h(q, qd) = C qd + g, (nv,) or (N, nv), N m or N (no passive terms)."""

    def inverse_dynamics(self, q, qd, qdd):
        """tau = M qdd + C qd + g + B qd + K q, (nv,) or (N, nv), N m or N."""

    def forward_dynamics(self, q, qd, tau):
        """qdd = M^-1 (tau - C qd - g - B qd - K q), (nv,) or (N, nv), rad/s^2 or m/s^2."""

    def kinetic_energy(self, q, qd):
        """T(q, qd) = 1/2 qd^T M qd, float or (N,), J."""

    def potential_energy(self, q):
        """V(q), the gravitational potential, float or (N,), J (springs excluded)."""

    def passive_forces(self, q, qd):
        """B qd + K q, (nv,) or (N, nv), N m or N."""

    def integrate(self, q, v):
        """q (+) v, (nq,) or (N, nq): the configuration reached from q moving with velocity v (nv) for 1 s;
        q + v for joints, ``pose exp(v)`` for a floating base (Pinocchio's pin.integrate)."""

    def terms(self, q, qd, qdd, tau, quantities=tuple(QUANTITIES)) -> dict:
        """The named ``quantities`` (keys of :data:`QUANTITIES`) on one batch of states, (N, ...) each.

        ``q`` (N, nq); ``qd``, ``qdd``, ``tau`` (N, nv). ``tau`` feeds forward dynamics ("qdd"),
        ``qdd`` feeds inverse dynamics ("tau").
        """


def provided(engine) -> tuple:
    """The keys of :data:`QUANTITIES` that ``engine`` computes: its ``quantities`` attribute, else all of them.

    >>> class Partial:
    ...     quantities = ("M", "g")
    >>> provided(Partial()), len(provided(object())) == len(QUANTITIES)
    (('M', 'g'), True)
    """
    return tuple(getattr(engine, "quantities", QUANTITIES))


def joint_passive_forces(engine, q, qd):
    """``B qd + K q`` of an engine whose ``damping`` and ``stiffness`` (nv,) are per velocity coordinate, with
    the springs at rest at q = 0, (nv,) or (N, nv), N m or N. A floating base has no spring (its six stiffness
    entries are 0), so q's last nv entries serve as the springs' argument: the joints' coordinates line up."""
    (q, qd), single = batch_state(engine.nq, engine.nv, q=q, qd=qd)
    return unbatch(joint_passive_rows(engine, q, qd), single)


def joint_passive_rows(engine, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """:func:`joint_passive_forces` of checked (N, nq), (N, nv) arrays (an engine's method that has checked them
    already), (N, nv)."""
    return qd * engine.damping + q[:, engine.nq - engine.nv:] * engine.stiffness


def check_quantities(quantities) -> tuple:
    """The quantity names as a tuple, or a one-line ParameterError naming an unknown one."""
    for quantity in quantities:
        if quantity not in QUANTITIES:
            raise ParameterError(f"unknown quantity {quantity!r}; expected one of {', '.join(QUANTITIES)}")
    return tuple(quantities)


def terms_by_methods(engine: Dynamics, q, qd, qdd, tau, quantities=tuple(QUANTITIES)) -> dict:
    """:meth:`Dynamics.terms` by calling the engine's methods one by one.

    "C qd" is formed from "C" when both are asked for (C is computed once).

    >>> import dynval
    >>> pend = dynval.load("pendulum").pinocchio
    >>> t = terms_by_methods(pend, [[0.5]], [[1.0]], [[0.0]], [[0.0]], ("M", "g"))
    >>> round(float(t["M"][0, 0, 0]), 12), round(float(t["g"][0, 0]), 6)   # m l^2; m g l sin q
    (1.0, 4.703165)
    """
    methods = {
        "M": lambda: engine.mass_matrix(q),
        "C": lambda: engine.coriolis_matrix(q, qd),
        "Mdot": lambda: engine.mass_matrix_derivative(q, qd),
        "g": lambda: engine.gravity(q),
        "h": lambda: engine.nonlinear_effects(q, qd),
        "tau": lambda: engine.inverse_dynamics(q, qd, qdd),
        "qdd": lambda: engine.forward_dynamics(q, qd, tau),
        "T": lambda: engine.kinetic_energy(q, qd),
        "V": lambda: engine.potential_energy(q),
        "B qd + K q": lambda: engine.passive_forces(q, qd),
    }
    out = {}
    for quantity in check_quantities(quantities):
        if quantity == "C qd":
            C = out["C"] if "C" in out else engine.coriolis_matrix(q, qd)
            out[quantity] = np.einsum("nij,nj->ni", C, np.asarray(qd, dtype=float))
        else:
            out[quantity] = np.asarray(methods[quantity]())
    return out
