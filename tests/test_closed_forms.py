"""Closed forms known by hand, written out here from the books' formulas."""

import math

import numpy as np
import pytest

import dynval
from references import kelly_pelican


@pytest.mark.parametrize("params", [{}, {"phi": 0.3, "m2": 2.0}, {"phi": -1.1, "l2": 1.3, "m1": 5.0, "g": 3.7}],
                         ids=["default", "phi=0.3,m2=2", "phi=-1.1,l2=1.3,m1=5,g=3.7"])
def test_lecture_example1(engine, params, rng):
    """Eq 2.4-2.8: M = m2 l2^2 cos^2(phi), C = 0, g = 0, V = m1 l1 g + m2 (l1 + l2 sin phi) g."""
    robot = dynval.load("lecture_example1", **params)
    p = robot.params
    e = getattr(robot, engine)
    q = rng.uniform(-math.pi, math.pi, (7, 1))
    qd = rng.uniform(-3, 3, (7, 1))
    qdd = rng.uniform(-3, 3, (7, 1))
    inertia = p["m2"] * p["l2"] ** 2 * math.cos(p["phi"]) ** 2
    np.testing.assert_allclose(e.mass_matrix(q), np.full((7, 1, 1), inertia), rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(e.gravity(q), 0.0, rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(e.coriolis_matrix(q, qd), 0.0, rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(e.kinetic_energy(q, qd), 0.5 * inertia * qd[:, 0] ** 2, rtol=1e-12, atol=1e-14)
    V = p["m1"] * p["l1"] * p["g"] + p["m2"] * (p["l1"] + p["l2"] * math.sin(p["phi"])) * p["g"]
    np.testing.assert_allclose(e.potential_energy(q), V, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(e.inverse_dynamics(q, qd, qdd), inertia * qdd, rtol=1e-12, atol=1e-12)  # Eq 2.8


def test_pelican_matches_kelly(engine, rng):
    robot = dynval.load("pelican")
    e = getattr(robot, engine)
    for q, qd in zip(rng.uniform(-math.pi, math.pi, (10, 2)), rng.uniform(-3, 3, (10, 2))):
        M, C, G = kelly_pelican(robot.params, q, qd)
        np.testing.assert_allclose(e.mass_matrix(q), M, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(e.gravity(q), G, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(e.coriolis_matrix(q, qd) @ qd, C @ qd, rtol=1e-10, atol=1e-12)
        if engine == "lagrangian":  # the Christoffel C is Kelly's C itself
            np.testing.assert_allclose(e.coriolis_matrix(q, qd), C, rtol=1e-10, atol=1e-13)


def test_pelican_book_values():
    p = dynval.load("pelican").params
    assert (p["l1"], p["l2"], p["lc1"], p["lc2"]) == (0.26, 0.26, 0.0983, 0.0229)
    assert (p["m1"], p["m2"], p["I1"], p["I2"], p["g"]) == (6.5225, 2.0458, 0.1213, 0.0116, 9.81)


def test_cartesian_robot_is_diagonal_and_constant(engine, rng):
    robot = dynval.load("cartesian3")
    p, e = robot.params, getattr(robot, engine)
    q = rng.uniform(0, 0.4, (5, 3))
    total = p["m1"] + p["m2"] + p["m3"]
    M = np.diag([total, p["m2"] + p["m3"], p["m3"]])
    np.testing.assert_allclose(e.mass_matrix(q), M[None].repeat(5, 0), rtol=1e-12, atol=1e-14)
    g = np.array([total * p["g"], 0.0, 0.0])
    np.testing.assert_allclose(e.gravity(q), g[None].repeat(5, 0), rtol=1e-12, atol=1e-12)


def test_pendulum(engine, rng):
    robot = dynval.load("pendulum", l=0.8, m=1.5)
    e = getattr(robot, engine)
    q = rng.uniform(-math.pi, math.pi, (6, 1))
    np.testing.assert_allclose(e.mass_matrix(q)[:, 0, 0], 1.5 * 0.8**2, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(e.gravity(q)[:, 0], 1.5 * 9.81 * 0.8 * np.sin(q[:, 0]), rtol=1e-12, atol=1e-12)


def test_spring_mass_damper_is_eq_2_11(engine, rng):
    """m xdd + b xd + k x = tau (Eq 2.11 with the input p u as tau)."""
    robot = dynval.load("spring_mass_damper")
    e = getattr(robot, engine)
    x, xd, xdd = (rng.uniform(-5, 5, (6, 1)) for _ in range(3))
    np.testing.assert_allclose(e.inverse_dynamics(x, xd, xdd), 10.0 * xdd + 0.5 * xd + 0.1 * x, rtol=1e-12, atol=1e-12)
    tau = rng.uniform(-1, 1, (6, 1))
    np.testing.assert_allclose(e.forward_dynamics(x, xd, tau), (tau - 0.5 * xd - 0.1 * x) / 10.0,
                               rtol=1e-12, atol=1e-14)


def test_scara_gravity_loads_only_the_quill(engine, rng):
    robot = dynval.load("scara")
    p, e = robot.params, getattr(robot, engine)
    q = rng.uniform(-1, 1, (5, 4))
    q[:, 2] = rng.uniform(0, 0.3, 5)
    expected = np.zeros((5, 4))
    # alpha2 = pi turns z2 downwards: extending the quill lowers V, so g3 = dV/dq3 = -(m3 + m4) g
    expected[:, 2] = -(p["m3"] + p["m4"]) * p["g"]
    np.testing.assert_allclose(e.gravity(q), expected, rtol=1e-12, atol=1e-12)
