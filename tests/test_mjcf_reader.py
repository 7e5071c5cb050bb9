"""MJCF in: dynval's Model read through MuJoCo's compiler (dynval.formats.mjcf_mujoco), Pinocchio's MJCF parser
beside it, and the frames row that sees a dropped base orientation M and g cannot see.

The MJCF files are written here, each holding the features named in its test. The reader is held to MuJoCo's
own dynamics of the same compiled model (mj_fullM, qfrc_bias): the Lagrangian engine on the reader's Model must
give MuJoCo's M and h, which tests the mapping of bodies, joints, anchors and inertias, not MuJoCo's compiler.
"""


import subprocess
import sys

import numpy as np
import pytest

import dynval
from dynval.app.cli import main
from dynval.errors import UnsupportedModelError, URDFError
from dynval.formats.mjcf_mujoco import read_mjcf

mujoco = pytest.importorskip("mujoco", reason="MuJoCo reads MJCF (a dependency of dynval; missing here)")

ARM = """<mujoco model="arm">
  <compiler angle="radian"/>
  <default>
    <joint damping="0.5" armature="0.1"/>
    <default class="wrist"><joint damping="0.2" armature="0.03"/></default>
  </default>
  <worldbody>
    <body name="base" quat="1 0 0 1" pos="0.1 0.2 0.3">
      <inertial pos="0 0 0.05" mass="4" diaginertia="0.01 0.01 0.01"/>
      <body name="l1" pos="0 0 0.1" quat="0.9 0.1 0.2 0.3">
        <joint name="j1" axis="0 0 1" range="-3 3" pos="0.01 0.02 0"/>
        <inertial pos="0.1 0 0" quat="0.8 0.2 0.1 0.3" mass="2" diaginertia="0.02 0.03 0.04"/>
        <body name="l2" pos="0.3 0 0">
          <joint name="j2" axis="0 1 0"/>
          <joint name="j3" axis="1 0 0" pos="0.05 0 0" class="wrist"/>
          <geom type="box" size="0.1 0.05 0.02" mass="1.5"/>
          <body name="l3" pos="0.2 0 0">
            <joint name="s1" type="slide" axis="1 0 0" range="-0.1 0.1" class="wrist"/>
            <inertial pos="0.02 0.01 0" mass="0.5" fullinertia="0.003 0.0025 0.002 0.0001 0.0002 0.0003"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
"""

FLOATER = """<mujoco model="floater">
  <option gravity="0 0 -9.81"/>
  <worldbody>
    <body name="trunk" pos="0 0 0.5">
      <freejoint name="root"/>
      <inertial pos="0.01 0.02 0.03" quat="0.9 0.1 0.2 0.3" mass="5" diaginertia="0.1 0.2 0.25"/>
      <body name="leg" pos="0.2 0 0">
        <joint name="hip" axis="0 1 0" range="-1 1" stiffness="3"/>
        <inertial pos="0 0 -0.1" mass="1" diaginertia="0.01 0.01 0.002"/>
        <body name="finger_a" pos="0 0.05 -0.2">
          <joint name="fa" type="slide" axis="0 1 0" range="0 0.04"/>
          <inertial pos="0 0 0" mass="0.1" diaginertia="1e-4 1e-4 1e-4"/>
        </body>
        <body name="finger_b" pos="0 -0.05 -0.2">
          <joint name="fb" type="slide" axis="0 -1 0" range="0 0.04"/>
          <inertial pos="0 0 0" mass="0.1" diaginertia="1e-4 1e-4 1e-4"/>
        </body>
      </body>
    </body>
  </worldbody>
  <equality><joint joint1="fb" joint2="fa" polycoef="0 1 0 0 0"/></equality>
  <tendon><fixed name="spread"><joint joint="fa" coef="1"/><joint joint="fb" coef="1"/></fixed></tendon>
  <actuator><motor joint="hip"/></actuator>
</mujoco>
"""


def write(tmp_path, text, name="robot.xml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def mujoco_terms(path, q, qd):
    """MuJoCo's M and bias force (C qd + g) at one state of its own coordinates."""
    m = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(m)
    d.qpos[:], d.qvel[:] = q, qd
    mujoco.mj_forward(m, d)
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    return M, d.qfrc_bias.copy()


def test_the_lagrangian_engine_on_the_reading_gives_mujocos_dynamics(tmp_path):
    """A rotated, offset base welded to the world, an anchor off the body origin, two hinges in one body, a
    slide joint, default classes, armature, inertia from a box geom: M and h of the Lagrangian engine on the
    reader's Model are MuJoCo's, at seeded states."""
    path = write(tmp_path, ARM)
    robot = dynval.load(path)
    assert robot.format == "mjcf" and robot.joint_names == ("j1", "j2", "j3", "s1")
    assert robot.model.armature.tolist() == [0.1, 0.1, 0.03, 0.03]
    assert robot.model.damping.tolist() == [0.5, 0.5, 0.2, 0.2]
    rng = np.random.default_rng(7)
    for _ in range(5):
        q, qd = rng.uniform(-1, 1, 4) * [3, 3, 3, 0.1], rng.uniform(-2, 2, 4)
        M, bias = mujoco_terms(path, q, qd)
        np.testing.assert_allclose(robot.lagrangian.mass_matrix(q), M, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(robot.lagrangian.nonlinear_effects(q, qd), bias, rtol=1e-12, atol=1e-13)


def test_a_free_joint_is_the_floating_base_and_a_joint_equality_a_mimic_joint(tmp_path):
    """The free joint gives Pinocchio's free-flyer coordinates; fb = fa (polycoef) leaves fa the coordinate; gravity and
    the spring come from the file; the tendon and the actuator are named as not checked. M and g against MuJoCo's,
    reduced by x = G q (MuJoCo keeps fb a coordinate and the equality a constraint), with MuJoCo's free-joint
    velocity (linear part in world axes) from the body twist: nu_mj = diag(R, 1) nu, so M = T^T M_mj T, g = T^T g_mj."""
    path = write(tmp_path, FLOATER)
    robot = dynval.load(path)
    assert robot.floating_base and robot.joint_names[6:] == ("hip", "fa")
    assert robot.mimic_joints == {"fb": "1 x fa + 0"}
    assert robot.gravity.tolist() == [0.0, 0.0, -9.81] and robot.springs == {"hip": 3.0}
    notes = " ".join(robot.notes)
    assert "1 tendon(s) (spread)" in notes and "1 actuator(s)" in notes
    rng = np.random.default_rng(3)
    for _ in range(3):
        quat = rng.normal(size=4)
        quat /= np.linalg.norm(quat)  # x, y, z, w
        q = np.concatenate([rng.uniform(-1, 1, 3), quat, [0.4], rng.uniform(0, 0.04, 1)])
        w, x, y, z = quat[3], *quat[:3]
        R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                      [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                      [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
        TG = np.zeros((9, 8))
        TG[:3, :3], TG[3:8, 3:8], TG[8, 7] = R, np.eye(5), 1.0  # and fb = fa
        q_mj = np.concatenate([q[:3], [w, x, y, z], q[7:], q[8:]])
        M, g_mj = mujoco_terms(path, q_mj, np.zeros(9))
        np.testing.assert_allclose(robot.lagrangian.mass_matrix(q), TG.T @ M @ TG, rtol=1e-12, atol=1e-13)
        np.testing.assert_allclose(robot.lagrangian.gravity(q), TG.T @ g_mj, rtol=1e-12, atol=1e-12)


def test_a_check_of_an_mjcf_file_compares_pinocchios_reading_with_mujocos(tmp_path):
    """Pinocchio reads the file with its MJCF parser (no welded base rotated, no joint equality: it passes on every
    row), with its own armature, damping and gravity; the coupled fingers are reduced on both sides."""
    report = dynval.validate(write(tmp_path, FLOATER), samples=50)
    assert report.passed, str(report)
    assert report.check("frames").note.startswith("world poses of 4 bodies")  # trunk, leg and the fingers
    assert "not checked: 1 tendon(s) (spread)" in " ".join(report.notes)


def test_gravity_is_each_readers_own(tmp_path):
    """<option gravity="0 0 -9.7">: MuJoCo's compiler reads it into the Lagrangian side; Pinocchio's MJCF parser
    keeps its own reading (pin 4.1 keeps 9.81: the g row then fails by 1.1 %), and the report says what it read."""
    import pinocchio as pin

    path = write(tmp_path, FLOATER.replace('gravity="0 0 -9.81"', 'gravity="0 0 -9.7"'))
    pin_gravity = pin.buildModelFromMJCF(str(path)).gravity.linear
    report = dynval.validate(path, samples=20)
    assert dynval.load(path).gravity.tolist() == [0.0, 0.0, -9.7]
    assert report.check("g").passed == bool(np.allclose(pin_gravity, [0.0, 0.0, -9.7], rtol=0, atol=1e-12))
    assert report.check("M").passed and report.check("frames").passed
    assert f"Pinocchio's MJCF parser read gravity {tuple(float(x) for x in pin_gravity)}" in " ".join(report.notes)


def _pinocchio_drops_the_base_rotation(path) -> bool:
    """Whether the installed Pinocchio's MJCF parser loses a welded top-level body's orientation (Pinocchio issue
    #2782, fixed by pull request #2934): its BODY frame of "base" at q = 0 against MuJoCo's xquat."""
    import pinocchio as pin

    model = pin.buildModelFromMJCF(str(path))
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    m = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    R_mj = d.xmat[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "base")].reshape(3, 3)
    return not np.allclose(data.oMf[model.getFrameId("base")].rotation, R_mj, atol=1e-12)


def test_the_frames_row_sees_a_dropped_base_orientation_that_M_and_g_cannot(tmp_path):
    """A base welded to the world turned 90 degrees about the vertical (quat="1 0 0 1"), a UR5e-like arm on it: a
    parser that drops the turn moves every body (frames fails) and changes neither M nor g (a turn about gravity's
    axis). The row follows the installed Pinocchio: it fails where its parser drops the turn, and passes where not."""
    arm = ARM.replace('quat="1 0 0 1" pos="0.1 0.2 0.3"', 'quat="1 0 0 1"').replace(
        '<joint name="j3" axis="1 0 0" pos="0.05 0 0" class="wrist"/>', "")
    path = write(tmp_path, arm)
    dropped = _pinocchio_drops_the_base_rotation(path)
    report = dynval.validate(path, samples=30)
    for quantity in ("M", "g", "tau", "qdd", "V"):
        assert report.check(quantity).passed, quantity
    frames = report.check("frames")
    assert frames.passed == (not dropped)
    if dropped:
        assert frames.max_abs > 0.1  # the far end of the arm, metres off


def test_every_catalogue_urdf_has_a_passing_frames_row():
    """The frames row on URDF: every link of every catalogue robot where Pinocchio's URDF parser puts it."""
    for name in dynval.model.catalogue.definitions():
        row = dynval.validate(name, samples=20).check("frames")
        assert row.passed and not row.skipped and row.max_abs < 1e-12, (name, row)


@pytest.mark.parametrize("case, text, message", [
    ("spring on a ball joint", '<mujoco><worldbody><body name="b"><joint name="k" type="ball" stiffness="3"/>'
     '<inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/></body></worldbody></mujoco>',
     "ball joint 'k': a spring (stiffness 3) on a ball joint is not supported"),
    ("free joint deep in the tree", '<mujoco><worldbody><body name="a"><joint name="h"/>'
     '<inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/><body name="b"><freejoint name="f"/>'
     '<inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/></body></body></worldbody></mujoco>',
     "MuJoCo cannot compile it: Error: free joint can only be used on top level"),
    ("include outside the folder", '<mujoco><include file="../other.xml"/></mujoco>',
     "outside the file's folder, refused"),
    ("entity declaration", '<?xml version="1.0"?><!DOCTYPE m [<!ENTITY a "aaaa">]><mujoco>&a;</mujoco>',
     "XML entity declarations are refused"),
    ("missing mesh", '<mujoco><asset><mesh name="m" file="nowhere.stl"/></asset><worldbody><body name="b">'
     '<joint name="h"/><geom type="mesh" mesh="m"/></body></worldbody></mujoco>', "MuJoCo cannot compile it"),
    ("no inertia anywhere", '<mujoco><worldbody><body name="b"><joint name="h"/></body></worldbody></mujoco>',
     "MuJoCo cannot compile it"),
    ("joint reference off zero", '<mujoco><compiler angle="radian"/><worldbody><body name="b">'
     '<joint name="h" ref="0.2"/><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/></body></worldbody></mujoco>',
     "joint 'h': reference position (ref) 0.2"),
    ("spring rest off zero", '<mujoco><compiler angle="radian"/><worldbody><body name="b">'
     '<joint name="h" stiffness="2" springref="0.3"/>'
     '<inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/></body></worldbody></mujoco>',
     "spring rest position 0.3 rad"),
])
def test_an_mjcf_file_dynval_cannot_check_is_refused_in_one_line(tmp_path, case, text, message, capfd):
    (tmp_path / "other.xml").write_text("<mujoco/>")  # a real file, outside the robot's folder
    (tmp_path / "robots").mkdir()
    path = write(tmp_path / "robots", text)
    with pytest.raises((URDFError, UnsupportedModelError)) as e:
        read_mjcf(path)
    assert message in str(e.value) and "\n" not in str(e.value), (case, str(e.value))
    assert main(["check", str(path), "-q"]) == 2, case  # the command line's exit code and its one line
    err = capfd.readouterr().err  # file descriptor 2: MuJoCo's compiler's own output too
    assert message in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err, (case, err)


def test_a_refused_mjcf_file_exits_2_from_a_real_process(tmp_path):
    """One case above through ``python -m dynval`` (its exit status, everything on its stderr)."""
    path = write(tmp_path, '<mujoco><worldbody><body name="b"><joint name="h"/></body></worldbody></mujoco>')
    done = subprocess.run([sys.executable, "-m", "dynval", "check", str(path), "-q"], capture_output=True, text=True)
    assert done.returncode == 2 and "MuJoCo cannot compile it" in done.stderr, done.stderr
    assert len(done.stderr.strip().splitlines()) == 1 and "Traceback" not in done.stderr


def test_a_body_with_two_joints_is_pinocchios_composite_joint_and_its_C_follows_the_installed_version(tmp_path):
    """j2 and j3 in one MJCF body: Pinocchio's MJCF parser makes them one composite joint, which the adapter maps
    back to dynval's two coordinates (M, g, h, tau pass). Pinocchio 4.1's computeCoriolisMatrix disagrees with its
    own nonLinearEffects on a composite joint (C v + g != nle): its "h = C qd + g" property fails where the
    installed Pinocchio has that gap, and passes where not; the Lagrangian engine's and MuJoCo's h agree."""
    import pinocchio as pin

    path = write(tmp_path, ARM.replace('quat="1 0 0 1" pos="0.1 0.2 0.3"', ""))
    model = pin.buildModelFromMJCF(str(path))
    data = model.createData()
    rng = np.random.default_rng(0)
    gap = 0.0
    for _ in range(5):
        q, v = rng.uniform(-1, 1, model.nq), rng.uniform(-1, 1, model.nv)
        C = pin.computeCoriolisMatrix(model, data, q, v)
        gap = max(gap, float(np.abs(C @ v + pin.computeGeneralizedGravity(model, data, q)
                                    - pin.nonLinearEffects(model, data, q, v)).max()))
    assert "JointModelComposite" in {j.shortname() for j in model.joints}
    report = dynval.validate(path, samples=30)
    for quantity in ("M", "g", "h", "tau", "qdd", "frames"):
        assert report.check(quantity).passed and report.check(quantity, "mujoco vs lagrangian").passed, quantity
    assert report.check("h = C qd + g", "pinocchio").passed == (gap < 1e-9)
    assert report.check("h = C qd + g", "lagrangian").passed
