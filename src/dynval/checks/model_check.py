"""``dynval.validate_model``: a user's own closed-form M, C, g, tau against Pinocchio.

The same mechanism as :func:`dynval.validate` (same samples, comparisons, property
checks and :class:`~dynval.checks.report.Report`), with the user's numpy functions of one
configuration in place of the candidate engine. With M given, Mdot is a central
difference of the user's M along the motion (``tolerances.MODEL_MDOT_STEP``), so the
Mdot - 2C skew test checks that the user's C comes from the Christoffel symbols of M.
"""

from __future__ import annotations

import numpy as np

from .. import tolerances as tol
from ..engines.interface import Dynamics
from ..errors import DynvalError, ParameterError, one_line
from .report import Report, lint_findings, lint_lines, merge_rows
from .validate import (
    NO_FORWARD_DYNAMICS,
    comparisons,
    coriolis_row,
    prepare,
    properties,
    sample_chunks,
    scales_of,
    with_worst_states,
)

#: the engine label of validate_model's comparison rows (the user's model against Pinocchio)
MODEL_COMPARISON = "model vs pinocchio"
#: the functions :func:`validate_model` checks: name -> (arguments, result shape as text)
MODEL_FUNCTIONS = {"M": (("q",), "(n, n)"), "C": (("q", "qd"), "(n, n)"), "g": (("q",), "(n,)"),
                   "tau": (("q", "qd", "qdd"), "(n,)")}


def call_model(name: str, fn, args: list, n: int) -> np.ndarray:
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
            raise DynvalError(f"model function {sig} raised {one_line(e)} (sample {k})") from None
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


def model_functions(caller: str, **functions) -> dict:
    """The user's functions that were given ({name: callable}, :data:`MODEL_FUNCTIONS` names), refusing none at
    all or a non-callable with a one-line ParameterError (``caller`` names the API function)."""
    given = {k: f for k, f in functions.items() if f is not None}
    if not given:
        raise ParameterError(f"{caller} needs at least one of M, C, g, tau (callables)")
    for k, f in given.items():
        if not callable(f):
            raise ParameterError(f"{k} must be a callable {k}({', '.join(MODEL_FUNCTIONS[k][0])}), "
                                 f"got {type(f).__name__}")
    return given


def model_terms(given: dict, s, n: int) -> dict:
    """The user's functions on the sampled states ``s``: {"M", "C", "C qd", "g", "tau": (N, n, n) or (N, n)}
    for those given (C qd from C), each by :func:`call_model`."""
    U = {}
    if "M" in given:
        U["M"] = call_model("M", given["M"], [s.q], n)
    if "C" in given:
        U["C"] = call_model("C", given["C"], [s.q, s.qd], n)
        U["C qd"] = np.einsum("nij,nj->ni", U["C"], s.qd)
    if "g" in given:
        U["g"] = call_model("g", given["g"], [s.q], n)
    if "tau" in given:
        U["tau"] = call_model("tau", given["tau"], [s.q, s.qd, s.qdd], n)
    return U


def validate_model(robot_or_urdf, M=None, C=None, g=None, tau=None, *, samples: int = 1000, seed: int = 0,
                   rtol: float = tol.RTOL, atol_factor: float = tol.ATOL_FACTOR,
                   reference: Dynamics | None = None) -> Report:
    """Check a hand-derived closed-form model against Pinocchio.

    The same seeded samples (:func:`~dynval.checks.validate.sample_states`), comparisons
    (:func:`~dynval.checks.validate.compare`) and property checks as :func:`dynval.validate`, and the same
    :class:`~dynval.checks.report.Report`, with the user's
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
    samples, seed, rtol, atol_factor, reference
        As for :func:`dynval.validate`.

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
    given = model_functions("validate_model", M=M, C=C, g=g, tau=tau)
    robot, lint = prepare(robot_or_urdf, samples, rtol, atol_factor, seed, reference=reference)
    reference = robot.pinocchio if reference is None else reference
    names, n = robot.joint_names, robot.nv
    rows, first = None, None
    for s in sample_chunks(robot, samples, seed):  # bounded memory for any samples, as validate
        P = reference.terms(s.q, s.qd, s.qdd, s.tau, quantities=NO_FORWARD_DYNAMICS)  # no M^-1: M may be singular
        if first is None:
            first, scales = s, scales_of(P, s)
        rows = merge_rows(rows, with_worst_states(model_rows(given, reference, P, s, names, n, scales, rtol,
                                                                 atol_factor), s))
    return Report(robot.name, names, samples, seed, list(first.labels), rows, lint=lint_lines(lint),
                  notes=list(robot.notes), nq=robot.nq, nv=robot.nv, floating_base=robot.floating_base,
                  comparison=MODEL_COMPARISON, n_poses=len(robot.poses), lint_findings=lint_findings(lint))


def model_rows(given: dict, reference, P: dict, s, names, n: int, scales: dict, rtol, atol_factor) -> list:
    """The rows of :func:`validate_model` on one chunk ``s`` of states, ``P`` the ``reference``'s terms there."""
    U = model_terms(given, s, n)
    skew = None
    if "C" in given and "M" in given:
        h = tol.MODEL_MDOT_STEP
        plus = call_model("M", given["M"], [reference.integrate(s.q, h * s.qd)], n)  # q (+) h qd: q + h qd on
        minus = call_model("M", given["M"], [reference.integrate(s.q, -h * s.qd)], n)  # joints, exp on a base
        U["Mdot"] = (plus - minus) / (2 * h)
        noise = tol.FD_ROUNDING * np.finfo(float).eps * np.abs(U["M"]).reshape(len(s.q), -1).max(axis=1) / h
        skew = dict(rtol=tol.MODEL_MDOT_RTOL, atol_factor=tol.MODEL_MDOT_RTOL, noise=noise,
                    note=f"S + S^T = 0, S = Mdot - 2C, Mdot by central difference of M along qd (step {h:g} s)")
    elif "C" in given:
        U["Mdot"] = P["Mdot"]
        skew = dict(rtol=rtol, atol_factor=atol_factor,
                    note="S + S^T = 0, S = Mdot - 2C, Mdot from Pinocchio (no M given)")
    checks = comparisons({k: v for k, v in U.items() if k != "Mdot"}, P, names, scales, rtol, atol_factor,
                         label=MODEL_COMPARISON)
    props = properties("model", None, U, s, names, scales, rtol, atol_factor, skew=skew)
    if "C" in U:
        skews = [p for p in props if p.quantity == "Mdot - 2C skew"]
        cqd = next((c for c in checks if c.quantity == "C qd"), None)
        checks.append(coriolis_row(U["C"], P["C"], skews, cqd, names, scales, rtol, atol_factor,
                                   label=MODEL_COMPARISON))
    return checks + props
