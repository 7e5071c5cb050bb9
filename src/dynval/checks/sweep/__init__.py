"""``dynval.sweep``: validate many robots, each in its own worker, on any executor, the longest first.

One result per target, in the targets' order, whatever the executor (a process pool by default,
a dask.distributed cluster through ``Client.get_executor()``, or any other
:class:`concurrent.futures.Executor`). Workers return reports, not arrays, so memory stays bounded
however many robots there are; the same seeds give the same results on every executor. A robot
that cannot be loaded or checked comes back with its specific reason, never skipped.

Order: the targets are handed over longest expected first (:mod:`dynval.checks.sweep.schedule`, a cost model read
off each URDF's text), to a pool that states its worker count no more than it has workers, so that a
started target is a running one (the ``started`` callback, which the CLI's progress names).

Bounds: the default pool (:func:`default_executor`) starts at most one worker per usable core and no more
than the available memory holds at :data:`WORKER_MEMORY` each, says so on stderr when it starts fewer than
asked, spawns workers that do not re-run the caller's script and whose BLAS takes their share of the cores
(:func:`blas_threads`), and ties them to their parent (they end when it dies, SIGKILL included). A dask
address is parsed, probed and connected in bounded time (:mod:`dynval.checks.sweep.cluster`, :data:`DASK_BOUND`).
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import multiprocessing
import os
import signal
import sys
import threading
import time
import types
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field

from ...errors import DynvalError, ParameterError, one_line
from ..report import Report
from .cluster import (  # noqa: F401
    DASK_BOUND,
    DASK_CLIENT_TIMEOUT,
    DASK_CONNECT_TIMEOUT,
    DASK_HANDSHAKE_TIMEOUT,
    DASK_PROBE_TIMEOUT,
    dask_executor,
    parse_dask_address,
    probe_dask,
)
from .schedule import expected_seconds, longest_first, size_of


@dataclass(frozen=True)
class SweepResult:
    """One target of a sweep: the robot's name and coordinates, and its report or the reason there is none.

    ``passed`` is True or False when the robot was checked, None when it could not be (then ``reason``
    says why, in one line). ``seconds`` is the worker's wall time for loading and checking it.
    """

    target: str
    robot: str
    nq: int = 0
    nv: int = 0
    floating_base: bool = False
    mimic_joints: tuple = ()
    passed: bool | None = None
    reason: str = ""
    seconds: float = 0.0
    report: Report | None = None
    lint: tuple = field(default_factory=tuple)

    def worst(self) -> dict[str, float]:
        """{quantity: largest relative error} over the comparisons (engine report.comparison) of the report; a
        skipped row (q̈ of a singular M) has none."""
        if self.report is None:
            return {}
        return {c.quantity: c.max_rel for c in self.report.checks
                if c.engine == self.report.comparison and not c.skipped}

    def to_dict(self) -> dict:
        out = {"robot": self.robot, "target": self.target, "nq": self.nq, "nv": self.nv,
               "floating_base": self.floating_base, "mimic_joints": list(self.mimic_joints), "passed": self.passed,
               "seconds": round(self.seconds, 3), "worst_relative_error": self.worst(), "lint": list(self.lint)}
        if self.reason:
            out["reason"] = self.reason
        if self.report is not None:
            out["report"] = self.report.to_dict()
        return out


def check_one(target: str, samples: int = 1000, seed: int = 0, floating_base: bool | None = None,
              engines: tuple | None = None) -> SweepResult:
    """Load and validate one target (what each worker runs); a DynvalError becomes the result's reason."""
    from ...robot import load
    from ..lint import lint
    from ..validate import validate

    start = time.perf_counter()
    name = os.path.basename(str(target))
    robot = None
    try:
        robot = load(target, floating_base=floating_base)
        report = validate(robot, samples=samples, seed=seed, engines=engines)
    except DynvalError as e:
        findings = ()
        try:
            findings = tuple(f"{f.severity} {f.code}: {f.element}: {f.message}"
                             for f in lint(target, floating_base=floating_base).errors)
        except DynvalError:
            pass
        info = {} if robot is None else {"robot": robot.name, "nq": robot.nq, "nv": robot.nv,
                                         "floating_base": robot.floating_base,
                                         "mimic_joints": tuple(robot.mimic_joints)}
        return SweepResult(str(target), **({"robot": name} | info), passed=None, reason=str(e),
                           seconds=time.perf_counter() - start, lint=findings)
    return SweepResult(str(target), robot.name, robot.nq, robot.nv, robot.floating_base, tuple(robot.mimic_joints),
                       report.passed, "", time.perf_counter() - start, report, tuple(report.lint))


# ------------------------------------------------------------------ workers: how many, tied to their parent
WORKER_MEMORY = 600 * 2**20
"""Memory budget of one worker, bytes (600 MiB): the pool starts no more workers than the available memory
holds at this much each. Measured: the peak RSS (VmHWM) of a fresh process that loads and checks one robot
with 1000 samples, numba cache warm: pelican 281 MB, a1 289, panda 294, solo12 378, talos 559; the budget
covers these. Above it: tiago_dual (101 joints) 0.99 GB at 1000 samples (1.73 GB when g = dV/dq ran on every
sample, before ``validate.FD_SAMPLES``), and a first run's numba compile (cold cache) 0.80 GB."""

WATCHDOG_PERIOD = 0.5
"""Seconds between a worker's checks that its parent is alive (the fallback where the kernel's
parent-death signal is not set: not Linux, or a pool created off the main thread)."""

PR_SET_PDEATHSIG = 1
"""prctl(2) option: the signal the kernel sends this process when the thread that started it ends."""


def usable_cores() -> int:
    """CPUs this process may run on (its affinity mask where the platform has one, else the CPU count)."""
    try:
        return len(os.sched_getaffinity(0)) or 1
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def _read_int(path: str, key: str | None = None) -> int | None:
    """An integer from a /proc or /sys file: the whole content, or the number after ``key:``; None if absent."""
    try:
        with open(path) as f:
            text = f.read()
    except OSError:
        return None
    if key is not None:
        line = next((ln for ln in text.splitlines() if ln.startswith(key + ":")), "")
        text = line.partition(":")[2].split(" kB")[0]
    text = text.strip()
    return int(text) if text.isascii() and text.isdigit() else None


def available_memory() -> int | None:
    """Bytes that new processes can take without swapping: /proc/meminfo's MemAvailable (else the free
    physical pages), lowered to the room left under this cgroup's memory.max; None where neither is known."""
    kib = _read_int("/proc/meminfo", "MemAvailable")
    free = kib * 1024 if kib is not None else None
    if free is None:
        try:
            free = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
        except (AttributeError, ValueError, OSError):
            free = None
    limit, used = _read_int("/sys/fs/cgroup/memory.max"), _read_int("/sys/fs/cgroup/memory.current")
    if limit is not None and used is not None:
        free = max(limit - used, 0) if free is None else min(free, max(limit - used, 0))
    return free


def worker_count(jobs: int | None = None) -> tuple[int, str]:
    """How many workers to start for ``jobs`` asked (None: as many as the machine takes), and why fewer.

    The count is at most the usable cores (:func:`usable_cores`) and the workers the available memory holds
    at :data:`WORKER_MEMORY` each (:func:`available_memory`), and at least 1. The text is "" when nothing
    was capped, else one line saying what was asked, what is started and why.

    >>> n, why = worker_count(1)
    >>> n, why
    (1, '')
    """
    if jobs is not None and (isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1):
        raise ParameterError(f"jobs must be a positive integer, got {jobs!r}")
    cores = usable_cores()
    memory = available_memory()
    by_memory = None if memory is None else max(memory // WORKER_MEMORY, 1)
    n = min(k for k in (jobs, cores, by_memory) if k is not None)
    reasons = [f"{cores} cores"] if n == cores and (jobs or 0) > cores else []
    if by_memory is not None and n == by_memory and by_memory < (jobs or cores):
        reasons.append(f"{memory / 2**30:.1f} GiB available at {WORKER_MEMORY / 2**20:.0f} MiB per worker")
    if not reasons:
        return n, ""
    asked = f"{jobs} workers asked" if jobs else f"{cores} cores"
    return n, f"{asked}, {n} started ({'; '.join(reasons)})"


def _end_with_parent(parent: int, pdeathsig: bool) -> None:
    """Pool initializer: this worker ends when its parent process does (SIGKILL of the parent included).

    Linux: the kernel's parent-death signal (prctl PR_SET_PDEATHSIG, SIGKILL), set when the pool was
    created on the main thread (the signal follows the thread that started the worker). Everywhere: a
    daemon thread that exits the worker within :data:`WATCHDOG_PERIOD` of ``os.getppid()`` changing.
    """
    if pdeathsig and sys.platform.startswith("linux"):
        try:
            import ctypes

            ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent:  # the parent died before the signal was armed
        os._exit(1)

    def watch():
        while os.getppid() == parent:
            time.sleep(WATCHDOG_PERIOD)
        os._exit(1)

    threading.Thread(target=watch, name="dynval-parent-watchdog", daemon=True).start()


_MAIN_LOCK = threading.Lock()

BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
"""The environment variables that size the BLAS / LAPACK thread pools numpy uses (OpenBLAS, OpenMP, MKL), set
for the workers of a :class:`WorkerPool` to :func:`blas_threads` (those the caller has set are kept)."""


def blas_threads(workers: int) -> int:
    """BLAS threads per worker when ``workers`` share the usable cores: their share, at least 1 (loky's rule).

    Measured (2-core AMD EPYC shared with other jobs, numpy's OpenBLAS 0.3.31): on a batch of 1000 SPD
    101×101 matrices (tiago_dual's M), eigvalsh 1.40 s with one thread, 11.1 s with OpenBLAS's default (one
    per core); solve 0.31 s vs 45 s. tiago_dual's whole check (1000 samples, one process, interleaved runs):
    76 and 57 s wall (25.5 and 24.7 s CPU) with one thread, 138 and 146 s (53 and 58 s CPU) with the default.
    Workers that each start a thread per core put more threads than cores to work, and OpenBLAS's threads
    spin waiting for each other.
    """
    return max(usable_cores() // max(workers, 1), 1)


@contextlib.contextmanager
def _spawning(threads: int):
    """While workers are spawned: ``__main__`` is a bare module, so "spawn" does not re-run the user's script
    in each worker (an unguarded script would start pools from its workers: BrokenProcessPool), and the
    :data:`BLAS_THREAD_VARIABLES` the caller has not set are ``threads`` (a spawned worker takes the
    environment of the moment)."""
    with _MAIN_LOCK:
        main = sys.modules.get("__main__")
        sys.modules["__main__"] = types.ModuleType("__main__")
        unset = [k for k in BLAS_THREAD_VARIABLES if k not in os.environ]
        os.environ.update({k: str(threads) for k in unset})
        try:
            yield
        finally:
            for k in unset:
                os.environ.pop(k, None)
            if main is None:
                del sys.modules["__main__"]
            else:
                sys.modules["__main__"] = main


class WorkerPool(cf.ProcessPoolExecutor):
    """dynval's process pool: "spawn" workers that do not import the caller's ``__main__`` (so they run
    dynval's functions, not functions defined in a script), that end with their parent, and whose BLAS uses
    their share of the cores (:func:`blas_threads`), not a thread per core each."""

    def __init__(self, max_workers: int):
        on_main = threading.current_thread() is threading.main_thread()
        super().__init__(max_workers=max_workers, mp_context=multiprocessing.get_context("spawn"),
                         initializer=_end_with_parent, initargs=(os.getpid(), on_main))
        self.blas_threads = blas_threads(max_workers)

    def submit(self, fn, /, *args, **kwargs):
        with _spawning(self.blas_threads):  # the pool spawns its workers inside submit
            return super().submit(fn, *args, **kwargs)


def default_executor(jobs: int | None = None, *, say: Callable[[str], None] | None = None) -> cf.Executor:
    """A :class:`WorkerPool` of ``jobs`` workers (default: one per usable core), capped by cores and memory.

    Parameters
    ----------
    jobs : int, optional
        Workers asked; fewer are started when the machine has fewer cores, or less available memory than
        ``jobs`` × :data:`WORKER_MEMORY` (see :func:`worker_count`).
    say : callable, optional
        Receives the one line that says so when the count was capped; default: printed on stderr.

    Workers are started by "spawn" (no worker inherits a parent's threads or open state), on the thread
    that submits; when the pool is created on the main thread the kernel kills them with their parent.
    """
    n, why = worker_count(jobs)
    if why:
        (say or (lambda line: print(f"dynval: {line}", file=sys.stderr, flush=True)))(why)
    return WorkerPool(n)


def in_flight(executor: cf.Executor) -> int | None:
    """How many targets a sweep keeps submitted to ``executor`` at once: its worker count when it states one
    (``max_workers`` of a process or thread pool), so that every submitted target is running and the next
    starts as one ends; None (submit all at once, longest first) for an executor that does not (dask)."""
    n = getattr(executor, "_max_workers", None)
    return n if isinstance(n, int) and n > 0 else None


def sweep(targets: Sequence[str], executor: cf.Executor | None = None, *, samples: int = 1000, seed: int = 0,
          floating_base: bool | None = None, progress: Callable[[int, int, SweepResult], None] | None = None,
          started: Callable[[int, str], None] | None = None, engines: tuple | None = None) -> list[SweepResult]:
    """Validate every target, each in its own worker, the longest expected first; one :class:`SweepResult` per
    target, in the targets' order.

    Parameters
    ----------
    targets : sequence of str
        Anything :func:`dynval.load` accepts (catalogue names, example-robot-data names, URDF paths),
        a list even for one (a bare str is refused, not read letter by letter).
    executor : concurrent.futures.Executor, optional
        Where the workers run; default :func:`default_executor` (a process pool of one worker per core,
        fewer when memory is short, said on stderr), shut down afterwards. Its workers do not re-run the
        calling script, so a plain script needs no ``if __name__ == "__main__":`` guard. An executor passed
        in stays open (e.g. ``dask.distributed.Client(...).get_executor()``, or :func:`dask_executor`).
    samples, seed, floating_base, engines
        As for :func:`dynval.validate` and :func:`dynval.load`, the same for every target (``engines`` by name).
    progress : callable, optional
        Called as ``progress(done, total, result)`` when each target finishes (in completion order).
    started : callable, optional
        Called as ``started(k, target)`` when target ``k`` is handed to the executor. On a pool that states
        its worker count (:func:`in_flight`) no more are handed over than it has workers, so a started target
        is a running one; otherwise every target is handed over at the start.

    Notes
    -----
    The targets are handed over longest expected first (:func:`dynval.checks.sweep.schedule.expected_seconds`, from
    each URDF's size read without building the robot), so that no long robot starts last while the other
    workers idle; the results do not depend on the order (each target has its own seeded draws).

    Examples
    --------
    >>> import concurrent.futures as cf
    >>> with cf.ThreadPoolExecutor(1) as pool:
    ...     results = sweep(["pendulum", "no_such_robot"], pool, samples=10)
    >>> [(r.robot, r.passed) for r in results], results[1].reason[:29]
    ([('pendulum', True), ('no_such_robot', None)], "unknown robot 'no_such_robot'")
    """
    if isinstance(targets, (str, bytes, os.PathLike)) or not isinstance(targets, Iterable):
        raise ParameterError(f"targets must be a list of robot names or URDF paths, got {type(targets).__name__} "
                             f"{str(targets)[:80]!r} (for one robot: [{str(targets)[:80]!r}])")
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise ParameterError(f"executor must be a concurrent.futures.Executor (with submit), got "
                             f"{type(executor).__name__}")
    targets = [str(t) for t in targets]
    order = longest_first([expected_seconds(size_of(t, floating_base), samples) for t in targets])
    own = executor is None
    executor = default_executor() if own else executor
    width = in_flight(executor) or len(targets)
    results: list[SweepResult | None] = [None] * len(targets)
    futures: dict[cf.Future, int] = {}

    def failed(k: int, e: Exception) -> SweepResult:  # a worker that died, a broken pool (or a bug)
        return SweepResult(targets[k], os.path.basename(targets[k]), passed=None,
                           reason=f"worker failed: {one_line(e)}")

    def record(k: int, result: SweepResult) -> None:
        results[k] = result
        if progress is not None:
            progress(len(targets) - results.count(None), len(targets), result)

    def hand_over() -> None:
        while order and len(futures) < width:
            k = order.pop(0)
            try:
                futures[executor.submit(check_one, targets[k], samples, seed, floating_base, engines)] = k
            except Exception as e:  # noqa: BLE001 - the pool refused this target: its reason, the rest goes on
                record(k, failed(k, e))
                continue
            if started is not None:
                started(k, targets[k])

    try:
        hand_over()
        while futures:
            finished, _ = cf.wait(futures, return_when=cf.FIRST_COMPLETED)
            for future in finished:
                k = futures.pop(future)
                try:
                    result = future.result()
                except Exception as e:  # noqa: BLE001 - reported for this target, the sweep goes on
                    result = failed(k, e)
                record(k, result)
            hand_over()
    finally:
        if own:
            executor.shutdown(wait=True, cancel_futures=True)
    return results
