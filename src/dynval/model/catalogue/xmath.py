"""Math that works on plain numbers and on SymPy expressions alike.

The catalogue builds (``RobotDefinition.build(p)``) are written once and used two
ways: with floats, to render the URDF (:mod:`dynval.model.catalogue.urdf_writer`), and with
SymPy symbols, to derive closed-form equations of motion
(:mod:`dynval.symbolic`). These helpers dispatch on the argument: a float
goes to :mod:`math` (so the numeric output is bit for bit what ``math.cos`` etc. give),
a SymPy expression goes to SymPy. SymPy is imported only when a symbolic value is
actually seen, so ``import dynval`` never pays for it.

>>> cos(0.0), sin(0.0)
(1.0, 0.0)
>>> is_symbolic(0.5), exact(0.5)
(False, 0.5)
"""

from __future__ import annotations

import math


def is_symbolic(x) -> bool:
    """True when ``x`` is a SymPy object (an expression, symbol or SymPy number).

    Detected without importing SymPy: SymPy objects carry ``free_symbols``.
    """
    return hasattr(x, "free_symbols") and type(x).__module__.startswith("sympy")


def any_symbolic(values) -> bool:
    """True when any of ``values`` (an iterable) is a SymPy object."""
    return any(is_symbolic(v) for v in values)


def cos(x):
    """cos x (x in rad): :func:`math.cos` for numbers, ``sympy.cos`` for SymPy input."""
    if is_symbolic(x):
        import sympy

        return sympy.cos(x)
    return math.cos(x)


def sin(x):
    """sin x (x in rad): :func:`math.sin` for numbers, ``sympy.sin`` for SymPy input."""
    if is_symbolic(x):
        import sympy

        return sympy.sin(x)
    return math.sin(x)


def exact(x, symbolic: bool = False):
    """``x`` unchanged, or, with ``symbolic=True`` and a float ``x``, the exact rational
    of its shortest decimal text (``0.3 -> 3/10``), so that constants typed as decimals
    in a build stay exact in a symbolic derivation."""
    if symbolic and not is_symbolic(x):
        import sympy

        return sympy.Rational(repr(float(x)))
    return x
