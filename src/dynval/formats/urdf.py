"""The URDF reader: a URDF file to dynval's :class:`~dynval.model.Model`, through yourdfpy.

This is what the hand-written Lagrangian engine works from. It never touches
Pinocchio. The file is parsed once with a hardened lxml parser (no entity
expansion, no DTD loading, no network, bounded size), then handed to yourdfpy's
element parser; meshes are never opened.

Fixed joints are merged: every link reached from a moving joint's child through
fixed joints becomes part of that joint's *body*, its inertia moved into the body
frame (``R I R^T`` for a rotated ``<inertial>`` frame, then the parallel-axis
theorem). Bodies are numbered in depth-first tree order, joint i moving body i,
with ``parent[i]`` the index of the parent body (-1 for the fixed root).

Armature has no URDF element. dynval reads it from a ``<transmission>`` whose
``<actuator>`` carries Drake's ``<drake:rotor_inertia value=.../>`` and
``<drake:gear_ratio value=.../>`` (falling back to ``<mechanicalReduction>`` for the
ratio): ``armature = rotor_inertia * gear_ratio**2``. Pinocchio's URDF parser reads
neither armature nor damping; the Pinocchio adapter reads them from the file with its
own reader, so the two readers are cross-checked through M and the passive forces.
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

import numpy as np

from ..errors import URDFError
from ..foundation.inputs import shown
from ..foundation.xmlns import DRAKE_TAG
from ..model import Joint, Model, frozen
from ..model.assemble import assemble
from .schema import check_document, decode_xml

#: the largest URDF file read, bytes
MAX_URDF_BYTES = 64 * 1024 * 1024


#: XML quirks Pinocchio's parser accepts and dynval too, each with its lint code: (code, what was wrong)
XML_QUIRKS = {
    "xml-leading-space": "blank space before the XML declaration (XML allows nothing there)",
    "xml-version": "an XML declaration with a version other than 1.0 or 1.1 (read as 1.0)",
    "xml-trailing-nul": "NUL bytes after the document",
}
_DECLARATION = re.compile(rb"""<\?xml\s+version\s*=\s*(["'])([^"']*)\1""")


def utf8_reencoding(path: str | os.PathLike) -> tuple[str, str] | None:
    """(codec, UTF-8 text) of the URDF file at ``path`` when it is stored in another encoding, else None.

    Pinocchio's URDF reader (urdfdom, TinyXML2) reads UTF-8 only: measured with pin 4.1, it refuses a UTF-16
    (LE or BE) or UTF-32 file that dynval reads, and reads a UTF-8 file with a byte-order mark.
    :func:`dynval.load` gives it this re-encoding instead (``path`` has passed :func:`read_xml`).
    """
    data, codec = decode_xml(Path(path).read_bytes(), shown(path))
    return None if codec is None else (codec, data.decode("utf-8"))


def normalise_xml(data: bytes) -> tuple[bytes, list[str]]:
    """``data`` with the quirks of :data:`XML_QUIRKS` mended, and the codes of those it had. Only these
    three: entity declarations, DTDs and everything else stay exactly as strict (:func:`parse_xml`)."""
    quirks = []
    stripped = data.lstrip()
    if stripped is not data and len(stripped) != len(data) and stripped.startswith(b"<?xml"):
        quirks.append("xml-leading-space")
        data = stripped
    body = data.rstrip(b"\x00\t\r\n ")
    if b"\x00" in data[len(body):]:
        quirks.append("xml-trailing-nul")
        data = body
    m = _DECLARATION.match(data)
    if m and m.group(2) not in (b"1.0", b"1.1"):
        quirks.append("xml-version")
        data = data[:m.start(2)] + b"1.0" + data[m.end(2):]
    return data, quirks


def parse_xml(source: str | os.PathLike | bytes, root_tags: tuple = ("robot",)):
    """Parse URDF text or a file with a hardened parser; returns the lxml root element.

    Refuses entity declarations (billion laughs, XXE), DTD loading, network access
    and files over ``MAX_URDF_BYTES``; accepts (and mends) the quirks of :data:`XML_QUIRKS`,
    as Pinocchio does (:func:`read_xml` says which a file had).
    """
    return read_xml(source, root_tags)[0]


def read_xml(source: str | os.PathLike | bytes, root_tags: tuple = ("robot",)):
    """(root element, quirk codes): :func:`parse_xml` with the :data:`XML_QUIRKS` codes the file had. The root
    element must be one of ``root_tags`` (a URDF's ``<robot>``, with a name; an MJCF reader passes its own)."""
    from lxml import etree

    if isinstance(source, bytes):
        data, where = source, "URDF text"
    else:
        data, where = _read_file(source)
    if len(data) > MAX_URDF_BYTES:
        raise URDFError(f"{where}: larger than {MAX_URDF_BYTES // 2**20} MiB, refused")
    data, _ = decode_xml(data, where)  # UTF-16 and UTF-32 too (a trailing NUL of theirs is no quirk)
    if b"<!ENTITY" in data:  # refuse before parsing: entity expansion, external entities (XXE)
        raise URDFError(f"{where}: XML entity declarations are refused (entity expansion / external entities)")
    data, quirks = normalise_xml(data)
    parser = etree.XMLParser(
        resolve_entities=False, no_network=True, load_dtd=False, dtd_validation=False,
        huge_tree=False, remove_comments=True, remove_pis=True,
    )
    try:
        root = etree.fromstring(data, parser=parser)
    except etree.XMLSyntaxError as e:  # e.msg: without lxml's "(<string>, line 1)"
        raise URDFError(f"{where}: malformed XML: {e.msg}") from None
    dtd = root.getroottree().docinfo.internalDTD
    if dtd is not None and any(True for _ in dtd.iterentities()):
        raise URDFError(f"{where}: XML entity declarations are refused (entity expansion / external entities)")
    for el in root.iter():  # after parsing: comments (which often keep such text) are gone
        values = el.attrib.values() if isinstance(el.tag, str) else ()
        if (isinstance(el.tag, str) and el.tag.startswith("{http://www.ros.org/wiki/xacro}")) or any(
                "${" in v or "$(" in v for v in values):
            raise URDFError(f"{where}: looks like xacro, not URDF (<{el.tag.split('}')[-1]}> with ${{...}}, "
                            "$(find ...) or xacro: elements); run xacro first: xacro robot.urdf.xacro > robot.urdf")
    if root.tag not in root_tags:
        raise URDFError(f"{where}: root element is <{root.tag}>, expected <{'> or <'.join(root_tags)}>")
    if root.tag == "robot" and not root.get("name"):
        raise URDFError(f"{where}: <robot> has no name attribute")
    return root, quirks


def _read_file(source: str | os.PathLike) -> tuple[bytes, str]:
    """(the bytes of the URDF file ``source``, how messages name it); a one-line URDFError when it is missing,
    not a regular file, over :data:`MAX_URDF_BYTES` or unreadable (a name too long, no permission, a NUL)."""
    where = shown(os.fspath(source))
    try:
        path = Path(source)
        if not path.exists():
            raise URDFError(f"no such URDF file: {where}")
        if not path.is_file():
            raise URDFError(f"{where}: not a regular file")
        if path.stat().st_size > MAX_URDF_BYTES:
            raise URDFError(f"{where}: file larger than {MAX_URDF_BYTES // 2**20} MiB, refused")
        return path.read_bytes(), where
    except OSError as e:
        raise URDFError(f"{where}: cannot be read: {e.strerror or e}") from None
    except ValueError as e:  # an embedded NUL character
        raise URDFError(f"{where}: not a usable path: {e}") from None


def read_armature(root) -> dict[str, float]:
    """Joint name -> armature (rotor_inertia * gear_ratio**2) from ``<transmission>`` elements."""
    out: dict[str, float] = {}
    for t in root.iter("transmission"):
        joints = [j.get("name") for j in t.findall("joint")]
        for act in t.findall("actuator"):
            rotor = act.find(DRAKE_TAG + "rotor_inertia")
            if rotor is None:
                continue
            inertia = float(rotor.get("value"))
            ratio_el = act.find(DRAKE_TAG + "gear_ratio")
            if ratio_el is not None:
                ratio = float(ratio_el.get("value"))
            else:
                red = act.find("mechanicalReduction")
                ratio = float(red.text) if red is not None else 1.0
            for name in joints:
                out[name] = out.get(name, 0.0) + inertia * ratio * ratio
    return out


def _link_inertial(link) -> tuple[float, np.ndarray, np.ndarray]:
    """(mass, CoM (3,), inertia about CoM (3, 3)) of a yourdfpy link, in the link frame."""
    if link.inertial is None:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    ine = link.inertial
    T = np.eye(4) if ine.origin is None else np.asarray(ine.origin, dtype=float)
    m = 0.0 if ine.mass is None else float(ine.mass)
    I = np.zeros((3, 3)) if ine.inertia is None else np.asarray(ine.inertia, dtype=float)
    R = T[:3, :3]
    return m, T[:3, 3].copy(), R @ I @ R.T


def _number(text, default: float) -> float:
    return default if text is None else float(text)  # yourdfpy keeps some values as strings


def _joint(j, armature: dict[str, float]) -> Joint:
    """dynval's record of a yourdfpy joint (the document has passed schema.check_document)."""
    origin = np.eye(4) if j.origin is None else np.asarray(j.origin, dtype=float)
    axis = np.array([1.0, 0.0, 0.0]) if j.axis is None else np.asarray(j.axis, dtype=float)
    lower, upper, effort, velocity = -math.inf, math.inf, math.inf, math.inf
    if j.type != "fixed":
        axis = axis / np.linalg.norm(axis)  # non-zero by the schema; URDF axes may be non-unit
        if j.limit is not None:
            effort, velocity = _number(j.limit.effort, math.inf), _number(j.limit.velocity, math.inf)
            if j.type != "continuous":
                lower, upper = _number(j.limit.lower, 0.0), _number(j.limit.upper, 0.0)
    damping = friction = 0.0
    if j.dynamics is not None:
        damping, friction = _number(j.dynamics.damping, 0.0), _number(j.dynamics.friction, 0.0)
    return Joint(
        name=j.name, type=j.type, parent=j.parent, child=j.child,
        origin=frozen(origin), axis=frozen(axis), lower=lower, upper=upper,
        effort=effort, velocity=velocity, damping=damping, friction=friction,
        armature=armature.get(j.name, 0.0), mimic=None if j.mimic is None else j.mimic.joint,
        mimic_multiplier=1.0 if j.mimic is None else _number(j.mimic.multiplier, 1.0),
        mimic_offset=0.0 if j.mimic is None else _number(j.mimic.offset, 0.0),
    )


def parse_urdf(root):
    """yourdfpy's reading (a ``yourdfpy.URDF`` robot description) of an lxml root that passed
    :func:`parse_xml`; a one-line URDFError when yourdfpy cannot read it."""
    from .yourdfpy_import import yourdfpy

    try:
        return yourdfpy().URDF._parse_robot(xml_element=root)
    except (ValueError, TypeError, AttributeError, KeyError, IndexError) as e:
        raise URDFError(f"URDF {root.get('name')!r}: cannot be read: {e}") from None


def load_model(source: str | os.PathLike | bytes) -> Model:
    """Read a URDF file (path) or URDF text (bytes) into a :class:`Model`."""
    root = parse_xml(source)
    errors = [f for f in check_document(root) if f.severity == "error"]
    if errors:
        more = f" (and {len(errors) - 1} more problem(s); see 'dynval lint')" if len(errors) > 1 else ""
        raise URDFError(f"{errors[0].element}: {errors[0].message}{more}")
    return build_model(root, parse_urdf(root))


def build_model(root, urdf) -> Model:
    """A :class:`Model` from the lxml root (for transmissions) and ``urdf``, yourdfpy's parse of it
    (:func:`parse_urdf`).

    The document must have passed :func:`dynval.formats.schema.check_document` (names unique,
    links present, one root, a tree, finite numbers, supported joint types): the builder
    does not repeat those checks; anything they miss surfaces as a one-line URDFError.
    """
    try:
        return _build_model(root, urdf)
    except (ValueError, TypeError, KeyError, IndexError, ZeroDivisionError) as e:
        raise URDFError(f"URDF {urdf.name!r}: cannot be built: {type(e).__name__}: {e}") from None


def _build_model(root, urdf) -> Model:
    armature = read_armature(root)
    return assemble(urdf.name, {link.name: _link_inertial(link) for link in urdf.links},
                    [_joint(j, armature) for j in urdf.joints])
