"""The corpus of quirky URDF files under tests/quirks/: Pinocchio reads each, so dynval accepts each, and
``dynval lint`` and ``dynval check`` give the same verdict (both pass), lint naming the quirk by its code.

Each file is the Pelican's URDF (``dynval urdf pelican``) with one quirk: an XML declaration of version
0.0 (26 of pybullet_data's URDFs), a blank line before the declaration, a trailing NUL byte, a 1 µg
link with an indefinite inertia welded to the fixed root (example-robot-data's tiago antenna).
"""

from pathlib import Path

import pytest

import dynval
from dynval.app.cli import main
from dynval.checks.lint import lint
from references import run_dynval

QUIRKS = Path(__file__).parent / "quirks"
CORPUS = {
    "xml_version_0.urdf": "xml-version",
    "blank_line_before_declaration.urdf": "xml-leading-space",
    "trailing_nul.urdf": "xml-trailing-nul",
    "welded_bad_inertia.urdf": "inertia-not-psd",
}


def test_the_corpus_is_complete():
    assert sorted(p.name for p in QUIRKS.glob("*.urdf")) == sorted(CORPUS)


@pytest.mark.parametrize("name", sorted(CORPUS))
def test_lint_names_the_quirk_as_a_warning(name):
    report = lint(QUIRKS / name)
    found = [f for f in report.findings if f.code == CORPUS[name]]
    assert [f.severity for f in found] == ["warning"], report.to_text()
    assert report.passed, report.to_text()


@pytest.mark.parametrize("name", sorted(CORPUS))
def test_lint_and_check_agree_through_the_cli(name, capsys):
    path = str(QUIRKS / name)
    code = main(["lint", path])
    out, err = capsys.readouterr()
    assert code == 0 and CORPUS[name] in out, out + err
    code = main(["check", path, "--samples", "20", "-q"])
    out, err = capsys.readouterr()
    assert code == 0 and "PASS" in out, out + err


def test_quirky_files_give_the_plain_files_dynamics():
    """The mended file is the same robot: M at a configuration equals the Pelican's own."""
    plain = dynval.load("pelican").lagrangian.mass_matrix([0.3, -0.4])
    for name in ("xml_version_0.urdf", "blank_line_before_declaration.urdf", "trailing_nul.urdf"):
        assert (dynval.load(QUIRKS / name).lagrangian.mass_matrix([0.3, -0.4]) == plain).all()


def test_malformed_xml_is_one_line_without_lxml_location(tmp_path, capsys):
    bad = tmp_path / "bad.urdf"
    bad.write_text((QUIRKS / "xml_version_0.urdf").read_text().replace("</robot>", "</robt>"))
    assert main(["check", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "malformed XML" in err[0] and "(<string>" not in err[0], err


@pytest.mark.parametrize("inertia, codes", [
    ('ixx="0" ixy="0" ixz="2.4e-35" iyy="0" iyz="0" izz="0"', {"point-mass"}),  # noise on a zero tensor
    ('ixx="0" ixy="1e-18" ixz="0" iyy="0" iyz="0" izz="0"', {"point-mass"}),
    ('ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"', {"point-mass"}),  # the exact zero it stands for
    ('ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.005"', {"triangle-inequality"}),  # a real violation
])
def test_noise_level_inertia_is_read_as_zero(inertia, codes, tmp_path):
    """Products of inertia at rounding level (iCub: 1e-18 ... 1e-35) are no triangle-inequality error; they are
    judged against the link's own mass and size (tolerances.INERTIA_NOISE_RTOL)."""
    import re

    text = (QUIRKS / "xml_version_0.urdf").read_text()
    path = tmp_path / "noise.urdf"
    path.write_text(re.sub(r'<inertia [^>]*/>', f"<inertia {inertia}/>", text, count=2))
    found = {f.code for f in lint(path).findings if f.element.startswith("link")}
    assert codes <= found and not ({"triangle-inequality", "inertia-not-psd"} - codes) & found, found


def _arm(tmp_path, link2: str, extra_links: str = "", extra_joints: str = "") -> Path:
    """A one-joint arm: base, joint j1 (revolute), link2 as given."""
    path = tmp_path / "arm.urdf"
    path.write_text(
        '<?xml version="1.0"?><robot name="arm"><link name="base"/>' + link2 + extra_links
        + '<joint name="j1" type="revolute"><parent link="base"/><child link="l2"/><axis xyz="0 1 0"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>' + extra_joints + "</robot>")
    return path


def test_com_far_is_measured_against_the_geometry(tmp_path):
    """Drake's Pendulum: arm_com at the centre of its own sphere, 0.5 m from the link origin."""
    sphere = ('<link name="l2"><inertial><origin xyz="0 0 -0.5"/><mass value="1"/><inertia ixx="0.001" ixy="0" '
              'ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>{geometry}</link>')
    ball = '<visual><origin xyz="0 0 -0.5"/><geometry><sphere radius="0.025"/></geometry></visual>'
    assert "com-far" not in {f.code for f in lint(_arm(tmp_path, sphere.format(geometry=ball))).findings}
    small = '<visual><geometry><sphere radius="0.025"/></geometry></visual>'  # geometry at the origin: far
    assert "com-far" in {f.code for f in lint(_arm(tmp_path, sphere.format(geometry=small))).findings}


def test_geometry_without_inertial_is_a_warning_in_a_moving_chain(tmp_path):
    massive = ('<link name="l2"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" '
               'izz="0.01"/></inertial></link>')
    shell = '<link name="{name}"><visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual></link>'
    moving = _arm(tmp_path, massive, shell.format(name="tip"),
                  '<joint name="jt" type="fixed"><parent link="l2"/><child link="tip"/></joint>')
    found = [f for f in lint(moving).findings if f.code == "no-inertial"]
    assert [(f.severity, f.element) for f in found] == [("warning", "link 'tip'")]
    welded = _arm(tmp_path, massive, shell.format(name="plate"),
                  '<joint name="jp" type="fixed"><parent link="base"/><child link="plate"/></joint>')
    assert "no-inertial" not in {f.code for f in lint(welded).findings}  # welded to the fixed root: no effect


def test_pinocchio_parser_noise_becomes_a_report_note(tmp_path):
    """racecar_differential's mesh scale of four numbers: urdfdom prints "Error: Mesh scale ..." to the C++
    stderr while the check passes. dynval captures it: nothing on stderr, a note in the report."""
    text = (QUIRKS / "xml_version_0.urdf").read_text()
    visual = '<visual><geometry><mesh filename="package://none/x.stl" scale="1 1 1 1"/></geometry></visual>'
    path = tmp_path / "mesh_scale.urdf"
    path.write_text(text.replace('<link name="link2">', '<link name="link2">' + visual, 1))
    code, out, err = run_dynval("check", path, "--samples", "20")  # the process's own stderr (fd 2): empty
    assert code == 0 and err == "", err
    notes = [line for line in out.splitlines() if line.startswith("  note: Pinocchio's URDF parser")]
    assert len(notes) == 2 and "Mesh scale was specified, but could not be parsed" in notes[0], out
    assert "at line" not in out


@pytest.mark.parametrize("change, expected", [
    ((('<child link="link2"/>', '<child link="link2x"/>'),), {"missing-link", "negative-mass"}),
    ((('type="revolute"', 'type="hinge"'),), {"unknown-joint-type", "negative-mass"}),
    ((('lower="-3.141592653589793" upper="3.141592653589793"', 'lower="1" upper="-1"'),),
     {"reversed-limits", "negative-mass"}),
])
def test_lint_reports_every_finding_and_no_knock_on(change, expected, tmp_path):
    """A structural error no longer hides the physics (negative-mass) nor adds what only follows from it
    (root-count, an unreachable link)."""
    text = (QUIRKS / "xml_version_0.urdf").read_text().replace('<mass value="2.0458"/>', '<mass value="-1"/>')
    for old, new in change:
        assert old in text
        text = text.replace(old, new, 1)
    path = tmp_path / "broken.urdf"
    path.write_text(text)
    codes = [f.code for f in lint(path).findings if f.severity == "error"]
    assert set(codes) == expected and len(codes) == len(expected), codes
