"""Every class of bad input in tests/bad_inputs.py gets what it should, quickly."""

import re
import signal
from pathlib import Path

import pytest

import dynval
from dynval.errors import DynvalError
from dynval.lint import lint
from dynval.validate import validate

from bad_inputs import CASES

README = Path(__file__).resolve().parents[1] / "README.md"


@pytest.fixture
def deadline():
    """Fail instead of hanging: 10 s per case."""
    def boom(*_):
        raise TimeoutError("took longer than 10 s")

    old = signal.signal(signal.SIGALRM, boom)
    signal.alarm(10)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, old)


def target(case, tmp_path):
    made = case.make(tmp_path)
    if isinstance(made, str):
        path = tmp_path / f"{case.id}.urdf"
        path.write_text(made)
        return str(path)
    return str(made)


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


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_bad_input_cli(case, tmp_path, deadline, capsys):
    """The same inputs through the command line: exit codes and one-line errors."""
    from dynval.cli import main

    path = target(case, tmp_path)
    kind, _, code = case.expect.partition(":")
    if kind in ("refused", "blocked"):
        assert main(["check", path, "--samples", "5"]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("dynval: error: ") and "Traceback" not in err[0]
    if kind == "refused":  # unreadable input: lint exits 2; a readable document with errors: 1
        try:
            lint(path)
            expected = 1
        except DynvalError:
            expected = 2
        assert main(["lint", path]) == expected
    elif kind in ("lint", "blocked"):
        findings = lint(path).findings
        severity = next(f.severity for f in findings if f.code == code)
        assert main(["lint", path]) == (1 if any(f.severity == "error" for f in findings) else 0)
        assert code in capsys.readouterr().out and severity in ("error", "warning", "info")
