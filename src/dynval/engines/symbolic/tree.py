"""The kinematic tree the symbolic derivation runs on, from a catalogue build or a URDF model.

A :class:`Tree` is a fixed-base tree of revolute and prismatic joints in SymPy: per
joint its parent body, the joint frame's placement in the parent body's frame (4, 4),
its unit axis, damping, armature (``rotor_inertia * gear_ratio**2``, Drake's
convention), spring stiffness and input gain; per rigid piece (:class:`Part`) its body,
mass, centre of mass and inertia about it in the body frame. Joint i moves body i, in
depth-first document order, the order :func:`dynval.formats.urdf.load_model` walks a URDF
(URDF specification: fixed joints fold into their parent body). Every number goes
through :func:`dynval.engines.symbolic.exact.number`, so the tree is exact.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from .exact import exact_rotation, inertia_matrix, number, rotation, transform, unit, vector


@dataclass(frozen=True)
class Part:
    """A rigid piece fixed to moving body ``body``: mass, CoM (3x1) and inertia about
    the CoM (3x3), both in the body frame."""

    body: int
    name: str
    mass: sp.Expr
    com: sp.Matrix
    inertia: sp.Matrix


@dataclass(frozen=True)
class Tree:
    """A fixed-base kinematic tree in SymPy; joint i moves body i (depth-first order)."""

    name: str
    joint_names: tuple
    joint_types: tuple
    parent: tuple
    placement: tuple  # 4x4 joint frame in the parent body's frame
    axis: tuple  # 3x1 unit axis in the joint frame
    damping: tuple
    armature: tuple
    stiffness: tuple
    input_gain: tuple
    parts: tuple
    gravity: sp.Matrix  # 3x1, world frame


def tree_from_spec(spec, springs: dict, gains: dict, gravity: sp.Matrix) -> Tree:
    """Walk a catalogue :class:`~dynval.model.catalogue.urdf_writer.RobotSpec` (possibly holding
    SymPy symbols) depth-first in document order, as :func:`dynval.formats.urdf.load_model`
    walks a URDF: fixed joints fold into their parent body."""
    links = {link.name: link for link in spec.links}
    children = {name: [] for name in links}
    child_of = set()
    for j in spec.joints:
        children[j.parent].append(j)
        child_of.add(j.child)
    roots = [name for name in links if name not in child_of]
    armature = {}
    for t in spec.transmissions:
        armature[t.joint] = armature.get(t.joint, 0) + number(t.rotor_inertia) * number(t.gear_ratio) ** 2
    moving, parent, placement, parts = [], [], [], []
    todo = [(roots[0], -1, sp.eye(4), None)]
    while todo:
        link_name, body, T, via = todo.pop()
        if via is not None:
            X = transform(rotation(via.rpy), vector(via.xyz))
            if via.type == "fixed":
                T = T * X
            else:
                moving.append(via)
                parent.append(body)
                placement.append(T * X)
                body, T = len(moving) - 1, sp.eye(4)
        ine = links[link_name].inertial
        if ine is not None and body >= 0 and number(ine.mass) != 0:
            R_in = rotation(ine.rpy)
            R = T[:3, :3]
            com = R * vector(ine.xyz) + T[:3, 3]
            inertia = R * R_in * inertia_matrix(ine.inertia) * R_in.T * R.T
            parts.append(Part(body, link_name, number(ine.mass), com, inertia))
        todo.extend((j.child, body, T, j) for j in reversed(children[link_name]))
    axes = [unit(j.axis) for j in moving]
    return Tree(
        name=spec.name, joint_names=tuple(j.name for j in moving), joint_types=tuple(j.type for j in moving),
        parent=tuple(parent), placement=tuple(placement), axis=tuple(axes),
        damping=tuple(number(j.damping or 0.0) for j in moving),
        armature=tuple(armature.get(j.name, sp.S.Zero) for j in moving),
        stiffness=tuple(number(springs.get(j.name, 0.0)) for j in moving),
        input_gain=tuple(number(gains.get(j.name, 1.0)) for j in moving),
        parts=tuple(parts), gravity=gravity,
    )


def tree_from_model(model, stiffness, gravity: sp.Matrix) -> Tree:
    """A :class:`dynval.model.Model` (a URDF read through yourdfpy; numbers only)."""
    parts = []
    for i, b in enumerate(model.bodies):
        if number(b.mass) != 0:
            I = sp.Matrix(3, 3, [number(v) for v in np.asarray(b.inertia).ravel()])
            parts.append(Part(i, b.name, number(b.mass), vector(b.com), (I + I.T) / 2))
    return Tree(
        name=model.name, joint_names=model.joint_names, joint_types=tuple(j.type for j in model.joints),
        parent=tuple(model.parent),
        placement=tuple(transform(exact_rotation(X[:3, :3]), vector(X[:3, 3])) for X in model.placement),
        axis=tuple(unit(j.axis) for j in model.joints),
        damping=tuple(number(j.damping) for j in model.joints),
        armature=tuple(number(j.armature) for j in model.joints),
        stiffness=tuple(number(k) for k in stiffness), input_gain=tuple(sp.S.One for _ in model.joints),
        parts=tuple(parts), gravity=gravity,
    )
