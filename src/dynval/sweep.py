"""``dynval.sweep``: validate many robots, each in its own worker, on any executor.

One result per target, in the targets' order, whatever the executor (a process pool by default,
a dask.distributed cluster through ``Client.get_executor()``, or any other
:class:`concurrent.futures.Executor`). Workers return reports, not arrays, so memory stays bounded
however many robots there are; the same seeds give the same results on every executor. A robot
that cannot be loaded or checked comes back with its specific reason, never skipped.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from .errors import DynvalError, ParameterError, one_line
from .report import Report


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
        """{quantity: largest relative error} over the comparisons (engine report.comparison) of the report."""
        if self.report is None:
            return {}
        return {c.quantity: c.max_rel for c in self.report.checks if c.engine == self.report.comparison}

    def to_dict(self) -> dict:
        out = {"robot": self.robot, "target": self.target, "nq": self.nq, "nv": self.nv,
               "floating_base": self.floating_base, "mimic_joints": list(self.mimic_joints), "passed": self.passed,
               "seconds": round(self.seconds, 3), "worst_relative_error": self.worst(), "lint": list(self.lint)}
        if self.reason:
            out["reason"] = self.reason
        if self.report is not None:
            out["report"] = self.report.to_dict()
        return out


def check_one(target: str, samples: int = 1000, seed: int = 0, floating_base: bool | None = None) -> SweepResult:
    """Load and validate one target (what each worker runs); a DynvalError becomes the result's reason."""
    from .lint import lint
    from .robot import load
    from .validate import validate

    start = time.perf_counter()
    name = os.path.basename(str(target))
    robot = None
    try:
        robot = load(target, floating_base=floating_base)
        report = validate(robot, samples=samples, seed=seed)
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


def default_executor(jobs: int | None = None) -> cf.Executor:
    """A process pool of ``jobs`` workers (default: the machine's CPU count), started by "spawn" so that
    no worker inherits a parent's threads or open state."""
    if jobs is not None and (isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1):
        raise ParameterError(f"jobs must be a positive integer, got {jobs!r}")
    return cf.ProcessPoolExecutor(max_workers=jobs or os.cpu_count() or 1,
                                  mp_context=multiprocessing.get_context("spawn"))


def sweep(targets: Sequence[str], executor: cf.Executor | None = None, *, samples: int = 1000, seed: int = 0,
          floating_base: bool | None = None, progress: Callable[[int, int, SweepResult], None] | None = None
          ) -> list[SweepResult]:
    """Validate every target, each in its own worker; one :class:`SweepResult` per target, in order.

    Parameters
    ----------
    targets : sequence of str
        Anything :func:`dynval.load` accepts (catalogue names, example-robot-data names, URDF paths).
    executor : concurrent.futures.Executor, optional
        Where the workers run; default :func:`default_executor` (a process pool sized to the machine),
        shut down afterwards. An executor passed in stays open (e.g. ``dask.distributed.Client(...)
        .get_executor()``).
    samples, seed, floating_base
        As for :func:`dynval.validate` and :func:`dynval.load`, the same for every target.
    progress : callable, optional
        Called as ``progress(done, total, result)`` when each target finishes (in completion order).

    Examples
    --------
    >>> import concurrent.futures as cf
    >>> with cf.ThreadPoolExecutor(1) as pool:
    ...     results = sweep(["pendulum", "no_such_robot"], pool, samples=10)
    >>> [(r.robot, r.passed) for r in results], results[1].reason[:29]
    ([('pendulum', True), ('no_such_robot', None)], "unknown robot 'no_such_robot'")
    """
    targets = [str(t) for t in targets]
    own = executor is None
    executor = default_executor() if own else executor
    try:
        futures = {executor.submit(check_one, t, samples, seed, floating_base): k for k, t in enumerate(targets)}
        results: list[SweepResult | None] = [None] * len(targets)
        for done, future in enumerate(cf.as_completed(futures), 1):
            k = futures[future]
            try:
                results[k] = future.result()
            except Exception as e:  # a worker that died (or a bug): reported for this target, the sweep goes on
                results[k] = SweepResult(targets[k], os.path.basename(targets[k]), passed=None,
                                         reason=f"worker failed: {one_line(e)}")
            if progress is not None:
                progress(done, len(targets), results[k])
    finally:
        if own:
            executor.shutdown(wait=True, cancel_futures=True)
    return results
