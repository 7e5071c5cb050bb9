"""The classes of bad input of tests/references.py through the command line: `dynval check`
exits 2 with one line on stderr, `dynval lint` 0, 1 or 2 (test_bad_input.py: the Python API)."""

import pytest

from dynval.app.cli import main
from dynval.checks.lint import lint
from dynval.errors import DynvalError
from references import CASES, target, time_limit


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_bad_input_cli(case, tmp_path, capsys):
    """The same inputs through the command line: exit codes and one-line errors."""
    with time_limit(10):
        path = target(case, tmp_path)
        kind, _, code = case.expect.partition(":")
        if kind in ("refused", "blocked", "unphysical"):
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
        elif kind in ("lint", "blocked", "unphysical"):
            findings = lint(path).findings
            severity = next(f.severity for f in findings if f.code == code)
            assert main(["lint", path]) == (1 if any(f.severity == "error" for f in findings) else 0)
            assert code in capsys.readouterr().out and severity in ("error", "warning", "info")
