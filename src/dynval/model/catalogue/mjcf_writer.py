"""A catalogue robot's :class:`~dynval.model.catalogue.urdf_writer.RobotSpec` rendered as MJCF (MuJoCo's XML).

:func:`render` is the MJCF twin of :func:`dynval.model.catalogue.urdf_writer.render`: deterministic text
(shortest round-trip floats, :func:`~dynval.model.catalogue.urdf_writer.fmt`), so that every catalogue robot
exists in both formats and two engines can read the same robot from two files. The mapping
(MuJoCo XML reference, "body", "inertial", "joint", "equality/joint"; checked against MuJoCo 4.1):

- one ``<body>`` per URDF link, nested as the joints nest them; a body's ``pos`` and ``quat`` (w, x, y, z)
  are its URDF joint's ``<origin>`` (xyz, rpy with R = Rz(yaw) Ry(pitch) Rx(roll)); the root link is a
  joint-less body at the top of ``<worldbody>`` (welded to the world);
- ``<inertial pos= mass=>`` from ``<inertial>`` exactly, never from geometry (the file has no geoms, and
  ``<compiler inertiafromgeom="false">``): a diagonal tensor as ``diaginertia`` in the frame ``quat`` (the
  URDF rpy), a full one as ``fullinertia`` (MuJoCo takes no ``quat`` beside ``fullinertia``: a rotated full
  tensor is written as R I R^T in the body frame). ``diaginertia="0 0 0"`` keeps a point mass, which
  ``fullinertia`` refuses ("inertia must have positive eigenvalues");
- a fixed URDF joint is a child body without a joint (MJCF's weld); revolute is ``type="hinge"`` with
  ``range``, continuous an unlimited hinge, prismatic ``type="slide"`` with ``range``
  (``<compiler autolimits="true">``: a range makes the joint limited), floating a ``<freejoint>``; the
  axis is the URDF axis (both in the child frame). ``damping`` and ``frictionloss`` are the URDF
  ``<dynamics damping friction>``; ``armature`` is what the spec's transmissions hold, the sum of
  ``rotor_inertia * gear_ratio**2`` over the joint's transmissions (dynval's URDF convention, see
  :mod:`dynval.model.catalogue.urdf_writer`); a catalogue spring is ``stiffness=`` with ``springref="0"``;
- a mimic joint (``q_mimic = multiplier q_source + offset``) is ``<equality><joint joint1="mimic"
  joint2="source" polycoef="offset multiplier 0 0 0"/>``: MuJoCo's constraint is y - y0 = a0 + a1 (x - x0)
  with y joint1, x joint2 and y0 = x0 = 0 (the joints' reference positions here);
- gravity is ``<option gravity=>`` (the catalogue's ``g``, along -z);
- a root link named ``world`` is MuJoCo's world body (no body may take that name): its children are top-level
  bodies, and its own inertial, which cannot move, is not written; a floating joint's child is a top-level body
  (MuJoCo takes a free joint nowhere else), its ``pos``/``quat`` the joint origin in the root link's frame, which
  is the world's. MuJoCo's free-joint qpos is the body's world pose (``pos``/``quat`` give only its qpos0), where
  Pinocchio composes origin * q: the same coordinates when the floating joint's origin is the identity.

Massless bodies. MuJoCo 4.1's compiler refuses a *moving* body (one with a joint) whose mass or any
principal moment of inertia is under mjMINVAL = 1e-15, unless one of its joint-less child bodies has
mass and all three moments at least mjMINVAL ("mass and inertia of moving bodies must be larger than
mjMINVAL"); a joint-less body may be massless. So a massless link welded by a fixed joint is kept as
a body (it compiles, and its frame stays named), with an explicit ``<inertial mass="0" diaginertia="0 0 0">``:
Pinocchio 4.1's MJCF parser refuses a body with neither an inertial nor a geom ("Cannot get inertia from geom
and no inertia was found"). A moving body that fails the rule (the catalogue's
pendulum rod and lecture_example1's arm carry their point masses on welded children, puma560's link1
has inertia and no mass) is written with :data:`MIN_MASS` added to its mass, at its CoM (at its origin
when it has no ``<inertial>``), and :data:`MIN_MOMENT` added to each principal moment, with a comment
naming the body: M, g and the total mass then differ from the URDF's by at most about
1e-12 (1 + r^2) (r the distance in m to a joint axis upstream; measured 4.2e-12 relative on lecture_example1's
M, tests/test_mjcf_writer.py). ``<compiler boundmass boundinertia>`` is not used: it would change every body
under the bound, silently.

What MJCF cannot hold. A tensor that breaks the triangle inequality (principal moments A + B < C; dynval lint's
``triangle-inequality`` error), such as puma560's link 3 (Corke's 0.066, 0.086, 0.0125 kg m^2), is written as
it is, and MuJoCo refuses the file ("inertia must satisfy A + B >= C"); no arrangement of bodies carries it (a
sum of physical tensors is physical), and ``balanceinertia`` would replace it by its mean. Pinocchio's MJCF
parser reads it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from ...constants import STANDARD_GRAVITY
from ...errors import UnsupportedModelError
from .urdf_writer import Inertial, Joint, RobotSpec, escape, fmt, quoteattr

#: MuJoCo's mjMINVAL (mjmodel.h): the smallest mass and principal moment its compiler accepts on a moving body
MJMINVAL = 1e-15

#: the mass (kg) added to a moving body MuJoCo would refuse. 1e-12, not mjMINVAL itself: see MIN_MOMENT
MIN_MASS = 1e-12

#: the moment (kg m^2) added to each principal moment of such a body. Measured on MuJoCo 4.1 with 200
#: randomly rotated rod tensors (principal moments 0.2, 0.2, 0) written as ``fullinertia``: with 1e-15 and
#: 1e-14 added, 200 and 114 of them were refused ("inertia must have positive eigenvalues": its eigen
#: decomposition is exact to ~1e-16 of the largest moment), with 1e-13 and 1e-12 none; 1e-12 leaves a
#: factor 10 for moments up to a few kg m^2 and changes M by 1e-12 (1 + r^2) at most
MIN_MOMENT = 1e-12

_JOINT_TYPES = {"revolute": "hinge", "continuous": "hinge", "prismatic": "slide"}


def quaternion(rpy) -> tuple:
    """The unit quaternion (w, x, y, z) of URDF's roll-pitch-yaw ``rpy`` (rad), R = Rz(y) Ry(p) Rx(r).

    >>> [round(c, 12) for c in quaternion((0.0, 0.0, math.pi / 2))]
    [0.707106781187, 0.0, 0.0, 0.707106781187]
    """
    (cr, sr), (cp, sp), (cy, sy) = ((math.cos(float(a) / 2), math.sin(float(a) / 2)) for a in rpy)
    return (cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy)


def rotation(rpy) -> list:
    """The rotation matrix (3 x 3 nested lists) of URDF's ``rpy`` (rad), R = Rz(y) Ry(p) Rx(r)."""
    (cr, sr), (cp, sp), (cy, sy) = ((math.cos(float(a)), math.sin(float(a))) for a in rpy)
    return [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr]]


def _tensor(inertia) -> list:
    ixx, ixy, ixz, iyy, iyz, izz = (float(v) for v in inertia)
    return [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]


def _principal_moments(inertial: Inertial | None) -> list:
    if inertial is None:
        return [0.0, 0.0, 0.0]
    import numpy as np

    return list(np.linalg.eigvalsh(np.array(_tensor(inertial.inertia))))


def _weighs(inertial: Inertial | None) -> bool:
    """Whether MuJoCo takes this inertial as a body with mass and inertia (both at least mjMINVAL)."""
    return inertial is not None and float(inertial.mass) >= MJMINVAL and min(_principal_moments(inertial)) >= MJMINVAL


def _floored(inertial: Inertial | None) -> Inertial:
    """``inertial`` with MIN_MASS added to its mass and MIN_MOMENT to each principal moment (its tensor
    plus MIN_MOMENT times the identity: the same shift in every frame)."""
    if inertial is None:
        inertial = Inertial(0.0)
    ixx, ixy, ixz, iyy, iyz, izz = (float(v) for v in inertial.inertia)
    return Inertial(float(inertial.mass) + MIN_MASS, inertial.xyz,
                    (ixx + MIN_MOMENT, ixy, ixz, iyy + MIN_MOMENT, iyz, izz + MIN_MOMENT), inertial.rpy)


def _vec(v) -> str:
    return " ".join(fmt(float(x)) for x in v)


def _placement(xyz, rpy) -> str:
    """`` pos=".." quat=".."`` of a frame, each left out where it is the identity."""
    out = f' pos="{_vec(xyz)}"' if any(float(x) != 0.0 for x in xyz) else ""
    if any(float(a) != 0.0 for a in rpy):
        out += f' quat="{_vec(quaternion(rpy))}"'
    return out


def _inertial(i: Inertial) -> str:
    ixx, ixy, ixz, iyy, iyz, izz = (float(v) for v in i.inertia)
    head = f'<inertial pos="{_vec(i.xyz)}"'
    if ixy == ixz == iyz == 0.0:
        return f'{head}{_placement((0.0,) * 3, i.rpy)} mass="{fmt(i.mass)}" diaginertia="{_vec((ixx, iyy, izz))}"/>'
    T = _tensor(i.inertia)
    if any(float(a) != 0.0 for a in i.rpy):  # R I R^T: fullinertia takes no frame of its own
        R = rotation(i.rpy)
        T = [[sum(R[a][k] * T[k][m] * R[b][m] for k in range(3) for m in range(3)) for b in range(3)]
             for a in range(3)]
    full = (T[0][0], T[1][1], T[2][2], T[0][1], T[0][2], T[1][2])
    return f'{head} mass="{fmt(i.mass)}" fullinertia="{_vec(full)}"/>'


def _joint(j: Joint, armature: float, stiffness: float) -> str:
    if j.type == "floating":
        return f"<freejoint name={quoteattr(j.name)}/>"
    if j.type not in _JOINT_TYPES:
        raise UnsupportedModelError(f"joint {j.name!r}: a URDF {j.type!r} joint has no MJCF counterpart here "
                                    "(revolute, continuous, prismatic, fixed and floating do)")
    out = f'<joint name={quoteattr(j.name)} type="{_JOINT_TYPES[j.type]}" axis="{_vec(j.axis)}"'
    if j.type != "continuous" and j.lower is not None and j.upper is not None:
        out += f' range="{fmt(j.lower)} {fmt(j.upper)}"'
    for key, value in (("damping", j.damping), ("frictionloss", j.friction), ("armature", armature)):
        if value:
            out += f' {key}="{fmt(value)}"'
    if stiffness:
        out += f' stiffness="{fmt(stiffness)}" springref="0"'
    return out + "/>"


def render(spec: RobotSpec, gravity=(0.0, 0.0, -STANDARD_GRAVITY), stiffness: Mapping[str, float] | None = None,
           mimic: Mapping[str, tuple] | None = None) -> str:
    """MJCF text of ``spec`` (deterministic), as the module docstring maps it.

    Parameters
    ----------
    spec : RobotSpec
        The robot (links, joints, transmissions), as the catalogue builds it.
    gravity : sequence of 3 floats
        Gravitational acceleration in the world frame, m/s^2 (the catalogue's (0, 0, -g)).
    stiffness : mapping, optional
        {joint name: spring stiffness} in N m/rad or N/m, rest at q = 0 (the catalogue's springs).
    mimic : mapping, optional
        {mimic joint: (source joint, multiplier, offset)}: q_mimic = multiplier q_source + offset (rad or m),
        URDF's ``<mimic>``; written as joint equalities.

    Raises
    ------
    UnsupportedModelError
        A joint type MJCF has no counterpart for (planar), or a spec that is not one tree (one line naming it).
    """
    stiffness, mimic = dict(stiffness or {}), dict(mimic or {})
    links = {link.name: link for link in spec.links}
    children: dict[str, list] = {name: [] for name in links}
    parent_joint = {}
    for j in spec.joints:
        if j.parent not in links or j.child not in links or j.child in parent_joint:
            raise UnsupportedModelError(f"joint {j.name!r}: its links {j.parent!r} -> {j.child!r} do not make one tree "
                                        f"of the links of {spec.name!r}")
        children[j.parent].append(j)
        parent_joint[j.child] = j
    roots = [name for name in links if name not in parent_joint]
    if len(roots) != 1:
        raise UnsupportedModelError(f"robot {spec.name!r}: {len(roots)} root links ({', '.join(roots)}); MJCF "
                                    "needs one tree")
    armature: dict[str, float] = {}
    for t in spec.transmissions:
        armature[t.joint] = armature.get(t.joint, 0.0) + float(t.rotor_inertia) * float(t.gear_ratio) ** 2

    lines = ['<?xml version="1.0"?>']
    lines += [f"<!-- {escape(c).replace('--', '- -')} -->" for c in spec.comments]
    lines += [f"<mujoco model={quoteattr(spec.name)}>",
              '  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>',
              f'  <option gravity="{_vec(gravity)}"/>',
              "  <worldbody>"]

    def body(name: str, depth: int) -> None:
        pad = "  " * depth
        j = parent_joint.get(name)
        where = "" if j is None else _placement(j.xyz, j.rpy)
        lines.append(f"{pad}<body name={quoteattr(name)}{where}>")
        inertial = links[name].inertial
        moving = j is not None and j.type != "fixed"
        if moving and not _weighs(inertial) and not any(
                c.type == "fixed" and _weighs(links[c.child].inertial) for c in children[name]):
            lines.append(f"{pad}  <!-- {escape(name)}: MuJoCo refuses a moving body this light; {fmt(MIN_MASS)} kg "
                         f"and {fmt(MIN_MOMENT)} kg m^2 added (dynval.model.catalogue.mjcf_writer) -->")
            inertial = _floored(inertial)
        lines.append(f"{pad}  {_inertial(inertial or Inertial(0.0))}")
        if moving:
            lines.append(f"{pad}  {_joint(j, armature.get(j.name, 0.0), stiffness.get(j.name, 0.0))}")
        for c in children[name]:
            body(c.child, depth + 1)
        lines.append(f"{pad}</body>")

    root = roots[0]
    top = [c for c in children[root] if c.type == "floating"]  # MuJoCo takes a free joint in a top-level body only
    children[root] = [c for c in children[root] if c.type != "floating"]
    if root == "world":  # the world itself (MuJoCo's body 0, a name no other body may take): its children are top-level
        top, children[root] = children[root] + top, []
        if links[root].inertial is not None:
            lines.append("    <!-- the inertial of link 'world' is the world's: it moves nothing, not written -->")
    else:
        body(root, 2)
    for c in top:  # the root link is welded to the world at its origin: its frame is the world's
        body(c.child, 2)
    lines.append("  </worldbody>")
    if mimic:
        lines.append("  <equality>")
        for follower, (source, multiplier, offset) in mimic.items():
            lines.append(f"    <joint joint1={quoteattr(follower)} joint2={quoteattr(source)} "
                         f'polycoef="{fmt(offset)} {fmt(multiplier)} 0 0 0"/>')
        lines.append("  </equality>")
    lines.append("</mujoco>")
    return "\n".join(lines) + "\n"
