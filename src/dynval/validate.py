"""``dynval.validate``: Pinocchio against the Euler-Lagrange engine, term by term.

On seeded samples (within joint limits, plus the robot's named poses) it compares
M, Mdot, C qd, g, h, tau, qdd (forward dynamics), T, V, the passive forces and the C
matrices, and runs property checks on each engine: M symmetric positive definite,
Mdot - 2C skew-symmetric (each engine's own Mdot), T = 1/2 qd^T M qd, h = C qd + g,
and g = dV/dq against a central finite difference. The two engines only ever get
the same inputs; neither sees the other's results.

Each property is a real check on both engines because the quantities come by
different routes: on the Lagrangian side C is built from dM/dq (Christoffel) while
Mdot and h come from differentiating M along the motion (Jacobian rates) and from
Lagrange's equation; T comes from body velocities, not from M. On Pinocchio's side
Mdot comes from RNEA derivatives, C from computeCoriolisMatrix, h from
nonLinearEffects.

:func:`validate_model` runs the same mechanism (same samples, same comparisons, same
property checks, same :class:`Report`) on a user's own closed-form M, C, g and tau,
given as plain numpy functions of one configuration.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from . import tolerances as tol
from .errors import DynvalError, ParameterError
from .lint import require_checkable
from .robot import Robot, load


@dataclass(frozen=True)
class Check:
    """One row of a report.

    ``engine`` is "both" for a comparison (the candidate, i.e. the Lagrangian engine or
    a user's model, against the Pinocchio reference) or the engine a property check ran
    on ("pinocchio", "lagrangian", or "model" for :func:`validate_model`). Errors are max-abs over entries and samples;
    ``max_rel`` divides by the sample's reference norm, or by the robot's scale
    of the quantity when that is larger (so that a reference near zero does not make
    rounding look like a 100 % error). ``worst_sample`` indexes the
    report's ``samples``; ``worst_entry`` names joints (row, column for matrices).
    """

    quantity: str
    engine: str
    max_abs: float
    max_rel: float
    rtol: float
    atol: float
    passed: bool
    worst_sample: int
    worst_entry: str = ""
    note: str = ""


@dataclass
class Report:
    """Result of :func:`validate`; ``passed`` is True when every check passed."""

    robot: str
    joint_names: tuple
    n_samples: int
    seed: int
    samples: list = field(default_factory=list)
    checks: list = field(default_factory=list)

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    def failures(self) -> list[Check]:
        return [c for c in self.checks if not c.passed]

    def check(self, quantity: str, engine: str = "both") -> Check:
        """The row for ``quantity`` on ``engine``."""
        for c in self.checks:
            if c.quantity == quantity and c.engine == engine:
                return c
        raise KeyError((quantity, engine))

    def to_dict(self) -> dict:
        return {"robot": self.robot, "passed": self.passed, "joint_names": list(self.joint_names),
                "n_samples": self.n_samples, "seed": self.seed, "samples": self.samples,
                "checks": [asdict(c) for c in self.checks]}

    def __str__(self) -> str:
        from .report import to_text

        return to_text(self)


# ------------------------------------------------------------------ sampling


@dataclass(frozen=True)
class States:
    """Sampled inputs, each (N, n): q, qd, qdd, tau; ``labels`` names each sample;
    ``fd_step`` (n,) the finite-difference step per joint (rad, or m scaled to the robot)."""

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray
    labels: tuple
    fd_step: np.ndarray


def sample_states(robot: Robot, samples: int = 1000, seed: int = 0) -> States:
    """Seeded states: q uniform within the joint limits (continuous joints and unlimited
    revolute joints over [-pi, pi], unlimited prismatic over [-1, 1] m), then one row
    per named pose. qd is uniform in +-pi rad/s (revolute) or +-half the travel per
    second (prismatic), capped by the URDF velocity limit; qdd in +-2x that per
    second; tau in +-(robot mass x |g| x reach) per joint, at least 1.
    """
    m = robot.model
    rng = np.random.default_rng(seed)
    lo = np.array([j.lower for j in m.joints], dtype=float)
    hi = np.array([j.upper for j in m.joints], dtype=float)
    default = np.where(m.revolute, math.pi, 1.0)
    unlimited = ~(np.isfinite(lo) & np.isfinite(hi))
    lo, hi = np.where(unlimited, -default, lo), np.where(unlimited, default, hi)
    vel = np.where(m.revolute, math.pi, np.maximum((hi - lo) / 2, 1e-3))
    vlim = np.array([j.velocity for j in m.joints], dtype=float)
    vel = np.where(np.isfinite(vlim) & (vlim > 0), np.minimum(vel, vlim), vel)
    reach = float(np.sum(np.linalg.norm(m.placement[:, :3, 3], axis=-1)) + np.max(np.linalg.norm(m.com, axis=-1), initial=0.0))
    force = max(1.0, m.total_mass * float(np.linalg.norm(robot.gravity)) * max(reach, 1.0))
    poses = list(robot.poses.items())
    N = samples + len(poses)
    q = rng.uniform(lo, hi, size=(N, m.n))
    for k, (_, pose) in enumerate(poses):
        q[samples + k] = pose
    qd = rng.uniform(-1.0, 1.0, size=(N, m.n)) * vel
    qdd = rng.uniform(-1.0, 1.0, size=(N, m.n)) * 2.0 * vel
    tau = rng.uniform(-1.0, 1.0, size=(N, m.n)) * force
    labels = tuple(f"random {i}" for i in range(samples)) + tuple(f"pose {name!r}" for name, _ in poses)
    length = max(reach, 1e-3)  # prismatic steps scale with the robot, angles do not
    fd_step = np.where(m.revolute, tol.FD_STEP, tol.FD_STEP * length)
    return States(q, qd, qdd, tau, labels, fd_step)


# ------------------------------------------------------------------ comparisons


def _entry_name(names, shape, flat: int) -> str:
    if len(shape) == 0:
        return ""
    idx = np.unravel_index(flat, shape)
    return ", ".join(names[i] for i in idx)


def compare(quantity, engine, value, reference, names, scale, *, rtol, atol_factor, note="", inflate=None,
            noise=None) -> Check:
    """Compare ``value`` with ``reference`` (both (N,) for scalars, or (N, n) / (N, n, n))
    sample by sample; the worst sample is the one with the largest error/bound ratio.
    ``inflate`` (N,) >= 1 widens the bound per sample (forward dynamics of an
    ill-conditioned M, see :func:`conditioning_inflation`); ``noise`` (N,) adds the
    reference's own rounding error (a finite difference's ``eps |V| / h``)."""
    value, reference = np.asarray(value, dtype=float), np.asarray(reference, dtype=float)
    N = value.shape[0]
    diff = np.abs(value - reference).reshape(N, -1)
    err = diff.max(axis=1)
    ref = np.abs(reference).reshape(N, -1).max(axis=1)
    atol = atol_factor * scale
    bound = (atol + rtol * ref) * (1.0 if inflate is None else inflate) + (0.0 if noise is None else noise)
    safe = np.where(bound > 0, bound, 1.0)
    ratio = np.where(bound > 0, err / safe, np.where(err > 0, np.inf, 0.0))
    worst = int(np.argmax(ratio))
    entry = _entry_name(names, value.shape[1:], int(np.argmax(diff[worst])))
    floor = atol / rtol if rtol > 0 else 0.0  # = the robot's scale when atol_factor == rtol
    denom = np.maximum(ref, floor)
    rel = err / np.where(denom > 0, denom, 1.0)
    return Check(quantity, engine, float(err.max()), float(rel.max()), rtol, atol,
                 bool(np.all(err <= bound)), worst, entry, note)


def conditioning_inflation(M: np.ndarray, rtol: float) -> np.ndarray:
    """Per-sample widening of the forward-dynamics tolerance, (N,) >= 1.

    Solving M qdd = b loses about cond(M) eps of relative accuracy in any backward-stable
    method, so two correct engines may differ by that much:
    ``max(1, COND_SAFETY * eps * cond(M) / rtol)``.
    """
    eig = np.linalg.eigvalsh(0.5 * (M + np.swapaxes(M, 1, 2)))
    cond = np.abs(eig[:, -1]) / np.maximum(np.abs(eig[:, 0]), np.finfo(float).tiny)
    return np.maximum(1.0, tol.COND_SAFETY * np.finfo(float).eps * cond / max(rtol, np.finfo(float).tiny))


def _scale(values) -> float:
    """Median over samples of max|value| (a robot's typical size of a quantity)."""
    v = np.abs(np.asarray(values, dtype=float)).reshape(len(values), -1)
    return float(np.median(v.max(axis=1))) if v.size else 0.0


def _engine_terms(engine, s: States) -> dict:
    """Everything the validator needs from one engine, on the same inputs."""
    M = engine.mass_matrix(s.q)
    C = engine.coriolis_matrix(s.q, s.qd)
    return {
        "M": M, "C": C, "Mdot": engine.mass_matrix_derivative(s.q, s.qd),
        "C qd": np.einsum("nij,nj->ni", C, s.qd), "g": engine.gravity(s.q),
        "h": engine.nonlinear_effects(s.q, s.qd),
        "tau": engine.inverse_dynamics(s.q, s.qd, s.qdd),
        "qdd": engine.forward_dynamics(s.q, s.qd, s.tau),
        "T": engine.kinetic_energy(s.q, s.qd), "V": engine.potential_energy(s.q),
        "B qd + K q": engine.passive_forces(s.q, s.qd),
    }


def _fd_gravity(engine, q: np.ndarray, step: np.ndarray) -> np.ndarray:
    """dV/dq by central differences with step[j] on joint j, (N, n)."""
    N, n = q.shape
    out = np.empty((N, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = step[j]
        out[:, j] = (engine.potential_energy(q + e) - engine.potential_energy(q - e)) / (2 * step[j])
    return out


def _properties(name, engine, terms, s: States, names, scales, rtol, atol_factor, skew=None) -> list[Check]:
    """Property checks of one engine's ``terms``; each runs when its inputs are present
    (a user's model may give only some of M, C, g, tau). ``skew`` overrides the
    tolerance keywords of the Mdot - 2C test (a finite-difference Mdot)."""
    out = []
    kw = dict(rtol=rtol, atol_factor=atol_factor)
    M, C, Mdot = terms.get("M"), terms.get("C"), terms.get("Mdot")
    if M is not None:
        out.append(compare("M symmetric", name, M, np.swapaxes(M, 1, 2), names, scales["inertia"], **kw))
        eig = np.linalg.eigvalsh(0.5 * (M + np.swapaxes(M, 1, 2)))
        worst = int(np.argmin(eig[:, 0]))
        cond = float(eig[worst, 0] / eig[worst, -1]) if eig[worst, -1] > 0 else -math.inf
        out.append(Check("M positive definite", name, max(0.0, -float(eig[:, 0].min())), max(0.0, -cond),
                         0.0, 0.0, bool(eig[:, 0].min() > 0), worst, "",
                         f"smallest eigenvalue {eig[worst, 0]:.3g}, ratio to largest {cond:.3g}"))
    if C is not None and Mdot is not None:
        S = Mdot - 2 * C
        opts = skew or dict(kw, note="S + S^T = 0 with S = Mdot - 2C (Mdot of this engine)")
        out.append(compare("Mdot - 2C skew", name, S + np.swapaxes(S, 1, 2), np.zeros_like(S), names,
                           scales["inertia rate"], **opts))
    if "T" in terms and M is not None:
        out.append(compare("T = 1/2 qd^T M qd", name, terms["T"], 0.5 * np.einsum("ni,nij,nj->n", s.qd, M, s.qd),
                           names, scales["energy"], **kw))
    if all(k in terms for k in ("h", "C qd", "g")):
        out.append(compare("h = C qd + g", name, terms["h"], terms["C qd"] + terms["g"], names, scales["force"], **kw))
    if "g" in terms and "V" in terms:
        out.append(compare("g = dV/dq (finite diff.)", name, terms["g"], _fd_gravity(engine, s.q, s.fd_step), names,
                           scales["force"], rtol=tol.FD_RTOL, atol_factor=tol.FD_RTOL,
                           noise=tol.FD_ROUNDING * np.finfo(float).eps * np.abs(terms["V"]) / s.fd_step.min(),
                           note=f"central difference, step {tol.FD_STEP:g} rad or {tol.FD_STEP:g} x robot size"))
    return out


#: the quantities :func:`validate` compares, in report order
COMPARED = ("M", "Mdot", "C qd", "g", "h", "tau", "qdd", "T", "V", "B qd + K q")


def _setup(robot_or_name, samples, rtol, atol_factor) -> Robot:
    """The robot, after refusing what cannot be checked and bad arguments."""
    robot = robot_or_name if isinstance(robot_or_name, Robot) else load(robot_or_name)
    require_checkable(robot)  # refuse, with the reason, what cannot be cross-checked (dynval.lint)
    if not isinstance(samples, (int, np.integer)) or isinstance(samples, bool) or samples < 1:
        raise ParameterError(f"samples must be a positive integer, got {samples!r}")
    if not (rtol >= 0 and atol_factor >= 0):
        raise ParameterError(f"rtol and atol_factor must be >= 0, got rtol={rtol!r}, atol_factor={atol_factor!r}")
    return robot


def _scales(P: dict, s: States) -> dict:
    """The robot's typical size of each quantity family, from the reference's values."""
    return {
        "inertia": _scale(P["M"]), "force": _scale(P["tau"]), "acceleration": _scale(P["qdd"]),
        "energy": _scale(P["T"]) + _scale(P["V"]), "inertia rate": _scale(P["M"]) * _scale(s.qd),
    }


def _comparisons(L: dict, P: dict, names, scales, rtol, atol_factor) -> list[Check]:
    """Candidate ``L`` against reference ``P``, for each of :data:`COMPARED` that ``L`` has."""
    out = []
    kw = dict(rtol=rtol, atol_factor=atol_factor)
    inflate = conditioning_inflation(P["M"], rtol)
    for q in COMPARED:
        if q not in L:
            continue
        extra = {}
        if q == "qdd":
            extra["inflate"] = inflate
            if inflate.max() > 1.0:
                extra["note"] = f"tolerance widened up to {inflate.max():.3g}x for cond(M) (ill-conditioned M)"
        out.append(compare(q, "both", L[q], P[q], names, scales[tol.FAMILY[q]], **kw, **extra))
    return out


def _coriolis_row(C, C_ref, skew_checks, cqd_check, names, scales, rtol, atol_factor) -> Check:
    """The C matrices compared; C is not unique, so a difference passes when every
    engine's Mdot - 2C skew test (``skew_checks``) and the C qd comparison passed."""
    c = compare("C", "both", C, C_ref, names, scales[tol.FAMILY["C"]], rtol=rtol, atol_factor=atol_factor)
    if c.passed:
        return c
    skew_ok = bool(skew_checks) and all(p.passed for p in skew_checks)
    cqd_ok = cqd_check is not None and cqd_check.passed
    return Check(c.quantity, c.engine, c.max_abs, c.max_rel, c.rtol, c.atol, skew_ok and cqd_ok,
                 c.worst_sample, c.worst_entry,
                 "C matrices differ (a different factorisation); " + (
                     "both satisfy Mdot = C + C^T and agree on C qd" if skew_ok and cqd_ok
                     else "and Mdot = C + C^T or C qd fails, see below"))


def validate(robot_or_name, samples: int = 1000, seed: int = 0, *, rtol: float = tol.RTOL,
             atol_factor: float = tol.ATOL_FACTOR, lagrangian=None, pinocchio=None) -> Report:
    """Cross-check Pinocchio and the Lagrangian engine on seeded samples.

    Parameters
    ----------
    robot_or_name : Robot or str
        A robot, or anything :func:`dynval.load` accepts.
    samples : int
        Number of random states (the named poses are added).
    seed : int
        Seed of the state sampler (numpy default_rng).
    rtol, atol_factor : float
        See :mod:`dynval.tolerances`.
    lagrangian, pinocchio : engine, optional
        Replacements for ``robot.lagrangian`` / ``robot.pinocchio`` (fault injection,
        a third implementation); anything with the same methods.

    Returns
    -------
    Report
        ``report.passed`` is True when every comparison and property check passed.
    """
    robot = _setup(robot_or_name, samples, rtol, atol_factor)
    lag = robot.lagrangian if lagrangian is None else lagrangian
    pin = robot.pinocchio if pinocchio is None else pinocchio
    s = sample_states(robot, samples, seed)
    names = robot.joint_names
    P = _engine_terms(pin, s)
    try:
        L = _engine_terms(lag, s)
    except DynvalError as e:
        raise DynvalError(f"{robot.name}: Lagrangian engine failed: {e}") from None
    scales = _scales(P, s)
    report = Report(robot.name, names, samples, seed, list(s.labels))
    report.checks += _comparisons(L, P, names, scales, rtol, atol_factor)
    props = _properties("pinocchio", pin, P, s, names, scales, rtol, atol_factor)
    props += _properties("lagrangian", lag, L, s, names, scales, rtol, atol_factor)
    skews = [p for p in props if p.quantity == "Mdot - 2C skew"]
    report.checks.append(_coriolis_row(L["C"], P["C"], skews, report.check("C qd"), names, scales, rtol, atol_factor))
    report.checks += props
    return report


# ------------------------------------------------------------------ a user's own model

#: the functions :func:`validate_model` checks: name -> (arguments, result shape as text)
MODEL_FUNCTIONS = {"M": (("q",), "(n, n)"), "C": (("q", "qd"), "(n, n)"), "g": (("q",), "(n,)"),
                   "tau": (("q", "qd", "qdd"), "(n,)")}


def _one_line(e: BaseException) -> str:
    text = " ".join(str(e).split())
    return f"{type(e).__name__}: {text}" if text else type(e).__name__


def _call_model(name: str, fn, args: list, n: int) -> np.ndarray:
    """``fn`` (a user's function of one configuration) on every sample: (N, n, n) or (N, n).

    Each call gets fresh (n,) float arrays. An exception, a non-numeric result, a wrong
    shape or a non-finite value raises a one-line :class:`DynvalError` naming ``name``.
    """
    argnames, shape_text = MODEL_FUNCTIONS[name]
    shape = (n, n) if shape_text == "(n, n)" else (n,)
    sig = f"{name}({', '.join(argnames)})"
    N = args[0].shape[0]
    out = np.empty((N,) + shape)
    for k in range(N):
        try:
            value = fn(*(np.array(a[k], dtype=float) for a in args))
        except (Exception, SystemExit) as e:  # user code: whatever it raises (or exits with) is one line
            raise DynvalError(f"model function {sig} raised {_one_line(e)} (sample {k})") from None
        try:
            if np.iscomplexobj(value):
                raise TypeError("complex")
            a = np.asarray(value, dtype=float)
        except Exception:  # anything that does not turn into a real float array
            raise DynvalError(f"model function {sig} returned {type(value).__name__}, "
                              f"not a numeric array of shape {shape} (real floats)") from None
        if a.shape != shape and not (a.size == 1 and int(np.prod(shape)) == 1):
            raise DynvalError(f"model function {sig} returned shape {a.shape}; expected {shape} "
                              f"(n = {n} joints, one configuration per call)")
        if not np.all(np.isfinite(a)):
            raise DynvalError(f"model function {sig} returned NaN or inf at sample {k}")
        out[k] = a.reshape(shape)
    return out


def validate_model(robot_or_urdf, M=None, C=None, g=None, tau=None, *, samples: int = 1000, seed: int = 0,
                   rtol: float = tol.RTOL, atol_factor: float = tol.ATOL_FACTOR, pinocchio=None) -> Report:
    """Check a hand-derived closed-form model against Pinocchio.

    The same seeded samples (:func:`sample_states`), comparisons (:func:`compare`) and
    property checks as :func:`validate`, and the same :class:`Report`, with the user's
    functions in place of the Lagrangian engine. Each function takes one configuration
    (plain numpy arrays of shape (n,), joints in ``robot.joint_names`` order, rad or m
    and their rates) and returns numpy:

    - ``M(q) -> (n, n)``: inertia matrix, kg m^2 (rotors' armature included);
    - ``C(q, qd) -> (n, n)``: Coriolis matrix, C qd the Coriolis and centrifugal force;
    - ``g(q) -> (n,)``: gravity vector dV/dq (gravity only, no springs), N m or N;
    - ``tau(q, qd, qdd) -> (n,)``: inverse dynamics ``M qdd + C qd + g + B qd + K q``
      (joint damping B and catalogue springs K included, as in :func:`validate`).

    Rows: ``M`` (with "M symmetric" and "M positive definite" on the model), ``C qd``
    and ``C``, ``g``, ``tau`` against Pinocchio, and the skew test
    ``S + S^T = 0``, ``S = Mdot - 2C``. With M given, Mdot is the central difference
    of the user's M along the motion, ``(M(q + h qd) - M(q - h qd)) / (2 h)`` with
    ``h = MODEL_MDOT_STEP`` (s), tested at ``MODEL_MDOT_RTOL`` (both in
    :mod:`dynval.tolerances`); with C alone, Pinocchio's Mdot (RNEA derivatives) at
    ``rtol``. A C that differs from Pinocchio's passes when the skew test and C qd pass
    (C is not unique). The skew test catches a C whose entries do not come from
    Christoffel symbols of M even where C qd is only slightly off.

    Parameters
    ----------
    robot_or_urdf : Robot or str
        A robot, or anything :func:`dynval.load` accepts (catalogue name, URDF path).
    M, C, g, tau : callable, optional
        The user's functions; at least one.
    samples, seed, rtol, atol_factor, pinocchio
        As for :func:`validate`.

    Returns
    -------
    Report
        ``report.passed`` is True when every row passed.

    Raises
    ------
    dynval.errors.DynvalError
        No function given, a non-callable, or a function that raises or returns the
        wrong shape (one line naming it).

    Examples
    --------
    >>> import numpy as np
    >>> r = validate_model("pendulum", M=lambda q: np.array([[1.0]]),
    ...                    g=lambda q: np.array([9.81 * np.sin(q[0])]), samples=20)
    >>> r.passed, [c.quantity for c in r.checks]
    (True, ['M', 'g', 'M symmetric', 'M positive definite'])
    """
    given = {k: f for k, f in (("M", M), ("C", C), ("g", g), ("tau", tau)) if f is not None}
    if not given:
        raise ParameterError("validate_model needs at least one of M, C, g, tau (callables)")
    for k, f in given.items():
        if not callable(f):
            raise ParameterError(f"{k} must be a callable {k}({', '.join(MODEL_FUNCTIONS[k][0])}), "
                                 f"got {type(f).__name__}")
    robot = _setup(robot_or_urdf, samples, rtol, atol_factor)
    pin = robot.pinocchio if pinocchio is None else pinocchio
    s = sample_states(robot, samples, seed)
    names, n = robot.joint_names, robot.nv
    P = _engine_terms(pin, s)
    scales = _scales(P, s)
    U = {}
    if "M" in given:
        U["M"] = _call_model("M", given["M"], [s.q], n)
    if "C" in given:
        U["C"] = _call_model("C", given["C"], [s.q, s.qd], n)
        U["C qd"] = np.einsum("nij,nj->ni", U["C"], s.qd)
    if "g" in given:
        U["g"] = _call_model("g", given["g"], [s.q], n)
    if "tau" in given:
        U["tau"] = _call_model("tau", given["tau"], [s.q, s.qd, s.qdd], n)
    skew = None
    if "C" in given and "M" in given:
        h = tol.MODEL_MDOT_STEP
        plus = _call_model("M", given["M"], [s.q + h * s.qd], n)
        minus = _call_model("M", given["M"], [s.q - h * s.qd], n)
        U["Mdot"] = (plus - minus) / (2 * h)
        noise = tol.FD_ROUNDING * np.finfo(float).eps * np.abs(U["M"]).reshape(len(s.q), -1).max(axis=1) / h
        skew = dict(rtol=tol.MODEL_MDOT_RTOL, atol_factor=tol.MODEL_MDOT_RTOL, noise=noise,
                    note=f"S + S^T = 0, S = Mdot - 2C, Mdot by central difference of M along qd (step {h:g} s)")
    elif "C" in given:
        U["Mdot"] = P["Mdot"]
        skew = dict(rtol=rtol, atol_factor=atol_factor, note="S + S^T = 0, S = Mdot - 2C, Mdot from Pinocchio (no M given)")
    report = Report(robot.name, names, samples, seed, list(s.labels))
    report.checks += _comparisons({k: v for k, v in U.items() if k != "Mdot"}, P, names, scales, rtol, atol_factor)
    props = _properties("model", None, U, s, names, scales, rtol, atol_factor, skew=skew)
    if "C" in U:
        skews = [p for p in props if p.quantity == "Mdot - 2C skew"]
        report.checks.append(_coriolis_row(U["C"], P["C"], skews, report.check("C qd"), names, scales, rtol, atol_factor))
    report.checks += props
    return report
