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

    ``engine`` is "both" for a comparison (lagrangian vs pinocchio reference) or the
    engine a property check ran on. Errors are max-abs over entries and samples;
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


def _properties(name, engine, terms, s: States, names, scales, rtol, atol_factor) -> list[Check]:
    M, C, Mdot = terms["M"], terms["C"], terms["Mdot"]
    out = []
    kw = dict(rtol=rtol, atol_factor=atol_factor)
    out.append(compare("M symmetric", name, M, np.swapaxes(M, 1, 2), names, scales["inertia"], **kw))
    eig = np.linalg.eigvalsh(0.5 * (M + np.swapaxes(M, 1, 2)))
    worst = int(np.argmin(eig[:, 0]))
    cond = float(eig[worst, 0] / eig[worst, -1]) if eig[worst, -1] > 0 else -math.inf
    out.append(Check("M positive definite", name, max(0.0, -float(eig[:, 0].min())), max(0.0, -cond),
                     0.0, 0.0, bool(eig[:, 0].min() > 0), worst, "",
                     f"smallest eigenvalue {eig[worst, 0]:.3g}, ratio to largest {cond:.3g}"))
    S = Mdot - 2 * C
    out.append(compare("Mdot - 2C skew", name, S + np.swapaxes(S, 1, 2), np.zeros_like(S), names,
                       scales["inertia rate"], rtol=rtol, atol_factor=atol_factor,
                       note="S + S^T = 0 with S = Mdot - 2C (Mdot of this engine)"))
    out.append(compare("T = 1/2 qd^T M qd", name, terms["T"], 0.5 * np.einsum("ni,nij,nj->n", s.qd, M, s.qd),
                       names, scales["energy"], **kw))
    out.append(compare("h = C qd + g", name, terms["h"], terms["C qd"] + terms["g"], names, scales["force"], **kw))
    out.append(compare("g = dV/dq (finite diff.)", name, terms["g"], _fd_gravity(engine, s.q, s.fd_step), names,
                       scales["force"], rtol=tol.FD_RTOL, atol_factor=tol.FD_RTOL,
                       noise=tol.FD_ROUNDING * np.finfo(float).eps * np.abs(terms["V"]) / s.fd_step.min(),
                       note=f"central difference, step {tol.FD_STEP:g} rad or {tol.FD_STEP:g} x robot size"))
    return out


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
    robot = robot_or_name if isinstance(robot_or_name, Robot) else load(robot_or_name)
    require_checkable(robot)  # refuse, with the reason, what cannot be cross-checked (dynval.lint)
    if not isinstance(samples, (int, np.integer)) or isinstance(samples, bool) or samples < 1:
        raise ParameterError(f"samples must be a positive integer, got {samples!r}")
    if not (rtol >= 0 and atol_factor >= 0):
        raise ParameterError(f"rtol and atol_factor must be >= 0, got rtol={rtol!r}, atol_factor={atol_factor!r}")
    lag = robot.lagrangian if lagrangian is None else lagrangian
    pin = robot.pinocchio if pinocchio is None else pinocchio
    s = sample_states(robot, samples, seed)
    names = robot.joint_names
    P = _engine_terms(pin, s)
    try:
        L = _engine_terms(lag, s)
    except DynvalError as e:
        raise DynvalError(f"{robot.name}: Lagrangian engine failed: {e}") from None
    scales = {
        "inertia": _scale(P["M"]), "force": _scale(P["tau"]), "acceleration": _scale(P["qdd"]),
        "energy": _scale(P["T"]) + _scale(P["V"]), "inertia rate": _scale(P["M"]) * _scale(s.qd),
    }
    report = Report(robot.name, names, samples, seed, list(s.labels))
    kw = dict(rtol=rtol, atol_factor=atol_factor)
    inflate = conditioning_inflation(P["M"], rtol)
    for q in ("M", "Mdot", "C qd", "g", "h", "tau", "qdd", "T", "V", "B qd + K q"):
        extra = {}
        if q == "qdd" and inflate.max() > 1.0:
            extra = dict(inflate=inflate, note=f"tolerance widened up to {inflate.max():.3g}x for cond(M) (ill-conditioned M)")
        elif q == "qdd":
            extra = dict(inflate=inflate)
        report.checks.append(compare(q, "both", L[q], P[q], names, scales[tol.FAMILY[q]], **kw, **extra))
    props = _properties("pinocchio", pin, P, s, names, scales, rtol, atol_factor)
    props += _properties("lagrangian", lag, L, s, names, scales, rtol, atol_factor)
    c = compare("C", "both", L["C"], P["C"], names, scales[tol.FAMILY["C"]], **kw)
    if not c.passed:
        skew_ok = all(p.passed for p in props if p.quantity == "Mdot - 2C skew")
        cqd_ok = report.check("C qd").passed
        c = Check(c.quantity, c.engine, c.max_abs, c.max_rel, c.rtol, c.atol, skew_ok and cqd_ok,
                  c.worst_sample, c.worst_entry,
                  "C matrices differ (a different factorisation); " + (
                      "both satisfy Mdot = C + C^T and agree on C qd" if skew_ok and cqd_ok
                      else "and Mdot = C + C^T or C qd fails, see below"))
    report.checks.append(c)
    report.checks += props
    return report
