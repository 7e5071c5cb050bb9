"""``dynval.validate``: a candidate engine against a reference engine, term by term (by default the
Euler-Lagrange engine against Pinocchio).

On seeded samples (within joint limits, plus the robot's named poses) it compares M, Mdot, C qd, g, h, tau,
qdd (forward dynamics), T, V, the passive forces, the C matrices and every body's world pose, and runs property
checks on each engine: M symmetric positive definite, Mdot - 2C skew-symmetric (each engine's own Mdot),
T = 1/2 qd^T M qd, h = C qd + g, and g = dV/dq against a central finite difference (on the first
:data:`FD_SAMPLES` random states and the named poses). The engines only ever get the same inputs; none sees
another's results.

Each property is a real check on both engines because the quantities come by
different routes: on the Lagrangian side C is built from dM/dq (Christoffel) while
Mdot and h come from differentiating M along the motion (Jacobian rates) and from
Lagrange's equation; T comes from body velocities, not from M. On Pinocchio's side
Mdot comes from RNEA derivatives (the symmetric part of d tau/d qd), C from computeCoriolisMatrix, h from
nonLinearEffects.

:func:`dynval.checks.model_check.validate_model` runs the same mechanism (same samples, same
comparisons, same property checks, same :class:`~dynval.checks.report.Report`) on a user's own
closed-form M, C, g and tau, given as plain numpy functions of one configuration.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .. import tolerances as tol
from ..engines.interface import QUANTITIES, Dynamics, provided
from ..engines.lagrange import engine_seconds, planned
from ..errors import DynvalError, ParameterError
from ..foundation.inputs import (
    OVERFLOW_INPUT,
    check_run_arguments,
    model_inputs,
    overflow_error,
    plural,
    require_finite,
)
from ..robot import Robot, load
from .frames import frames_row
from .lint import require_checkable
from .regressor_rows import regressor_rows
from .report import SINGULAR_NOTE, WIDENED, Check, Report, lint_findings, lint_lines, merge_rows
from .rows import compare, skipped, typical_size
from .sampling import SAMPLE_COORDINATE_LIMIT, draw_states, sample_ranges

# ------------------------------------------------------------------ sampling


@dataclasses.dataclass(frozen=True)
class States:
    """Sampled inputs, each (N, n): q, qd, qdd, tau; ``labels`` names each sample;
    ``fd_step`` (n,) the finite-difference step per joint (rad, or m scaled to the robot);
    ``index`` (N,) each sample's index in the whole run (random sample i: i; named pose k: samples + k)."""

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray
    labels: tuple
    fd_step: np.ndarray
    index: np.ndarray | None = None


#: :func:`validate` and :func:`dynval.validate_model` draw and compare the samples in chunks of this many random
#: states (the named poses join the first chunk), so that a check's memory does not grow with ``samples``: the
#: per-sample arrays of one chunk (both engines' terms, 2 nv finite-difference states per sample) are all it holds.
#: 1000 is the default ``samples``: a check of the default size is one chunk, drawn exactly as before chunking.
#: Measured: ``dynval check pelican --samples N`` peaks at 282 MB RSS for N = 1e3, 1e4 and 1e5 alike (before
#: chunking: 385 MB at 1e5, about +1 GB per 1e6 samples).
SAMPLE_CHUNK = 1000


def sample_states(robot: Robot, samples: int = 1000, seed: int = 0) -> States:
    """Seeded states: q uniform within the joint limits (continuous joints and unlimited
    revolute joints over [-pi, pi], unlimited prismatic over [-1, 1] m; limits beyond
    +-:data:`SAMPLE_COORDINATE_LIMIT` at it), then one row
    per named pose. qd is uniform in +-pi rad/s (revolute) or +-half the travel per
    second (prismatic), capped by the URDF velocity limit; qdd in +-2x that per
    second; tau in +-(robot mass x |g| x reach) per joint, at least 1.
    All at once: :func:`sample_chunks` gives the same first chunk, and the rest in bounded chunks.
    """
    return next(sample_chunks(robot, samples, seed, chunk=samples))


def sample_chunks(robot: Robot, samples: int = 1000, seed: int = 0, chunk: int | None = None):
    """:func:`sample_states` in chunks of at most ``chunk`` random states, from one seeded generator: the first
    chunk (its random states, then the named poses) is drawn exactly as ``sample_states(robot, min(samples,
    chunk), seed)``; each later chunk continues the generator. ``States.index`` gives each row's index in the
    whole run (random sample i: i, named pose k: samples + k) and ``labels`` its label. ``chunk`` defaults to
    :data:`SAMPLE_CHUNK`."""
    chunk = SAMPLE_CHUNK if chunk is None else chunk
    r = sample_ranges(robot)
    rng = np.random.default_rng(seed)
    first = min(samples, chunk)
    names = tuple(f"pose {name!r}" for name, _ in r.poses)
    index = np.concatenate([np.arange(first), samples + np.arange(len(r.poses))])
    yield _states(draw_states(rng, r, first, r.poses), tuple(f"random {i}" for i in range(first)) + names, index)
    for start in range(first, samples, chunk):
        rows = min(chunk, samples - start)
        yield _states(draw_states(rng, r, rows, ()), tuple(f"random {i}" for i in range(start, start + rows)),
                      np.arange(start, start + rows))


def _states(drawn: tuple, labels: tuple, index: np.ndarray) -> States:
    q, qd, qdd, tau, fd_step = drawn
    return States(q, qd, qdd, tau, labels, fd_step, index)


# ------------------------------------------------------------------ comparisons


def eigenvalues(M: np.ndarray) -> np.ndarray:
    """(N, n) ascending eigenvalues of the symmetric part of M (N, n, n), once per chunk and engine (``eig``)."""
    return np.linalg.eigvalsh(0.5 * (M + np.swapaxes(M, 1, 2)))


def conditioning_inflation(M: np.ndarray, rtol: float, eig: np.ndarray | None = None) -> np.ndarray:
    """Per-sample widening of the forward-dynamics tolerance, (N,) >= 1.

    Solving M qdd = b loses about cond(M) eps of relative accuracy in any backward-stable
    method, so two correct engines may differ by that much:
    ``max(1, COND_SAFETY * eps * cond(M) / rtol)``.
    """
    eig = eigenvalues(M) if eig is None else eig
    cond = np.abs(eig[:, -1]) / np.maximum(np.abs(eig[:, 0]), np.finfo(float).tiny)
    return np.maximum(1.0, tol.COND_SAFETY * np.finfo(float).eps * cond / max(rtol, np.finfo(float).tiny))


def engine_terms(engine: Dynamics, s: States) -> dict:
    """Everything the validator needs from one engine, on the same inputs (:meth:`Dynamics.terms`)."""
    return engine.terms(s.q, s.qd, s.qdd, s.tau)


def _fd_gravity(engine, q: np.ndarray, step: np.ndarray) -> np.ndarray:
    """dV/dq by central differences with step[j] on velocity coordinate j, (N, nv), through the engine's
    own ``integrate`` (q + e_j h for joints; a floating base moves along exp(e_j h)). All 2 nv N perturbed
    states go to the engine as one batch (one integrate, one potential_energy call)."""
    N, nv = len(q), len(step)
    E = np.einsum("jk,k->jk", np.eye(nv), step)  # row j: step j on coordinate j
    dv = np.concatenate([sign * np.repeat(E, N, axis=0) for sign in (1.0, -1.0)])  # (2 nv N, nv): j-major
    V = engine.potential_energy(engine.integrate(np.tile(q, (2 * nv, 1)), dv)).reshape(2, nv, N)
    return ((V[0] - V[1]) / (2 * step[:, None])).T


#: g = dV/dq (2 nv potential energies per state) runs on the random samples of run index below this and every named
#: pose. It is a property of the code, not of a state: g and V are smooth, so a wrong term is wrong on all but a
#: measure-zero set of configurations, and 100 i.i.d. uniform states miss an error that shows on a fraction p of
#: them with probability (1 - p)^100 (< 0.6 % for p = 5 %); g and V are still compared with the reference's on every
#: sample. Measured: tiago_dual's (nv 101) finite differences took 53 s of its 103 s check at 1000 samples.
FD_SAMPLES = 100


def properties(name, engine, terms, s: States, names, scales, rtol, atol_factor, skew=None, eig=None) -> list[Check]:
    """Property checks of one engine's ``terms``; each runs when its inputs are present (a user's model may give
    only some of M, C, g, tau). ``skew`` overrides the tolerance keywords of the Mdot - 2C test (a finite-difference
    Mdot); ``eig``: :func:`eigenvalues` of this engine's M. g = dV/dq runs on :data:`FD_SAMPLES` and the poses."""
    out = []
    kw = dict(rtol=rtol, atol_factor=atol_factor)
    M, C, Mdot = terms.get("M"), terms.get("C"), terms.get("Mdot")
    if M is not None:
        out.append(compare("M symmetric", name, M, np.swapaxes(M, 1, 2), names, scales["inertia"], **kw))
        out.append(positive_definite(name, M, eig))
    missing = [q for q in ("C", "Mdot") if q not in provided(engine)] if engine is not None else []
    if missing:
        out.append(skipped("Mdot - 2C skew", name, f"the {name} engine has no route for {missing[0]}", rtol))
    elif C is not None and Mdot is not None:
        S = Mdot - 2 * C
        opts = skew or dict(kw, note="S + S^T = 0 with S = Mdot - 2C (Mdot of this engine)")
        out.append(compare("Mdot - 2C skew", name, S + np.swapaxes(S, 1, 2), np.broadcast_to(0.0, S.shape), names,
                           scales["inertia rate"], **opts))
    if "T" in terms and M is not None:
        out.append(compare("T = 1/2 qd^T M qd", name, terms["T"], 0.5 * np.einsum("ni,nij,nj->n", s.qd, M, s.qd),
                           names, scales["energy"], **kw))
    derived = getattr(engine, "derived", {})
    if "C qd" in derived:
        out.append(skipped("h = C qd + g", name, f"the {name} engine's C qd is {derived['C qd']}", rtol))
    elif all(k in terms for k in ("h", "C qd", "g")):
        out.append(compare("h = C qd + g", name, terms["h"], terms["C qd"] + terms["g"], names, scales["force"], **kw))
    if "g" in terms and "V" in terms:
        fd = (np.arange(len(s.q)) if s.index is None else s.index) < FD_SAMPLES
        fd |= np.array([label.startswith("pose ") for label in s.labels], dtype=bool)  # the named poses
        on = "" if fd.all() else f"; on the first {FD_SAMPLES} random samples and the named poses"
        out.append(compare("g = dV/dq (finite diff.)", name, terms["g"][fd], _fd_gravity(engine, s.q[fd], s.fd_step),
                           names, scales["force"], rtol=tol.FD_RTOL, atol_factor=tol.FD_RTOL, mask=fd, skip=on[2:],
                           noise=tol.FD_ROUNDING * np.finfo(float).eps * np.abs(terms["V"]) / s.fd_step.min(),
                           note=f"central difference, step {tol.FD_STEP:g} rad or {tol.FD_STEP:g} x robot size{on}"))
    return out


def singular(M: np.ndarray, eig: np.ndarray | None = None) -> np.ndarray:
    """(N,) bool: M (N, n, n) is singular at the sample, its smallest eigenvalue at most
    ``tolerances.SINGULAR_RTOL`` times its largest (a massless subtree: forward dynamics undefined)."""
    eig = eigenvalues(M) if eig is None else eig
    return eig[:, 0] <= tol.SINGULAR_RTOL * np.maximum(eig[:, -1], 0.0)


def positive_definite(name: str, M: np.ndarray, eig: np.ndarray | None = None) -> Check:
    """The "M positive definite" row of engine ``name``: the smallest eigenvalue > 0 at every sample, except
    where M is singular (:func:`singular`: a massless subtree), where positive semi-definite (the smallest
    eigenvalue >= -SINGULAR_RTOL x the largest) is what a correct engine gives, and the note says so."""
    eig = eigenvalues(M) if eig is None else eig
    top = np.maximum(eig[:, -1], 0.0)
    flat = eig[:, 0] <= tol.SINGULAR_RTOL * top
    ok = np.where(flat, eig[:, 0] >= -tol.SINGULAR_RTOL * top, eig[:, 0] > 0)
    worst = int(np.argmin(eig[:, 0]))
    cond = float(eig[worst, 0] / eig[worst, -1]) if eig[worst, -1] > 0 else -math.inf
    note = f"smallest eigenvalue {eig[worst, 0]:.3g}, ratio to largest {cond:.3g}"
    if flat.any():
        note += (f"; {SINGULAR_NOTE} at {plural(int(flat.sum()), 'sample')}: positive semi-definite there "
                 "(a massless subtree)")
    return Check("M positive definite", name, max(0.0, -float(eig[:, 0].min())), max(0.0, -cond), 0.0, 0.0,
                 bool(np.all(ok)), worst, "", note, order=-cond)


#: the quantities :func:`validate` compares, in report order
COMPARED = ("M", "Mdot", "C qd", "g", "h", "tau", "qdd", "T", "V", "B qd + K q")


def prepare(robot_or_name, samples, rtol, atol_factor, seed=0, **engines):
    """The robot and its lint report, after refusing bad arguments (:func:`check_arguments`) and
    what cannot be checked (:func:`dynval.checks.lint.require_checkable`, which raises with the reason)."""
    check_run_arguments(samples, rtol, atol_factor, seed, **engines)
    robot = robot_or_name if isinstance(robot_or_name, Robot) else load(robot_or_name)
    return robot, require_checkable(robot)


def setup(robot_or_name, samples, rtol, atol_factor, seed=0) -> tuple[Robot, list[str]]:
    """The robot and its non-blocking lint errors as lines (:func:`prepare`)."""
    robot, lint = prepare(robot_or_name, samples, rtol, atol_factor, seed)
    return robot, lint_lines(lint)


def sampling_notes(robot) -> list[str]:
    """A note per joint whose limits lie beyond +-:data:`SAMPLE_COORDINATE_LIMIT` (sampled within it)."""
    return [f"joint {j.name!r}: limits {j.lower:g} .. {j.upper:g} are sampled within +-{SAMPLE_COORDINATE_LIMIT:g} "
            f"{'m' if j.type == 'prismatic' else 'rad'} (float64 cannot sample or differentiate wider)"
            for j in robot.coordinates
            if max(abs(j.lower), abs(j.upper)) > SAMPLE_COORDINATE_LIMIT
            and (math.isfinite(j.lower) and math.isfinite(j.upper))]


def scales_of(P: dict, s: States) -> dict:
    """The robot's typical size of each quantity family, from the reference's values."""
    return {
        "inertia": typical_size(P["M"]), "force": typical_size(P["tau"]),
        "acceleration": typical_size(P.get("qdd", ())), "energy": typical_size(P["T"]) + typical_size(P["V"]),
        "inertia rate": typical_size(P["M"]) * typical_size(s.qd),
    }


def qdd_note(widest: float, skipped: int) -> str:
    """The qdd row's note: the widest tolerance widening for cond(M) (when > 1), the samples skipped where M is
    singular (when any)."""
    parts = [f"{WIDENED} up to {widest:.3g}x for cond(M) (ill-conditioned M)"] if widest > 1.0 else []
    if skipped:
        parts.append(f"{SINGULAR_NOTE} at {plural(skipped, 'sample')}: forward dynamics skipped there")
    return "; ".join(parts)


def comparisons(candidate: dict, reference: dict, names, scales, rtol, atol_factor, label: str = "both",
                solvable=None, absent: dict | None = None, inflate=None) -> list[Check]:
    """Terms of the candidate against the reference's, for each of :data:`COMPARED` the candidate has; the rows'
    engine is ``label``. ``solvable`` (N,) bool: the samples where M is not singular, the only ones whose "qdd"
    the two dicts hold (default: every sample). ``absent`` {quantity: why}: the quantities an engine has no route
    for, each a skipped row that says why (:func:`absent_quantities`); ``inflate`` (N,): :func:`inflation`, when
    known."""
    absent = absent or {}
    out = []
    kw = dict(rtol=rtol, atol_factor=atol_factor)
    solvable = np.ones(len(reference["M"]), dtype=bool) if solvable is None else solvable
    inflate = inflation(reference["M"], solvable, rtol) if inflate is None else inflate
    for quantity in COMPARED:
        if quantity in absent:
            out.append(skipped(quantity, label, absent[quantity], rtol))
            continue
        if quantity not in candidate:
            continue
        extra = {}
        if quantity == "qdd":
            extra = dict(inflate=inflate, mask=solvable, note=qdd_note(inflate.max(), int((~solvable).sum())),
                         skip=f"{SINGULAR_NOTE} (a massless subtree) at every sample: forward dynamics undefined")
        out.append(compare(quantity, label, candidate[quantity], reference[quantity], names,
                           scales[tol.FAMILY[quantity]], **kw, **extra))
    return out


def coriolis_row(C, C_ref, skew_checks, cqd_check, names, scales, rtol, atol_factor, label: str = "both") -> Check:
    """The C matrices compared; C is not unique, so a difference passes when every
    engine's Mdot - 2C skew test (``skew_checks``) and the C qd comparison passed."""
    c = compare("C", label, C, C_ref, names, scales[tol.FAMILY["C"]], rtol=rtol, atol_factor=atol_factor)
    if c.passed:
        return c
    skew_ok = bool(skew_checks) and all(p.passed for p in skew_checks)
    cqd_ok = cqd_check is not None and cqd_check.passed
    return dataclasses.replace(c, passed=skew_ok and cqd_ok, note="C matrices differ (a different factorisation); " + (
        "both satisfy Mdot = C + C^T and agree on C qd" if skew_ok and cqd_ok
        else "and Mdot = C + C^T or C qd fails, see below"))


def with_worst_states(checks: list[Check], s: States) -> list[Check]:
    """Each row with its worst sample's state (q, qd, qdd, tau of the sampled states ``s``, as lists), label, and
    index in the whole run (``s.index``: the rows' ``worst_sample`` index ``s`` on entry)."""
    index = np.arange(len(s.q)) if s.index is None else s.index
    return [dataclasses.replace(c, worst_state={k: getattr(s, k)[c.worst_sample].tolist()
                                                for k in ("q", "qd", "qdd", "tau")},
                                worst_sample=int(index[c.worst_sample]), worst_label=s.labels[c.worst_sample])
            if 0 <= c.worst_sample < len(s.q) and not c.skipped else c for c in checks]


def validate(robot_or_name, samples: int = 1000, seed: int = 0, *, rtol: float = tol.RTOL,
             atol_factor: float = tol.ATOL_FACTOR, reference: Dynamics | None = None,
             candidate: Dynamics | None = None, engines=None) -> Report:
    """Cross-check a candidate engine against a reference engine on seeded samples.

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
    reference : Dynamics, optional
        The engine taken as right; default ``robot.pinocchio``.
    candidate : Dynamics, optional
        The engine under test; default ``robot.lagrangian`` (the hand-written Euler-Lagrange
        engine). Any :class:`dynval.engines.interface.Dynamics`: a faulty copy (fault injection), the
        symbolic engine of :mod:`dynval.symbolic`, ...
    engines : sequence of str or Dynamics, optional
        The engines to compare, every pair of them (names as :data:`dynval.robot.ENGINES`, or engines), the first
        the reference and the second the candidate, in place of ``reference`` and ``candidate``; default
        ``robot.default_engines`` (MuJoCo too for an MJCF file) when neither of those is given. The rows of the
        first two are labelled "both", those of another pair "B vs A"; each engine's properties once.

    Returns
    -------
    Report
        ``report.passed`` is True when every comparison and property check passed;
        ``report.lint`` lists the robot's non-blocking lint errors. A quantity an engine has no route for
        (MuJoCo's C) is a skipped row that says so.

    Examples
    --------
    >>> r = validate("pendulum", samples=10)
    >>> r.passed, r.check("M").max_abs < 1e-15, len(r.checks)
    (True, True, 28)
    """
    robot, lint = prepare(robot_or_name, samples, rtol, atol_factor, seed, candidate=candidate, reference=reference)
    every = engine_list(robot, engines, reference, candidate)
    reference, candidate = every[:2]
    pairs = [(a, b, "both" if (i, j) == (0, 1) else f"{b.name} vs {a.name}")
             for i, a in enumerate(every) for j, b in enumerate(every) if i < j]
    names = robot.joint_names
    rows, first, widest, flat, reach = None, None, 1.0, 0, {}
    fd = 2 * robot.nv * (min(samples, FD_SAMPLES) + len(robot.poses))  # g = dV/dq's states, configuration only
    plan = planned(sum(engine_seconds(e, samples + len(robot.poses)) + engine_seconds(e, fd, velocities=False)
                       for e in every))  # compile or not, for all the work of the check
    with plan, np.errstate(over="ignore", invalid="ignore", divide="ignore"):  # overflow is named: overflow_error
        for s in sample_chunks(robot, samples, seed):
            require_finite(robot, {k: getattr(s, k) for k in ("q", "qd", "qdd", "tau")}, "the sampled")
            terms, solvable, eig = chunk_terms(robot, every, s)
            P = terms[0]
            if first is None:
                first, scales = s, scales_of(P, s)
            inflate = inflation(P["M"], solvable, rtol, eig)
            props = [p for k, e in enumerate(every) for p in properties(e.name, e, terms[k], s, names, scales, rtol,
                                                                        atol_factor, eig=eig if k == 0 else None)]
            checks = []
            for a, b, label in pairs:
                A, B, absent = terms[every.index(a)], terms[every.index(b)], absent_quantities(a, b)
                pair = comparisons(B, A, names, scales, rtol, atol_factor, label=label, solvable=solvable,
                                   absent=absent, inflate=inflate)
                skews = [p for p in props if p.quantity == "Mdot - 2C skew" and p.engine in (a.name, b.name)]
                cqd = next((c for c in pair if c.quantity == "C qd"), None)
                pair.append(coriolis_row(B["C"], A["C"], skews, cqd, names, scales, rtol, atol_factor, label=label)
                            if "C" not in absent else skipped("C", label, absent["C"], rtol))
                row, reach[label] = frames_row(a, b, s.q, rtol, atol_factor, reach.get(label), label=label)
                checks += pair + [row]
            widest = max(widest, float(np.max(inflate[solvable], initial=1.0)))
            flat += int((~solvable).sum())
            if s is first:
                props += regressor_rows(robot, candidate, reference, s, scales, rtol, atol_factor, terms[1::-1])
            rows = merge_rows(rows, with_worst_states(checks + props, s))
    rows = [dataclasses.replace(c, note=qdd_note(widest, flat)) if c.quantity == "qdd" and not c.skipped
            and c.engine == "both" else c for c in rows]
    parser = [f"Pinocchio's URDF parser said (while building its model): {m}"
              for m in getattr(reference, "parser_messages", ())]
    engine_notes = [note for e in every for note in getattr(e, "notes", ())]
    singular_note = [f"{SINGULAR_NOTE} at {flat} of {samples + len(robot.poses)} samples (smallest eigenvalue "
                     f"<= {tol.SINGULAR_RTOL:g} x largest: a massless subtree): forward dynamics (qdd) is not "
                     "compared there; M, g, tau, T, V and the properties are"] if flat else []
    return Report(robot.name, names, samples, seed, list(first.labels), rows, lint_lines(lint),
                  list(robot.notes) + sampling_notes(robot) + parser + engine_notes + singular_note, robot.nq,
                  robot.nv, robot.floating_base, n_poses=len(robot.poses), lint_findings=lint_findings(lint))


def engine_list(robot, engines, reference, candidate) -> tuple:
    """The engines :func:`validate` compares (see its ``engines``); a one-line ParameterError for fewer than two,
    a repeated one, or ``engines`` beside ``reference`` or ``candidate``."""
    if engines is None:
        if reference is None and candidate is None:
            return tuple(robot.engine(name) for name in robot.default_engines)
        return (robot.pinocchio if reference is None else reference,
                robot.lagrangian if candidate is None else candidate)
    if reference is not None or candidate is not None:
        raise ParameterError("engines: give the engines to compare, or a reference and a candidate, not both")
    every = tuple(robot.engine(e) if isinstance(e, str) else e for e in engines)
    labels = [e.name for e in every]
    if len(every) < 2 or len(set(labels)) != len(labels):
        raise ParameterError(f"engines: name two or more different engines, got {', '.join(labels) or 'none'}")
    return every


def absent_quantities(*engines) -> dict[str, str]:
    """{quantity: why it is not compared} for the quantities one of ``engines`` has no route for
    (:func:`~dynval.engines.interface.provided`)."""
    out = {}
    for e in engines:
        for quantity in QUANTITIES:
            if quantity not in provided(e) and quantity not in out:
                out[quantity] = f"the {e.name} engine has no route for {quantity}"
    return out


def inflation(M, solvable, rtol, eig=None) -> np.ndarray:
    """(N,) the qdd tolerance's widening (:func:`conditioning_inflation`) on the ``solvable`` samples, else 1."""
    out = np.ones(len(solvable))
    out[solvable] = conditioning_inflation(M[solvable], rtol, None if eig is None else eig[solvable])
    return out


#: every quantity but forward dynamics (which needs M^-1: computed only where M is not singular)
NO_FORWARD_DYNAMICS = tuple(q for q in QUANTITIES if q != "qdd")


def chunk_terms(robot, engines: tuple, s: States) -> tuple[list[dict], np.ndarray, np.ndarray]:
    """Every engine's terms on the chunk ``s`` (the first engine is the reference), each what it provides, (N,)
    bool the samples where the reference's M is not singular ("qdd" holds only those rows), and (N, n) the
    :func:`eigenvalues` of the reference's M. An input that overflows
    (the engines' inputs or the reference's terms inf or NaN) raises :func:`overflow_error`; another engine that
    raises, a one-line DynvalError naming it."""
    reference = engines[0]

    def terms(engine, states, quantities):
        quantities = tuple(q for q in quantities if q in provided(engine))
        try:
            return engine.terms(states.q, states.qd, states.qdd, states.tau, quantities=quantities)
        except DynvalError as e:
            if "NaN or inf" in str(e) and any(x > OVERFLOW_INPUT for _, x in model_inputs(robot)):
                raise overflow_error(robot, f"the {engine.name} engine's {str(e).split()[0]}") from None
            if engine is reference:
                raise
            raise DynvalError(f"{robot.name}: {engine.name} engine failed: {e}") from None

    P = terms(reference, s, NO_FORWARD_DYNAMICS)
    require_finite(robot, P, f"{reference.name}'s")
    eig = eigenvalues(P["M"])
    solvable = ~singular(P["M"], eig=eig)
    sub = dataclasses.replace(s, **{k: getattr(s, k)[solvable] for k in ("q", "qd", "qdd", "tau")})
    P["qdd"] = terms(reference, sub, ("qdd",))["qdd"] if solvable.any() else np.zeros((0, robot.nv))
    out = [P]
    for engine in engines[1:]:
        if solvable.all():
            out.append(terms(engine, s, QUANTITIES))
            continue
        L = terms(engine, s, NO_FORWARD_DYNAMICS)
        L["qdd"] = terms(engine, sub, ("qdd",))["qdd"] if solvable.any() else np.zeros((0, robot.nv))
        out.append(L)
    return out, solvable, eig
