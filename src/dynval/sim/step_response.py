"""Step responses of the linearized and of the nonlinear model (lecture notes
section 2.0.2, Algorithm 2.1, Fig 2.3).

:func:`step_response` runs the experiment of Algorithm 2.1 on the linear model of
:func:`dynval.sim.statespace.linearize` (``scipy.signal.step``) and on the nonlinear one
(:func:`dynval.sim.simulation.integrate`, ``solve_ivp`` with each engine's forward dynamics);
:func:`step_info` reads final value, peak and settling time off a curve (MATLAB
stepinfo's definitions). :func:`dynval.checks.report.step_text` renders the result.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import signal

from .. import tolerances as tol
from ..engines.lagrange import planned
from ..errors import ParameterError
from ..foundation.inputs import check_horizon, check_points, check_tolerances, finite_float, finite_vector
from .simulation import METHOD, Budget, check_cost, integrate
from .statespace import ENGINES, LinearModel, check_engines, equilibrium_input, linearize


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
    x(t) - x0 of the nonlinear model from x0 under u = u0 + amplitude e_j (solve_ivp), nan after the time
    ``escaped[engine][j]`` (s; nan when it stayed) at which a joint moved ``tolerances.STEP_ESCAPE`` times
    farther than the larger of its :func:`deflection_bounds` and the linear curve's largest deflection;
    ``info[i][j]`` the :class:`StepInfo` of output i for input j (linear model); ``method``,
    ``rtol``, ``atol`` the solver settings of the nonlinear curves.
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
    method: str = METHOD
    escaped: dict = None

    def max_difference(self, engine: str) -> float:
        """max |y_nonlinear - y_linear| over time, outputs and inputs (mixed units), where the nonlinear curves
        exist (each ends where the plant left the operating point, see ``escaped``)."""
        d = np.abs(self.nonlinear[engine] - self.linear)
        return float(np.nanmax(d)) if np.isfinite(d).any() else math.nan


def _nice_ceil(x: float) -> float:
    """The smallest of 1, 2, 2.5, 5 times a power of ten that is >= x."""
    e = 10.0 ** math.floor(math.log10(x))
    return next(m * e for m in (1.0, 2.0, 2.5, 5.0, 10.0) if m * e >= x * (1 - 1e-12))


def default_horizon(A) -> float:
    """Step-response horizon (s) from the eigenvalues of A, rounded up to 1, 2, 2.5 or 5 x 10^k.

    Asymptotically stable: 6 / (slowest decay rate), so e^-6 = 0.25 % of the slowest mode
    remains (for Algorithm 2.1: 6 / 0.025 = 240, shown as 0-250 s like Fig 2.3). Unstable:
    5 / (fastest growth rate). Otherwise 5 periods of the slowest oscillation, else 10 s. At most
    ``tolerances.HORIZON_FAST_PERIODS`` periods of the fastest mode (2 pi / max|lambda|): when the modes
    are that far apart (ur5: a nearly free joint with 1.9e-5 rad/s beside 0.88 rad/s) the slow one cannot
    be shown beside the fast one, and integrating the nonlinear model over it would take hours.

    >>> import dynval
    >>> default_horizon(linearize(dynval.load("spring_mass_damper")).A)
    250.0
    """
    A = np.asarray(A, dtype=float)
    lam = np.linalg.eigvals(A)
    big = float(np.max(np.abs(lam))) if lam.size else 0.0
    tiny = tol.EIGENVALUE_RTOL * max(big, float(np.max(np.abs(A))) if A.size else 0.0)  # rounding of A's size
    re, im = lam.real, np.abs(lam.imag)
    on_axis = np.abs(re) <= tiny
    if big > tiny and np.all(re < 0) and not np.any(on_axis):
        T = 6.0 / float(np.min(-re))
    elif np.any((re > 0) & ~on_axis):
        T = 5.0 / float(np.max(re[(re > 0) & ~on_axis]))
    elif np.any(im > tiny):
        T = 5.0 * 2.0 * math.pi / float(np.min(im[im > tiny]))
    else:
        T = 10.0
    if big > tiny:
        T = min(T, tol.HORIZON_FAST_PERIODS * 2.0 * math.pi / big)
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


def default_amplitude(robot, unit: np.ndarray) -> float:
    """The default step: MATLAB's 1, or smaller so that the linear model's response keeps every joint within
    ``tolerances.STEP_DEFLECTION_REVOLUTE`` rad (revolute) or ``STEP_DEFLECTION_TRAVEL`` of its travel
    (prismatic with limits) of the operating point over the horizon, near where it was linearised.
    ``unit`` (T, 2n, n_in) is the linear response to unit steps (positions first); it covers overshoot, an
    oscillation without damping and a joint without stiffness (whose deflection grows with t^2) alike.

    >>> import dynval
    >>> robot = dynval.load("pelican")
    >>> r = step_response(robot, 5.0, engines=(), points=501)
    >>> round(r.amplitude, 6), round(float(np.abs(r.linear[:, :2]).max()), 12)   # 1 N m: q2 would swing 4.4 rad
    (0.01124, 0.05)
    """
    n = robot.nv
    worst = float(np.max(np.abs(unit[:, :n, :]) / deflection_bounds(robot)[None, :, None])) if unit.size else 0.0
    return 1.0 if not worst > 1.0 else 1.0 / worst


def deflection_bounds(robot) -> np.ndarray:
    """(n,) how far each joint may move from the operating point and stay near it: ``STEP_DEFLECTION_REVOLUTE``
    rad (revolute), ``STEP_DEFLECTION_TRAVEL`` of the travel (prismatic with limits), else inf (rad or m)."""
    n = robot.nv
    lo, hi = (np.array([getattr(j, k) for j in robot.model.joints[:n]], dtype=float) for k in ("lower", "upper"))
    return np.where(robot.model.revolute[:n], tol.STEP_DEFLECTION_REVOLUTE,
                    np.where(np.isfinite(hi - lo), tol.STEP_DEFLECTION_TRAVEL * (hi - lo), np.inf))


def step_response(robot, t_end: float | None = None, *, q0=None, amplitude: float | None = None,
                  engine: str = "pinocchio", engines=ENGINES, points: int = 2001, rtol: float = tol.SIM_RTOL,
                  atol: float = tol.SIM_ATOL, settling_fraction: float = tol.SETTLING_FRACTION,
                  progress=None) -> StepResponse:
    """Step response of the linearized model and of the nonlinear model (Algorithm 2.1, Fig 2.3).

    The linear model (:func:`linearize` of ``engine`` at x0 = (q0, 0), u0 the equilibrium
    input) gets a step of ``amplitude`` on each input in turn, by ``scipy.signal.step``
    (exact for a constant input: matrix exponential). The same experiment is run on the
    nonlinear model, x(0) = x0 and u = u0 + amplitude e_j, by ``solve_ivp`` with the forward
    dynamics of each engine in ``engines``; the curves compared are x(t) - x0. For a linear
    plant such as the damper-spring-mass system they agree to integrator tolerance. A nonlinear curve stops
    where the plant leaves the operating point's neighbourhood (an unstable equilibrium that falls over,
    see ``StepResponse.escaped``): the linear model says nothing beyond it, and following a robot that tumbles
    would take the integrator minutes.

    Parameters
    ----------
    robot : dynval.Robot
    t_end : float, optional
        Horizon in s; default :func:`default_horizon` (250 s for Algorithm 2.1's values).
    q0 : array_like (n,), optional
        Operating point, rad or m; default zeros.
    amplitude : float, optional
        Step size in input units (tau = p u; N m or N for p = 1); default :func:`default_amplitude`
        (MATLAB's 1 unless that would move the robot far from the operating point).
    engine : {"pinocchio", "lagrangian"}
        Engine of the linear model.
    engines : sequence of {"pinocchio", "lagrangian"}
        Engines for the nonlinear experiment (may be empty).
    points : int
        Equally spaced samples on [0, t_end]; their memory, points x (2 + engines) x 2n x n x 8 bytes, at most
        ``inputs.MAX_OUTPUT_BYTES``.
    rtol, atol : float
        solve_ivp tolerances.
    settling_fraction : float
        Settling band (default 2 %, see :class:`StepInfo`).
    progress : callable, optional
        ``progress(done, total, label)`` while the nonlinear model integrates (done, total in s of simulated
        time, summed over engines and inputs).

    The nonlinear experiments' cost is estimated before they start and counted while they run, as in
    :func:`dynval.sim.simulation.simulate` (``inputs.MAX_RHS_EVALUATIONS``, ``inputs.MAX_SOLVE_SECONDS``, over all
    engines and inputs together).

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
    q0 = np.zeros(n) if q0 is None else finite_vector(q0, "q0", n, robot.name)
    if amplitude is not None:
        amplitude = finite_float(amplitude, "amplitude")
    if not (0.0 < settling_fraction < 1.0):
        raise ParameterError(f"settling_fraction must lie in (0, 1), got {settling_fraction!r}")
    check_tolerances(rtol, atol)
    engines = check_engines(robot, engines, allow_empty=True)
    x0 = np.concatenate([q0, np.zeros(n)])
    u0 = equilibrium_input(robot, q0, engine)
    model = linearize(robot, x0, u0, engine)
    A, B, C, D = model
    t_end = default_horizon(A) if t_end is None else check_horizon(t_end)
    n_in = B.shape[1]
    # kept per sample: the unit and the scaled linear responses and each engine's curves, (2n, n_in) each
    t = np.linspace(0.0, t_end, check_points(points, values_per_point=(2 + len(engines)) * 2 * n * n_in))

    unit = np.empty((len(t), 2 * n, n_in))  # the linear responses to unit steps
    for j in range(n_in):
        _, y = signal.step((A, B[:, [j]], C, D[:, [j]]), T=t)
        unit[:, :, j] = np.asarray(y).reshape(len(t), 2 * n)
    amplitude = default_amplitude(robot, unit) if amplitude is None else amplitude
    linear = amplitude * unit

    stable = is_hurwitz(A)
    if stable:
        final = amplitude * (D - C @ np.linalg.solve(A, B))
    else:
        final = np.full((2 * n, n_in), math.nan)
    info = tuple(tuple(step_info(t, linear[:, i, j], float(final[i, j]), settling_fraction) for j in range(n_in))
                 for i in range(2 * n))

    nonlinear = {}
    p = np.asarray(robot.input_gain, dtype=float)
    runs = [(e, j) for e in engines for j in range(n_in)]
    steps = [u0 + amplitude * np.eye(n_in)[j] for j in range(n_in)]  # the input of each experiment
    plan_seconds = check_cost("step_response", [(robot, e, x0, p * steps[j]) for e, j in runs], t_end, rtol)
    budget = Budget()
    escaped = {e: [math.nan] * n_in for e in engines}
    for e in engines:
        curves = np.empty_like(linear)
        for j in range(n_in):
            u = steps[j]
            k = runs.index((e, j))
            report = None if progress is None else (
                lambda s, k=k, e=e, j=j: progress(k * t_end + s, len(runs) * t_end,
                                                  f"nonlinear step, {e}, input {j + 1}/{n_in}"))
            escape = tol.STEP_ESCAPE * np.maximum(deflection_bounds(robot), np.abs(linear[:, :n, j]).max(axis=0))
            with planned(plan_seconds):
                y, _ = integrate(robot, e, x0, p * u, t, rtol, atol, progress=report, escape=escape, budget=budget)
            curves[:, :, j] = y[:, :2 * n] - x0
            gone = np.isnan(y[:, 0])
            escaped[e][j] = float(t[np.argmax(gone) - 1]) if gone.any() else math.nan
        nonlinear[e] = curves
    inputs = tuple(f"u{j + 1} ({name})" for j, name in enumerate(robot.joint_names))
    return StepResponse(robot.name, t, linear, nonlinear, info, model, x0, u0, amplitude, engine,
                        _state_labels(robot), inputs, stable, settling_fraction, rtol, atol,
                        escaped={e: tuple(v) for e, v in escaped.items()})
