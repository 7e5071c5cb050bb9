"""Which execution of the core computes a batch: numpy, until its work would have paid for a compile.

The core's terms have two executions on the same :class:`~.tables.Tables`: numpy passes over the samples
(:mod:`.composite_numpy`: no compile, a few ms per call and about 1-5 us per state and body) and the compiled
loops (:mod:`.composite`: a compile of about a minute once per machine, then 20-100 times faster). A check of
1000 samples needs well under a second of numpy work, so a first check must not wait for a compile; a long
simulation or a large sweep does pay for one. The rule is the ski-rental one (rent until the rent paid equals
the price, then buy; never more than twice the better of the two in hindsight): a process computes with
numpy while its estimated numpy work, summed over its batches, stays below :data:`COMPILE_SECONDS`; the batch
that would pass it, and every batch after it, goes to the compiled core, and the compile is announced on
stderr first when the disk cache has no compiled core. The estimate is a fixed formula of the tree's size
(:func:`numpy_seconds`), not a clock, so the same command takes the same path on every run (the two differ
by rounding, ~1e-15 relative; the tests hold each to the numpy reference modules).

``DYNVAL_CORE=numpy`` or ``compiled`` fixes the execution for the process (``auto``, the default, is the rule
above).
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass
from types import ModuleType

from ..errors import InputError
from . import composite_numpy

#: the compile's expected time, s (``composite_loops.core`` from an empty cache, 2 cores of an AMD EPYC with
#: AVX2, numba 0.68: 45-65 s measured; the price in the ski-rental rule)
COMPILE_SECONDS = 50.0
#: numpy's cost per call, s: a fixed part and a part per body (Python's per-operation overhead), then per
#: state a part per body and one per supporting pair, for all terms (velocities and derivatives) and for the
#: configuration's terms alone (M, g, V); fitted to :mod:`.composite_numpy` on pelican, ur5, panda, solo12 and
#: talos, 1 and 1000 states, on the machine above
_CALL, _CALL_BODY = {"all": 3e-3, "configuration": 1e-3}, {"all": 2e-4, "configuration": 1e-4}
_STATE_BODY, _STATE_PAIR = {"all": 5e-6, "configuration": 1.5e-6}, {"all": 1.3e-6, "configuration": 4e-7}
CHOICES = ("auto", "numpy", "compiled")



@dataclass
class Ledger:
    """What a process has spent: its estimated numpy work so far (s), and the compiled core once chosen."""

    spent: float = 0.0
    compiled: ModuleType | None = None


#: the process's ledger (the engines of one process share the compile they would pay for)
LEDGER = Ledger()


def numpy_seconds(tab, N: int, velocities: bool) -> float:
    """Estimated time of :func:`.composite_numpy.terms` on N states of the tree of ``tab``, s."""
    kind = "all" if velocities else "configuration"
    n, pairs = len(tab.revolute), len(tab.pair_a)
    return _CALL[kind] + _CALL_BODY[kind] * n + N * (_STATE_BODY[kind] * n + _STATE_PAIR[kind] * pairs)


def _setting() -> str:
    value = os.environ.get("DYNVAL_CORE", "auto").strip().lower() or "auto"
    if value not in CHOICES:
        raise InputError(f"DYNVAL_CORE={os.environ['DYNVAL_CORE']!r}: expected one of {', '.join(CHOICES)}")
    return value


def _compiled_core(ledger: Ledger) -> ModuleType:
    """:mod:`.composite`, announcing the compile on stderr first when the disk cache has no compiled core."""
    if ledger.compiled is None:
        from . import composite  # imports numba (about 0.3 s)
        from .jit_cache import is_cached

        if not is_cached(composite.core):
            print(f"dynval: note: compiling the Lagrangian core (about {COMPILE_SECONDS:.0f} s, once per machine; "
                  "this work would take longer without it; DYNVAL_CORE=numpy never compiles)",
                  file=sys.stderr, flush=True)
        ledger.compiled = composite
    return ledger.compiled


def execution(tab, N: int, velocities: bool, ledger: Ledger = LEDGER) -> ModuleType:
    """The module whose ``terms`` computes a batch of N states (:mod:`.composite_numpy` or
    :mod:`.composite`), by the rule of the module docstring, charged to ``ledger``."""
    setting = _setting()
    if setting == "numpy":
        return composite_numpy
    if setting == "compiled" or ledger.compiled is not None:
        return _compiled_core(ledger)
    cost = numpy_seconds(tab, N, velocities)
    if ledger.spent + cost > COMPILE_SECONDS:
        return _compiled_core(ledger)
    ledger.spent += cost
    return composite_numpy
