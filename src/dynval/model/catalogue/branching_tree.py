"""A branching tree: a torso joint carrying two 2-DOF arms, with fixed joints and
rotated inertial frames.

The arms hang from shoulder brackets on fixed joints (merged into the torso body);
each arm ends in a hand on a fixed joint (merged into the forearm). One elbow axis is
oblique, so joint axes are not all aligned with frame axes.
"""

import math

from . import Parameter, RobotDefinition
from . import urdf_writer as uw


def _arm(side, sign, p):
    s = sign
    links = (
        uw.Link(f"{side}_bracket", uw.Inertial(0.4, (0.0, s * 0.03, 0.0), uw.box_inertia(0.4, 0.08, 0.06, 0.05),
                                               (0.2, 0.0, 0.1))),
        uw.Link(f"{side}_upper_arm", uw.Inertial(p["m_upper"], (0.0, 0.01 * s, -p["l_upper"] / 2),
                                                 (0.02, 0.001, -0.002, 0.021, 0.0015 * s, 0.004),
                                                 (0.1, -0.05, 0.3 * s))),
        uw.Link(f"{side}_forearm", uw.Inertial(p["m_fore"], (0.02, 0.0, -p["l_fore"] / 2),
                                               (0.012, -0.0005, 0.001, 0.011, 0.0, 0.002), (-0.2, 0.1, 0.0))),
        uw.Link(f"{side}_hand", uw.Inertial(p["m_hand"], (0.0, 0.0, -0.04),
                                            uw.box_inertia(p["m_hand"], 0.08, 0.03, 0.1), (0.0, 0.3, 0.0))),
    )
    elbow_axis = (0.0, 0.6, 0.8) if s > 0 else (1.0, 0.0, 0.0)
    joints = (
        uw.Joint(f"{side}_mount", "fixed", "torso", f"{side}_bracket", xyz=(0.0, s * p["shoulder_width"] / 2, 0.3),
                 rpy=(s * 0.3, 0.0, 0.1)),
        uw.Joint(f"{side}_shoulder", "revolute", f"{side}_bracket", f"{side}_upper_arm", xyz=(0.0, s * 0.05, 0.0),
                 axis=(0.0, 1.0, 0.0), lower=-2.0, upper=2.0),
        uw.Joint(f"{side}_elbow", "revolute", f"{side}_upper_arm", f"{side}_forearm", xyz=(0.0, 0.0, -p["l_upper"]),
                 rpy=(0.0, 0.2, 0.0), axis=elbow_axis, lower=-2.5, upper=0.5),
        uw.Joint(f"{side}_wrist", "fixed", f"{side}_forearm", f"{side}_hand", xyz=(0.0, 0.0, -p["l_fore"]),
                 rpy=(0.0, 0.0, 0.5)),
    )
    return links, joints


def build(p):
    left_links, left_joints = _arm("left", 1.0, p)
    right_links, right_joints = _arm("right", -1.0, p)
    torso = uw.Link("torso", uw.Inertial(p["m_torso"], (0.02, 0.0, 0.15), (0.30, 0.01, -0.02, 0.25, 0.005, 0.12),
                                         (0.0, 0.1, 0.2)))
    return uw.RobotSpec(
        "branching_tree",
        links=(uw.Link("base_link"), torso) + left_links + right_links,
        joints=(uw.Joint("torso_yaw", "revolute", "base_link", "torso", xyz=(0.0, 0.0, 0.8), axis=(0.0, 0.0, 1.0),
                         lower=-math.pi, upper=math.pi, damping=0.2),)
        + left_joints + right_joints,
        comments=("dynval catalogue: branching_tree (torso with two arms; fixed joints and rotated inertial frames)",),
    )


DEFINITION = RobotDefinition(
    name="branching_tree",
    summary="Torso joint carrying two 2-DOF arms (a tree), fixed joints, rotated inertial frames",
    source=("dynval's own test model, after the branched-tree examples of Featherstone, "
            "Rigid Body Dynamics Algorithms (2008), ch. 4"),
    parameters=(
        Parameter("shoulder_width", 0.4, "m", "distance between the shoulder brackets"),
        Parameter("l_upper", 0.3, "m", "upper-arm length"),
        Parameter("l_fore", 0.25, "m", "forearm length"),
        Parameter("m_torso", 12.0, "kg", "torso mass"),
        Parameter("m_upper", 2.0, "kg", "upper-arm mass"),
        Parameter("m_fore", 1.2, "kg", "forearm mass"),
        Parameter("m_hand", 0.5, "kg", "hand mass"),
        Parameter("g", 9.81, "m/s^2", "gravitational acceleration (along -z)"),
    ),
    build=build,
    poses=lambda p: {"zero": {"torso_yaw": 0.0, "left_shoulder": 0.0, "left_elbow": 0.0,
                              "right_shoulder": 0.0, "right_elbow": 0.0}},
)
