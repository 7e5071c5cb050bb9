"""The pytest plugin (dynval.app.pytest_plugin, entry point pytest11): a passing and a broken URDF through
``pytest --dynval`` run in-process by pytester (the plugin loads through its pytest11 entry point there too), and a
failing row's message."""

import re

import dynval
from dynval.app import pytest_plugin
from dynval.app.cli import main
from references import kelly_model

pytest_plugins = ["pytester"]

# pytester's fixture restores sys.modules after each test; extension modules (manifold3d through trimesh,
# pinocchio, numba's) cannot be imported twice in one process, so they are imported before any snapshot
dynval.validate("pendulum", samples=2)


def test_plugin_makes_one_test_per_row(pytester, tmp_path):
    good = tmp_path / "pelican.urdf"
    assert main(["urdf", "pelican", "-o", str(good)]) == 0
    broken = tmp_path / "broken.urdf"
    broken.write_text(re.sub(r'<mass value="[^"]+"/>', '<mass value="-1"/>', good.read_text(), count=1))
    result = pytester.runpytest_inprocess("--dynval", str(good), "--dynval", str(broken), "--dynval-samples", "20",
                                           "-v", "-p", "no:cacheprovider")
    rows = len(dynval.validate(str(good), samples=20).checks)
    result.assert_outcomes(passed=rows, failed=1)
    out = result.stdout.str()
    assert f"collected {rows + 1} items" in out  # pytest counts the rows (it said "collected 0 items")
    assert f"dynval: checking {good} (20 samples)" in out  # a line per robot while the check runs
    for row in ("pelican[M] PASSED", "pelican[qdd] PASSED", "pelican[M_symmetric-pinocchio] PASSED",
                "pelican[g_dV/dq_finite_diff.-lagrangian] PASSED", "broken[load] FAILED"):
        assert f"{(good if 'pelican' in row else broken).name}::{row}" in out, out  # the id's file part: the file
    assert "cannot be loaded: link 'link1': mass -1 kg < 0" in out


def test_plugin_k_selects_one_row(pytester, tmp_path):
    """``-k ROBOT[ROW]`` selects that row only: the brackets end the name, so M does not also select Mdot, M
    symmetric, M positive definite (``-k`` matches substrings)."""
    good = tmp_path / "pelican.urdf"
    assert main(["urdf", "pelican", "-o", str(good)]) == 0
    rows = len(dynval.validate(str(good), samples=10).checks)
    result = pytester.runpytest_inprocess("--dynval", str(good), "--dynval-samples", "10", "-k", "pelican[M]",
                                           "-p", "no:cacheprovider")
    result.assert_outcomes(passed=1, deselected=rows - 1)


def test_plugin_reads_the_ini_option(pytester):
    pytester.makeini("[pytest]\ndynval_robots =\n    pendulum\n")
    result = pytester.runpytest_inprocess("--dynval-samples", "10", "-p", "no:cacheprovider")
    result.assert_outcomes(passed=len(dynval.validate("pendulum", samples=10).checks))


def test_a_failing_row_says_its_worst_sample():
    """The failing row's message: summary, header, the row, its worst sample's state (a model with the c21 bug,
    as no URDF makes the two engines disagree)."""
    from dynval.checks.report import to_text

    report = dynval.validate_model("pelican", samples=50, **kelly_model(c21="qd[1]"))
    row = report.check("C qd")
    text = pytest_plugin._row_text(to_text(report), row, report)
    lines = text.splitlines()
    assert lines[0].startswith("pelican: FAIL") and "quantity" in lines[1] and lines[2].strip().startswith("---")
    assert lines[3].strip().startswith("C qd") and "FAIL" in lines[3]
    assert lines[4].strip().startswith("worst sample of C qd [model vs pinocchio]") and "q = [" in lines[4]


def test_the_pre_commit_hook_lints_the_files_it_is_given(tmp_path):
    """.pre-commit-hooks.yaml: dynval lint on the commit's URDF files (pre-commit appends them); exit 1 on a lint
    error in any of them."""
    from pathlib import Path

    import yaml

    hooks = yaml.safe_load((Path(__file__).resolve().parents[1] / ".pre-commit-hooks.yaml").read_text())
    hook = next(h for h in hooks if h["id"] == "dynval-lint")
    assert hook["entry"] == "dynval lint" and hook["language"] == "python" and re.search(hook["files"], "a/b.urdf")
    good = tmp_path / "good.urdf"
    assert main(["urdf", "pelican", "-o", str(good)]) == 0
    bad = tmp_path / "bad.urdf"
    bad.write_text(re.sub(r'<mass value="[^"]+"/>', '<mass value="-1"/>', good.read_text(), count=1))
    command = hook["entry"].split()[1:]  # dynval's own arguments, as the installed `dynval` gets them
    assert main([*command, str(good)]) == 0
    assert main([*command, str(good), str(bad)]) == 1
