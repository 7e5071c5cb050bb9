"""Plain records describing a URDF, and their deterministic rendering to XML text.

The catalogue builds a :class:`RobotSpec` from named parameters; :func:`render`
turns it into URDF text. Rendering is deterministic (shortest round-trip float
repr), so the files checked in under ``urdf/`` can be compared byte for byte.

Armature (reflected rotor inertia) has no URDF element. dynval writes it the way
Drake reads it: a ``<transmission>`` whose ``<actuator>`` holds
``<drake:rotor_inertia value=.../>`` and ``<drake:gear_ratio value=.../>``
(reflected inertia = rotor_inertia * gear_ratio**2), next to the ROS
``<mechanicalReduction>``. See :mod:`dynval.model` for the reader.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ...foundation.xmlns import DRAKE
from . import xmath


@dataclass(frozen=True)
class Inertial:
    """``<inertial>``: mass (kg), CoM ``xyz`` (m) and frame ``rpy`` (rad) in the link
    frame, inertia (kg m^2) about the CoM in that rotated frame as
    (ixx, ixy, ixz, iyy, iyz, izz)."""

    mass: float
    xyz: tuple = (0.0, 0.0, 0.0)
    inertia: tuple = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    rpy: tuple = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Link:
    name: str
    inertial: Inertial | None = None


@dataclass(frozen=True)
class Joint:
    """``<joint>``; ``xyz`` (m) / ``rpy`` (rad) place the joint frame in the parent link frame."""

    name: str
    type: str
    parent: str
    child: str
    xyz: tuple = (0.0, 0.0, 0.0)
    rpy: tuple = (0.0, 0.0, 0.0)
    axis: tuple = (0.0, 0.0, 1.0)
    lower: float | None = None
    upper: float | None = None
    effort: float = 1000.0
    velocity: float = 10.0
    damping: float | None = None
    friction: float | None = None


@dataclass(frozen=True)
class Transmission:
    """A simple transmission carrying the motor's rotor inertia (kg m^2) and gear ratio."""

    joint: str
    gear_ratio: float
    rotor_inertia: float


@dataclass(frozen=True)
class RobotSpec:
    name: str
    links: tuple
    joints: tuple
    transmissions: tuple = ()
    comments: tuple = field(default=())


def quoteattr(value: str) -> str:
    """``value`` as a quoted XML attribute value (:func:`xml.sax.saxutils.quoteattr`, imported on first use:
    that module pulls in urllib.request and http.client, 70 ms of ``import dynval``)."""
    from xml.sax.saxutils import quoteattr as quote

    return quote(value)


def escape(text: str) -> str:
    """``text`` with &, < and > escaped for XML (:func:`xml.sax.saxutils.escape`, imported on first use)."""
    from xml.sax.saxutils import escape as xml_escape

    return xml_escape(text)


def fmt(x: float) -> str:
    """Shortest round-trip text of a float; -0 and |x| < 1e-14 print as 0.

    A SymPy expression (a build run with symbolic parameters, see
    :mod:`dynval.model.catalogue.xmath`) prints as its SymPy text, e.g. in a URDF comment.
    """
    if xmath.is_symbolic(x):
        return str(x)
    x = float(x)
    if abs(x) < 1e-14:
        return "0"
    s = repr(x)
    return s[:-2] if s.endswith(".0") else s


def _vec(v) -> str:
    return " ".join(fmt(x) for x in v)


def _origin(xyz, rpy) -> str:
    return f'<origin xyz="{_vec(xyz)}" rpy="{_vec(rpy)}"/>'


def _link(link: Link) -> list[str]:
    if link.inertial is None:
        return [f"  <link name={quoteattr(link.name)}/>"]
    i = link.inertial
    ixx, ixy, ixz, iyy, iyz, izz = (fmt(v) for v in i.inertia)
    return [
        f"  <link name={quoteattr(link.name)}>",
        "    <inertial>",
        f"      {_origin(i.xyz, i.rpy)}",
        f'      <mass value="{fmt(i.mass)}"/>',
        f'      <inertia ixx="{ixx}" ixy="{ixy}" ixz="{ixz}" iyy="{iyy}" iyz="{iyz}" izz="{izz}"/>',
        "    </inertial>",
        "  </link>",
    ]


def _joint(j: Joint) -> list[str]:
    out = [
        f"  <joint name={quoteattr(j.name)} type={quoteattr(j.type)}>",
        f"    <parent link={quoteattr(j.parent)}/>",
        f"    <child link={quoteattr(j.child)}/>",
        f"    {_origin(j.xyz, j.rpy)}",
    ]
    if j.type != "fixed":
        out.append(f'    <axis xyz="{_vec(j.axis)}"/>')
    if j.type in ("revolute", "prismatic"):
        out.append(
            f'    <limit lower="{fmt(j.lower)}" upper="{fmt(j.upper)}" '
            f'effort="{fmt(j.effort)}" velocity="{fmt(j.velocity)}"/>'
        )
    elif j.type == "continuous":
        out.append(f'    <limit effort="{fmt(j.effort)}" velocity="{fmt(j.velocity)}"/>')
    if j.damping is not None or j.friction is not None:
        out.append(
            f'    <dynamics damping="{fmt(j.damping or 0.0)}" friction="{fmt(j.friction or 0.0)}"/>'
        )
    out.append("  </joint>")
    return out


def _transmission(t: Transmission) -> list[str]:
    return [
        f"  <transmission name={quoteattr(t.joint + '_transmission')}>",
        "    <type>transmission_interface/SimpleTransmission</type>",
        f"    <joint name={quoteattr(t.joint)}>",
        "      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>",
        "    </joint>",
        f"    <actuator name={quoteattr(t.joint + '_motor')}>",
        f"      <mechanicalReduction>{fmt(t.gear_ratio)}</mechanicalReduction>",
        f'      <drake:rotor_inertia value="{fmt(t.rotor_inertia)}"/>',
        f'      <drake:gear_ratio value="{fmt(t.gear_ratio)}"/>',
        "    </actuator>",
        "  </transmission>",
    ]


def render(spec: RobotSpec) -> str:
    """URDF text of ``spec`` (deterministic)."""
    lines = ['<?xml version="1.0"?>']
    for c in spec.comments:
        lines.append(f"<!-- {escape(c).replace('--', '- -')} -->")
    ns = f' xmlns:drake="{DRAKE}"' if spec.transmissions else ""
    lines.append(f"<robot name={quoteattr(spec.name)}{ns}>")
    for link in spec.links:
        lines += _link(link)
    for joint in spec.joints:
        lines += _joint(joint)
    for t in spec.transmissions:
        lines += _transmission(t)
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


def box_inertia(mass: float, x: float, y: float, z: float) -> tuple:
    """Inertia (ixx, ixy, ixz, iyy, iyz, izz) in kg m^2 of a solid box of side lengths x, y, z (m)
    about its centre: ``ixx = m (y^2 + z^2) / 12`` etc.

    >>> box_inertia(12.0, 1.0, 2.0, 3.0)
    (13.0, 0.0, 0.0, 10.0, 0.0, 5.0)

    A symbolic ``mass`` gives exact coefficients (``m/12``, side lengths as rationals).
    """
    if xmath.is_symbolic(mass):
        x, y, z = (xmath.exact(v, symbolic=True) for v in (x, y, z))
        k = mass / 12
        return (k * (y * y + z * z), 0, 0, k * (x * x + z * z), 0, k * (x * x + y * y))
    k = mass / 12.0
    return (k * (y * y + z * z), 0.0, 0.0, k * (x * x + z * z), 0.0, k * (x * x + y * y))


def point_mass(name: str, mass: float) -> Link:
    """A link holding a point mass (zero inertia tensor) at its origin."""
    return Link(name, Inertial(mass))
