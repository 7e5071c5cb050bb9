"""A 3-DOF anthropomorphic (RRR elbow) arm from a standard DH table.

Every link has a CoM off the joint axes, off-diagonal inertia products and an
inertial frame rotated away from its DH frame, so every entry of M, C and g is
non-trivial. The inertia tensors are physically consistent (positive definite,
triangle inequality holds); see tests for the check.
"""

import math

from . import Parameter, RobotDefinition
from .dh import DHRow, dh_to_spec


def build(p):
    rows = [
        DHRow(a=0.0, alpha=math.pi / 2, d=p["d1"], mass=p["m1"], com=(0.01, -0.08, 0.02),
              inertia=(0.060, 0.004, -0.002, 0.050, 0.003, 0.040), inertia_rpy=(0.1, -0.2, 0.3)),
        DHRow(a=p["a2"], alpha=0.0, d=0.0, mass=p["m2"], com=(-p["a2"] / 2, 0.01, 0.03),
              inertia=(0.010, 0.001, 0.002, 0.130, -0.001, 0.125), inertia_rpy=(0.0, 0.15, -0.1)),
        DHRow(a=p["a3"], alpha=0.0, d=0.0, mass=p["m3"], com=(-p["a3"] / 2, -0.02, 0.01),
              inertia=(0.004, -0.0005, 0.0003, 0.040, 0.0004, 0.038), inertia_rpy=(0.2, 0.0, 0.25)),
    ]
    return dh_to_spec("anthropomorphic3", rows, "standard",
                      comments=("dynval catalogue: anthropomorphic3 (RRR elbow arm, standard DH)",))


DEFINITION = RobotDefinition(
    name="anthropomorphic3",
    summary="3-DOF spatial RRR elbow arm with offset CoMs and rotated inertial frames",
    source=("Siciliano et al., Robotics: Modelling, Planning and Control (2009), sec. 2.9.3 (DH table); "
            "inertial data dynval's own"),
    parameters=(
        Parameter("d1", 0.4, "m", "height of the shoulder above the base"),
        Parameter("a2", 0.5, "m", "upper-arm length"),
        Parameter("a3", 0.4, "m", "forearm length"),
        Parameter("m1", 8.0, "kg", "mass of link 1"),
        Parameter("m2", 6.0, "kg", "mass of link 2"),
        Parameter("m3", 3.0, "kg", "mass of link 3"),
        Parameter("g", 9.81, "m/s^2", "gravitational acceleration (along -z)"),
    ),
    build=build,
    poses=lambda p: {"zero": {"joint1": 0.0, "joint2": 0.0, "joint3": 0.0},
                     "elbow_up": {"joint1": 0.5, "joint2": 0.8, "joint3": -1.2}},
)
