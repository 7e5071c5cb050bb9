"""Simulation of the nonlinear model with both engines, with the energy account
(lecture notes section 2.0.2; the model is :mod:`dynval.sim.statespace`).

:func:`simulate` integrates M qdd + C qd + g + B qd + K q = tau (constant tau) with each
engine's forward dynamics (``scipy.integrate.solve_ivp``, DOP853) and keeps the energy
account E(t) = E(0) + W_in(t) - W_diss(t), with the dissipated energy integrated as an
extra state. :func:`integrate` is also the nonlinear half of
:func:`dynval.sim.step_response.step_response`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from .. import tolerances as tol
from ..engines.lagrange import engine_seconds, planned
from ..errors import DynvalError, ParameterError
from ..foundation import inputs
from ..foundation.inputs import check_horizon, check_points, check_tolerances, finite_vector
from .statespace import ENGINES, check_engines, fastest_rate, get_engine, total_energy

#: solve_ivp method: explicit Runge-Kutta 8(5,3) with a 7th-order dense output
METHOD = "DOP853"
#: wall-clock seconds between two progress calls of an integration
PROGRESS_EVERY = 0.5
#: simulate's default initial position: every revolute joint DEFAULT_Q0_REVOLUTE rad from 0, every prismatic
#: joint DEFAULT_Q0_PRISMATIC m or DEFAULT_Q0_TRAVEL of its travel, whichever is less, within the limits; so that the
#: default run moves (from q = 0 at rest a hanging arm such as pelican stays put and draws flat lines)
DEFAULT_Q0_REVOLUTE = 0.5
DEFAULT_Q0_TRAVEL = 0.1
DEFAULT_Q0_PRISMATIC = 0.1


def default_q0(robot) -> np.ndarray:
    """simulate's default initial position (n,), rad or m: DEFAULT_Q0_REVOLUTE (0.5 rad) on each revolute
    joint, DEFAULT_Q0_PRISMATIC (0.1 m) or DEFAULT_Q0_TRAVEL (10 %) of the travel, whichever is less, on each
    prismatic one, clipped into the joint limits.

    >>> import dynval
    >>> default_q0(dynval.load("pelican")).tolist(), default_q0(dynval.load("spring_mass_damper")).tolist()
    ([0.5, 0.5], [0.1])
    """
    n = robot.nv
    lo, hi = (np.array([getattr(j, k) for j in robot.model.joints[:n]], dtype=float) for k in ("lower", "upper"))
    travel = hi - lo
    prismatic = np.minimum(DEFAULT_Q0_PRISMATIC, np.where(np.isfinite(travel), DEFAULT_Q0_TRAVEL * travel, np.inf))
    q0 = np.where(robot.model.revolute[:n], DEFAULT_Q0_REVOLUTE, prismatic)
    return np.clip(q0, np.where(np.isfinite(lo), lo, -np.inf), np.where(np.isfinite(hi), hi, np.inf))


class _OverBudget(Exception):
    """Raised inside solve_ivp's RHS when a :class:`Budget` is spent; :func:`integrate` makes it one line."""


class Budget:
    """What one experiment (a simulate or step_response call) may spend integrating, over all its integrations:
    ``inputs.MAX_RHS_EVALUATIONS`` right-hand-side evaluations and ``inputs.MAX_SOLVE_SECONDS`` of wall-clock
    time from its creation. :meth:`spend` is called by every RHS evaluation (a hard wall no input passes)."""

    def __init__(self):
        self.evaluations = 0
        self.max_evaluations = inputs.MAX_RHS_EVALUATIONS
        self.max_seconds = inputs.MAX_SOLVE_SECONDS
        self.start = time.monotonic()

    def spend(self) -> None:
        self.evaluations += 1
        if self.evaluations > self.max_evaluations:
            raise _OverBudget(f"more than {self.max_evaluations:.3g} right-hand-side evaluations, dynval's bound "
                              "(MAX_RHS_EVALUATIONS)")
        if time.monotonic() - self.start > self.max_seconds:
            raise _OverBudget(f"more than {self.max_seconds:g} s of wall-clock time, dynval's bound "
                              "(MAX_SOLVE_SECONDS)")


def estimate_evaluations(rate: float, t_end: float, rtol: float) -> float:
    """RHS evaluations DOP853 needs to follow a motion of ``rate`` (1/s) over ``t_end`` (s) at ``rtol``:
    ``inputs.RHS_PER_RADIAN`` per radian of phase rate * t_end at ``RHS_PER_RADIAN_RTOL``, times
    (RHS_PER_RADIAN_RTOL / rtol)^(1/8) (the step of an 8th-order method).

    >>> round(estimate_evaluations(6.67, 50.0, 1e-10))    # pelican, 50 s: 2.6e4 measured
    26013
    """
    return inputs.RHS_PER_RADIAN * (inputs.RHS_PER_RADIAN_RTOL / rtol) ** 0.125 * rate * t_end


def _seconds_per_evaluation(robot, engine: str, x0: np.ndarray, tau: np.ndarray) -> float:
    """Wall-clock seconds of one RHS evaluation (the engine's forward dynamics at x0), the least of 3 timings."""
    dyn, n = get_engine(robot, engine), robot.nv
    best = math.inf
    with np.errstate(all="ignore"):
        for _ in range(3):
            start = time.perf_counter()
            try:
                dyn.forward_dynamics(x0[:n], x0[n:], tau)
            except DynvalError:
                return 0.0  # the integration will fail at once, in one line
            best = min(best, time.perf_counter() - start)
    return best


def check_cost(what: str, runs, t_end: float, rtol: float) -> float:
    """Refuse, before any integration, an experiment whose estimated cost exceeds dynval's bounds; return the
    numpy time its Lagrangian runs would take, for :func:`dynval.engines.lagrange.core_choice.planned`.

    ``runs`` lists (robot, engine, x0 (2n,), tau (n,)) for each integration over [0, t_end] the experiment
    will make. Each one's rate is :func:`dynval.sim.statespace.fastest_rate`, its RHS evaluations
    :func:`estimate_evaluations`, its time those times the measured cost of one evaluation; a total above
    ``inputs.MAX_RHS_EVALUATIONS`` or ``inputs.MAX_SOLVE_SECONDS`` is a one-line ParameterError naming
    t_end, the rate and what sets it, the estimate and the bound, and the longest t_end within it. One
    evaluation is timed with the core's execution the whole experiment will use (a compile, if it is planned,
    happens in that timing, announced).
    """
    estimates = []
    for robot, engine, x0, tau in runs:
        n = robot.nv
        rate, source = fastest_rate(robot, x0[:n], x0[n:], tau, engine)
        estimates.append((estimate_evaluations(rate, t_end, rtol), rate, source, robot, engine, x0, tau))
    if not estimates:
        return 0.0
    plan_seconds = sum(e[0] * engine_seconds(get_engine(e[3], e[4]), 1) for e in estimates)
    total = sum(e[0] for e in estimates)
    _, rate, source, *_ = max(estimates, key=lambda e: e[0])
    head = (f"{what}: t_end = {t_end:g} s at the fastest rate {rate:.3g} 1/s ({source}) needs "
            f"~{total:.2g} solver RHS evaluations over {len(estimates)} integration{'s' if len(estimates) > 1 else ''}")
    fit = None
    if total > inputs.MAX_RHS_EVALUATIONS:
        bound, fit = f"dynval's bound of {inputs.MAX_RHS_EVALUATIONS:.3g} (MAX_RHS_EVALUATIONS)", \
            t_end * inputs.MAX_RHS_EVALUATIONS / total
    else:
        with planned(plan_seconds):
            seconds = sum(e[0] * _seconds_per_evaluation(*e[3:]) for e in estimates)
        if seconds > inputs.MAX_SOLVE_SECONDS:
            head += f" (~{seconds:.3g} s of wall-clock time at this machine's speed)"
            bound, fit = f"dynval's bound of {inputs.MAX_SOLVE_SECONDS:g} s (MAX_SOLVE_SECONDS)", \
                t_end * inputs.MAX_SOLVE_SECONDS / seconds
    if fit is not None:
        lower = "" if source.startswith("the linearisation") else f", or a smaller {source.split(':')[0]}"
        within = f"at most t_end = {fit:.3g} s here" if fit > 0.0 else "no horizon is within it"
        raise ParameterError(f"{head}, more than {bound}: {within}{lower}")
    return plan_seconds


def integrate(robot, engine: str, x0: np.ndarray, tau: np.ndarray, t: np.ndarray, rtol: float, atol: float,
              progress=None, escape=None, budget: Budget | None = None):
    """solve_ivp of (q, qd, W_diss) with qdd from the engine's forward dynamics and
    W_diss' = qd^T B qd; returns the (T, 2n + 1) samples at ``t`` and the RHS count. ``progress(t_now)``
    is called with the simulated time reached, at most every PROGRESS_EVERY s of wall time. With ``escape``
    (n,), positive (rad or m; inf for none), the integration stops where some |q_i - q0_i| reaches escape_i
    (a terminal solve_ivp event); the samples after it are nan. Every RHS evaluation spends from ``budget``
    (default a new :class:`Budget`): past it, a one-line DynvalError says where the integration stopped."""
    dyn = get_engine(robot, engine)
    n = robot.nv
    damping = np.asarray(dyn.damping, dtype=float)
    budget = Budget() if budget is None else budget

    clock = [time.monotonic()]
    reached = [float(t[0])]

    def rhs(_t, y):
        reached[0] = float(_t)
        budget.spend()
        if progress is not None and time.monotonic() - clock[0] >= PROGRESS_EVERY:
            clock[0] = time.monotonic()
            progress(float(_t))
        q, qd = y[:n], y[n:2 * n]
        qdd = dyn.forward_dynamics(q, qd, tau)
        return np.concatenate([qd, qdd, [qd @ (damping * qd)]])

    events = None
    if escape is not None:
        def left(_t, y):  # > 0 inside the box |q - q0| < escape, 0 on its edge
            return float(np.min(escape - np.abs(y[:n] - x0[:n])))

        left.terminal, left.direction = True, -1.0
        events = [left]
    try:
        with np.errstate(all="ignore"):  # an overflow ends in sol.status != 0, reported below in one line
            sol = solve_ivp(rhs, (float(t[0]), float(t[-1])), np.concatenate([x0, [0.0]]), method=METHOD,
                            t_eval=t, rtol=rtol, atol=atol, events=events)
    except _OverBudget as e:
        raise DynvalError(f"integration with the {engine} engine stopped at t = {reached[0]:.6g} s of "
                          f"t_end = {t[-1]:g} s: {e}; the motion became faster than it started (a constant tau "
                          "that spins a joint up?): shorten t_end") from None
    if sol.status < 0:
        reached = sol.t[-1] if len(sol.t) else t[0]  # t_eval points reached before the failure
        raise DynvalError(f"integration with the {engine} engine failed after t = {reached:.6g} s: {sol.message}")
    y = np.full((len(t), 2 * n + 1), np.nan)
    y[:sol.y.shape[1]] = sol.y.T  # all of t, or the samples before the escape event
    return y, sol.nfev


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
    """Result of :func:`simulate`: sample times ``t`` (T,) in s, one Trajectory per engine, and
    the solver settings (``method``, ``rtol``, ``atol``). :func:`dynval.checks.report.simulation_text`
    renders it."""

    robot: str
    joint_names: tuple
    t: np.ndarray
    q0: np.ndarray
    qd0: np.ndarray
    tau: np.ndarray
    rtol: float
    atol: float
    trajectories: dict = field(default_factory=dict)
    method: str = METHOD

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
             rtol: float = tol.SIM_RTOL, atol: float = tol.SIM_ATOL, progress=None) -> Simulation:
    """Integrate M qdd + C qd + g + B qd + K q = tau (constant tau) with each engine's
    forward dynamics (Pinocchio's ABA; the Lagrangian engine's Cholesky solve).

    Parameters
    ----------
    robot : dynval.Robot
    q0 : array_like (n,), optional
        Initial position in rad or m; default :func:`default_q0`, 0.5 rad from 0 on each revolute joint
        (0.1 m or 10 % of the travel, whichever is less, on a prismatic one), so that the default run moves.
    qd0 : array_like (n,), optional
        Initial velocity in rad/s or m/s; default zeros.
    tau : array_like (n,), optional
        Constant joint force in N m or N (the input u = tau / p); default zeros.
    t_end : float
        Horizon in s (> 0).
    engines : sequence of {"pinocchio", "lagrangian"}
    points : int
        Number of equally spaced samples on [0, t_end] (solve_ivp's dense output); their memory,
        points x engines x (2n + 1) x 8 bytes, at most ``inputs.MAX_OUTPUT_BYTES``.
    rtol, atol : float
        solve_ivp tolerances (method DOP853); defaults ``tolerances.SIM_RTOL``, ``SIM_ATOL``.
    progress : callable, optional
        ``progress(done, total, label)`` while it integrates (simulated seconds, summed over the engines).

    The cost is estimated before the start (:func:`check_cost`: t_end times the fastest rate of
    :func:`dynval.sim.statespace.fastest_rate`) and counted while it runs (:class:`Budget`): beyond
    ``inputs.MAX_RHS_EVALUATIONS`` RHS evaluations or ``inputs.MAX_SOLVE_SECONDS`` s, a one-line
    ParameterError (before) or DynvalError (while) instead of hours of integration.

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
    q0, qd0, tau = ((default_q0(robot) if name == "q0" else np.zeros(n)) if v is None
                    else finite_vector(v, name, n, robot.name) for v, name in ((q0, "q0"), (qd0, "qd0"), (tau, "tau")))
    t_end = check_horizon(t_end)
    check_tolerances(rtol, atol)
    engines = check_engines(robot, engines)
    t = np.linspace(0.0, t_end, check_points(points, values_per_point=len(engines) * (2 * n + 1)))
    x0 = np.concatenate([q0, qd0])
    plan_seconds = check_cost("simulate", [(robot, e, x0, tau) for e in engines], t_end, rtol)
    budget = Budget()
    out = {}
    for e in engines:
        k = list(engines).index(e)
        report = None if progress is None else (
            lambda s, k=k, e=e: progress(k * t[-1] + s, len(engines) * t[-1], f"simulating, {e}"))
        with planned(plan_seconds):
            y, nfev = integrate(robot, e, x0, tau, t, rtol, atol, progress=report, budget=budget)
        q, qd = y[:, :n], y[:, n:2 * n]
        out[e] = Trajectory(e, q, qd, np.asarray(total_energy(robot, q, qd, e)), (q - q0) @ tau, y[:, 2 * n], nfev)
    return Simulation(robot.name, tuple(robot.joint_names), t, q0, qd0, tau, rtol, atol, out)
