"""Fuzzing with hypothesis: random valid trees validate; random mutations never crash or hang.

CI runs 300 random trees (derandomized, so reproducible; 500 took 70 s of a CI run near its 15 min
bound). Set DYNVAL_FUZZ_EXAMPLES=5000 (or more) for a long run:
``DYNVAL_FUZZ_EXAMPLES=5000 python -m pytest tests/test_fuzz.py``.
Both tests are marked slow: ``python -m pytest -m "not slow"`` leaves them out.
"""

import os

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dynval
from dynval.checks.validate import validate
from dynval.errors import DynvalError
from dynval.model import catalogue
from references import time_limit, trees

EXAMPLES = int(os.environ.get("DYNVAL_FUZZ_EXAMPLES", "300"))
FUZZ = settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@pytest.mark.slow
@FUZZ
@given(text=trees())
def test_random_trees_validate(text, tmp_path_factory):
    path = tmp_path_factory.mktemp("tree") / "fuzz.urdf"
    path.write_text(text)
    with time_limit(30):
        report = validate(dynval.load(str(path)), samples=8, seed=1)
    assert report.passed, str(report)


GARBAGE = ["abc", "nan", "inf", "-inf", "-1", "0", "1e999", "", "1 2", "0x10", "1e-320", "+-1"]


@st.composite
def mutated(draw):
    """A catalogue URDF with one random mutation: an attribute value replaced by garbage or
    deleted, a tag renamed or swapped with another, an element deleted or duplicated, or
    the file truncated."""
    from lxml import etree

    name = draw(st.sampled_from(sorted(catalogue.definitions())))
    text = catalogue.get(name).render()
    kind = draw(st.sampled_from(["garbage", "delete-attr", "rename-tag", "swap-tags", "delete-element",
                                 "duplicate-element", "truncate"]))
    if kind == "truncate":
        return text[: draw(st.integers(0, len(text) - 1))]
    root = etree.fromstring(text.encode())
    elements = [e for e in root.iter() if isinstance(e.tag, str)]
    el = draw(st.sampled_from(elements))
    if kind in ("garbage", "delete-attr") and el.attrib:
        key = draw(st.sampled_from(sorted(el.attrib)))
        if kind == "garbage":
            el.set(key, draw(st.sampled_from(GARBAGE)))
        else:
            del el.attrib[key]
    elif kind == "rename-tag":
        el.tag = draw(st.sampled_from(["link", "joint", "inertial", "origin", "mass", "axis", "limit", "junk"]))
    elif kind == "swap-tags":
        other = draw(st.sampled_from(elements))
        el.tag, other.tag = other.tag, el.tag
    elif kind == "delete-element" and el is not root:
        el.getparent().remove(el)
    elif kind == "duplicate-element" and el is not root:
        el.getparent().append(etree.fromstring(etree.tostring(el)))
    return etree.tostring(root).decode()


@pytest.mark.slow
@settings(max_examples=max(300, EXAMPLES // 2), deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(text=mutated())
def test_mutations_are_validated_or_refused(text, tmp_path_factory):
    path = tmp_path_factory.mktemp("mut") / "mutant.urdf"
    path.write_text(text)
    with time_limit(30):
        try:
            robot = dynval.load(str(path))
            report = validate(robot, samples=5, seed=2)
        except DynvalError as e:
            assert "\n" not in str(e)
            return
    assert report.passed, str(report)
