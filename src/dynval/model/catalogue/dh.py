"""Denavit-Hartenberg tables to URDF (standard and modified convention).

Standard DH (Spong, Corke): ``A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``; link i's
inertial data is given in DH frame i, at the far end of link i.
Modified DH (Craig): ``A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)``; a row
holds ``a_{i-1}``, ``alpha_{i-1}`` and link i's data is in frame i, on joint i's axis.

URDF needs the joint motion last in each link transform, so the URDF frame of link
i is ``F_{i-1} Rz(theta_i) Tz(d_i)`` (standard) and the remaining ``Tx(a_i) Rx(alpha_i)``
goes into the next joint's origin and into link i's ``<inertial>`` origin, which is
therefore rotated by ``alpha_i``. For modified DH the URDF link frame is DH frame i.
A fixed joint adds a massless ``tool`` link at the last DH frame.

The table may hold SymPy symbols for the lengths ``a``, ``d``, the CoM, the mass, the
inertia and the rotor data (used by :mod:`dynval.symbolic`); the angles
``alpha``, ``theta`` and ``inertia_rpy`` must be numbers, so every rotation stays
numeric. Transforms with a symbolic translation are numpy object arrays; with plain
numbers the computation is exactly the float one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import ParameterError
from ...foundation import spatial
from . import urdf_writer as uw
from . import xmath


@dataclass(frozen=True)
class DHRow:
    """One DH row plus link i's dynamics.

    Lengths in m, angles in rad; ``theta`` (revolute) or ``d`` (prismatic) is the
    joint-variable offset. ``com`` (m) is given in DH frame i; ``inertia`` (kg m^2, about
    the CoM, as ixx, ixy, ixz, iyy, iyz, izz) in a frame rotated by ``inertia_rpy`` from
    DH frame i. Limits in rad or m (revolute default +-pi; a prismatic row must give
    them). ``rotor_inertia`` (kg m^2) and ``gear_ratio`` give the armature
    ``rotor_inertia * gear_ratio**2``.
    """

    a: float
    alpha: float
    d: float
    theta: float = 0.0
    joint: str = "revolute"
    mass: float = 0.0
    com: tuple = (0.0, 0.0, 0.0)
    inertia: tuple = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    inertia_rpy: tuple = (0.0, 0.0, 0.0)
    lower: float | None = None
    upper: float | None = None
    rotor_inertia: float = 0.0
    gear_ratio: float = 1.0


def _transform(R=None, p=None) -> np.ndarray:
    """:func:`dynval.foundation.spatial.transform`, as an object array when ``p`` holds SymPy values."""
    if p is None or not xmath.any_symbolic(p):
        return spatial.transform(R=R, p=p)
    T = np.eye(4, dtype=object)
    if R is not None:
        T[:3, :3] = R
    T[:3, 3] = p
    return T


def _tx_rx(a: float, alpha: float) -> np.ndarray:
    return _transform(p=[a, 0.0, 0.0]) @ spatial.transform(R=spatial.rotx(alpha))


def _rz_tz(theta: float, d: float) -> np.ndarray:
    return _transform(R=spatial.rotz(theta), p=[0.0, 0.0, d])


def _xyz_rpy(T: np.ndarray) -> tuple[tuple, tuple]:
    return tuple(T[:3, 3]), tuple(spatial.matrix_to_rpy(T[:3, :3]))


def dh_to_spec(
    name: str,
    rows: list[DHRow],
    convention: str = "standard",
    comments: tuple = (),
    prefix: str = "",
) -> uw.RobotSpec:
    """Build a :class:`~dynval.model.catalogue.urdf_writer.RobotSpec` from a DH table.

    Joint i is named ``{prefix}joint{i}`` and moves link ``{prefix}link{i}``;
    the base is ``{prefix}link0`` and the last DH frame is ``{prefix}tool``.
    """
    if convention not in ("standard", "modified"):
        raise ParameterError(f"DH convention must be 'standard' or 'modified', not {convention!r}")
    links = [uw.Link(f"{prefix}link0")]
    joints, transmissions = [], []
    post_prev = np.eye(4)  # transform from URDF link frame i-1 to DH frame i-1
    for i, r in enumerate(rows, start=1):
        if r.joint not in ("revolute", "prismatic"):
            raise ParameterError(f"DH row {i}: joint must be revolute or prismatic, not {r.joint!r}")
        if xmath.any_symbolic((r.alpha, r.theta, *r.inertia_rpy)):
            raise ParameterError(f"DH row {i}: alpha, theta and inertia_rpy must be numbers "
                                 "(symbolic lengths, CoMs, masses and inertias are supported)")
        if convention == "standard":
            pre, post = post_prev, _tx_rx(r.a, r.alpha)
        else:
            pre, post = _tx_rx(r.a, r.alpha), np.eye(4)
        # the joint variable enters last: Rz(theta + q) Tz(d) or Rz(theta) Tz(d + q)
        lower, upper = r.lower, r.upper
        if r.joint == "revolute":
            lower = -np.pi if lower is None else lower
            upper = np.pi if upper is None else upper
        elif lower is None or upper is None:
            raise ParameterError(f"DH row {i}: a prismatic joint needs lower and upper limits (m)")
        origin = pre @ _rz_tz(r.theta, r.d)
        xyz, rpy = _xyz_rpy(origin)
        jname, lname = f"{prefix}joint{i}", f"{prefix}link{i}"
        joints.append(
            uw.Joint(jname, r.joint, links[-1].name, lname, xyz, rpy, (0.0, 0.0, 1.0), lower, upper)
        )
        com_xyz = (post @ np.append(r.com, 1.0))[:3]
        frame = post @ spatial.transform(R=spatial.rpy_to_matrix(r.inertia_rpy))
        links.append(
            uw.Link(lname, uw.Inertial(r.mass, tuple(com_xyz), tuple(r.inertia), _xyz_rpy(frame)[1]))
        )
        if r.rotor_inertia:
            transmissions.append(uw.Transmission(jname, r.gear_ratio, r.rotor_inertia))
        post_prev = post
    xyz, rpy = _xyz_rpy(post_prev)
    links.append(uw.Link(f"{prefix}tool"))
    joints.append(uw.Joint(f"{prefix}tool_joint", "fixed", f"{prefix}link{len(rows)}", f"{prefix}tool", xyz, rpy))
    return uw.RobotSpec(name, tuple(links), tuple(joints), tuple(transmissions), tuple(comments))
