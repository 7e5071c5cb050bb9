"""The symbolic derivation (dynval.symbolic): the lecture's four steps in SymPy.

Exact tests compare against formulas written here from the books (lecture notes Example 1,
Eq 2.4-2.9 and Eq 2.10-2.15; Kelly, Santibanez & Loria ch. 5 for the Pelican) with
``sympy.simplify(a - b) == 0``. Numeric tests run the lambdified model through
dynval.validate against Pinocchio. Each robot is derived once (derive caches).
"""

import math
import subprocess
import sys
import types
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import dynval
from dynval.checks.validate import validate
from dynval.engines import symbolic
from dynval.engines.interface import QUANTITIES, Dynamics
from dynval.errors import DynvalError, ParameterError, UnknownRobotError, UnsupportedModelError, URDFError
from dynval.model import catalogue

URDF_DIR = Path(__file__).resolve().parents[1] / "urdf"
#: anthropomorphic3's derivation is the suite's longest (12 s of CPU, its regressor 4 s more): run with the slow tests
DERIVABLE = ["lecture_example1", "spring_mass_damper", "pendulum", "pelican", "cartesian3",
             pytest.param("anthropomorphic3", marks=pytest.mark.slow), "scara"]


def zero(expr) -> bool:
    return sp.simplify(expr) == 0


def zero_matrix(M) -> bool:
    return all(zero(e) for e in M)


# ------------------------------------------------------------------ exact: the lecture's Example 1


def test_example1_follows_eq_2_4_to_2_9():
    eom = symbolic.derive("lecture_example1")
    # the catalogue's names, as plain symbols: a user's own sympy.symbols("...") are the same
    l1, l2, phi, m1, m2, g = sp.symbols("l1 l2 phi m1 m2 g")
    assert [eom.params[k] for k in ("l1", "l2", "phi", "m1", "m2", "g")] == [l1, l2, phi, m1, m2, g]
    (q,), (qd,), (qdd,), (tau,) = eom.q, eom.qd, eom.qdd, eom.tau_symbols
    assert (str(q), str(qd), str(qdd), str(tau)) == ("q1", "qd1", "qdd1", "tau1")
    inertia = m2 * l2**2 * sp.cos(phi) ** 2
    assert zero(eom.T - inertia * qd**2 / 2)                                   # Eq 2.4
    V = m1 * l1 * g + m2 * (l1 + l2 * sp.sin(phi)) * g                          # Eq 2.5
    assert zero(eom.V - V) and not eom.V.has(q)                               # constant
    L = m2 / 2 * l2**2 * sp.cos(phi) ** 2 * qd**2 - m1 * l1 * g - m2 * (l1 + l2 * sp.sin(phi)) * g
    assert zero(eom.L - L)                                                     # Eq 2.6
    assert zero(eom.dL_dqd[0] - inertia * qd)                                 # Eq 2.7
    assert zero(eom.ddt_dL_dqd[0] - inertia * qdd)
    assert eom.dL_dq[0] == 0
    (equation,) = eom.equations()                                            # Eq 2.8
    assert equation.rhs == tau and zero(equation.lhs - inertia * qdd)
    ss = symbolic.state_space(eom)                                           # Eq 2.9
    assert list(ss["x"]) == [q, qd]
    assert ss["xdot"][0] == qd and zero(ss["xdot"][1] - tau / inertia)
    assert eom.M.shape == (1, 1) and zero(eom.M[0, 0] - inertia) and eom.C[0, 0] == 0 and eom.g[0] == 0


def test_example1_with_a_number_substituted():
    eom = symbolic.derive("lecture_example1").substitute({"phi": 0})
    l2, m2 = sp.symbols("l2 m2")
    assert "phi" not in eom.params and zero(eom.T - m2 * l2**2 * eom.qd[0] ** 2 / 2)
    assert symbolic.derive("lecture_example1").substitute({"phi": "0.3"}).T.has(sp.cos(sp.Rational(3, 10)))
    with pytest.raises(ParameterError, match="no symbolic parameter 'psi'"):
        symbolic.derive("lecture_example1").substitute({"psi": 0})


# ------------------------------------------------------------------ exact: the damper-spring-mass system


def test_spring_mass_damper_is_eq_2_10_to_2_15():
    """Springs are potential energy (the lecture's 'spring-like effects'), kept apart from gravity;
    the damper is a non-conservative generalised force Q = -b qd."""
    eom = symbolic.derive("spring_mass_damper")
    m, k, b, p = sp.symbols("m k b p")
    (x,), (xd,), (xdd,) = eom.q, eom.qd, eom.qdd
    assert zero(eom.T - m * xd**2 / 2)
    assert eom.V_gravity == 0 and zero(eom.V_spring - k * x**2 / 2) and zero(eom.V - k * x**2 / 2)
    assert zero(eom.Q[0] + b * xd)
    assert zero(eom.tau[0] - (m * xdd + b * xd + k * x))                     # Eq 2.11
    assert eom.g[0] == 0 and zero(eom.K_q[0] - k * x) and zero(eom.B_qd[0] - b * xd)
    ss = symbolic.state_space(eom)                                           # Eq 2.12-2.15
    u = ss["input"]
    assert str(u) == "u1" and zero(ss["tau"] - p * u)
    assert zero_matrix(ss["A"] - sp.Matrix([[0, 1], [-k / m, -b / m]]))
    assert zero_matrix(ss["B"] - sp.Matrix([0, p / m]))


# ------------------------------------------------------------------ exact: Kelly's Pelican


def kelly_pelican_symbolic():
    """Kelly, Santibanez & Loria (2005), ch. 5: M(q), C(q, qd) (Christoffel symbols), g(q), V(q)."""
    m1, m2, l1, lc1, lc2, I1, I2, g = sp.symbols("m1 m2 l1 lc1 lc2 I1 I2 g")
    q1, q2, qd1, qd2 = sp.symbols("q1 q2 qd1 qd2")
    M = sp.Matrix([
        [m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * sp.cos(q2)) + I1 + I2,
         m2 * (lc2**2 + l1 * lc2 * sp.cos(q2)) + I2],
        [m2 * (lc2**2 + l1 * lc2 * sp.cos(q2)) + I2, m2 * lc2**2 + I2],
    ])
    h = m2 * l1 * lc2 * sp.sin(q2)
    C = sp.Matrix([[-h * qd2, -h * (qd1 + qd2)], [h * qd1, 0]])
    G = sp.Matrix([(m1 * lc1 + m2 * l1) * g * sp.sin(q1) + m2 * lc2 * g * sp.sin(q1 + q2),
                   m2 * lc2 * g * sp.sin(q1 + q2)])
    V = -(m1 * lc1 + m2 * l1) * g * sp.cos(q1) - m2 * lc2 * g * sp.cos(q1 + q2)
    return M, C, G, V


def test_pelican_is_kellys_closed_form():
    eom = symbolic.derive("pelican")
    M, C, G, V = kelly_pelican_symbolic()
    assert zero_matrix(eom.M - M) and zero_matrix(eom.C - C) and zero_matrix(eom.g - G) and zero(eom.V - V)
    qd = sp.Matrix(eom.qd)
    assert zero(eom.T - (qd.T * M * qd)[0] / 2)
    assert zero_matrix(eom.tau - (M * sp.Matrix(eom.qdd) + C * qd + G))


def test_simple_closed_forms():
    pend = symbolic.derive("pendulum")
    l, m, g = sp.symbols("l m g")
    assert zero(pend.M[0, 0] - m * l**2) and zero(pend.g[0] - m * g * l * sp.sin(pend.q[0]))
    cart = symbolic.derive("cartesian3")
    m1, m2, m3 = sp.symbols("m1 m2 m3")
    assert zero_matrix(cart.M - sp.diag(m1 + m2 + m3, m2 + m3, m3)) and zero_matrix(cart.C)
    assert zero_matrix(cart.g - sp.Matrix([(m1 + m2 + m3) * g, 0, 0]))
    scara = symbolic.derive("scara")
    m3, m4 = sp.symbols("m3 m4")
    assert zero_matrix(scara.g - sp.Matrix([0, 0, -(m3 + m4) * g, 0]))  # z2 points down (alpha2 = pi)


# ------------------------------------------------------------------ exact identities, every derivable robot


@pytest.mark.parametrize("name", DERIVABLE)
def test_exact_identities(name):
    """Mdot - 2C skew, tau = M qdd + C qd + g + B qd + K q, g = dV_gravity/dq, T = 1/2 qd^T M qd, and M = M^T,
    all exactly (the derivation's canonical form makes expand enough)."""
    eom = symbolic.derive(name)
    qd, qdd = sp.Matrix(eom.qd), sp.Matrix(eom.qdd)
    S = eom.Mdot - 2 * eom.C
    assert (S + S.T).applyfunc(sp.expand).is_zero_matrix
    assert (eom.tau - (eom.M * qdd + eom.C * qd + eom.g + eom.passive)).applyfunc(sp.expand).is_zero_matrix
    assert (eom.g - sp.Matrix([sp.diff(eom.V_gravity, x) for x in eom.q])).applyfunc(sp.expand).is_zero_matrix
    assert sp.expand(eom.T - (qd.T * eom.M * qd)[0] / 2) == 0
    assert (eom.M - eom.M.T).is_zero_matrix
    d = catalogue.get(name)
    assert list(eom.params) == [p.name for p in d.parameters]
    assert all(isinstance(s, sp.Symbol) and str(s) == k for k, s in eom.params.items())
    assert eom.joint_names == dynval.load(name).joint_names


# ------------------------------------------------------------------ numeric: a third implementation


@pytest.mark.parametrize("name", DERIVABLE)
def test_symbolic_engine_passes_validate(name):
    robot = dynval.load(name)
    engine = symbolic.SymbolicDynamics(symbolic.derive(robot))
    report = validate(robot, samples=500, seed=3, candidate=engine)
    assert report.passed, str(report)
    assert report.check("tau").max_rel < 1e-12 and report.check("M").max_rel < 1e-12


def test_parameter_values_reach_the_numeric_engine():
    robot = dynval.load("lecture_example1", phi=0.3, m2=2.5, l2=0.7)
    eom = symbolic.derive(robot)
    assert eom.values["phi"] == 0.3 and eom is not symbolic.derive("lecture_example1")
    engine = symbolic.SymbolicDynamics(eom)
    M = engine.mass_matrix(np.zeros((3, 1)))
    np.testing.assert_allclose(M, np.full((3, 1, 1), 2.5 * 0.7**2 * math.cos(0.3) ** 2), rtol=1e-14, atol=0.0)
    assert validate(robot, samples=50, seed=1, candidate=engine).passed
    by_name = symbolic.SymbolicDynamics(symbolic.derive("lecture_example1", phi=0.3, m2=2.5, l2=0.7))
    np.testing.assert_allclose(by_name.mass_matrix([0.0]), M[0], rtol=0.0, atol=0.0)


def test_engine_semantics_gravity_apart_from_springs_and_damping():
    """gravity()/potential_energy() are gravity only; passive_forces = B qd + K q; both in tau."""
    engine = symbolic.SymbolicDynamics(symbolic.derive("spring_mass_damper"))
    x, xd, xdd = np.array([[0.3], [-2.0]]), np.array([[1.5], [0.25]]), np.array([[0.7], [-0.1]])
    np.testing.assert_allclose(engine.gravity(x), 0.0, rtol=0.0, atol=0.0)
    np.testing.assert_allclose(engine.potential_energy(x), 0.0, rtol=0.0, atol=0.0)
    np.testing.assert_allclose(engine.passive_forces(x, xd), 0.5 * xd + 0.1 * x, rtol=1e-15, atol=0.0)
    np.testing.assert_allclose(engine.inverse_dynamics(x, xd, xdd), 10.0 * xdd + 0.5 * xd + 0.1 * x,
                               rtol=1e-15, atol=0.0)
    np.testing.assert_allclose(engine.nonlinear_effects(x, xd), 0.0, rtol=0.0, atol=1e-15)
    assert engine.kinetic_energy([0.0], [2.0]) == pytest.approx(20.0, rel=1e-15, abs=0.0)


def test_urdf_input_is_exact_and_equals_the_catalogue_route():
    """A URDF file's numbers become exact rationals (its decimal text); the result equals the
    symbolic catalogue model with the same values put in."""
    eom = symbolic.derive(str(URDF_DIR / "pelican.urdf"))
    assert list(eom.params) == ["g"] and eom.values == {"g": 9.81}
    assert not any(e.atoms(sp.Float) for e in eom.M)
    cat = symbolic.derive("pelican")
    values = {cat.params[k]: sp.Rational(repr(v)) for k, v in cat.values.items() if k != "g"}
    assert zero_matrix(eom.M - cat.M.xreplace(values))
    assert zero_matrix(eom.g - cat.g.xreplace(values))


def test_example_robot_data_double_pendulum():
    robot = dynval.load("double_pendulum")
    report = validate(robot, samples=200, seed=0, candidate=symbolic.SymbolicDynamics(symbolic.derive(robot)))
    assert report.passed, str(report)


# ------------------------------------------------------- the engine interface (dynval.engines.interface.Dynamics)


def test_symbolic_engine_implements_the_interface():
    robot = dynval.load("pelican")
    engine = symbolic.SymbolicDynamics(symbolic.derive(robot))
    assert isinstance(engine, Dynamics)
    assert engine.name == "symbolic" and engine.nq == engine.nv == 2 and engine.joint_names == robot.joint_names
    rng = np.random.default_rng(5)
    q, qd, qdd, tau = rng.normal(size=(4, 6, 2))
    t = engine.terms(q, qd, qdd, tau)
    assert list(t) == list(QUANTITIES)
    Cqd = np.einsum("nij,nj->ni", engine.coriolis_matrix(q, qd), qd)
    np.testing.assert_allclose(t["C qd"], Cqd, rtol=1e-15, atol=0.0)
    np.testing.assert_allclose(t["qdd"], engine.forward_dynamics(q, qd, tau), rtol=0.0, atol=0.0)
    np.testing.assert_allclose(t["tau"], robot.pinocchio.inverse_dynamics(q, qd, qdd), rtol=1e-12, atol=1e-12)
    assert set(engine.terms(q, qd, qdd, tau, ("g", "T"))) == {"g", "T"}


def test_validate_labels_the_symbolic_engines_rows_symbolic():
    report = validate("pelican", samples=20, seed=2, candidate=symbolic.SymbolicDynamics("pelican"))
    assert {c.engine for c in report.checks} == {"both", "pinocchio", "symbolic"}
    assert report.check("Mdot - 2C skew", "symbolic").passed
    assert report.check("g = dV/dq (finite diff.)", "symbolic").passed


@pytest.mark.parametrize("name", ["pelican", "scara"])
def test_gravity_jacobian_is_dg_dq(name):
    """The lambdified symbolic Jacobian of g against a central difference of the engine's own g
    and against Pinocchio's analytic computeGeneralizedGravityDerivatives."""
    robot = dynval.load(name)
    engine = symbolic.SymbolicDynamics(symbolic.derive(robot))
    n = robot.nq
    q = np.random.default_rng(17).uniform(-math.pi, math.pi, size=(25, n))
    J = engine.gravity_jacobian(q)
    assert J.shape == (25, n, n)
    h = 1e-5
    fd = np.empty_like(J)
    for l in range(n):
        e = np.zeros(n)
        e[l] = h
        fd[:, :, l] = (engine.gravity(q + e) - engine.gravity(q - e)) / (2 * h)
    np.testing.assert_allclose(J, fd, rtol=1e-7, atol=1e-7)
    np.testing.assert_allclose(J, robot.pinocchio.gravity_jacobian(q), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(engine.gravity_jacobian(q[3]), J[3], rtol=0.0, atol=0.0)
    if name == "pelican":  # not vacuous: g depends on q (scara's g is constant, J = 0 exactly)
        assert np.abs(J).max() > 1.0
    else:
        np.testing.assert_allclose(J, 0.0, rtol=0.0, atol=0.0)


@pytest.mark.parametrize("name", ["pelican", "cartesian3"])
def test_empty_batch_shapes(name):
    """(0, n) in, (0, n, n), (0, n) or (0,) out, also where an expression is a constant (cartesian3)."""
    engine = symbolic.SymbolicDynamics(name)
    n = engine.n
    z = np.zeros((0, n))
    for f in (engine.mass_matrix, engine.gravity_jacobian):
        assert f(z).shape == (0, n, n)
    for f in (engine.coriolis_matrix, engine.mass_matrix_derivative):
        assert f(z, z).shape == (0, n, n)
    assert engine.gravity(z).shape == (0, n)
    for f in (engine.nonlinear_effects, engine.passive_forces):
        assert f(z, z).shape == (0, n)
    assert engine.inverse_dynamics(z, z, z).shape == engine.forward_dynamics(z, z, z).shape == (0, n)
    assert engine.kinetic_energy(z, z).shape == engine.potential_energy(z).shape == (0,)
    t = engine.terms(z, z, z, z)
    assert all(v.shape[0] == 0 and v.ndim == (1 if k in ("T", "V") else 3 if k in ("M", "C", "Mdot") else 2)
               for k, v in t.items()), {k: v.shape for k, v in t.items()}


def _pendulum_with_a_spring():
    robot = dynval.load(str(URDF_DIR / "pendulum.urdf"))
    robot.stiffness = np.array([2.0])
    return robot


@pytest.mark.parametrize("make", [
    lambda: dynval.load("spring_mass_damper"),
    lambda: dynval.load("spring_mass_damper", b=0.7, k=3.25),   # catalogue route, values put in
    lambda: dynval.load("double_pendulum"),                      # URDF route, <dynamics damping="0.05">
    _pendulum_with_a_spring,                                    # URDF route, a spring set on the robot
], ids=["spring_mass_damper", "spring_mass_damper-b-k", "double_pendulum", "pendulum-spring"])
def test_damping_and_stiffness_are_the_robots(make):
    """B and K read off eom.B_qd and eom.K_q equal the robot's (branching_tree, the catalogue's
    other damped robot, has 5 DOF: too large, see test_larger_models_are_refused)."""
    robot = make()
    engine = symbolic.SymbolicDynamics(symbolic.derive(robot))
    assert engine.damping.shape == engine.stiffness.shape == (robot.nv,) and engine.damping.dtype == float
    np.testing.assert_allclose(engine.damping, robot.model.damping, rtol=1e-15, atol=0.0)
    np.testing.assert_allclose(engine.stiffness, robot.stiffness, rtol=1e-15, atol=0.0)
    np.testing.assert_allclose(engine.damping, robot.pinocchio.damping, rtol=1e-15, atol=0.0)
    assert np.any(engine.damping != 0) or np.any(engine.stiffness != 0)


# ------------------------------------------------------------------ derive's inputs (without dynval.robot)


def _robot_like(robot):
    keys = ("name", "urdf_path", "model", "stiffness", "gravity", "params", "joint_names")
    return types.SimpleNamespace(**{k: getattr(robot, k) for k in keys})


def test_derive_takes_names_paths_and_robot_like_objects_alike():
    """An example-robot-data name, a path, a dynval.Robot and any object with its attributes
    reach the same cached derivation (same name, URDF content, springs and gravity)."""
    robot = dynval.load("double_pendulum")
    eom = symbolic.derive("double_pendulum")
    assert symbolic.derive(robot) is eom and symbolic.derive(_robot_like(robot)) is eom
    assert eom.name == "double_pendulum" and eom.values == {"g": 9.81}
    path = URDF_DIR / "pelican.urdf"
    by_path = symbolic.derive(path)
    assert symbolic.derive(str(path)) is by_path and symbolic.derive(dynval.load(str(path))) is by_path
    assert by_path.name == dynval.load(str(path)).name and by_path.source == str(path.resolve())
    like = _robot_like(dynval.load("pelican", m2=3.0))
    assert symbolic.derive(like).values["m2"] == 3.0 and symbolic.derive(like).M is symbolic.derive("pelican").M
    spring = _robot_like(_pendulum_with_a_spring())
    assert symbolic.derive(spring).V_spring == sp.Symbol("q1") ** 2


@pytest.mark.parametrize("args, params, error, message", [
    (("double_pendulum",), {"m2": 1.0}, ParameterError,
     r"^parameters \(m2\) apply to catalogue robots only, not to 'double_pendulum'$"),
    ((str(URDF_DIR / "pelican.urdf"),), {"m2": 1.0, "l1": 2.0}, ParameterError,
     r"^parameters \(m2, l1\) apply to catalogue robots only, not to '.*pelican.urdf'$"),
    (("pelikan",), {}, UnknownRobotError, r"^unknown robot 'pelikan'; did you mean 'pelican'"),
    (("/nonexistent/robot.urdf",), {}, URDFError, "no such URDF file"),
])
def test_derive_refuses_what_dynval_load_refuses_with_its_message(args, params, error, message):
    with pytest.raises(error, match=message):
        dynval.load(*args, **params)
    with pytest.raises(error, match=message):
        symbolic.derive(*args, **params)


def test_derive_refuses_a_floating_base():
    """Symbolic derivation is fixed-base only: a floating zoo name and a floating robot are refused."""
    with pytest.raises(UnsupportedModelError, match="'a1' has a floating base; symbolic derivation handles fixed"):
        symbolic.derive("a1")
    with pytest.raises(UnsupportedModelError, match="fixed bases only"):
        symbolic.derive(dynval.load("pelican", floating_base=True))


# ------------------------------------------------------------------ limits, errors, caching, rendering


@pytest.mark.parametrize("name, n", [("puma560", 6), ("branching_tree", 5)])
def test_larger_models_are_refused(name, n):
    with pytest.raises(UnsupportedModelError, match=rf"^{name}: too large for symbolic derivation \({n} DOF > 4\)$"):
        symbolic.derive(name)
    with pytest.raises(UnsupportedModelError, match="too large for symbolic derivation"):
        symbolic.derive(str(URDF_DIR / f"{name}.urdf"))


def test_bad_input_is_one_line_dynval_error():
    with pytest.raises(DynvalError, match="did you mean 'pelican'"):
        symbolic.derive("pelikan")
    with pytest.raises(ParameterError, match="no parameter 'm9'"):
        symbolic.derive("pelican", m9=1.0)
    with pytest.raises(ParameterError, match="derive\\(robot\\) takes no parameters"):
        symbolic.derive(dynval.load("pelican"), m2=1.0)


def test_derivations_are_cached():
    symbolic.derive("pelican")
    hits = symbolic.cache_info()["catalogue"].hits
    a, b = symbolic.derive("pelican"), symbolic.derive("pelican", m2=3.0)
    assert symbolic.cache_info()["catalogue"].hits == hits + 2
    assert a.M is b.M and b.values["m2"] == 3.0 and a.values["m2"] == 2.0458


def test_cache_clear_forgets_every_derivation():
    """In a process of its own: clearing this one's cache would make every later test derive its robots again
    (anthropomorphic3 alone took 15-20 s under load)."""
    code = ("from dynval import symbolic\n"
            "a = symbolic.derive('pelican'); symbolic.derive('urdf/pendulum.urdf'); symbolic.cache_clear()\n"
            "sizes = [symbolic.cache_info()[k].currsize for k in ('catalogue', 'urdf')]\n"
            "c = symbolic.derive('pelican')\n"
            "print(sizes, c.M is not a.M and c.M == a.M, symbolic.cache_info()['catalogue'].currsize)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         cwd=Path(__file__).resolve().parents[1]).stdout
    assert out.split() == ["[0,", "0]", "True", "1"], out


def test_render_prints_the_lecture_steps():
    text = symbolic.render(symbolic.derive("lecture_example1"))
    for piece in ("Step 1. Kinetic energy (Eq 2.1, 2.4)", "T = l2**2*m2*qd1**2*cos(phi)**2/2",
                  "Step 2. Potential energy (Eq 2.5)", "Step 3. Lagrangian (Eq 2.2, 2.6)",
                  "Step 4. Lagrange's equation (Eq 2.3, 2.7)", "dL/dq1 = 0",
                  "d/dt dL/dqd1 = l2**2*m2*qdd1*cos(phi)**2", "Equations of motion (Eq 2.8)",
                  "l2**2*m2*qdd1*cos(phi)**2 = tau1", "State space (Eq 2.9)", "d/dt qd1 = tau1/(l2**2*m2*cos(phi)**2)"):
        assert piece in text, piece
    tex = symbolic.render(symbolic.derive("lecture_example1"), latex=True)
    assert r"l_{2}^{2} m_{2} \ddot{q}_{1} \cos^{2}{\left(\phi \right)} &= \tau_{1}" in tex
    smd = symbolic.render(symbolic.derive("spring_mass_damper"))
    assert "A = [[0, 1], [-k/m, -b/m]]" in smd and "B = [[0], [p/m]]" in smd and "Q1 = -b*qd1" in smd
    assert "State space" not in symbolic.render(symbolic.derive("pelican"))


def test_import_dynval_does_not_import_sympy():
    code = "import sys, dynval; dynval.load('pendulum'); print('sympy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


def test_catalogue_builds_are_backend_agnostic():
    from dynval.model.catalogue import xmath
    from dynval.model.catalogue.dh import DHRow, dh_to_spec
    from dynval.model.catalogue.urdf_writer import fmt

    assert xmath.cos(0.3) == math.cos(0.3) and xmath.sin(0.3) == math.sin(0.3)
    a, phi = sp.symbols("a phi")
    assert xmath.cos(phi) == sp.cos(phi) and fmt(a) == "a" and fmt(0.5) == "0.5"
    spec = dh_to_spec("t", [DHRow(a=a, alpha=math.pi / 2, d=0.1, mass=sp.Symbol("m"))])
    assert sp.simplify(spec.joints[1].xyz[0] - a) == 0 and spec.links[1].inertial.mass == sp.Symbol("m")
    with pytest.raises(ParameterError, match="alpha, theta and inertia_rpy must be numbers"):
        dh_to_spec("t", [DHRow(a=0.1, alpha=phi, d=0.1)])


def test_spring_on_a_revolute_joint():
    """A torsional spring k on the pendulum's hinge: tau = m l^2 qdd + m g l sin q + k q exactly,
    and the lambdified model agrees with Pinocchio (the spring's 1/2 k q^2 has a bare q)."""
    import numpy as np

    robot = dynval.load(str(Path(__file__).resolve().parents[1] / "urdf" / "pendulum.urdf"))
    robot.stiffness = np.array([2.0])
    eom = symbolic.derive(robot)
    q, qdd, g = eom.q[0], eom.qdd[0], sp.Symbol("g")  # m = l = 1 in urdf/pendulum.urdf
    assert sp.expand(eom.dL_dq[0] - (-g * sp.sin(q) - 2 * q)) == 0
    assert sp.expand(eom.tau[0] - (qdd + g * sp.sin(q) + 2 * q)) == 0
    assert dynval.validate(robot, candidate=symbolic.SymbolicDynamics(eom), samples=50).passed
