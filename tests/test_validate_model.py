"""dynval.validate_model: a hand-derived M, C, g, tau checked against Pinocchio.

The correct model is Kelly, Santibanez & Loria's closed form of the Pelican (ch. 5),
written out once in tests/references.py; the mistakes are the ones people make (pitfalls.md: a public
Pelican implementation has c21 using qd2 instead of qd1).
"""

import math

import numpy as np
import pytest

import dynval
from dynval import tolerances
from dynval.checks.report import Report
from dynval.checks.validate import validate
from dynval.engines import symbolic
from dynval.errors import DynvalError, ParameterError
from references import kelly_pelican

P = dynval.load("pelican").params
m2, l1, lc2 = P["m2"], P["l1"], P["lc2"]


def M(q):
    return kelly_pelican(P, q, np.zeros(2))[0]


def C(q, qd):
    return kelly_pelican(P, q, qd)[1]


def g(q):
    return kelly_pelican(P, q, np.zeros(2))[2]


def C_c21_wrong_velocity(q, qd):
    """The published mistake: c21 = h qd2 instead of h qd1."""
    Cq = C(q, qd)
    Cq[1, 0] = m2 * l1 * lc2 * math.sin(q[1]) * qd[1]
    return Cq


def C_not_christoffel(q, qd):
    """Right C qd, but not from Christoffel symbols: Mdot - 2C is not skew."""
    h = m2 * l1 * lc2 * math.sin(q[1])
    return np.array([[-2 * h * qd[1], -h * qd[1]], [h * qd[0], 0.0]])


def tau(q, qd, qdd):
    return M(q) @ qdd + C(q, qd) @ qd + g(q)


def test_kellys_closed_form_passes():
    report = validate_model_pelican(M=M, C=C, g=g, tau=tau)
    assert isinstance(report, Report) and report.passed, str(report)
    assert [(c.quantity, c.engine) for c in report.checks] == [
        ("M", VS), ("C qd", VS), ("g", VS), ("tau", VS), ("C", VS),
        ("M symmetric", "model"), ("M positive definite", "model"), ("Mdot - 2C skew", "model")]
    assert report.check("M").max_rel < 1e-14 and report.check("tau").max_rel < 1e-14
    skew = report.check("Mdot - 2C skew", "model")
    assert f"step {tolerances.MODEL_MDOT_STEP:g} s" in skew.note and skew.max_abs < 1e-9


#: the engine label of the model-against-Pinocchio rows: what was compared, not "both"
VS = "model vs pinocchio"


def validate_model_pelican(**functions):
    return dynval.validate_model("pelican", samples=300, seed=0, **functions)


def test_c21_with_the_wrong_velocity_is_caught():
    report = validate_model_pelican(M=M, C=C_c21_wrong_velocity, g=g)
    assert not report.passed
    failed = {(c.quantity, c.engine) for c in report.failures}
    assert failed == {("C qd", VS), ("C", VS), ("Mdot - 2C skew", "model")}
    assert report.check("C").worst_entry == "q2, q1"  # the wrong entry, by joint names
    assert report.check("M").passed and report.check("g").passed
    # with C alone, the skew test uses Pinocchio's Mdot
    alone = validate_model_pelican(C=C_c21_wrong_velocity)
    skew = alone.check("Mdot - 2C skew", "model")
    assert not skew.passed and "from Pinocchio" in skew.note


def test_a_right_c_qd_from_a_wrong_c_fails_only_the_skew_test():
    report = validate_model_pelican(M=M, C=C_not_christoffel)
    assert report.check("C qd").passed
    assert not report.check("Mdot - 2C skew", "model").passed and not report.check("C").passed


def test_a_different_but_valid_c_passes():
    """C is not unique: adding X with X qd = 0 and X + X^T = 0 keeps C qd and Mdot = C + C^T.
    For 2 DOF no such X exists (X = [[0, w], [-w, 0]], X qd = 0 forces w = 0); for 3 DOF,
    X = [qd]x (the cross-product matrix, X qd = qd x qd = 0) is one."""
    robot = dynval.load("anthropomorphic3")
    engine = robot.lagrangian  # the candidate's M and C (Pinocchio is the reference validate_model compares with)

    def C_other(q, qd):
        cross = np.array([[0.0, -qd[2], qd[1]], [qd[2], 0.0, -qd[0]], [-qd[1], qd[0], 0.0]])
        return engine.coriolis_matrix(q, qd) + 0.7 * cross

    report = dynval.validate_model(robot, samples=200, seed=0, M=engine.mass_matrix, C=C_other)
    assert report.passed, str(report)
    assert report.check("C").max_abs > 0.1 and "both satisfy Mdot = C + C^T and agree on C qd" in report.check("C").note


def test_gravity_with_the_wrong_sign_is_caught_and_named():
    report = validate_model_pelican(g=lambda q: -g(q))
    assert not report.check("g").passed and report.check("g").max_rel > 0.5


def test_tau_includes_damping_and_springs():
    """tau is the full inverse dynamics: m xdd + b xd + k x for the damper-spring-mass system."""
    good = dynval.validate_model("spring_mass_damper", samples=100, seed=0,
                                 tau=lambda x, xd, xdd: 10.0 * xdd + 0.5 * xd + 0.1 * x, M=lambda x: np.array([[10.0]]))
    assert good.passed, str(good)
    bad = dynval.validate_model("spring_mass_damper", samples=100, seed=0, tau=lambda x, xd, xdd: 10.0 * xdd)
    assert not bad.check("tau").passed


def test_same_samples_as_validate():
    report = dynval.validate_model("pelican", samples=40, seed=7, g=g)
    assert report.samples == validate("pelican", samples=40, seed=7).samples
    assert report.n_samples == 40 and report.seed == 7


def test_the_symbolic_model_checks_out_as_a_user_model():
    """The derived closed form, lambdified by hand into per-configuration functions (the SCARA: 4 DOF, a
    prismatic quill; anthropomorphic3's derivation is the slow tests')."""
    robot = dynval.load("scara")
    engine = symbolic.SymbolicDynamics(symbolic.derive(robot))
    report = dynval.validate_model(robot, samples=200, seed=0, M=engine.mass_matrix, C=engine.coriolis_matrix,
                                   g=engine.gravity, tau=engine.inverse_dynamics)
    assert report.passed, str(report)


@pytest.mark.parametrize("kwargs, error, message", [
    ({}, ParameterError, "at least one of M, C, g, tau"),
    ({"M": np.eye(2)}, ParameterError, r"M must be a callable M\(q\), got ndarray"),
    ({"M": lambda q: np.eye(3)}, DynvalError, r"M\(q\) returned shape \(3, 3\); expected \(2, 2\)"),
    ({"g": lambda q: [1.0, 2.0, 3.0]}, DynvalError, r"g\(q\) returned shape \(3,\); expected \(2,\)"),
    ({"C": lambda q, qd: 1 / 0}, DynvalError, r"C\(q, qd\) raised ZeroDivisionError: division by zero \(sample 0\)"),
    ({"tau": lambda q: q}, DynvalError, r"tau\(q, qd, qdd\) raised TypeError"),
    ({"g": lambda q: np.array([np.nan, 0.0])}, DynvalError, r"g\(q\) returned NaN or inf"),
    ({"M": lambda q: "heavy"}, DynvalError, r"M\(q\) returned str, not a numeric array"),
], ids=["no-function", "M-not-callable", "M-wrong-shape", "g-wrong-shape", "C-raises", "tau-wrong-arguments",
        "g-returns-nan", "M-returns-str"])
def test_bad_functions_give_one_line_errors_naming_them(kwargs, error, message):
    with pytest.raises(error, match=message) as info:
        dynval.validate_model("pelican", samples=5, seed=0, **kwargs)
    assert "\n" not in str(info.value)


def test_a_failure_carries_its_worst_sample_state():
    """The worst sample's q, qd, qdd, tau are in the report (text, Markdown, JSON): the failure reproduces from
    them alone, without dynval's internals."""
    import json

    from dynval.checks import report as rep

    report = validate_model_pelican(M=M, C=C_c21_wrong_velocity, g=g)
    row = report.check("C qd")
    state = row.worst_state
    assert set(state) == {"q", "qd", "qdd", "tau"}
    q, qd = np.array(state["q"]), np.array(state["qd"])
    reference = dynval.load("pelican").pinocchio.coriolis_matrix(q, qd) @ qd
    assert np.abs(C_c21_wrong_velocity(q, qd) @ qd - reference).max() == pytest.approx(row.max_abs, rel=1e-12)
    text = rep.to_text(report)
    assert f"worst sample of C qd [{VS}] ({report.samples[row.worst_sample]}): q = [" in text
    assert f"worst sample of C qd [{VS}]" in rep.to_markdown([report])
    assert json.loads(rep.to_json([report]))["robots"][0]["checks"][1]["worst_state"]["q"] == state["q"]
