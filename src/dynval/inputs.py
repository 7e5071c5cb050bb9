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

from .errors import InputError, ParameterError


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


#: longest horizon dynval integrates, s (a bound on run time for any input)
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


def check_points(points) -> int:
    """A number of samples: an integer >= 2 (not a bool), or a one-line ParameterError."""
    if isinstance(points, bool) or not isinstance(points, (int, np.integer)) or points < 2:
        raise ParameterError(f"points must be an integer >= 2, got {points!r}")
    return int(points)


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
