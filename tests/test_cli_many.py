"""One exit-code rule over many inputs (0 all checked and passed, 1 a disagreement, 2 some input not checked),
whatever the path; a file that cannot be read is its own row, the others are still checked; report paths are
refused before any work; lint findings and what their severity means; the pre-commit hook on this repository."""

import json
import re
from pathlib import Path

import pytest
import yaml

from dynval.app.cli import main
from dynval.app.outputs import exit_code
from references import urdf

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("verdicts, code", [([], 0), ([True], 0), ([True, True], 0), ([True, False], 1),
                                            ([False], 1), ([None], 2), ([True, None], 2), ([False, None], 2)])
def test_exit_code_rule(verdicts, code):
    assert exit_code(verdicts) == code


def _negative_mass(tmp_path) -> Path:
    bad = tmp_path / "bad.urdf"
    bad.write_text(urdf().replace('<mass value="1"/>', '<mass value="-1"/>', 1))
    return bad


@pytest.mark.parametrize("pool", [[], ["--jobs", "1"]], ids=["in-process", "process-pool"])
def test_check_good_and_bad_file_checks_the_good_one(tmp_path, capsys, pool):
    """`check pelican bad.urdf`: pelican is checked and reported; bad.urdf's reason names the file; exit 2 on both
    paths (through --jobs it was 1, and a load refusal stopped the in-process run before pelican)."""
    bad, js = _negative_mass(tmp_path), tmp_path / "r.json"
    code = main(["check", "pelican", str(bad), "--samples", "10", "-q", "--json", str(js), *pool])
    out, err = capsys.readouterr()
    assert code == 2
    assert re.search(r"^pelican: PASS", out, re.M) or "pelican: pass" in err, (out, err)
    assert "bad.urdf" in err and "mass -1 kg < 0" in err and "Traceback" not in err
    data = json.loads(js.read_text())
    text = json.dumps(data)
    assert "pelican" in text and "bad.urdf" in text and "mass -1 kg < 0" in text


def test_check_json_lists_what_was_not_checked(tmp_path, capsys):
    js = tmp_path / "r.json"
    assert main(["check", "pendulum", str(tmp_path / "missing.urdf"), "--samples", "5", "-q", "--json", str(js)]) == 2
    data = json.loads(js.read_text())
    assert [r["robot"] for r in data["robots"]] == ["pendulum"]
    assert data["not_checked"][0]["target"].endswith("missing.urdf") and "no such URDF file" in \
        data["not_checked"][0]["reason"]


def test_lint_lints_the_readable_files_and_writes_the_json(tmp_path, capsys):
    js = tmp_path / "lint.json"
    code = main(["lint", "pelican", str(tmp_path / "missing.urdf"), "--json", str(js)])
    out, err = capsys.readouterr()
    assert code == 2 and "pelican: clean" in out and "missing.urdf" in err and "no such URDF file" in err
    data = json.loads(js.read_text())
    assert [d["passed"] for d in data] == [True, None] and "no such URDF file" in data[1]["reason"]


@pytest.mark.parametrize("argv, message", [
    (["check", "pelican", "--plot", "out.xyz"], "--plot out.xyz: unsupported file type '.xyz'"),
    (["check", "pelican", "--plot", "{tmp}"], "is a directory"),
    (["check", "pelican", "--plot", "{tmp}/figure"], "unsupported file type '(none)'"),
    (["check", "pelican", "--json", "/no/such/dir/r.json"], "--json /no/such/dir/r.json: no such directory"),
    (["check", "pelican", "pendulum", "--markdown", "{tmp}"], "--markdown"),
    (["check", "pelican", "--jobs", "1", "--json", "/no/such/dir/r.json"], "no such directory"),
    (["check-model", "pelican", "{model}", "--plot", "x.txt"], "unsupported file type '.txt'"),
    (["lint", "pelican", "--json", "/no/such/dir/l.json"], "no such directory"),
    (["params", "pelican", "--json", "/no/such/dir/p.json"], "no such directory"),
    (["urdf", "pelican", "-o", "/no/such/dir/p.urdf"], "-o /no/such/dir/p.urdf: no such directory"),
    (["equations", "pendulum", "-o", "/no/such/dir/e.txt"], "no such directory"),
], ids=["plot-suffix", "plot-dir", "plot-no-suffix", "json-dir", "markdown-is-dir", "sweep-json", "check-model-plot",
        "lint-json", "params-json", "urdf-o", "equations-o"])
def test_output_paths_are_refused_before_the_work(argv, message, tmp_path, capsys):
    model = tmp_path / "model.py"
    model.write_text("import numpy as np\ndef g(q):\n    return np.zeros(2)\n")
    argv = [a.format(tmp=tmp_path, model=model) for a in argv]
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert out == "" and message in err and len(err.strip().splitlines()) == 1, (out, err)


def test_lint_ignore_accepts_a_code_and_says_so(capsys):
    assert main(["lint", "puma560"]) == 1
    capsys.readouterr()
    assert main(["lint", "puma560", "--ignore", "triangle-inequality"]) == 0
    out = capsys.readouterr().out
    assert "triangle-inequality" in out and "errors accepted by --ignore: triangle-inequality" in out
    assert main(["lint", "puma560", "--ignore", "no-such-code"]) == 1
    assert "--ignore no-such-code: no such finding" in capsys.readouterr().err


def test_check_says_what_a_lint_error_means_for_the_verdict(capsys):
    assert main(["check", "puma560", "--samples", "10", "-q"]) == 0
    err = capsys.readouterr().err
    assert "triangle" in err and "does not change its verdict" in err and "checked anyway" not in err


def test_readme_pre_commit_config_passes_this_repository(capsys):
    """README's .pre-commit-config.yaml snippet, run as pre-commit would (the hook's entry, the snippet's args,
    then the files) over this repository's own URDFs: it must pass, as `dynval check --all` does; and its rev is
    no tag that does not exist (dynval has none)."""
    text = (ROOT / "README.md").read_text()
    snippet = yaml.safe_load(re.search(r"```yaml\n(# \.pre-commit-config\.yaml.*?)```", text, re.S).group(1))
    repo = snippet["repos"][0]
    assert not re.fullmatch(r"v\d+(\.\d+)*", repo["rev"])
    hook = repo["hooks"][0]
    shipped = next(h for h in yaml.safe_load((ROOT / ".pre-commit-hooks.yaml").read_text()) if h["id"] == hook["id"])
    files = sorted(str(p) for p in (ROOT / "urdf").glob("*.urdf") if re.search(shipped["files"], str(p)))
    code = main([*shipped["entry"].split()[1:], *hook.get("args", []), *files])  # `dynval` takes the entry's rest
    out, err = capsys.readouterr()
    assert code == 0, out + err
    assert "puma560" in out and "triangle-inequality" in out


LONG = "a" * 5000


@pytest.mark.parametrize("argv", [
    ["check", "pelican", "--json", LONG], ["check", "pelican", "--markdown", f"/tmp/{LONG}"],
    ["step", "pelican", "--plot", f"{LONG}.png"], ["simulate", "pelican", "--csv", LONG],
    ["urdf", "pelican", "-o", LONG], ["lint", "pelican", "--json", LONG], ["check-model", "pelican", LONG],
], ids=["check-json", "check-markdown", "step-plot", "simulate-csv", "urdf-o", "lint-json", "check-model-file"])
def test_a_path_too_long_for_the_file_system_is_one_short_line(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "File name too long" in err and len(err) < 400, err


def test_a_model_file_raising_its_own_base_exception_is_one_line(tmp_path, capsys):
    model = tmp_path / "model.py"
    model.write_text("class Stop(BaseException):\n    pass\n\nraise Stop('from the model')\n")
    assert main(["check-model", "pelican", str(model)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "cannot be loaded: Stop: from the model" in err


def test_a_bug_in_dynval_is_one_line_unless_debugging(monkeypatch, capsys):
    """An unexpected exception (a bug) is one line that says it is one, exit 2; DYNVAL_DEBUG=1 re-raises it."""
    from dynval.app import cli

    def broken(args):
        raise TypeError("a bug")

    real = cli.build_parser

    def parser():
        p = real()
        p.set_defaults(func=broken)
        for action in p._subparsers._group_actions[0].choices.values():
            action.set_defaults(func=broken)
        return p

    monkeypatch.setattr(cli, "build_parser", parser)
    monkeypatch.delenv("DYNVAL_DEBUG", raising=False)
    assert cli.main(["list"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("dynval: internal error (a bug in dynval") and "TypeError: a bug" in err
    assert len(err.strip().splitlines()) == 1
    monkeypatch.setenv("DYNVAL_DEBUG", "1")
    with pytest.raises(TypeError, match="a bug"):
        cli.main(["list"])


@pytest.mark.parametrize("command", ["simulate", "step"])
def test_points_beyond_the_memory_bound_are_refused_from_the_command_line(command, capsys):
    assert main([command, "pelican", "--points", "1000000000"]) == 2
    err = capsys.readouterr().err
    assert "points = 1000000000 needs" in err and "MAX_OUTPUT_BYTES" in err and len(err.strip().splitlines()) == 1
