"""Hypothesis strategies shared by the fuzz tests: random valid kinematic trees as URDF text."""

import math

import numpy as np
from hypothesis import strategies as st

from dynval.catalogue import urdf_writer as uw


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
