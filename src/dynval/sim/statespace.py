"""State-space form of a robot's equations of motion and its linearization
(lecture notes section 2.0.2, Eq 2.9-2.16).

The state is x = (q, qd), shape (2n,): joint coordinates (rad or m) first, then joint
velocities (rad/s or m/s). The input is u, shape (n,), with the joint force
tau = p u (N m or N), p = ``robot.input_gain``. From either engine,

    xdot = f(x, u) = [ qd ; M(q)^-1 (p u - C(q, qd) qd - g(q) - B qd - K q) ]

with the engine's passive terms, joint damping B (``engine.damping``, read from the URDF)
and the catalogue springs K (``engine.stiffness``, rest at q = 0); this is Eq 2.12-2.14
for the damper-spring-mass system and Eq 2.9 for lecture Example 1. The engines are
reached through the interface :class:`dynval.engines.interface.Dynamics` only, as
``robot.pinocchio`` and ``robot.lagrangian``.

:func:`linearize` gives (A, B, C, D) at an equilibrium (Eq 2.15-2.16), with C = I
(every state is an output, as in Algorithm 2.1) and D = 0; dg/dq is each engine's own
analytic :meth:`~dynval.engines.interface.Dynamics.gravity_jacobian`. The experiments on this
model live beside it: :func:`dynval.sim.step_response.step_response` (Algorithm 2.1,
Fig 2.3) and :func:`dynval.sim.simulation.simulate` (both engines, energy account).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .. import tolerances as tol
from ..checks.lint import require_checkable
from ..errors import DynvalError, InputError, ParameterError, UnsupportedModelError
from ..foundation.inputs import RATE_LENGTH, batch, finite_vector, unbatch

#: the engines, by the name of the Robot attribute that holds them
ENGINES = ("pinocchio", "lagrangian")


def get_engine(robot, engine: str):
    """``robot.pinocchio`` or ``robot.lagrangian`` by name, or a one-line ParameterError; a floating base and a ball
    joint are refused (x = (q, qd) needs qd = dq/dt, which a quaternion and an angular velocity are not)."""
    if engine not in ENGINES:
        raise ParameterError(f"engine must be one of {', '.join(map(repr, ENGINES))}, got {engine!r}")
    if getattr(robot, "floating_base", False):
        raise UnsupportedModelError(f"{robot.name}: state space and simulation handle fixed bases only "
                                    "(load it with floating_base=False, or --fixed-base)")
    if robot.nq != robot.nv:
        raise UnsupportedModelError(f"{robot.name}: state space and simulation need one coordinate per joint; its ball "
                                    "joints' quaternions and angular velocities are not q and dq/dt")
    return getattr(robot, engine)


def check_engines(robot, engines, *, allow_empty: bool = False) -> tuple:
    """A sequence of engine names (not a bare string), each valid, or a one-line ParameterError; and a robot the
    engines can compute with (:func:`dynval.checks.lint.require_checkable`: what ``dynval check`` refuses, a simulation
    refuses too, before any integration; e.g. an origin of 1e300 m, whose dynamics overflow)."""
    if isinstance(engines, str) or not (allow_empty or engines):
        need = "a sequence" if allow_empty else "a non-empty sequence"
        raise ParameterError(f"engines must be {need} of {ENGINES}, got {engines!r}")
    for e in engines:
        get_engine(robot, e)
    require_checkable(robot)
    return tuple(engines)


def _vector(robot, value, name: str, size: int | None = None) -> np.ndarray:
    """One finite vector of shape (size,) (default n) for ``robot``, or a one-line InputError."""
    return finite_vector(value, name, robot.nv if size is None else size, robot.name)


# --------------------------------------------------------------------------- the model
def state_derivative(robot, x, u, engine: str = "pinocchio"):
    """xdot = f(x, u) of the nonlinear model (Eq 2.12-2.14, Eq 2.9).

    Parameters
    ----------
    robot : dynval.Robot
    x : array_like, (2n,) or (N, 2n)
        State (q, qd): rad or m, then rad/s or m/s.
    u : array_like, (n,) or (N, n)
        Input; the joint force is tau = p u (N m or N), p = ``robot.input_gain``.
    engine : {"pinocchio", "lagrangian"}

    Returns
    -------
    ndarray, (2n,) or (N, 2n)
        (qd, qdd) with qdd = M^-1 (p u - C qd - g - B qd - K q), the engine's forward dynamics.

    Examples
    --------
    >>> import dynval
    >>> smd = dynval.load("spring_mass_damper")   # m = 10 kg, k = 0.1 N/m, b = 0.5 N s/m, p = 1
    >>> state_derivative(smd, [1.0, 2.0], [3.0]).round(12).tolist()   # xdd = (p u - b xd - k x) / m
    [2.0, 0.19]
    """
    dyn = get_engine(robot, engine)
    n = robot.nv
    (xs,), single = batch(2 * n, x=x)
    (us,), single_u = batch(n, u=u)
    if single != single_u or len(xs) != len(us):
        raise InputError(f"x {np.shape(x)} and u {np.shape(u)} must both be single ((2n,), (n,)) "
                         "or batches of the same size")
    q, qd = xs[:, :n], xs[:, n:]
    qdd = dyn.forward_dynamics(q, qd, us * robot.input_gain)
    return unbatch(np.hstack([qd, qdd]), single)


def total_energy(robot, q, qd, engine: str = "pinocchio"):
    """Total mechanical energy E = T + V + 1/2 q^T K q in J (lecture Eq 2.1 plus the springs).

    Parameters
    ----------
    robot : dynval.Robot
    q, qd : array_like, (n,) or (N, n)
        rad or m; rad/s or m/s.
    engine : {"pinocchio", "lagrangian"}
        Whose kinetic energy T(q, qd) and gravitational potential V(q) to use.

    Returns
    -------
    float or ndarray (N,)
        Along any motion, dE/dt = qd^T (tau - B qd): E is constant when tau = 0 and
        B = 0, and falls at the rate qd^T B qd under damping alone.
    """
    dyn = get_engine(robot, engine)
    (qs, qds), single = batch(robot.nv, q=q, qd=qd)
    K = np.broadcast_to(np.asarray(dyn.stiffness, dtype=float), qs.shape)
    # a joint without a spring adds 0, not 0 x inf = nan, at a huge q
    with np.errstate(over="ignore", invalid="ignore"):
        spring = 0.5 * np.sum(np.where(K != 0.0, K * qs**2, 0.0), axis=1)
    E = np.asarray(dyn.kinetic_energy(qs, qds)) + np.asarray(dyn.potential_energy(qs)) + spring
    return unbatch(E, single)


def gravity_jacobian(robot, q, engine: str = "pinocchio") -> np.ndarray:
    """dg/dq, the Hessian of the gravitational potential V, (n, n) in N m/rad or N/m.

    The engine's own :meth:`~dynval.engines.interface.Dynamics.gravity_jacobian`, analytic on both sides:
    ``"lagrangian"`` from dynval's compiled core (g_j = s_j . Ic_j a0, the partials of the joint twists
    and composite inertias as for dM/dq, :mod:`dynval.engines.lagrange.composite`);
    ``"pinocchio"`` from Pinocchio's computeGeneralizedGravityDerivatives.

    Parameters
    ----------
    robot : dynval.Robot
    q : array_like, (n,)
    engine : {"pinocchio", "lagrangian"}

    Returns
    -------
    ndarray (n, n)
        ``[j, l] = dg_j/dq_l``; symmetric.

    Examples
    --------
    >>> import dynval
    >>> pend = dynval.load("pendulum")   # g(q) = m g l sin q, so dg/dq = m g l cos q
    >>> [round(float(gravity_jacobian(pend, [0.0], e)[0, 0]), 12) for e in ENGINES]
    [9.81, 9.81]
    """
    dyn = get_engine(robot, engine)
    return np.asarray(dyn.gravity_jacobian(_vector(robot, q, "q")))


def equilibrium_input(robot, q0, engine: str = "pinocchio") -> np.ndarray:
    """The constant input u0 that holds the robot at rest at q0: p u0 = g(q0) + K q0.

    Parameters
    ----------
    robot : dynval.Robot
    q0 : array_like, (n,)
        rad or m.
    engine : {"pinocchio", "lagrangian"}

    Returns
    -------
    ndarray (n,)
        u0 (N m or N per unit gain). A ParameterError if a joint with p = 0 would need a force.
    """
    dyn = get_engine(robot, engine)
    q0 = _vector(robot, q0, "q0")
    need = np.asarray(dyn.gravity(q0)) + dyn.stiffness * q0
    p = np.asarray(robot.input_gain, dtype=float)
    scale = max(1.0, float(np.max(np.abs(need))))
    stuck = (p == 0.0) & (np.abs(need) > tol.EQUILIBRIUM_RTOL * scale)
    if np.any(stuck):
        names = ", ".join(np.array(robot.joint_names)[stuck])
        raise ParameterError(f"q0 is no equilibrium: joints {names} have input gain 0 but need a holding force")
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(p == 0.0, 0.0, need / np.where(p == 0.0, 1.0, p))


class LinearModel(NamedTuple):
    """(A, B, C, D) of xdot = A dx + B du, y = C dx + D du about (x0, u0) (Eq 2.15-2.16).

    A (2n, 2n), B (2n, n), C = I (2n, 2n), D = 0 (2n, n); dx = x - x0 in rad, m, rad/s, m/s
    and du = u - u0. Unpacks as ``A, B, C, D = linearize(...)``.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray


def linearize(robot, x0=None, u0=None, engine: str = "pinocchio") -> LinearModel:
    """(A, B, C, D) of the nonlinear model at an equilibrium (x0, u0), Eq 2.15-2.16.

    At x0 = (q0, 0) with p u0 = g(q0) + K q0 the bracket of f vanishes and C(q, qd) qd is
    quadratic in qd, so the Jacobians of f are exactly

        A = [[0, I], [-M^-1 (dg/dq + K), -M^-1 B]],   B = [[0], [M^-1 diag(p)]],
        C = I,   D = 0,

    with M, g, dg/dq (:func:`gravity_jacobian`, analytic) and the passive terms B
    (``damping``) and K (``stiffness``) all from the chosen engine, M^-1 X by a linear
    solve. For the damper-spring-mass system this is
    Algorithm 2.1 (A = [[0, 1], [-k/m, -b/m]], B = [0, p/m]^T); for lecture Example 1
    it is Eq 2.9 (A = [[0, 1], [0, 0]], B = [0, 1/(m2 l2^2 cos^2 phi)]^T).

    Parameters
    ----------
    robot : dynval.Robot
    x0 : array_like (2n,), optional
        Equilibrium state (q0, qd0) with qd0 = 0; default all zeros.
    u0 : array_like (n,), optional
        Input there; default :func:`equilibrium_input` of q0. Must satisfy
        p u0 = g(q0) + K q0 to ``tolerances.EQUILIBRIUM_RTOL``.
    engine : {"pinocchio", "lagrangian"}

    Returns
    -------
    LinearModel
        A (2n, 2n) in 1/s and 1/s^2, B (2n, n), C (2n, 2n), D (2n, n).

    Examples
    --------
    >>> import dynval
    >>> A, B, C, D = linearize(dynval.load("spring_mass_damper"))
    >>> A.tolist(), B.tolist()
    ([[0.0, 1.0], [-0.01, -0.05]], [[0.0], [0.1]])
    """
    dyn = get_engine(robot, engine)
    n = robot.nv
    x0 = np.zeros(2 * n) if x0 is None else _vector(robot, x0, "x0", 2 * n)
    q0, qd0 = x0[:n], x0[n:]
    if np.any(qd0 != 0.0):
        raise ParameterError(f"x0 is no equilibrium: linearize needs qd = 0, got max |qd| = {np.max(np.abs(qd0)):.3g}")
    p = np.asarray(robot.input_gain, dtype=float)
    if u0 is None:
        u0 = equilibrium_input(robot, q0, engine)
    else:
        u0 = _vector(robot, u0, "u0")
        g, Kq = np.asarray(dyn.gravity(q0)), dyn.stiffness * q0
        residual = p * u0 - g - Kq
        scale = np.max(np.abs(np.concatenate([p * u0, g, Kq])))
        if np.max(np.abs(residual)) > tol.EQUILIBRIUM_RTOL * scale:
            raise ParameterError(
                f"u0 does not hold x0 at rest: |p u0 - g(q0) - K q0| = {np.max(np.abs(residual)):.3g} N m or N "
                "(omit u0 to use the equilibrium input)")
    A, M = _state_matrix(dyn, q0)
    B = np.zeros((2 * n, n))
    B[n:] = np.linalg.solve(M, np.diag(p))
    return LinearModel(A, B, np.eye(2 * n), np.zeros((2 * n, n)))


def _state_matrix(dyn, q0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A = [[0, I], [-M^-1 (dg/dq + K), -M^-1 B]] at (q0, qd = 0) (2n, 2n), and M(q0) (n, n)."""
    n = len(q0)
    M = np.asarray(dyn.mass_matrix(q0))
    G = np.asarray(dyn.gravity_jacobian(q0))
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    try:
        A[n:, :n] = -np.linalg.solve(M, G + np.diag(dyn.stiffness))  # the engine's passive terms K and B
        A[n:, n:] = -np.linalg.solve(M, np.diag(dyn.damping))
    except np.linalg.LinAlgError:
        raise DynvalError(f"the {dyn.name} engine's M(q0) is singular (massless subtree?): no linearisation at "
                          "q0") from None
    return A, M


def fastest_rate(robot, q0, qd0, tau, engine: str = "pinocchio") -> tuple[float, str]:
    """The fastest rate (1/s) at which the motion from (q0, qd0) under a constant ``tau`` starts to change, and
    what sets it: the largest of max|eig A(q0)| (the linearisation at q0, qd = 0, as :func:`linearize`: the
    fastest oscillation or decay), max |qd0_i| / L and sqrt(max |qdd0_i| / L), with qdd0 the forward dynamics
    at the start and L = ``inputs.RATE_LENGTH`` (1 rad or 1 m). An ODE solver's step count grows with it
    (:func:`dynval.sim.simulation.estimate_evaluations`).

    Parameters
    ----------
    robot : dynval.Robot
    q0, qd0, tau : array_like (n,)
        rad or m, rad/s or m/s, N m or N.
    engine : {"pinocchio", "lagrangian"}

    Returns
    -------
    (float, str)
        The rate in 1/s and a phrase naming its source: "the linearisation at q0", "qd0 of joint NAME",
        "tau: the initial acceleration X of joint NAME" or (inf) "qd0 or tau: the initial acceleration
        overflows float64".

    Examples
    --------
    >>> import dynval
    >>> rate, source = fastest_rate(dynval.load("pendulum"), [0.0], [0.0], [0.0])   # sqrt(g / l) = 3.13 rad/s
    >>> round(rate, 6), source
    (3.132092, 'the linearisation at q0')
    """
    dyn = get_engine(robot, engine)
    q0, qd0, tau = (_vector(robot, v, name) for v, name in ((q0, "q0"), (qd0, "qd0"), (tau, "tau")))
    names = robot.joint_names
    lam = np.linalg.eigvals(_state_matrix(dyn, q0)[0])
    try:
        with np.errstate(all="ignore"):
            qdd = np.asarray(dyn.forward_dynamics(q0, qd0, tau), dtype=float)
    except DynvalError:  # an engine that refuses its own overflow: no finite rate
        qdd = np.full(len(q0), math.inf)
    if not np.all(np.isfinite(qdd)):
        return math.inf, "qd0 or tau: the initial acceleration overflows float64"
    rates = [(float(np.max(np.abs(lam))) if lam.size else 0.0, "the linearisation at q0")]
    k = int(np.argmax(np.abs(qd0)))
    rates.append((float(abs(qd0[k])) / RATE_LENGTH, f"qd0 of joint {names[k]}"))
    k = int(np.argmax(np.abs(qdd)))
    rates.append((math.sqrt(float(abs(qdd[k])) / RATE_LENGTH), f"tau: the initial acceleration {qdd[k]:.3g} of "
                                                                 f"joint {names[k]}"))
    rate, source = max(rates, key=lambda r: r[0] if math.isfinite(r[0]) else math.inf)
    return (rate if math.isfinite(rate) else math.inf), source
