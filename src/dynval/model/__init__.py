"""dynval's own model of a robot: plain frozen records, whatever file it was read from.

This is what the hand-written Lagrangian engine works from. It never touches
Pinocchio. A reader (:mod:`dynval.formats.urdf` for URDF) builds it; the catalogue
writes the files it is read from (:mod:`dynval.model.catalogue`).

Fixed joints are merged: every link reached from a moving joint's child through
fixed joints becomes part of that joint's *body*, its inertia moved into the body
frame (``R I R^T`` for a rotated ``<inertial>`` frame, then the parallel-axis
theorem). Bodies are numbered in depth-first tree order, joint i moving body i,
with ``parent[i]`` the index of the parent body (-1 for the fixed root).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import URDFError


def frozen(a) -> np.ndarray:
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
    #: the Lagrangian engine's extended model (:func:`dynval.engines.lagrange.floating.floating_model`)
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


