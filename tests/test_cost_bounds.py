"""Bounded cost of the experiments (issue 20, items 3, 4, 19): step, simulate and equations estimate their cost
before they start and refuse in one line what would run for hours or fill the memory; the integrator itself has
a hard wall (RHS evaluations, wall-clock seconds) that no input passes; simulate's default moves; the check
figure draws every row and the step figure's legend covers no curve."""

import math

import numpy as np
import pytest

import dynval
from dynval.app.cli import main
from dynval.errors import DynvalError, ParameterError
from dynval.foundation import inputs
from dynval.foundation.inputs import exact_number
from dynval.sim import simulation
from dynval.sim.simulation import Budget, default_q0, estimate_evaluations, integrate, simulate
from dynval.sim.statespace import fastest_rate, linearize
from dynval.sim.step_response import step_response
from references import time_limit


def _cli(capsys, *argv) -> tuple[int, str]:
    """Run the CLI in process; (exit code, stderr), with a hang guard."""
    with time_limit(60):
        code = main(list(argv))
    return code, capsys.readouterr().err


def _never_integrate(monkeypatch):
    """Any integration after this fails the test: a refusal must come before the work."""
    def boom(*_args, **_kw):
        raise AssertionError("integrated before refusing")

    monkeypatch.setattr(simulation, "solve_ivp", boom)


# --------------------------------------------------------------------------- item 4: the estimate, before the start
@pytest.mark.parametrize("argv, named", [
    (("step", "pelican", "--t-end", "1e5"), "t_end = 100000 s at the fastest rate 6.67 1/s (the linearisation at q0)"),
    (("simulate", "pelican", "--qd0", "1e10", "0"), "the fastest rate 1e+10 1/s (qd0 of joint q1)"),
    (("simulate", "pelican", "--t-end", "1e5"), "t_end = 100000 s"),
    (("simulate", "pelican", "--tau", "1e300", "0"), "(tau: the initial acceleration"),
])
def test_cli_refuses_hours_of_integration(capsys, monkeypatch, argv, named):
    """The issue's commands ran for hours; each is refused in one line, exit 2, naming the option, the
    estimate and the bound, before any integration."""
    _never_integrate(monkeypatch)
    code, err = _cli(capsys, *argv)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert named in err and "RHS evaluations" in err and "MAX_RHS_EVALUATIONS" in err and "at most t_end = " in err


def test_refusal_estimate_is_the_rate_times_the_horizon(monkeypatch):
    """The numbers of the refusal: pelican at rest has linear modes of 6.67 rad/s (|eig A|, as linearize
    gives); 4 integrations (2 engines x 2 inputs) of 1e5 s at 78 RHS evaluations per radian are 2.1e8, and
    the longest horizon within 1e6 evaluations is 1e5 * 1e6 / 2.1e8 = 481 s."""
    _never_integrate(monkeypatch)
    robot = dynval.load("pelican")
    lam = np.abs(np.linalg.eigvals(linearize(robot).A)).max()
    per = estimate_evaluations(lam, 1e5, 1e-10)
    assert per == pytest.approx(inputs.RHS_PER_RADIAN * lam * 1e5, rel=1e-12)
    with pytest.raises(ParameterError) as e:
        step_response(robot, 1e5)
    assert f"~{4 * per:.2g} solver RHS evaluations over 4 integrations" in str(e.value)
    assert f"at most t_end = {1e5 * inputs.MAX_RHS_EVALUATIONS / (4 * per):.3g} s" in str(e.value)


def test_estimate_follows_the_solver():
    """estimate_evaluations against solve_ivp's own count (DOP853, rtol 1e-10): the pendulum from 0.5 rad for
    10 s (1745 RHS evaluations, measured) and pelican from (0.5, 0.5) for 5 s (2870) are within a factor 2."""
    for name, q0, t_end in (("pendulum", [0.5], 10.0), ("pelican", [0.5, 0.5], 5.0)):
        robot = dynval.load(name)
        sim = simulate(robot, q0=q0, t_end=t_end, engines=("pinocchio",), points=11)
        rate, source = fastest_rate(robot, q0, np.zeros(robot.nv), np.zeros(robot.nv))
        assert source == "the linearisation at q0"
        ratio = sim.trajectories["pinocchio"].nfev / estimate_evaluations(rate, t_end, sim.rtol)
        assert 0.5 < ratio < 2.0, (name, ratio)


def test_fastest_rate_names_its_source():
    """Each source of the rate, with its closed-form value on the pendulum (m = l = 1: M = 1, g = 9.81 sin q)."""
    pend = dynval.load("pendulum")
    rate, source = fastest_rate(pend, [0.0], [0.0], [0.0])
    assert rate == pytest.approx(math.sqrt(9.81), rel=1e-9) and source == "the linearisation at q0"
    rate, source = fastest_rate(pend, [0.0], [-50.0], [0.0])
    assert rate == 50.0 and source == "qd0 of joint hinge"
    rate, source = fastest_rate(pend, [0.0], [0.0], [400.0])
    assert rate == pytest.approx(20.0, rel=1e-9) and source.startswith("tau: the initial acceleration 400")


def test_estimate_refuses_by_wall_clock(monkeypatch):
    """A horizon within the RHS count but longer than MAX_SOLVE_SECONDS at this machine's speed is refused too."""
    _never_integrate(monkeypatch)
    monkeypatch.setattr(inputs, "MAX_SOLVE_SECONDS", 1e-9)
    with pytest.raises(ParameterError, match=r"s of wall-clock time at this machine's speed\), more than dynval's "
                                             r"bound of 1e-09 s \(MAX_SOLVE_SECONDS\)"):
        simulate(dynval.load("pendulum"), t_end=1.0, engines=("pinocchio",))


# --------------------------------------------------------------------------- item 4: the hard wall, inside the RHS
def test_hard_wall_stops_a_motion_that_speeds_up(monkeypatch):
    """A constant tau of 100 N m spins the pendulum up (qd grows ~95 rad/s per s): the estimate from the start
    (rate sqrt(95) 1/s) passes a bound set 20 % above it, and the RHS count stops the integration at the bound,
    in one line saying where."""
    pend = dynval.load("pendulum")
    rate, _ = fastest_rate(pend, [0.5], [0.0], [100.0])
    bound = int(1.2 * estimate_evaluations(rate, 2.0, 1e-10))
    monkeypatch.setattr(inputs, "MAX_RHS_EVALUATIONS", bound)
    with time_limit(60), pytest.raises(DynvalError) as e:
        simulate(pend, q0=[0.5], tau=[100.0], t_end=2.0, engines=("pinocchio",))
    text = str(e.value)
    assert "integration with the pinocchio engine stopped at t = " in text and "of t_end = 2 s" in text
    assert f"more than {bound:.3g} right-hand-side evaluations, dynval's bound (MAX_RHS_EVALUATIONS)" in text
    assert 0.0 < float(text.split("stopped at t = ")[1].split()[0]) < 2.0
    assert "\n" not in text


def test_hard_wall_on_wall_clock_time():
    """The wall-clock budget is checked in every RHS evaluation: a budget already spent stops at the first."""
    budget = Budget()
    budget.max_seconds = 0.0
    t = np.linspace(0.0, 1.0, 11)
    with pytest.raises(DynvalError, match=r"stopped at t = 0 s of t_end = 1 s: more than 0 s of wall-clock time, "
                                          r"dynval's bound \(MAX_SOLVE_SECONDS\)"):
        integrate(dynval.load("pendulum"), "pinocchio", np.array([0.5, 0.0]), np.zeros(1), t, 1e-10, 1e-12,
                  budget=budget)
    assert budget.evaluations == 1


def test_integration_failure_is_still_one_line():
    """Below the estimate, an integrator that gives up (tau = 1e300) is a one-line DynvalError, not an IndexError."""
    t = np.linspace(0.0, 1.0, 11)
    with pytest.raises(DynvalError, match="integration with the pinocchio engine failed"):
        integrate(dynval.load("pelican"), "pinocchio", np.array([0.6, -0.4, 0.0, 0.0]), np.array([1e300, 0.0]), t,
                  1e-10, 1e-12)


# --------------------------------------------------------------------------- item 3: output memory
@pytest.mark.parametrize("points", [10**9, 2**63, 10**30])
def test_points_beyond_the_memory_bound_are_refused(monkeypatch, points):
    """simulate(points=1e9) grew until the kernel killed it: the samples' bytes are estimated first and
    refused in one line naming points; step_response alike."""
    _never_integrate(monkeypatch)
    pend = dynval.load("pendulum")
    with time_limit(20):
        with pytest.raises(ParameterError, match=rf"^points = {points} needs ~.* bytes for its samples \(6 float64 "
                                                 r"values each\), more than dynval's bound of 5.4e\+08 bytes"):
            simulate(pend, points=points)  # 2 engines x (2n + 1) = 6 values per sample
        with pytest.raises(ParameterError, match=rf"^points = {points} needs .*\(8 float64 values each\)"):
            step_response(pend, points=points)  # (2 + 2 engines) x 2n x n = 8


def test_points_bound_is_exact():
    """The largest number of points within MAX_OUTPUT_BYTES passes, one more does not."""
    most = inputs.MAX_OUTPUT_BYTES // (8 * 6)
    assert inputs.check_points(most, values_per_point=6) == most
    with pytest.raises(ParameterError, match=f"at most {most} points"):
        inputs.check_points(most + 1, values_per_point=6)


# --------------------------------------------------------------------------- item 4: exact numbers in equations
@pytest.fixture(scope="module")
def pelican_eom():
    from dynval.engines import symbolic

    return symbolic.derive("pelican")


@pytest.mark.parametrize("text, message", [
    ("1e-99999", "is not zero but reads as 0.0 in float64"),
    ("1e-400", "is not zero but reads as 0.0 in float64"),
    ("-2e-324", "is not zero but reads as 0.0 in float64"),
    ("1e99999", "is beyond float64's range"),
    ("1e400", "is beyond float64's range"),
    ("1e300/1e-300", "is beyond float64's range"),
    ("0." + "1" * 500, "has 500 digits as an exact fraction"),
    ("1" * 5000, "is beyond float64's range"),
    ("1/0", "divides by zero"),
    ("nan", "must be finite"),
    ("1/2/3", "must be a number"),
])
def test_substitute_refuses_numbers_float64_cannot_hold(pelican_eom, text, message):
    """A value that reads as 0.0 became a 100 000-digit rational (hours of printing); every text whose exact
    value float64 cannot hold, or that has more than MAX_EXACT_DIGITS digits, is one line naming the
    parameter, decided on the digits and the exponent."""
    with time_limit(10), pytest.raises(ParameterError, match=f"parameter 'm2'.*{message.replace('(', '.')}"):
        pelican_eom.substitute({"m2": text})


def test_substitute_keeps_every_float64_exactly(pelican_eom):
    """The extremes float64 holds go in exactly: the smallest subnormal, a 17-digit value, the largest."""
    for text in ("4.9e-324", "1.2345678901234567e-320", "1.7976931348623157e308", "3/10"):
        value = exact_number(text, "m2")
        assert float(value) != 0.0 and math.isfinite(float(value))
        eom = pelican_eom.substitute({"m2": text})
        assert "m2" not in eom.params
    assert exact_number("0.3", "x").denominator == 10 and exact_number("1e-300", "x").denominator == 10**300


def test_cli_equations_refuses_the_issue_value(capsys):
    code, err = _cli(capsys, "equations", "pelican", "--set", "m2=1e-99999")
    assert code == 2 and err.strip() == ("dynval: error: parameter 'm2' = '1e-99999' is not zero but reads as 0.0 "
                                         "in float64 (whose smallest is 4.9e-324)")


# --------------------------------------------------------------------------- item 19: figures and the default
def test_simulate_default_moves():
    """By default simulate started at rest in equilibrium (pelican hangs still: flat lines); the default q0 is
    0.5 rad per revolute joint, and the pendulum then swings from +0.5 to -0.5 rad (energy conserved)."""
    pend = dynval.load("pendulum")
    np.testing.assert_array_equal(default_q0(pend), [0.5])
    sim = simulate(pend, t_end=2.5, engines=("pinocchio",), points=251)
    q = sim.trajectories["pinocchio"].q[:, 0]
    assert sim.q0.tolist() == [0.5] and q[0] == 0.5
    assert q.min() == pytest.approx(-0.5, abs=2e-3)  # a period of 2.1 s at 0.5 rad: the far turning point
    np.testing.assert_array_equal(default_q0(dynval.load("pelican")), [0.5, 0.5])


def test_default_q0_of_prismatic_joints():
    """0.1 m, or 10 % of the travel when that is less, within the limits."""
    smd = dynval.load("spring_mass_damper")
    assert default_q0(smd).tolist() == [0.1]


def _report(passed_pd=True):
    from dynval.checks.report import Check, Report

    checks = [Check("M", "both", 1e-12, 1e-12, 1e-9, 1e-9, True, 0, ratios=np.array([1e-3, 1e-4])),
              Check("M positive definite", "pinocchio", 0.0, 0.0, 0.0, 0.0, passed_pd, 0, "",
                    "smallest eigenvalue 0.0109, ratio to largest 0.0302")]
    return Report("r", ("q1",), 2, 0, ["s0", "s1"], checks)


def test_check_figure_draws_the_positive_definite_rows(tmp_path):
    """plot_check's one-robot figure left out the rows without per-sample ratios ("M positive definite"): now
    each has its row, with its verdict and note (red when it fails)."""
    from dynval.app import plots

    fig = plots.plot_check([_report()], tmp_path / "one.png")
    ax = fig.axes[0]
    assert [t.get_text() for t in ax.get_yticklabels()] == ["M", "M positive definite [pinocchio]"]
    texts = [t.get_text() for t in ax.texts]
    assert texts == ["pass: smallest eigenvalue 0.0109, ratio to largest 0.0302 (no per-sample ratio)"]
    fig = plots.plot_check([_report(passed_pd=False)], tmp_path / "fail.png")
    (text,) = fig.axes[0].texts
    assert text.get_text().startswith("FAIL: smallest eigenvalue") and text.get_color() == "tab:red"


def test_step_legend_covers_no_panel(tmp_path):
    """The legend sat inside the first panel, over its curves: it is the figure's, below every panel."""
    from dynval.app import plots

    for name in ("spring_mass_damper", "pelican"):
        r = step_response(dynval.load(name), engines=(), points=201)
        fig = plots.plot_step(r, tmp_path / f"{name}.png")
        assert all(ax.get_legend() is None for ax in fig.axes) and len(fig.legends) == 1
        renderer = fig.canvas.get_renderer()
        box = fig.legends[0].get_window_extent(renderer)
        for ax in fig.axes:
            assert not box.overlaps(ax.get_window_extent(renderer)), name
        labels = [t.get_text() for t in fig.legends[0].get_texts()]
        assert labels[0] == "linear model (pinocchio), scipy.signal.step" and "peak" in labels


def test_velocity_that_overflows_is_refused_before_the_start(monkeypatch):
    """qd0 = 1e308 overflows the initial acceleration: the rate is inf and no horizon is within the bound."""
    _never_integrate(monkeypatch)
    with pytest.raises(ParameterError, match=r"the fastest rate inf 1/s \(qd0 or tau: the initial acceleration "
                                             r"overflows float64\) .*: no horizon is within it, or a smaller qd0"):
        simulate(dynval.load("pelican"), qd0=[1e308, 0.0])


def test_total_energy_at_a_huge_angle_is_finite():
    """A joint without a spring adds nothing to E at q = 1e300 (it added 0 x inf = nan): pelican's E there is
    T + V with cos(1e300), finite."""
    from dynval.sim.statespace import total_energy

    robot = dynval.load("pelican")
    with np.errstate(all="raise"):
        E = total_energy(robot, [1e300, 0.0], [0.0, 0.0])
    assert E == pytest.approx(float(robot.pinocchio.potential_energy(np.array([1e300, 0.0]))), rel=1e-12)
