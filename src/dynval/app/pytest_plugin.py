"""A pytest plugin: dynval's check of your URDFs as tests, for a robot-description repository's CI.

Registered through the ``pytest11`` entry point, so installing dynval is enough::

    pytest --dynval urdf/my_robot.urdf --dynval urdf/other.urdf      # or names: --dynval ur5
    # or in pytest.ini / pyproject.toml:  [tool.pytest.ini_options]  dynval_robots = ["urdf/my_robot.urdf"]

Each robot is a collector (node id: the file's path, or ``dynval:NAME`` for a catalogue or example-robot-data
name) holding one test per row of ``dynval check`` (the comparisons of the Lagrangian engine with Pinocchio and
the property checks of each engine), named like parametrised tests: ``ROBOT[M]``, ``ROBOT[qdd]``,
``ROBOT[M_symmetric-pinocchio]``, so that ``-k "ROBOT[M]"`` selects one row (``-k`` matches substrings; the
brackets end the row's name). A failing row's message is the row and its worst sample's state (q, qd, qdd, tau)
to reproduce it. A robot that cannot be loaded or checked (a broken URDF, a lint error that blocks the check) is
one failing test ``ROBOT[load]`` with dynval's one-line reason. The check runs while pytest collects (the rows
come from its report), one line per robot on the terminal. ``--dynval-samples N`` (default 200) and
``--dynval-seed S`` (default 0) set the samples.
"""

from __future__ import annotations

import re
import time
from pathlib import Path

import pytest

DEFAULT_SAMPLES = 200


def pytest_addoption(parser):
    group = parser.getgroup("dynval", "dynval: cross-check URDF dynamics (Pinocchio against Euler-Lagrange)")
    group.addoption("--dynval", action="append", default=[], metavar="URDF",
                    help="check this URDF file or robot name, one test per check row (repeatable)")
    group.addoption("--dynval-samples", type=int, default=DEFAULT_SAMPLES, metavar="N",
                    help=f"random samples per robot (default {DEFAULT_SAMPLES})")
    group.addoption("--dynval-seed", type=int, default=0, metavar="S", help="seed of the samples (default 0)")
    parser.addini("dynval_robots", "URDF files or robot names dynval checks as tests", type="linelist", default=[])


def _targets(config) -> list[str]:
    return list(config.getini("dynval_robots")) + list(config.getoption("dynval"))


@pytest.hookimpl(wrapper=True)
def pytest_make_collect_report(collector):
    """Add one :class:`DynvalRobot` collector per target to the session's own collection, so that pytest counts,
    selects and reports the rows like any other test."""
    report = yield
    if isinstance(collector, pytest.Session) and report.passed:
        nodes = [_node_name(t) for t in _targets(collector.config)]
        report.result.extend(DynvalRobot.from_parent(collector, name=n, nodeid=n, target=t)
                             for n, t in zip(nodes, _targets(collector.config)))
    return report


def _node_name(target: str) -> str:
    """A robot's node name: a file's path as given (as pytest names files), or ``dynval:NAME``."""
    return target if target.endswith(".urdf") else f"dynval:{target}"


def _label(target: str) -> str:
    """A robot's test-name prefix: a file's stem, or the name."""
    return Path(target).stem if target.endswith(".urdf") else target


def row_id(quantity: str, engine: str, comparison: str) -> str:
    """A row's id inside the brackets: the quantity with every run of characters that ``-k`` cannot hold
    turned into one ``_``, then ``-ENGINE`` for a property check of one engine.

    >>> row_id("M", "both", "both"), row_id("Mdot - 2C skew", "pinocchio", "both")
    ('M', 'Mdot_2C_skew-pinocchio')
    >>> row_id("g = dV/dq (finite diff.)", "lagrangian", "both")
    'g_dV/dq_finite_diff.-lagrangian'
    """
    text = re.sub(r"[^\w/.+]+", "_", quantity).strip("_")
    return text if engine == comparison else text + "-" + re.sub(r"\W+", "_", engine)


class DynvalRobot(pytest.Collector):
    """One robot's rows: :func:`dynval.validate` runs when pytest collects this node."""

    def __init__(self, *, target: str, **kwargs):
        super().__init__(**kwargs)
        self.target = target

    def collect(self):
        from ..checks.validate import validate
        from ..errors import DynvalError

        config, label = self.config, _label(self.target)
        reporter = config.pluginmanager.get_plugin("terminalreporter")
        start = time.monotonic()
        if reporter is not None:
            reporter.write_line(f"dynval: checking {self.target} ({config.getoption('dynval_samples')} samples) ...")
        try:
            report = validate(self.target, samples=config.getoption("dynval_samples"),
                              seed=config.getoption("dynval_seed"))
        except DynvalError as e:
            return [DynvalRow.from_parent(self, name=f"{label}[load]", report=None, row=None, error=str(e))]
        finally:
            if reporter is not None:
                reporter.write_line(f"dynval: {self.target}: {time.monotonic() - start:.1f} s")
        return [DynvalRow.from_parent(self, name=f"{label}[{row_id(c.quantity, c.engine, report.comparison)}]",
                                      report=report, row=c, error=None) for c in report.checks]


class DynvalFailure(Exception):
    """A failing row: its text is the whole message."""


class DynvalRow(pytest.Item):
    """One row of a robot's report as a test."""

    def __init__(self, *, report, row, error, **kwargs):
        super().__init__(**kwargs)
        self.report, self.row, self.error = report, row, error

    def runtest(self):
        if self.error is not None:
            raise DynvalFailure(self.error)
        if self.row.skipped:  # e.g. qdd where M is singular at every sample: not a pass
            pytest.skip(self.row.skipped)
        if not self.row.passed:
            from ..checks.report import to_text

            raise DynvalFailure(_row_text(to_text(self.report), self.row, self.report))

    def repr_failure(self, excinfo):
        if isinstance(excinfo.value, DynvalFailure):
            return str(excinfo.value)
        return super().repr_failure(excinfo)

    def reportinfo(self):
        return Path(self.parent.target), None, f"dynval: {self.name}"


def _row_text(table: str, row, report) -> str:
    """The summary line, the table's header and this row, and the row's worst sample's state."""
    lines = table.splitlines()
    head = [line for line in lines[1:4] if "quantity" in line or line.strip().startswith("---")]
    mine = [line for line in lines if line.strip().startswith(row.quantity + " ") and f" {row.engine} " in line]
    state = [line for line in lines if line.strip().startswith(f"worst sample of {row.quantity} [{row.engine}]")]
    return "\n".join([lines[0], *head, *mine[:1], *state])
