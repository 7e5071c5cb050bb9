"""Checking inputs: joint-space arrays, numbers given by a user, and solver arguments.

Every engine method goes through :func:`batch` (one configuration (n,) or a batch (N, n)),
so a wrong shape or a non-finite value gives the same one-line
:class:`~dynval.errors.InputError` everywhere. :func:`finite_float` is the one parser of
a number a user typed or passed (catalogue parameters, CLI vectors, horizons,
amplitudes); :func:`finite_vector`, :func:`check_horizon`, :func:`check_tolerances` and
:func:`check_points` check the arguments of the state-space experiments.
"""

from __future__ import annotations

import math

import numpy as np

from .. import tolerances as tol
from ..errors import InputError, ParameterError, UnsupportedModelError


def batch(n: int, **arrays) -> tuple[list[np.ndarray], bool]:
    """Validate joint-space arrays and return them as (N, n) plus ``single``.

    All arrays must share the layout: all (n,) (``single`` is True) or all (N, n)
    with the same N. The keyword names are used in the error messages.

    >>> (q, qd), single = batch(2, q=[0.0, 1.0], qd=[0.5, 0.5])
    >>> q.shape, single
    ((1, 2), True)
    """
    out, ndims, sizes = [], set(), set()
    for name, x in arrays.items():
        try:
            a = np.asarray(x, dtype=float)
        except (TypeError, ValueError):
            raise InputError(f"{name} must be a numeric array of shape ({n},) or (N, {n})") from None
        if a.ndim not in (1, 2) or a.shape[-1] != n:
            raise InputError(f"{name} has shape {a.shape}; expected ({n},) or (N, {n})")
        if not math.isfinite(float(a.sum())) and not np.all(np.isfinite(a)):  # the sum first: no temporary
            raise InputError(f"{name} contains NaN or inf; expected finite values of shape ({n},) or (N, {n})")
        ndims.add(a.ndim)
        sizes.add(a.shape[0] if a.ndim == 2 else None)
        out.append(a.reshape(-1, n))
    if len(ndims) > 1 or len(sizes) > 1:
        shapes = ", ".join(f"{k} {np.shape(v)}" for k, v in arrays.items())
        raise InputError(f"inputs mix a single configuration and a batch, or batches of different sizes: {shapes}")
    return out, ndims == {1}


def unbatch(x: np.ndarray, single: bool) -> np.ndarray | float:
    """Drop the leading batch axis again when the input was a single configuration."""
    if single:
        x = x[0]
        return float(x) if np.ndim(x) == 0 else x
    return x


# --------------------------------------------------------------------------- numbers and arguments
def finite_float(value, name: str, *, error: type = ParameterError,
                 not_a_number: str = "{name} must be a number, got {value!r}",
                 not_finite: str = "{name} must be finite, got {value!r}") -> float:
    """``float(value)`` when it is a finite number, else a one-line ``error`` naming ``name``.

    The messages are templates with ``{name}`` and ``{value!r}``; the defaults read
    "NAME must be a number, got VALUE" and "NAME must be finite, got VALUE". This is
    dynval's one parser of a number given by a user: catalogue parameters (``--set``),
    the CLI's joint vectors (``--q0 0.1 0.2``), horizons and step amplitudes.

    >>> finite_float("2.5", "amplitude")
    2.5
    >>> finite_float("inf", "--tau", not_finite="{name}: {value!r} is not a finite number")
    Traceback (most recent call last):
    ...
    dynval.errors.ParameterError: --tau: 'inf' is not a finite number
    """
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise error(not_a_number.format(name=name, value=value)) from None
    if not math.isfinite(x):
        raise error(not_finite.format(name=name, value=value))
    return x


def finite_vector(value, name: str, size: int, owner: str = "") -> np.ndarray:
    """One finite vector of shape (size,), or a one-line InputError naming ``name`` (and the robot ``owner``)."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be {size} number{'s' if size != 1 else ''}, got {value!r}") from None
    if a.shape != (size,):
        raise InputError(f"{name} must have shape ({size},){f' for {owner!r}' if owner else ''}, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name} contains NaN or inf")
    return a


#: longest horizon dynval accepts, s. Not by itself a bound on run time: the integrations are bounded by
#: their estimated and counted cost (:data:`MAX_RHS_EVALUATIONS`, :data:`MAX_SOLVE_SECONDS`)
MAX_T_END = 1e5


def check_horizon(t_end, name: str = "t_end") -> float:
    """A horizon in s: a finite number in (0, MAX_T_END], or a one-line ParameterError naming ``name``.

    >>> check_horizon("2.5"), check_horizon(250)
    (2.5, 250.0)
    """
    positive = "{name} must be a positive, finite number of seconds, got {value!r}"
    t = finite_float(t_end, name, not_a_number="{name} must be a positive number of seconds, got {value!r}",
                     not_finite=positive)
    if not t > 0.0:
        raise ParameterError(positive.format(name=name, value=t_end))
    if t > MAX_T_END:
        raise ParameterError(f"{name} = {t:g} s is longer than dynval integrates ({MAX_T_END:g} s)")
    return t


def check_tolerances(rtol, atol) -> None:
    """Solver tolerances: each a positive, finite int or float, or a one-line ParameterError."""
    for name, v in (("rtol", rtol), ("atol", atol)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ParameterError(f"{name} must be a positive number, got {v!r}")


def check_points(points, values_per_point: int = 0, name: str = "points") -> int:
    """A number of samples: an integer >= 2 (not a bool) whose samples fit in memory, or a one-line
    ParameterError naming ``name``.

    ``values_per_point`` float64 values are kept per sample (simulate: 2 engines x (2n + 1)); their
    ``points x values_per_point x 8`` bytes, estimated before anything is allocated, may not exceed
    :data:`MAX_OUTPUT_BYTES`.

    >>> check_points(1001, values_per_point=10)
    1001
    >>> check_points(10**9, values_per_point=10)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    dynval.errors.ParameterError: points = 1000000000 needs ~8e+10 bytes ... (MAX_OUTPUT_BYTES): at most 6710886 points
    """
    if isinstance(points, bool) or not isinstance(points, (int, np.integer)) or points < 2:
        raise ParameterError(f"{name} must be an integer >= 2, got {points!r}")
    points = int(points)
    need = points * values_per_point * 8
    if need > MAX_OUTPUT_BYTES:
        raise ParameterError(f"{name} = {points} needs ~{need:.2g} bytes for its samples ({values_per_point} float64 "
                             f"values each), more than dynval's bound of {MAX_OUTPUT_BYTES:.2g} bytes "
                             f"(MAX_OUTPUT_BYTES): at most {MAX_OUTPUT_BYTES // (8 * values_per_point)} {name}")
    return points


# ------------------------------------------------------------ a check's arguments and inputs (dynval.validate)
#: largest ``samples`` accepted: a check takes about 0.12 ms per sample on pelican (2 joints; 100000 samples in
#: 15 s, measured on this 2-core machine), so 1e9 samples is some 33 hours, and 2**63 does not fit numpy's sizes
MAX_SAMPLES = 10**9
def check_run_arguments(samples, rtol, atol_factor, seed, **engines) -> None:
    """Refuse, in one line naming the argument, a ``samples`` that is not an integer in 1 ..
    :data:`MAX_SAMPLES` (a bool, 1.5, "3", 2**63), a ``seed`` that is not a non-negative integer, an ``rtol`` or
    ``atol_factor`` that is not a finite number >= 0, and an engine (``candidate=``, ``reference=``) that is neither
    None nor a :class:`~dynval.engines.interface.Dynamics` (it needs ``terms``)."""
    if not isinstance(samples, (int, np.integer)) or isinstance(samples, bool) or not 1 <= samples <= MAX_SAMPLES:
        raise ParameterError(f"samples must be a positive integer (at most {MAX_SAMPLES:.0e}), got {samples!r}")
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
        raise ParameterError(f"seed must be a non-negative integer, got {seed!r}")
    for name, value in (("rtol", rtol), ("atol_factor", atol_factor)):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
                or not math.isfinite(value) or value < 0:
            raise ParameterError(f"{name} must be a finite number >= 0, got {value!r}")
    for name, engine in engines.items():
        if engine is not None and not callable(getattr(engine, "terms", None)):
            raise ParameterError(f"{name} must be a dynval.engines.interface.Dynamics "
                             "(an engine with terms(q, qd, qdd, tau)), "
                                 f"got {type(engine).__name__}")


#: an input above this magnitude (SI units) is named as the likely cause when a check overflows: the terms
#: multiply up to about six inputs (m g L, m L^2 qd^2, ...), and 1e100 is far beyond any robot's data (1e10)
OVERFLOW_INPUT = 1e100


def model_inputs(robot) -> list[tuple[str, float]]:  # a dynval.Robot (read, not imported: the layer above)
    """Every number the dynamics is computed from, as (what, magnitude): gravity, each joint's limits,
    velocity limit, damping, spring, armature and origin, each link's mass, inertia and centre of mass."""
    m = robot.model
    out = [("gravity", float(np.max(np.abs(robot.gravity))))]
    for j in m.joints:
        out += [(f"joint limits of {j.name!r}", max(abs(j.lower), abs(j.upper))),
                (f"velocity limit of {j.name!r}", abs(j.velocity)), (f"damping of {j.name!r}", abs(j.damping)),
                (f"armature of {j.name!r}", abs(j.armature)),
                (f"origin of joint {j.name!r}", float(np.max(np.abs(j.origin[:3, 3]))))]
    out += [(f"spring of {name!r}", abs(float(k))) for name, k in zip(robot.joint_names[-len(robot.stiffness):],
                                                                       robot.stiffness)] if robot.stiffness.size else []
    for b in (m.root_body,) + tuple(m.bodies):
        link = b.link
        out += [(f"mass of link {link!r}", abs(b.mass)),
                (f"inertia of link {link!r}", float(np.max(np.abs(b.inertia)))),
                (f"centre of mass of link {link!r}", float(np.max(np.abs(b.com))))]
    return [(what, x) for what, x in out if math.isfinite(x)]


def overflow_error(robot, where: str) -> UnsupportedModelError:
    """The one-line error for a check whose ``where`` (a sampled state, a term) became inf or NaN: the inputs
    above :data:`OVERFLOW_INPUT` that overflowed it, or the three largest when none is."""
    inputs = sorted(model_inputs(robot), key=lambda item: -item[1])
    huge = [item for item in inputs if item[1] > OVERFLOW_INPUT] or inputs[:3]
    named = ", ".join(f"{what} = {x:.3g}" for what, x in huge)
    return UnsupportedModelError(f"{robot.name} cannot be checked: {where} overflows float64 (inf or NaN); "
                                 f"the input{'s' if len(huge) > 1 else ''} that overflow{'' if len(huge) > 1 else 's'}"
                                 f": {named}")


def require_finite(robot, arrays: dict, what: str) -> None:
    """Raise :func:`overflow_error` for the first of ``arrays`` ({name: array}) holding inf or NaN."""
    for name, a in arrays.items():
        if not np.all(np.isfinite(a)):
            raise overflow_error(robot, f"{what} {name}")


# --------------------------------------------------------------------------- text
def printable(text) -> str:
    """``str(text)`` with every non-printable character escaped as Python writes it (``\\n``, ``\\x1b``,
    ``\\u2028``; space stays): names are data, and a joint named ``"q1\\npelican: PASS"`` must not
    write a line of its own into a report, a table or a plot. Used by every text rendering.

    >>> printable("q1\\npelican: PASS"), printable("shoulder pan")
    ('q1\\\\npelican: PASS', 'shoulder pan')
    """
    s = str(text)
    if s.isprintable():
        return s
    return "".join(c if c.isprintable() else c.encode("unicode_escape").decode("ascii") for c in s)


#: the longest a path or name is shown in a message, in characters (a 5000-character path stays one readable line)
MAX_SHOWN = 200


def shown(text) -> str:
    """``text`` (a path or a name) for a one-line message: :func:`printable`, and when longer than
    :data:`MAX_SHOWN`, its first and last characters around "..." with its length.

    >>> text = shown("a" * 300)
    >>> len(text), text[98:105], text[-17:]
    (170, 'aa...aa', ' (300 characters)')
    >>> shown("two\\nlines")
    'two\\\\nlines'
    """
    text = printable(text)
    if len(text) <= MAX_SHOWN:
        return text
    return f"{text[:MAX_SHOWN // 2]}...{text[-MAX_SHOWN // 4:]} ({len(text)} characters)"


def plural(n: int, noun: str) -> str:
    """``"1 pose"``, ``"2 poses"``: a count and its noun, the noun in the plural unless the count is 1.

    >>> plural(1, "check"), plural(0, "sample"), plural(27, "warning")
    ('1 check', '0 samples', '27 warnings')
    """
    return f"{n} {noun}{'' if n == 1 else 's'}"


def batch_state(nq: int, nv: int, **arrays) -> tuple[list[np.ndarray], bool]:
    """:func:`batch` for a state whose ``q`` has nq entries and every other array nv
    (a floating base: nq = nv + 1). Returns the arrays as (N, nq) / (N, nv) and ``single``.

    >>> (q, qd), single = batch_state(3, 2, q=[0.0, 0.0, 1.0], qd=[0.5, 0.5])
    >>> q.shape, qd.shape, single
    ((1, 3), (1, 2), True)
    """
    if nq == nv:
        return batch(nv, **arrays)
    out, singles, sizes = [], set(), set()
    for name, x in arrays.items():
        (a,), single = batch(nq if name == "q" else nv, **{name: x})
        out.append(a)
        singles.add(single)
        sizes.add(a.shape[0])
    if len(singles) > 1 or len(sizes) > 1:
        shapes = ", ".join(f"{k} {np.shape(v)}" for k, v in arrays.items())
        raise InputError(f"inputs mix a single configuration and a batch, or batches of different sizes: {shapes}")
    return out, singles == {True}


# --------------------------------------------------------------------------- bounds on an experiment's cost
#: memory for the samples one simulate or step_response call keeps, bytes (512 MiB): 1001 points of a
#: 128-joint robot's simulation take 4 MB, the issue's points = 1e9 on pelican 80 GB (the kernel killed it)
MAX_OUTPUT_BYTES = 2**29
#: right-hand-side evaluations of the ODE solver in one simulate or step_response call (all engines and
#: inputs together), counted inside the RHS: a hard wall no input passes. Measured: pelican's default simulate
#: (5 s from q0 = (0.5, 0.5)) takes 5.8e3, its default step (10 s) 1.1e4, spring_mass_damper's step (250 s)
#: 2.6e3, ur5's step (500 s) 2.6e4; one RHS call of pelican cost 0.54 ms (Pinocchio) and 1.4 ms (Lagrangian)
#: on this shared 2-core machine, so 1e6 calls are 9 to 24 minutes
MAX_RHS_EVALUATIONS = 1_000_000
#: wall-clock seconds one simulate or step_response call may integrate, checked inside the RHS (a slow
#: machine or a large robot reaches it before MAX_RHS_EVALUATIONS); the estimate before the start
#: refuses what would take longer
MAX_SOLVE_SECONDS = 600.0
#: solve_ivp (DOP853) RHS evaluations per radian of phase at the fastest rate, at rtol RHS_PER_RADIAN_RTOL;
#: measured on pelican (fastest linear mode 6.67 rad/s), 50 s from q0 = (0.5, 0.5): 2.6e4 evaluations for
#: 333 rad (78 per radian); from (2, 1), chaotic: 127. The lower figure, so that the estimate refuses only
#: what certainly exceeds the bound; an 8th-order method's step scales as rtol^(1/8)
RHS_PER_RADIAN = 78.0
RHS_PER_RADIAN_RTOL = 1e-10
#: the length over which a joint's dynamics change by order one, for a rate |qd| / length: 1 rad (the
#: trigonometric terms), 1 m for a prismatic joint (as the sampler's unlimited range)
RATE_LENGTH = 1.0
#: digits of an exact number dynval accepts in symbolic equations (numerator or denominator): float64 spans
#: 4.9e-324 ... 1.8e308, and a float's decimal text has at most 17 significant digits, so 400 holds every
#: float; 1e-99999 (which reads as 0.0) would be a 100 000-digit rational that takes hours to print
MAX_EXACT_DIGITS = 400


def exact_number(text, name: str):
    """The exact value of a number typed as text ("0.3", "1e-5", "3/10") as a ``fractions.Fraction``, or a
    one-line ParameterError naming ``name``: not a number, beyond float64's range (1e99999), a nonzero
    value that reads as 0.0 in float64 (1e-99999, 1e-400: the numeric engines would see 0), or more than
    :data:`MAX_EXACT_DIGITS` digits in its numerator or denominator. Checked on the text's digits and
    exponent before any big integer is built.

    >>> exact_number("0.3", "m2"), exact_number("-3/10", "m2"), exact_number("1e-300", "m2").denominator == 10**300
    (Fraction(3, 10), Fraction(-3, 10), True)
    >>> exact_number("1e-99999", "m2")
    Traceback (most recent call last):
    ...
    dynval.errors.ParameterError: m2 = '1e-99999' is not zero but reads as 0.0 in float64 (whose smallest is 4.9e-324)
    """
    import decimal
    from fractions import Fraction

    parts = str(text).strip().split("/")
    shown = repr(text) if len(str(text)) <= 40 else repr(f"{str(text)[:40]}...")
    exact = []
    for part in parts if len(parts) <= 2 else ():
        try:
            d = decimal.Decimal(part.strip())
        except decimal.InvalidOperation:
            break
        if not d.is_finite():
            raise ParameterError(f"{name} must be finite, got {shown}")
        if d and d.adjusted() > 308:
            raise ParameterError(f"{name} = {shown} is beyond float64's range (1.8e308)")
        if d and d.adjusted() < -324:
            raise ParameterError(f"{name} = {shown} is not zero but reads as 0.0 in float64 (whose smallest is "
                                 "4.9e-324)")
        _, ds, exp = d.as_tuple()
        digits = max(len(ds) + max(exp, 0), -exp)  # of the numerator or the denominator of m 10^exp
        if digits > MAX_EXACT_DIGITS:
            raise ParameterError(f"{name} = {shown} has {digits} digits as an exact fraction, more than "
                                 f"dynval takes ({MAX_EXACT_DIGITS}, MAX_EXACT_DIGITS; every float64 fits)")
        exact.append(Fraction(d))
    if len(exact) != len(parts) or len(parts) > 2:
        raise ParameterError(f"{name} must be a number, got {shown}")
    if len(exact) == 2 and exact[1] == 0:
        raise ParameterError(f"{name} = {shown} divides by zero")
    value = exact[0] / exact[1] if len(exact) == 2 else exact[0]
    try:
        as_float = float(value)
    except OverflowError:
        as_float = math.inf
    if not math.isfinite(as_float):
        raise ParameterError(f"{name} = {shown} is beyond float64's range (1.8e308)")
    if as_float == 0.0 and value != 0:
        raise ParameterError(f"{name} = {shown} is not zero but reads as 0.0 in float64 (whose smallest is 4.9e-324)")
    return value


def check_base_quaternions(q) -> None:
    """Refuse configurations q (..., 7 + n) of a floating base whose quaternion q[..., 3:7] (x, y, z, w) has a norm
    that differs from 1 by more than :data:`~dynval.tolerances.QUATERNION_ATOL`: one line naming the first such
    sample (every engine refuses it the same way; dynval never normalises in silence).

    >>> check_base_quaternions([[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]])
    >>> try:
    ...     check_base_quaternions([[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.5]])
    ... except InputError as e:
    ...     print(str(e).split("; ")[1])
    sample 0 has norm 1.5 (normalise it)
    """
    q = np.asarray(q, dtype=float)
    quat = q.reshape(-1, q.shape[-1])[:, 3:7]
    norm = np.sqrt(np.einsum("na,na->n", quat, quat))
    bad = np.abs(norm - 1.0) > tol.QUATERNION_ATOL
    if np.any(bad):
        k = int(np.argmax(bad))
        raise InputError(f"q[3:7] is the base orientation as a unit quaternion (x, y, z, w); sample {k} has "
                         f"norm {norm[k]:.12g} (normalise it)")
