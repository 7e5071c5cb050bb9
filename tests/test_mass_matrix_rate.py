"""Pinocchio's Mdot by one RNEA derivative per state (the symmetric part of d tau/d v, with the free-flyer's
twist term) against Mdot by its definition (nv + 1 RNEA derivatives per state), and the validator's
shortcuts (eigenvalues once per chunk, g = dV/dq on a subset) against what they replace."""

import numpy as np
import pinocchio as pin
import pytest

import dynval
from dynval.checks.validate import FD_SAMPLES, sample_states, validate
from dynval.engines.pinocchio import PinocchioDynamics, rnea_velocity_derivative


def definition_mass_matrix_rate(model, data, q, v):
    """Mdot of one state by its definition: column j of sum_l dM/dq_l v_l is (d rnea/dq at a = e_j, v = 0
    minus at a = 0) v (the route the adapter used before, nv + 1 calls)."""
    zero = np.zeros(model.nv)
    base = pin.computeRNEADerivatives(model, data, q, zero, zero)[0].copy()
    return np.array([(pin.computeRNEADerivatives(model, data, q, zero, e)[0] - base) @ v
                     for e in np.eye(model.nv)]).T


def in_pinocchios_coordinates(name):
    """(robot, an adapter whose coordinates are Pinocchio's own, ``joints="all"`` without mimic, and 12 sampled
    states in them): with no continuous joint, dynval's q and qd are Pinocchio's q and v."""
    robot = dynval.load(name)
    P = PinocchioDynamics(robot, "all", mimic=False)
    assert P.model.nq == P.nq and P.model.nv == P.nv  # no (cos, sin) pair: the same coordinates
    s = sample_states(robot, 12, seed=3)
    nb = 7 if robot.floating_base else 0  # dynval's coordinates of the whole tree from the sampled ones
    rng = np.random.default_rng(3)
    q = np.concatenate([s.q[:, :nb], rng.uniform(-1.0, 1.0, (12, P.nq - nb))], axis=1)
    return robot, P, q, rng.uniform(-2.0, 2.0, (12, P.nv))


# fixed bases, free-flyers (solo12, a1, talos: the twist term), a prismatic gripper (panda without mimic)
@pytest.mark.parametrize("name", ["ur5", "solo12", "a1", "panda", "talos"])
def test_one_rnea_derivative_gives_the_definitions_mdot(name):
    robot, P, q, qd = in_pinocchios_coordinates(name)
    new = P.mass_matrix_derivative(q, qd)
    old = np.array([definition_mass_matrix_rate(P.model, P.data, *state) for state in zip(q, qd)])
    scale = np.abs(old).max()
    assert scale > 1e-3  # a real Mdot, not zeros
    assert np.abs(new - old).max() <= 1e-12 * scale


@pytest.mark.parametrize("name", ["panda", "double_pendulum_continuous", "talos_full"])
def test_the_adapters_mdot_in_dynvals_coordinates_is_the_rate_of_its_mass_matrix(name):
    """Mimic joints (projected), continuous joints ((cos, sin) in q), a model pin 4.1 cannot build with mimic:
    Mdot against a central difference of M along q (+) qd t (step 1e-6 s: rounding ~1e-10, truncation ~1e-12)."""
    robot = dynval.load(name)
    P = robot.pinocchio
    s = sample_states(robot, 6, seed=2)
    h = 1e-6
    fd = (P.mass_matrix(P.integrate(s.q, h * s.qd)) - P.mass_matrix(P.integrate(s.q, -h * s.qd))) / (2 * h)
    Mdot = P.mass_matrix_derivative(s.q, s.qd)
    assert np.abs(Mdot).max() > 1e-3
    assert np.abs(Mdot - fd).max() <= 1e-7 * np.abs(Mdot).max()


def test_the_twist_term_is_needed_on_a_free_flyer():
    """Without the free-flyer's ad(v) term the symmetric part of d tau/d v is the chart's Mdot, not Pinocchio's."""
    robot, P, q, qd = in_pinocchios_coordinates("solo12")
    D = rnea_velocity_derivative(P.model, P.data, q[0], qd[0])
    exact = definition_mass_matrix_rate(P.model, P.data, q[0], qd[0])
    assert np.abs(P.mass_matrix_derivative(q[0], qd[0]) - exact).max() <= 1e-12 * np.abs(exact).max()
    assert np.abs(0.5 * (D + D.T) - exact).max() > 1e-3 * np.abs(exact).max()


class GravityOffByOnePercent:
    """The Lagrangian engine with g 1 % too large at every state (V unchanged): only g = dV/dq and g can see it."""

    def __init__(self, engine):
        self.engine, self.name = engine, engine.name

    def __getattr__(self, attr):
        return getattr(self.engine, attr)

    def terms(self, q, qd, qdd, tau, quantities):
        out = self.engine.terms(q, qd, qdd, tau, quantities=quantities)
        if "g" in out:
            out["g"] = 1.01 * out["g"]
        return out


def test_the_finite_difference_gravity_row_runs_on_a_subset_and_still_fails_a_wrong_g():
    """g = dV/dq runs on the first FD_SAMPLES random states and the named poses (nan ratio elsewhere), and a g
    that does not match V fails it there."""
    robot = dynval.load("pelican")
    samples = FD_SAMPLES + 50
    fine = validate(robot, samples=samples)
    row = fine.check("g = dV/dq (finite diff.)", "lagrangian")
    ran = ~np.isnan(row.ratios)
    assert row.passed and ran.sum() == FD_SAMPLES + len(robot.poses) > 0
    assert ran[:FD_SAMPLES].all() and not ran[FD_SAMPLES:samples].any() and ran[samples:].all()
    assert "on the first 100 random samples and the named poses" in row.note
    bad = validate(robot, samples=samples, candidate=GravityOffByOnePercent(robot.lagrangian))
    assert not bad.check("g = dV/dq (finite diff.)", "lagrangian").passed
    assert bad.check("g = dV/dq (finite diff.)", "pinocchio").passed


def test_the_eigenvalues_of_each_engines_mass_matrix_are_computed_once_per_chunk(monkeypatch):
    """singular, the qdd widening and the positive-definite row read one eigvalsh of the reference's M (it was
    four), the candidate's row one of its own; the rows are those of eigvalsh computed for each."""
    robot = dynval.load("ur5")
    calls = []
    eigvalsh = np.linalg.eigvalsh

    def counted(a, *args, **kw):
        if np.ndim(a) == 3 and a.shape[1:] == (robot.nv, robot.nv):
            calls.append(len(a))
        return eigvalsh(a, *args, **kw)

    monkeypatch.setattr(np.linalg, "eigvalsh", counted)
    report = validate(robot, samples=40)
    assert calls.count(40 + len(robot.poses)) == 2  # (lint reads its own few)
    monkeypatch.setattr(np.linalg, "eigvalsh", eigvalsh)
    s = sample_states(robot, 40)
    for engine in (robot.pinocchio, robot.lagrangian):
        eig = eigvalsh(engine.mass_matrix(s.q))
        row = report.check("M positive definite", engine.name)
        assert row.passed and f"smallest eigenvalue {eig[:, 0].min():.3g}" in row.note
