"""The core's tables: a :class:`~dynval.model.Model` as flat arrays, built once per model with numpy.

Both executions of the core read them: the compiled loops (:mod:`.composite_loops`) and the numpy passes
(:mod:`.composite_numpy`); this module imports no numba, so that a batch computed with numpy never loads it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import spatial
from ..model import Model
from . import mimic
from .kinematics import support_weights


@dataclass(frozen=True)
class Layout:
    """Named slot ranges of a flat row, each offset derived from the widths before it (so that no two
    overlap and no offset is typed by hand)."""

    widths: tuple[tuple[str, int], ...]

    def offset(self, name: str) -> int:
        """The first slot of ``name``."""
        names = [k for k, _ in self.widths]
        return sum(w for _, w in self.widths[:names.index(name)])

    def slice(self, name: str) -> slice:
        """The slots of ``name``, ``row[layout.slice(name)]``."""
        start = self.offset(name)
        return slice(start, start + dict(self.widths)[name])

    @property
    def width(self) -> int:
        """Slots in a row."""
        return sum(w for _, w in self.widths)


#: Joint constants, one row per joint in Tables.joint: joint i's rotation in its parent body,
#: X_R Rot(a, q) = rotation + sin q rotation_sin + (1 - cos q) rotation_versin (Rodrigues, each row-major),
#: the axis X_R a and the origin in the parent body, the body's CoM and rotational inertia about it in body
#: axes (row-major), mass, 1.0 if revolute (0.0 prismatic), armature.
JOINT = Layout((("rotation", 9), ("rotation_sin", 9), ("rotation_versin", 9), ("axis", 3), ("origin", 3),
                ("com", 3), ("inertia", 9), ("mass", 1), ("revolute", 1), ("armature", 1)))


def joint_table(**columns) -> np.ndarray:
    """The (n, JOINT.width) joint constants the core reads, from one (n, width) array per :data:`JOINT` name
    (rotation, rotation_sin, rotation_versin (n, 9); axis, origin, com (n, 3); inertia (n, 9); mass, revolute,
    armature (n,))."""
    if set(columns) != {k for k, _ in JOINT.widths}:
        raise TypeError(f"joint_table takes {[k for k, _ in JOINT.widths]}, got {sorted(columns)}")
    n = len(columns["mass"])
    J = np.zeros((n, JOINT.width))
    for name, width in JOINT.widths:
        J[:, JOINT.slice(name)] = np.asarray(columns[name], dtype=float).reshape(n, width)
    return J


@dataclass(frozen=True)
class Tables:
    """A :class:`~dynval.model.Model` as the core's flat arrays (numpy, built once per model).

    ``parent`` (n,) with the fixed root as slot n; ``joint`` (n, JOINT.width) the joint and body constants
    (:data:`JOINT`); the supporting pairs ``a <= b`` (a supports b, a == b included) as ``pair_a``,
    ``pair_b``, and ``pair_chart`` 1.0 for two different coordinates of a floating base's chart;
    ``chart`` as :attr:`dynval.model.Model.chart`; ``revolute`` (n,) bool; tree coordinate r is
    ``gain[r]`` times independent coordinate ``column[r]`` plus ``offset[r]`` (mimic joints, x = G q + b; the
    same map takes the terms back, G^T X G), ``nv`` independent coordinates; per pair, ``pair_weight``
    gain_a gain_b and ``pair_armature`` gain_a^2 armature_a on a diagonal pair (else 0); M's writes per sample
    as (flat index into an (nv, nv) matrix, pair) rows, each pair's entry and its mirror (none on the
    diagonal): ``stores`` each entry's first value, in address order, and ``adds`` those added to it after
    (mimic joints sharing an entry); ``dense`` when they write every entry of M (a serial chain: its M
    needs no zeroing).
    """

    parent: np.ndarray
    joint: np.ndarray
    pair_a: np.ndarray
    pair_b: np.ndarray
    pair_chart: np.ndarray
    chart: int
    revolute: np.ndarray
    column: np.ndarray
    gain: np.ndarray
    offset: np.ndarray
    nv: int
    pair_weight: np.ndarray
    pair_armature: np.ndarray
    stores: np.ndarray
    adds: np.ndarray
    dense: bool


def tables(model: Model, G: np.ndarray | None = None, offset: np.ndarray | None = None) -> Tables:
    """The core's :class:`Tables` of ``model`` (any tree, a floating base's chart included); with G (n, nv),
    one nonzero per row, and offset b (n,) (:meth:`dynval.model.Model.mimic_map`, the base's rows prepended)
    the core reads the independent coordinates q, x = G q + b, and gives the terms in them,
    ``M = G^T M_x G``, ``g = G^T g_x`` and likewise (:mod:`.mimic`)."""
    n = model.n
    G = np.eye(n) if G is None else G
    column, gain = mimic.gather_map(G)
    X_R, K = model.placement[:, :3, :3], spatial.skew(model.axes)
    joint = joint_table(rotation=X_R.reshape(n, 9), rotation_sin=(X_R @ K).reshape(n, 9),
                        rotation_versin=(X_R @ K @ K).reshape(n, 9), axis=np.einsum("nab,nb->na", X_R, model.axes),
                        origin=model.placement[:, :3, 3], com=model.com, inertia=model.inertia.reshape(n, 9),
                        mass=model.mass, revolute=model.revolute, armature=model.armature)
    W = support_weights(model)
    pairs = np.array([(a, b) for b in range(n) for a in range(b + 1) if W[a, b] > 0], dtype=np.int64).reshape(-1, 2)
    pair_a, pair_b = pairs[:, 0].copy(), pairs[:, 1].copy()
    nv = G.shape[1]
    ca, cb = column[pair_a], column[pair_b]
    diagonal = pair_a == pair_b
    entry = np.stack([ca * nv + cb, np.where(diagonal, -1, cb * nv + ca)], axis=1).astype(np.int64)
    writes = np.stack([entry.ravel(), np.repeat(np.arange(len(entry)), 2)], axis=1)  # (flat index, pair) in
    writes = writes[writes[:, 0] >= 0]  # pair order, each entry then its mirror
    first = np.zeros(len(writes), dtype=bool)
    first[np.unique(writes[:, 0], return_index=True)[1]] = True
    stores = writes[first][np.argsort(writes[first][:, 0])]  # in address order: a sample's lines in turn
    return Tables(parent=np.array([n if k < 0 else k for k in model.parent], dtype=np.int64), joint=joint,
                  pair_a=pair_a, pair_b=pair_b,
                  pair_chart=((pair_b < model.chart) & ~diagonal).astype(float),
                  chart=model.chart, revolute=model.revolute.copy(), column=column, gain=gain,
                  offset=np.zeros(n) if offset is None else np.asarray(offset, dtype=float), nv=nv,
                  pair_weight=gain[pair_a] * gain[pair_b],
                  pair_armature=np.where(diagonal, gain[pair_a] ** 2 * model.armature[pair_a], 0.0),
                  stores=stores, adds=writes[~first], dense=bool(first.sum() == nv * nv))
