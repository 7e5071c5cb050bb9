"""A tree of links and joints, in any format's terms, assembled into dynval's :class:`~dynval.model.Model`.

Every reader (:mod:`dynval.formats.urdf`, :mod:`dynval.formats.mjcf_mujoco`) turns its file into links, each
with its inertia in its own frame, and :class:`~dynval.model.Joint` records; :func:`assemble` merges the links
that fixed joints weld together into bodies, so that the same rules hold whatever file a model came from.
"""

from __future__ import annotations

import numpy as np

from . import Body, Joint, Model, frozen


def assemble(name: str, inertials: dict, joints: list[Joint]) -> Model:
    """A :class:`~dynval.model.Model` from links and joints.

    Parameters
    ----------
    name : str
        The robot's name.
    inertials : dict[str, tuple[float, ndarray (3,), ndarray (3, 3)]]
        Per link, in document order: mass (kg), CoM (m) and inertia about the CoM (kg m^2), in the link frame.
    joints : list of Joint
        Every joint, in document order; a ``floating`` joint only under the root link.

    Fixed joints are merged: every link reached from a moving joint's child through fixed joints becomes part
    of that joint's body, its inertia moved into the body frame (``R I R^T``, then the parallel-axis theorem,
    :func:`combine_inertias`). Bodies are numbered in depth-first document order. The links must form one tree
    with one root (the reader checks it).
    """
    children_of_joints = {j.child for j in joints}
    roots = [name for name in inertials if name not in children_of_joints]  # exactly one, checked by the reader
    children: dict[str, list[Joint]] = {name: [] for name in inertials}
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
        m, c, I = inertials[link_name]
        R = T[:3, :3]
        parts[body].append((m, R @ c + T[:3, 3], R @ I @ R.T))
        members[body].append(link_name)
        todo.extend((j.child, body, T, j) for j in reversed(children[link_name]))

    bodies = []
    for i, j in enumerate(moving):
        m, c, I = combine_inertias(parts[i])
        bodies.append(Body(j.child, m, frozen(c), frozen(I), tuple(members[i])))
    m, c, I = combine_inertias(parts[-1])
    return Model(
        name=name, root=start, joints=tuple(moving), bodies=tuple(bodies), parent=tuple(parent),
        placement=frozen(np.array(placement).reshape(len(moving), 4, 4)),
        root_body=Body(start, m, frozen(c), frozen(I), tuple(members[-1])),
        fixed_joints=tuple(fixed), frames={k: (b, frozen(T)) for k, (b, T) in frames.items()},
        floating_joint=None if flyer is None else flyer.name,
        floating_origin=None if flyer is None else frozen(flyer.origin),
    )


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
