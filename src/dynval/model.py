"""dynval's own model of a URDF: plain frozen records, read through yourdfpy.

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
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import URDFError
from .inputs import shown
from .schema import check_document, decode_xml
from .xmlns import DRAKE_TAG

MAX_URDF_BYTES = 64 * 1024 * 1024


def _frozen(a) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class Joint:
    """A URDF joint. ``origin`` (4, 4) places the joint frame in the parent link frame;
    ``axis`` (3,) is a unit vector in the joint frame; limits in rad or m (continuous:
    -inf, inf); damping in N m s/rad or N s/m; armature in kg m^2 or kg."""

    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray
    lower: float = -math.inf
    upper: float = math.inf
    effort: float = math.inf
    velocity: float = math.inf
    damping: float = 0.0
    friction: float = 0.0
    armature: float = 0.0
    #: a mimic joint follows ``q = mimic_multiplier * q[mimic] + mimic_offset`` (URDF <mimic>); None otherwise
    mimic: str | None = None
    mimic_multiplier: float = 1.0
    mimic_offset: float = 0.0


@dataclass(frozen=True)
class Body:
    """A rigid body: mass (kg), CoM (3,) in m and inertia (3, 3) in kg m^2 about the CoM,
    both in the body frame; ``links`` are the URDF links merged into it."""

    name: str
    mass: float
    com: np.ndarray
    inertia: np.ndarray
    links: tuple[str, ...]


#: names of a floating base's coordinates (Pinocchio's free-flyer order): in q, position (m) then the
#: orientation as a unit quaternion (x, y, z, w); in qd, the base twist in the base frame, linear then angular
BASE_CONFIGURATION_NAMES = ("base_x", "base_y", "base_z", "base_qx", "base_qy", "base_qz", "base_qw")
BASE_VELOCITY_NAMES = ("base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz")


@dataclass(frozen=True)
class Model:
    """A fixed-base kinematic tree of moving joints.

    ``placement[i]`` (4, 4) is joint i's frame in the frame of body ``parent[i]``
    (the root link's frame for -1), fixed joints folded in. ``frames`` maps each
    link name to (body index, (4, 4) link frame in the body frame).
    """

    name: str
    root: str
    joints: tuple[Joint, ...]
    bodies: tuple[Body, ...]
    parent: tuple[int, ...]
    placement: np.ndarray
    root_body: Body
    fixed_joints: tuple[Joint, ...] = ()
    frames: dict = field(default_factory=dict)
    #: the URDF's own floating joint (a free-flyer between the root link and the robot), its origin in the
    #: root link's frame; the model then starts at that joint's child
    floating_joint: str | None = None
    floating_origin: np.ndarray | None = None
    #: number of leading coordinates that form a floating base's exponential chart (0 or 6); set only on
    #: the Lagrangian engine's extended model (:func:`dynval.lagrange.floating.floating_model`)
    chart: int = 0

    @property
    def n(self) -> int:
        """Number of moving joints, mimic joints included (the coordinates are :class:`dynval.Robot`'s nq, nv)."""
        return len(self.joints)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.joints)

    @property
    def axes(self) -> np.ndarray:
        """Unit joint axes, (n, 3), each in its joint frame."""
        return np.array([j.axis for j in self.joints]).reshape(self.n, 3)

    @property
    def revolute(self) -> np.ndarray:
        """Boolean mask (n,): True for revolute and continuous joints."""
        return np.array([j.type != "prismatic" for j in self.joints], dtype=bool)

    @property
    def armature(self) -> np.ndarray:
        return np.array([j.armature for j in self.joints], dtype=float)

    @property
    def damping(self) -> np.ndarray:
        return np.array([j.damping for j in self.joints], dtype=float)

    @property
    def mass(self) -> np.ndarray:
        return np.array([b.mass for b in self.bodies], dtype=float)

    @property
    def com(self) -> np.ndarray:
        return np.array([b.com for b in self.bodies]).reshape(self.n, 3)

    @property
    def inertia(self) -> np.ndarray:
        return np.array([b.inertia for b in self.bodies]).reshape(self.n, 3, 3)

    @property
    def total_mass(self) -> float:
        return float(self.mass.sum())

    def subtree(self, i: int) -> np.ndarray:
        """Boolean mask (n,): bodies in the subtree of body i (i included)."""
        mask = np.zeros(self.n, dtype=bool)
        mask[i] = True
        for k in range(i + 1, self.n):  # depth-first order: descendants follow i
            if self.parent[k] >= 0 and mask[self.parent[k]]:
                mask[k] = True
        return mask

    @property
    def independent(self) -> tuple[int, ...]:
        """Indices of the joints that are coordinates (not mimic joints), in model order."""
        return tuple(i for i, j in enumerate(self.joints) if j.mimic is None)

    def mimic_map(self) -> tuple[np.ndarray, np.ndarray]:
        """(G (n, n_independent), b (n,)): every joint's coordinate from the independent ones,
        ``q_all = G q + b`` (a mimic joint: multiplier x its source's, plus offset; chains resolved).
        A mimic joint whose source is missing or which mimics itself through a chain is a URDFError."""
        index = {j.name: i for i, j in enumerate(self.joints)}
        column = {i: k for k, i in enumerate(self.independent)}
        G, b = np.zeros((self.n, len(column))), np.zeros(self.n)
        for i, joint in enumerate(self.joints):
            gain, offset, seen, j = 1.0, 0.0, {i}, joint
            while j.mimic is not None:
                src = index.get(j.mimic)
                if src is None or src in seen:
                    raise URDFError(f"joint {joint.name!r}: mimic chain through {j.name!r} "
                                    f"{'names a missing joint' if src is None else 'loops'}")
                offset += gain * j.mimic_offset
                gain *= j.mimic_multiplier
                seen.add(src)
                j = self.joints[src]
            G[i, column[index[j.name]]] = gain
            b[i] = offset
        return G, b

    def ancestors(self) -> np.ndarray:
        """(n, n) boolean: ``[j, k]`` is True when joint j supports body k (j == k included)."""
        A = np.zeros((self.n, self.n), dtype=bool)
        for k in range(self.n):
            j = k
            while j >= 0:
                A[j, k] = True
                j = self.parent[j]
        return A


# --------------------------------------------------------------------------- parsing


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


def parse_xml(source: str | os.PathLike | bytes):
    """Parse URDF text or a file with a hardened parser; returns the lxml root element.

    Refuses entity declarations (billion laughs, XXE), DTD loading, network access
    and files over ``MAX_URDF_BYTES``; accepts (and mends) the quirks of :data:`XML_QUIRKS`,
    as Pinocchio does (:func:`read_xml` says which a file had).
    """
    return read_xml(source)[0]


def read_xml(source: str | os.PathLike | bytes):
    """(root element, quirk codes): :func:`parse_xml` with the :data:`XML_QUIRKS` codes the file had."""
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
    if root.tag != "robot":
        raise URDFError(f"{where}: root element is <{root.tag}>, expected <robot>")
    if not root.get("name"):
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


def combine_inertias(parts) -> tuple[float, np.ndarray, np.ndarray]:
    """Combine (mass, com, inertia-about-com) triples given in one frame.

    Parallel-axis theorem: ``I = sum_k I_k + m_k (|d_k|^2 E - d_k d_k^T)``, ``d_k = c_k - c``.

    >>> m, c, I = combine_inertias([(1.0, np.array([1.0, 0, 0]), np.zeros((3, 3))),
    ...                             (1.0, np.array([-1.0, 0, 0]), np.zeros((3, 3)))])
    >>> m, c.tolist(), np.diag(I).tolist()
    (2.0, [0.0, 0.0, 0.0], [0.0, 2.0, 2.0])
    """
    m = sum(p[0] for p in parts)
    c = sum(p[0] * p[1] for p in parts) / m if m > 0 else np.zeros(3)
    I = np.zeros((3, 3))
    for mk, ck, Ik in parts:
        d = ck - c
        I += Ik + mk * (d @ d * np.eye(3) - np.outer(d, d))
    return float(m), np.asarray(c, dtype=float), I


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
        origin=_frozen(origin), axis=_frozen(axis), lower=lower, upper=upper,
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

    The document must have passed :func:`dynval.schema.check_document` (names unique,
    links present, one root, a tree, finite numbers, supported joint types): the builder
    does not repeat those checks; anything they miss surfaces as a one-line URDFError.
    """
    try:
        return _build_model(root, urdf)
    except (ValueError, TypeError, KeyError, IndexError, ZeroDivisionError) as e:
        raise URDFError(f"URDF {urdf.name!r}: cannot be built: {type(e).__name__}: {e}") from None


def _build_model(root, urdf) -> Model:
    armature = read_armature(root)
    links = {link.name: link for link in urdf.links}
    joints = [_joint(j, armature) for j in urdf.joints]
    children_of_joints = {j.child for j in joints}
    roots = [name for name in links if name not in children_of_joints]  # exactly one, by the schema
    children: dict[str, list[Joint]] = {name: [] for name in links}
    for j in joints:
        children[j.parent].append(j)
    start, flyer = roots[0], None
    if len(children[start]) == 1 and children[start][0].type == "floating":  # the schema allows it only here
        flyer = children[start][0]
        start = flyer.child  # the world-side link cannot move: nothing on it enters the dynamics

    moving: list[Joint] = []
    fixed: list[Joint] = []
    parent: list[int] = []
    placement: list[np.ndarray] = []
    frames: dict[str, tuple[int, np.ndarray]] = {}
    parts: dict[int, list] = {-1: []}
    members: dict[int, list[str]] = {-1: []}
    # depth-first walk in document order (explicit stack: no recursion limit);
    # each entry: (link, body of the parent link, parent link frame in that body, joint leading here)
    todo = [(start, -1, np.eye(4), None)]
    while todo:
        link_name, body, T, via = todo.pop()
        if via is not None and via.type == "fixed":
            fixed.append(via)
            T = T @ via.origin
        elif via is not None:
            moving.append(via)
            parent.append(body)
            placement.append(T @ via.origin)
            body, T = len(moving) - 1, np.eye(4)
            parts[body], members[body] = [], []
        frames[link_name] = (body, T)
        m, c, I = _link_inertial(links[link_name])
        R = T[:3, :3]
        parts[body].append((m, R @ c + T[:3, 3], R @ I @ R.T))
        members[body].append(link_name)
        todo.extend((j.child, body, T, j) for j in reversed(children[link_name]))

    bodies = []
    for i, j in enumerate(moving):
        m, c, I = combine_inertias(parts[i])
        bodies.append(Body(j.child, m, _frozen(c), _frozen(I), tuple(members[i])))
    m, c, I = combine_inertias(parts[-1])
    return Model(
        name=urdf.name, root=start, joints=tuple(moving), bodies=tuple(bodies), parent=tuple(parent),
        placement=_frozen(np.array(placement).reshape(len(moving), 4, 4)),
        root_body=Body(start, m, _frozen(c), _frozen(I), tuple(members[-1])),
        fixed_joints=tuple(fixed), frames={k: (b, _frozen(T)) for k, (b, T) in frames.items()},
        floating_joint=None if flyer is None else flyer.name,
        floating_origin=None if flyer is None else _frozen(flyer.origin),
    )
