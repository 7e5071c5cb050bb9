"""A SCARA (RRPR) arm from a standard DH table (Spong's SCARA, Table 3.3).

Joints 1, 2 and 4 turn about the vertical, joint 3 slides along it (downwards), so
gravity loads only the prismatic joint: z2 points down (alpha2 = pi), so extending
the quill lowers V and g3 = dV/dq3 = -(m3 + m4) g.
"""

import math

from . import Parameter, RobotDefinition
from .dh import DHRow, dh_to_spec


def build(p):
    rows = [
        DHRow(a=p["a1"], alpha=0.0, d=p["d1"], mass=p["m1"], com=(-p["a1"] / 2, 0.0, 0.0),
              inertia=(0.01, 0.0, 0.0, 0.08, 0.0, 0.08), lower=-2.5, upper=2.5),
        DHRow(a=p["a2"], alpha=math.pi, d=0.0, mass=p["m2"], com=(-p["a2"] / 2, 0.0, 0.02),
              inertia=(0.006, 0.0, 0.001, 0.05, 0.0, 0.05), lower=-2.5, upper=2.5),
        DHRow(a=0.0, alpha=0.0, d=0.0, joint="prismatic", mass=p["m3"], com=(0.0, 0.0, -0.1),
              inertia=(0.005, 0.0, 0.0, 0.005, 0.0, 0.0004), lower=0.0, upper=0.3),
        DHRow(a=0.0, alpha=0.0, d=p["d4"], mass=p["m4"], com=(0.0, 0.0, -0.02),
              inertia=(0.0004, 0.0, 0.0, 0.0004, 0.0, 0.0003), lower=-math.pi, upper=math.pi),
    ]
    return dh_to_spec("scara", rows, "standard", comments=("dynval catalogue: scara (RRPR, standard DH)",))


DEFINITION = RobotDefinition(
    name="scara",
    summary="SCARA RRPR arm (standard DH)",
    source=("Spong, Hutchinson & Vidyasagar, Robot Modeling and Control (2006), Table 3.3 (DH table); "
            "inertial data dynval's own"),
    parameters=(
        Parameter("d1", 0.4, "m", "height of the first link"),
        Parameter("a1", 0.35, "m", "length of link 1"),
        Parameter("a2", 0.3, "m", "length of link 2"),
        Parameter("d4", 0.1, "m", "tool flange offset"),
        Parameter("m1", 10.0, "kg", "mass of link 1"),
        Parameter("m2", 6.0, "kg", "mass of link 2"),
        Parameter("m3", 1.5, "kg", "mass of the quill (prismatic link)"),
        Parameter("m4", 0.5, "kg", "mass of the wrist"),
        Parameter("g", 9.81, "m/s^2", "gravitational acceleration (along -z)"),
    ),
    build=build,
    poses=lambda p: {"zero": {"joint1": 0.0, "joint2": 0.0, "joint3": 0.0, "joint4": 0.0}},
)
