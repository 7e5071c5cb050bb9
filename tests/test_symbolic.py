"""The symbolic derivation (dynval.symbolic): the lecture's four steps in SymPy.

Exact tests compare against formulas written here from the books (lecture notes Example 1,
Eq 2.4-2.9 and Eq 2.10-2.15; Kelly, Santibanez & Loria ch. 5 for the Pelican) with
``sympy.simplify(a - b) == 0``. Numeric tests run the lambdified model through
dynval.validate against Pinocchio. Each robot is derived once (derive caches).
"""

import ast
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import dynval
from dynval import catalogue, symbolic
from dynval.errors import DynvalError, ParameterError, UnsupportedModelError
from dynval.validate import validate

SRC = Path(__file__).resolve().parents[1] / "src" / "dynval"
URDF_DIR = Path(__file__).resolve().parents[1] / "urdf"
DERIVABLE = ["lecture_example1", "spring_mass_damper", "pendulum", "pelican", "cartesian3", "anthropomorphic3", "scara"]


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
    assert zero(eom.L - (m2 / 2 * l2**2 * sp.cos(phi) ** 2 * qd**2 - m1 * l1 * g - m2 * (l1 + l2 * sp.sin(phi)) * g))  # Eq 2.6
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
        [m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * sp.cos(q2)) + I1 + I2, m2 * (lc2**2 + l1 * lc2 * sp.cos(q2)) + I2],
        [m2 * (lc2**2 + l1 * lc2 * sp.cos(q2)) + I2, m2 * lc2**2 + I2],
    ])
    h = m2 * l1 * lc2 * sp.sin(q2)
    C = sp.Matrix([[-h * qd2, -h * (qd1 + qd2)], [h * qd1, 0]])
    G = sp.Matrix([(m1 * lc1 + m2 * l1) * g * sp.sin(q1) + m2 * lc2 * g * sp.sin(q1 + q2), m2 * lc2 * g * sp.sin(q1 + q2)])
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
    np.testing.assert_allclose(engine.inverse_dynamics(x, xd, xdd), 10.0 * xdd + 0.5 * xd + 0.1 * x, rtol=1e-15, atol=0.0)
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
    hits = symbolic._derive_catalogue.cache_info().hits
    a, b = symbolic.derive("pelican"), symbolic.derive("pelican", m2=3.0)
    assert symbolic._derive_catalogue.cache_info().hits == hits + 2
    assert a.M is b.M and b.values["m2"] == 3.0 and a.values["m2"] == 2.0458


def test_render_prints_the_lecture_steps():
    text = symbolic.render(symbolic.derive("lecture_example1"))
    for piece in ("Step 1. Kinetic energy (Eq 2.1, 2.4)", "T = l2**2*m2*qd1**2*cos(phi)**2/2",
                  "Step 2. Potential energy (Eq 2.5)", "Step 3. Lagrangian (Eq 2.2, 2.6)",
                  "Step 4. Lagrange's equation (Eq 2.3, 2.7)", "dL/dq1 = 0",
                  "d/dt dL/dqd1 = l2**2*m2*qdd1*cos(phi)**2", "Equations of motion (Eq 2.8)",
                  "l2**2*m2*qdd1*cos(phi)**2 = tau1", "State space (Eq 2.9)", "d/dt qd1 = tau1/(l2**2*m2*cos(phi)**2)"):
        assert piece in text, piece
    tex = symbolic.render(symbolic.derive("lecture_example1"), latex=True)
    assert r"l_{2}^{2} m_{2} \ddot{q}_{1} \cos^{2}{\left(\phi \right)} = \tau_{1}" in tex
    smd = symbolic.render(symbolic.derive("spring_mass_damper"))
    assert "A = [[0, 1], [-k/m, -b/m]]" in smd and "B = [[0], [p/m]]" in smd and "Q1 = -b*qd1" in smd
    assert "State space" not in symbolic.render(symbolic.derive("pelican"))


def test_import_dynval_does_not_import_sympy():
    code = "import sys, dynval; dynval.load('pendulum'); print('sympy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


def _imports(path: Path) -> set:
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = "." * node.level + (node.module or "")
            names |= {base} | {f"{base}.{a.name}" if node.module else f"{base}{a.name}" for a in node.names}
    return names


def test_only_the_backend_imports_pinocchio_and_symbolic_is_independent():
    for path in SRC.rglob("*.py"):
        if path.name != "pinocchio_backend.py":
            assert not any(n.split(".")[0] == "pinocchio" for n in _imports(path)), path
    used = _imports(SRC / "lagrange" / "symbolic.py")
    numeric = {".coriolis", ".dynamics", ".energy", ".gravity", ".kinematics", ".mass_matrix"}
    assert not any(n in numeric or n.startswith(tuple(numeric)) or "LagrangianDynamics" in n for n in used), used


def test_catalogue_builds_are_backend_agnostic():
    from dynval.catalogue import xmath
    from dynval.catalogue.dh import DHRow, dh_to_spec
    from dynval.catalogue.urdf_writer import fmt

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
