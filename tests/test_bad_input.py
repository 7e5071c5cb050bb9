"""Every class of bad input in tests/references.py gets what it should, quickly (through the
Python API; the same cases through the command line are in test_cli_bad_input.py)."""

import re
from pathlib import Path

import pytest

import dynval
from dynval.checks.lint import lint
from dynval.checks.validate import validate
from dynval.errors import DynvalError
from references import CASES, target, time_limit

README = Path(__file__).resolve().parents[1] / "README.md"


@pytest.fixture
def deadline():
    """Fail instead of hanging: 10 s per case."""
    with time_limit(10):
        yield


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_bad_input(case, tmp_path, deadline):
    path = target(case, tmp_path)
    kind, _, code = case.expect.partition(":")
    if kind == "refused":
        with pytest.raises(DynvalError) as info:
            dynval.load(path)
        message = str(info.value)
        assert case.message in message and "\n" not in message
        assert "root:" not in message  # no file content (e.g. /etc/passwd) leaks into the message
        return
    if kind == "unphysical":  # the API refuses what check refuses, with its message, already at load
        with pytest.raises(DynvalError, match="cannot be loaded: link ") as info:
            dynval.load(path)
        assert "\n" not in str(info.value)
        assert code in {f.code for f in lint(path).findings}
        return
    robot = dynval.load(path)
    report = lint(path)
    codes = {f.code for f in report.findings}
    if kind == "accepted":
        assert validate(robot, samples=20).passed
        return
    assert code in codes, report.to_text()
    if kind == "blocked":
        with pytest.raises(DynvalError, match="cannot be checked"):
            validate(robot, samples=5)
    else:
        assert validate(robot, samples=20).passed


def test_at_least_30_classes():
    assert len(CASES) >= 30 and len({c.id for c in CASES}) == len(CASES)


def test_readme_table_lists_every_class():
    text = README.read_text()
    section = text[text.index("## Bad input"):]
    section = section[: section.index("\n## ", 1)]
    listed = re.findall(r"^\| `([a-z0-9-]+)` \|", section, flags=re.M)
    assert listed == [c.id for c in CASES]
