"""A pytest plugin: dynval's check of your URDFs as tests, for a robot-description repository's CI.

Registered through the ``pytest11`` entry point, so installing dynval is enough::

    pytest --dynval urdf/my_robot.urdf --dynval urdf/other.urdf      # or names: --dynval ur5
    # or in pytest.ini / pyproject.toml:  [tool.pytest.ini_options]  dynval_robots = ["urdf/my_robot.urdf"]

Each robot becomes one test per row of ``dynval check`` (the comparisons of the Lagrangian engine with
Pinocchio and the property checks of each engine), with ids ``ROBOT-M``, ``ROBOT-qdd``,
``ROBOT-M symmetric[pinocchio]``; a failing row's message is the row and its worst sample's state
(q, qd, qdd, tau) to reproduce it. A robot that cannot be loaded or checked (a broken URDF, a lint
error that blocks the check) is one failing test ``ROBOT-load`` with dynval's one-line reason.
``--dynval-samples N`` (default 200) and ``--dynval-seed S`` (default 0) set the samples.
"""

from __future__ import annotations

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


def pytest_collection_modifyitems(session, config, items):
    """Append the robots' rows to the collected tests (after pytest's own collection)."""
    for target in _targets(config):
        items.extend(_items(session, target, config.getoption("dynval_samples"), config.getoption("dynval_seed")))


def _label(target: str) -> str:
    """A robot's test-id prefix: a file's stem, or the name."""
    return Path(target).stem if target.endswith(".urdf") else target


def _items(session, target: str, samples: int, seed: int) -> list:
    from .errors import DynvalError
    from .validate import validate

    label = _label(target)
    try:
        report = validate(target, samples=samples, seed=seed)
    except DynvalError as e:
        return [DynvalRow.from_parent(session, name=f"{label}-load", report=None, row=None, error=str(e))]
    return [DynvalRow.from_parent(session, name=f"{label}-{c.quantity}"
                                  + ("" if c.engine == report.comparison else f"[{c.engine}]"),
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
        if not self.row.passed:
            from .report import to_text

            raise DynvalFailure(_row_text(to_text(self.report), self.row, self.report))

    def repr_failure(self, excinfo):
        if isinstance(excinfo.value, DynvalFailure):
            return str(excinfo.value)
        return super().repr_failure(excinfo)

    def reportinfo(self):
        where = self.report.robot if self.report is not None else self.name
        return Path(where), None, f"dynval: {self.name}"


def _row_text(table: str, row, report) -> str:
    """The summary line, the table's header and this row, and the row's worst sample's state."""
    lines = table.splitlines()
    head = [line for line in lines[1:4] if "quantity" in line or line.strip().startswith("---")]
    mine = [line for line in lines if line.strip().startswith(row.quantity + " ") and f" {row.engine} " in line]
    state = [line for line in lines if line.strip().startswith(f"worst sample of {row.quantity} [{row.engine}]")]
    return "\n".join([lines[0], *head, *mine[:1], *state])
