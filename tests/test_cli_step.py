"""`dynval step` and `dynval simulate`: the printed report, the figure and the CSV files.

The experiments themselves (dynval.sim.step_response, dynval.sim.simulation) are tested against
closed forms in test_statespace.py; their bad-input cases are in test_cli.py."""

import contextlib
import io
import math

import numpy as np
import pytest

import dynval
from dynval import tolerances as tol
from dynval.app.cli import main
from dynval.checks import report
from dynval.sim.simulation import simulate
from dynval.sim.step_response import step_response

#: the "auto" rule of dynval.engines.lagrange.core_choice gives most of these experiments the compiled core
#: (tests/conftest.py)
pytestmark = pytest.mark.compiled_core

def _png_is_a_real_figure(path, min_width=500):
    """Written, a PNG, big enough, and drawn on: many non-white pixels, the line colours present."""
    import matplotlib.image

    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000
    img = matplotlib.image.imread(path)[..., :3]
    assert img.shape[1] >= min_width and img.shape[0] >= 400
    ink = np.mean(np.any(img < 0.9, axis=-1))
    assert 0.02 < ink < 0.6
    colours = {"blue": (31, 119, 180), "orange": (255, 127, 14), "green": (44, 160, 44)}  # matplotlib C0, C1, C2
    return {k: int(np.all(np.abs(img - np.array(c) / 255) < 0.08, axis=-1).sum()) for k, c in colours.items()}


def smd_unit_step(params):
    """x(t), xd(t) of m xdd + b xd + k x = p u under a unit step from rest (Ogata, underdamped)."""
    m, k, b, p = (params[key] for key in ("m", "k", "b", "p"))
    wn, zeta = math.sqrt(k / m), b / (2 * math.sqrt(k * m))
    sigma, wd, xf = zeta * wn, wn * math.sqrt(1 - zeta**2), p / k
    return (lambda t: xf * (1 - np.exp(-sigma * t) * (np.cos(wd * t) + sigma / wd * np.sin(wd * t))),
            lambda t: xf * wn**2 / wd * np.exp(-sigma * t) * np.sin(wd * t))


@pytest.fixture(scope="module")
def step_cli(tmp_path_factory):
    out = tmp_path_factory.mktemp("step")
    png, csv = out / "fig2_3.png", out / "step.csv"
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(["step", "spring_mass_damper", "--plot", str(png), "--csv", str(csv)])
    return code, buf.getvalue(), png, csv


def test_step_command_reproduces_fig_2_3(step_cli):
    code, out, png, csv = step_cli
    assert code == 0
    assert "A = [[0, 1], [-0.01, -0.05]]" in out and "B = [[0], [0.1]]" in out
    assert "horizon 0-250 s" in out and "2 %" in out and "dg/dq analytic" in out
    line = next(s for s in out.splitlines() if s.strip().startswith("x1 = x position (m)"))
    assert line.split()[5:] == ["10", "14.4434", "32.4463", "s", "141.169", "s"]
    pixels = _png_is_a_real_figure(png)
    assert min(pixels.values()) > 200, pixels  # linear (blue), Pinocchio (orange) and Lagrangian (green) curves


def test_step_command_prints_the_report_renderer(step_cli):
    """cmd_step prints report.step_text of the same experiment, and nothing else."""
    _, out, _, _ = step_cli
    robot = dynval.load("spring_mass_damper")
    assert out == report.step_text(step_response(robot), robot) + "\n"


def test_step_command_csv(step_cli):
    _, _, _, csv = step_cli
    lines = csv.read_text().splitlines()
    assert lines[0] == "t,x1,x2,x1_pinocchio,x2_pinocchio,x1_lagrangian,x2_lagrangian"
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    assert data.shape == (2001, 7) and data[0, 0] == 0.0 and data[-1, 0] == 250.0
    x, xd = smd_unit_step(dynval.load("spring_mass_damper").params)
    np.testing.assert_allclose(data[:, 1], x(data[:, 0]), rtol=0.0, atol=1e-9)  # printed with 12 digits
    np.testing.assert_allclose(data[:, 2], xd(data[:, 0]), rtol=0.0, atol=1e-9)
    np.testing.assert_allclose(data[:, 3:5], data[:, 1:3], rtol=0.0, atol=1e-8)
    np.testing.assert_allclose(data[:, 5:7], data[:, 1:3], rtol=0.0, atol=1e-8)


def test_step_text_of_multi_input_robots():
    """One table per input; A and B printed up to 2 DOF only; the nonlinearity note at a large step."""
    robot = dynval.load("pelican")
    text = report.step_text(step_response(robot, 1.0, amplitude=2.0, points=101), robot)
    assert "  A = [[0, 0, 1, 0], [0, 0, 0, 1], " in text and "input u1 (q1):" in text and "input u2 (q2):" in text
    assert text.count("x4 = q2 velocity (rad/s)") == 2 and "the plant is nonlinear" in text
    assert "solve_ivp DOP853, rtol 1e-10, atol 1e-12" in text
    scara = dynval.load("scara")
    text = report.step_text(step_response(scara, 0.1, amplitude=1e-3, points=11, engines=()), scara)
    assert "A = [" not in text and text.count("input u") == 4


def test_simulate_command(tmp_path, capsys):
    png, csv = tmp_path / "sim.png", tmp_path / "sim.csv"
    assert main(["simulate", "pendulum", "--q0", "1.0", "--t-end", "2", "--plot", str(png), "--csv", str(csv)]) == 0
    out = capsys.readouterr().out
    assert "largest trajectory difference pinocchio vs lagrangian: |dq| = " in out
    dq = float(out.split("|dq| = ")[1].split()[0])
    assert dq <= tol.ENGINE_AGREEMENT_FACTOR * tol.SIM_RTOL
    assert out.count("max |E - E(0) - W_in + W_diss|") == 2
    robot = dynval.load("pendulum")
    assert out == report.simulation_text(simulate(robot, [1.0], None, None, 2.0), robot) + "\n"
    _png_is_a_real_figure(png)
    header = csv.read_text().splitlines()[0]
    assert header == ("t,q_hinge_pinocchio,qd_hinge_pinocchio,E_pinocchio,"
                      "q_hinge_lagrangian,qd_hinge_lagrangian,E_lagrangian")
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    assert data.shape == (1001, 7) and data[0, 1] == 1.0
    np.testing.assert_allclose(data[:, 3], data[0, 3], rtol=1e-9, atol=0.0)  # energy, 12 printed digits


def test_simulation_text_of_one_engine():
    """The engines' difference line needs two engines; with one, the report stops after its energy line."""
    robot = dynval.load("pendulum")
    text = report.simulation_text(simulate(robot, [0.5], t_end=0.5, points=11, engines=("lagrangian",)), robot)
    assert text.splitlines()[0].startswith("pendulum: simulated 0-0.5 s from q0 = [0.5], qd0 = [0], tau = [0]")
    assert len(text.splitlines()) == 2 and "lagrangian" in text and "largest" not in text


def test_simulate_with_set_and_the_help(capsys):
    assert main(["simulate", "spring_mass_damper", "--set", "k=0.4", "--q0", "1", "--t-end", "1"]) == 0
    assert "spring_mass_damper: simulated 0-1 s from q0 = [1]" in capsys.readouterr().out
    with pytest.raises(SystemExit) as info:
        main(["step", "--help"])
    out = " ".join(capsys.readouterr().out.split())  # argparse wraps to the terminal width
    assert info.value.code == 0 and "settling time (2 %)" in out and "%%" not in out


def test_bad_input_from_the_command_line(tmp_path, capsys):
    """As a user sees it: exit 2, one line on stderr, nothing written."""
    target = tmp_path / "missing" / "x.png"
    assert main(["simulate", "pelican", "--q0", "1", "--plot", str(target)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "--plot" in err and not target.exists()


def test_step_default_stays_near_the_operating_point():
    """Pelican: a unit step swings q2 by 4.4 rad in 5 s (link 2 overturns, 5 1/2 minutes of integration);
    the default step keeps every joint's linear response within STEP_DEFLECTION_REVOLUTE, and the nonlinear
    curves stay near the linear ones. The damper-spring-mass system keeps MATLAB's unit step (Fig 2.3)."""
    from dynval import tolerances
    from dynval.sim.step_response import step_response

    r = step_response(dynval.load("pelican"), 5.0, points=201)
    assert np.abs(r.linear[:, :2]).max() == pytest.approx(tolerances.STEP_DEFLECTION_REVOLUTE, rel=1e-12)
    assert r.amplitude < 0.02
    for curves in r.nonlinear.values():
        assert np.abs(curves - r.linear).max() < 0.05 * np.abs(r.linear).max()
    assert step_response(dynval.load("spring_mass_damper"), engines=()).amplitude == 1.0
    assert all(np.isnan(t) for times in r.escaped.values() for t in times)


@pytest.mark.slow  # 500 s of a falling ur5: 9 s of CPU on the compiled core (68 s wall in numpy, loaded machine)
def test_step_stops_a_nonlinear_curve_where_the_plant_falls_over():
    """ur5 at q = 0 (arm stretched out, held by u0 = g(q0)) is an unstable equilibrium of the nonlinear model:
    under the default step the shoulder, elbow and wrist-1 curves run away after 135-185 s of the 500 s horizon
    (once took minutes of integration). Each such curve ends at the first sample past STEP_ESCAPE x its
    joint's bound, is finite before it and nan after; the base-yaw and wrist-2, -3 curves run to the end."""
    from dynval import tolerances
    from dynval.checks.report import step_text
    from dynval.sim.step_response import deflection_bounds, step_response

    robot = dynval.load("ur5")
    r = step_response(robot, engines=("lagrangian",), points=401)
    times, curves = r.escaped["lagrangian"], r.nonlinear["lagrangian"]
    assert [np.isnan(t) for t in times] == [True, False, False, False, True, True], times
    for j, te in enumerate(times):
        q = curves[:, :6, j]
        if np.isnan(te):
            assert np.isfinite(q).all()
            continue
        k = int(np.searchsorted(r.t, te))  # the last sample before the escape
        bound = tolerances.STEP_ESCAPE * np.maximum(deflection_bounds(robot), np.abs(r.linear[:, :6, j]).max(axis=0))
        assert r.t[k] == te and 100.0 < te < 200.0 and np.isnan(q[k + 1:]).all() and np.isfinite(q[:k + 1]).all()
        assert (np.abs(q[k]) < bound).all() and np.abs(q[k]).max() > 0.1 * bound.min()
    assert "left the operating point after t = " in step_text(r, robot)


def test_default_horizon_ignores_rounding_and_far_slow_modes():
    """SCARA (gravity along its axes): every eigenvalue of A is rounding noise, 10 s (not 1e23 s); ur5's nearly
    free joint (1.9e-5 rad/s) beside 0.88 rad/s: at most HORIZON_FAST_PERIODS periods of the fast mode."""
    import math

    from dynval import tolerances
    from dynval.sim.step_response import default_horizon, linearize

    assert default_horizon(linearize(dynval.load("scara")).A) == 10.0
    A = linearize(dynval.load("ur5")).A
    fastest = float(np.abs(np.linalg.eigvals(A)).max())
    assert default_horizon(A) <= 2 * tolerances.HORIZON_FAST_PERIODS * 2 * math.pi / fastest
    assert default_horizon(linearize(dynval.load("spring_mass_damper")).A) == 250.0


def test_step_prints_progress_when_stderr_is_not_a_tty(monkeypatch, capsys):
    """Long work shows progress also in a log: one line now and then on stderr (Progress.EVERY)."""
    from dynval.app import commands

    monkeypatch.setattr(commands.Progress, "QUIET_FOR", 0.0)
    monkeypatch.setattr(commands.Progress, "EVERY", 0.0)
    monkeypatch.setattr("dynval.sim.simulation.PROGRESS_EVERY", 0.0)
    assert main(["step", "pelican", "--t-end", "2"]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err and all(line.startswith("dynval: nonlinear step, ") and line.endswith(" s)") for line in err)
    assert any("pinocchio, input 1/2" in line for line in err) and any("lagrangian, input 2/2" in line for line in err)


def test_step_figure_is_readable_and_selectable(tmp_path, capsys):
    """Six joints: 72 panels (12 outputs x 6 inputs) by default before; now the diagonal (each input's own
    joint), and --outputs / --inputs pick a grid."""
    from dynval.app import plots
    from dynval.sim.step_response import step_response

    r = step_response(dynval.load("puma560"), 0.5, engines=(), points=21)
    fig = plots.plot_step(r, tmp_path / "d.png")
    assert len([ax for ax in fig.axes if ax.get_visible()]) == 6
    titles = [ax.get_title() for ax in fig.axes][:2]
    assert titles == [f"From: In({j + 1}) {r.input_labels[j]}" for j in (0, 1)]
    assert len(plots.plot_step(r, tmp_path / "g.png", outputs=[0, 7], inputs=[1]).axes) == 2
    first = dynval.load("puma560").joint_names[0]
    assert main(["step", "puma560", "--t-end", "0.5", "--plot", str(tmp_path / "c.png"), "--outputs", "x8", first,
                 "--inputs", "u2"]) == 0
    assert main(["step", "puma560", "--t-end", "0.5", "--plot", str(tmp_path / "c.png"), "--outputs", "x13"]) == 2
    assert "--outputs 'x13': expected x1 ... x12 or a joint name" in capsys.readouterr().err
