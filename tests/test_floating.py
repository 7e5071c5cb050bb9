"""Floating bases: the base alone against Newton-Euler by hand, a floating 2-link, then legged robots.

References are independent of both engines: for a free rigid body with its CoM at the base origin,
the Newton-Euler equations in the body frame (Featherstone 2008, sec. 2.14; Murray, Li & Sastry
1994, sec. 4.3): f = m (vdot + w x v) - m R^T g0, n = I wdot + w x I w; and T = 1/2 m |v|^2 + 1/2 w^T I w.
"""

import numpy as np
import pytest

import dynval
from dynval.errors import InputError
from dynval.foundation import spatial

MASS = 2.5
INERTIA = np.array([[0.11, 0.012, -0.02], [0.012, 0.23, 0.031], [-0.02, 0.031, 0.17]])  # about the CoM, kg m^2

BODY = f"""<?xml version="1.0"?>
<robot name="brick">
  <link name="brick">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="{MASS}"/>
      <inertia ixx="{INERTIA[0, 0]}" ixy="{INERTIA[0, 1]}" ixz="{INERTIA[0, 2]}" iyy="{INERTIA[1, 1]}"
               iyz="{INERTIA[1, 2]}" izz="{INERTIA[2, 2]}"/>
    </inertial>
  </link>
</robot>
"""

TWO_LINK = """<?xml version="1.0"?>
<robot name="floating_arm">
  <link name="trunk">
    <inertial><origin xyz="0.02 -0.01 0.03" rpy="0.1 0.2 0.3"/><mass value="4.0"/>
      <inertia ixx="0.05" ixy="0.001" ixz="0.002" iyy="0.07" iyz="-0.003" izz="0.06"/></inertial>
  </link>
  <link name="arm">
    <inertial><origin xyz="0 0 -0.2"/><mass value="1.2"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.002"/></inertial>
  </link>
  <link name="forearm">
    <inertial><origin xyz="0.1 0 0" rpy="0 0.3 0"/><mass value="0.7"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.006"/></inertial>
  </link>
  <joint name="shoulder" type="revolute"><parent link="trunk"/><child link="arm"/>
    <origin xyz="0.1 0.05 0" rpy="0 0 0.4"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="5"/><dynamics damping="0.05"/></joint>
  <joint name="elbow" type="continuous"><parent link="arm"/><child link="forearm"/>
    <origin xyz="0 0 -0.4"/><axis xyz="1 0 0"/><limit effort="10" velocity="5"/></joint>
</robot>
"""


@pytest.fixture(scope="module")
def brick(tmp_path_factory):
    path = tmp_path_factory.mktemp("floating") / "brick.urdf"
    path.write_text(BODY)
    return dynval.load(path, floating_base=True)


@pytest.fixture(scope="module")
def floating_arm(tmp_path_factory):
    path = tmp_path_factory.mktemp("floating") / "floating_arm.urdf"
    path.write_text(TWO_LINK)
    return dynval.load(path, floating_base=True)


def _states(rng, N, n_joints=0):
    quat = rng.normal(size=(N, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    q = np.hstack([rng.uniform(-1, 1, (N, 3)), quat, rng.uniform(-1, 1, (N, n_joints))])
    return q, rng.uniform(-2, 2, (N, 6 + n_joints)), rng.uniform(-3, 3, (N, 6 + n_joints))


def test_free_body_sizes_and_names(brick):
    assert (brick.nq, brick.nv) == (7, 6)
    assert brick.joint_names == ("base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz")
    assert brick.configuration_names[3:] == ("base_qx", "base_qy", "base_qz", "base_qw")


@pytest.mark.parametrize("engine", ["pinocchio", "lagrangian"])
def test_free_body_against_newton_euler(brick, engine, rng):
    e = getattr(brick, engine)
    q, qd, qdd = _states(rng, 6)
    R = spatial.quaternion_to_matrix(q[:, 3:7])
    v, w, vdot, wdot = qd[:, :3], qd[:, 3:], qdd[:, :3], qdd[:, 3:]
    g_body = np.einsum("nba,b->na", R, brick.gravity)  # R^T g0
    f = MASS * (vdot + np.cross(w, v)) - MASS * g_body
    n = np.einsum("ab,nb->na", INERTIA, wdot) + np.cross(w, np.einsum("ab,nb->na", INERTIA, w))
    np.testing.assert_allclose(e.inverse_dynamics(q, qd, qdd), np.hstack([f, n]), rtol=1e-12, atol=1e-12)
    M = np.zeros((6, 6))
    M[:3, :3], M[3:, 3:] = MASS * np.eye(3), INERTIA
    np.testing.assert_allclose(e.mass_matrix(q), np.broadcast_to(M, (6, 6, 6)), rtol=1e-13, atol=1e-13)
    T = 0.5 * MASS * np.sum(v * v, axis=1) + 0.5 * np.einsum("na,ab,nb->n", w, INERTIA, w)
    np.testing.assert_allclose(e.kinetic_energy(q, qd), T, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(e.gravity(q), np.hstack([-MASS * g_body, np.zeros((6, 3))]), rtol=1e-13, atol=1e-13)
    # the bias force is the velocity product of Newton-Euler: (m w x v, w x I w)
    h = np.hstack([MASS * np.cross(w, v), np.cross(w, np.einsum("ab,nb->na", INERTIA, w))]) - np.hstack(
        [MASS * g_body, np.zeros((6, 3))])
    np.testing.assert_allclose(e.nonlinear_effects(q, qd), h, rtol=1e-12, atol=1e-12)


def test_free_body_coriolis_matrix_answers_to_the_twist_path(brick, rng):
    """M is constant in the body frame, so Mdot along q exp(v t) is 0 and Pinocchio's C is skew;
    the chart's own Christoffel C is not (its Mdot holds the chart's rate): both engines report the
    former, C + C^T = 0, and C v = (m w x v, w x I w)."""
    q, qd, _ = _states(rng, 5)
    for e in (brick.pinocchio, brick.lagrangian):
        C = e.coriolis_matrix(q, qd)
        np.testing.assert_allclose(C + np.swapaxes(C, 1, 2), 0.0, rtol=0, atol=1e-13)
        np.testing.assert_allclose(e.mass_matrix_derivative(q, qd), 0.0, rtol=0, atol=1e-13)
        w, v = qd[:, 3:], qd[:, :3]
        Cv = np.hstack([MASS * np.cross(w, v), np.cross(w, np.einsum("ab,nb->na", INERTIA, w))])
        np.testing.assert_allclose(np.einsum("nij,nj->ni", C, qd), Cv, rtol=1e-12, atol=1e-12)


def test_free_body_integrate_is_the_exponential(brick):
    """A pure rotation about the body z axis by pi/2 with a sideways velocity: q exp(v) by hand."""
    q = np.array([1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 1.0])
    v = np.array([1.0, 0.0, 0.0, 0.0, 0.0, np.pi / 2])
    # exp: R = Rz(pi/2), p = V(w) nu = (sin t / t, (1 - cos t) / t, 0) for t = pi/2
    expected = np.array([1.0 + 2 / np.pi, 2.0 + 2 / np.pi, 3.0, 0.0, 0.0, np.sin(np.pi / 4), np.cos(np.pi / 4)])
    for e in (brick.pinocchio, brick.lagrangian):
        np.testing.assert_allclose(e.integrate(q, v), expected, rtol=1e-14, atol=1e-14)


@pytest.mark.parametrize("engine", ["pinocchio", "lagrangian"])
def test_non_unit_quaternion_is_refused(brick, engine):
    q = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.001])
    with pytest.raises(InputError, match=r"unit quaternion .*norm (is )?1\.001"):
        getattr(brick, engine).mass_matrix(q)


def test_floating_two_link_passes_validate(floating_arm):
    report = dynval.validate(floating_arm, samples=300, seed=2)
    assert report.passed, str(report)
    assert (floating_arm.nq, floating_arm.nv) == (9, 8)
    assert report.check("C").max_abs < 1e-12  # the same C in Pinocchio's velocity basis, not only C qd


def test_floating_two_link_engines_agree_on_the_gravity_jacobian(floating_arm, rng):
    q, _, _ = _states(rng, 4, 2)
    G_pin, G_lag = floating_arm.pinocchio.gravity_jacobian(q), floating_arm.lagrangian.gravity_jacobian(q)
    np.testing.assert_allclose(G_lag, G_pin, rtol=1e-12, atol=1e-12)
    # and against a central difference of the engine's own g through its own integrate
    h, e = 1e-6, floating_arm.lagrangian
    for col in range(8):
        d = np.zeros((4, 8))
        d[:, col] = h
        fd = (e.gravity(e.integrate(q, d)) - e.gravity(e.integrate(q, -d))) / (2 * h)
        np.testing.assert_allclose(G_lag[:, :, col], fd, rtol=1e-6, atol=1e-7)


def test_a_fault_in_the_base_inertia_is_caught(floating_arm):
    """The validator can fail on a floating robot: the trunk's mass 1 % off on the Lagrangian side."""
    import dataclasses

    from dynval.engines.lagrange import LagrangianDynamics

    m = floating_arm.model
    faulty = dataclasses.replace(m, root_body=dataclasses.replace(m.root_body, mass=m.root_body.mass * 1.01))
    candidate = LagrangianDynamics(faulty, floating_arm.gravity, floating_arm.stiffness, floating=True)
    report = dynval.validate(floating_arm, samples=50, candidate=candidate)
    failed = {c.quantity for c in report.failures}
    assert {"M", "g", "tau", "T", "V"} <= failed
    assert report.check("M").worst_entry.split(", ")[0].startswith("base_v")


@pytest.mark.parametrize("name", ["solo12", "anymal", "go2"])
def test_legged_robots_pass_as_floating(name):
    robot = dynval.load(name)
    assert robot.floating_base and robot.nq == robot.nv + 1
    report = dynval.validate(robot, samples=100, seed=0)
    assert report.passed, str(report)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["talos", "a1", "go1", "hyq", "solo", "bolt", "anymal_c", "pr2", "simple_humanoid"])
def test_more_floating_robots_pass(name):
    report = dynval.validate(name, samples=100, seed=0)
    assert report.passed, str(report)


def test_a_floating_model_can_be_welded_and_says_so():
    robot = dynval.load("solo12", floating_base=False)
    assert not robot.floating_base and robot.nq == robot.nv == 12
    assert any("floating base" in note for note in robot.notes)


def test_a_urdf_floating_joint_is_a_free_flyer(tmp_path, floating_arm, rng):
    """<joint type="floating"> from a world link (g1's commented-out floating_base_joint): the same free-flyer,
    moving in the joint's origin frame. Against the robot without it, floating by request, at the pose
    origin * T(q): the same M, g and tau (the twist is in the base frame, so velocities need no change)."""
    origin_xyz, origin_rpy = np.array([0.1, -0.2, 0.3]), np.array([0.3, -0.2, 0.5])
    text = TWO_LINK.replace('<link name="trunk">', '<link name="world"/>\n  <joint name="floating_base_joint" '
                            'type="floating"><parent link="world"/><child link="trunk"/><origin xyz="0.1 -0.2 0.3" '
                            'rpy="0.3 -0.2 0.5"/></joint>\n  <link name="trunk">')
    path = tmp_path / "with_joint.urdf"
    path.write_text(text)
    robot = dynval.load(path)
    assert robot.floating_base and (robot.nq, robot.nv) == (9, 8)
    assert robot.model.floating_joint == "floating_base_joint"
    q, qd, qdd = _states(rng, 5, 2)
    X = spatial.transform(spatial.rpy_to_matrix(origin_rpy), origin_xyz)
    R = spatial.quaternion_to_matrix(q[:, 3:7])
    q_world = q.copy()
    q_world[:, :3] = origin_xyz + q[:, :3] @ X[:3, :3].T
    q_world[:, 3:7] = spatial.matrix_to_quaternion(X[:3, :3] @ R) * np.sign(
        spatial.matrix_to_quaternion(X[:3, :3] @ R)[:, 3:])
    for engine in ("pinocchio", "lagrangian"):
        e, ref = getattr(robot, engine), getattr(floating_arm, engine)
        np.testing.assert_allclose(e.mass_matrix(q), ref.mass_matrix(q_world), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(e.gravity(q), ref.gravity(q_world), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(e.inverse_dynamics(q, qd, qdd), ref.inverse_dynamics(q_world, qd, qdd),
                                   rtol=1e-12, atol=1e-12)
    assert dynval.validate(robot, samples=100, seed=1).passed
    with pytest.raises(dynval.errors.UnsupportedModelError, match="cannot be welded"):
        dynval.load(path, floating_base=False)


def test_a_floating_joint_below_the_root_is_refused(tmp_path):
    text = TWO_LINK.replace('name="elbow" type="continuous"', 'name="elbow" type="floating"')
    path = tmp_path / "deep.urdf"
    path.write_text(text)
    with pytest.raises(dynval.errors.URDFError, match="root link's only joint"):
        dynval.load(path)


def test_floating_base_argument_is_checked():
    with pytest.raises(dynval.errors.ParameterError, match="floating_base must be None, True or False, got 'yes'"):
        dynval.load("pelican", floating_base="yes")
