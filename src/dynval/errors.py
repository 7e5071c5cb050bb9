"""dynval's exceptions: one base class, one line of text each.

Every refusal dynval makes derives from :class:`DynvalError`; the CLI turns it
into a one-line message and exit code 2. Input errors (wrong shape, NaN) also
derive from :class:`ValueError` so that generic numerical code can catch them.
"""


def one_line(e: BaseException) -> str:
    """An exception as one line, ``Type: message`` (whitespace folded), for errors that wrap user code or workers.

    >>> one_line(ValueError("bad\\n  value"))
    'ValueError: bad value'
    """
    text = " ".join(str(e).split())
    return f"{type(e).__name__}: {text}" if text else type(e).__name__


class DynvalError(Exception):
    """Base class of every error dynval raises on purpose."""


class UnknownRobotError(DynvalError, LookupError):
    """A robot name that is neither in the catalogue nor in example-robot-data."""


class ParameterError(DynvalError, ValueError):
    """An unknown, non-numeric or non-finite catalogue parameter."""


class URDFError(DynvalError):
    """A URDF file that cannot be read or describes an invalid model."""


class UnsupportedModelError(DynvalError):
    """A valid model that dynval cannot (yet) treat, e.g. a floating base."""


class InputError(DynvalError, ValueError):
    """A configuration, velocity, acceleration or torque of the wrong shape or non-finite."""
