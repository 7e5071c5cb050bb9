"""What the tests share, written out from the books and by hand, never computed by dynval: the robot lists the
fixtures run over, closed forms, the state sampler of the tests, small URDFs, the classes of bad input (also the
README's table), the fuzzers' random trees, and two harness helpers (a time limit, the CLI in a process).

Test modules import only this module and conftest.py's fixtures, never one another
(tests/test_architecture.py holds it).

Bad input: each :class:`Case` builds its input in a temporary directory and states the expected outcome:
- ``refused``: loading raises a DynvalError whose one-line message contains ``expect``
  (the CLI exits 2);
- ``lint:CODE``: the file loads, ``dynval lint`` reports finding CODE;
- ``blocked:CODE``: as lint, and ``dynval check`` / ``validate`` refuse it (exit 2);
- ``unphysical:CODE``: ``dynval lint`` reports CODE, and ``dynval.load`` already refuses the file, with the
  message ``dynval check`` gives (exit 2): no engine can compute with it;
- ``accepted``: loads and validates.
"""

import contextlib
import math
import os
import signal
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from hypothesis import strategies as st

from dynval.model import catalogue
from dynval.model.catalogue import example_robot_data as erd
from dynval.model.catalogue import urdf_writer as uw

#: every catalogue robot, by name (the ``robot`` fixture's parameters)
CATALOGUE = list(catalogue.definitions())
#: the example-robot-data files that cannot be checked, each with its reason (a regex of the refusal): broken
#: or singular data, or a model Pinocchio cannot build. Every other file must pass (tests/test_equivalence.py).
ZOO_UNCHECKABLE = {
    "alex_psyonic_hands": "mimics a missing joint 'index_q1'",  # <mimic> names a joint the file lacks
    "ur_ur3": "<robot> has no name attribute",  # urdfdom (Pinocchio) refuses it too
    "romeo_laas_small": "link 'body': inertia has a negative principal moment",  # -0.02 kg m^2 on the trunk
}
#: the example-robot-data models and catalogue robots MuJoCo's compiler refuses (measured with mujoco 4.1.0), by
#: the words of its message: a principal-moment triple against the triangle inequality (A + B >= C), or a
#: placeholder inertia on a dummy link that is not positive definite
MUJOCO_REFUSES = {
    **dict.fromkeys(["allegro_left_hand", "allegro_right_hand", "anymal_c", "pr2", "romeo_small", "puma560"],
                    "inertia must satisfy A \\+ B >= C"),
    **dict.fromkeys(["anymal", "anymal_kinova", "b1", "b1_z1", "go1", "hyq", "icub", "icub_reduced", "finger_edu",
                     "tiago", "tiago_dual", "tiago_no_hand"], "inertia must have positive eigenvalues"),
}
#: every fixed-base example-robot-data model (the ``zoo_robot`` fixture's parameters)
ZOO_FIXED = [name for name, e in erd.ZOO.items() if e.fixed_base and name not in ZOO_UNCHECKABLE]
#: the engines every robot has, by attribute name of :class:`dynval.Robot` (the ``engine`` fixture's parameters)
ENGINE_NAMES = ["pinocchio", "lagrangian"]


def random_states(robot, rng, N=8):
    """Random (q, qd, qdd) batches of shape (N, n) in a moderate range."""
    n = robot.nq
    return (rng.uniform(-1.5, 1.5, (N, n)), rng.uniform(-2, 2, (N, n)), rng.uniform(-3, 3, (N, n)))


def kelly_pelican(p, q, qd):
    """Kelly, Santibanez & Loria, ch. 5: M(q), C(q, qd) (Christoffel), g(q) of the Pelican,
    for one configuration q (2,) and velocity qd (2,); ``p`` the catalogue parameters."""
    m1, m2, l1, lc1, lc2, I1, I2, g = (p[k] for k in ("m1", "m2", "l1", "lc1", "lc2", "I1", "I2", "g"))
    q1, q2 = q
    qd1, qd2 = qd
    c2, s2 = math.cos(q2), math.sin(q2)
    M = np.array([
        [m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + I1 + I2, m2 * (lc2**2 + l1 * lc2 * c2) + I2],
        [m2 * (lc2**2 + l1 * lc2 * c2) + I2, m2 * lc2**2 + I2],
    ])
    h = m2 * l1 * lc2 * s2
    C = np.array([[-h * qd2, -h * (qd1 + qd2)], [h * qd1, 0.0]])
    G = np.array([(m1 * lc1 + m2 * l1) * g * math.sin(q1) + m2 * lc2 * g * math.sin(q1 + q2),
                  m2 * lc2 * g * math.sin(q1 + q2)])
    return M, C, G


#: the same closed form as a user's model file for ``dynval check-model`` (Python source with M, C, g), its entry
#: c21 a placeholder: ``{c21}`` = "qd[0]" is Kelly's, "qd[1]" the published mistake (pitfalls.md)
KELLY = '''
import math
import numpy as np

m1, m2, l1, lc1, lc2, I1, I2, g0 = 6.5225, 2.0458, 0.26, 0.0983, 0.0229, 0.1213, 0.0116, 9.81
g_value = 9.81  # a number: not a function, ignored


def M(q):
    c2 = math.cos(q[1])
    return np.array([[m1*lc1**2 + m2*(l1**2 + lc2**2 + 2*l1*lc2*c2) + I1 + I2, m2*(lc2**2 + l1*lc2*c2) + I2],
                     [m2*(lc2**2 + l1*lc2*c2) + I2, m2*lc2**2 + I2]])


def C(q, qd):
    h = m2*l1*lc2*math.sin(q[1])
    return np.array([[-h*qd[1], -h*(qd[0] + qd[1])], [h*{c21}, 0.0]])


def g(q):
    return np.array([(m1*lc1 + m2*l1)*g0*math.sin(q[0]) + m2*lc2*g0*math.sin(q[0] + q[1]),
                     m2*lc2*g0*math.sin(q[0] + q[1])])
'''


def kelly_model(c21="qd[0]", **numbers) -> dict:
    """The functions M, C, g of :data:`KELLY` with c21 and any of its numbers (m1, l1, ...) replaced."""
    src = KELLY.format(c21=c21) + "".join(f"\n{k} = {v!r}\n" for k, v in numbers.items())
    ns = {}
    exec(src, ns)
    return {k: ns[k] for k in ("M", "C", "g")}


# ---------------------------------------------------------------- small URDFs and the classes of bad input

GOOD_LINK = ('<link name="{name}"><inertial><origin xyz="0.1 0 0" rpy="0 0 0"/><mass value="{mass}"/>'
             '<inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial></link>')


def urdf(links=None, joints=None, extra="", name='name="t"', head=""):
    """A small valid 2-joint arm, with pieces replaceable."""
    if links is None:
        links = ['<link name="base"/>', GOOD_LINK.format(name="l1", mass=1, ixx=0.01, iyy=0.01, izz=0.01),
                 GOOD_LINK.format(name="l2", mass=0.5, ixx=0.005, iyy=0.005, izz=0.005)]
    if joints is None:
        joints = [joint("j1", "revolute", "base", "l1"), joint("j2", "revolute", "l1", "l2", xyz="0.2 0 0")]
    return f'<?xml version="1.0"?>{head}<robot {name}>' + "".join(links) + "".join(joints) + extra + "</robot>"


#: a palm, a wrist and two fingers, the right one mimicking the left with gain -1.5 and offset 0.001 (m)
GRIPPER = """<?xml version="1.0"?>
<robot name="gripper">
  <link name="palm"><inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
  </inertial></link>
  <link name="wrist"><inertial><origin xyz="0 0 0.05"/><mass value="0.5"/>
    <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.001"/></inertial></link>
  <link name="left"><inertial><origin xyz="0 0.01 0.03"/><mass value="0.1"/>
    <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="2e-5"/></inertial></link>
  <link name="right"><inertial><origin xyz="0 -0.01 0.03" rpy="0.2 0 0"/><mass value="0.12"/>
    <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1.2e-4" iyz="0" izz="3e-5"/></inertial></link>
  <joint name="wrist_roll" type="revolute"><parent link="palm"/><child link="wrist"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="5" velocity="3"/></joint>
  <joint name="left_finger" type="prismatic"><parent link="wrist"/><child link="left"/>
    <origin xyz="0 0.02 0.1"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
    <dynamics damping="0.3"/></joint>
  <joint name="right_finger" type="prismatic"><parent link="wrist"/><child link="right"/>
    <origin xyz="0 -0.02 0.1"/><axis xyz="0 1 0"/><limit lower="-0.04" upper="0" effort="20" velocity="0.2"/>
    <dynamics damping="0.2"/><mimic joint="left_finger" multiplier="-1.5" offset="0.001"/></joint>
</robot>
"""

LIMIT = '<limit lower="-1" upper="1" effort="10" velocity="2"/>'


def joint(name, jtype, parent, child, xyz="0 0 0", axis="0 0 1", limit=LIMIT, extra=""):
    return (f'<joint name="{name}" type="{jtype}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{xyz}" rpy="0 0 0"/><axis xyz="{axis}"/>{limit}{extra}</joint>')


def link(name="l2", mass=0.5, ixx=0.005, iyy=0.005, izz=0.005):
    return GOOD_LINK.format(name=name, mass=mass, ixx=ixx, iyy=iyy, izz=izz)


def base_links(l2):
    return ['<link name="base"/>', link("l1", 1, 0.01, 0.01, 0.01), l2]


def base_joints(j2):
    return [joint("j1", "revolute", "base", "l1"), j2]


@dataclass(frozen=True)
class Case:
    id: str
    what: str
    expect: str  # "refused", "lint:CODE", "blocked:CODE", "unphysical:CODE", "accepted"
    message: str  # substring of the error message, or "" for lint/accepted
    make: Callable  # tmp_path -> str (URDF text) or a Path / name


def write(text):
    return lambda tmp: text


def with_link2(**attributes):
    """The arm with its second link's mass or inertia replaced (see :func:`link`)."""
    return lambda tmp: urdf(links=base_links(link(**attributes)))


def with_joint2(jtype="revolute", parent="l1", child="l2", **options):
    """The arm with its second joint replaced (see :func:`joint`)."""
    return lambda tmp: urdf(joints=base_joints(joint("j2", jtype, parent, child, **options)))


def target(case, tmp_path) -> str:
    """The path of the case's input: its URDF text written to ``tmp_path``, or the path it made."""
    made = case.make(tmp_path)
    if isinstance(made, str):
        path = tmp_path / f"{case.id}.urdf"
        path.write_text(made)
        return str(path)
    return str(made)


def _fifo(tmp):
    path = tmp / "fifo"
    if not path.exists():
        os.mkfifo(path)
    return path


def chain(depth, moving=None, width=1):
    """A robot of ``depth`` links in a chain below a root, ``width`` side by side: each chain's first joint
    revolute, then joints of type ``moving`` (fixed when None)."""
    links, joints = ['<link name="base"/>'], []
    for w in range(width):
        for i in range(1, depth + 1):
            links.append(link(f"c{w}l{i}", 0.5, 0.005, 0.005, 0.005))
            parent = "base" if i == 1 else f"c{w}l{i - 1}"
            jtype = "revolute" if i == 1 else (moving or "fixed")
            joints.append(joint(f"c{w}j{i}", jtype, parent, f"c{w}l{i}", xyz="0.01 0 0",
                                limit="" if jtype == "fixed" else LIMIT))
    return urdf(links=links, joints=joints)


def encoded(encoding, bom=b""):
    """The small arm written in ``encoding`` (its XML declaration saying so), ``bom`` first."""
    def make(tmp):
        path = tmp / f"arm-{encoding}.urdf"
        text = urdf().replace('<?xml version="1.0"?>', f'<?xml version="1.0" encoding="{encoding}"?>')
        path.write_bytes(bom + text.encode(encoding))
        return path
    return make


CASES = [
    Case("missing-file", "a path that does not exist", "refused", "no such URDF file",
         lambda tmp: tmp / "missing.urdf"),
    Case("directory", "a directory instead of a file", "refused", "not a regular file", lambda tmp: tmp),
    Case("empty-file", "an empty file", "refused", "malformed XML", write("")),
    Case("malformed-xml", "an unclosed tag", "refused", "malformed XML", write("<robot name='t'><link name='a'>")),
    Case("truncated", "a valid file cut in half", "refused", "malformed XML", lambda tmp: urdf()[: len(urdf()) // 2]),
    Case("wrong-root", "root element is not <robot>", "refused", "expected <robot>", write("<robt name='t'/>")),
    Case("robot-without-name", "<robot> without a name", "refused", "no name attribute", lambda tmp: urdf(name="")),
    Case("billion-laughs", "nested entity expansion", "refused", "entity declarations are refused",
         write('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">'
               '<!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;">]><robot name="&c;"><link name="a"/></robot>')),
    Case("xxe-local-file", "an external entity reading /etc/passwd", "refused", "entity declarations are refused",
         write('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY x SYSTEM "file:///etc/passwd">]>'
               '<robot name="&x;"><link name="a"/></robot>')),
    Case("xxe-fifo", "an external entity on a FIFO (reading it would hang)", "refused",
         "entity declarations are refused",
         lambda tmp: f'<?xml version="1.0"?><!DOCTYPE r [<!ENTITY x SYSTEM "file://{_fifo(tmp)}">]>'
                     '<robot name="&x;"><link name="a"/></robot>'),
    Case("external-dtd", "an external DTD on a FIFO (never loaded)", "accepted", "",
         lambda tmp: urdf(head=f'<!DOCTYPE robot SYSTEM "file://{_fifo(tmp)}">')),
    Case("no-moving-joints", "a robot with one link and no joints", "blocked:no-moving-joints", "",
         write('<robot name="t"><link name="a"/></robot>')),
    Case("deep-nesting", "10 000 nested elements", "refused", "malformed XML",
         write('<robot name="t"><link name="a"/>' + "<x>" * 10000 + "</x>" * 10000 + "</robot>")),
    Case("no-links", "a robot without links", "refused", "has no <link>", write('<robot name="t"/>')),
    Case("link-without-name", "a <link> without a name", "refused", "has no name",
         lambda tmp: urdf(links=base_links("<link/>"))),
    Case("duplicate-link", "two links with one name", "refused", "defined twice",
         lambda tmp: urdf(links=base_links(link()) + [link("l2")])),
    Case("duplicate-joint", "two joints with one name", "refused", "defined twice",
         lambda tmp: urdf(links=base_links(link()) + [link("l3")],
                          joints=base_joints(joint("j2", "revolute", "l1", "l2"))
                          + [joint("j2", "revolute", "l2", "l3")])),
    Case("unknown-joint-type", "type='banana'", "refused", "not a URDF joint type", with_joint2("banana")),
    Case("floating-joint", "a floating joint below the root link (a free-flyer must be the root's only joint)",
         "refused", "root link's only joint", with_joint2("floating", limit="")),
    Case("planar-joint", "a planar joint (Pinocchio: nq = 4)", "refused", "not supported",
         with_joint2("planar", limit="")),
    Case("missing-link-reference", "a joint naming a link that does not exist", "refused", "missing child link 'nope'",
         with_joint2(child="nope")),
    Case("missing-parent-element", "a joint without <parent>", "refused", "has no <parent",
         lambda tmp: urdf(joints=base_joints('<joint name="j2" type="fixed"><child link="l2"/></joint>'))),
    Case("self-loop", "a joint whose parent is its child", "refused", "to itself",
         with_joint2(parent="l2", child="l2")),
    Case("closed-loop", "a link with two parent joints", "refused", "two parent joints",
         lambda tmp: urdf(joints=base_joints(joint("j2", "revolute", "l1", "l2"))
                          + [joint("j3", "revolute", "base", "l2")])),
    Case("two-roots", "a link attached to nothing", "refused", "exactly one root link",
         lambda tmp: urdf(links=base_links(link()) + [link("orphan")])),
    Case("cycle", "links joined in a ring", "refused", "exactly one root link",
         lambda tmp: urdf(links=[link("a"), link("b")],
                          joints=[joint("j1", "revolute", "a", "b"), joint("j2", "revolute", "b", "a")])),
    Case("mass-not-a-number", 'mass value="abc"', "refused", "<mass value>='abc' is not a number",
         with_link2(mass="abc")),
    Case("mass-nan", 'mass value="nan"', "refused", "is not finite", with_link2(mass="nan")),
    Case("inertia-inf", 'ixx="inf"', "refused", "<inertia ixx>='inf' is not finite", with_link2(ixx="inf")),
    Case("inertia-missing-attribute", "<inertia> without izz (yourdfpy would use 1, urdfdom drops the inertial)",
         "refused", "<inertia izz> is missing",
         lambda tmp: urdf(links=base_links(link().replace(' izz="0.005"', "")))),
    Case("inertial-without-mass", "<inertial> without <mass>", "refused", "has no <mass>",
         lambda tmp: urdf(links=base_links(link().replace('<mass value="0.5"/>', "")))),
    Case("origin-wrong-count", 'origin xyz="0 0"', "refused", "needs 3 number(s)", with_joint2(xyz="0 0")),
    Case("axis-not-a-number", 'axis xyz="0 0 z"', "refused", "is not a number", with_joint2(axis="0 0 z")),
    Case("zero-axis", 'axis xyz="0 0 0"', "refused", "is zero", with_joint2(axis="0 0 0")),
    Case("axis-squares-overflow", 'axis xyz="0 1.7976931348623157e308 0" (Pinocchio normalises it to zero)',
         "refused", "its squared norm overflows double precision", with_joint2(axis="0 1.7976931348623157e308 0")),
    Case("reversed-limits", "lower > upper", "refused", "lower limit 1 > upper limit -1",
         with_joint2(limit='<limit lower="1" upper="-1" effort="1" velocity="1"/>')),
    Case("revolute-without-limit", "a revolute joint without <limit>", "refused", "needs a <limit>",
         with_joint2(limit="")),
    Case("limit-without-effort", "<limit> without effort (urdfdom refuses)", "refused", "<limit effort> is missing",
         with_joint2(limit='<limit lower="-1" upper="1" velocity="1"/>')),
    Case("negative-damping", '<dynamics damping="-1">', "refused", "would add energy",
         with_joint2(extra='<dynamics damping="-1"/>')),
    Case("mimic-missing-joint", "a mimic of a joint that does not exist", "refused", "mimics a missing joint",
         with_joint2(extra='<mimic joint="nope"/>')),
    Case("rotor-inertia-nan", "a transmission with drake:rotor_inertia='nan'", "refused", "is not finite",
         lambda tmp: urdf(extra='<transmission name="t1"><joint name="j1"/><actuator name="m">'
                                '<drake:rotor_inertia value="nan"/></actuator></transmission>',
                          name='name="t" xmlns:drake="http://drake.mit.edu"')),
    Case("negative-mass", "mass -1 kg (Pinocchio gives M = -4e60)", "unphysical:negative-mass", "",
         with_link2(mass=-1)),
    Case("indefinite-inertia", "an inertia with a negative principal moment", "unphysical:inertia-not-psd", "",
         with_link2(izz=-0.005)),
    Case("massless-subtree", "a joint moving nothing with mass (M singular: qdd not checked)",
         "lint:massless-subtree", "",
         lambda tmp: urdf(links=base_links('<link name="l2"/>'))),
    Case("triangle-inequality", "principal moments 0.001 + 0.001 < 0.005", "lint:triangle-inequality", "",
         with_link2(ixx=0.001, iyy=0.001)),
    Case("inertia-typo-100x", "an inertia 100x too large for the mass and size", "lint:implausible-inertia", "",
         lambda tmp: urdf(links=base_links(link(mass=0.5, ixx=0.5, iyy=0.5, izz=0.5).replace(
             "</link>", '<collision><geometry><box size="0.2 0.05 0.05"/></geometry></collision></link>')))),
    Case("com-far-outside", "a CoM 5 m from a 0.2 m link", "lint:com-far", "",
         lambda tmp: urdf(links=['<link name="base"/>', link("l1").replace('xyz="0.1 0 0"', 'xyz="5 0 0"'), link()])),
    Case("massless-link-with-inertia", "mass 0 with a non-zero inertia", "lint:massless-with-inertia", "",
         with_link2(mass=0)),
    Case("point-mass", "zero inertia tensor (fine for CRBA)", "lint:point-mass", "", with_link2(ixx=0, iyy=0, izz=0)),
    Case("non-unit-axis", 'axis xyz="0 0 2" (normalised, as Pinocchio does)', "lint:non-unit-axis", "",
         with_joint2(axis="0 0 2")),
    Case("mimic-joint", "a mimic joint (follows its source: no coordinate of its own)", "lint:mimic", "",
         with_joint2(extra='<mimic joint="j1"/>')),
    Case("mimic-loop", "two joints mimicking each other", "refused", "mimics itself through",
         lambda tmp: urdf(joints=[joint("j1", "revolute", "base", "l1", extra='<mimic joint="j2"/>'),
                                  joint("j2", "revolute", "l1", "l2", extra='<mimic joint="j1"/>')])),
    Case("mesh-on-fifo", "a mesh file that is a FIFO (meshes are never opened)", "accepted", "",
         lambda tmp: urdf(links=base_links(link().replace(
             "</link>", f'<visual><geometry><mesh filename="file://{_fifo(tmp)}"/></geometry></visual></link>')))),
    Case("deep-fixed-chain", "a chain of 300 links under one moving joint (4000 crash Pinocchio's reader)",
         "refused", "more than MAX_TREE_DEPTH = 256", lambda tmp: chain(300)),
    Case("deep-moving-chain", "a chain of 300 revolute joints", "refused", "more than MAX_TREE_DEPTH = 256",
         lambda tmp: chain(300, "revolute")),
    Case("too-many-links", "2001 links on one root (Pinocchio: 10 000 take 50 s, 30 000 over 5 min)", "refused",
         "more than MAX_LINKS = 2000", lambda tmp: chain(1, width=2000)),
    Case("utf-16-le", "the arm in UTF-16 little-endian, with a BOM", "accepted", "", encoded("utf-16-le", b"\xff\xfe")),
    Case("utf-16-be", "the arm in UTF-16 big-endian, with a BOM", "accepted", "", encoded("utf-16-be", b"\xfe\xff")),
    Case("utf-16-no-bom", "the arm in UTF-16 little-endian without a BOM (found from its declaration)", "accepted", "",
         encoded("utf-16-le")),
    Case("utf-32", "the arm in UTF-32 (BOM by Python's codec)", "accepted", "", encoded("utf-32")),
    Case("utf-8-bom", "the arm in UTF-8 with a BOM", "accepted", "", encoded("utf-8", b"\xef\xbb\xbf")),
    Case("inertia-1e308", "ixx = 1e308 beside 0.1 (its symmetric part overflows)", "blocked:magnitude-out-of-range", "",
         with_link2(ixx=1e308, iyy=0.1, izz=0.1)),
    Case("masses-1e-300", "every mass and inertia 1e-300 (below what Pinocchio holds)", "blocked:mass-scale-too-small",
         "", lambda tmp: urdf(links=['<link name="base"/>', link("l1", 1e-300, 1e-302, 1e-302, 1e-302),
                                     link("l2", 1e-300, 1e-302, 1e-302, 1e-302)])),
    Case("mimic-multiplier-0", "a mimic joint with multiplier 0 (held at its offset)", "accepted", "",
         lambda tmp: urdf(links=base_links(link()) + [link("l3", 0.2, 0.002, 0.002, 0.002)],
                          joints=base_joints(joint("j2", "revolute", "l1", "l2", xyz="0.2 0 0")) + [
                              joint("j3", "revolute", "l1", "l3", xyz="0 0.1 0",
                                    extra='<mimic joint="j2" multiplier="0" offset="0.3"/>')])),
    Case("mimic-chain", "j3 mimics j2, which mimics j1 (resolved to j1 on both sides)", "accepted", "",
         lambda tmp: urdf(links=base_links(link()) + [link("l3", 0.2, 0.002, 0.002, 0.002)],
                          joints=base_joints(joint("j2", "revolute", "l1", "l2", xyz="0.2 0 0",
                                                   extra='<mimic joint="j1" multiplier="2"/>')) + [
                              joint("j3", "revolute", "l2", "l3", xyz="0.2 0 0",
                                    extra='<mimic joint="j2" multiplier="-0.5" offset="0.1"/>')])),
]


# ---------------------------------------------------------------- the fuzzers' random trees (hypothesis)


def log_uniform(lo, hi):
    """Floats spread evenly in log scale between lo and hi."""
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda e: 10.0 ** e)


angle = st.floats(-math.pi, math.pi)
unit = st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)).filter(
    lambda v: np.linalg.norm(v) > 0.1).map(lambda v: tuple(np.array(v) / np.linalg.norm(v)))


@st.composite
def trees(draw):
    """A random valid kinematic tree as URDF text: 1-12 joints (revolute, continuous,
    prismatic, fixed; at least one moving), random axes and origins, rotated inertial
    frames. Each tree has a mass scale in 1e-3..1e3 kg and a length scale in 1e-3..1e2 m,
    and each link varies within a factor 10 of them, so that M stays well enough
    conditioned (cond < ~1e10) for a 1e-9 comparison of forward dynamics."""
    n = draw(st.integers(1, 12))
    mass_scale, length_scale = draw(log_uniform(1e-3, 1e3)), draw(log_uniform(1e-3, 1e2))
    types = draw(st.lists(st.sampled_from(["revolute", "continuous", "prismatic", "fixed"]), min_size=n, max_size=n))
    if all(t == "fixed" for t in types):
        types[0] = "revolute"
    links = [uw.Link("link0")]
    joints = []
    for i, jtype in enumerate(types, start=1):
        parent = draw(st.integers(0, i - 1))
        length = length_scale * draw(log_uniform(0.1, 10.0))
        direction = draw(unit)
        mass = mass_scale * draw(log_uniform(0.1, 10.0))
        box = draw(st.tuples(*[st.floats(0.05, 1.0)] * 3))
        size = [b * length for b in box]
        com = tuple(draw(st.floats(-0.5, 0.5)) * length * c for c in draw(unit))
        inertial = uw.Inertial(mass, com, uw.box_inertia(mass, *size), tuple(draw(angle) for _ in range(3)))
        links.append(uw.Link(f"link{i}", inertial))
        travel = length if jtype == "prismatic" else math.pi
        joints.append(uw.Joint(
            f"joint{i}", jtype, f"link{parent}", f"link{i}", xyz=tuple(length * d for d in direction),
            rpy=tuple(draw(angle) for _ in range(3)), axis=draw(unit),
            lower=-draw(st.floats(0.1, 1.0)) * travel, upper=draw(st.floats(0.1, 1.0)) * travel,
            damping=draw(st.one_of(st.none(), st.floats(0.0, 1.0)))))
    return uw.render(uw.RobotSpec("fuzz", tuple(links), tuple(joints)))


# ---------------------------------------------------------------- harness
@contextlib.contextmanager
def time_limit(seconds: float = 10):
    """Fail instead of hanging: TimeoutError after ``seconds`` of wall time (SIGALRM, main thread only)."""
    def boom(*_):
        raise TimeoutError(f"took longer than {seconds} s")

    old = signal.signal(signal.SIGALRM, boom)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def run_dynval(*args, timeout=300, **options) -> tuple[int, str, str]:
    """``python -m dynval ARGS`` in a process of its own, as a user runs it: (exit code, stdout, stderr).
    Only for what the process itself holds (its exit, its streams, its start-up); ``dynval.app.cli.main`` otherwise."""
    p = subprocess.run([sys.executable, "-m", "dynval", *map(str, args)], capture_output=True, text=True,
                       timeout=timeout, **options)
    return p.returncode, p.stdout, p.stderr
