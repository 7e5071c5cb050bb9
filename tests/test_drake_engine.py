"""Drake as an engine (dynval.engines.drake) and SDF in (dynval.formats.sdf_drake): Drake against Pinocchio on the
same URDF, the free body's change of coordinates against closed forms, SDF files the tests write read by Drake's
parser and checked Drake against the Lagrangian engine on that Model, and the files Drake cannot parse."""

import sys
from dataclasses import replace

import numpy as np
import pytest

pytest.importorskip("pydrake", reason="Drake is an optional extra (pip install dynval[drake])")

from scipy.spatial.transform import Rotation  # noqa: E402  (after the skip: these tests need Drake)

import dynval  # noqa: E402
from dynval import tolerances as tol  # noqa: E402
from dynval.checks.frames import frames_row  # noqa: E402
from dynval.checks.validate import comparisons, sample_states, scales_of  # noqa: E402
from dynval.constants import STANDARD_GRAVITY  # noqa: E402
from dynval.engines.drake import DrakeDynamics  # noqa: E402
from dynval.engines.interface import QUANTITIES, Dynamics, provided  # noqa: E402
from dynval.errors import DynvalError, UnsupportedModelError, URDFError  # noqa: E402
from dynval.formats.sdf_drake import SHARED_PARSE, read_sdf  # noqa: E402
from dynval.model.catalogue import definitions  # noqa: E402
from dynval.robot import Robot  # noqa: E402

#: the catalogue robots Drake reads as Pinocchio does: puma560's link1 has an inertia without mass and link3
#: moments against the triangle inequality, which Drake replaces (test_drake_replaces_what_it_refuses)
CATALOGUE = [name for name in definitions() if name != "puma560"]
#: zoo robots: two arms, one with a mimic finger (panda); floating bases (solo12; talos_full with mimic joints)
ZOO = ["ur5", "panda", "solo12", "talos_full"]
#: the rows a check of Drake against Pinocchio compares (C and Mdot absent from Drake: skipped rows)
COMPARED = {"M", "C qd", "g", "h", "tau", "qdd", "T", "V", "B qd + K q", "frames"}


def drake_rows(robot, samples=6):
    """dynval.validate's rows of Pinocchio against Drake, {quantity: row} of the pair's comparisons."""
    report = dynval.validate(robot, samples=samples, seed=2, engines=(robot.pinocchio, DrakeDynamics(robot)))
    return report, {c.quantity: c for c in report.checks if c.engine == "both"}


@pytest.mark.parametrize("name", CATALOGUE + ZOO)
def test_drake_agrees_with_pinocchio(name):
    report, rows = drake_rows(dynval.load(name))
    compared = {q for q, c in rows.items() if not c.skipped}
    assert compared == COMPARED
    assert {q for q, c in rows.items() if c.skipped} == {"C", "Mdot"}
    assert "drake engine has no route" in rows["C"].skipped
    bad = [f"{c.quantity} ({c.engine}): {c.max_abs:.3g}" for c in report.checks if not c.passed and not c.skipped]
    assert not bad, bad
    assert rows["frames"].max_abs < 1e-12  # every body's world pose, by name


@pytest.mark.parametrize("name, floating", [("ur5", True), ("solo12", False)], ids=["ur5-floated", "solo12-welded"])
def test_a_base_floated_or_welded_on_request(name, floating):
    """ur5 floated (its root link is named world, which Drake welds: read under another name) and solo12 welded
    (Drake's free root welded to the world): Drake against Pinocchio's free-flyer or fixed root."""
    robot = dynval.load(name, floating_base=floating)
    report, rows = drake_rows(robot, samples=4)
    assert robot.floating_base is floating and {q for q, c in rows.items() if not c.skipped} == COMPARED
    assert report.passed, [(c.quantity, c.engine, c.max_abs) for c in report.checks if not c.passed]


def test_drake_replaces_what_it_refuses():
    """puma560: Drake's parser cannot hold link1's inertia (mass 0, moments 0.175 0.35 0.175) nor link3's (0.066
    0.086 0.0125 break the triangle inequality); it says so and goes on with substitutes (measured: link1 a 1 kg
    body at its origin with 0.0015 kg m^2 moments, link3 its mass and CoM with other moments), and the check sees
    M fail on the first three joints (about link1's 0.35 kg m^2 lost about the vertical first axis), while the
    wrist's rows, g, V and the frames agree (link1's substitute mass sits on the first axis)."""
    robot = dynval.load("puma560")
    drake = DrakeDynamics(robot)
    said = " ".join(drake.notes)
    assert "mass > 0" in said and "triangle" in said and "mechanicalReduction" in said
    assert any(n.startswith("Drake's parser said (line 7)") and "mass > 0" in n for n in drake.notes)  # link1
    report, rows = drake_rows(robot)
    assert not rows["M"].passed and rows["g"].passed and rows["frames"].passed and rows["V"].passed
    q = sample_states(robot, 4, seed=1).q
    lost = robot.pinocchio.mass_matrix(q) - drake.mass_matrix(q)
    assert np.all(lost[:, 0, 0] > 0.3)
    np.testing.assert_allclose(lost[:, 3:], 0.0, rtol=0.0, atol=1e-12)


def test_drake_reads_rotor_inertia_and_damping(tmp_path):
    """A pendulum whose transmission carries drake:rotor_inertia 0.001 and drake:gear_ratio 10: Drake's M is
    m l^2 + I_yy + 0.001 * 10^2 (its reflected inertia), in its kinetic energy and inverse dynamics too
    (tau = M qdd + m g l sin q + B qd), its damping the URDF's <dynamics damping>."""
    path = tmp_path / "geared.urdf"
    path.write_text(
        '<robot name="geared" xmlns:drake="http://drake.mit.edu"><link name="base"/><link name="arm"><inertial>'
        '<origin xyz="0 0 -0.5"/><mass value="2"/><inertia ixx="0.01" iyy="0.02" izz="0.03" ixy="0" ixz="0" iyz="0"/>'
        '</inertial></link><joint name="j" type="revolute"><parent link="base"/><child link="arm"/>'
        '<axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="10" velocity="5"/><dynamics damping="0.4"/></joint>'
        '<transmission name="t"><type>transmission_interface/SimpleTransmission</type><joint name="j"/>'
        '<actuator name="m"><drake:rotor_inertia value="0.001"/><drake:gear_ratio value="10"/></actuator>'
        '</transmission></robot>')
    robot = dynval.load(path)
    drake = DrakeDynamics(robot)
    M = float(drake.mass_matrix(np.array([0.7]))[0, 0])
    assert M == pytest.approx(2 * 0.25 + 0.02 + 0.1, rel=1e-12)
    q, qd = np.array([0.7]), np.array([2.0])
    assert float(drake.kinetic_energy(q, qd)) == pytest.approx(0.5 * M * 4.0, rel=1e-12)
    tau = 0.62 * 1.0 + 2 * STANDARD_GRAVITY * 0.5 * np.sin(0.7) + 0.4 * 2.0
    assert float(drake.inverse_dynamics(q, qd, np.array([1.0]))[0]) == pytest.approx(tau, rel=1e-12)
    assert drake.damping.tolist() == [0.4]
    assert drake.passive_forces(np.array([0.5]), np.array([2.0])).tolist() == pytest.approx([0.8], rel=1e-12)


def test_drake_reduces_the_mimic_finger():
    """panda: Drake's plant has both fingers (9 velocities); the adapter one coordinate for both, their damping
    summed (0.3 + 1^2 0.3), as Pinocchio's."""
    robot = dynval.load("panda")
    drake = DrakeDynamics(robot)
    assert drake.nv == 8 and drake.plant.num_velocities() == 9
    np.testing.assert_allclose(drake.damping, [0.003] * 7 + [0.6], rtol=tol.RTOL, atol=0.0)


def free_box(tmp_path, m, inertia, com=(0.0, 0.0, 0.0)):
    """A single link with a floating base (Drake's free body), CoM ``com`` in the link frame."""
    path = tmp_path / "box.urdf"
    ixx, iyy, izz = inertia
    path.write_text(f'<robot name="box"><link name="box"><inertial><origin xyz="{" ".join(map(str, com))}"/>'
                    f'<mass value="{m}"/><inertia ixx="{ixx}" iyy="{iyy}" izz="{izz}" ixy="0" ixz="0" iyz="0"/>'
                    '</inertial></link></robot>')
    return DrakeDynamics(dynval.load(path, floating_base=True))


def box_state(rng):
    """A random configuration (position, unit quaternion x y z w), its rotation matrix (scipy), a body twist."""
    quat = rng.normal(size=4)
    quat /= np.linalg.norm(quat)
    q = np.concatenate([rng.normal(size=3), quat])
    return q, Rotation.from_quat(quat).as_matrix(), rng.normal(size=3), rng.normal(size=3)


def test_free_body_conversion_on_a_centred_box(tmp_path):
    """A free box, CoM at its origin, in Pinocchio's coordinates (q = position, quaternion x y z w; qd = the body
    twist (v, w)), where Drake's free body has (w, p) and (angular, linear) velocity in world axes: M = diag(m, m,
    m, I), g = (-m R^T g0, 0), h - g = (m w x v, w x I w) (Newton-Euler in body axes), tau = M qdd + h,
    qdd = M^-1 (tau - h), T = 1/2 qd^T M qd, V = m g z."""
    m, I = 2.0, np.diag([0.1, 0.2, 0.3])
    drake = free_box(tmp_path, m, np.diag(I))
    q, R, v, w = box_state(np.random.default_rng(7))
    qd, tau = np.concatenate([v, w]), np.random.default_rng(8).normal(size=6)
    g0 = np.array([0.0, 0.0, -STANDARD_GRAVITY])
    M = np.diag([m, m, m, *np.diag(I)])
    g = np.concatenate([-m * R.T @ g0, np.zeros(3)])
    h = g + np.concatenate([m * np.cross(w, v), np.cross(w, I @ w)])
    qdd = np.linalg.solve(M, tau - h)
    kw = dict(rtol=tol.RTOL, atol=tol.ATOL_FACTOR * 10.0)
    np.testing.assert_allclose(drake.mass_matrix(q), M, **kw)
    np.testing.assert_allclose(drake.gravity(q), g, **kw)
    np.testing.assert_allclose(drake.nonlinear_effects(q, qd), h, **kw)
    np.testing.assert_allclose(drake.forward_dynamics(q, qd, tau), qdd, **kw)
    np.testing.assert_allclose(drake.inverse_dynamics(q, qd, qdd), tau, **kw)
    np.testing.assert_allclose(drake.kinetic_energy(q, qd), 0.5 * qd @ M @ qd, **kw)
    np.testing.assert_allclose(drake.potential_energy(q), m * STANDARD_GRAVITY * q[2], **kw)
    pose = drake.link_poses(q)[list(drake.link_names).index("box")]
    np.testing.assert_allclose(pose[:3, :3], R, rtol=0.0, atol=1e-15)
    np.testing.assert_allclose(pose[:3, 3], q[:3], rtol=0.0, atol=1e-15)


def test_free_body_conversion_off_the_centre_of_mass(tmp_path):
    """The same box with its CoM at c = (0.1, -0.2, 0.3) in the link frame: the body twist's M couples linear and
    angular, [[m 1, -m [c]x], [m [c]x, I_c - m [c]x^2]], and gravity turns it: g = (-m R^T g0, m (R^T g0) x c)."""
    m, I, c = 1.5, np.diag([0.1, 0.2, 0.3]), np.array([0.1, -0.2, 0.3])
    drake = free_box(tmp_path, m, np.diag(I), c)
    q, R, v, w = box_state(np.random.default_rng(11))
    cx = np.array([[0.0, -c[2], c[1]], [c[2], 0.0, -c[0]], [-c[1], c[0], 0.0]])
    M = np.block([[m * np.eye(3), -m * cx], [m * cx, I - m * cx @ cx]])
    gb = R.T @ np.array([0.0, 0.0, -STANDARD_GRAVITY])
    kw = dict(rtol=tol.RTOL, atol=tol.ATOL_FACTOR * 10.0)
    np.testing.assert_allclose(drake.mass_matrix(q), M, **kw)
    np.testing.assert_allclose(drake.gravity(q), np.concatenate([-m * gb, m * np.cross(gb, c)]), **kw)
    qd = np.concatenate([v, w])
    np.testing.assert_allclose(drake.kinetic_energy(q, qd), 0.5 * qd @ M @ qd, **kw)


def test_a_urdf_floating_joint_with_a_rotated_origin(tmp_path):
    """A URDF's own floating joint (odom -> box, origin xyz 0.2 -0.1 0.5, rpy 0.3 -0.2 0.5): Drake leaves the box
    free and odom a second root; the adapter welds odom and maps the base pose through the joint's origin, as
    Pinocchio's free-flyer is placed: every row and every body's world pose agree."""
    path = tmp_path / "odom.urdf"
    inertia = '<inertia ixx="0.1" iyy="0.2" izz="0.25" ixy="0.01" ixz="0" iyz="0"/>'
    path.write_text(
        f'<robot name="odom"><link name="odom"/><link name="box"><inertial><origin xyz="0.1 0 0"/><mass value="2"/>'
        f'{inertia}</inertial></link><joint name="free" type="floating"><parent link="odom"/><child link="box"/>'
        '<origin xyz="0.2 -0.1 0.5" rpy="0.3 -0.2 0.5"/></joint><link name="arm"><inertial><origin xyz="0 0.1 0"/>'
        f'<mass value="1"/>{inertia}</inertial></link><joint name="j" type="revolute"><parent link="box"/>'
        '<child link="arm"/><origin xyz="0 0 0.3"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" '
        'velocity="1"/></joint></robot>')
    robot = dynval.load(path)
    assert robot.floating_base and robot.model.floating_joint == "free"
    report, rows = drake_rows(robot)
    assert {q for q, c in rows.items() if not c.skipped} == COMPARED
    assert report.passed, [(c.quantity, c.engine, c.max_abs) for c in report.checks if not c.passed]


def test_integrate_is_pinocchios(tmp_path):
    """solo12: q (+) v (the base pose times exp(v), the joints q + v) as Pinocchio's pin.integrate."""
    robot = dynval.load("solo12")
    s = sample_states(robot, 5, seed=4)
    np.testing.assert_allclose(DrakeDynamics(robot).integrate(s.q, s.qd), robot.pinocchio.integrate(s.q, s.qd),
                               rtol=0.0, atol=1e-13)


def test_quantities_absent_from_drake_are_named():
    drake = DrakeDynamics(dynval.load("pelican"))
    assert isinstance(drake, Dynamics)
    assert set(QUANTITIES) - set(provided(drake)) == {"C", "Mdot"}
    with pytest.raises(UnsupportedModelError, match="Drake has no route for C"):
        drake.terms(np.zeros((1, 2)), np.zeros((1, 2)), np.zeros((1, 2)), np.zeros((1, 2)), ("M", "C"))
    with pytest.raises(UnsupportedModelError, match="Mdot"):
        drake.mass_matrix_derivative(np.zeros(2), np.zeros(2))
    with pytest.raises(DynvalError, match="norm"):
        DrakeDynamics(dynval.load("solo12")).mass_matrix(np.r_[np.zeros(3), 0.0, 0.0, 0.0, 2.0, np.zeros(12)])


# ------------------------------------------------------------------------------------------------ SDF in
INERTIA = "<inertia><ixx>{0}</ixx><iyy>{1}</iyy><izz>{2}</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia>"


def sdf_arm(tmp_path, weld=True):
    """A 2-link arm in SDF: a revolute joint whose frame is rotated (rpy 0.3 0 0.2) and offset from the child's
    origin, a prismatic joint on a slanted axis, damping on both, an inertial frame offset and rotated."""
    world = '<joint name="fix" type="fixed"><parent>world</parent><child>base</child></joint>' if weld else ""
    path = tmp_path / "arm.sdf"
    path.write_text(f"""<?xml version="1.0"?>
<sdf version="1.7"><model name="arm">{world}
 <link name="base"><inertial><mass>1</mass>{INERTIA.format(0.01, 0.01, 0.01)}</inertial></link>
 <link name="upper"><pose>0 0.1 0.5 0.3 0 0.2</pose>
  <inertial><pose>0.1 0 -0.05 0 0.4 0</pose><mass>2</mass>{INERTIA.format(0.02, 0.03, 0.04)}</inertial></link>
 <joint name="shoulder" type="revolute"><pose>0 0 -0.1 0 0 0</pose><parent>base</parent><child>upper</child>
  <axis><xyz>0 1 0</xyz><limit><lower>-1.5</lower><upper>1.5</upper></limit><dynamics><damping>0.7</damping>
  </dynamics></axis></joint>
 <link name="slider"><pose>0 0 1.0 0 0 0</pose><inertial><mass>1.5</mass>{INERTIA.format(0.02, 0.03, 0.04)}
  </inertial></link>
 <joint name="slide" type="prismatic"><parent>upper</parent><child>slider</child>
  <axis><xyz>1 0 1</xyz><limit><lower>-0.3</lower><upper>0.3</upper></limit><dynamics><damping>0.2</damping>
  </dynamics></axis></joint>
</model></sdf>""")
    return path


def sdf_robot(path) -> Robot:
    """A Robot of an SDF file from :func:`read_sdf` (as dynval.load would build it)."""
    sdf = read_sdf(path)
    return Robot(path.stem, path, sdf.model, floating_base=sdf.floating_base, notes=list(sdf.notes), format="sdf")


def drake_against_lagrangian(robot, samples=8):
    """The rows of the Lagrangian engine (on read_sdf's Model) against Drake (on its own plant), and the frames."""
    s = sample_states(robot, samples, seed=5)
    drake, lagrangian = DrakeDynamics(robot), robot.lagrangian
    D = drake.terms(s.q, s.qd, s.qdd, s.tau)
    L = lagrangian.terms(s.q, s.qd, s.qdd, s.tau, tuple(D))
    rows = comparisons(L, D, robot.joint_names, scales_of(D, s), tol.RTOL, tol.ATOL_FACTOR)
    return rows + [frames_row(drake, lagrangian, s.q, tol.RTOL, tol.ATOL_FACTOR)[0]]


def test_read_sdf_holds_the_files_numbers(tmp_path):
    """read_sdf's Model: joints in order with their types, limits and damping; the upper link's inertial (pose
    0.1 0 -0.05, pitched 0.4 rad) as CoM and R diag(I) R^T about it, in the link frame; the slanted axis normalised;
    the joint frame 0.1 m below the child's origin (an intermediate link), the base welded to the world."""
    sdf = read_sdf(sdf_arm(tmp_path))
    model = sdf.model
    assert not sdf.floating_base and SHARED_PARSE in sdf.notes
    assert model.joint_names == ("shoulder", "slide") and model.root == "world"
    assert [j.type for j in model.joints] == ["revolute", "prismatic"]
    assert [(j.lower, j.upper, j.damping) for j in model.joints] == [(-1.5, 1.5, 0.7), (-0.3, 0.3, 0.2)]
    np.testing.assert_allclose(model.joints[1].axis, np.array([1.0, 0.0, 1.0]) / np.sqrt(2), rtol=0, atol=1e-15)
    upper = model.frames["upper"]
    body = model.bodies[upper[0]]
    Ry = Rotation.from_euler("y", 0.4).as_matrix()
    X = upper[1]  # the upper link's frame in its body's (the joint frame)
    np.testing.assert_allclose(X[:3, 3], [0.0, 0.0, 0.1], rtol=0, atol=1e-15)
    np.testing.assert_allclose(body.com, X[:3, 3] + [0.1, 0.0, -0.05], rtol=0, atol=1e-15)
    np.testing.assert_allclose(body.inertia, Ry @ np.diag([0.02, 0.03, 0.04]) @ Ry.T, rtol=0, atol=1e-15)
    assert body.mass == 2.0


@pytest.mark.parametrize("weld", [True, False], ids=["welded", "floating"])
def test_drake_agrees_with_the_lagrangian_engine_on_sdf(tmp_path, weld):
    robot = sdf_robot(sdf_arm(tmp_path, weld))
    assert robot.floating_base is not weld and robot.nv == (2 if weld else 8)
    rows = drake_against_lagrangian(robot)
    assert {r.quantity for r in rows} == {"M", "C qd", "g", "h", "tau", "qdd", "T", "V", "B qd + K q", "frames"}
    bad = [f"{r.quantity}: {r.max_abs:.3g}" for r in rows if not r.passed]
    assert not bad, bad
    assert rows[-1].note.startswith("world poses of 3 bodies")  # base, upper, slider, by name
    assert SHARED_PARSE in robot.notes and SHARED_PARSE not in DrakeDynamics(robot).notes  # said once


def test_the_check_sees_a_wrong_sdf_reading(tmp_path):
    """A rule that cannot fail would hold nothing: the Lagrangian engine on a Model whose shoulder damping was
    read as 0.6 (not 0.7) fails the passive row only."""
    robot = sdf_robot(sdf_arm(tmp_path))
    shoulder, slide = robot.model.joints
    robot.model = replace(robot.model, joints=(replace(shoulder, damping=0.6), slide))
    failed = {r.quantity for r in drake_against_lagrangian(robot) if not r.passed}
    assert failed == {"tau", "qdd", "B qd + K q"}


@pytest.mark.parametrize("text, said", [
    ("<sdf version='1.7'><model name='m'><link name='a'></model></sdf>", "malformed XML"),
    ('<?xml version="1.0"?><!DOCTYPE sdf [<!ENTITY a "aaaa"><!ENTITY b "&a;&a;&a;">]><sdf version="1.7">'
     "<model name='m'><link name='&b;'/></model></sdf>", "entity declarations are refused"),
    ("<sdf version='1.7'><model name='m'><link name='a'/><joint name='j' type='revolute'><parent>a</parent>"
     "<child>b</child></joint></model></sdf>", "Drake cannot parse {path}: error: Child frame with name[b]"),
], ids=["malformed", "entities", "missing-child"])
def test_an_sdf_that_cannot_be_read_is_one_line(tmp_path, text, said):
    """The hardened XML parse first (as for URDF and MJCF), then Drake's parser: one line naming the file."""
    path = tmp_path / "bad.sdf"
    path.write_text(text)
    with pytest.raises(URDFError) as e:
        read_sdf(path)
    message = str(e.value)
    assert "\n" not in message and str(path) in message and said.format(path=path) in message


def test_an_sdf_mimic_is_named_not_checked(tmp_path):
    """Drake 1.51's SDF parser keeps no coupling from an SDF 1.11 <mimic> and says nothing: read_sdf names it."""
    path = sdf_arm(tmp_path)
    path.write_text(path.read_text().replace('version="1.7"', 'version="1.11"').replace(
        "<damping>0.2</damping>\n  </dynamics>", '<damping>0.2</damping>\n  </dynamics><mimic joint="shoulder">'
        "<multiplier>0.5</multiplier><offset>0</offset><reference>0</reference></mimic>"))
    sdf = read_sdf(path)
    assert "not checked: <mimic> of joint(s) slide" in sdf.notes[0] and sdf.model.joint_names == ("shoulder", "slide")


def test_a_missing_sdf_file_is_one_line(tmp_path):
    with pytest.raises(URDFError, match="no such SDF file"):
        read_sdf(tmp_path / "absent.sdf")


def test_without_drake_an_sdf_file_is_one_line(tmp_path, monkeypatch):
    """Drake is an optional extra: without it, reading SDF is a one-line refusal that says how to install it."""
    path = sdf_arm(tmp_path)
    monkeypatch.setitem(sys.modules, "pydrake", None)  # `import pydrake` now raises ImportError
    with pytest.raises(UnsupportedModelError, match=r"Drake is not installed.*dynval\[drake\]"):
        read_sdf(path)
