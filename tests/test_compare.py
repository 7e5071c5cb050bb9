"""``dynval compare``: pairs the project writes itself. Each catalogue robot as URDF and as MJCF is the same robot;
copies with one change each are different, and compare names that change first, and only that change."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from lxml import etree

import dynval
from dynval.checks.compare import compare, map_joints
from dynval.errors import ParameterError, UnsupportedModelError
from references import CATALOGUE, MUJOCO_REFUSES

ROBOT = "anthropomorphic3"  # three revolute joints, rotated joint and inertial frames


def urdf_tree(name=ROBOT):
    return etree.fromstring(dynval.model.catalogue.get(name).render().encode())


def write(tmp_path, root, name="b.urdf"):
    path = tmp_path / name
    path.write_bytes(etree.tostring(root, xml_declaration=True))
    return path


def original(tmp_path):
    return write(tmp_path, urdf_tree(), "a.urdf")


def xyz(element, attr="xyz"):
    return np.array([float(v) for v in element.get(attr).split()])


def set_xyz(element, v, attr="xyz"):
    element.set(attr, " ".join(repr(float(x)) for x in v))


@pytest.mark.parametrize("name", CATALOGUE)
def test_each_catalogue_robot_as_urdf_and_as_mjcf_is_the_same(name, tmp_path):
    if name in MUJOCO_REFUSES:
        pytest.skip(f"MuJoCo's compiler refuses {name}'s MJCF ({MUJOCO_REFUSES[name]}), so there is no pair")
    mjcf = tmp_path / f"{name}.xml"
    mjcf.write_text(dynval.model.catalogue.get(name).render_mjcf())
    result = compare(name, mjcf, samples=50)
    assert result.same, str(result)
    assert all(r.max_rel < 1e-9 for r in result.dynamics)


def test_a_link_five_percent_heavier_is_named_with_both_masses(tmp_path):
    root = urdf_tree()
    root.find("link[@name='link2']/inertial/mass").set("value", repr(6 * 1.05))
    result = compare(original(tmp_path), write(tmp_path, root), samples=50)
    assert not result.same and [f.where for f in result.findings] == ["body 'link2'"]
    first = result.findings[0]
    assert first.kind == "inertia" and "mass 6 vs 6.3 kg" in first.what
    assert min(first.share[k] for k in ("M", "g", "tau", "qdd")) > 0.999  # it explains the whole difference
    qdd = next(r for r in result.dynamics if r.quantity == "qdd")
    assert 1e-3 < qdd.max_rel < 1  # a heavier link2 accelerates the arm differently under the same torques


def test_a_com_moved_three_millimetres(tmp_path):
    root = urdf_tree()
    origin = root.find("link[@name='link3']/inertial/origin")
    set_xyz(origin, xyz(origin) + [0.0, 0.003, 0.0])
    result = compare(original(tmp_path), write(tmp_path, root), samples=50)
    assert [(f.kind, f.where) for f in result.findings] == [("inertia", "body 'link3'")]
    assert "CoM 3 mm apart" in result.findings[0].what and "mass" not in result.findings[0].what


def test_a_flipped_axis_is_a_kinematic_difference(tmp_path):
    root = urdf_tree()
    axis = root.find("joint[@name='joint2']/axis")
    set_xyz(axis, -xyz(axis))
    result = compare(original(tmp_path), write(tmp_path, root), samples=50)
    assert result.findings[0].kind == "kinematics" and result.findings[0].where == "joint 'joint2'"
    assert "axis flipped" in result.findings[0].what
    assert len(result.findings) == 1 and not result.same
    # at the samples link2 turns by -q2 instead of q2 relative to link1: a turn of 2 q2 apart (as an angle in
    # [0, 180] degrees), the largest of the samples
    turn = next(r for r in result.dynamics if r.quantity == "body orientations")
    q2 = np.abs(dynval.checks.validate.sample_states(dynval.load(ROBOT), 50, 0).q[:, 1])
    assert turn.worst_entry in ("body 'link2'", "body 'link3'") and turn.unit == "deg"
    assert turn.max_rel == pytest.approx(np.degrees(np.abs(np.angle(np.exp(2j * q2)))).max(), rel=1e-9)


def test_a_joint_origin_moved_is_named_at_that_joint_only(tmp_path):
    root = urdf_tree()
    origin = root.find("joint[@name='joint3']/origin")
    set_xyz(origin, xyz(origin) + [0.0, 0.0028, 0.0])  # across joint3's axis (z of its frame)
    result = compare(original(tmp_path), write(tmp_path, root), samples=50)
    assert result.findings[0].kind == "kinematics" and result.findings[0].where == "joint 'joint3'", str(result)
    assert "2.8 mm" in result.findings[0].what
    assert [f for f in result.findings if f.kind == "kinematics"] == [result.findings[0]]


def test_a_base_turned_about_the_vertical_changes_no_dynamics_and_is_named(tmp_path):
    """The whole arm turned 90 degrees about z on a new world link: M, g, tau agree (a turn about gravity's axis)
    and the one finding is the base's placement."""
    root = urdf_tree()
    root.insert(0, etree.fromstring('<link name="world"/>'))
    root.append(etree.fromstring('<joint name="mount" type="fixed"><parent link="world"/><child link="link0"/>'
                                 '<origin xyz="0 0 0" rpy="0 0 1.5707963267948966"/></joint>'))
    result = compare(original(tmp_path), write(tmp_path, root), samples=50)
    assert [f.where for f in result.findings] == ["the base"], str(result)
    assert "turned 90 degrees" in result.findings[0].what
    assert all(r.same for r in result.dynamics) and not result.same


def test_joints_renamed_with_a_prefix_are_matched(tmp_path):
    text = dynval.model.catalogue.get(ROBOT).render().replace('"joint', '"arm_joint')
    b = tmp_path / "b.urdf"
    b.write_text(text)
    result = compare(original(tmp_path), b, samples=30)
    assert result.same and "prefix or suffix stripped" in result.mapping
    assert result.joints[0] == ("joint1", "arm_joint1")


def test_a_fixed_joint_splitting_a_link_is_the_same_robot(tmp_path):
    """link3's inertial moved to a new link welded to it: the moving body is the same."""
    root = urdf_tree()
    link3 = root.find("link[@name='link3']")
    inertial = link3.find("inertial")
    link3.remove(inertial)
    extra = etree.SubElement(root, "link", name="link3_mass")
    extra.append(inertial)
    root.append(etree.fromstring('<joint name="split" type="fixed"><parent link="link3"/><child link="link3_mass"/>'
                                 '<origin xyz="0 0 0" rpy="0 0 0"/></joint>'))
    result = compare(original(tmp_path), write(tmp_path, root), samples=30)
    assert result.same, str(result)


def test_armature_added_is_a_joint_finding_that_explains_M(tmp_path):
    root = urdf_tree()
    root.set("nsmap", "")
    root.append(etree.fromstring(
        '<transmission name="t2" xmlns:drake="http://drake.mit.edu"><type>transmission_interface/SimpleTransmission'
        '</type><joint name="joint2"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>'
        '<actuator name="m2"><drake:rotor_inertia value="0.001"/><drake:gear_ratio value="10"/></actuator>'
        '</transmission>'))
    result = compare(original(tmp_path), write(tmp_path, root), samples=30)
    assert [(f.kind, f.where) for f in result.findings] == [("joint", "joint 'joint2'")], str(result)
    assert "armature 0 vs 0.1" in result.findings[0].what and result.findings[0].share["M"] > 0.999


def test_the_mapping_refuses_what_it_cannot_match():
    with pytest.raises(ParameterError, match="A has 2 moving joints and B 3"):
        map_joints(("a", "b"), ("a", "b", "c"))
    with pytest.raises(ParameterError, match="cannot map the joints of A and B: 1 of 2 match by name; A only: b; "
                                             "B only: x"):
        map_joints(("a", "b"), ("a", "x"))
    assert map_joints(("a", "b"), ("a", "x"), {"b": "x"})[0] == {"a": "a", "b": "x"}
    with pytest.raises(ParameterError, match="--map b=y: no such joint in B"):
        map_joints(("a", "b"), ("a", "x"), {"b": "y"})


def test_a_description_dynval_check_refuses_is_refused_by_compare_too(tmp_path):
    """A joint origin of 1e308 m (what lint calls magnitude-out-of-range): refused in one line naming the joint
    (before: numpy's "SVD did not converge" in the base alignment, an internal error)."""
    root = urdf_tree()
    set_xyz(root.find("joint[@name='joint2']/origin"), [-1e308, 0.0, 0.0])
    with pytest.raises(UnsupportedModelError, match=r"cannot be checked: joint 'joint2': origin xyz .* 1e\+308"):
        compare(original(tmp_path), write(tmp_path, root), samples=5)


def test_the_command_exits_0_1_2(tmp_path):
    a = original(tmp_path)
    root = urdf_tree()
    root.find("link[@name='link2']/inertial/mass").set("value", "6.3")
    b = write(tmp_path, root)

    def run(*args):
        return subprocess.run([sys.executable, "-m", "dynval", "compare", *map(str, args), "--samples", "20"],
                              capture_output=True, text=True)

    plot, js = tmp_path / "diff.png", tmp_path / "diff.json"
    same, different, bad = run(a, a), run(a, b, "--plot", plot, "--json", js), run(a, "pelican")
    assert same.returncode == 0 and "SAME" in same.stdout
    assert different.returncode == 1 and "body 'link2': mass 6 vs 6.3 kg" in different.stdout
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    data = json.loads(js.read_text())
    assert data["same"] is False and [b["body"] for b in data["bodies"]] == ["link1", "link2", "link3"]
    assert data["bodies"][1]["mass_b_kg"] == pytest.approx(6.3, rel=1e-12)
    assert bad.returncode == 2 and "A has 3 moving joints and B 2" in bad.stderr
    assert len(bad.stderr.strip().splitlines()) == 1 and "Traceback" not in bad.stderr


def test_output_into_a_closed_pipe_ends_quietly():
    """``dynval list --zoo | head -1``: the reader goes away; the command ends without a line on stderr (a
    BrokenPipeError is an OSError, and was reported as "dynval: error: Broken pipe")."""
    done = subprocess.run(f"{sys.executable} -m dynval list --zoo | head -1", shell=True, capture_output=True,
                          text=True)
    assert done.stdout.count("\n") == 1 and done.stderr == ""


def test_a_map_file_and_bad_tolerances(tmp_path):
    text = dynval.model.catalogue.get(ROBOT).render().replace('"joint1"', '"base_yaw"')
    b = tmp_path / "b.urdf"
    b.write_text(text)
    pairs = tmp_path / "map.txt"
    pairs.write_text("# A = B\njoint1 = base_yaw\n\n")
    from dynval.app.compare_command import joint_map

    assert joint_map([str(pairs)]) == {"joint1": "base_yaw"}
    assert compare(original(tmp_path), b, samples=10, joint_map=joint_map([str(pairs)])).same
    with pytest.raises(ParameterError, match="--map joint1: expected A_JOINT=B_JOINT"):
        joint_map(["joint1"])
    with pytest.raises(ParameterError, match="position must be a finite number >= 0, got -1"):
        compare(ROBOT, ROBOT, position=-1)
    with pytest.raises(ParameterError, match="samples must be a positive integer"):
        compare(ROBOT, ROBOT, samples=0)


def test_catalogue_parameters_of_each_side(capsys):
    """``--set-a`` / ``--set-b``: one catalogue robot against itself with one parameter changed on one side."""
    from dynval.app.cli import main

    m2 = next(p.default for p in dynval.model.catalogue.get("pelican").parameters if p.name == "m2")
    assert dynval.compare is compare and not compare("pelican", dynval.load("pelican", m2=1.05 * m2), samples=5).same
    assert main(["compare", "pelican", "pelican", "--set-b", f"m2={1.05 * m2!r}", "--samples", "10"]) == 1
    out = capsys.readouterr().out
    assert f"body 'link2': mass {m2:g} vs {1.05 * m2:g} kg (explains 100 % of M" in out
    assert main(["compare", "pelican", "pelican", "--set-a", f"m2={1.05 * m2!r}", "--set-b", f"m2={1.05 * m2!r}",
                 "--samples", "10"]) == 0
    capsys.readouterr()
    assert main(["compare", "pelican", "pelican", "--set-b", "m2"]) == 2
    assert capsys.readouterr().err.strip() == "dynval: error: --set-b expects NAME=VALUE, got 'm2'"


def test_ball_joints_compare_body_by_body(tmp_path):
    """An MJCF chain of two ball joints against a copy whose forearm is 5 % heavier: the forearm is the one finding
    and explains the whole difference (the zero pose holds every ball's identity quaternion)."""
    chain = Path(__file__).parent / "mjcf" / "ball_chain.xml"
    heavier = tmp_path / "b.xml"
    heavier.write_text(chain.read_text().replace('mass="0.9"', 'mass="0.945"'))
    assert compare(chain, chain, samples=10).same
    result = compare(chain, heavier, samples=10)
    assert [(f.kind, f.where) for f in result.findings] == [("inertia", "body 'fore'")], str(result)
    assert "mass 0.9 vs 0.945 kg" in result.findings[0].what and result.findings[0].share["M"] > 0.999
