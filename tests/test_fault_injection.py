"""The validator must be able to fail: faults injected on the Lagrangian side only."""

import dataclasses

import numpy as np
import pytest

import dynval
from dynval.checks.validate import validate
from dynval.engines.lagrange import LagrangianDynamics


def faulty_engine(robot, joint, *, inertia=None, axis_sign=False, com=None, damping=None):
    """A Lagrangian engine on a copy of ``robot.model`` with one fault at ``joint``'s body."""
    m = robot.model
    i = m.joint_names.index(joint)
    joints, bodies = list(m.joints), list(m.bodies)
    if axis_sign:
        joints[i] = dataclasses.replace(joints[i], axis=-joints[i].axis)
    if inertia is not None:
        (a, b), delta = inertia
        I = bodies[i].inertia.copy()
        I[a, b] += delta
        I[b, a] = I[a, b]
        bodies[i] = dataclasses.replace(bodies[i], inertia=I)
    if com is not None:
        bodies[i] = dataclasses.replace(bodies[i], com=bodies[i].com + np.asarray(com))
    if damping is not None:
        joints[i] = dataclasses.replace(joints[i], damping=damping)
    model = dataclasses.replace(m, joints=tuple(joints), bodies=tuple(bodies))
    return LagrangianDynamics(model, robot.gravity, robot.stiffness)


def failing(report):
    return {c.quantity for c in report.failures}


def test_correct_engine_passes():
    robot = dynval.load("pelican")
    assert validate(robot, samples=100, seed=0, candidate=faulty_engine(robot, "q1")).passed


def test_one_inertia_entry():
    """Iyy of link 1 (the in-plane moment) off by 1 %: M, tau, qdd, T fail at q1; g, V do not."""
    robot = dynval.load("pelican")
    report = validate(robot, samples=100, seed=0, candidate=faulty_engine(robot, "q1", inertia=((1, 1), 0.01 * 0.1213)))
    assert not report.passed
    assert {"M", "tau", "qdd", "T"} <= failing(report)
    assert not {"g", "V", "C qd"} & failing(report)
    assert report.check("M").worst_entry == "q1, q1"
    assert report.check("tau").worst_entry == "q1"


def test_one_com_offset():
    """Link 1's CoM 1 mm further out: M and g fail, and name q1."""
    robot = dynval.load("pelican")
    report = validate(robot, samples=100, seed=0, candidate=faulty_engine(robot, "q1", com=(0.0, 0.0, -1e-3)))
    assert {"M", "g", "V", "tau"} <= failing(report)
    assert report.check("g").worst_entry == "q1"
    assert report.check("M").worst_entry == "q1, q1"


def test_one_joint_axis_sign():
    """Flipping the vertical base axis of the elbow arm leaves g and V alone but breaks M's
    coupling to joint1 (M does not depend on q1, its off-diagonal row 1 changes sign)."""
    robot = dynval.load("anthropomorphic3")
    report = validate(robot, samples=100, seed=0, candidate=faulty_engine(robot, "joint1", axis_sign=True))
    assert {"M", "tau", "qdd"} <= failing(report)
    assert not {"g", "V"} & failing(report)
    assert "joint1" in report.check("M").worst_entry.split(", ")


def test_tiny_fault_is_still_caught():
    """Moving the PUMA forearm's CoM by 70 nm (1e-6 of its 0.07 m offset) across joint3's axis
    changes g by ~3e-6 N m, far above the 1e-9 relative tolerance. (Along the axis, z of
    the link frame, g would rightly not change.)"""
    robot = dynval.load("puma560")
    report = validate(robot, samples=100, seed=0, candidate=faulty_engine(robot, "joint3", com=(7e-8, 0.0, 0.0)))
    assert {"g", "M", "V"} <= failing(report)


@pytest.mark.parametrize("fault", ["inertia", "com"])
def test_fault_on_one_branch_names_that_branch(fault):
    robot = dynval.load("branching_tree")
    kw = {"inertia": ((0, 0), 0.002)} if fault == "inertia" else {"com": (0.01, 0.0, 0.0)}
    report = validate(robot, samples=100, seed=0, candidate=faulty_engine(robot, "right_elbow", **kw))
    assert "M" in failing(report)
    named = set(report.check("M").worst_entry.split(", "))
    assert named <= {"torso_yaw", "right_shoulder", "right_elbow"}


def test_wrong_christoffel_partials_fail_the_lagrangian_properties(monkeypatch):
    """dM/dq off by 50 % where only the Christoffel C sees it: C disagrees with Pinocchio, and
    on the Lagrangian side alone the skew check and h = C qd + g fail too, because Mdot and
    h come by another route (Jacobian rates; Lagrange's equation with the right dM/dq)."""
    import dynval.engines.lagrange.coriolis as coriolis

    original = coriolis.coriolis_matrix  # C = 1/2 (R + P - P^T) from dM/dq contracted with qd
    monkeypatch.setattr(coriolis, "coriolis_matrix", lambda R, P: original(1.5 * R, 1.5 * P))
    report = validate("anthropomorphic3", samples=50, seed=0)
    bad = {(c.quantity, c.engine) for c in report.failures}
    assert {("C", "both"), ("C qd", "both"), ("Mdot - 2C skew", "lagrangian"), ("h = C qd + g", "lagrangian")} <= bad
    assert not {c for c in bad if c[1] == "pinocchio"}
    # the fault reached C only: the quantities of the other routes still agree with Pinocchio
    assert report.check("Mdot").passed and report.check("h").passed and report.check("tau").passed


def test_damping_read_differently_is_caught():
    robot = dynval.load("branching_tree")
    report = validate(robot, samples=50, seed=0, candidate=faulty_engine(robot, "torso_yaw", damping=0.25))
    assert {"B qd + K q", "tau", "qdd"} <= failing(report)
    assert report.check("B qd + K q").worst_entry == "torso_yaw"
