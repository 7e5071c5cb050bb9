"""dynval's yourdfpy model against Pinocchio's own URDF parse (both parsers agree)."""

import numpy as np
import pytest

import dynval
from dynval.errors import URDFError
from dynval.formats.urdf import load_model


def _pinocchio_inertias(robot):
    """(mass, lever, inertia) per joint of dynval's model (mimic joints included), by name, from Pinocchio's
    model.inertias."""
    pm = robot.pinocchio.model
    out = []
    for joint in robot.model.joints:
        Y = pm.inertias[pm.getJointId(joint.name)]
        out.append((Y.mass, np.array(Y.lever), np.array(Y.inertia)))
    return out


def _assert_same_inertias(robot):
    assert len(robot.model.bodies) == len(robot.model.joints)
    for body, (m, c, I) in zip(robot.model.bodies, _pinocchio_inertias(robot)):
        assert body.mass == pytest.approx(m, rel=1e-12, abs=1e-12), body.name
        np.testing.assert_allclose(body.com, c, rtol=1e-10, atol=1e-12, err_msg=body.name)
        np.testing.assert_allclose(body.inertia, I, rtol=1e-10, atol=1e-12, err_msg=body.name)


def test_catalogue_inertias_match_pinocchio(robot):
    _assert_same_inertias(robot)


@pytest.mark.slow
def test_zoo_inertias_match_pinocchio(zoo_robot):
    _assert_same_inertias(zoo_robot)


def test_joint_placements_match_pinocchio(robot):
    pm = robot.pinocchio.model
    for i, name in enumerate(robot.joint_names):
        jid = pm.getJointId(name)
        parent = pm.parents[jid]
        assert (robot.model.parent[i] == -1) == (parent == 0)
        np.testing.assert_allclose(robot.model.placement[i], pm.jointPlacements[jid].homogeneous, rtol=0.0, atol=1e-12)


ROTATED = b"""<?xml version="1.0"?>
<robot name="rotated">
  <link name="base"/>
  <link name="arm">
    <inertial><origin xyz="0.1 0.2 0.3" rpy="0.4 -0.5 0.6"/><mass value="2"/>
      <inertia ixx="0.3" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.1"/></inertial>
  </link>
  <link name="tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="fix" type="fixed"><parent link="arm"/><child link="tip"/><origin xyz="1 0 0" rpy="0 0 1"/></joint>
</robot>
"""


def test_rotated_inertial_and_fixed_merge_by_hand():
    """R I R^T for a rotated <inertial>, then the parallel-axis theorem, written out here."""
    from dynval.foundation.spatial import rpy_to_matrix

    m = load_model(ROTATED)
    R = rpy_to_matrix([0.4, -0.5, 0.6])
    c1, c2 = np.array([0.1, 0.2, 0.3]), np.array([1.0, 0.0, 0.0])
    c = (2 * c1 + 1 * c2) / 3
    I = R @ np.diag([0.3, 0.2, 0.1]) @ R.T
    for mk, ck in ((2.0, c1), (1.0, c2)):
        d = ck - c
        I = I + mk * (d @ d * np.eye(3) - np.outer(d, d))
    body = m.bodies[0]
    assert body.mass == 3.0 and body.links == ("arm", "tip")
    np.testing.assert_allclose(body.com, c, rtol=0, atol=1e-15)
    np.testing.assert_allclose(body.inertia, I, rtol=0, atol=1e-15)


def test_tree_order_and_parents_of_the_branching_tree():
    m = dynval.load("branching_tree").model
    assert m.joint_names == ("torso_yaw", "left_shoulder", "left_elbow", "right_shoulder", "right_elbow")
    assert m.parent == (-1, 0, 1, 0, 3)
    assert m.bodies[0].links == ("torso", "left_bracket", "right_bracket")


@pytest.mark.parametrize("text, message", [
    (b"<robot name='x'><link name='a'>", "malformed XML"),
    (b"<robt name='x'/>", "expected <robot>"),
    (b'<?xml version="1.0"?><!DOCTYPE r [<!ENTITY e "x">]><robot name="x"><link name="a"/></robot>', "entity"),
    (b"<robot name='x'><link name='a'/><link name='b'/></robot>", "exactly one root link"),
    (b"<robot name='x'><link name='a'><inertial><mass value='abc'/></inertial></link></robot>",
     "cannot be read|not a number"),
], ids=["truncated-xml", "not-a-robot", "entity", "two-root-links", "mass-not-a-number"])
def test_bad_urdf_is_a_urdf_error(text, message):
    with pytest.raises(URDFError, match=message):
        load_model(text)


def test_missing_file_is_a_urdf_error(tmp_path):
    with pytest.raises(URDFError, match="no such URDF file"):
        dynval.load(str(tmp_path / "missing.urdf"))
