"""Simple pendulum: a point mass ``m`` on a massless rod of length ``l``.

The hinge is continuous about y; q = 0 hangs straight down, so
M = m l^2 and g(q) = m g l sin(q).
"""

import math

from . import Parameter, RobotDefinition
from . import urdf_writer as uw


def build(p):
    return uw.RobotSpec(
        "pendulum",
        links=(uw.Link("pivot"), uw.Link("rod"), uw.point_mass("bob", p["m"])),
        joints=(
            uw.Joint("hinge", "continuous", "pivot", "rod", axis=(0.0, 1.0, 0.0)),
            uw.Joint("rod_to_bob", "fixed", "rod", "bob", xyz=(0.0, 0.0, -p["l"])),
        ),
        comments=("dynval catalogue: pendulum (point mass on a massless rod, q = 0 hanging down)",),
    )


DEFINITION = RobotDefinition(
    name="pendulum",
    summary="Simple pendulum: point mass on a massless rod",
    source="Spong, Hutchinson & Vidyasagar, Robot Modeling and Control (2006), sec. 7.1",
    parameters=(
        Parameter("l", 1.0, "m", "rod length"),
        Parameter("m", 1.0, "kg", "bob mass"),
        Parameter("g", 9.81, "m/s^2", "gravitational acceleration (along -z)"),
    ),
    build=build,
    poses=lambda p: {"down": {"hinge": 0.0}, "horizontal": {"hinge": math.pi / 2}, "up": {"hinge": math.pi}},
)
