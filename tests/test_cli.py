"""The dynval command: exit codes 0 / 1 / 2, one-line errors, outputs."""

import json
import subprocess
import sys

import pytest

import dynval
import dynval.errors
from dynval.app.cli import main
from references import run_dynval, urdf


def test_list_names_every_catalogue_robot(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    for name in ("lecture_example1", "spring_mass_damper", "pendulum", "pelican", "cartesian3",
                 "anthropomorphic3", "scara", "puma560", "branching_tree"):
        assert name in out
    assert "Kelly" in out and "continuous" in out and "prismatic" in out


def test_show_gives_parameters_with_units(capsys):
    assert main(["show", "pelican", "--set", "m2=3"]) == 0
    out = capsys.readouterr().out
    assert "m2               = 3 " in out and "kg" in out and "URDF: " in out


def test_urdf_with_set_writes_file(tmp_path):
    out = tmp_path / "e1.urdf"
    assert main(["urdf", "lecture_example1", "--set", "phi=0.3", "-o", str(out)]) == 0
    assert '<robot name="lecture_example1">' in out.read_text()


def test_check_passes_and_writes_json_and_markdown(tmp_path, capsys):
    js, md = tmp_path / "r.json", tmp_path / "r.md"
    code = main(["check", "pelican", "pendulum", "--samples", "50", "--json", str(js), "--markdown", str(md)])
    out, err = capsys.readouterr()
    assert code == 0, err
    assert "2/2 robots passed" in out and "Mdot - 2C skew" in out
    data = json.loads(js.read_text())
    assert data["passed"] is True and [r["robot"] for r in data["robots"]] == ["pelican", "pendulum"]
    assert "| quantity |" in md.read_text()


def test_check_exit_1_on_disagreement(monkeypatch, capsys):
    """A fault on the Lagrangian side gives exit code 1. It is injected where validate sees it: the
    engine computes every quantity through terms(), which calls the core's terms, in either execution."""
    from dynval.engines.lagrange import composite, composite_numpy

    for execution in (composite, composite_numpy):
        def faulty(*args, original=execution.terms, **kwargs):
            out = original(*args, **kwargs)
            return {**out, "g": 1.001 * out["g"]} if "g" in out else out  # (M alone comes without g)

        monkeypatch.setattr(execution, "terms", faulty)
    assert main(["check", "pelican", "--samples", "20"]) == 1
    out = capsys.readouterr().out
    assert "FAIL" in out and "0/1 robots passed" in out
    assert "g [both]" in out.splitlines()[0]  # the summary line names the gravity row


@pytest.mark.parametrize("args, message", [
    (["check", "pelikan"], "unknown robot 'pelikan'; did you mean 'pelican'"),
    (["check", "pelican", "--set", "m1=abc"], "must be a number"),
    (["check", "pelican", "--set", "bogus=1"], "has no parameter 'bogus'"),
    (["check", "/no/such/file.urdf"], "no such URDF file"),
    (["check"], "name at least one robot"),
    (["check", "pelican", "--samples", "0"], "samples must be a positive integer"),
    (["urdf", "pelican", "--set", "m1"], "expects NAME=VALUE"),
    (["show", "nosuch"], "unknown robot"),
    (["frobnicate"], "invalid choice"),
    (["step", "spring_mass_dumper"], "unknown robot 'spring_mass_dumper'"),
    (["simulate", "pelican", "--q0", "0.1", "0.2", "0.3"], "--q0 expects 2 values for pelican (q1, q2), got 3"),
    (["simulate", "pelican", "--q0", "0.1,abc"], "--q0: 'abc' is not a number"),
    (["simulate", "pendulum", "--tau", "nan"], "--tau: 'nan' is not a finite number"),
    (["simulate", "pendulum", "--qd0", "1e999"], "--qd0: '1e999' is not a finite number"),
    (["simulate", "pendulum", "--t-end", "0"], "--t-end must be a positive, finite number of seconds"),
    (["step", "spring_mass_damper", "--t-end", "-5"], "--t-end must be a positive, finite number of seconds"),
    (["step", "spring_mass_damper", "--t-end", "soon"], "argument --t-end: invalid float value: 'soon'"),
    (["step", "spring_mass_damper", "--amplitude", "inf"], "amplitude must be finite, got inf"),
    (["step", "spring_mass_damper", "--plot", "/no/such/dir/f.png"], "--plot /no/such/dir/f.png: no such directory"),
    (["simulate", "pendulum", "--csv", "/no/such/dir/f.csv"], "--csv /no/such/dir/f.csv: no such directory"),
    (["step", "spring_mass_damper", "--plot", "figure.txt"], "--plot figure.txt: unsupported file type '.txt'"),
    (["step", "spring_mass_damper", "--set", "m=abc"], "parameter 'm' of 'spring_mass_damper' must be a number"),
    (["simulate", "pendulum", "--set", "l=nan"], "parameter 'l' of 'pendulum' must be finite, got 'nan'"),
])
def test_bad_input_is_one_line_and_exit_2(args, message, capsys):
    """Every refusal of the command line: exit 2, one line on stderr, no traceback (in-process;
    test_bad_input_from_a_shell in test_cli_step.py and the tests above run it as a user does)."""
    try:
        code = main(args)
    except SystemExit as e:  # argparse's usage errors
        code = e.code
    err = capsys.readouterr().err
    assert code == 2
    assert message in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_malformed_urdf_is_exit_2(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'>")
    code, _, err = run_dynval("check", str(bad))
    assert code == 2 and "malformed XML" in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("cmd", [[], ["list"], ["show"], ["urdf"], ["check"], ["step"], ["simulate"]])
def test_help_everywhere(cmd, capsys):
    with pytest.raises(SystemExit) as exit_:
        main([*cmd, "--help"])
    assert exit_.value.code == 0 and "usage: dynval" in capsys.readouterr().out


def test_lint_exit_codes_and_json(tmp_path, capsys):
    assert main(["lint", "pelican"]) == 0
    assert "pelican: clean" in capsys.readouterr().out
    js = tmp_path / "lint.json"
    assert main(["lint", "puma560", "--json", str(js)]) == 1  # Armstrong/Corke link 3 violates the triangle inequality
    out = capsys.readouterr().out
    assert "triangle-inequality" in out and "link 'link3'" in out and "0.0125 + 0.066 < 0.086" in out
    data = json.loads(js.read_text())
    assert data[0]["passed"] is False and data[0]["findings"][1]["code"] == "triangle-inequality"


def test_check_notes_nonblocking_lint_errors(capsys):
    assert main(["check", "puma560", "--samples", "20", "-q"]) == 0
    assert "triangle" in capsys.readouterr().err


@pytest.mark.parametrize("cmd", ["show", "urdf", "check", "step", "simulate", "equations", "check-model"])
def test_set_is_declared_once_for_every_command(cmd):
    """--set K=V, repeatable, on every command that loads a catalogue robot."""
    from dynval.app.cli import build_parser

    sub = next(a for a in build_parser()._actions if a.dest == "command").choices[cmd]
    option = next(a for a in sub._actions if "--set" in a.option_strings)
    assert option.metavar == "K=V" and option.default is None and type(option).__name__ == "_AppendAction"


# ------------------------------------------------------------------ rough edges (issue 12's first items)


@pytest.mark.parametrize("argv, message", [
    (["check", "pelican", "--seed", "-1"], "seed must be a non-negative integer, got -1"),
    (["check-model", "pelican", "model.py", "--seed", "-3"], "seed must be a non-negative integer, got -3"),
])
def test_negative_seed_is_one_line_exit_2(argv, message, tmp_path, monkeypatch, capsys):
    (tmp_path / "model.py").write_text("import numpy as np\ndef g(q):\n    return np.zeros(2)\n")
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_negative_seed_in_the_api_is_a_dynval_error():
    with pytest.raises(dynval.errors.ParameterError, match="seed must be a non-negative integer"):
        dynval.validate("pelican", seed=-1)


def test_version(capsys):
    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0 and capsys.readouterr().out.strip() == f"dynval {dynval.__version__}"


def test_urdf_all_creates_the_directory(tmp_path):
    out = tmp_path / "new" / "dir"
    assert main(["urdf", "--all", "-o", str(out)]) == 0
    assert sorted(p.stem for p in out.glob("*.urdf")) == sorted(dynval.model.catalogue.definitions())


def test_report_repr_is_one_line():
    text = repr(dynval.validate("pendulum", samples=30))
    assert "\n" not in text and text.startswith("Report('pendulum', passed=True, checks=") and len(text) < 120


def test_report_passed_and_failures_are_alike():
    """Both are properties: report.passed a bool, report.failures the failing rows (none here)."""
    report = dynval.validate("pendulum", samples=10)
    assert report.passed is True and report.failures == []
    assert all(isinstance(getattr(type(report), name), property) for name in ("passed", "failures"))


def test_xacro_input_says_to_run_xacro(tmp_path, capsys):
    path = tmp_path / "arm.urdf"
    path.write_text('<robot name="arm" xmlns:xacro="http://www.ros.org/wiki/xacro"><xacro:property name="m" '
                    'value="1"/><link name="a"><inertial><mass value="${m}"/><inertia ixx="1" ixy="0" ixz="0" '
                    'iyy="1" iyz="0" izz="1"/></inertial></link></robot>')
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert "run xacro first" in err and len(err.strip().splitlines()) == 1


def test_report_check_of_a_missing_row_lists_the_rows():
    report = dynval.validate("pendulum", samples=10)
    with pytest.raises(dynval.errors.ParameterError, match=r"has no row 'nope' \[both\]; rows: 'M' \[both\]"):
        report.check("nope")


def test_set_is_refused_with_a_sweep(capsys):
    """Workers load robots by name, so --set cannot reach them: refused, not dropped."""
    assert main(["check", "pelican", "--set", "m2=3", "--jobs", "1"]) == 2
    assert "--set cannot be combined with --zoo, --jobs or --executor" in capsys.readouterr().err


def test_files_are_named_by_file_name(tmp_path, capsys):
    """Two files of the same <robot name> are told apart in the report: by file name, the robot name beside."""
    path = tmp_path / "p7.urdf"
    assert main(["urdf", "pelican", "-o", str(path)]) == 0
    capsys.readouterr()
    assert main(["check", "pelican", str(path), "-q", "--samples", "20"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("pelican: PASS") and out[1].startswith("p7.urdf (pelican): PASS"), out
    assert dynval.load(path).name == "p7.urdf (pelican)"


def test_show_and_urdf_work_for_zoo_models(capsys):
    """What 'dynval list --zoo' lists, show and urdf accept (as check does); show prints the poses' values."""
    from dynval.model.catalogue import example_robot_data as erd

    assert main(["show", "ur5"]) == 0
    out = capsys.readouterr().out
    assert "DOF: nq = 6, nv = 6, fixed base; joint types: 6 revolute" in out
    assert "masses (kg, total 20.99" in out and str(erd.urdf_path("ur5")) in out
    assert main(["urdf", "ur5"]) == 0
    assert capsys.readouterr().out == erd.urdf_path("ur5").read_text()
    assert main(["show", "pelican"]) == 0
    out = capsys.readouterr().out
    assert "  folded       q1 = 0.3, q2 = -2.5" in out and "parameters:" in out
    assert main(["urdf", "ur5", "--set", "m1=2"]) == 2
    assert "apply to catalogue robots only" in capsys.readouterr().err


def test_a_widened_tolerance_is_said_in_the_text_report():
    """ERD's human: cond(M) ~ 4e9 widens q̈'s tolerance; the passing row says so, and by how much."""
    from dynval.checks.report import WIDENED, to_text

    report = dynval.validate("human", samples=40)
    row = report.check("qdd")
    assert row.passed and row.note.startswith(WIDENED)
    line = next(line for line in to_text(report).splitlines() if line.strip().startswith("qdd "))
    assert f"pass  ({WIDENED} up to " in line and "x for cond(M)" in line


def test_check_plot_shows_how_close_to_the_limit(tmp_path):
    """check --plot: one robot, per-sample error over tolerance for every row; several robots, a heat map
    robot x row of log10 of the worst sample's (the JSON carries it as error_over_tolerance)."""
    import json

    import numpy as np

    from dynval.app import plots

    one, two = dynval.validate("pelican", samples=50), dynval.validate("pendulum", samples=50)
    fig = plots.plot_check([one], tmp_path / "one.png")
    rows = [c for c in one.checks if c.ratios is not None]
    assert len(fig.axes[0].get_lines()) == len(rows) + 1  # a strip per row, and the tolerance line
    strip = fig.axes[0].get_lines()[0].get_xdata()
    np.testing.assert_array_equal(strip, np.maximum(rows[0].ratios, 1e-12))
    assert max(rows[0].ratios) == rows[0].margin < 1.0
    heat = plots.plot_check([one, two], tmp_path / "two.png").axes[0].get_images()[0].get_array()
    assert heat.shape == (2, len(rows))
    assert heat[1, 0] == pytest.approx(np.log10(max(two.check("M").margin, 1e-12)))
    data = json.loads(dynval.checks.report.to_json([one]))["robots"][0]["checks"][0]
    assert "ratios" not in data and data["error_over_tolerance"] == pytest.approx(one.checks[0].margin)
    assert main(["check", "pelican", "--samples", "20", "-q", "--plot", str(tmp_path / "cli.png")]) == 0
    assert (tmp_path / "cli.png").stat().st_size > 10_000


def test_piped_check_prints_each_report_as_it_finishes():
    """Issue 12.2: with stdout a pipe, each robot's report is written when its check ends, not held to the end.
    stderr shares the pipe, so the order of writes is what arrives: puma560's lint note (written on stderr
    after its check) must come after pendulum's report line and before puma560's. Python's own buffering of a
    piped stdout is what users get, so PYTHONUNBUFFERED is taken out of the environment."""
    import os

    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}
    p = subprocess.run([sys.executable, "-m", "dynval", "check", "pendulum", "puma560", "--samples", "20", "-q"],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=300, env=env)
    lines = p.stdout.splitlines()
    first = next(i for i, line in enumerate(lines) if line.startswith("pendulum"))
    lint = next(i for i, line in enumerate(lines) if line.startswith("dynval: lint puma560"))
    second = next(i for i, line in enumerate(lines) if line.startswith("puma560"))
    assert p.returncode == 0 and first < lint < second, lines


def test_check_goes_on_past_a_robot_it_cannot_check(tmp_path, capsys):
    """Several robots, one refused (a negative mass: no engine can compute with it): the others are still checked
    and reported; the refused one gets its one-line error and the exit code is 2."""

    bad = tmp_path / "negative_mass.urdf"
    bad.write_text(urdf().replace('<mass value="1"/>', '<mass value="-1"/>', 1))
    code = main(["check", "pendulum", str(bad), "pelican", "--samples", "20", "-q"])
    out, err = capsys.readouterr()
    assert code == 2
    assert "pendulum: PASS" in out and "pelican: PASS" in out
    assert "2/3 robots passed, 0 failed, 1 not checked: negative_mass.urdf" in out
    assert len([line for line in err.splitlines() if line.startswith("dynval: error:")]) == 1, err
