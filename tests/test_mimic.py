"""Mimic joints: independent coordinates in both engines, against a reduction written out by hand.

Reference: a mimic joint q_m = a q_s + b adds no coordinate; by virtual work the reduced equations are
G^T (the tree's) with x = G q + b (Featherstone 2008, sec. 10.1). Here the tree is the same URDF with the
<mimic> element removed (every joint a coordinate), evaluated by the other engine.
"""

import re

import numpy as np
import pytest

import dynval
from dynval.errors import URDFError
from references import GRIPPER

GAIN, OFFSET = -1.5, 0.001


@pytest.fixture(scope="module")
def gripper(tmp_path_factory):
    folder = tmp_path_factory.mktemp("mimic")
    (folder / "gripper.urdf").write_text(GRIPPER)
    (folder / "gripper_free.urdf").write_text(re.sub(r"<mimic [^>]*/>", "", GRIPPER))
    return dynval.load(folder / "gripper.urdf"), dynval.load(folder / "gripper_free.urdf")


def test_mimic_joint_has_no_coordinate(gripper):
    robot, free = gripper
    assert robot.joint_names == ("wrist_roll", "left_finger") and free.nv == 3
    assert robot.mimic_joints == {"right_finger": "-1.5 x left_finger + 0.001"}
    assert robot.pinocchio.nv == robot.lagrangian.nv == 2
    assert any("right_finger = -1.5 x left_finger + 0.001" in note for note in robot.notes)


@pytest.mark.parametrize("engine", ["pinocchio", "lagrangian"])
@pytest.mark.parametrize("other", ["pinocchio", "lagrangian"])
def test_reduced_terms_are_the_projected_tree(gripper, engine, other, rng):
    """Each engine's mimic model against the other engine's mimic-free tree, reduced by hand."""
    robot, free = gripper
    e, tree = getattr(robot, engine), getattr(free, other)
    q, qd, qdd = rng.uniform(-0.03, 0.03, (5, 2)), rng.uniform(-1, 1, (5, 2)), rng.uniform(-2, 2, (5, 2))
    G = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, GAIN]])
    x, xd, xdd = q @ G.T + np.array([0.0, 0.0, OFFSET]), qd @ G.T, qdd @ G.T
    kw = dict(rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(e.mass_matrix(q), np.einsum("ai,nab,bj->nij", G, tree.mass_matrix(x), G), **kw)
    np.testing.assert_allclose(e.gravity(q), tree.gravity(x) @ G, **kw)
    np.testing.assert_allclose(e.nonlinear_effects(q, qd), tree.nonlinear_effects(x, xd) @ G, **kw)
    np.testing.assert_allclose(e.inverse_dynamics(q, qd, qdd), tree.inverse_dynamics(x, xd, xdd) @ G, **kw)
    np.testing.assert_allclose(e.kinetic_energy(q, qd), tree.kinetic_energy(x, xd), **kw)
    np.testing.assert_allclose(e.potential_energy(q), tree.potential_energy(x), **kw)
    # damping of the mimic joint acts on its source times gain^2: 0.3 + 1.5^2 * 0.2
    np.testing.assert_allclose(e.damping, [0.0, 0.3 + GAIN**2 * 0.2], rtol=1e-15, atol=0)
    C = e.coriolis_matrix(q, qd)
    np.testing.assert_allclose(C, np.einsum("ai,nab,bj->nij", G, tree.coriolis_matrix(x, xd), G), **kw)


def test_gripper_passes_validate(gripper):
    report = dynval.validate(gripper[0], samples=200, seed=4)
    assert report.passed, str(report)


@pytest.mark.parametrize("name", ["panda", "baxter"])
def test_zoo_mimic_robots_pass(name):
    robot = dynval.load(name)
    assert robot.mimic_joints and robot.nv == len(robot.model.joints) - len(robot.mimic_joints)
    report = dynval.validate(robot, samples=100, seed=0)
    assert report.passed, str(report)


def test_pinocchio_coriolis_of_a_mimic_model_breaks_its_own_identity():
    """Why the adapter takes C of a mimic model from the unmimicked one: in pin 4.1, computeCoriolisMatrix
    with mimic=True gives C v + g != nonLinearEffects (panda, 7e-3 N m), while the projection of the
    unmimicked C satisfies it to rounding. When this test fails, Pinocchio has fixed it: use its C again."""
    import pinocchio as pin

    path = str(dynval.load("panda").urdf_path)
    m = pin.buildModelFromUrdf(path, mimic=True)
    d = m.createData()
    rng = np.random.default_rng(0)
    pin.seed(0)  # randomConfiguration draws from Pinocchio's own generator
    q, v = pin.randomConfiguration(m), rng.uniform(-1, 1, m.nv)
    gap = pin.computeCoriolisMatrix(m, d, q, v) @ v + pin.computeGeneralizedGravity(m, d, q) - pin.nonLinearEffects(
        m, d, q, v)
    assert np.abs(gap).max() > 1e-4


def test_mimic_loop_is_refused(tmp_path):
    looped = GRIPPER.replace('<joint name="left_finger" type="prismatic"><parent link="wrist"/><child link="left"/>',
                             '<joint name="left_finger" type="prismatic"><parent link="wrist"/><child link="left"/>'
                             '<mimic joint="right_finger"/>')
    path = tmp_path / "loop.urdf"
    path.write_text(looped)
    with pytest.raises(URDFError, match="mimics itself through left_finger -> right_finger -> left_finger"):
        dynval.load(path)
    report = dynval.checks.lint.lint(path)
    assert {f.code for f in report.errors} == {"mimic-loop"} and not report.passed


# H6 (issue 20, items 7 and 13): mimic trees pin 4.1's mimic=True refuses (a chain, talos_full) or that it is not
# given (a multiplier of 0): the adapter builds the URDF without mimic and reduces it itself, as for C.
THUMB = """  <link name="thumb"><inertial><origin xyz="0 0.01 0.02"/><mass value="0.08"/>
    <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="2e-5"/></inertial></link>
  <joint name="thumb_joint" type="revolute"><parent link="wrist"/><child link="thumb"/>
    <origin xyz="0.02 0 0.08"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="2" velocity="2"/>
    <dynamics damping="0.05"/><mimic joint="right_finger" multiplier="3.0" offset="0.1"/></joint>
</robot>
"""
THUMB_GAIN, THUMB_OFFSET = 3.0, 0.1


@pytest.fixture(scope="module")
def chain(tmp_path_factory):
    """thumb_joint mimics right_finger, which mimics left_finger: thumb = 3 (-1.5 left + 0.001) + 0.1."""
    folder = tmp_path_factory.mktemp("chain")
    text = GRIPPER.replace("</robot>\n", THUMB)
    (folder / "chain.urdf").write_text(text)
    (folder / "chain_free.urdf").write_text(re.sub(r"<mimic [^>]*/>", "", text))
    return dynval.load(folder / "chain.urdf"), dynval.load(folder / "chain_free.urdf")


@pytest.mark.parametrize("engine", ["pinocchio", "lagrangian"])
def test_a_mimic_chain_is_resolved_to_its_root_source(chain, engine, rng):
    """Each engine's chain model against the other engine's mimic-free tree reduced by hand with the composed
    gain and offset (before: Pinocchio cannot build the chain with mimic=True)."""
    robot, free = chain
    e, tree = getattr(robot, engine), free.pinocchio if engine == "lagrangian" else free.lagrangian
    assert robot.joint_names == ("wrist_roll", "left_finger") and e.nv == 2 and free.nv == 4
    gain, offset = THUMB_GAIN * GAIN, THUMB_GAIN * OFFSET + THUMB_OFFSET  # -4.5, 0.103
    G = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, GAIN], [0.0, gain]])
    b = np.array([0.0, 0.0, OFFSET, offset])
    q, qd, qdd = rng.uniform(-0.03, 0.03, (5, 2)), rng.uniform(-1, 1, (5, 2)), rng.uniform(-2, 2, (5, 2))
    x, xd, xdd = q @ G.T + b, qd @ G.T, qdd @ G.T
    kw = dict(rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(e.mass_matrix(q), np.einsum("ai,nab,bj->nij", G, tree.mass_matrix(x), G), **kw)
    np.testing.assert_allclose(e.gravity(q), tree.gravity(x) @ G, **kw)
    np.testing.assert_allclose(e.inverse_dynamics(q, qd, qdd), tree.inverse_dynamics(x, xd, xdd) @ G, **kw)
    np.testing.assert_allclose(e.kinetic_energy(q, qd), tree.kinetic_energy(x, xd), **kw)
    np.testing.assert_allclose(e.potential_energy(q), tree.potential_energy(x), **kw)
    np.testing.assert_allclose(e.forward_dynamics(q, qd, e.inverse_dynamics(q, qd, qdd)), qdd, rtol=1e-9, atol=1e-9)
    # both dampers of the chain act on the root source, times their composed gain squared
    np.testing.assert_allclose(e.damping, [0.0, 0.3 + GAIN**2 * 0.2 + gain**2 * 0.05], rtol=1e-14, atol=0)


def test_a_mimic_chain_passes_validate(chain):
    assert chain[0].pinocchio.projected
    report = dynval.validate(chain[0], samples=100, seed=2)
    assert report.passed, str(report)


def test_a_zero_multiplier_is_reduced_by_the_adapter(tmp_path):
    """multiplier 0: the mimic joint is held at its offset. The adapter reduces the mimic-free build (pin 4.1's
    mimic=True is not given it); both engines agree on every row."""
    path = tmp_path / "zero.urdf"
    path.write_text(GRIPPER.replace('multiplier="-1.5"', 'multiplier="0"'))
    robot = dynval.load(path)
    assert robot.pinocchio.projected and robot.nv == 2
    q = np.array([[0.3, 0.02], [-1.0, 0.01]])
    np.testing.assert_allclose(robot.pinocchio.mass_matrix(q), robot.lagrangian.mass_matrix(q), rtol=1e-12, atol=1e-15)
    assert np.all(np.linalg.eigvalsh(robot.pinocchio.mass_matrix(q)) > 0)
    report = dynval.validate(robot, samples=100, seed=1)
    assert report.passed, str(report)


def test_talos_full_is_built_without_mimic_and_reduced():
    """talos_full: pin 4.1 refuses its mimic joints ("The parent joint of the mimic joint is not in the kinematic
    tree"); built without them and reduced, its M and g agree with the Lagrangian engine's."""
    robot = dynval.load("talos_full")
    assert robot.pinocchio.projected and robot.mimic_joints and robot.pinocchio.nv == robot.lagrangian.nv == 38
    rng = np.random.default_rng(3)
    q = np.concatenate([[0.1, -0.2, 0.3], [0.0, 0.0, 0.0, 1.0], rng.uniform(-0.5, 0.5, robot.nv - 6)])
    M = robot.pinocchio.mass_matrix(q)
    np.testing.assert_allclose(M, robot.lagrangian.mass_matrix(q), rtol=0, atol=1e-12 * np.abs(M).max())
    g = robot.pinocchio.gravity(q)
    np.testing.assert_allclose(g, robot.lagrangian.gravity(q), rtol=0, atol=1e-12 * np.abs(g).max())
