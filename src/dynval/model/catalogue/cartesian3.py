"""A Cartesian (PPP) robot: a vertical column stage z, then x, then y.

M is constant and diagonal, M = diag(m1 + m2 + m3, m2 + m3, m3), C = 0, and
gravity loads only the vertical joint: g = ((m1 + m2 + m3) g, 0, 0).
"""

from . import Parameter, RobotDefinition
from . import urdf_writer as uw


def build(p):
    return uw.RobotSpec(
        "cartesian3",
        links=(
            uw.Link("base_link"),
            uw.Link("carriage_z", uw.Inertial(p["m1"], (0.05, 0.0, 0.1), uw.box_inertia(p["m1"], 0.3, 0.3, 0.2))),
            uw.Link("carriage_x", uw.Inertial(p["m2"], (0.2, 0.02, 0.0), uw.box_inertia(p["m2"], 0.6, 0.1, 0.1),
                                              (0.0, 0.0, 0.2))),
            uw.Link("carriage_y", uw.Inertial(p["m3"], (0.0, 0.1, -0.05), uw.box_inertia(p["m3"], 0.1, 0.3, 0.1),
                                              (0.3, 0.0, 0.0))),
        ),
        joints=(
            uw.Joint("z", "prismatic", "base_link", "carriage_z", xyz=(0.0, 0.0, 0.2), axis=(0.0, 0.0, 1.0),
                     lower=0.0, upper=1.0),
            uw.Joint("x", "prismatic", "carriage_z", "carriage_x", xyz=(0.1, 0.0, 0.1), axis=(1.0, 0.0, 0.0),
                     lower=0.0, upper=0.8),
            uw.Joint("y", "prismatic", "carriage_x", "carriage_y", xyz=(0.4, 0.0, 0.0), axis=(0.0, 1.0, 0.0),
                     lower=-0.4, upper=0.4),
        ),
        comments=("dynval catalogue: cartesian3 (PPP Cartesian robot)",),
    )


DEFINITION = RobotDefinition(
    name="cartesian3",
    summary="Cartesian PPP robot (vertical z stage, then x, then y)",
    source=("Siciliano, Sciavicco, Villani & Oriolo, Robotics: Modelling, Planning and Control (2009), "
            "sec. 2.9.1 and 7.3"),
    parameters=(
        Parameter("m1", 5.0, "kg", "mass of the z carriage"),
        Parameter("m2", 3.0, "kg", "mass of the x carriage"),
        Parameter("m3", 1.0, "kg", "mass of the y carriage"),
        Parameter("g", 9.81, "m/s^2", "gravitational acceleration (along -z)"),
    ),
    build=build,
    poses=lambda p: {"home": {"z": 0.5, "x": 0.4, "y": 0.0}},
)
