"""The core's tables: a :class:`~dynval.model.Model` as flat arrays, built once per model with numpy.

Both executions of the core read them: the compiled loops (:mod:`.composite_loops`) and the numpy passes
(:mod:`.composite_numpy`); this module imports no numba, so that a batch computed with numpy never loads it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...errors import InputError
from ...foundation import spatial
from ...model import Model
from . import mimic
from .kinematics import support_weights


class Layout:
    """Named blocks of consecutive slots in one row, declared once in order: each block's offset is the sum of
    the widths before it, ``width`` the row's. ``blocks`` holds (name, width, meaning) rows; numpy readers of a
    table get a block by name (``JOINT.slice("com")``), the loops its offset as a module constant."""

    def __init__(self, *blocks: tuple[str, int, str]):
        self.blocks, self._widths = blocks, {name: width for name, width, _meaning in blocks}
        self._offsets = dict(zip(self._widths, np.cumsum([0] + list(self._widths.values()))[:-1].tolist()))
        self.width = sum(self._widths.values())

    def offset(self, name: str) -> np.int64:
        """Block ``name``'s first slot (np.int64: a non-literal constant in the loops)."""
        return np.int64(self._offsets[name])

    def slice(self, name: str) -> slice:
        """Block ``name``'s slots, for a table's columns: ``table[:, JOINT.slice("com")]`` (n, 3)."""
        start = self._offsets[name]
        return slice(start, start + self._widths[name])

    def span(self, first: str, last: str) -> np.int64:
        """Slots from block ``first``'s start to block ``last``'s end (declared in that order)."""
        return np.int64(self.slice(last).stop - self._offsets[first])

#: the joint and body constants, one row per joint (:attr:`Tables.joint`)
JOINT = Layout(
    ("rotation", 9, "A: joint i's rotation in its parent body, X_R Rot(a, q) = A + sin q B + (1 - cos q) C "
                    "(Rodrigues), row-major"),
    ("rotation_sin", 9, "B"), ("rotation_versin", 9, "C"),
    ("axis", 3, "X_R a, the joint axis in the parent body"), ("origin", 3, "the joint origin in the parent body"),
    ("com", 3, "the body's CoM in body axes, m"), ("inertia", 9, "its rotational inertia about the CoM, kg m^2"),
    ("mass", 1, "kg"), ("revolute", 1, "1.0 revolute, 0.0 prismatic"), ("armature", 1, "kg m^2 or kg"))


def pack(layout, n: int, **columns) -> np.ndarray:
    """The (n, layout.width) table of a :class:`Layout` (:data:`JOINT`): each
    block's columns (n, width) or (n,), every block given once by name."""
    if set(columns) != {b[0] for b in layout.blocks}:
        raise ValueError(f"layout blocks {sorted(b[0] for b in layout.blocks)}, given {sorted(columns)}")
    table = np.zeros((n, layout.width))
    for name, width, _meaning in layout.blocks:
        table[:, layout.slice(name)] = np.asarray(columns[name], dtype=float).reshape(n, width)
    return table


@dataclass(frozen=True)
class Tables:
    """A :class:`~dynval.model.Model` as the core's flat arrays (numpy, built once per model).

    ``parent`` (n,) with the fixed root as slot n; ``joint`` (n, JOINT.width) the joint and body constants (the
    layout :data:`JOINT`: a block by name, ``joint[:, JOINT.slice("com")]``); the supporting pairs
    ``a <= b`` (a supports b, a == b included) as ``pair_a``, ``pair_b``, and ``pair_chart`` 1.0 for two different
    coordinates of a floating base's chart; ``chart`` as :attr:`dynval.model.Model.chart`; ``revolute`` (n,) bool;
    tree coordinate r is ``gain[r]`` times independent coordinate ``column[r]`` plus ``offset[r]`` (mimic joints, x
    = G q + b; the same map takes the terms back, G^T X G), ``nv`` independent coordinates; per pair,
    ``pair_weight`` gain_a gain_b and ``pair_armature`` gain_a^2 armature_a on a diagonal pair (else 0); M's writes
    per sample as (flat index into an (nv, nv) matrix, pair) rows, each pair's entry and its mirror (none on the
    diagonal): ``stores`` each entry's first value, in address order, and ``adds`` those added to it after (mimic
    joints sharing an entry); ``dense`` when they write every entry of M (a serial chain: its M needs no zeroing).
    A ball joint's three coordinates are a chart too (:mod:`.ball`): ``balls``, and ``pair_chart`` 1.0 between two of
    them; only the numpy execution reads them (:mod:`.core_choice`).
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
    #: the q column of each tree coordinate's value (its chart coordinates' are zeroed: a floating base's, a ball's)
    q_column: np.ndarray | None = None
    #: (nb, 2): the first tree coordinate of each ball joint's three and the q column of its quaternion (x, y, z, w)
    balls: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=np.int64))


def tables(model: Model, G: np.ndarray | None = None, offset: np.ndarray | None = None, layout=None) -> Tables:
    """The core's :class:`Tables` of ``model`` (any tree, a floating base's chart included); with G (n, nv),
    one nonzero per row, and offset b (n,) (:meth:`dynval.model.Model.mimic_map`, the base's rows prepended)
    the core reads the independent coordinates q, x = G q + b, and gives the terms in them,
    ``M = G^T M_x G``, ``g = G^T g_x`` and likewise (:mod:`.mimic`). ``layout`` (a
    :class:`dynval.model.Configuration` of the independent coordinates) places them in q when the tree has ball
    joints (default: one q column per coordinate after a floating base's seven)."""
    n = model.n
    G = np.eye(n) if G is None else G
    column, gain = mimic.gather_map(G)
    X_R, K = model.placement[:, :3, :3], spatial.skew(model.axes)
    joint = pack(JOINT, n, rotation=X_R.reshape(n, 9), rotation_sin=(X_R @ K).reshape(n, 9),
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
    group = np.full(n, -1)  # each tree coordinate's chart (a floating base's, a ball's), -1 none
    for k, (start, stop) in enumerate(model.charts):
        group[start:stop] = k
    firsts = np.array(model.ball_groups, dtype=np.int64)
    q_column = column + (1 if model.chart else 0)
    balls = np.zeros((0, 2), dtype=np.int64)
    if len(firsts):
        q_column = np.where(layout.column[column] >= 0, layout.column[column], 0)
        balls = np.stack([firsts, layout.balls[:, 1]], axis=1).astype(np.int64)
    return Tables(parent=np.array([n if k < 0 else k for k in model.parent], dtype=np.int64), joint=joint,
                  pair_a=pair_a, pair_b=pair_b,
                  pair_chart=((group[pair_a] >= 0) & (group[pair_a] == group[pair_b]) & ~diagonal).astype(float),
                  chart=model.chart, revolute=model.revolute.copy(), column=column, gain=gain,
                  offset=np.zeros(n) if offset is None else np.asarray(offset, dtype=float), nv=nv,
                  pair_weight=gain[pair_a] * gain[pair_b],
                  pair_armature=np.where(diagonal, gain[pair_a] ** 2 * model.armature[pair_a], 0.0),
                  stores=stores, adds=writes[~first], dense=bool(first.sum() == nv * nv), q_column=q_column,
                  balls=balls)


def checked_out(out, shape: tuple, mass_matrix: bool) -> np.ndarray:
    """``out`` itself when either execution of the core can write M into it: an ndarray of ``shape``, float64,
    C-ordered, aligned and writable (a copy would not be the caller's array); an
    :class:`~dynval.errors.InputError` naming ``out`` otherwise."""
    if not mass_matrix:
        raise InputError("out= receives M: it needs mass_matrix=True")
    if not isinstance(out, np.ndarray) or out.shape != shape:
        raise InputError(f"out= must be an ndarray of shape {shape}, got {getattr(out, 'shape', type(out).__name__)}")
    if out.dtype != np.float64 or not (out.flags.c_contiguous and out.flags.aligned and out.flags.writeable):
        raise InputError(f"out= must be a writable, C-ordered, aligned float64 array, got {out.dtype} "
                         f"(C-ordered {out.flags.c_contiguous}, writable {out.flags.writeable})")
    return out


def plain(x, dtype=np.float64, writable: bool = True) -> np.ndarray:
    """``x`` as the core's arguments are compiled: a C-ordered, aligned, native ndarray of ``dtype``, writable
    unless ``writable`` is False; ``x`` itself when it is one (a check of its flags, cheaper than np.require's for
    a one-state call's small arrays), else a copy (numba keys a compiled specialisation by dtype, layout and
    writability: a read-only, strided, Fortran-ordered, float32, integer or big-endian q would compile another
    core, a minute's work, and keep both in numba's cache).

    >>> a = np.zeros(3)
    >>> plain(a) is a, plain(a[::2]).flags.c_contiguous, plain([1, 2], np.int64).dtype
    (True, True, dtype('int64'))
    """
    if type(x) is np.ndarray and x.dtype == dtype and x.dtype.isnative:
        flags = x.flags
        if flags.c_contiguous and flags.aligned and (flags.writeable or not writable):
            return x
    return np.require(x, dtype=dtype, requirements=("C", "A", "W", "E") if writable else ("C", "A", "E"))


def batch(tab: Tables, q, qd, gravity, placement=None, *, derivatives: bool, gravity_jacobian: bool,
          mass_matrix: bool, gravity_terms: bool, out=None) -> tuple:
    """A batch as both executions of the core read it, and the outputs they write (shapes and flags as
    :func:`.composite.terms`): ``(q, qd, X, a0, outputs, wanted)``, q and qd :func:`plain` (qd None without
    rates), X the placement (4, 4), a0 = (0, -gravity) (6,), ``outputs`` every array by name (zeroed where a
    term is added into; M not zeroed when its pairs store every entry, and ``out`` itself when given) and
    ``wanted`` which of them the caller asked for. A q or qd of the wrong shape is a ValueError naming it (the
    compiled loops read them unchecked)."""
    q = plain(q)
    N, columns = q.shape[0], tab.nv + (1 if tab.chart else 0) + len(tab.balls)
    if q.ndim != 2 or q.shape[1] != columns:
        raise ValueError(f"the core's q is (N, {columns}) for this tree, got {q.shape}")
    velocities = qd is not None
    qd = plain(qd) if velocities else None
    if velocities and qd.shape != (N, tab.nv):
        raise ValueError(f"the core's qd is ({N}, {tab.nv}) for this tree, got {qd.shape}")
    X = np.eye(4) if placement is None else np.asarray(placement, dtype=float)
    a0 = np.concatenate([np.zeros(3), -np.asarray(gravity, dtype=float)])
    nv = tab.nv
    wanted = {"M": mass_matrix, "R": derivatives, "P": derivatives, "Mdot": derivatives, "dg": gravity_jacobian}
    # zero where no pair writes; M's pairs store their entries, so a dense M is not zeroed first (zeroing memory
    # the heap hands back costs a pass over it)
    outputs = {k: (np.empty if k == "M" and tab.dense else np.zeros)((N, nv, nv) if w else (0, nv, nv))
               for k, w in wanted.items() if not (k == "M" and out is not None)}
    if out is not None:
        outputs["M"] = checked_out(out, (N, nv, nv), mass_matrix)
        if not tab.dense:
            outputs["M"].fill(0.0)
    outputs.update(g=np.zeros((N if gravity_terms else 0, nv)), V=np.empty(N if gravity_terms else 0),
                   T=np.empty(N if velocities else 0))
    wanted.update(g=gravity_terms, V=gravity_terms, T=velocities)
    return q, qd, X, a0, outputs, {k: bool(v) for k, v in wanted.items()}
