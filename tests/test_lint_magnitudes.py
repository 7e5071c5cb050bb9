"""Lint judges what check then trips on (issue 20, items 6 and 7, lint's part): magnitudes double precision
cannot carry through the dynamics, limits whose span overflows, a robot whose joints are all fixed, a coordinate
that moves mass only through its mimic joints. Each is a blocking lint finding (check exits 2) or is checked
and passes; never a traceback, never a FAIL."""

import pytest

import dynval
from dynval.checks.lint import BLOCKING, MAX_MAGNITUDE, MIN_TOTAL_MASS, lint
from dynval.errors import DynvalError
from references import base_joints, base_links, joint, link, time_limit, urdf


def _arm(field: str, value: float) -> str:
    """The 2-link arm of tests/references.py with one kind of number set to ``value``."""
    v = repr(value)
    if field == "mass":
        return urdf(links=base_links(link(mass=v)))
    if field in ("ixx", "ixy"):
        old = f'{field}="{"0.005" if field == "ixx" else "0"}"'
        return urdf(links=base_links(link().replace(old, f'{field}="{v}"')))
    if field == "inertial-origin":
        return urdf(links=base_links(link().replace('xyz="0.1 0 0"', f'xyz="{v} 0 0"')))
    if field == "joint-origin":
        return urdf(joints=base_joints(joint("j2", "revolute", "l1", "l2", xyz=f"{v} 0 0")))
    if field == "every-mass":  # every mass and inertia of the arm times value
        return urdf(links=['<link name="base"/>', link("l1", value, 0.01 * value, 0.01 * value, 0.01 * value),
                           link("l2", 0.5 * value, 0.005 * value, 0.005 * value, 0.005 * value)])
    raise AssertionError(field)


FIELDS = ["mass", "ixx", "ixy", "inertial-origin", "joint-origin", "every-mass"]
VALUES = [1e308, -1e308, 1e200, 1e-300, -1e-300, 1e-310, 5e-324]


@pytest.mark.parametrize("value", VALUES, ids=[f"{v:g}" for v in VALUES])
@pytest.mark.parametrize("field", FIELDS)
def test_overflow_prone_magnitudes_are_refused_or_pass(field, value, tmp_path):
    """The class of overflow-prone numbers (+-1e308, 1e200, 1e-300, subnormals) in masses, inertias and origins:
    lint never raises, and the file is refused (at load or by a blocking finding, one line) or checked and passes."""
    path = tmp_path / "arm.urdf"
    path.write_text(_arm(field, value))
    with time_limit(30):
        report = lint(path)
        try:
            robot = dynval.load(path)
        except DynvalError as e:  # a negative mass or an indefinite inertia: no engine computes with it
            assert "\n" not in str(e) and {f.code for f in report.blocking} & BLOCKING
            return
        if report.blocking:
            with pytest.raises(DynvalError, match="cannot be checked"):
                dynval.validate(robot, samples=5)
            return
        result = dynval.validate(robot, samples=20)
    assert result.passed, str(result)


def test_the_magnitudes_issue_20_named_are_blocking_findings(tmp_path):
    """ixx = 1e308 with the others 0.1 (before: passed lint, its symmetric part inf; check FAILed), an inertia
    diagonal of 1e308 (before: LinAlgError in lint and check), every mass 1e-300 (before: passed lint, FAILed every
    row)."""
    cases = {"ixx": (link(ixx=1e308, iyy=0.1, izz=0.1), "magnitude-out-of-range"),
             "diagonal": (link(ixx=1e308, iyy=1e308, izz=1e308), "magnitude-out-of-range")}
    for name, (l2, code) in cases.items():
        path = tmp_path / f"{name}.urdf"
        path.write_text(urdf(links=base_links(l2)))
        report = lint(path)
        assert [f.code for f in report.blocking] == [code], report.to_text()
        assert f"{1e308:.3g} kg m^2, beyond {MAX_MAGNITUDE:g}" in report.blocking[0].message
        with pytest.raises(DynvalError, match="cannot be checked: link 'l2': inertia has an entry of magnitude 1e"):
            dynval.validate(str(path), samples=5)
    path = tmp_path / "light.urdf"
    path.write_text(_arm("every-mass", 1e-300))
    report = lint(path)
    assert [f.code for f in report.blocking] == ["mass-scale-too-small"] and report.blocking[0].value == 1.5e-300
    assert f"below {MIN_TOTAL_MASS:g} kg" in report.blocking[0].message


def test_limits_whose_span_overflows_are_linted(tmp_path):
    """<limit lower="-1e308" upper="1e308">: lint samples M over the unlimited range instead (before:
    OverflowError in lint's sampler)."""
    path = tmp_path / "wide.urdf"
    wide = '<limit lower="-1e308" upper="1e308" effort="10" velocity="2"/>'
    path.write_text(urdf(joints=base_joints(joint("j2", "revolute", "l1", "l2", xyz="0.2 0 0", limit=wide))))
    report = lint(path)
    assert report.passed and not report.blocking, report.to_text()


def test_a_robot_whose_joints_are_all_fixed_says_floating_base_checks_it(tmp_path):
    """minitaur_fixed_all-like: every joint fixed. Lint says --floating-base checks it as a free body, and it does."""
    fixed = [joint("j1", "fixed", "base", "l1"), joint("j2", "fixed", "l1", "l2", xyz="0.2 0 0")]
    path = tmp_path / "fixed_all.urdf"
    path.write_text(urdf(links=[link("base", 2.0, 0.02, 0.02, 0.02)] + base_links(link())[1:], joints=fixed))
    finding = lint(path).blocking[0]
    assert finding.code == "no-moving-joints" and "--floating-base (floating_base=True) checks it as a free body" in \
        finding.message
    robot = dynval.load(path, floating_base=True)
    assert robot.nv == 6 and not lint(path, floating_base=True).blocking
    report = dynval.validate(robot, samples=20)
    assert report.passed, str(report)


def test_a_coordinate_that_moves_mass_only_through_its_mimic_joint_is_not_massless(tmp_path):
    """j2's own child is massless, but its mimic joint j3 moves a mass: j2 moves mass (before: 'massless-subtree',
    and check refused the robot). With multiplier 0, j3 is held still and j2 does move nothing."""
    def arm(multiplier):
        return urdf(links=base_links('<link name="l2"/>') + [link("l3", 0.2, 0.002, 0.002, 0.002)],
                    joints=base_joints(joint("j2", "revolute", "l1", "l2", xyz="0.2 0 0")) + [
                        joint("j3", "revolute", "l1", "l3", xyz="0 0.1 0",
                              extra=f'<mimic joint="j2" multiplier="{multiplier}"/>')])
    path = tmp_path / "through_mimic.urdf"
    path.write_text(arm(-1.5))
    report = lint(path)
    assert "massless-subtree" not in {f.code for f in report.findings}, report.to_text()
    assert dynval.validate(str(path), samples=50).passed
    path.write_text(arm(0))
    massless = [f for f in lint(path).findings if f.code == "massless-subtree"]
    assert [f.element for f in massless] == ["joint 'j2'"] and "qdd is not checked" in massless[0].message


def test_a_robot_with_no_mass_at_all_is_blocked(tmp_path):
    path = tmp_path / "nothing.urdf"
    path.write_text(urdf(links=['<link name="base"/>', '<link name="l1"/>', '<link name="l2"/>']))
    assert [f.code for f in lint(path).blocking] == ["massless-robot"]


@pytest.mark.parametrize(("name", "code", "element"), [("romeo", "massless-subtree", "joint 'LHand'"),
                                                       ("icub", "singular-mass-matrix", "joint 'r_wrist_prosup'")])
def test_a_singular_M_is_an_error_that_does_not_block(name, code, element):
    """romeo's massless hands and icub's wrist make M singular: lint still reports it as an error, and check goes on
    (M, g, tau, T, V checked; qdd skipped). Before: both were refused ('cannot be checked')."""
    report = lint(name)
    found = [f for f in report.errors if f.code == code]
    assert found and found[0].element == element and "qdd is not checked" in found[0].message
    assert not report.passed and report.blocking == []
