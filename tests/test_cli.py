"""The dynval command: exit codes 0 / 1 / 2, one-line errors, outputs."""

import json
import subprocess
import sys

import pytest

from dynval.cli import main


def run(*args):
    """Run the installed entry point's code in a subprocess, as a user would."""
    p = subprocess.run([sys.executable, "-m", "dynval", *args], capture_output=True, text=True, timeout=300)
    return p.returncode, p.stdout, p.stderr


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


def test_check_passes_and_writes_json_and_markdown(tmp_path):
    js, md = tmp_path / "r.json", tmp_path / "r.md"
    code, out, err = run("check", "pelican", "pendulum", "--samples", "50", "--json", str(js), "--markdown", str(md))
    assert code == 0, err
    assert "2/2 robots passed" in out and "Mdot - 2C skew" in out
    data = json.loads(js.read_text())
    assert data["passed"] is True and [r["robot"] for r in data["robots"]] == ["pelican", "pendulum"]
    assert "| quantity |" in md.read_text()


def test_check_exit_1_on_disagreement(monkeypatch, capsys):
    """A fault on the Lagrangian side gives exit code 1."""
    import dynval.lagrange as lagrange

    original = lagrange.LagrangianDynamics.gravity
    monkeypatch.setattr(lagrange.LagrangianDynamics, "gravity", lambda self, q: 1.001 * original(self, q))
    assert main(["check", "pelican", "--samples", "20"]) == 1
    assert "FAIL" in capsys.readouterr().out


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
])
def test_bad_input_is_one_line_and_exit_2(args, message):
    code, out, err = run(*args)
    assert code == 2
    assert message in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_malformed_urdf_is_exit_2(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'>")
    code, _, err = run("check", str(bad))
    assert code == 2 and "malformed XML" in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("cmd", [[], ["list"], ["show"], ["urdf"], ["check"]])
def test_help_everywhere(cmd):
    code, out, _ = run(*cmd, "--help")
    assert code == 0 and "usage: dynval" in out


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
