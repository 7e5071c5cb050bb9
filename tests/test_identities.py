"""Each engine against itself: every quantity against a second route to it inside the same engine.

The route of each test is said in its docstring. An identity that holds only because of how
an engine is written is no test: the Lagrangian engine's inverse dynamics is literally
M qdd + h + B qd + K q from the terms it shares, so "M columns = ID(q, 0, e_i) - g",
"h = ID(q, qd, 0) - passive" and "FD(ID(qdd)) = qdd" are run on Pinocchio only (crba, rnea,
nonLinearEffects, computeGeneralizedGravity and aba are separate algorithms there). Both
engines are checked against their own energies instead: M is the Hessian of T in qd, and
h, tau and qdd satisfy Lagrange's equation evaluated by finite differences of T and V
(T comes from body velocities, V from CoM positions; neither from M, dM/dq, Mdot or g).
"""

import numpy as np
import pytest

from references import random_states

#: step of the 5-point central differences, in rad, m, or s (joint speeds here are <= 2 rad/s):
#: truncation ~ STEP^4 / 30 |f^(5)| ~ 3e-14 |f|, rounding ~ 1.5 eps |f| / STEP ~ 3e-13 |f|
STEP = 1e-3
#: relative accuracy asked of those differences, against the robot's force (or inertia) scale;
#: the catalogue robots reach 1e-13..1e-11 on both engines, so a broken line is far above it
FD_RTOL = 1e-8


def _derivative(f, x, direction, step=STEP):
    """d/ds f(x + s direction) at s = 0 by the 5-point central difference; x, direction (N, n)."""
    def at(s):
        return np.asarray(f(x + s * direction))

    return (at(-2 * step) - 8 * at(-step) + 8 * at(step) - at(2 * step)) / (12 * step)


def _unit(x, i):
    e = np.zeros_like(x)
    e[:, i] = 1.0
    return e


def _momentum(e, q, qd):
    """p = dT/dqd by a central difference of T in qd, (N, n); exact for T quadratic in qd (any step)."""
    return np.stack([(e.kinetic_energy(q, qd + _unit(qd, i)) - e.kinetic_energy(q, qd - _unit(qd, i))) / 2
                     for i in range(q.shape[1])], axis=-1)


def _lagrange(e, q, qd, qdd):
    """d/dt dT/dqd - dT/dq + dV/dq along the motion through (q, qd) with acceleration qdd, (N, n),
    from ``e.kinetic_energy`` and ``e.potential_energy`` only (lecture Eq 2.3): the joint force
    tau - B qd - K q that produces qdd."""
    n = q.shape[1]
    motion = np.concatenate([qd, qdd], axis=1)  # d/dt (q, qd)
    dp_dt = _derivative(lambda x: _momentum(e, x[:, :n], x[:, n:]), np.concatenate([q, qd], axis=1), motion)
    dT_dq = np.stack([_derivative(lambda x: e.kinetic_energy(x, qd), q, _unit(q, i)) for i in range(n)], axis=-1)
    dV_dq = np.stack([_derivative(e.potential_energy, q, _unit(q, i)) for i in range(n)], axis=-1)
    return dp_dt - dT_dq + dV_dq


def _passive(robot, q, qd):
    """B qd + K q from dynval's parse of the URDF and the catalogue's springs (not from the engine)."""
    return qd * robot.model.damping + q * robot.stiffness


def _force_scale(e, q, qd, qdd):
    return np.abs(e.inverse_dynamics(q, qd, qdd)).max() + np.abs(e.gravity(q)).max()


# ------------------------------------------------------------------ both engines, from their energies


def test_mass_matrix_is_the_hessian_of_kinetic_energy(robot, engine, rng):
    """M_ij = d^2 T / dqd_i dqd_j by the 4-point mixed central difference of ``kinetic_energy``
    (exact for T quadratic in qd, so step 1). Lagrangian: T from the body velocities of the
    outward recursion, M from the CoM Jacobians (armature in both); Pinocchio:
    computeKineticEnergy against crba."""
    e = getattr(robot, engine)
    q, qd, _ = random_states(robot, rng, N=4)
    M = e.mass_matrix(q)

    def T(dqd):
        return e.kinetic_energy(q, qd + dqd)

    hessian = np.empty_like(M)
    for i in range(robot.nq):
        for j in range(robot.nq):
            ei, ej = _unit(qd, i), _unit(qd, j)
            hessian[:, i, j] = (T(ei + ej) - T(ei - ej) - T(ej - ei) + T(-ei - ej)) / 4
    np.testing.assert_allclose(M, hessian, rtol=1e-10, atol=1e-12 * np.abs(M).max())


def test_inverse_dynamics_and_bias_force_satisfy_lagranges_equation(robot, engine, rng):
    """tau - B qd - K q = d/dt dT/dqd - dT/dq + dV/dq (finite differences of T and V along the
    motion), and h the same at qdd = 0. Lagrangian: against M qdd + Mdot qd - dT/dq(dM) + g
    from the Jacobians, their rates and dM/dq; Pinocchio: rnea and nonLinearEffects against
    computeKineticEnergy and computePotentialEnergy."""
    e = getattr(robot, engine)
    q, qd, qdd = random_states(robot, rng)
    scale = _force_scale(e, q, qd, qdd)
    tau = e.inverse_dynamics(q, qd, qdd)
    np.testing.assert_allclose(tau - _passive(robot, q, qd), _lagrange(e, q, qd, qdd), rtol=FD_RTOL,
                               atol=FD_RTOL * scale)
    np.testing.assert_allclose(e.nonlinear_effects(q, qd), _lagrange(e, q, qd, np.zeros_like(qd)), rtol=FD_RTOL,
                               atol=FD_RTOL * scale)


def test_forward_dynamics_satisfies_lagranges_equation(robot, engine, rng):
    """qdd = FD(q, qd, tau) for random tau makes Lagrange's equation (finite differences of T
    and V) give back tau - B qd - K q. Lagrangian: the Cholesky solve against the energies;
    Pinocchio: aba against them."""
    e = getattr(robot, engine)
    q, qd, qdd = random_states(robot, rng)
    tau = rng.uniform(-1.0, 1.0, q.shape) * _force_scale(e, q, qd, qdd)
    acc = e.forward_dynamics(q, qd, tau)
    np.testing.assert_allclose(_lagrange(e, q, qd, acc), tau - _passive(robot, q, qd), rtol=FD_RTOL,
                               atol=FD_RTOL * np.abs(tau).max())


def test_coriolis_matrix_times_qd_is_bias_minus_gravity(robot, engine, rng):
    """C qd + g = h. Lagrangian: C from the Christoffel symbols of dM/dq against h from
    Lagrange's equation with Mdot from the Jacobian rates (g is on both sides: this checks
    C qd = h - g); Pinocchio: computeCoriolisMatrix against nonLinearEffects."""
    e = getattr(robot, engine)
    q, qd, qdd = random_states(robot, rng)
    C = e.coriolis_matrix(q, qd)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", C, qd) + e.gravity(q), e.nonlinear_effects(q, qd), rtol=1e-10,
                               atol=1e-10 * _force_scale(e, q, qd, qdd))


def test_mass_matrix_derivative_is_the_rate_of_mass_matrix(robot, engine, rng):
    """Mdot = d/dt M(q + t qd) by the 5-point central difference of ``mass_matrix``.
    Lagrangian: Mdot from the CoM Jacobians' time rates against M from the Jacobians;
    Pinocchio: Mdot from RNEA derivatives against crba."""
    e = getattr(robot, engine)
    q, qd, _ = random_states(robot, rng, N=4)
    Mdot = e.mass_matrix_derivative(q, qd)
    np.testing.assert_allclose(Mdot, _derivative(e.mass_matrix, q, qd), rtol=FD_RTOL,
                               atol=FD_RTOL * np.abs(e.mass_matrix(q)).max())


def test_gravity_jacobian_is_the_derivative_of_gravity(robot, engine, rng):
    """dg_j/dq_l by the 5-point central difference of ``gravity`` along q_l. Lagrangian: the
    Jacobian-column partials against the Jacobian itself; Pinocchio:
    computeGeneralizedGravityDerivatives against computeGeneralizedGravity."""
    e = getattr(robot, engine)
    q, qd, qdd = random_states(robot, rng, N=4)
    dg = e.gravity_jacobian(q)
    fd = np.stack([_derivative(e.gravity, q, _unit(q, l)) for l in range(robot.nq)], axis=-1)
    np.testing.assert_allclose(dg, fd, rtol=FD_RTOL, atol=FD_RTOL * _force_scale(e, q, qd, qdd))


def test_single_configuration_equals_batch_row(robot, engine, rng):
    """A call on one configuration returns the matching row of the batched call (same shapes,
    a float for the energy): the one-state path against the batch path of each engine."""
    e = getattr(robot, engine)
    q, qd, qdd = random_states(robot, rng, N=4)
    M = e.mass_matrix(q)
    tau = e.inverse_dynamics(q, qd, qdd)
    T = e.kinetic_energy(q, qd)
    assert M.shape == (4, robot.nq, robot.nq) and tau.shape == (4, robot.nq) and T.shape == (4,)
    for k in range(4):
        np.testing.assert_array_equal(e.mass_matrix(q[k]), M[k])
        np.testing.assert_allclose(e.inverse_dynamics(q[k], qd[k], qdd[k]), tau[k], rtol=1e-14, atol=1e-14)
        assert isinstance(e.kinetic_energy(q[k], qd[k]), float)


# ------------------------------------------------------------------ Pinocchio: separate algorithms


def test_pinocchio_crba_columns_are_rnea(robot, rng):
    """M columns = ID(q, 0, e_i) - g - K q: crba against rnea and computeGeneralizedGravity.
    (On the Lagrangian engine ID is M qdd + h + passive from the same M: no test there.)"""
    e = robot.pinocchio
    q, _, _ = random_states(robot, rng, N=3)
    z = np.zeros_like(q)
    M, g = e.mass_matrix(q), e.gravity(q)
    for i in range(robot.nq):
        col = e.inverse_dynamics(q, z, _unit(q, i)) - g - robot.stiffness * q
        np.testing.assert_allclose(M[:, :, i], col, rtol=1e-10, atol=1e-10)


def test_pinocchio_nle_and_gravity_are_rnea(robot, rng):
    """h = ID(q, qd, 0) - B qd - K q and g = ID(q, 0, 0) - K q: nonLinearEffects and
    computeGeneralizedGravity against rnea."""
    e = robot.pinocchio
    q, qd, _ = random_states(robot, rng)
    z = np.zeros_like(q)
    np.testing.assert_allclose(e.nonlinear_effects(q, qd), e.inverse_dynamics(q, qd, z) - _passive(robot, q, qd),
                               rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(e.gravity(q), e.inverse_dynamics(q, z, z) - robot.stiffness * q, rtol=1e-10, atol=1e-10)


def test_pinocchio_aba_inverts_rnea(robot, rng):
    """FD(ID(qdd)) = qdd: aba against rnea."""
    e = robot.pinocchio
    q, qd, qdd = random_states(robot, rng)
    np.testing.assert_allclose(e.forward_dynamics(q, qd, e.inverse_dynamics(q, qd, qdd)), qdd, rtol=1e-8, atol=1e-8)


# ------------------------------------------------------------------ Lagrangian: analytic dM/dq


def _assert_dM_matches_central_difference(robot, rng, directions=None, N=3):
    """dM/dq at N random configurations against central differences of M: along each joint (``directions`` None),
    or along that many random unit directions v, sum_l dM[..., l] v_l (a wrong column shows unless v_l = 0: 2
    evaluations of M per direction instead of 2 n, for the zoo's large trees; a 0.1 % error in one column of
    tiago_dual's (n = 101) is caught with 3)."""
    from dynval.engines.lagrange.mass_matrix import mass_matrix, mass_matrix_partials

    n = robot.model.n  # the model's own joints (mimic joints included: the tree before any reduction)
    q = rng.uniform(-1.5, 1.5, (N, n))
    _, dM = mass_matrix_partials(robot.model, q)
    h = 1e-6
    scale = np.abs(mass_matrix(robot.model, q)).max()
    if directions is None:
        V = np.eye(n)
    else:
        V = rng.standard_normal((directions, n))
        V /= np.linalg.norm(V, axis=1, keepdims=True)
    for v in V:
        fd = (mass_matrix(robot.model, q + h * v) - mass_matrix(robot.model, q - h * v)) / (2 * h)
        np.testing.assert_allclose(dM @ v, fd, rtol=1e-6, atol=1e-7 * scale)


def _assert_contractions_match_the_tensor(robot, rng, N=4):
    """The engine's O(n^3) route, dM/dq contracted with qd before the sum over bodies, against the whole
    (N, n, n, n) tensor contracted afterwards, and its C against the Christoffel symbols of the tensor."""
    from dynval.engines.lagrange.coriolis import christoffel, coriolis_matrix
    from dynval.engines.lagrange.mass_matrix import mass_matrix_partials, mass_matrix_partials_along

    n = robot.model.n
    q, qd = rng.uniform(-1.5, 1.5, (N, n)), rng.uniform(-2.0, 2.0, (N, n))
    M, dM = mass_matrix_partials(robot.model, q)
    M2, R, P = mass_matrix_partials_along(robot.model, q, qd)
    scale = np.abs(M).max() * np.abs(qd).max()  # dM/dq may be exactly 0 (lecture_example1): rounding of M's size
    kw = dict(rtol=1e-12, atol=1e-13 * scale)
    np.testing.assert_allclose(M2, M, rtol=1e-14, atol=1e-15 * np.abs(M).max())
    np.testing.assert_allclose(R, np.einsum("nijl,nl->nij", dM, qd), **kw)
    np.testing.assert_allclose(P, np.einsum("nilj,nl->nij", dM, qd), **kw)
    np.testing.assert_allclose(coriolis_matrix(R, P), np.einsum("nijl,nl->nij", christoffel(dM), qd), **kw)


def test_contracted_partials_match_the_tensor(robot, rng):
    _assert_contractions_match_the_tensor(robot, rng)


@pytest.mark.slow
def test_zoo_contracted_partials_match_the_tensor(zoo_robot, rng):
    """As on the catalogue, at one configuration: the whole tensor costs O(n^4) in the numpy reference (12 s of
    tiago_dual's, n = 101, per configuration under load), and one random state reaches every entry of a tree."""
    _assert_contractions_match_the_tensor(zoo_robot, rng, N=1)


def test_lagrangian_dM_matches_central_difference(robot, rng):
    """The analytic dM/dq (Jacobian-column partials, feeding C and dT/dq) against a central
    difference of M (the Jacobians themselves)."""
    _assert_dM_matches_central_difference(robot, rng)


@pytest.mark.slow
def test_zoo_dM_matches_central_difference(zoo_robot, rng):
    """As on the catalogue, at one configuration along 3 random directions (see the contracted partials' test)."""
    _assert_dM_matches_central_difference(zoo_robot, rng, directions=3, N=1)


def test_empty_batches_keep_their_shapes(robot, engine):
    """A (0, nq) batch gives (0, nv, nv), (0, nv) or (0,), as a batch of any size would."""
    e = getattr(robot, engine)
    q, v = np.zeros((0, robot.nq)), np.zeros((0, robot.nv))
    n = robot.nv
    assert e.mass_matrix(q).shape == (0, n, n) and e.coriolis_matrix(q, v).shape == (0, n, n)
    assert e.gravity(q).shape == (0, n) and e.inverse_dynamics(q, v, v).shape == (0, n)
    assert e.forward_dynamics(q, v, v).shape == (0, n) and e.kinetic_energy(q, v).shape == (0,)
    assert e.potential_energy(q).shape == (0,) and e.gravity_jacobian(q).shape == (0, n, n)
