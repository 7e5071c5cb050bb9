"""Fuzzing with hypothesis: random valid trees validate; random mutations never crash or hang.

CI runs 500 random trees (derandomized, so reproducible). Set DYNVAL_FUZZ_EXAMPLES=5000
(or more) for a long run: ``DYNVAL_FUZZ_EXAMPLES=5000 python -m pytest tests/test_fuzz.py``.
Both tests are marked slow: ``python -m pytest -m "not slow"`` leaves them out.
"""

import math
import os
import signal

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dynval
from dynval import catalogue
from dynval.catalogue import urdf_writer as uw
from dynval.errors import DynvalError
from dynval.validate import validate

EXAMPLES = int(os.environ.get("DYNVAL_FUZZ_EXAMPLES", "500"))
FUZZ = settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


class Deadline:
    """Raise TimeoutError if the block takes longer than ``seconds`` (never hang)."""

    def __init__(self, seconds):
        self.seconds = seconds

    def __enter__(self):
        def boom(*_):
            raise TimeoutError(f"example took longer than {self.seconds} s")
        self.old = signal.signal(signal.SIGALRM, boom)
        signal.setitimer(signal.ITIMER_REAL, self.seconds)

    def __exit__(self, *exc):
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, self.old)


def log_uniform(lo, hi):
    """Floats spread evenly in log scale between lo and hi."""
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda e: 10.0 ** e)


angle = st.floats(-math.pi, math.pi)
unit = st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)).filter(
    lambda v: np.linalg.norm(v) > 0.1).map(lambda v: tuple(np.array(v) / np.linalg.norm(v)))


@st.composite
def trees(draw):
    """A random valid kinematic tree as URDF text: 1-12 joints (revolute, continuous,
    prismatic, fixed; at least one moving), random axes and origins, rotated inertial
    frames. Each tree has a mass scale in 1e-3..1e3 kg and a length scale in 1e-3..1e2 m,
    and each link varies within a factor 10 of them, so that M stays well enough
    conditioned (cond < ~1e10) for a 1e-9 comparison of forward dynamics."""
    n = draw(st.integers(1, 12))
    mass_scale, length_scale = draw(log_uniform(1e-3, 1e3)), draw(log_uniform(1e-3, 1e2))
    types = draw(st.lists(st.sampled_from(["revolute", "continuous", "prismatic", "fixed"]), min_size=n, max_size=n))
    if all(t == "fixed" for t in types):
        types[0] = "revolute"
    links = [uw.Link("link0")]
    joints = []
    for i, jtype in enumerate(types, start=1):
        parent = draw(st.integers(0, i - 1))
        length = length_scale * draw(log_uniform(0.1, 10.0))
        direction = draw(unit)
        mass = mass_scale * draw(log_uniform(0.1, 10.0))
        box = draw(st.tuples(*[st.floats(0.05, 1.0)] * 3))
        size = [b * length for b in box]
        com = tuple(draw(st.floats(-0.5, 0.5)) * length * c for c in draw(unit))
        inertial = uw.Inertial(mass, com, uw.box_inertia(mass, *size), tuple(draw(angle) for _ in range(3)))
        links.append(uw.Link(f"link{i}", inertial))
        travel = length if jtype == "prismatic" else math.pi
        joints.append(uw.Joint(
            f"joint{i}", jtype, f"link{parent}", f"link{i}", xyz=tuple(length * d for d in direction),
            rpy=tuple(draw(angle) for _ in range(3)), axis=draw(unit),
            lower=-draw(st.floats(0.1, 1.0)) * travel, upper=draw(st.floats(0.1, 1.0)) * travel,
            damping=draw(st.one_of(st.none(), st.floats(0.0, 1.0)))))
    return uw.render(uw.RobotSpec("fuzz", tuple(links), tuple(joints)))


@pytest.mark.slow
@FUZZ
@given(text=trees())
def test_random_trees_validate(text, tmp_path_factory):
    path = tmp_path_factory.mktemp("tree") / "fuzz.urdf"
    path.write_text(text)
    with Deadline(30):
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
    with Deadline(30):
        try:
            robot = dynval.load(str(path))
            report = validate(robot, samples=5, seed=2)
        except DynvalError as e:
            assert "\n" not in str(e)
            return
    assert report.passed, str(report)
