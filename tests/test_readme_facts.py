"""The README's quoted tolerances equal the code's (tests/test_readme_facts.py keeps them from drifting).

Every ``NAME`` = value (or ``tolerances.NAME`` (value)) the README quotes for a constant of
dynval.tolerances must be that constant, and the prose figures of the comparison rule too.
"""

import re
from pathlib import Path

import pytest

from dynval import tolerances as tol

README = (Path(__file__).resolve().parents[1] / "README.md").read_text()
QUOTED = re.findall(r"`(?:tolerances\.)?([A-Z][A-Z_]+)`\s*(?:=\s*|\()\s*([0-9][0-9.e+-]*)", README)
PROSE = [  # (the README's phrase with the number as a group, the constant)
    (r"with `rtol = ([0-9.e+-]+)` and", "RTOL"),
    (r"`atol = ([0-9.e+-]+) × \(the robot's median size", "ATOL_FACTOR"),
    (r"the finite-difference check uses\s+([0-9.e+-]+)\.", "FD_RTOL"),
]


def test_the_readme_quotes_tolerances():
    assert len(QUOTED) >= 3, QUOTED


@pytest.mark.parametrize("name, value", QUOTED, ids=[n for n, _ in QUOTED])
def test_quoted_constant_is_the_codes(name, value):
    assert hasattr(tol, name), f"README quotes {name}, which dynval.tolerances does not define"
    assert float(value) == getattr(tol, name), f"README says {name} = {value}, the code {getattr(tol, name)}"


@pytest.mark.parametrize("pattern, name", PROSE, ids=[n for _, n in PROSE])
def test_prose_figure_is_the_codes(pattern, name):
    match = re.search(pattern, README)
    assert match, f"README no longer says: {pattern}"
    assert float(match.group(1)) == getattr(tol, name)
