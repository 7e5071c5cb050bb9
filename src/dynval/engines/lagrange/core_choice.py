"""Which execution of the core computes a batch: numpy, unless the work planned would pay for the compiled core.

The core's terms have two executions on the same :class:`~.tables.Tables`: numpy passes over the samples
(:mod:`.composite_numpy`: no compile, a few ms per call and about 5-15 us per state and body) and the compiled
loops (:mod:`.composite`: a compile of 10-15 s once per machine, then about 1 s to load it from the disk cache
in each process, then 20-100 times faster). A check of 1000 samples needs well under a second of numpy work,
so a first check must not wait for a compile; a long simulation or a check of millions of samples does pay
for one. So the choice is made for the whole work a command plans, not batch by batch: inside
:func:`planned` (validate declares its samples, a simulation or a step response its estimated right-hand-side
evaluations), and for a batch alone outside it, the estimated numpy time ``t`` decides:

- ``t <= LOAD_SECONDS``: numpy (loading the compiled core would cost more);
- ``t > COMPILE_SECONDS``: the compiled core, compiled first if the disk cache has none, the compile
  announced on stderr before it starts;
- in between: the compiled core when the disk cache holds it, else numpy.

The estimate is a fixed formula of the tree's size (:func:`numpy_seconds`), not a clock and not what the
process did before, so the same command on the same machine computes with the same execution (the two differ
by rounding, ~1e-15 relative; the tests hold them to each other and the compiled one to the numpy reference
modules); a check of up to about 1000 samples always computes with numpy.

``DYNVAL_CORE=numpy`` or ``compiled`` fixes the execution for the process (``auto``, the default, is the rule
above).

A tree with ball joints (:mod:`.ball`) always computes with numpy, whatever the setting: its charts turn the
first of each ball's three joints by a rotation per sample and average the second derivatives among the three,
which only :mod:`.composite_numpy` reads (``Tables.balls``); the compiled loops keep their one floating-base chart,
so that no compile, cache entry or speed of the models they serve changes.
"""

from __future__ import annotations

import os
import sys
from contextlib import contextmanager
from contextvars import ContextVar
from types import ModuleType

from ...errors import InputError
from . import composite_numpy
from .tables import Tables

#: the compile's expected time, s (``composite_loops.mass_core`` and ``energy_core`` from an empty cache in one
#: process, 2 cores of an AMD EPYC with AVX2, numba 0.68: 13-16 s of CPU measured under load; what a plan's numpy
#: work is weighed against when the disk cache has no compiled core)
COMPILE_SECONDS = 15.0
#: the same with energy_core compiled in a child process meanwhile (:func:`.composite.compiles_in_parallel`: a
#: second processor free): about the longer of the two, mass_core's (7.8-8.4 s of CPU); a check's compile measured
#: 9.6-10.9 s wall (benchmarks/cold_start.py: 10.2 s), against 14.4 s for the one core of before, side by side
PARALLEL_COMPILE_SECONDS = 10.0
#: the time to import numba and load the compiled core from the disk cache, s (the same machine: 0.95 s), what
#: a plan's numpy work is weighed against when the cache has it
LOAD_SECONDS = 1.0
#: numpy's cost per call, s: a fixed part and a part per body (Python's per-operation overhead), then per
#: state a part per body and one per supporting pair, for all terms (velocities and derivatives) and for the
#: configuration's terms alone (M, g, V); fitted to :mod:`.composite_numpy` on pelican, ur5, panda, solo12 and
#: talos, 1 and 1000 states, on the machine above
_CALL, _CALL_BODY = {"all": 3e-3, "configuration": 1e-3}, {"all": 2e-4, "configuration": 1e-4}
_STATE_BODY, _STATE_PAIR = {"all": 5e-6, "configuration": 1.5e-6}, {"all": 1.3e-6, "configuration": 4e-7}
CHOICES = ("auto", "numpy", "compiled")
#: the numpy time (s) of the work planned by the innermost :func:`planned`, None outside it
_PLAN: ContextVar[float | None] = ContextVar("dynval_core_plan", default=None)
#: the compiled core once imported (imported, and announced, once per process)
_COMPILED: list[ModuleType] = []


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


def _compiled_core() -> ModuleType:
    """:mod:`.composite`, announcing the compile on stderr first when the disk cache has no compiled core."""
    if not _COMPILED:
        from . import composite  # imports numba (about 0.3 s)
        from .jit_cache import is_cached

        if not all(is_cached(c) for c in composite.CORES):
            seconds = PARALLEL_COMPILE_SECONDS if composite.compiles_in_parallel() else COMPILE_SECONDS
            print(f"dynval: note: compiling the Lagrangian core (about {seconds:.0f} s, once per machine, "
                  "for work that would take longer in numpy; DYNVAL_CORE=numpy never compiles)",
                  file=sys.stderr, flush=True)
        _COMPILED.append(composite)
    return _COMPILED[0]


@contextmanager
def planned(seconds: float):
    """Within it, batches are computed with the execution that suits ``seconds`` of estimated numpy work in all
    (:func:`numpy_seconds` of what the caller will ask; the module docstring's rule)."""
    token = _PLAN.set(float(seconds))
    try:
        yield
    finally:
        _PLAN.reset(token)


def engine_seconds(engine, N: int, velocities: bool = True) -> float:
    """:func:`numpy_seconds` of N states for a Lagrangian engine (one with core tables); 0 for any other."""
    tab = getattr(engine, "tables", None)
    return numpy_seconds(tab, N, velocities) if isinstance(tab, Tables) else 0.0


def planned_states(engines, states: int, velocities: bool = True):
    """:func:`planned` for ``states`` states of each of ``engines`` (:func:`engine_seconds`)."""
    return planned(sum(engine_seconds(e, states, velocities) for e in engines))


def compiled_core_cached() -> bool:
    """Whether the disk cache holds the compiled core (importing numba to ask, about 0.3 s; asked only for a
    plan between LOAD_SECONDS and COMPILE_SECONDS of numpy work)."""
    if _COMPILED:
        return True
    from . import composite
    from .jit_cache import is_cached

    return all(is_cached(c) for c in composite.CORES)


def execution(tab, N: int, velocities: bool) -> ModuleType:
    """The module whose ``terms`` computes a batch of N states (:mod:`.composite_numpy` or
    :mod:`.composite`), by the rule of the module docstring."""
    setting = _setting()
    if len(tab.balls):  # ball joints: numpy only (the module docstring)
        return composite_numpy
    if setting == "auto":
        plan = _PLAN.get()
        seconds = numpy_seconds(tab, N, velocities) if plan is None else plan
        compiled = seconds > COMPILE_SECONDS or (seconds > LOAD_SECONDS and compiled_core_cached())
        setting = "compiled" if compiled else "numpy"
    return composite_numpy if setting == "numpy" else _compiled_core()
