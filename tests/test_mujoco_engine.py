"""MuJoCo as a third engine (dynval.engines.mujoco): its answers against Pinocchio's on the same file, the free
joint's change of coordinates on its own, closed forms on an MJCF file, and the files MuJoCo cannot compile."""

from types import SimpleNamespace

import numpy as np
import pytest

import dynval
from dynval import tolerances as tol
from dynval.checks.validate import comparisons, sample_states, scales_of, singular
from dynval.engines.interface import QUANTITIES, Dynamics, provided
from dynval.engines.mujoco import MujocoDynamics
from dynval.errors import DynvalError, UnsupportedModelError, URDFError
from dynval.model.catalogue import definitions

#: the catalogue robots MuJoCo compiles: puma560's link3 breaks the triangle inequality, which MuJoCo refuses
#: (test_a_file_mujoco_cannot_compile_is_one_line)
CATALOGUE = [name for name in definitions() if name != "puma560"]
#: zoo robots: two arms, one with a mimic finger (panda); floating bases (solo12; talos_full, whose mimic joints
#: pin 4.1 cannot build, so the Pinocchio adapter reduces them as the MuJoCo adapter does)
ZOO = ["ur5", "panda", "solo12", "talos_full"]


def against_pinocchio(robot, samples: int = 12, seed: int = 3) -> list:
    """The rows of MuJoCo's terms against Pinocchio's on seeded samples, as dynval.validate compares them
    (qdd only where Pinocchio's M is not singular, widened for cond(M))."""
    s = sample_states(robot, samples, seed=seed)
    mj, pin = MujocoDynamics(robot), robot.pinocchio
    static = [x for x in provided(mj) if x != "qdd"]
    P = pin.terms(s.q, s.qd, s.qdd, s.tau, static)
    L = mj.terms(s.q, s.qd, s.qdd, s.tau, static)
    ok = ~singular(P["M"])
    P["qdd"] = pin.forward_dynamics(s.q[ok], s.qd[ok], s.tau[ok]).reshape(-1, robot.nv)
    L["qdd"] = mj.forward_dynamics(s.q[ok], s.qd[ok], s.tau[ok]).reshape(-1, robot.nv)
    return comparisons(L, P, robot.joint_names, scales_of(P, s), tol.RTOL, tol.ATOL_FACTOR, solvable=ok)


@pytest.mark.parametrize("name", CATALOGUE + ZOO)
def test_mujoco_agrees_with_pinocchio(name):
    robot = dynval.load(name)
    rows = against_pinocchio(robot)
    assert {r.quantity for r in rows} == {"M", "C qd", "g", "h", "tau", "qdd", "T", "V", "B qd + K q"}
    bad = [f"{r.quantity}: {r.max_abs_err:.3g}" for r in rows if not r.passed]
    assert not bad, bad


def test_a_floating_base_added_to_a_fixed_arm():
    """ur5 with floating_base: MuJoCo's free joint added by the adapter (MjSpec) against Pinocchio's free-flyer."""
    robot = dynval.load("ur5", floating_base=True)
    assert robot.nq == 13
    rows = against_pinocchio(robot, samples=8)
    assert all(r.passed for r in rows), [(r.quantity, r.max_abs_err) for r in rows if not r.passed]


def test_mujoco_reads_damping_and_reduces_the_mimic_finger():
    """panda: MuJoCo's URDF importer reads <dynamics damping> and makes the finger's <mimic> a joint equality;
    the adapter has one coordinate for both fingers, their damping summed (0.3 + 1^2 0.3), as Pinocchio's."""
    robot = dynval.load("panda")
    mj = MujocoDynamics(robot)
    assert mj.nv == 8 and mj.model.nv == 9
    assert mj.damping.tolist() == pytest.approx([0.003] * 7 + [0.6], rel=1e-12)
    np.testing.assert_allclose(mj.damping, robot.pinocchio.damping, rtol=tol.RTOL, atol=0.0)


def free_box(tmp_path, m=2.0, inertia=(0.1, 0.2, 0.3)):
    path = tmp_path / "box.urdf"
    ixx, iyy, izz = inertia
    path.write_text(f'<robot name="box"><link name="box"><inertial><mass value="{m}"/><inertia ixx="{ixx}" '
                    f'iyy="{iyy}" izz="{izz}" ixy="0" ixz="0" iyz="0"/></inertial></link></robot>')
    return dynval.load(path, floating_base=True)


def test_free_joint_conversion_on_a_single_box(tmp_path):
    """A free box, centre of mass at its origin, in Pinocchio's coordinates (q = position, quaternion x y z w;
    qd = the body twist): M = diag(m, m, m, I) whatever the pose, g = -m R^T g0 (dV/dq of V = -m g0^T p along
    the body axes), h - g = (m w x v, w x I w) (Newton-Euler in body axes), qdd = M^-1 (tau - h), T = 1/2 qd^T M qd."""
    m, I = 2.0, np.diag([0.1, 0.2, 0.3])
    mj = MujocoDynamics(free_box(tmp_path, m, np.diag(I)))
    rng = np.random.default_rng(7)
    quat = rng.normal(size=4)
    q = np.concatenate([rng.normal(size=3), quat / np.linalg.norm(quat)])
    v, w = rng.normal(size=3), rng.normal(size=3)
    qd, tau = np.concatenate([v, w]), rng.normal(size=6)
    x, y, z, s = q[3:]
    R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - s * z), 2 * (x * z + s * y)],
                  [2 * (x * y + s * z), 1 - 2 * (x * x + z * z), 2 * (y * z - s * x)],
                  [2 * (x * z - s * y), 2 * (y * z + s * x), 1 - 2 * (x * x + y * y)]])
    M = np.diag([m, m, m, *np.diag(I)])
    g = np.concatenate([-m * R.T @ np.array([0.0, 0.0, -dynval.constants.STANDARD_GRAVITY]), np.zeros(3)])
    h = g + np.concatenate([m * np.cross(w, v), np.cross(w, I @ w)])
    kw = dict(rtol=tol.RTOL, atol=tol.ATOL_FACTOR * 10.0)
    np.testing.assert_allclose(mj.mass_matrix(q), M, **kw)
    np.testing.assert_allclose(mj.gravity(q), g, **kw)
    np.testing.assert_allclose(mj.nonlinear_effects(q, qd), h, **kw)
    np.testing.assert_allclose(mj.forward_dynamics(q, qd, tau), np.linalg.solve(M, tau - h), **kw)
    np.testing.assert_allclose(mj.inverse_dynamics(q, qd, np.linalg.solve(M, tau - h)), tau, **kw)
    np.testing.assert_allclose(mj.kinetic_energy(q, qd), 0.5 * qd @ M @ qd, **kw)
    np.testing.assert_allclose(mj.potential_energy(q), m * dynval.constants.STANDARD_GRAVITY * q[2], **kw)


def test_integrate_is_the_pose_exponential(tmp_path):
    """A free box: q (+) v is pose exp(v) (Pinocchio's pin.integrate), not MuJoCo's p + R v_lin: moving along x
    while turning half a turn about z ends 2/pi sideways (se3_exp's closed form), the quaternion a half turn."""
    mj = MujocoDynamics(free_box(tmp_path))
    q = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])
    out = mj.integrate(q, np.array([1.0, 0.0, 0.0, 0.0, 0.0, np.pi]))
    np.testing.assert_allclose(out, [0.0, 2 / np.pi, 0.0, 0.0, 0.0, 1.0, 0.0], rtol=0.0, atol=1e-12)


def test_quantities_absent_from_mujoco_are_named():
    robot = dynval.load("pelican")
    mj = MujocoDynamics(robot)
    assert isinstance(mj, Dynamics)
    assert set(QUANTITIES) - set(provided(mj)) == {"C", "Mdot"}
    assert provided(robot.pinocchio) == tuple(QUANTITIES)
    with pytest.raises(UnsupportedModelError, match="MuJoCo has no route for C"):
        mj.terms(np.zeros((1, 2)), np.zeros((1, 2)), np.zeros((1, 2)), np.zeros((1, 2)), ("M", "C"))
    with pytest.raises(UnsupportedModelError, match="Mdot"):
        mj.mass_matrix_derivative(np.zeros(2), np.zeros(2))


def test_a_point_mass_is_bounded_and_said():
    """The pendulum's bob is a point mass, which MuJoCo refuses on a moving body: compiled again with the
    bounds, M = m l^2 = 1 kg m^2 within MIN_INERTIA, and the engine's notes say so."""
    mj = MujocoDynamics(dynval.load("pendulum"))
    assert len(mj.notes) == 1 and "mjMINVAL" in mj.notes[0] and "'rod'" in mj.notes[0]
    assert abs(mj.mass_matrix([0.3])[0, 0] - 1.0) <= 10 * 1e-14


def stand_in(path, joints=("j",), floating=False):
    """What MujocoDynamics reads of a Robot: its file and format (by the suffix), joint names, gravity, springs,
    floating base."""
    return SimpleNamespace(name=path.stem, urdf_path=path, joint_names=tuple(joints), floating_base=floating,
                           gravity=np.array([0.0, 0.0, -9.81]), springs={},
                           format="mjcf" if path.suffix == ".xml" else "urdf")


def test_an_mjcf_pendulum_is_its_closed_form(tmp_path):
    """An MJCF file (MuJoCo's own format, read as written): a hinge about y with a body of mass m at l below it,
    inertia Iyy about its centre and armature a: M = Iyy + m l^2 + a, g = m g0 l sin q, V = -m g0 l cos q,
    damping as the file's."""
    path = tmp_path / "pendulum.xml"
    path.write_text('<mujoco><worldbody><body name="link"><joint name="j" type="hinge" axis="0 1 0" armature="0.05"'
                    ' damping="0.2"/><inertial pos="0 0 -0.7" mass="1.5" diaginertia="0.01 0.02 0.03"/></body>'
                    '</worldbody></mujoco>')
    mj = MujocoDynamics(stand_in(path))
    q = 0.4
    m, l, g0 = 1.5, 0.7, 9.81
    kw = dict(rtol=tol.RTOL, atol=1e-15)
    np.testing.assert_allclose(mj.mass_matrix([q]), [[0.02 + m * l * l + 0.05]], **kw)
    np.testing.assert_allclose(mj.gravity([q]), [m * g0 * l * np.sin(q)], **kw)
    np.testing.assert_allclose(mj.potential_energy([q]), -m * g0 * l * np.cos(q), **kw)
    assert mj.damping.tolist() == [0.2]
    np.testing.assert_allclose(mj.passive_forces([q], [2.0]), [0.4], **kw)
    M = 0.02 + m * l * l + 0.05
    np.testing.assert_allclose(mj.inverse_dynamics([q], [2.0], [-1.0]), [-M + m * g0 * l * np.sin(q) + 0.4], **kw)
    np.testing.assert_allclose(mj.forward_dynamics([q], [2.0], [0.4]), [-m * g0 * l * np.sin(q) / M], **kw)
    np.testing.assert_allclose(mj.kinetic_energy([q], [2.0]), 0.5 * M * 4.0, **kw)


def test_a_file_mujoco_cannot_compile_is_one_line(tmp_path):
    path = tmp_path / "bad.xml"
    path.write_text('<mujoco><worldbody><body name="b"><joint name="j"/><bogus/></body></worldbody></mujoco>')
    with pytest.raises(URDFError) as e:
        MujocoDynamics(stand_in(path))
    text = str(e.value)
    assert "\n" not in text and str(path) in text and "bogus" in text and isinstance(e.value, DynvalError)
    with pytest.raises(URDFError, match=r"MuJoCo cannot compile .*puma560.*A \+ B >= C.*'link3'") as e:
        MujocoDynamics(dynval.load("puma560"))
    assert "\n" not in str(e.value)


def coupled_sliders(tmp_path, polycoef="0.1 2 0 0 0"):
    """Two bodies on vertical slides, b coupled to a by a joint equality (MJCF's mimic joint)."""
    path = tmp_path / "sliders.xml"
    path.write_text(
        '<mujoco><option density="1.2"/><worldbody>'
        '<body name="A"><joint name="a" type="slide" axis="0 0 1" damping="0.3" armature="0.01"/>'
        '<inertial pos="0 0 0" mass="1.5" diaginertia="1 1 1"/></body>'
        '<body name="B" pos="0 0 1" gravcomp="0.5"><joint name="b" type="slide" axis="0 0 1" damping="0.2"/>'
        '<inertial pos="0 0 0" mass="0.5" diaginertia="1 1 1"/></body></worldbody>'
        f'<equality><joint joint1="b" joint2="a" polycoef="{polycoef}"/></equality></mujoco>')
    return stand_in(path, joints=("a",))


def test_an_mjcf_joint_equality_is_a_mimic_joint(tmp_path):
    """b = 0.1 + 2 a (MJCF's joint equality) reduces to one coordinate: M = m_a + 4 m_b + armature, g = (m_a +
    2 m_b) g0, V = g0 (m_a a + m_b (1 + 0.1 + 2 a)), damping 0.3 + 4 * 0.2; gravcomp and the medium are named."""
    mj = MujocoDynamics(coupled_sliders(tmp_path))
    ma, mb, g0, a = 1.5, 0.5, 9.81, 0.25
    kw = dict(rtol=tol.RTOL, atol=1e-15)
    assert (mj.nv, mj.model.nv) == (1, 2)
    np.testing.assert_allclose(mj.mass_matrix([a]), [[ma + 4 * mb + 0.01]], **kw)
    np.testing.assert_allclose(mj.gravity([a]), [(ma + 2 * mb) * g0], **kw)
    np.testing.assert_allclose(mj.potential_energy([a]), g0 * (ma * a + mb * (1.1 + 2 * a)), **kw)
    np.testing.assert_allclose(mj.forward_dynamics([a], [0.0], [0.0]), [-(ma + 2 * mb) * g0 / (ma + 4 * mb + 0.01)],
                               **kw)
    np.testing.assert_allclose(mj.damping, [0.3 + 4 * 0.2], **kw)
    assert any("gravcomp" in n and "B" in n for n in mj.notes) and any("viscosity" in n for n in mj.notes)


def test_what_mujoco_does_not_check_is_named(tmp_path):
    """A closed loop (a connect equality), a tendon, an actuator and a geom: off in the rigid dynamics, in the notes."""
    path = tmp_path / "loop.xml"
    path.write_text(
        '<mujoco><worldbody><body name="A"><joint name="a" axis="0 1 0"/><geom size="0.1" mass="1"/>'
        '<site name="s"/></body></worldbody><equality><connect body1="A" anchor="0 0 1"/></equality>'
        '<tendon><fixed name="t"><joint joint="a" coef="1"/></fixed></tendon>'
        '<actuator><motor joint="a"/></actuator></mujoco>')
    mj = MujocoDynamics(stand_in(path, joints=("a",)))
    assert mj.notes[-1] == ("not checked (outside rigid-body dynamics, off in MuJoCo's engine): 1 equality "
                            "constraint(s) (closed loops), 1 tendon(s), 1 actuator(s), 1 geom(s) (contacts)")


def test_a_nonlinear_joint_equality_is_refused(tmp_path):
    with pytest.raises(UnsupportedModelError, match="joint equality on 'b' is not a linear coupling"):
        MujocoDynamics(coupled_sliders(tmp_path, "0 1 0.5 0 0"))


def test_urdf_armature_from_a_transmission(tmp_path):
    """MuJoCo's URDF importer ignores <transmission>: the adapter reads drake:rotor_inertia x gear_ratio^2 itself,
    M = Iyy + m l^2 + J G^2 (closed form) and Pinocchio's (its own reading of the same file), with damping."""
    path = tmp_path / "geared.urdf"
    path.write_text(
        '<robot name="geared" xmlns:drake="http://drake.mit.edu"><link name="base"/>'
        '<link name="arm"><inertial><origin xyz="0 0 -0.7"/><mass value="1.5"/>'
        '<inertia ixx="0.01" iyy="0.02" izz="0.03" ixy="0" ixz="0" iyz="0"/></inertial></link>'
        '<joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 1 0"/>'
        '<limit lower="-3" upper="3" effort="10" velocity="10"/><dynamics damping="0.2"/></joint>'
        '<transmission name="t"><joint name="j"/><actuator name="motor"><drake:rotor_inertia value="2e-4"/>'
        '<drake:gear_ratio value="50"/></actuator></transmission></robot>')
    robot = dynval.load(path)
    mj = MujocoDynamics(robot)
    q, qd, qdd = np.array([0.4]), np.array([1.5]), np.array([-2.0])
    M = 0.02 + 1.5 * 0.49 + 2e-4 * 50**2
    kw = dict(rtol=tol.RTOL, atol=1e-15)
    np.testing.assert_allclose(mj.mass_matrix(q), [[M]], **kw)
    np.testing.assert_allclose(mj.inverse_dynamics(q, qd, qdd),
                               M * qdd + 1.5 * 9.81 * 0.7 * np.sin(q) + 0.2 * qd, **kw)
    np.testing.assert_allclose(mj.kinetic_energy(q, qd), 0.5 * M * qd[0] ** 2, **kw)
    np.testing.assert_allclose(mj.inverse_dynamics(q, qd, qdd), robot.pinocchio.inverse_dynamics(q, qd, qdd), **kw)


def test_mujoco_warnings_are_notes(tmp_path, monkeypatch):
    """double_pendulum's joints have equal limits: MuJoCo warns; the warning is a note, not a MUJOCO_LOG.TXT."""
    monkeypatch.chdir(tmp_path)
    mj = MujocoDynamics(dynval.load("double_pendulum"))
    assert mj.notes == ("MuJoCo's compiler said: joint 'joint1' has equal lower and upper limits, limit ignored",
                        "MuJoCo's compiler said: joint 'joint2' has equal lower and upper limits, limit ignored")
    assert list(tmp_path.iterdir()) == []


def test_a_urdf_floating_joint_is_the_free_joint(tmp_path):
    """A URDF's own <joint type="floating"> (world to box, an arm below it, the box's centre of mass off its
    origin): MuJoCo's importer makes it the free joint, no second one is added; against Pinocchio's free-flyer."""
    path = tmp_path / "own.urdf"
    inertia = '<inertia ixx="0.1" iyy="0.2" izz="0.3" ixy="0" ixz="0" iyz="0"/>'
    path.write_text(
        '<robot name="own"><link name="world"/><joint name="float" type="floating"><parent link="world"/>'
        f'<child link="box"/></joint><link name="box"><inertial><origin xyz="0.1 0 0"/><mass value="2.0"/>{inertia}'
        '</inertial></link><joint name="j" type="revolute"><parent link="box"/><child link="arm"/><axis xyz="0 1 0"/>'
        '<limit lower="-3" upper="3" effort="1" velocity="1"/></joint><link name="arm"><inertial>'
        f'<origin xyz="0 0 -0.5"/><mass value="1.0"/>{inertia}</inertial></link></robot>')
    robot = dynval.load(path)
    assert robot.floating_base and MujocoDynamics(robot).model.njnt == 2
    rows = against_pinocchio(robot, samples=8)
    assert all(r.passed for r in rows), [(r.quantity, r.max_abs_err) for r in rows if not r.passed]
