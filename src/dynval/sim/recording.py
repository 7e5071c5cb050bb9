"""Synthetic measurement logs: a "truth" robot tracking a trajectory in closed loop, as a joint-torque log.

The truth (a robot, e.g. a URDF with changed inertials written by
:func:`dynval.identification.urdf_inertials.write_inertials`) is simulated by an engine that is not dynval's
Lagrangian one (Pinocchio's ABA, ``robot.pinocchio.forward_dynamics``, by default; MuJoCo's forward dynamics
with ``engine="mujoco"``), with friction in the plant:

    M(q) qdd + h(q, qd) + B qd + K q + Fv qd + Fc tanh(qd / w) = tau,

the URDF's damping B and the catalogue's springs K included (the engine's forward dynamics holds them), Fv
viscous (N m s/rad), Fc Coulomb (N m) per joint; sign(qd) is smoothed to tanh(qd / w), w =
``COULOMB_WIDTH`` (0.01 rad/s, well below an excitation's speeds of about 1 rad/s), or wider where a fixed RK4
step would otherwise be unstable (w >= Fc h / (RK4_SAFE m_j), said in the log's comments; m_j below).

Controller: PD + feedforward from the truth model, tau = tau_ff(t) + Kp (q_r - q) + Kd (qd_r - qd), with
tau_ff = ID(q_r, qd_r, qdd_r) + Fv qd_r + Fc tanh(qd_r / w) (the engine's inverse dynamics, damping and
springs included, and the friction, along the reference) and Kp_j = m_j wn^2, Kd_j = 2 zeta wn m_j, with
m_j = 1 / max (M^-1)_jj over the reference (the inertia joint j moves when the others are free: panda's joint 1
has M_11 = 1.04 but 1 / (M^-1)_11 = 0.038 kg m^2, and gains from M_11 made RK4 at 200 Hz diverge), wn = 2 pi
``BANDWIDTH``, zeta = ``DAMPING_RATIO``.
Why PD + feedforward, not computed torque: the feedforward is one batched inverse-dynamics call over every
time the integrator needs, before it starts, so each RK4 stage costs one forward-dynamics call (Pinocchio's
adapter spends about 0.3 ms per single-state call); the model-based feedforward keeps the tracking error
small (the tests bound it); identification uses the measured q and tau only, never the reference.

Integration: classic RK4 at a fixed step h, ``substeps`` = ceil(``internal_rate`` / ``rate``) steps per sample
(``INTERNAL_RATE`` 1 kHz by default), the reference a quintic Hermite interpolant of the trajectory's q, qd,
qdd (cubic splines of q where qd, qdd are absent). The torque logged at a sample is the controller's output
at that instant (RK4's first stage), plus seeded Gaussian noise (``torque_noise`` N m, per joint);
q is the state, quantised to the encoder's step (2 pi / 2^bits rad; a prismatic joint 1 m / 2^bits).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import InputError, ParameterError, UnsupportedModelError
from ..foundation.inputs import finite_float

#: sample rate of a log by default, Hz
DEFAULT_RATE = 1000.0
#: the integrator's rate by default, Hz: RK4 steps of 1 ms against the closed loop's 2 pi 5 Hz = 31 rad/s
#: (wn h = 0.03; RK4 is stable to |lambda h| < 2.78)
INTERNAL_RATE = 1000.0
#: the PD loop's natural frequency, Hz, and damping ratio (critically damped)
BANDWIDTH = 5.0
DAMPING_RATIO = 1.0
#: Coulomb friction's smoothing speed w of tanh(qd / w), rad/s or m/s
COULOMB_WIDTH = 0.01
#: the Coulomb term's stiffness Fc / (w m_j) is kept below RK4_SAFE / h (RK4's real-axis stability bound is
#: 2.78; half of it leaves room for the PD loop's own poles)
RK4_SAFE = 1.4
#: the gains and the Coulomb widths take the joints' inertia from about this many poses along the reference
REFERENCE_POSES = 20
#: torque noise by default, N m (a strain-gauge joint torque sensor's noise is of this order)
DEFAULT_TORQUE_NOISE = 0.05
#: encoder resolution by default, bits per revolution (2^16 counts: 96 urad)
DEFAULT_ENCODER_BITS = 16
#: a prismatic joint's encoder counts 2^bits per PRISMATIC_REVOLUTION metres
PRISMATIC_REVOLUTION = 1.0
#: at most this many integrator steps in one recording: RK4 makes 4 forward-dynamics calls a step, about 1.2 ms
#: through Pinocchio's adapter on panda, so 20 min (MuJoCo's adapter: 3.5x faster on pelican)
MAX_STEPS = 10**6
#: the engines that may simulate a truth (not the Lagrangian one, which identification uses)
ENGINES = ("pinocchio", "mujoco")


class Recording(dict):
    """A synthetic log: the contract's columns, name -> (N,) array (``t``, ``q_<joint>``, ``tau_<joint>``, with
    ``derivatives`` also ``qd_<joint>``, ``qdd_<joint>`` of the plant), and ``comments`` (what made it),
    ``tracking_error`` (n,) max |q - q_r| per joint (rad or m, before quantisation), ``coulomb_width`` (n,)."""

    comments: list
    tracking_error: np.ndarray
    coulomb_width: np.ndarray


def write_log(columns: dict, path, comments=()) -> None:
    """Write ``columns`` (name -> 1-D array, all of one length) to ``path``: ``.npz`` (numpy's savez) by its suffix,
    else CSV (one header row, a row per sample, each number the shortest that reads back exactly, ``comments``
    as ``#`` lines first).

    >>> import tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "log.csv")
    >>> write_log({"t": np.array([0.0, 0.5]), "q_j": np.array([1.0, 2.0])}, p, ["made by hand"])
    >>> open(p).read().splitlines()
    ['# made by hand', 't,q_j', '0.0,1.0', '0.5,2.0']
    """
    names = list(columns)
    data = [np.asarray(columns[k], dtype=float) for k in names]
    if not data or any(x.ndim != 1 or len(x) != len(data[0]) for x in data):
        raise ParameterError("write_log: columns must be 1-D arrays of one length")
    path = Path(path)
    try:
        if path.suffix.lower() == ".npz":
            np.savez(path, **dict(zip(names, data)))
            return
        with open(path, "w", encoding="utf-8") as f:
            f.writelines(f"# {line}\n" for line in comments)
            f.write(",".join(names) + "\n")
            f.writelines(",".join(map(repr, row)) + "\n" for row in np.column_stack(data).tolist())
    except OSError as e:
        raise ParameterError(f"cannot write {path}: {e.strerror}") from None


def read_trajectory(path) -> dict:
    """The columns of a trajectory or log file (CSV with ``#`` comments, or .npz), name -> (N,) array; a one-line
    InputError for a file that cannot be read or has a non-number."""
    path = Path(path)
    try:
        if path.suffix.lower() == ".npz":
            with np.load(path) as z:
                return {k: np.asarray(z[k], dtype=float) for k in z.files}
        lines = [line for line in path.read_text(encoding="utf-8").splitlines() if line.strip()
                 and not line.lstrip().startswith("#")]
    except (OSError, ValueError, UnicodeDecodeError) as e:
        raise InputError(f"{path}: cannot read it: {getattr(e, 'strerror', None) or e}") from None
    if len(lines) < 2:
        raise InputError(f"{path}: expected a header row and at least one row of numbers")
    names = [c.strip() for c in lines[0].split(",")]
    try:
        data = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])
    except ValueError as e:
        raise InputError(f"{path}: not a number: {e}") from None
    if data.ndim != 2 or data.shape[1] != len(names):
        raise InputError(f"{path}: every row must have {len(names)} values, as the header")
    return {k: data[:, i] for i, k in enumerate(names)}


def _reference(trajectory: dict, names, source: str):
    """t (N,), and a function of times -> (q, qd, qdd) (M, n): quintic Hermite of q, qd, qdd (cubic splines of
    q where qd or qdd are absent)."""
    from scipy.interpolate import CubicSpline

    if "t" not in trajectory:
        raise InputError(f"{source}: no column 't'")
    missing = [f"q_{n}" for n in names if f"q_{n}" not in trajectory]
    if missing:
        raise InputError(f"{source}: no column {missing[0]!r} (the truth's joints: {', '.join(names)})")
    t = np.asarray(trajectory["t"], dtype=float)
    cols = [np.column_stack([trajectory[f"{p}_{n}"] for n in names]) if all(f"{p}_{n}" in trajectory for n in names)
            else None for p in ("q", "qd", "qdd")]
    if len(t) < 4 or not np.all(np.isfinite(t)) or not np.all(np.diff(t) > 0):
        raise InputError(f"{source}: 't' must increase strictly over at least 4 samples")
    if not all(np.all(np.isfinite(c)) for c in cols if c is not None):
        raise InputError(f"{source}: NaN or inf in the trajectory")
    if cols[1] is None or cols[2] is None:
        spline = CubicSpline(t, cols[0], axis=0)
        return t, lambda s: (spline(s), spline(s, 1), spline(s, 2))
    return t, lambda s: quintic_hermite(t, *cols, s)


def quintic_hermite(t: np.ndarray, y: np.ndarray, yd: np.ndarray, ydd: np.ndarray, s: np.ndarray) -> tuple:
    """(y, y', y'') at times ``s`` (M,) of the piecewise quintic that takes the values ``y``, first derivatives ``yd``
    and second ``ydd`` (N, n) at the knots ``t`` (N,) (the one quintic per interval that matches all six; scipy's
    ``BPoly.from_derivatives`` of the same data, which builds each interval in Python, 4000 intervals a second).
    A time outside [t_0, t_N-1] extends the first or last interval's polynomial.

    On an interval of length h, with u = (s - t_i) / h, Delta = y_i+1 - y_i and the ends' derivatives scaled,
    v = h y', a = h^2 y'':  p(u) = y_i + v_i u + a_i u^2 / 2 + c3 u^3 + c4 u^4 + c5 u^5 with
    c3 = 10 Delta - 6 v_i - 4 v_i+1 - (3 a_i - a_i+1) / 2, c4 = -15 Delta + 8 v_i + 7 v_i+1 + (3 a_i - 2 a_i+1) / 2,
    c5 = 6 Delta - 3 (v_i + v_i+1) - (a_i - a_i+1) / 2.

    >>> t = np.array([0.0, 1.0, 3.0])   # y = s^3 (y' = 3 s^2, y'' = 6 s): a quintic reproduces it exactly
    >>> y, yd, ydd = quintic_hermite(t, t[:, None] ** 3, 3 * t[:, None] ** 2, 6 * t[:, None], np.array([0.5, 2.0]))
    >>> y.ravel().tolist(), yd.ravel().tolist(), ydd.ravel().tolist()
    ([0.125, 8.0], [0.75, 12.0], [3.0, 12.0])
    """
    i = np.clip(np.searchsorted(t, s, side="right") - 1, 0, len(t) - 2)
    h = (t[i + 1] - t[i])[:, None]
    u = (s - t[i])[:, None] / h
    y0, y1, v0, v1 = y[i], y[i + 1], h * yd[i], h * yd[i + 1]
    a0, a1 = h * h * ydd[i], h * h * ydd[i + 1]
    d = y1 - y0
    c3 = 10 * d - 6 * v0 - 4 * v1 - (3 * a0 - a1) / 2
    c4 = -15 * d + 8 * v0 + 7 * v1 + (3 * a0 - 2 * a1) / 2
    c5 = 6 * d - 3 * (v0 + v1) - (a0 - a1) / 2
    value = y0 + u * (v0 + u * (a0 / 2 + u * (c3 + u * (c4 + u * c5))))
    slope = v0 + u * (a0 + u * (3 * c3 + u * (4 * c4 + u * 5 * c5)))
    curve = a0 + u * (6 * c3 + u * (12 * c4 + u * 20 * c5))
    return value, slope / h, curve / (h * h)


def _per_joint(value, n: int, name: str) -> np.ndarray:
    """A scalar or (n,) of non-negative finite numbers, as (n,); a one-line ParameterError naming ``name``."""
    a = np.broadcast_to(np.asarray(value, dtype=float), (n,)) if np.ndim(value) == 0 else np.asarray(value, float)
    if a.shape != (n,) or not np.all(np.isfinite(a)) or np.any(a < 0):
        raise ParameterError(f"{name} must be a non-negative number or {n} of them, got {value!r}")
    return np.array(a)


def record(truth, trajectory, *, rate: float = DEFAULT_RATE, friction=None, torque_noise=DEFAULT_TORQUE_NOISE,
           encoder_bits=DEFAULT_ENCODER_BITS, seed: int = 0, engine: str = "pinocchio",
           internal_rate: float = INTERNAL_RATE, derivatives: bool = False) -> Recording:
    """A synthetic log of ``truth`` (a Robot, or a name or path for :func:`dynval.load`) tracking ``trajectory``
    (columns name -> array, an :class:`~dynval.identification.excite.Excitation`, or a CSV/.npz path: ``t`` and
    ``q_<joint>``, ideally ``qd_``, ``qdd_``), sampled at ``rate`` Hz from the trajectory's first time to its
    last (module docstring: plant, controller, integrator, sensors).

    ``friction`` (Fv, Fc), each a scalar or one per joint (N m s/rad, N m; None: none); ``torque_noise`` the
    standard deviation, N m (scalar or per joint; 0 or None: none); ``encoder_bits`` per revolution (None: q
    unquantised); ``derivatives`` also logs the plant's qd, qdd.

    >>> rec = record("pelican", {"t": [0, 1, 2, 3], "q_q1": [0, 0.1, 0.2, 0.3], "q_q2": [0, 0, 0, 0]}, rate=100.0,
    ...              torque_noise=0, encoder_bits=None)
    >>> len(rec["t"]), sorted(rec)[:3], bool(rec.tracking_error.max() < 1e-3)
    (301, ['q_q1', 'q_q2', 't'], True)
    """
    from ..robot import Robot, load

    rate = finite_float(rate, "rate")
    internal_rate = finite_float(internal_rate, "internal_rate")
    for name, x in (("rate", rate), ("internal_rate", internal_rate)):
        if not x > 0:
            raise ParameterError(f"{name} must be a positive number of samples per second, got {x!r}")
    if engine not in ENGINES:
        raise ParameterError(f"engine must be one of {', '.join(ENGINES)} (not the Lagrangian engine, which "
                             f"identification uses), got {engine!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ParameterError(f"seed must be a non-negative integer, got {seed!r}")
    if encoder_bits is not None and (isinstance(encoder_bits, bool) or not isinstance(encoder_bits, (int, np.integer))
                                     or not 1 <= encoder_bits <= 64):
        raise ParameterError(f"encoder_bits must be an integer from 1 to 64, or None, got {encoder_bits!r}")
    truth = truth if isinstance(truth, Robot) else load(truth)
    if truth.floating_base:
        raise UnsupportedModelError(f"{truth.name}: a floating base cannot be recorded (its base wrench needs contact "
                                    "forces: out of scope)")
    names, n = truth.joint_names, truth.nv
    fv, fc = (np.zeros(n), np.zeros(n)) if friction is None else _friction(friction, n)
    noise = _per_joint(0.0 if torque_noise is None else torque_noise, n, "torque_noise")
    source = str(trajectory) if isinstance(trajectory, (str, Path)) else "trajectory"
    if isinstance(trajectory, (str, Path)):
        trajectory = read_trajectory(trajectory)
    elif hasattr(trajectory, "columns") and callable(trajectory.columns):
        trajectory = trajectory.columns()
    t_traj, ref = _reference({k: np.asarray(v, dtype=float) for k, v in trajectory.items()}, names, source)
    substeps = max(1, math.ceil(internal_rate / rate - 1e-9))
    h = 1.0 / (rate * substeps)
    samples = int(math.floor((t_traj[-1] - t_traj[0]) * rate + 1e-9)) + 1
    if (samples - 1) * substeps > MAX_STEPS:
        raise ParameterError(f"{(samples - 1) * substeps} integrator steps, more than dynval takes ({MAX_STEPS}); "
                             "lower the rate or shorten the trajectory")
    dyn = truth.engine(engine)
    times = t_traj[0] + np.arange(2 * (samples - 1) * substeps + 1) * (h / 2)  # every RK4 stage's time
    times[-1] = min(times[-1], t_traj[-1])
    q_r, qd_r, qdd_r = ref(times)
    M = dyn.mass_matrix(q_r[::max(1, len(times) // REFERENCE_POSES)])
    m_eff = 1.0 / np.diagonal(np.linalg.inv(M), axis1=1, axis2=2).max(axis=0)
    width = np.maximum(COULOMB_WIDTH, fc * h / (RK4_SAFE * m_eff))
    tau_ff = dyn.inverse_dynamics(q_r, qd_r, qdd_r) + fv * qd_r + fc * np.tanh(qd_r / width)
    wn = 2 * math.pi * BANDWIDTH
    kp, kd = m_eff * wn**2, 2 * DAMPING_RATIO * wn * m_eff

    def stage(k, q, qd):  # controller output and plant acceleration at stage time index k
        tau = tau_ff[k] + kp * (q_r[k] - q) + kd * (qd_r[k] - qd)
        return tau, dyn.forward_dynamics(q, qd, tau - fv * qd - fc * np.tanh(qd / width))

    Q, QD, QDD, TAU = (np.empty((samples, n)) for _ in range(4))
    q, qd = q_r[0].copy(), qd_r[0].copy()
    for i in range(samples):
        k = 2 * i * substeps
        Q[i], QD[i] = q, qd
        TAU[i], QDD[i] = stage(k, q, qd)
        if i == samples - 1:
            break
        for s in range(substeps):
            k = 2 * (i * substeps + s)
            a1 = QDD[i] if s == 0 else stage(k, q, qd)[1]
            v2 = qd + 0.5 * h * a1
            a2 = stage(k + 1, q + 0.5 * h * qd, v2)[1]
            v3 = qd + 0.5 * h * a2
            a3 = stage(k + 1, q + 0.5 * h * v2, v3)[1]
            v4 = qd + h * a3
            a4 = stage(k + 2, q + h * v3, v4)[1]
            q = q + h / 6 * (qd + 2 * v2 + 2 * v3 + v4)
            qd = qd + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
    rng = np.random.default_rng(seed)
    tau_meas = TAU + rng.standard_normal(TAU.shape) * noise
    q_meas = Q if encoder_bits is None else _quantise(Q, truth, encoder_bits)
    t = t_traj[0] + np.arange(samples) / rate
    out = Recording({"t": t})
    out.update({f"q_{j}": q_meas[:, i] for i, j in enumerate(names)})
    out.update({f"tau_{j}": tau_meas[:, i] for i, j in enumerate(names)})
    if derivatives:
        out.update({f"qd_{j}": QD[:, i] for i, j in enumerate(names)})
        out.update({f"qdd_{j}": QDD[:, i] for i, j in enumerate(names)})
    out.tracking_error = np.abs(Q - q_r[::2 * substeps][:samples]).max(axis=0)
    out.coulomb_width = width
    out.comments = [
        f"dynval record {truth.name} ({truth.urdf_path}): {engine}'s forward dynamics, RK4 at {1 / h:g} Hz, sampled "
        f"at {rate:g} Hz, {samples} samples",
        f"controller: PD ({BANDWIDTH:g} Hz, damping ratio {DAMPING_RATIO:g}) + feedforward from the truth model; "
        f"max tracking error {out.tracking_error.max():.3g}",
        "friction (viscous N m s/rad, Coulomb N m, tanh width rad/s): " + (", ".join(
            f"{j} {fv[i]:g} {fc[i]:g} {width[i]:.3g}" for i, j in enumerate(names))
            if friction is not None else "none"),
        f"torque noise (N m, Gaussian, seed {seed}): " + ", ".join(f"{x:g}" for x in noise),
        "encoder: " + ("unquantised" if encoder_bits is None else f"{encoder_bits} bits per revolution "
                       f"({2 * math.pi / 2**encoder_bits:.3g} rad; prismatic "
                       f"{PRISMATIC_REVOLUTION / 2**encoder_bits:.3g} m)"),
    ]
    return out


def _friction(friction, n: int):
    """(Fv, Fc) (n,) each from ``friction`` (a pair of scalars or per-joint arrays)."""
    try:
        fv, fc = friction
    except (TypeError, ValueError):
        raise ParameterError(f"friction must be (viscous, Coulomb), got {friction!r}") from None
    return _per_joint(fv, n, "friction (viscous)"), _per_joint(fc, n, "friction (Coulomb)")


def _quantise(q: np.ndarray, truth, bits: int) -> np.ndarray:
    """q (N, n) rounded to the encoder's step: 2 pi / 2^bits rad, PRISMATIC_REVOLUTION / 2^bits m."""
    revolute = truth.model.revolute[list(truth.model.independent)]
    step = np.where(revolute, 2 * math.pi, PRISMATIC_REVOLUTION) / 2.0**bits
    return np.round(q / step) * step
