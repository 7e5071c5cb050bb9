"""Each engine against itself: special routines equal the general one (Pinocchio's test style).

M columns = ID(q, 0, e_i) - g; h = ID(q, qd, 0); g = ID(q, 0, 0); FD(ID(qdd)) = qdd;
batched calls equal single calls; analytic dM/dq equals a central difference.
"""

import numpy as np
import pytest

from conftest import random_states

ENGINES = ["pinocchio", "lagrangian"]


def _engine(robot, name):
    return getattr(robot, name)


def _zero_passive(robot, q, qd):
    return _engine(robot, "lagrangian").passive_forces(q, qd)


@pytest.mark.parametrize("engine", ENGINES)
def test_mass_matrix_columns_from_inverse_dynamics(robot, engine, rng):
    e = _engine(robot, engine)
    q, _, _ = random_states(robot, rng, N=3)
    z = np.zeros_like(q)
    M, g = e.mass_matrix(q), e.gravity(q)
    for i in range(robot.nq):
        ei = np.zeros_like(q)
        ei[:, i] = 1.0
        col = e.inverse_dynamics(q, z, ei) - g - robot.stiffness * q
        np.testing.assert_allclose(M[:, :, i], col, rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("engine", ENGINES)
def test_bias_and_gravity_from_inverse_dynamics(robot, engine, rng):
    e = _engine(robot, engine)
    q, qd, _ = random_states(robot, rng)
    z = np.zeros_like(q)
    passive = qd * robot.model.damping + q * robot.stiffness
    np.testing.assert_allclose(e.nonlinear_effects(q, qd), e.inverse_dynamics(q, qd, z) - passive, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(e.gravity(q), e.inverse_dynamics(q, z, z) - q * robot.stiffness, rtol=1e-10, atol=1e-10)
    C = e.coriolis_matrix(q, qd)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", C, qd) + e.gravity(q), e.nonlinear_effects(q, qd), rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("engine", ENGINES)
def test_forward_dynamics_inverts_inverse_dynamics(robot, engine, rng):
    e = _engine(robot, engine)
    q, qd, qdd = random_states(robot, rng)
    tau = e.inverse_dynamics(q, qd, qdd)
    np.testing.assert_allclose(e.forward_dynamics(q, qd, tau), qdd, rtol=1e-8, atol=1e-8)


@pytest.mark.parametrize("engine", ENGINES)
def test_single_configuration_equals_batch_row(robot, engine, rng):
    e = _engine(robot, engine)
    q, qd, qdd = random_states(robot, rng, N=4)
    M = e.mass_matrix(q)
    tau = e.inverse_dynamics(q, qd, qdd)
    T = e.kinetic_energy(q, qd)
    assert M.shape == (4, robot.nq, robot.nq) and tau.shape == (4, robot.nq) and T.shape == (4,)
    for k in range(4):
        np.testing.assert_array_equal(e.mass_matrix(q[k]), M[k])
        np.testing.assert_allclose(e.inverse_dynamics(q[k], qd[k], qdd[k]), tau[k], rtol=1e-14, atol=1e-14)
        assert isinstance(e.kinetic_energy(q[k], qd[k]), float)


def test_lagrangian_dM_matches_central_difference(robot, rng):
    from dynval.lagrange.mass_matrix import mass_matrix, mass_matrix_partials

    q, _, _ = random_states(robot, rng, N=3)
    _, dM = mass_matrix_partials(robot.model, q)
    h = 1e-6
    scale = np.abs(mass_matrix(robot.model, q)).max()
    for l in range(robot.nq):
        e = np.zeros(robot.nq)
        e[l] = h
        fd = (mass_matrix(robot.model, q + e) - mass_matrix(robot.model, q - e)) / (2 * h)
        np.testing.assert_allclose(dM[..., l], fd, rtol=1e-6, atol=1e-7 * scale)


def test_zoo_dM_matches_central_difference(zoo_robot, rng):
    test_lagrangian_dM_matches_central_difference(zoo_robot, rng)
