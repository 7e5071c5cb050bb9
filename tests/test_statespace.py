"""State space (lecture section 2.0.2): f(x, u), linearize (dynval.sim.statespace), step response
(dynval.sim.step_response) and simulation (dynval.sim.simulation). References are closed forms written
out here. The `dynval step` / `dynval simulate` commands are tested in test_cli_step.py."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

import dynval
from dynval import tolerances as tol
from dynval.errors import DynvalError, InputError, ParameterError
from dynval.sim import statespace as ss
from dynval.sim.simulation import simulate
from dynval.sim.step_response import default_horizon, step_info, step_response

ENGINES = list(ss.ENGINES)


# --------------------------------------------------------------------------- f(x, u) and linearize
@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("params", [{}, {"m": 3.0, "k": 0.7, "b": 0.2, "p": 2.0},
                                    {"m": 0.3, "k": 2.9, "b": 1.7, "p": 3.3}])
def test_spring_mass_damper_is_algorithm_2_1(engine, params):
    """Eq 2.15-2.16 / Algorithm 2.1, entry for entry and bit for bit: M = m exactly, LAPACK divides."""
    robot = dynval.load("spring_mass_damper", **params)
    m, k, b, p = (robot.params[key] for key in ("m", "k", "b", "p"))
    A, B, C, D = ss.linearize(robot, engine=engine)
    np.testing.assert_allclose(A, [[0.0, 1.0], [-k / m, -b / m]], rtol=0.0, atol=0.0)
    np.testing.assert_allclose(B, [[0.0], [p / m]], rtol=0.0, atol=0.0)
    np.testing.assert_allclose(C, [[1.0, 0.0], [0.0, 1.0]], rtol=0.0, atol=0.0)
    np.testing.assert_allclose(D, [[0.0], [0.0]], rtol=0.0, atol=0.0)


@pytest.mark.parametrize("engine", ENGINES)
def test_state_derivative_is_eq_2_12(engine, rng):
    """xdd = -(b/m) xd - (k/m) x + (p/m) u (Eq 2.12), on a batch."""
    robot = dynval.load("spring_mass_damper", p=2.5)
    m, k, b, p = (robot.params[key] for key in ("m", "k", "b", "p"))
    x, u = rng.uniform(-5, 5, (6, 2)), rng.uniform(-5, 5, (6, 1))
    expected = np.column_stack([x[:, 1], -b / m * x[:, 1] - k / m * x[:, 0] + p / m * u[:, 0]])
    np.testing.assert_allclose(ss.state_derivative(robot, x, u, engine), expected, rtol=1e-14, atol=1e-15)


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("params", [{}, {"phi": 0.3, "m2": 2.0}, {"phi": -1.1, "l2": 1.3, "m1": 5.0, "g": 3.7}])
def test_lecture_example1_is_eq_2_9(engine, params, rng):
    """d/dt (q, qd) = (qd, tau / (m2 l2^2 cos^2 phi)): A = [[0, 1], [0, 0]], B = [0, 1/I]^T, at any q0."""
    robot = dynval.load("lecture_example1", **params)
    p = robot.params
    inertia = p["m2"] * p["l2"] ** 2 * math.cos(p["phi"]) ** 2
    q0 = rng.uniform(-math.pi, math.pi)
    A, B, C, D = ss.linearize(robot, [q0, 0.0], [0.0], engine=engine)
    np.testing.assert_allclose(A, [[0.0, 1.0], [0.0, 0.0]], rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(B, [[0.0], [1.0 / inertia]], rtol=1e-12, atol=0.0)
    np.testing.assert_allclose(C, np.eye(2), rtol=0.0, atol=0.0)
    np.testing.assert_allclose(D, np.zeros((2, 1)), rtol=0.0, atol=0.0)


@pytest.mark.parametrize("engine", ENGINES)
def test_pendulum_linearization_closed_form(engine):
    """g(q) = m g l sin q: u0 = m g l sin q0, A21 = -(g/l) cos q0 (unstable upright), B21 = 1/(m l^2)."""
    robot = dynval.load("pendulum", l=0.7, m=1.3)
    m, l, g = (robot.params[key] for key in ("m", "l", "g"))
    for q0 in (0.0, 0.4, math.pi):
        u0 = ss.equilibrium_input(robot, [q0], engine)
        np.testing.assert_allclose(u0, [m * g * l * math.sin(q0)], rtol=1e-12, atol=1e-12)
        A, B, _, _ = ss.linearize(robot, [q0, 0.0], u0, engine=engine)
        np.testing.assert_allclose(A, [[0.0, 1.0], [-g / l * math.cos(q0), 0.0]], rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(B, [[0.0], [1.0 / (m * l * l)]], rtol=1e-12, atol=0.0)


def kelly_gravity_jacobian(p, q):
    """d/dq of Kelly, Santibanez & Loria's Pelican g(q) (ch. 5), differentiated by hand."""
    a = (p["m1"] * p["lc1"] + p["m2"] * p["l1"]) * p["g"]
    c = p["m2"] * p["lc2"] * p["g"]
    c1, c12 = math.cos(q[0]), math.cos(q[0] + q[1])
    return np.array([[a * c1 + c * c12, c * c12], [c * c12, c * c12]])


def central_difference_of_g(dyn, q, h=tol.FD_STEP):
    """dg/dq from the engine's own g: [j, l] = (g_j(q + h e_l) - g_j(q - h e_l)) / (2 h); error
    ~ h^2/6 |d3g| + eps |g| / h, far inside FD_RTOL of (|dg/dq| + |g|)."""
    n = len(q)
    step = h * np.eye(n)
    g = np.asarray(dyn.gravity(np.concatenate([q + step, q - step])))
    return ((g[:n] - g[n:]) / (2.0 * h)).T


@pytest.mark.parametrize("engine", ENGINES)
def test_gravity_jacobian_closed_forms(engine, rng):
    """Each engine's analytic dg/dq (Lagrangian kinematics; Pinocchio's
    computeGeneralizedGravityDerivatives) against closed forms: the pendulum's m g l cos q and
    Kelly's Pelican, to RTOL with the absolute floor ATOL_FACTOR x the force scale."""
    pend = dynval.load("pendulum")
    pel = dynval.load("pelican")
    mgl = pend.params["m"] * pend.params["g"] * pend.params["l"]
    for q in rng.uniform(-math.pi, math.pi, 5):
        G = ss.gravity_jacobian(pend, [q], engine)
        np.testing.assert_allclose(G, [[mgl * math.cos(q)]], rtol=tol.RTOL, atol=tol.ATOL_FACTOR * mgl)
    for q in rng.uniform(-math.pi, math.pi, (5, 2)):
        ref = kelly_gravity_jacobian(pel.params, q)
        scale = np.max(np.abs(ref)) + np.max(np.abs(pel.pinocchio.gravity(q)))
        np.testing.assert_allclose(ss.gravity_jacobian(pel, q, engine), ref, rtol=tol.RTOL,
                                   atol=tol.ATOL_FACTOR * scale)


@pytest.mark.parametrize("engine", ENGINES)
def test_gravity_jacobian_is_the_derivative_of_the_engines_g(robot, engine, rng):
    """On every catalogue robot, each engine's analytic dg/dq against a central difference of that
    engine's own g(q) (step FD_STEP, tolerance FD_RTOL of |dg/dq| + |g|)."""
    dyn = getattr(robot, engine)
    for q in rng.uniform(-1.5, 1.5, (3, robot.nv)):
        G = ss.gravity_jacobian(robot, q, engine)
        scale = np.max(np.abs(G)) + np.max(np.abs(dyn.gravity(q)))
        np.testing.assert_allclose(G, central_difference_of_g(dyn, q), rtol=tol.FD_RTOL, atol=tol.FD_RTOL * scale)


def test_gravity_jacobian_engines_agree_and_symmetric(robot, rng):
    """The two analytic dg/dq agree on every catalogue robot (RTOL, ATOL_FACTOR x scale); dg/dq is
    the Hessian of V, so symmetric."""
    for q in rng.uniform(-1.5, 1.5, (4, robot.nv)):
        Ga = ss.gravity_jacobian(robot, q, "lagrangian")
        Gp = ss.gravity_jacobian(robot, q, "pinocchio")
        scale = max(np.max(np.abs(Ga)) + np.max(np.abs(robot.pinocchio.gravity(q))), 1.0)
        np.testing.assert_allclose(Gp, Ga, rtol=tol.RTOL, atol=tol.ATOL_FACTOR * scale)
        for G in (Ga, Gp):
            np.testing.assert_allclose(G, G.T, rtol=0.0, atol=1e-12 * scale)


def test_passive_terms_of_the_engines_are_the_robots(robot):
    """linearize, f(x, u) and the energy take B and K from the engine interface (``damping``,
    ``stiffness``): on every catalogue robot both engines hold the URDF damping and the springs."""
    assert robot.model.damping.shape == robot.stiffness.shape == (robot.nv,)
    for engine in ENGINES:
        dyn = getattr(robot, engine)
        np.testing.assert_array_equal(np.asarray(dyn.damping, dtype=float), robot.model.damping)
        np.testing.assert_array_equal(np.asarray(dyn.stiffness, dtype=float), robot.stiffness)


@pytest.mark.parametrize("name, q0", [("pelican", [0.4, -0.9]), ("branching_tree", [0.3, -0.2, 0.5, 0.1, -0.4]),
                                      ("scara", [0.3, -0.7, 0.05, 0.4])])
@pytest.mark.parametrize("engine", ENGINES)
def test_linearize_matches_difference_of_f(name, q0, engine):
    """A and B against a central difference of the nonlinear f at an equilibrium with gravity and
    damping (branching_tree has joint damping): checks the formula, not just its ingredients."""
    robot = dynval.load(name)
    n = robot.nv
    x0 = np.concatenate([q0, np.zeros(n)])
    u0 = ss.equilibrium_input(robot, q0, engine)
    np.testing.assert_allclose(ss.state_derivative(robot, x0, u0, engine), 0.0, rtol=0.0, atol=1e-10)
    A, B, _, _ = ss.linearize(robot, x0, u0, engine=engine)
    h = 1e-6
    X = np.concatenate([x0 + h * np.eye(2 * n), x0 - h * np.eye(2 * n)])
    F = ss.state_derivative(robot, X, np.tile(u0, (4 * n, 1)), engine)
    A_fd = (F[:2 * n] - F[2 * n:]).T / (2 * h)
    U = np.concatenate([u0 + h * np.eye(n), u0 - h * np.eye(n)])
    F = ss.state_derivative(robot, np.tile(x0, (2 * n, 1)), U, engine)
    B_fd = (F[:n] - F[n:]).T / (2 * h)
    np.testing.assert_allclose(A, A_fd, rtol=0.0, atol=1e-7 * np.max(np.abs(A)))
    np.testing.assert_allclose(B, B_fd, rtol=0.0, atol=1e-7 * np.max(np.abs(B)))


def test_a_singular_mass_matrix_has_no_linearisation_and_says_so(monkeypatch):
    """An engine whose M(q0) is singular (as Pinocchio's is for an axis it normalises to zero): a one-line
    DynvalError naming the engine (before: numpy's LinAlgError, an internal error)."""
    robot = dynval.load("pelican")
    monkeypatch.setattr(type(robot.pinocchio), "mass_matrix", lambda self, q: np.zeros((2, 2)))
    with pytest.raises(DynvalError, match=r"^the pinocchio engine's M\(q0\) is singular .*: no linearisation at q0$"):
        ss.linearize(robot)


def test_linearize_refuses_bad_points_and_inputs():
    pend = dynval.load("pendulum")
    with pytest.raises(ParameterError, match="x0 is no equilibrium"):
        ss.linearize(pend, [0.3, 0.1])
    with pytest.raises(ParameterError, match="u0 does not hold x0"):
        ss.linearize(pend, [0.3, 0.0], [0.0])
    with pytest.raises(InputError, match=r"x0 must have shape \(2,\)"):
        ss.linearize(pend, [0.0, 0.0, 0.0])
    with pytest.raises(InputError, match="x0 contains NaN"):
        ss.linearize(pend, [math.nan, 0.0])
    with pytest.raises(ParameterError, match="engine must be one of 'pinocchio', 'lagrangian', got 'mujoco'"):
        ss.linearize(pend, engine="mujoco")
    for call in (ss.gravity_jacobian, ss.equilibrium_input):
        with pytest.raises(ParameterError, match="engine must be one of") as info:
            call(pend, [0.0], "symbolic")
        assert "\n" not in str(info.value)
    with pytest.raises(InputError, match="x .* and u .*"):
        ss.state_derivative(pend, [0.0, 0.0], [[0.0], [1.0]])


# --------------------------------------------------------------------------- step response
@pytest.fixture(scope="module")
def smd_step():
    return step_response(dynval.load("spring_mass_damper"))


def closed_form_step(params):
    """Unit step of m xdd + b xd + k x = p u from rest (Ogata): x(t), xd(t), and wn, zeta, wd, x_final."""
    m, k, b, p = (params[key] for key in ("m", "k", "b", "p"))
    wn, zeta = math.sqrt(k / m), b / (2 * math.sqrt(k * m))
    sigma, wd, xf = zeta * wn, wn * math.sqrt(1 - zeta**2), p / k

    def x(t):
        return xf * (1 - np.exp(-sigma * t) * (np.cos(wd * t) + sigma / wd * np.sin(wd * t)))

    def xd(t):
        return xf * wn**2 / wd * np.exp(-sigma * t) * np.sin(wd * t)

    return x, xd, wn, zeta, wd, xf


def last_crossing(err, band, t_end):
    """The last t in [0, t_end] with |err(t)| = band: a 10^6-point scan, then Brent."""
    t = np.linspace(0.0, t_end, 1_000_001)
    i = np.nonzero(np.abs(err(t)) > band)[0][-1]
    return brentq(lambda s: abs(err(s)) - band, t[i], t[i + 1], xtol=1e-12)


@pytest.mark.compiled_core  # the "auto" rule gives this simulation the compiled core (tests/conftest.py)
def test_step_response_spring_mass_damper_closed_form(smd_step):
    """Fig 2.3 / Algorithm 2.1: wn = 0.1 rad/s, zeta = 0.25, final value p/k = 10 m, overshoot
    exp(-zeta pi / sqrt(1 - zeta^2)) at pi / wd, velocity peak at atan(wd / sigma) / wd; 2 % settling
    against the last band crossing of the closed form."""
    r = smd_step
    robot = dynval.load("spring_mass_damper")
    x, xd, wn, zeta, wd, xf = closed_form_step(robot.params)
    assert (wn, zeta, xf) == pytest.approx((0.1, 0.25, 10.0), rel=1e-12)
    assert r.t[0] == 0.0 and r.t[-1] == 250.0 and r.linear.shape == (len(r.t), 2, 1) and r.stable
    dt = r.t[1] - r.t[0]
    np.testing.assert_allclose(r.linear[:, 0, 0], x(r.t), rtol=0.0, atol=1e-11)
    np.testing.assert_allclose(r.linear[:, 1, 0], xd(r.t), rtol=0.0, atol=1e-12)

    pos, vel = r.info[0][0], r.info[1][0]
    assert pos.final_value == pytest.approx(xf, rel=1e-13)
    assert vel.final_value == pytest.approx(0.0, abs=1e-13)
    overshoot = math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2))
    assert pos.peak_value == pytest.approx(xf * (1 + overshoot), rel=1e-6)  # 14.4434 m
    assert pos.peak_time == pytest.approx(math.pi / wd, abs=dt / 100)  # 32.446 s
    t_v = math.atan(wd / (zeta * wn)) / wd
    assert vel.peak_time == pytest.approx(t_v, abs=dt / 100)  # 13.613 s
    assert vel.peak_value == pytest.approx(xd(t_v), rel=1e-6)  # 0.71153 m/s
    # band = 2 % of max|y - y_final|: 2 % of x_final = 0.2 m (overshoot < 100 %), 2 % of the velocity peak
    ts_x = last_crossing(lambda t: x(t) - xf, tol.SETTLING_FRACTION * xf, 250.0)
    ts_v = last_crossing(xd, tol.SETTLING_FRACTION * xd(t_v), 250.0)
    assert pos.settling_time == pytest.approx(ts_x, abs=dt / 100)  # 141.169 s
    assert vel.settling_time == pytest.approx(ts_v, abs=dt / 100)  # 154.782 s


def test_step_response_nonlinear_curves_agree(smd_step):
    """A linear plant: the nonlinear model (both engines' forward dynamics) equals the linear one
    to integrator tolerance over the whole 250 s."""
    r = smd_step
    assert set(r.nonlinear) == set(ENGINES)
    scale = np.max(np.abs(r.linear))
    for e in ENGINES:
        assert r.max_difference(e) <= tol.ENGINE_AGREEMENT_FACTOR * r.rtol * scale, e
    np.testing.assert_allclose(r.nonlinear["pinocchio"], r.nonlinear["lagrangian"], rtol=0.0,
                               atol=tol.ENGINE_AGREEMENT_FACTOR * r.rtol * scale)


def test_step_response_double_integrator():
    """Lecture Example 1 (Eq 2.9) under a step of 0.5: q = 0.5 t^2 / (2 I), qd = 0.5 t / I, linear and
    nonlinear alike; A is not Hurwitz, so there is no final value and no settling time."""
    robot = dynval.load("lecture_example1")
    p = robot.params
    inertia = p["m2"] * p["l2"] ** 2 * math.cos(p["phi"]) ** 2
    r = step_response(robot, 4.0, amplitude=0.5, points=101, engines=("pinocchio",))
    t = r.t
    ref = np.column_stack([0.5 * t**2 / (2 * inertia), 0.5 * t / inertia])
    np.testing.assert_allclose(r.linear[:, :, 0], ref, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(r.nonlinear["pinocchio"][:, :, 0], ref, rtol=1e-9, atol=1e-12)
    assert not r.stable
    assert all(math.isnan(i[0].final_value) and math.isnan(i[0].settling_time) for i in r.info)
    assert r.info[0][0].peak_time == 4.0


def test_step_info_and_default_horizon():
    t = np.linspace(0.0, 10.0, 1001)
    info = step_info(t, 1.0 - np.exp(-t), 1.0)  # first order: settles at -ln(0.02) s
    assert info.settling_time == pytest.approx(-math.log(tol.SETTLING_FRACTION), abs=1e-4)
    assert info.peak_time == 10.0 and info.final_value == 1.0
    assert math.isnan(step_info(t, 1.0 - np.exp(-0.1 * t), 1.0).settling_time)  # not settled by t_end
    assert default_horizon([[0.0, 1.0], [-0.01, -0.05]]) == 250.0  # 6 / 0.025 = 240 -> Fig 2.3's 250 s
    assert default_horizon([[0.0, 1.0], [-4.0, 0.0]]) == 20.0  # 5 periods of 2 pi / 2 s = 15.7 s
    assert default_horizon([[0.0, 1.0], [0.0, 0.0]]) == 10.0
    assert default_horizon([[0.0, 1.0], [4.0, 0.0]]) == 2.5  # 5 / 2 1/s


# --------------------------------------------------------------------------- simulation physics
@pytest.mark.compiled_core  # the "auto" rule gives this simulation the compiled core (tests/conftest.py)
@pytest.mark.parametrize("name, q0, t_end, engines", [
    ("pendulum", [2.0], 6.0, ("pinocchio",)),
    ("pelican", [0.6, -0.4], 2.0, ("pinocchio", "lagrangian")),
    ("puma560", [0.1, 0.5, -0.3, 0.2, 0.4, 0.1], 0.5, ("pinocchio",)),
])
def test_energy_is_conserved_to_integrator_tolerance(name, q0, t_end, engines):
    """tau = 0, no damping: E = T + V + 1/2 K q^2 is constant, and the drift shrinks with rtol:
    max|E - E(0)| <= ENERGY_DRIFT_FACTOR * rtol * max T, at rtol 1e-6 and 1e-9."""
    robot = dynval.load(name)
    assert not np.any(robot.model.damping)
    drifts = {}
    for rtol in (1e-6, 1e-9):
        sim = simulate(robot, q0=q0, t_end=t_end, engines=engines, points=201, rtol=rtol, atol=1e-2 * rtol)
        for e, tr in sim.trajectories.items():
            T_max = float(np.max(getattr(robot, e).kinetic_energy(tr.q, tr.qd)))
            assert T_max > 0.1  # the motion is real: energy moves between T and V
            drift = float(np.max(np.abs(tr.energy - tr.energy[0])))
            assert tr.dissipated[-1] == 0.0 and drift == pytest.approx(tr.energy_balance_error, rel=1e-12)
            assert drift <= tol.ENERGY_DRIFT_FACTOR * rtol * T_max, (e, rtol, drift)
            drifts[e, rtol] = drift
    for e in engines:
        assert drifts[e, 1e-9] < drifts[e, 1e-6]


@pytest.mark.compiled_core  # the "auto" rule gives this simulation the compiled core (tests/conftest.py)
@pytest.mark.parametrize("name, q0, qd0, tau, t_end", [
    ("spring_mass_damper", [1.0], [0.0], [0.0], 60.0),
    ("spring_mass_damper", [0.5], [-0.2], [0.3], 60.0),
    ("branching_tree", [0.3, -0.2, 0.5, 0.1, -0.4], [0.0, 1.0, 0.0, 0.0, 0.0], [0.0] * 5, 2.0),
])
@pytest.mark.parametrize("engine", ENGINES)
def test_damping_dissipates_qd_B_qd(name, q0, qd0, tau, t_end, engine):
    """dE/dt = qd^T tau - qd^T B qd along the trajectory, pointwise (4th-order difference of the
    sampled E) and integrated (E(t) - E(0) = tau^T (q - q0) - int qd^T B qd, to integrator tolerance)."""
    robot = dynval.load(name)
    B = robot.model.damping
    assert np.any(B > 0)
    rtol = 1e-9
    sim = simulate(robot, q0, qd0, tau, t_end, engines=(engine,), points=401, rtol=rtol, atol=1e-2 * rtol)
    tr = sim.trajectories[engine]
    assert tr.dissipated[-1] > 0.05 * abs(tr.energy[0] - tr.energy.min()) > 0  # damping took a visible share
    scale = float(np.max(tr.energy) - np.min(tr.energy)) + float(tr.dissipated[-1])
    assert tr.energy_balance_error <= tol.ENERGY_DRIFT_FACTOR * rtol * scale
    dt = sim.t[1] - sim.t[0]
    E = tr.energy
    dE = (E[:-4] - 8 * E[1:-3] + 8 * E[3:-1] - E[4:]) / (12 * dt)
    power = (tr.qd @ np.asarray(tau, dtype=float) - np.sum(B * tr.qd**2, axis=1))[2:-2]
    np.testing.assert_allclose(dE, power, rtol=0.0, atol=1e-5 * np.max(np.abs(power)))


@pytest.fixture(scope="module")
def pelican_regular():
    """Pelican from q0 = (0.6, -0.4) rad at rest, 3 s: quasi-periodic, not chaotic (see below)."""
    return simulate(dynval.load("pelican"), q0=[0.6, -0.4], t_end=3.0, points=301, rtol=1e-9, atol=1e-11)


def _amplification(robot, q0, t_end, delta=1e-8):
    """max_t |x(t; q0 + delta) - x(t; q0)| / delta: finite-time growth of a perturbation (Pinocchio)."""
    a, b = (simulate(robot, q0=np.asarray(q0) + d, t_end=t_end, engines=("pinocchio",), points=301,
                        rtol=1e-11, atol=1e-13).trajectories["pinocchio"] for d in (0.0, delta))
    return float(np.max(np.abs(np.hstack([a.q - b.q, a.qd - b.qd])))) / delta


def test_horizon_is_not_chaotic():
    """The agreement test's horizon is regular (perturbations grow by < 10^3, as for a quasi-periodic
    motion); from q0 = (1.5, 1.0) the same robot is chaotic (growth > 10^3 within 5 s), where two
    correct engines need not agree to integrator tolerance."""
    robot = dynval.load("pelican")
    assert _amplification(robot, [0.6, -0.4], 3.0) < 1e3
    assert _amplification(robot, [1.5, 1.0], 5.0) > 1e3


@pytest.mark.compiled_core  # the "auto" rule gives this simulation the compiled core (tests/conftest.py)
def test_engines_trajectories_agree(pelican_regular):
    """Pinocchio's ABA and the Lagrangian engine, integrated alike, agree to integrator tolerance:
    max|x_pin - x_lag| <= ENGINE_AGREEMENT_FACTOR * rtol * max|x| over the 3 s."""
    sim = pelican_regular
    a, b = sim.trajectories["pinocchio"], sim.trajectories["lagrangian"]
    scale = float(np.max(np.abs(np.hstack([a.q, a.qd]))))
    assert scale > 1.0
    d = sim.difference()
    assert max(d["q"][0], d["qd"][0]) <= tol.ENGINE_AGREEMENT_FACTOR * sim.rtol * scale
    np.testing.assert_allclose(b.energy, a.energy, rtol=0.0,
                               atol=tol.ENGINE_AGREEMENT_FACTOR * sim.rtol * abs(a.energy[0]))


def test_simulate_refuses_bad_input():
    pend = dynval.load("pendulum")
    for t_end in (0.0, -1.0, math.inf, math.nan, "abc"):
        with pytest.raises(ParameterError, match="t_end must be a positive"):
            simulate(pend, t_end=t_end)
    with pytest.raises(InputError, match=r"q0 must have shape \(1,\) for 'pendulum', got shape \(2,\)"):
        simulate(pend, q0=[0.1, 0.2])
    with pytest.raises(InputError, match="tau must be 1 number, got"):
        simulate(pend, tau=["x"])
    with pytest.raises(ParameterError, match="engine must be one of"):
        simulate(pend, engines=("pinocchio", "drake"))
    with pytest.raises(ParameterError, match="points must be an integer"):
        simulate(pend, points=1)
    with pytest.raises(ParameterError, match="rtol must be a positive"):
        simulate(pend, rtol=0.0)
    assert issubclass(InputError, DynvalError) and issubclass(ParameterError, DynvalError)


def test_step_response_refuses_bad_input():
    smd = dynval.load("spring_mass_damper")
    for amplitude, message in (("big", "amplitude must be a number, got 'big'"),
                               (math.inf, "amplitude must be finite")):
        with pytest.raises(ParameterError, match=message):
            step_response(smd, amplitude=amplitude)
    with pytest.raises(ParameterError, match="engine must be one of"):
        step_response(smd, engine="mujoco")
    with pytest.raises(ParameterError, match="engines must be a sequence"):
        step_response(smd, engines="pinocchio")
    with pytest.raises(ParameterError, match="t_end must be a positive, finite number of seconds"):
        step_response(smd, -1.0, engines=())
    with pytest.raises(ParameterError, match="settling_fraction must lie in"):
        step_response(smd, settling_fraction=1.5)


# --------------------------------------------------------------------------- failures
def test_failed_integration_is_a_one_line_error():
    """A torque of 1e300 made the integrator give up at once; it is now refused before the start, in one line
    naming tau (the integrator's own failure: tests/test_cost_bounds.py)."""
    robot = dynval.load("pelican")
    with pytest.raises(DynvalError, match=r"rate .* \(tau: the initial acceleration .* of joint q2\)"):
        simulate(robot, q0=[0.6, -0.4], tau=[1e300, 0.0], t_end=1.0)


@pytest.mark.compiled_core  # the "auto" rule gives this simulation the compiled core (tests/conftest.py)
def test_simulation_figure_plots_the_energy_drift(pelican_regular, tmp_path):
    """The energy panel shows E - E(0) (J) per engine beside the balance W_in - W_diss, not absolute energies
    such as 26.5677453775 J whose drift is invisible."""
    from dynval.app import plots

    fig = plots.plot_simulation(pelican_regular, dynval.load("pelican"), tmp_path / "sim.png")
    assert (tmp_path / "sim.png").stat().st_size > 0
    ax_e = fig.axes[1]
    assert "E - E(0)" in ax_e.get_ylabel()
    for line, engine in zip(ax_e.get_lines(), pelican_regular.trajectories):
        energy = pelican_regular.trajectories[engine].energy
        np.testing.assert_allclose(line.get_ydata(), energy - energy[0], rtol=0, atol=0)
        assert line.get_ydata()[0] == 0.0 and np.abs(energy).max() > 1.0
