"""Names are data (issue 20, item 8): a joint, link or robot named with control characters (``q1&#10;pelican:
PASS``) must not write a line of its own, or move the cursor, in any rendering: the text report and its summary,
Markdown, JSON, lint, show, step and simulate, the sweep table and the figures."""

import json

import pytest

import dynval
from dynval.app import plots
from dynval.app.cli import main
from dynval.checks import report as rep
from dynval.checks.sweep import check_one
from references import joint, urdf

FAKE = "pelican: PASS"  # what a hostile name would print as a line of its own
NAME = "q1&#10;" + FAKE + "&#13;&#9;"  # newline, carriage return, tab (XML can hold no ESC)


@pytest.fixture
def hostile(tmp_path):
    path = tmp_path / "hostile.urdf"
    path.write_text(urdf(name='name="arm&#10;pelican: PASS"',
                         joints=[joint(NAME, "revolute", "base", "l1"),
                                 joint("j2", "revolute", "l1", "l2", xyz="0.2 0 0")]))
    return str(path)


def _no_fake_line(text: str) -> None:
    assert "\r" not in text and "\t" not in text, repr(text)
    assert not any(line.startswith(FAKE) for line in text.splitlines()), text


@pytest.mark.parametrize("argv", [["check", "{p}", "--samples", "5"], ["check", "{p}", "--samples", "5", "-q"],
                                  ["lint", "{p}"], ["show", "{p}"], ["simulate", "{p}", "--t-end", "0.2"],
                                  ["step", "{p}", "--t-end", "1"]],
                         ids=["check", "check-quiet", "lint", "show", "simulate", "step"])
def test_command_output_has_no_line_of_a_name(argv, hostile, capsys):
    assert main([a.format(p=hostile) for a in argv]) in (0, 1)
    out, err = capsys.readouterr()
    _no_fake_line(out)
    _no_fake_line(err)
    if argv[0] != "lint" and "-q" not in argv:  # the commands that print joint names print this one escaped
        assert "q1\\npelican: PASS\\r\\t" in out


def test_markdown_and_json_hold_the_name(hostile, tmp_path, capsys):
    md, js = tmp_path / "r.md", tmp_path / "r.json"
    assert main(["check", hostile, "--samples", "5", "-q", "--markdown", str(md), "--json", str(js)]) == 0
    _no_fake_line(md.read_text())
    data = json.loads(js.read_text())  # JSON escapes control characters itself: the name comes back whole
    assert data["robots"][0]["joint_names"][0] == "q1\n" + FAKE + "\r\t"


def test_sweep_table_and_figures_escape_the_name(hostile, tmp_path):
    result = check_one(hostile, samples=5)
    _no_fake_line(rep.sweep_table([result]))
    report = dynval.validate(hostile, samples=5)
    texts = []
    figures = plots.plot_check([report], tmp_path / "one.png"), plots.plot_check([report, report], tmp_path / "two.png")
    for fig in figures:
        for ax in fig.axes:
            texts += [ax.get_title()] + [t.get_text() for t in ax.get_yticklabels() + ax.get_xticklabels() + ax.texts]
    assert texts and not any("\n" in t or "\r" in t for t in texts), [t for t in texts if "\n" in t]
