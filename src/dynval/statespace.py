"""State-space form of a robot's equations of motion, its linearization, step responses
and simulations (lecture notes section 2.0.2, Eq 2.9-2.16, Algorithm 2.1, Fig 2.3).

The state is x = (q, qd), shape (2n,): joint coordinates (rad or m) first, then joint
velocities (rad/s or m/s). The input is u, shape (n,), with the joint force
tau = p u (N m or N), p = ``robot.input_gain``. From either engine,

    xdot = f(x, u) = [ qd ; M(q)^-1 (p u - C(q, qd) qd - g(q) - B qd - K q) ]

with the joint damping B (``robot.model.damping``) and the catalogue springs K
(``robot.stiffness``, rest at q = 0); this is Eq 2.12-2.14 for the
damper-spring-mass system and Eq 2.9 for lecture Example 1. The engines are only
reached through ``robot.pinocchio`` and ``robot.lagrangian``.

:func:`linearize` gives (A, B, C, D) at an equilibrium (Eq 2.15-2.16), with C = I
(every state is an output, as in Algorithm 2.1) and D = 0. :func:`step_response`
runs the experiment of Algorithm 2.1 on the linear model (``scipy.signal.step``) and
on the nonlinear one (``scipy.integrate.solve_ivp`` with each engine's forward
dynamics). :func:`simulate` integrates the nonlinear model with both engines and
keeps the energy account E(t) = E(0) + W_in(t) - W_diss(t).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from scipy import signal
from scipy.integrate import solve_ivp

from . import tolerances as tol
from .errors import DynvalError, InputError, ParameterError
from .inputs import batch, unbatch

#: the engines, by the name of the Robot attribute that holds them
ENGINES = ("pinocchio", "lagrangian")
#: solve_ivp method: explicit Runge-Kutta 8(5,3) with a 7th-order dense output
METHOD = "DOP853"


def _engine(robot, engine: str):
    if engine not in ENGINES:
        raise ParameterError(f"engine must be one of {', '.join(map(repr, ENGINES))}, got {engine!r}")
    return getattr(robot, engine)


def _vector(robot, value, name: str, size: int | None = None) -> np.ndarray:
    """One finite vector of shape (size,) (default n), or a one-line InputError naming ``name``."""
    size = robot.nv if size is None else size
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be {size} number{'s' if size != 1 else ''}, got {value!r}") from None
    if a.shape != (size,):
        raise InputError(f"{name} must have shape ({size},) for {robot.name!r}, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name} contains NaN or inf")
    return a


#: longest horizon dynval integrates, s (a bound on run time for any input)
MAX_T_END = 1e5


def check_horizon(t_end, name: str = "t_end") -> float:
    try:
        t = float(t_end)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a positive number of seconds, got {t_end!r}") from None
    if not (math.isfinite(t) and t > 0.0):
        raise ParameterError(f"{name} must be a positive, finite number of seconds, got {t_end!r}")
    if t > MAX_T_END:
        raise ParameterError(f"{name} = {t:g} s is longer than dynval integrates ({MAX_T_END:g} s)")
    return t


def _points(points) -> int:
    if isinstance(points, bool) or not isinstance(points, (int, np.integer)) or points < 2:
        raise ParameterError(f"points must be an integer >= 2, got {points!r}")
    return int(points)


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
    dyn = _engine(robot, engine)
    n = robot.nv
    (xs,), single = batch(2 * n, x=x)
    (us,), single_u = batch(n, u=u)
    if single != single_u or len(xs) != len(us):
        raise InputError(f"x {np.shape(x)} and u {np.shape(u)} must both be single ((2n,), (n,)) or batches of the same size")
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
    dyn = _engine(robot, engine)
    (qs, qds), single = batch(robot.nv, q=q, qd=qd)
    spring = 0.5 * np.sum(robot.stiffness * qs**2, axis=1)
    E = np.asarray(dyn.kinetic_energy(qs, qds)) + np.asarray(dyn.potential_energy(qs)) + spring
    return unbatch(E, single)


def gravity_jacobian(robot, q, engine: str = "pinocchio") -> np.ndarray:
    """dg/dq, the Hessian of the gravitational potential V, (n, n) in N m/rad or N/m.

    Parameters
    ----------
    robot : dynval.Robot
    q : array_like, (n,)
    engine : {"pinocchio", "lagrangian"}
        ``"lagrangian"``: analytic, from dynval's kinematics. With g_j = -sum_k m_k g0^T Jv[k, j]
        (Spong et al. Eq 7.56) and the Jacobian-column rates already used for dM/dq
        (:mod:`dynval.lagrange.mass_matrix`): dJv[k, j]/dq_l = z_l x Jv[k, j] when l supports j
        and is revolute; z_j x Jv[k, l] when revolute j strictly supports l; else 0.
        ``"pinocchio"``: the 5-point central difference of Pinocchio's g(q),
        (-g(q+2h) + 8 g(q+h) - 8 g(q-h) + g(q-2h)) / (12 h), h = ``tolerances.LINEARIZE_FD_STEP``
        (1e-3 rad or m); truncation ~ h^4/30 |g^(5)| plus rounding ~ 1.5 eps |g|/h, tested
        to ``tolerances.LINEARIZE_FD_RTOL`` against closed forms and the analytic side.

    Examples
    --------
    >>> import dynval
    >>> pend = dynval.load("pendulum")   # g(q) = m g l sin q, so dg/dq = m g l cos q
    >>> round(float(gravity_jacobian(pend, [0.0], "lagrangian")[0, 0]), 12)
    9.81
    """
    dyn = _engine(robot, engine)
    q = _vector(robot, q, "q")
    n = robot.nv
    if engine == "lagrangian":
        from .lagrange.gravity import gravity_jacobian as analytic

        return analytic(robot.model, q[None], np.asarray(robot.gravity, dtype=float))[0]
    h = tol.LINEARIZE_FD_STEP
    E = np.eye(n)
    Q = np.concatenate([q + c * h * E for c in (2.0, 1.0, -1.0, -2.0)])  # (4n, n)
    g2, g1, gm1, gm2 = np.split(np.asarray(dyn.gravity(Q)), 4)
    return ((-g2 + 8.0 * g1 - 8.0 * gm1 + gm2) / (12.0 * h)).T  # [j, l] = dg_j / dq_l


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
    dyn = _engine(robot, engine)
    q0 = _vector(robot, q0, "q0")
    need = np.asarray(dyn.gravity(q0)) + robot.stiffness * q0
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

    with M, g from the chosen engine (M^-1 X by a linear solve) and dg/dq from
    :func:`gravity_jacobian` (analytic on the Lagrangian side, a 5-point difference of
    Pinocchio's g on Pinocchio's). For the damper-spring-mass system this is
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
    dyn = _engine(robot, engine)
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
        g, Kq = np.asarray(dyn.gravity(q0)), robot.stiffness * q0
        residual = p * u0 - g - Kq
        scale = np.max(np.abs(np.concatenate([p * u0, g, Kq])))
        if np.max(np.abs(residual)) > tol.EQUILIBRIUM_RTOL * scale:
            raise ParameterError(
                f"u0 does not hold x0 at rest: |p u0 - g(q0) - K q0| = {np.max(np.abs(residual)):.3g} N m or N "
                "(omit u0 to use the equilibrium input)")
    M = np.asarray(dyn.mass_matrix(q0))
    G = gravity_jacobian(robot, q0, engine)
    stiff = G + np.diag(robot.stiffness)
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -np.linalg.solve(M, stiff)
    A[n:, n:] = -np.linalg.solve(M, np.diag(dyn.damping))  # each engine's own reading of the URDF damping
    B = np.zeros((2 * n, n))
    B[n:] = np.linalg.solve(M, np.diag(p))
    return LinearModel(A, B, np.eye(2 * n), np.zeros((2 * n, n)))


# --------------------------------------------------------------------------- integration
def _integrate(robot, engine: str, x0: np.ndarray, tau: np.ndarray, t: np.ndarray, rtol: float, atol: float):
    """solve_ivp of (q, qd, W_diss) with qdd from the engine's forward dynamics and
    W_diss' = qd^T B qd; returns the (T, 2n + 1) samples at ``t`` and the RHS count."""
    dyn = _engine(robot, engine)
    n = robot.nv
    damping = np.asarray(dyn.damping, dtype=float)

    def rhs(_t, y):
        q, qd = y[:n], y[n:2 * n]
        qdd = dyn.forward_dynamics(q, qd, tau)
        return np.concatenate([qd, qdd, [qd @ (damping * qd)]])

    with np.errstate(all="ignore"):  # an overflow ends in sol.status != 0, reported below in one line
        sol = solve_ivp(rhs, (float(t[0]), float(t[-1])), np.concatenate([x0, [0.0]]), method=METHOD,
                        t_eval=t, rtol=rtol, atol=atol)
    if sol.status != 0:
        reached = sol.t[-1] if len(sol.t) else t[0]  # t_eval points reached before the failure
        raise DynvalError(f"integration with the {engine} engine failed after t = {reached:.6g} s: {sol.message}")
    return sol.y.T, sol.nfev


def _check_tolerances(rtol, atol):
    for name, v in (("rtol", rtol), ("atol", atol)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ParameterError(f"{name} must be a positive number, got {v!r}")


@dataclass(frozen=True)
class Trajectory:
    """One engine's integration of the nonlinear model, sampled at ``Simulation.t``.

    q, qd (T, n) in rad or m, rad/s or m/s; energy E = T + V + 1/2 q^T K q (T,) in J;
    input_work W_in = tau^T (q - q0) (T,) in J (constant tau); dissipated
    W_diss = int qd^T B qd dt (T,) in J, integrated with the state; nfev solver RHS calls.
    """

    engine: str
    q: np.ndarray
    qd: np.ndarray
    energy: np.ndarray
    input_work: np.ndarray
    dissipated: np.ndarray
    nfev: int

    @property
    def energy_balance_error(self) -> float:
        """max_t |E(t) - E(0) - W_in(t) + W_diss(t)| in J: the integral of dE/dt = qd^T (tau - B qd)."""
        return float(np.max(np.abs(self.energy - self.energy[0] - self.input_work + self.dissipated)))


@dataclass(frozen=True)
class Simulation:
    """Result of :func:`simulate`: sample times ``t`` (T,) in s and one Trajectory per engine."""

    robot: str
    joint_names: tuple
    t: np.ndarray
    q0: np.ndarray
    qd0: np.ndarray
    tau: np.ndarray
    rtol: float
    atol: float
    trajectories: dict = field(default_factory=dict)

    def difference(self, a: str = "pinocchio", b: str = "lagrangian") -> dict:
        """Largest |q_a - q_b| (rad or m) and |qd_a - qd_b| (rad/s or m/s) over the samples,
        with the time (s) and joint where each occurs: {"q": (value, t, joint), "qd": (...)}."""
        out = {}
        for key in ("q", "qd"):
            d = np.abs(getattr(self.trajectories[a], key) - getattr(self.trajectories[b], key))
            k, j = np.unravel_index(int(np.argmax(d)), d.shape)
            out[key] = (float(d[k, j]), float(self.t[k]), self.joint_names[j])
        return out


def simulate(robot, q0=None, qd0=None, tau=None, t_end: float = 5.0, *, engines=ENGINES, points: int = 1001,
             rtol: float = tol.SIM_RTOL, atol: float = tol.SIM_ATOL) -> Simulation:
    """Integrate M qdd + C qd + g + B qd + K q = tau (constant tau) with each engine's
    forward dynamics (Pinocchio's ABA; the Lagrangian engine's Cholesky solve).

    Parameters
    ----------
    robot : dynval.Robot
    q0, qd0 : array_like (n,), optional
        Initial state in rad or m, rad/s or m/s; default zeros.
    tau : array_like (n,), optional
        Constant joint force in N m or N (the input u = tau / p); default zeros.
    t_end : float
        Horizon in s (> 0).
    engines : sequence of {"pinocchio", "lagrangian"}
    points : int
        Number of equally spaced samples on [0, t_end] (solve_ivp's dense output).
    rtol, atol : float
        solve_ivp tolerances (method DOP853); defaults ``tolerances.SIM_RTOL``, ``SIM_ATOL``.

    Returns
    -------
    Simulation
        With each engine's q, qd, total energy (:func:`total_energy`), input work and
        dissipated energy; E(t) = E(0) + W_in(t) - W_diss(t) holds to integrator tolerance.

    Examples
    --------
    >>> import dynval
    >>> sim = simulate(dynval.load("pendulum"), q0=[0.5], t_end=1.0, points=11, engines=("pinocchio",))
    >>> sim.trajectories["pinocchio"].energy_balance_error < 1e-8
    True
    """
    n = robot.nv
    q0 = np.zeros(n) if q0 is None else _vector(robot, q0, "q0")
    qd0 = np.zeros(n) if qd0 is None else _vector(robot, qd0, "qd0")
    tau = np.zeros(n) if tau is None else _vector(robot, tau, "tau")
    t_end = check_horizon(t_end)
    _check_tolerances(rtol, atol)
    if isinstance(engines, str) or not engines:
        raise ParameterError(f"engines must be a non-empty sequence of {ENGINES}, got {engines!r}")
    for e in engines:
        _engine(robot, e)
    t = np.linspace(0.0, t_end, _points(points))
    out = {}
    for e in engines:
        y, nfev = _integrate(robot, e, np.concatenate([q0, qd0]), tau, t, rtol, atol)
        q, qd = y[:, :n], y[:, n:2 * n]
        out[e] = Trajectory(e, q, qd, np.asarray(total_energy(robot, q, qd, e)), (q - q0) @ tau, y[:, 2 * n], nfev)
    return Simulation(robot.name, tuple(robot.joint_names), t, q0, qd0, tau, rtol, atol, out)


# --------------------------------------------------------------------------- step response
@dataclass(frozen=True)
class StepInfo:
    """Characteristics of one step-response curve (MATLAB stepinfo's definitions).

    final_value: the linear model's steady state du * (D - C A^-1 B), nan when A is not
    Hurwitz. peak_value, peak_time: the response at the largest |y| over the horizon
    (a parabola through the three samples around it refines the sample maximum).
    settling_time: the first time after which |y - y_final| stays within
    ``settling_fraction`` (2 %) of max_t |y - y_final|, located by linear interpolation
    between samples; nan without a steady state or when not settled by t_end.
    Units: those of the output (rad, m, rad/s, m/s) and s.
    """

    final_value: float
    peak_value: float
    peak_time: float
    settling_time: float


@dataclass(frozen=True)
class StepResponse:
    """Result of :func:`step_response`.

    t (T,) in s; ``linear`` (T, 2n, n_in): y = C dx + D du of the linear model for a step of
    ``amplitude`` on each input in turn (scipy.signal.step); ``nonlinear`` {engine: (T, 2n, n_in)}:
    x(t) - x0 of the nonlinear model from x0 under u = u0 + amplitude e_j (solve_ivp);
    ``info[i][j]`` the :class:`StepInfo` of output i for input j (linear model).
    """

    robot: str
    t: np.ndarray
    linear: np.ndarray
    nonlinear: dict
    info: tuple
    model: LinearModel
    x0: np.ndarray
    u0: np.ndarray
    amplitude: float
    engine: str
    output_labels: tuple
    input_labels: tuple
    stable: bool
    settling_fraction: float
    rtol: float
    atol: float

    def max_difference(self, engine: str) -> float:
        """max |y_nonlinear - y_linear| over time, outputs and inputs (mixed units)."""
        return float(np.max(np.abs(self.nonlinear[engine] - self.linear)))


def _nice_ceil(x: float) -> float:
    """The smallest of 1, 2, 2.5, 5 times a power of ten that is >= x."""
    e = 10.0 ** math.floor(math.log10(x))
    return next(m * e for m in (1.0, 2.0, 2.5, 5.0, 10.0) if m * e >= x * (1 - 1e-12))


def default_horizon(A) -> float:
    """Step-response horizon (s) from the eigenvalues of A, rounded up to 1, 2, 2.5 or 5 x 10^k.

    Asymptotically stable: 6 / (slowest decay rate), so e^-6 = 0.25 % of the slowest mode
    remains (for Algorithm 2.1: 6 / 0.025 = 240, shown as 0-250 s like Fig 2.3). Unstable:
    5 / (fastest growth rate). Otherwise 5 periods of the slowest oscillation, else 10 s.

    >>> import dynval
    >>> default_horizon(linearize(dynval.load("spring_mass_damper")).A)
    250.0
    """
    lam = np.linalg.eigvals(np.asarray(A, dtype=float))
    big = float(np.max(np.abs(lam))) if lam.size else 0.0
    re, im = lam.real, np.abs(lam.imag)
    on_axis = np.abs(re) <= tol.EIGENVALUE_RTOL * big
    if big > 0 and np.all(re < 0) and not np.any(on_axis):
        T = 6.0 / float(np.min(-re))
    elif np.any((re > 0) & ~on_axis):
        T = 5.0 / float(np.max(re[(re > 0) & ~on_axis]))
    elif np.any(im > tol.EIGENVALUE_RTOL * big):
        T = 5.0 * 2.0 * math.pi / float(np.min(im[im > tol.EIGENVALUE_RTOL * big]))
    else:
        T = 10.0
    return _nice_ceil(T)


def is_hurwitz(A) -> bool:
    """True when every eigenvalue of A has a negative real part beyond EIGENVALUE_RTOL."""
    lam = np.linalg.eigvals(np.asarray(A, dtype=float))
    big = float(np.max(np.abs(lam))) if lam.size else 0.0
    return bool(big > 0 and np.all(lam.real < -tol.EIGENVALUE_RTOL * big))


def step_info(t, y, final_value: float, settling_fraction: float = tol.SETTLING_FRACTION) -> StepInfo:
    """Peak value and time, settling time and final value of one sampled response.

    Parameters
    ----------
    t : ndarray (T,)
        Equally spaced sample times, s.
    y : ndarray (T,)
        The response (output units).
    final_value : float
        The steady state (nan when there is none).
    settling_fraction : float
        Band half-width as a fraction of max|y - final_value| (MATLAB stepinfo: 0.02).

    Returns
    -------
    StepInfo

    Examples
    --------
    >>> t = np.linspace(0.0, 10.0, 1001)
    >>> info = step_info(t, 1.0 - np.exp(-t), 1.0)    # first order, time constant 1 s
    >>> round(info.settling_time, 3)                 # -ln(0.02) = 3.912
    3.912
    """
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    k = int(np.argmax(np.abs(y)))
    tp, yp = t[k], y[k]
    if 0 < k < len(y) - 1:  # vertex of the parabola through the three samples around the peak
        y0, y1, y2 = y[k - 1], y[k], y[k + 1]
        denom = y0 - 2.0 * y1 + y2
        if denom != 0.0:
            s = 0.5 * (y0 - y2) / denom
            if abs(s) <= 1.0:
                dt = t[k + 1] - t[k]
                tp, yp = t[k] + s * dt, y1 - 0.25 * (y0 - y2) * s
    settle = math.nan
    if math.isfinite(final_value):
        e = np.abs(y - final_value)
        band = settling_fraction * float(np.max(e))
        outside = np.nonzero(e > band)[0]
        if band == 0.0 or outside.size == 0:
            settle = float(t[0])
        elif outside[-1] < len(y) - 1:
            i = outside[-1]  # last sample outside; interpolate where e crosses the band
            settle = float(t[i] + (t[i + 1] - t[i]) * (e[i] - band) / (e[i] - e[i + 1]))
    return StepInfo(float(final_value), float(yp), float(tp), settle)


def _state_labels(robot) -> tuple:
    labels = []
    for suffix, rate in (("position", ""), ("velocity", "/s")):
        for name, rev in zip(robot.joint_names, robot.model.revolute):
            labels.append(f"{name} {suffix} ({'rad' if rev else 'm'}{rate})")
    return tuple(labels)


def step_response(robot, t_end: float | None = None, *, q0=None, amplitude: float = 1.0, engine: str = "pinocchio",
                  engines=ENGINES, points: int = 2001, rtol: float = tol.SIM_RTOL, atol: float = tol.SIM_ATOL,
                  settling_fraction: float = tol.SETTLING_FRACTION) -> StepResponse:
    """Step response of the linearized model and of the nonlinear model (Algorithm 2.1, Fig 2.3).

    The linear model (:func:`linearize` of ``engine`` at x0 = (q0, 0), u0 the equilibrium
    input) gets a step of ``amplitude`` on each input in turn, by ``scipy.signal.step``
    (exact for a constant input: matrix exponential). The same experiment is run on the
    nonlinear model, x(0) = x0 and u = u0 + amplitude e_j, by ``solve_ivp`` with the forward
    dynamics of each engine in ``engines``; the curves compared are x(t) - x0. For a linear
    plant such as the damper-spring-mass system they agree to integrator tolerance.

    Parameters
    ----------
    robot : dynval.Robot
    t_end : float, optional
        Horizon in s; default :func:`default_horizon` (250 s for Algorithm 2.1's values).
    q0 : array_like (n,), optional
        Operating point, rad or m; default zeros.
    amplitude : float
        Step size in input units (tau = p u; N m or N for p = 1); MATLAB's step: 1.
    engine : {"pinocchio", "lagrangian"}
        Engine of the linear model.
    engines : sequence of {"pinocchio", "lagrangian"}
        Engines for the nonlinear experiment (may be empty).
    points : int
        Equally spaced samples on [0, t_end].
    rtol, atol : float
        solve_ivp tolerances.
    settling_fraction : float
        Settling band (default 2 %, see :class:`StepInfo`).

    Returns
    -------
    StepResponse

    Examples
    --------
    >>> import dynval
    >>> r = step_response(dynval.load("spring_mass_damper"), engines=())
    >>> i = r.info[0][0]      # position: wn = 0.1 rad/s, zeta = 0.25, final value p/k = 10 m
    >>> round(i.final_value, 9), round(i.peak_value, 3), round(i.peak_time, 2), float(r.t[-1])
    (10.0, 14.443, 32.45, 250.0)
    """
    n = robot.nv
    q0 = np.zeros(n) if q0 is None else _vector(robot, q0, "q0")
    try:
        amplitude = float(amplitude)
    except (TypeError, ValueError):
        raise ParameterError(f"amplitude must be a number, got {amplitude!r}") from None
    if not math.isfinite(amplitude):
        raise ParameterError(f"amplitude must be finite, got {amplitude!r}")
    if not (0.0 < settling_fraction < 1.0):
        raise ParameterError(f"settling_fraction must lie in (0, 1), got {settling_fraction!r}")
    _check_tolerances(rtol, atol)
    if isinstance(engines, str):
        raise ParameterError(f"engines must be a sequence of {ENGINES}, got {engines!r}")
    for e in engines:
        _engine(robot, e)
    x0 = np.concatenate([q0, np.zeros(n)])
    u0 = equilibrium_input(robot, q0, engine)
    model = linearize(robot, x0, u0, engine)
    A, B, C, D = model
    t_end = default_horizon(A) if t_end is None else check_horizon(t_end)
    t = np.linspace(0.0, t_end, _points(points))

    n_in = B.shape[1]
    linear = np.empty((len(t), 2 * n, n_in))
    for j in range(n_in):
        _, y = signal.step((A, B[:, [j]], C, D[:, [j]]), T=t)
        linear[:, :, j] = amplitude * np.asarray(y).reshape(len(t), 2 * n)

    stable = is_hurwitz(A)
    if stable:
        final = amplitude * (D - C @ np.linalg.solve(A, B))
    else:
        final = np.full((2 * n, n_in), math.nan)
    info = tuple(tuple(step_info(t, linear[:, i, j], float(final[i, j]), settling_fraction) for j in range(n_in))
                 for i in range(2 * n))

    nonlinear = {}
    p = np.asarray(robot.input_gain, dtype=float)
    for e in engines:
        curves = np.empty_like(linear)
        for j in range(n_in):
            u = u0.copy()
            u[j] += amplitude
            y, _ = _integrate(robot, e, x0, p * u, t, rtol, atol)
            curves[:, :, j] = y[:, :2 * n] - x0
        nonlinear[e] = curves
    inputs = tuple(f"u{j + 1} ({name})" for j, name in enumerate(robot.joint_names))
    return StepResponse(robot.name, t, linear, nonlinear, info, model, x0, u0, amplitude, engine,
                        _state_labels(robot), inputs, stable, settling_fraction, rtol, atol)
