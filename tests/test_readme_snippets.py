"""Every ```python block of the README runs as written, from the repository root, in a fresh namespace."""

import contextlib
import io
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: the README's simulation gets the compiled core by the "auto" rule of dynval.engines.lagrange.core_choice
#: (conftest.py)
pytestmark = pytest.mark.compiled_core
BLOCKS = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), flags=re.S)


def test_the_readme_has_snippets():
    assert len(BLOCKS) >= 4


@pytest.mark.parametrize("code", BLOCKS, ids=[f"block{k}-{b.splitlines()[-1][:30]}" for k, b in enumerate(BLOCKS)])
def test_snippet_runs(code, monkeypatch):
    monkeypatch.chdir(ROOT)
    namespace = {}
    with contextlib.redirect_stdout(io.StringIO()) as out:
        exec(compile(code, "README.md", "exec"), namespace)
    if "validate_model(" in code:  # the hand-derived model section: Kelly's closed form passes
        assert namespace["report"].passed and "PASS" in out.getvalue()
    if "dynval.validate(robot" in code:
        assert namespace["report"].passed
