"""The Pelican: Kelly, Santibanez & Loria's 2-DOF arm in a vertical plane (ch. 5).

Both joints turn about y; both angles are measured from the downward vertical, as in
the book, so V = -(m1 lc1 + m2 l1) g cos q1 - m2 lc2 g cos(q1 + q2). The link inertias
I1, I2 are about the CoM and the axis normal to the plane (URDF iyy); the in-plane
moments (not in the book, never excited by the planar motion) are set to I and I/100
so that the tensors are physically consistent.
"""

import math

from . import Parameter, RobotDefinition
from . import urdf_writer as uw


def _inertia(I):
    return (I, 0.0, 0.0, I, 0.0, I / 100.0)


def build(p):
    return uw.RobotSpec(
        "pelican",
        links=(
            uw.Link("base_link"),
            uw.Link("link1", uw.Inertial(p["m1"], (0.0, 0.0, -p["lc1"]), _inertia(p["I1"]))),
            uw.Link("link2", uw.Inertial(p["m2"], (0.0, 0.0, -p["lc2"]), _inertia(p["I2"]))),
        ),
        joints=(
            uw.Joint("q1", "revolute", "base_link", "link1", axis=(0.0, 1.0, 0.0), lower=-math.pi, upper=math.pi,
                     effort=150.0, velocity=10.0),
            uw.Joint("q2", "revolute", "link1", "link2", xyz=(0.0, 0.0, -p["l1"]), axis=(0.0, 1.0, 0.0),
                     lower=-math.pi, upper=math.pi, effort=15.0, velocity=10.0),
        ),
        comments=("dynval catalogue: pelican (Kelly, Santibanez & Loria, "
                  "Control of Robot Manipulators in Joint Space, ch. 5)",),
    )


DEFINITION = RobotDefinition(
    name="pelican",
    summary="Pelican 2-DOF vertical planar arm (angles from the downward vertical)",
    source="Kelly, Santibanez & Loria, Control of Robot Manipulators in Joint Space (Springer 2005), ch. 5, Table 5.1",
    parameters=(
        Parameter("l1", 0.26, "m", "length of link 1"),
        Parameter("l2", 0.26, "m", "length of link 2"),
        Parameter("lc1", 0.0983, "m", "distance from joint 1 to the CoM of link 1"),
        Parameter("lc2", 0.0229, "m", "distance from joint 2 to the CoM of link 2"),
        Parameter("m1", 6.5225, "kg", "mass of link 1"),
        Parameter("m2", 2.0458, "kg", "mass of link 2"),
        Parameter("I1", 0.1213, "kg m^2", "inertia of link 1 about its CoM, normal to the plane"),
        Parameter("I2", 0.0116, "kg m^2", "inertia of link 2 about its CoM, normal to the plane"),
        Parameter("g", 9.81, "m/s^2", "gravitational acceleration (along -z)"),
    ),
    build=build,
    poses=lambda p: {"down": {"q1": 0.0, "q2": 0.0}, "up": {"q1": math.pi, "q2": 0.0},
                     "horizontal": {"q1": math.pi / 2, "q2": 0.0}, "folded": {"q1": 0.3, "q2": -2.5}},
)
