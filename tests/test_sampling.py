"""The states dynval.validate samples: seeded random rows within the limits, then the named poses."""

import math

import numpy as np
import pytest

import dynval
from dynval.checks.validate import sample_states, validate
from dynval.engines.interface import QUANTITIES


def test_named_poses_are_the_last_samples(robot):
    """After ``samples`` random rows, one row per named pose, in the order of ``robot.poses``,
    labelled "pose 'NAME'"."""
    assert robot.poses, f"catalogue robot {robot.name} has no named pose"
    s = sample_states(robot, samples=7, seed=3)
    names = list(robot.poses)
    assert s.labels == tuple(f"random {i}" for i in range(7)) + tuple(f"pose {name!r}" for name in names)
    for a in (s.q, s.qd, s.qdd, s.tau):
        assert a.shape == (7 + len(names), robot.nq)
    np.testing.assert_array_equal(s.q[7:], np.array([robot.poses[name] for name in names]))


def test_random_samples_lie_within_the_joint_and_velocity_limits(robot):
    s = sample_states(robot, samples=200, seed=1)
    q, qd = s.q[:200], s.qd[:200]
    lower = np.array([j.lower for j in robot.model.joints], dtype=float)
    upper = np.array([j.upper for j in robot.model.joints], dtype=float)
    limited = np.isfinite(lower) & np.isfinite(upper)
    assert np.all(q[:, limited] >= lower[limited]) and np.all(q[:, limited] <= upper[limited])
    vmax = np.array([j.velocity for j in robot.model.joints], dtype=float)
    capped = np.isfinite(vmax) & (vmax > 0)
    assert np.all(np.abs(qd[:, capped]) <= vmax[capped])


def test_sampling_is_seeded():
    robot = dynval.load("puma560")
    a, b, c = (sample_states(robot, samples=20, seed=seed) for seed in (5, 5, 6))
    for x, y, z in zip((a.q, a.qd, a.qdd, a.tau), (b.q, b.qd, b.qdd, b.tau), (c.q, c.qd, c.qdd, c.tau)):
        np.testing.assert_array_equal(x, y)
        assert not np.array_equal(x[:20], z[:20])


class WrongAtOneConfiguration:
    """The robot's Lagrangian engine, except that its g is off at exactly one configuration."""

    def __init__(self, robot, q):
        self.engine, self.q = robot.lagrangian, np.asarray(q, dtype=float)

    def __getattr__(self, attribute):
        return getattr(self.engine, attribute)

    def terms(self, q, qd, qdd, tau, quantities=tuple(QUANTITIES)):
        out = self.engine.terms(q, qd, qdd, tau, quantities)
        at = np.all(np.asarray(q) == self.q, axis=1)
        out["g"] = out["g"] + at[:, None] * 1e-3 * np.abs(tau).max()
        return out


def test_validate_evaluates_the_named_poses(robot):
    """A candidate wrong only at a named pose fails validate, and the report names that pose
    as the worst sample: the poses are evaluated, not only listed."""
    samples = 10
    labels = [f"pose {name!r}" for name in robot.poses]
    for name, pose in robot.poses.items():
        report = validate(robot, samples=samples, seed=0, candidate=WrongAtOneConfiguration(robot, pose))
        assert report.samples[samples:] == labels
        g = report.check("g")
        assert not g.passed and report.samples[g.worst_sample] == f"pose {name!r}", str(report)
        assert report.check("M").passed and report.check("tau").passed


def _pose(robot, name):
    """The row validate evaluates for the named pose (not robot.poses itself)."""
    s = sample_states(robot, samples=3, seed=0)
    return s.q[s.labels.index(f"pose {name!r}")]


def _pelican_weights(p):
    """m1 g lc1 + m2 g (l1 + lc2): the links' weights times their CoMs' distances from joint 1
    when the arm is straight (Kelly et al. ch. 5 parameters)."""
    return (p["m1"] * p["lc1"] + p["m2"] * (p["l1"] + p["lc2"])) * p["g"]


# What each pose means physically, written out here; g(q) and V(q) at the pose.
PELICAN_POSES = {
    # both links hanging straight down (angles from the downward vertical): a stable
    # equilibrium, no gravity torque, both CoMs at their lowest
    "down": (lambda p: [0.0, 0.0], lambda p: -_pelican_weights(p)),
    # straight up: the unstable equilibrium, no gravity torque, both CoMs at their highest
    "up": (lambda p: [0.0, 0.0], lambda p: _pelican_weights(p)),
    # straight out sideways: the largest torque at joint 1 (every weight at its full lever
    # arm), link 2's weight at lc2 on joint 2; both CoMs at the height of joint 1 (V = 0)
    "horizontal": (lambda p: [_pelican_weights(p), p["m2"] * p["lc2"] * p["g"]], lambda p: 0.0),
}


@pytest.mark.parametrize("pose", list(PELICAN_POSES))
def test_pelican_pose_means_what_its_name_says(pose, engine):
    robot = dynval.load("pelican")
    e, p = getattr(robot, engine), robot.params
    q = _pose(robot, pose)
    expected_g, expected_V = (f(p) for f in PELICAN_POSES[pose])
    scale = _pelican_weights(p)
    np.testing.assert_allclose(e.gravity(q), expected_g, rtol=1e-12, atol=1e-12 * scale)
    assert e.potential_energy(q) == pytest.approx(expected_V, rel=1e-12, abs=1e-12 * scale)


def test_spring_mass_damper_static_step_holds_a_unit_input(engine):
    """'static_step' is the rest position under u = 1: the spring alone carries the input,
    k x = p u, so the force to hold it there at rest is tau = p."""
    robot = dynval.load("spring_mass_damper")
    e = getattr(robot, engine)
    x = _pose(robot, "static_step")
    np.testing.assert_allclose(e.inverse_dynamics(x, np.zeros(1), np.zeros(1)), robot.input_gain * 1.0,
                               rtol=1e-12, atol=1e-15)


def test_pendulum_horizontal_pose_has_the_full_gravity_torque(engine):
    """'horizontal': the rod straight out, the torque m g l (its largest); 'down' and 'up': none."""
    robot = dynval.load("pendulum")
    e, p = getattr(robot, engine), robot.params
    weight_arm = p["m"] * p["l"] * -robot.gravity[2]
    for pose, torque in (("down", 0.0), ("horizontal", weight_arm), ("up", 0.0)):
        np.testing.assert_allclose(e.gravity(_pose(robot, pose)), [torque], rtol=1e-12, atol=1e-12 * weight_arm,
                                   err_msg=pose)
    assert math.isclose(e.potential_energy(_pose(robot, "up")) - e.potential_energy(_pose(robot, "down")),
                        2 * weight_arm, rel_tol=1e-12, abs_tol=0.0)
