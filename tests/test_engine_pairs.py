"""Three engines at once: ``dynval check --engines pinocchio,lagrangian,mujoco`` compares every pair; MuJoCo's
missing routes (C, Mdot) are skipped rows that say so, never silent; an MJCF file brings MuJoCo in by default."""

import pytest

import dynval
from dynval.app.cli import main
from dynval.errors import ParameterError

pytest.importorskip("mujoco", reason="MuJoCo is the third engine (a dependency of dynval; missing here)")

PAIRS = ("both", "mujoco vs pinocchio", "mujoco vs lagrangian")


def test_every_pair_of_three_engines_is_compared_and_agrees_on_ur5():
    report = dynval.validate("ur5", samples=40, engines=("pinocchio", "lagrangian", "mujoco"))
    assert report.passed, str(report)
    for label in PAIRS:
        for quantity in ("M", "g", "h", "tau", "qdd", "T", "V", "frames"):
            row = report.check(quantity, label)
            assert row.passed and not row.skipped and row.max_rel < 1e-12, (quantity, label, row)
    for label in PAIRS[1:]:  # MuJoCo has no route for C or Mdot: named, not dropped
        assert report.check("C", label).skipped == "the mujoco engine has no route for C"
        assert report.check("Mdot", label).skipped == "the mujoco engine has no route for Mdot"
    assert report.check("Mdot - 2C skew", "mujoco").skipped.startswith("the mujoco engine has no route for")
    assert report.check("h = C qd + g", "mujoco").skipped == "the mujoco engine's C qd is h - g"
    assert report.check("C", "both").passed and not report.check("C", "both").skipped


def test_an_mjcf_file_is_checked_by_three_engines_by_default(tmp_path):
    path = tmp_path / "pendulum.xml"
    path.write_text('<mujoco><compiler angle="radian"/><worldbody><body name="link"><joint name="j" axis="0 1 0" '
                    'range="-2 2"/><inertial pos="0 0 -0.7" mass="1.5" diaginertia="0.01 0.02 0.03"/></body>'
                    '</worldbody></mujoco>')
    robot = dynval.load(path)
    assert robot.default_engines == ("pinocchio", "lagrangian", "mujoco")
    report = dynval.validate(robot, samples=20)
    assert report.passed and {c.engine for c in report.checks} >= set(PAIRS)
    assert dynval.load("pendulum").default_engines == ("pinocchio", "lagrangian")
    assert {c.engine for c in dynval.validate("pendulum", samples=5).checks} & set(PAIRS) == {"both"}


@pytest.mark.parametrize("engines, message", [
    ("pinocchio,foo", "unknown engine 'foo'; expected some of pinocchio, lagrangian, mujoco"),
    ("pinocchio", "name two or more different engines, got pinocchio"),
    ("mujoco,mujoco", "name two or more different engines, got mujoco, mujoco"),
])
def test_bad_engines_are_refused_in_one_line(capsys, engines, message):
    assert main(["check", "pendulum", "--samples", "5", "--engines", engines]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_engines_beside_a_reference_is_refused():
    robot = dynval.load("pendulum")
    with pytest.raises(ParameterError, match="give the engines to compare, or a reference and a candidate"):
        dynval.validate(robot, samples=5, engines=("pinocchio", "mujoco"), reference=robot.pinocchio)
