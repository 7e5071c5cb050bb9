"""What a URDF document must look like before dynval reads it: the XML-level rules.

Pinocchio's parser (urdfdom) and yourdfpy disagree on malformed input: urdfdom drops
an ``<inertial>`` with a missing ``ixx`` (printing to stderr) while yourdfpy fills in
1.0; yourdfpy's loader recovers from broken XML. So dynval checks the document itself
first and refuses anything the two could read differently. Each problem is a
:class:`Finding` naming the element and the offending value; :func:`check_document`
returns them all (``dynval lint`` shows them), and :func:`dynval.formats.urdf.load_model`
refuses a document with any error.

Before any rule, :func:`decode_xml` reads the document's encoding (a byte-order mark, UTF-16 or UTF-32
without one, or the XML declaration's) and gives UTF-8; limits on the document's size and depth
(:data:`MAX_ELEMENTS`, :data:`MAX_LINKS`, :data:`MAX_TREE_DEPTH`) keep it far from what crashes
Pinocchio's reader.
"""

from __future__ import annotations

import codecs
import math
import re
from dataclasses import dataclass

import numpy as np

from ..errors import URDFError
from ..foundation.inputs import shown
from ..foundation.xmlns import DRAKE_TAG

URDF_JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
SUPPORTED_JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating")
#: the most XML elements a document may have (a bound on parse time and memory)
MAX_ELEMENTS = 100_000
#: the most joints on the path from the root link to any link (fixed joints count). Pinocchio's URDF reader
#: (urdfdom, then pin.buildModelFromUrdf) recurses once per link: measured with pin 4.1, a chain of 3750
#: joints builds and one of 3781 kills the process (SIGSEGV) on an 8 MiB stack (the main thread's and, on
#: Linux, every thread's default), fixed and revolute alike; a thread with a 1 MiB stack dies at 450-481, one
#: with 2 MiB at 913-944 (about 2.2 KiB of stack per link). The deepest chain of example-robot-data's 69 URDFs
#: is 21 joints (tiago's ring finger, root to fingertip); 256 is 12x that and 14x below the 8 MiB crash
MAX_TREE_DEPTH = 256
#: the most links (and the most joints) a document may have. example-robot-data's largest URDF, tiago_dual,
#: has 130 links; Pinocchio's build time grows faster than linearly with the links of a wide tree (measured,
#: pin 4.1: 2000 revolute joints on one root 2.2 s and 118 MB, 10 000 50 s and 615 MB, 30 000 over 300 s and 2 GB)
MAX_LINKS = 2000


#: how the first bytes tell the encoding (XML 1.0, Appendix F): (prefix, codec, length of its byte-order mark);
#: UTF-32's marks before UTF-16's, which begin them. Other documents are read per their XML declaration.
_FIRST_BYTES = (
    (b"\x00\x00\xfe\xff", "utf-32-be", 4), (b"\xff\xfe\x00\x00", "utf-32-le", 4),
    (b"\xfe\xff", "utf-16-be", 2), (b"\xff\xfe", "utf-16-le", 2),
    (b"\x00\x00\x00<", "utf-32-be", 0), (b"<\x00\x00\x00", "utf-32-le", 0),
    (b"\x00<\x00?", "utf-16-be", 0), (b"<\x00?\x00", "utf-16-le", 0),
)
_ENCODING = r"""^(\s*<\?xml\s[^>]*?encoding\s*=\s*)(["'])([^"']*)\2"""
_ENCODING_TEXT, _ENCODING_BYTES = re.compile(_ENCODING), re.compile(_ENCODING.encode())


def decode_xml(data: bytes, where: str = "URDF text") -> tuple[bytes, str | None]:
    """(``data`` as UTF-8, the codec it was read from or None when it already was UTF-8 or ASCII).

    The encoding is the byte-order mark's, else that of the first bytes ``<?`` (UTF-16 or UTF-32 without
    a mark), else the XML declaration's (UTF-8 when it names none). The re-encoding's declaration names
    UTF-8. A one-line URDFError naming ``where`` when the bytes are not text in that encoding.

    >>> decode_xml(b"\\xff\\xfe" + '<?xml version="1.0" encoding="UTF-16"?><robot/>'.encode("utf-16-le"))
    (b'<?xml version="1.0" encoding="UTF-8"?><robot/>', 'utf-16-le')
    """
    codec, mark = next(((c, n) for prefix, c, n in _FIRST_BYTES if data.startswith(prefix)), (None, 0))
    if codec is None:
        declared = _ENCODING_BYTES.match(data)
        if declared is None:
            return data, None
        label = declared.group(3).decode("ascii", errors="replace")
        try:
            codec = codecs.lookup(label).name
        except LookupError:
            raise URDFError(f"{where}: its XML declaration names an unknown encoding {shown(label)!r}") from None
        if codec in ("utf-8", "ascii"):
            return data, None
        if codec.startswith(("utf-16", "utf-32")):  # its first bytes would have said so
            raise URDFError(f"{where}: its XML declaration names {codec}, but the file is 8-bit text "
                            "(fix the declaration or the encoding)")
    try:
        text = data[mark:].decode(codec)
    except UnicodeDecodeError as e:
        raise URDFError(f"{where}: not {codec} text (byte {mark + e.start}: {e.reason})") from None
    except LookupError:  # a codec that is not a text encoding ("hex", "rot13")
        raise URDFError(f"{where}: its XML declaration names {codec!r}, not a text encoding") from None
    return _ENCODING_TEXT.sub(r"\1\2UTF-8\2", text, count=1).encode("utf-8"), codec


@dataclass(frozen=True)
class Finding:
    """One problem: ``severity`` is "error", "warning" or "info"; ``element`` names the
    URDF element (e.g. "link 'arm'"); ``code`` is a stable identifier; ``value`` the
    offending number or text, when there is one."""

    severity: str
    code: str
    element: str
    message: str
    value: object = None

    def __str__(self) -> str:
        return f"{self.severity}: {self.element}: {self.message}"


class _Collector:
    def __init__(self):
        self.findings: list[Finding] = []

    def add(self, severity, code, element, message, value=None):
        self.findings.append(Finding(severity, code, element, message, value))

    def numbers(self, el, attr, element, count=1, required=True, default=None):
        """Parse ``attr`` of ``el`` as ``count`` finite floats; record a finding and return None if bad."""
        text = el.get(attr)
        tag = f"<{el.tag} {attr}>"
        if text is None:
            if required:
                self.add("error", "missing-attribute", element, f"{tag} is missing")
            return default
        parts = text.split()
        if len(parts) != count:
            self.add("error", "wrong-count", element,
                     f"{tag}={text!r} needs {count} number(s), found {len(parts)}", text)
            return None
        try:
            values = [float(p) for p in parts]
        except ValueError:
            self.add("error", "not-a-number", element, f"{tag}={text!r} is not a number", text)
            return None
        if not all(math.isfinite(v) for v in values):
            self.add("error", "not-finite", element, f"{tag}={text!r} is not finite", text)
            return None
        return values if count > 1 else values[0]


def _origin(c: _Collector, parent, element):
    o = parent.find("origin")
    if o is not None:
        c.numbers(o, "xyz", element, 3, required=False)
        c.numbers(o, "rpy", element, 3, required=False)


def _check_link(c: _Collector, link, element):
    inertial = link.find("inertial")
    if inertial is None:
        return
    _origin(c, inertial, element)
    mass = inertial.find("mass")
    if mass is None:
        c.add("error", "missing-element", element, "<inertial> has no <mass>")
    else:
        c.numbers(mass, "value", element)
    inertia = inertial.find("inertia")
    if inertia is None:
        c.add("error", "missing-element", element, "<inertial> has no <inertia>")
    else:
        for attr in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
            c.numbers(inertia, attr, element)


def _check_joint(c: _Collector, joint, element, jtype):
    _origin(c, joint, element)
    axis = joint.find("axis")
    if axis is not None and jtype not in ("fixed", "floating"):
        # required: urdfdom reads <axis/> without xyz as a zero axis, yourdfpy as (1, 0, 0)
        xyz = c.numbers(axis, "xyz", element, 3, required=True)
        if xyz is not None:
            with np.errstate(over="ignore"):  # the squares first, as Pinocchio (Eigen's normalize) takes them
                norm = math.sqrt(float(np.dot(xyz, xyz)))
            if norm < 1e-12:
                c.add("error", "zero-axis", element, f"<axis xyz={axis.get('xyz')!r}> is zero", xyz)
            elif not math.isfinite(norm):
                c.add("error", "zero-axis", element, f"<axis xyz={axis.get('xyz')!r}> is zero as Pinocchio reads it: "
                      "its squared norm overflows double precision (normalised, it divides by inf)", xyz)
            elif abs(norm - 1.0) > 1e-6:
                c.add("warning", "non-unit-axis", element,
                      f"<axis xyz={axis.get('xyz')!r}> has norm {norm:.6g}; dynval and Pinocchio normalise it", norm)
    limit = joint.find("limit")
    if limit is None:
        if jtype in ("revolute", "prismatic"):
            c.add("error", "missing-limit", element, f"a {jtype} joint needs a <limit>")
    else:
        lower = c.numbers(limit, "lower", element, required=False, default=0.0)
        upper = c.numbers(limit, "upper", element, required=False, default=0.0)
        effort = c.numbers(limit, "effort", element, required=jtype in ("revolute", "prismatic", "continuous"))
        velocity = c.numbers(limit, "velocity", element, required=jtype in ("revolute", "prismatic", "continuous"))
        if jtype in ("revolute", "prismatic") and lower is not None and upper is not None and lower > upper:
            c.add("error", "reversed-limits", element, f"lower limit {lower:g} > upper limit {upper:g}", (lower, upper))
        for name, v in (("effort", effort), ("velocity", velocity)):
            if v is not None and v < 0:
                c.add("error", "negative-limit", element, f"<limit {name}> = {v:g} < 0", v)
    dyn = joint.find("dynamics")
    if dyn is not None:
        for attr in ("damping", "friction"):
            v = c.numbers(dyn, attr, element, required=False)
            if v is not None and v < 0:
                c.add("error", f"negative-{attr}", element, f"<dynamics {attr}> = {v:g} < 0 would add energy", v)
    mimic = joint.find("mimic")
    if mimic is not None:
        c.numbers(mimic, "multiplier", element, required=False)
        c.numbers(mimic, "offset", element, required=False)
        c.add("info", "mimic", element, f"follows joint {mimic.get('joint')!r} (q = multiplier q_source + offset; "
              "no coordinate of its own, in both engines)")


def _check_transmissions(c: _Collector, root, joint_names):
    for t in root.iter("transmission"):
        element = f"transmission {t.get('name')!r}"
        for j in t.findall("joint"):
            if j.get("name") not in joint_names:
                c.add("warning", "missing-joint", element, f"refers to a missing joint {j.get('name')!r}; ignored")
        for act in t.findall("actuator"):
            for tag in ("rotor_inertia", "gear_ratio"):
                el = act.find(DRAKE_TAG + tag)
                if el is not None:
                    v = c.numbers(el, "value", element)
                    if tag == "rotor_inertia" and v is not None and v < 0:
                        c.add("error", "negative-rotor-inertia", element, f"drake:rotor_inertia = {v:g} < 0", v)
            red = act.find("mechanicalReduction")
            if (red is not None and act.find(DRAKE_TAG + "gear_ratio") is None
                    and act.find(DRAKE_TAG + "rotor_inertia") is not None):
                try:
                    if not math.isfinite(float(red.text)):
                        raise ValueError
                except (TypeError, ValueError):
                    c.add("error", "not-a-number", element,
                          f"<mechanicalReduction>{red.text!r} is not a finite number", red.text)


def check_document(root) -> list[Finding]:
    """All XML-level findings for a parsed ``<robot>`` element (see module docstring)."""
    c = _Collector()
    count = sum(1 for _ in root.iter())
    if count > MAX_ELEMENTS:
        c.add("error", "too-large", f"robot {root.get('name')!r}",
              f"{count} XML elements, more than {MAX_ELEMENTS}", count)
        return c.findings
    for tag in ("link", "joint"):
        elements = root.findall(tag)
        if len(elements) > MAX_LINKS:
            c.add("error", "too-large", f"{tag} {elements[MAX_LINKS].get('name')!r}",
                  f"the document has {len(elements)} <{tag}> elements, more than MAX_LINKS = {MAX_LINKS} "
                  "(dynval.formats.schema)", len(elements))
    if c.findings:
        return c.findings
    links = {}
    for link in root.findall("link"):
        name = link.get("name")
        if not name:
            c.add("error", "missing-attribute", "<link>", "a <link> has no name")
            continue
        element = f"link {name!r}"
        if name in links:
            c.add("error", "duplicate-link", element, "is defined twice")
        links[name] = link
        _check_link(c, link, element)
    if not links:
        c.add("error", "no-links", f"robot {root.get('name')!r}", "has no <link>")
    joints, parent_of = {}, {}
    for joint in root.findall("joint"):
        name = joint.get("name")
        if not name:
            c.add("error", "missing-attribute", "<joint>", "a <joint> has no name")
            continue
        element = f"joint {name!r}"
        if name in joints:
            c.add("error", "duplicate-joint", element, "is defined twice")
        joints[name] = joint
        jtype = joint.get("type")
        known = jtype in URDF_JOINT_TYPES
        if not known:  # its links are still connected (no knock-on root-count); its own rules are not checked
            c.add("error", "unknown-joint-type", element, f"type {jtype!r} is not a URDF joint type", jtype)
        elif jtype not in SUPPORTED_JOINT_TYPES:
            c.add("error", "unsupported-joint-type", element,
                  f"type {jtype!r} is not supported (revolute, continuous, prismatic, fixed, floating)", jtype)
        ends = {}
        for end in ("parent", "child"):
            el = joint.find(end)
            ends[end] = None if el is None else el.get("link")
            if ends[end] is None:
                c.add("error", f"missing-{end}", element, f"has no <{end} link=...>")
            elif ends[end] not in links:
                c.add("error", "missing-link", element, f"refers to a missing {end} link {ends[end]!r}", ends[end])
        if ends["parent"] is not None and ends["parent"] == ends["child"]:
            c.add("error", "self-loop", element, f"connects link {ends['parent']!r} to itself")
        elif ends["child"] is not None:
            if ends["child"] in parent_of:
                c.add("error", "multiple-parents", f"link {ends['child']!r}",
                      f"has two parent joints ({parent_of[ends['child']]!r}, {name!r}): closed loops are not supported")
            else:
                parent_of[ends["child"]] = name
        if known:
            _check_joint(c, joint, element, jtype)
    roots = [n for n in links if n not in parent_of]
    for name, joint in joints.items():  # a free-flyer: the only joint of the root link, as Pinocchio builds it
        parent = joint.find("parent")
        if joint.get("type") != "floating" or parent is None or len(roots) != 1:
            continue
        from_root = [j for j in joints.values()
                     if j.find("parent") is not None and j.find("parent").get("link") == roots[0]]
        if parent.get("link") != roots[0] or len(from_root) != 1:
            c.add("error", "unsupported-joint-type", f"joint {name!r}",
                  f"a floating joint is supported as the root link's only joint (a free-flyer), not below {roots[0]!r}")
    dangling = any(j.find(end) is not None and j.find(end).get("link") not in links
                   for j in joints.values() for end in ("parent", "child"))
    if links and len(roots) != 1 and not dangling:  # a missing link's joint leaves a root: a knock-on, not reported
        c.add("error", "root-count", f"robot {root.get('name')!r}",
              f"must have exactly one root link, found {len(roots)}: {roots[:5]}", len(roots))
    elif links and not dangling:  # everything reachable from the root? (a cycle leaves links unreachable)
        children = {}
        for joint in joints.values():
            p, ch = joint.find("parent"), joint.find("child")
            if p is not None and ch is not None:
                children.setdefault(p.get("link"), []).append(ch.get("link"))
        seen, todo = set(), [(roots[0], 0)]
        while todo:
            n, depth = todo.pop()
            if n in seen:
                continue
            seen.add(n)
            todo.extend((child, depth + 1) for child in children.get(n, []))
            if depth > MAX_TREE_DEPTH:
                c.add("error", "too-deep", f"link {n!r}", f"is {depth} joints below the root link {roots[0]!r}, "
                      f"more than MAX_TREE_DEPTH = {MAX_TREE_DEPTH} (dynval.formats.schema; deeper trees crash "
                      "Pinocchio's URDF reader)", depth)
                return c.findings
        lost = [n for n in links if n not in seen]
        if lost:
            c.add("error", "cycle", f"link {lost[0]!r}",
                  f"is not reachable from the root {roots[0]!r} (a kinematic loop)")
    follows = {name: j.find("mimic").get("joint") for name, j in joints.items() if j.find("mimic") is not None}
    for name, source in follows.items():
        if source not in joints:
            c.add("error", "missing-joint", f"joint {name!r}", f"mimics a missing joint {source!r}")
            continue
        chain = [name]
        while source in follows and source not in chain:
            chain.append(source)
            source = follows[source]
        if source == name:
            c.add("error", "mimic-loop", f"joint {name!r}",
                  "mimics itself through " + " -> ".join(chain + [source]) + " (no joint drives the chain)")
    _check_transmissions(c, root, set(joints))
    return c.findings
