"""The ``frames`` row: every body's world pose, engine against engine, by body name.

M and g cannot see every kinematic error: a parser that drops the orientation of a base welded to the world
turns the whole robot about the vertical, which changes neither (Pinocchio issue #2782, its MJCF parser before
pull request #2934). Each body's pose can. An engine that answers :meth:`link_poses` gives, per sample, the
world pose ``T = [[R, p], [0, 1]]`` of each of its ``link_names`` (URDF links; MJCF bodies); the row compares
the bodies both engines name.

A pose is compared as four points in metres: the body's origin ``p`` and the tips of its three axes drawn
``L`` long, ``p + L R e_k``, with ``L`` the robot's reach (the largest distance of a body origin from the world
origin over the first chunk's samples, at least :data:`~dynval.tolerances.FRAMES_MIN_REACH`). An orientation
error of δ rad then shows as ``L δ`` m, on the scale of the position error it causes at the robot's far end.
"""

from __future__ import annotations

import numpy as np

from .. import tolerances as tol
from ..engines.interface import Dynamics
from .report import Check
from .rows import compare, skipped

#: the engine methods the row needs
METHOD = "link_poses"


def has_poses(engine) -> bool:
    """Whether ``engine`` answers :meth:`link_poses` (the Pinocchio, Lagrangian and MuJoCo engines do)."""
    return callable(getattr(engine, METHOD, None)) and hasattr(engine, "link_names")


def common_links(reference, candidate) -> tuple[list[str], list[int], list[int]]:
    """(names, indices in the reference's ``link_names``, in the candidate's) of the bodies both engines name, in
    the reference's order; names with ``@`` or ``:`` (a reader's own intermediate frames) are not bodies."""
    index = {n: k for k, n in enumerate(candidate.link_names)}
    names = [n for n in reference.link_names if n in index and "@" not in n and ":" not in n]
    return names, [reference.link_names.index(n) for n in names], [index[n] for n in names]


def reach(poses: np.ndarray, minimum: float) -> float:
    """The largest distance of a body origin from the world origin in ``poses`` (N, B, 4, 4), m, at least
    ``minimum``."""
    p = poses[..., :3, 3]
    return max(float(np.max(np.linalg.norm(p, axis=-1), initial=0.0)), minimum)


def points(poses: np.ndarray, L: float) -> np.ndarray:
    """(N, B, 4, 3): per body its origin and the tips of its axes drawn ``L`` m long (see the module)."""
    R, p = poses[..., :3, :3], poses[..., :3, 3]
    tips = p[..., None, :] + L * np.swapaxes(R, -1, -2)  # row k: p + L R e_k
    return np.concatenate([p[..., None, :], tips], axis=-2)


def entry_names(links: list[str]) -> list[str]:
    """The names of the flattened entries of :func:`points` (``link origin x``, ``link x-axis tip y``, ...)."""
    parts = ("origin", "x-axis tip", "y-axis tip", "z-axis tip")
    return [f"{link} {part} {c}" for link in links for part in parts for c in "xyz"]


def frames_row(reference: Dynamics, candidate: Dynamics, q, rtol, atol_factor, L: float | None = None,
               label: str = "both") -> tuple[Check, float | None]:
    """(the ``frames`` row of states ``q`` (N, nq), the reach L it used): every body's world pose, the candidate's
    against the reference's, as points in metres (:mod:`dynval.checks.frames`); ``L`` None: from these poses."""
    missing = [e.name for e in (reference, candidate) if not has_poses(e)]
    if missing:
        return skipped("frames", label, f"the {missing[0]} engine gives no body poses", rtol), L
    links, a, b = common_links(reference, candidate)
    if not links:
        return skipped("frames", label, "the two engines name no body in common", rtol), L
    P, C = reference.link_poses(q)[:, a], candidate.link_poses(q)[:, b]
    L = reach(P, tol.FRAMES_MIN_REACH) if L is None else L
    N = len(q)
    bodies = f"{len(links)} {'body' if len(links) == 1 else 'bodies'}"
    note = f"world poses of {bodies}: origins and axes drawn {L:.3g} m long, m"
    return compare("frames", label, points(C, L).reshape(N, -1), points(P, L).reshape(N, -1),
                   entry_names(links), L, rtol=rtol, atol_factor=atol_factor, note=note), L
