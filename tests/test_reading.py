"""Reading a file before anything else does: limits on depth and size that keep a URDF away from what crashes
Pinocchio's reader, documents in UTF-16 and UTF-32, and what ``dynval.load`` / ``lint`` / ``joint_vector`` do
with arguments of the wrong kind (issue 20, items 1, 9, 10, 15)."""

import math
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from lxml import etree

import dynval
import dynval.constants
from dynval.app.cli import main
from dynval.checks.lint import lint
from dynval.errors import DynvalError, ParameterError
from dynval.formats.schema import MAX_LINKS, MAX_TREE_DEPTH
from dynval.model.catalogue import example_robot_data as erd
from references import chain, time_limit, urdf

SRC = Path(dynval.__file__).resolve().parents[1]


def _run(code: str, *args) -> subprocess.CompletedProcess:
    """``code`` in a fresh interpreter (a crash there is a return code, not the end of the test run)."""
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code), *map(str, args)], capture_output=True,
                          text=True, timeout=120, env={"PYTHONPATH": str(SRC), "PATH": "/usr/bin:/bin"})


# --------------------------------------------------------------------------- item 1: depth and size


def test_the_chain_that_crashed_pinocchio_is_one_line_and_exit_2(tmp_path):
    """6000 fixed joints in a chain: before, ``dynval check`` died in pin.buildModelFromUrdf (SIGSEGV)."""
    path = tmp_path / "chain6000.urdf"
    path.write_text(chain(6000))
    done = _run("import sys; from dynval.app.cli import main; sys.exit(main(['check', sys.argv[1], '--samples', '5']))",
                path)
    err = done.stderr.strip().splitlines()
    assert done.returncode == 2, done.stderr[-500:]
    assert len(err) == 1 and "more than MAX_LINKS = 2000" in err[0] and "link 'c0l2000'" in err[0]


@pytest.mark.parametrize("moving", [None, "revolute", "prismatic"])
def test_depth_limit_names_the_link_where_it_is_crossed(tmp_path, moving):
    """MAX_TREE_DEPTH joints below the root load; one more is refused (load and lint), naming that link."""
    for depth in (MAX_TREE_DEPTH, MAX_TREE_DEPTH + 1):
        path = tmp_path / f"chain{depth}.urdf"
        path.write_text(chain(depth, moving))
        codes = {f.code: f for f in lint(path).findings}
        if depth == MAX_TREE_DEPTH:
            assert "too-deep" not in codes
            assert dynval.load(path).model.n == (1 if moving is None else depth)
            continue
        assert codes["too-deep"].element == f"link 'c0l{depth}'" and codes["too-deep"].value == depth
        with pytest.raises(DynvalError, match=f"link 'c0l{depth}': is {depth} joints below the root link 'base', "
                                              f"more than MAX_TREE_DEPTH = {MAX_TREE_DEPTH}"):
            dynval.load(path)
        assert main(["lint", str(path)]) == 1


def test_a_wide_tree_is_bounded_by_the_link_count(tmp_path):
    """MAX_LINKS links on one root load (a tree 1 deep); one more is refused, naming the link that crossed it."""
    text = chain(1, width=MAX_LINKS - 1)  # the root and MAX_LINKS - 1 children
    (tmp_path / "ok.urdf").write_text(text)
    assert "too-large" not in {f.code for f in dynval.formats.schema.check_document(etree.fromstring(text.encode()))}
    (tmp_path / "big.urdf").write_text(chain(1, width=MAX_LINKS))
    with pytest.raises(DynvalError, match=f"link 'c{MAX_LINKS - 1}l1': the document has {MAX_LINKS + 1} <link> "
                                          f"elements, more than MAX_LINKS = {MAX_LINKS}"):
        dynval.load(tmp_path / "big.urdf")


def _depth_and_links(path) -> tuple[int, int]:
    root = etree.parse(str(path)).getroot()
    parent = {j.find("child").get("link"): j.find("parent").get("link") for j in root.findall("joint")}
    def depth(link):
        n = 0
        while link in parent:
            link, n = parent[link], n + 1
        return n
    return max((depth(link.get("name")) for link in root.findall("link")), default=0), len(root.findall("link"))


def test_the_limits_are_far_above_every_example_robot_data_model():
    """The deepest example-robot-data chain (21, tiago) and its largest file (130 links, tiago_dual) sit at a
    tenth of the limits or less: a real robot never meets them."""
    sizes = {name: _depth_and_links(erd.urdf_path(name)) for name in erd.ZOO}
    assert max(d for d, _ in sizes.values()) == 21 and max(n for _, n in sizes.values()) == 130
    assert 10 * 21 <= MAX_TREE_DEPTH and 10 * 130 <= MAX_LINKS


def test_the_depth_limit_is_below_the_crash_even_on_a_1_mib_thread_stack(tmp_path):
    """Pinocchio builds a chain MAX_TREE_DEPTH deep in a thread with a 1 MiB stack (measured: it dies at 450-481
    links there, at 3750-3781 on 8 MiB): the limit holds for threads with small stacks, not only the main one."""
    path = tmp_path / "deepest.urdf"
    path.write_text(chain(MAX_TREE_DEPTH, "revolute"))
    done = _run("""
        import sys, threading
        import pinocchio as pin
        out = []
        threading.stack_size(1 << 20)
        t = threading.Thread(target=lambda: out.append(pin.buildModelFromUrdf(sys.argv[1]).nq))
        t.start(); t.join()
        print(out[0])
        """, path)
    assert done.returncode == 0 and done.stdout.split() == [str(MAX_TREE_DEPTH)], done.stderr[-300:]


# --------------------------------------------------------------------------- item 9: encodings

ENCODINGS = {  # name: (codec, byte-order mark written before the text)
    "utf-16-le-bom": ("utf-16-le", b"\xff\xfe"), "utf-16-be-bom": ("utf-16-be", b"\xfe\xff"),
    "utf-16-le": ("utf-16-le", b""), "utf-16-be": ("utf-16-be", b""),
    "utf-32-le-bom": ("utf-32-le", b"\xff\xfe\x00\x00"), "utf-32-be": ("utf-32-be", b""),
    "utf-8-bom": ("utf-8", b"\xef\xbb\xbf"), "latin-1": ("latin-1", b""),
}
# a non-ASCII name (read differently by a reader that takes latin-1 bytes as UTF-8) and trailing NULs (a quirk
# Pinocchio accepts, reported the same in every encoding)
TEXT = urdf(name='name="t\u00e9"').replace("j2", "j\u00e92") + "\x00\x00"


def _model_facts(model) -> dict:
    return {"names": model.joint_names, "parent": model.parent, "placement": model.placement.tolist(),
            "mass": model.mass.tolist(), "com": model.com.tolist(), "inertia": model.inertia.tolist(),
            "axes": model.axes.tolist(), "name": model.name}


@pytest.fixture(scope="module")
def utf8_robot(tmp_path_factory):
    path = tmp_path_factory.mktemp("utf8") / "arm.urdf"
    path.write_bytes(TEXT.encode("utf-8"))
    return dynval.load(path)


@pytest.mark.parametrize("name", list(ENCODINGS))
def test_every_encoding_reads_as_the_utf8_file(name, tmp_path, utf8_robot):
    """The same document in UTF-16, UTF-32 (with a BOM or without), UTF-8 with a BOM and latin-1 (declared):
    the same Model, the same lint findings (BE: no NUL warning of its own), and Pinocchio's M the same."""
    codec, bom = ENCODINGS[name]
    path = tmp_path / f"arm-{name}.urdf"
    path.write_bytes(bom + TEXT.replace('<?xml version="1.0"?>', f'<?xml version="1.0" encoding="{codec}"?>')
                     .encode(codec))
    robot = dynval.load(path)
    assert _model_facts(robot.model) == _model_facts(utf8_robot.model)
    assert robot.joint_names == ("j1", "j\u00e92")
    findings = sorted((f.code, f.element) for f in lint(path).findings)
    assert findings == sorted((f.code, f.element) for f in lint(utf8_robot.urdf_path).findings)
    assert ("xml-trailing-nul", "document") in findings
    q = np.random.default_rng(3).uniform(-1, 1, (4, 2))
    np.testing.assert_array_equal(robot.pinocchio.mass_matrix(q), utf8_robot.pinocchio.mass_matrix(q))
    assert robot.name == f"arm-{name}.urdf (t\u00e9)" and robot.source == str(path.resolve())


def test_pinocchio_reads_the_utf8_copy_from_the_cache_whatever_the_file_name(tmp_path):
    """A file name of 240 characters (the cache's name adds 22: over the file system's 255 without a cut)."""
    path = tmp_path / ("n" * 240 + ".urdf")
    path.write_bytes(urdf().encode("utf-16"))
    robot = dynval.load(path)
    assert robot.urdf_path.read_bytes() == urdf().encode("utf-8") and len(robot.urdf_path.name) < 100
    assert robot.source == str(path) and any("utf-16-le file: Pinocchio reads its UTF-8" in n for n in robot.notes)


def test_a_utf16_file_is_checked_like_its_utf8_twin(tmp_path):
    path = tmp_path / "pelican16.urdf"
    path.write_bytes(dynval.model.catalogue.get("pelican").render().encode("utf-16"))
    with time_limit(60):
        report = dynval.validate(str(path), samples=10)
    assert report.passed and len(report.checks) >= 20


@pytest.mark.parametrize("data, message", [
    (b"\xff\xfe" + '<robot name="t"/>'.encode("utf-16-le") + b"\x00", "not utf-16-le text (byte 36: truncated data)"),
    (b"\xfe\xff\xd8\x00\x00<", "not utf-16-be text (byte 2: illegal UTF-16 surrogate)"),
    (b'<?xml version="1.0" encoding="UTF-16"?><robot name="t"/>', "names utf-16, but the file is 8-bit text"),
    (b'<?xml version="1.0" encoding="klingon"?><robot name="t"/>', "names an unknown encoding 'klingon'"),
    (b'<?xml version="1.0" encoding="rot13"?><robot name="t"/>', "names 'rot-13', not a text encoding"),
    (b'<?xml version="1.0" encoding="ascii"?><robot name="t\xe9"/>', "malformed XML"),
])
def test_text_that_is_not_in_its_encoding_is_one_line(data, message, tmp_path):
    path = tmp_path / "bad.urdf"
    path.write_bytes(data)
    with pytest.raises(DynvalError) as info:
        dynval.load(path)
    assert message in str(info.value) and "\n" not in str(info.value)


def test_entities_hidden_in_utf16_are_refused_before_parsing():
    text = '<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aa">]><robot name="&a;"><link name="a"/></robot>'
    with pytest.raises(DynvalError, match="entity declarations are refused"):
        dynval.formats.urdf.parse_xml(text.encode("utf-16"))


# --------------------------------------------------------------------------- item 10: arguments


class _Path:
    def __init__(self, path):
        self.path = path

    def __fspath__(self):
        return self.path


HOSTILE_TARGETS = [None, 5, 2.5, [], {}, ("pelican",), object(), b"pelican", bytearray(b"pelican"),
                   _Path(b"pelican"), "", "pel\x00ican", "x" * 5000, "x" * 5000 + ".urdf", "a/" * 2500,
                   Path("y" * 300 + ".urdf"), "/tmp/" + "z" * 300 + "/r.urdf", "line\nbreak.urdf"]


@pytest.mark.parametrize("value", HOSTILE_TARGETS, ids=lambda v: f"{type(v).__name__}-{repr(v)[:12]}")
@pytest.mark.parametrize("how", ["load", "lint", "cli"])
def test_a_target_of_the_wrong_kind_is_one_line(value, how, capsys):
    """None, numbers, containers, bytes, an empty name, a NUL, 5000 characters: one short line, never a traceback;
    a value of the wrong type names the argument and what is accepted."""
    if how == "cli":
        if not isinstance(value, (str, Path)) or "\x00" in str(value):
            pytest.skip("a command line holds strings without NUL")
        assert main(["check", str(value)]) == 2
        message = capsys.readouterr().err.strip()
    else:
        with pytest.raises(DynvalError) as info:
            (dynval.load if how == "load" else lint)(value)
        message = str(info.value)
        if not isinstance(value, (str, Path)) or not str(value) or "\x00" in str(value):
            argument = "dynval.load: name_or_path" if how == "load" else "target"
            assert message.startswith(f"{argument} must be a robot name or a URDF path (str or os.PathLike), got ")
    assert "\n" not in message and len(message) < 400, message


def test_a_path_in_a_path_like_object_is_accepted():
    assert dynval.load(_Path("pelican")).name == "pelican"


HOSTILE_VALUES = ["abc", "", None, math.nan, -math.inf, math.inf, np.nan, "nan", [1.0, 2.0], {}, object(),
                  complex(1, 2), np.array([1.0, 2.0]), np.float64("nan")]


@pytest.mark.parametrize("value", HOSTILE_VALUES, ids=lambda v: f"{type(v).__name__}-{repr(v)[:10]}")
def test_joint_vector_refuses_what_is_not_a_finite_number(value):
    robot = dynval.load("pelican")
    with pytest.raises(ParameterError) as info:
        robot.joint_vector({"q1": 0.5, "q2": value}, "pose 'up'")
    message = str(info.value)
    assert message.startswith("pose 'up': joint 'q2' must be ") and "\n" not in message


@pytest.mark.parametrize("values", [[("q1", 1.0)], 5, "q1", None])
def test_joint_vector_wants_a_mapping(values):
    with pytest.raises(ParameterError, match="pose: expected {joint name: value}, got "):
        dynval.load("pelican").joint_vector(values)


def test_joint_vector_takes_numbers_of_any_numeric_type():
    q = dynval.load("pelican").joint_vector({"q1": np.float32(0.5), "q2": 1})
    assert q.tolist() == [0.5, 1.0]


# --------------------------------------------------------------------------- item 15: the constant


def test_standard_gravity_lives_in_the_foundation_and_the_catalogue_re_exports_it(tmp_path):
    assert dynval.model.catalogue.STANDARD_GRAVITY is dynval.constants.STANDARD_GRAVITY == 9.81
    (tmp_path / "arm.urdf").write_text(urdf())
    assert dynval.load(tmp_path / "arm.urdf").gravity.tolist() == [0.0, 0.0, -9.81]
