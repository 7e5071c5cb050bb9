"""Lecture Example 1 (Fig 2.1): one revolute joint about the vertical, two point masses.

The link rises vertically by ``l1`` (point mass ``m1`` at its end), then continues for
``l2`` at the constant elevation angle ``phi`` (point mass ``m2`` at its end). The point
masses are child links on fixed joints, so the model is exactly the lecture's:
T = 1/2 m2 l2^2 cos^2(phi) qd^2 (Eq 2.4), V = m1 l1 g + m2 (l1 + l2 sin(phi)) g (Eq 2.5).
"""

import math

from . import Parameter, RobotDefinition, xmath
from . import urdf_writer as uw


def build(p):
    return uw.RobotSpec(
        "lecture_example1",
        links=(uw.Link("base_link"), uw.Link("arm"), uw.point_mass("mass1", p["m1"]), uw.point_mass("mass2", p["m2"])),
        joints=(
            uw.Joint("q1", "continuous", "base_link", "arm", axis=(0.0, 0.0, 1.0)),
            uw.Joint("arm_to_mass1", "fixed", "arm", "mass1", xyz=(0.0, 0.0, p["l1"])),
            uw.Joint(
                "arm_to_mass2", "fixed", "arm", "mass2",
                xyz=(p["l2"] * xmath.cos(p["phi"]), 0.0, p["l1"] + p["l2"] * xmath.sin(p["phi"])),
            ),
        ),
        comments=("dynval catalogue: lecture_example1 (Perez-Cisneros lecture notes, Example 1, Fig 2.1)",),
    )


DEFINITION = RobotDefinition(
    name="lecture_example1",
    summary="Lecture Example 1: rotation about the vertical, point masses m1, m2",
    source=("Perez-Cisneros, Dynamics for Robotic Manipulators (2005), Example 1, Fig 2.1; "
            "after Kelly & Santibanez (2003)"),
    parameters=(
        Parameter("l1", 0.5, "m", "length of the vertical section"),
        Parameter("l2", 0.4, "m", "length of the inclined section"),
        Parameter("phi", math.pi / 6, "rad", "constant elevation angle of the inclined section"),
        Parameter("m1", 1.0, "kg", "point mass at the end of l1"),
        Parameter("m2", 2.0, "kg", "point mass at the end of l2"),
        Parameter("g", 9.81, "m/s^2", "gravitational acceleration (along -z)"),
    ),
    build=build,
    poses=lambda p: {"zero": {"q1": 0.0}, "half_turn": {"q1": math.pi}},
)
