"""The damper-spring-mass system of Fig 2.2 (m xdd + b xd + k x = p u, Eq 2.10).

A mass on a horizontal prismatic joint. The damper ``b`` is URDF joint dynamics; the
spring ``k`` and the input gain ``p`` have no URDF element and are catalogue data
(said so in the URDF as a comment). Values are Algorithm 2.1's.
"""

from . import Parameter, RobotDefinition
from . import urdf_writer as uw


def build(p):
    return uw.RobotSpec(
        "spring_mass_damper",
        links=(uw.Link("ground"), uw.Link("mass", uw.Inertial(p["m"], inertia=uw.box_inertia(p["m"], 0.2, 0.2, 0.2)))),
        joints=(
            uw.Joint("x", "prismatic", "ground", "mass", axis=(1.0, 0.0, 0.0), lower=-100.0, upper=100.0,
                     effort=1000.0, velocity=100.0, damping=p["b"], friction=0.0),
        ),
        comments=(
            "dynval catalogue: spring_mass_damper (lecture notes Fig 2.2, Algorithm 2.1)",
            f"Not representable in URDF, kept as dynval catalogue data: spring stiffness k = {uw.fmt(p['k'])} N/m "
            f"on joint x (rest at x = 0), input gain p = {uw.fmt(p['p'])} (force = p u).",
        ),
    )


DEFINITION = RobotDefinition(
    name="spring_mass_damper",
    summary="Fig 2.2 damper-spring-mass: m xdd + b xd + k x = p u",
    source=("Perez-Cisneros lecture notes, Fig 2.2, Eq 2.10-2.16, Algorithm 2.1; "
            "after Ogata, Modern Control Engineering (1997)"),
    parameters=(
        Parameter("m", 10.0, "kg", "mass"),
        Parameter("k", 0.1, "N/m", "spring stiffness (catalogue data)"),
        Parameter("b", 0.5, "N s/m", "viscous damping (URDF joint dynamics)"),
        Parameter("p", 1.0, "1", "input gain: force = p u (catalogue data)"),
        Parameter("g", 9.81, "m/s^2", "gravitational acceleration (along -z, orthogonal to the motion)"),
    ),
    build=build,
    springs=lambda p: {"x": p["k"]},
    input_gains=lambda p: {"x": p["p"]},
    poses=lambda p: {"rest": {"x": 0.0}, "static_step": {"x": p["p"] / p["k"]}},
)
