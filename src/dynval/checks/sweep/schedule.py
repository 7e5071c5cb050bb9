"""``dynval.checks.sweep.schedule``: the order of a sweep's work, longest expected first, from a cost model read off
each URDF's text (no model, no engine built).

A pool that takes the work in the order given and starts the longest robots last ends on one busy worker
and the others idle (issue 21: ``--zoo --jobs 2`` started tiago_dual, 51.5 s, last, and its last 50 s ran
on one worker). Longest-processing-time-first (Graham, 1969) bounds the makespan by 4/3 of the best order's.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

from ...errors import DynvalError
from ...model.catalogue import example_robot_data as erd
from ...model.catalogue.resolve import default_floating_base, resolve_urdf

COST_READ_LIMIT = 16 * 2**20
"""Bytes of a URDF read to estimate its cost (16 MiB): the largest example-robot-data file is well under
1 MiB (tiago_dual's 0.25 MiB); past this the estimate counts what it read (an estimate only orders the work)."""

_JOINT = re.compile(rb"<joint\b[^>]*?\btype\s*=\s*[\"']\s*(\w+)[^>]*>(.*?)</joint>", re.S)
_LINK = re.compile(rb"<link\b")
_VELOCITIES = {b"revolute": 1, b"continuous": 1, b"prismatic": 1, b"planar": 3, b"floating": 6}


@dataclass(frozen=True)
class Size:
    """What a URDF's text says about a robot's size, without building it: ``nv`` velocity coordinates
    (mimic joints counted, a floating base's 6 included), ``mimic`` joints, ``links``."""

    nv: int = 0
    mimic: int = 0
    links: int = 0


def size_of(target: str, floating_base: bool | None = None) -> Size:
    """The :class:`Size` of a target (catalogue name, example-robot-data name or URDF path), from its URDF's
    text (tags counted, no XML parse); ``Size()`` when it cannot be read (its worker will say why)."""
    try:
        name, path = resolve_urdf(target)
        with open(path, "rb") as f:
            text = f.read(COST_READ_LIMIT)
    except (DynvalError, OSError, ValueError):
        return Size()
    if floating_base is None:
        floating_base = not erd.ZOO[name].fixed_base if name in erd.ZOO else default_floating_base(path)
    joints = [(kind.lower(), body) for kind, body in _JOINT.findall(text)]
    moving = [(_VELOCITIES[kind], body) for kind, body in joints if kind in _VELOCITIES]
    floating = floating_base and all(kind != b"floating" for kind, _ in joints)
    return Size(sum(n for n, _ in moving) + 6 * floating, sum(b"<mimic" in body for _, body in moving),
                len(_LINK.findall(text)))


def expected_seconds(size: Size, samples: int) -> float:
    """A worker's expected seconds for one robot of this ``size`` at ``samples`` samples: the cost model
    ``a + c · samples · nv^p`` with (a, c, p) = :data:`COST_MODEL`. Only the order it gives is used."""
    a, c, p = COST_MODEL
    return a + c * samples * max(size.nv, 1) ** p


COST_MODEL = (0.27, 8.1e-7, 2.0)
"""(a, c, p) of :func:`expected_seconds`: a + c·samples·nv^p seconds, nv counting mimic joints (both engines
work in the full tree). Least-squares fit to one process's CPU seconds per robot over the whole zoo, one BLAS
thread, 1000 samples, the Lagrangian side in numpy (2-core AMD EPYC loaded by other jobs): tiago_dual (nv 101)
8.3 s, romeo (61) 2.7 s, talos_full (50) 2.4 s, g1_with_hand (49) 2.4 s, worst residual 0.57 s (p = 1.5 fits
worse: 0.85 s); M's eigenvalues and solves are O(nv³) per sample but the O(nv²) terms dominate up to nv ≈ 100.
Only the order it gives is used (the same for any a, c > 0 at this p)."""


def longest_first(costs: Sequence[float]) -> list[int]:
    """Indices of ``costs`` from the largest to the smallest; equal costs keep their order (a stable sort).

    >>> longest_first([1.0, 5.0, 1.0, 3.0])
    [1, 3, 0, 2]
    """
    return sorted(range(len(costs)), key=lambda k: -costs[k])
