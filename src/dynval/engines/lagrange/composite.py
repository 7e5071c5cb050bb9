"""The engine's compiled core: every quantity of Lagrange's equation from the bodies' energies in world axes.

One of the core's two executions on the same :class:`~.tables.Tables` (the other, with no compile, is
:mod:`.composite_numpy`; :mod:`.core_choice` picks one for the work a command plans). The numpy modules
:mod:`.kinematics`, :mod:`.mass_matrix`, :mod:`.gravity`, :mod:`.energy` write the same sums over CoM
Jacobians; they are kept only as the reference the tests compare both executions against.

The kinetic energy of body k is ``T_k = 1/2 V_k^T I_k V_k`` (Lynch & Park 2017, Eq 8.42; lecture notes
Eq 2.1), with everything in world axes at the world origin: ``V_k = (w_k, v_k)`` the body's twist (angular
velocity, velocity of the body point at the origin), ``I_k`` its spatial inertia about the origin, written
with ten numbers (m, h = m c, Ibar = R I R^T + m (|c|^2 1 - c c^T)), and ``V_k = sum_{i <= k} s_i qd_i``
summed over the joints i supporting body k, ``s_i = (z_i, p_i x z_i)`` (revolute) or ``(0, z_i)``
(prismatic). Then ``T = 1/2 qd^T M qd`` gives M (Lynch & Park Eq 8.59), and exchanging the two sums,
the bodies and the joints,

    M_ij = sum_{k beyond i and j} s_i^T I_k s_j = s_i^T Ic_j s_j,  i <= j,   Ic_j = sum_{k in subtree(j)} I_k,

the composite inertia of the subtree (Walker & Orin 1982, in world axes). The partial derivatives of
M follow from two facts: moving q_l turns everything beyond l, so ``ds_j/dq_l = s_l x s_j`` for l
supporting j, and ``dI_k/dq_l = s_l x* I_k - I_k s_l x`` for l supporting k (``x`` and ``x*`` the motion
and force cross products, Featherstone 2008, sec. 2.9). Contracted with qd (never the (n, n, n) tensor):

    R_ij = sum_l dM_ij/dq_l qd_l = sdot_i . Ic_j s_j + s_i . (Idot_j s_j + Ic_j sdot_j),   i <= j,
    P_ij = sum_l dM_il/dq_j qd_l = d(M qd)_i/dq_j     (the second contraction of the Christoffel symbols)
         = Ic_i s_i . sdot_j                              (j <= i),
         = s_i . (s_j x* Hc_j + Ic_j sdot_j)              (i < j),

with ``sdot_j = V_parent(j) x s_j``, ``Idot_k = V_k x* I_k - I_k V_k x``, ``Hc_j = sum_{k in subtree(j)}
I_k V_k`` the subtree's momentum and composite sums Idot_j likewise: O(n d) per state for depth d,
after O(n) body terms. Mdot, from the time route, is R with the axes' own rates (the same sums in a
tree). Gravity: ``V = -sum_k m_k g . c_k`` and ``g_j = dV/dq_j = s_j . Ic_j a0`` with ``a0 = (0, -g)``
(gravity as an acceleration of the root), and dg/dq is P's sum with (a0, Ic a0) in place of the
velocities and momenta. The dynamics themselves (h, tau, qdd, C) are arithmetic on these terms
(:mod:`.dynamics`, :mod:`.coriolis`).

A floating base's exponential chart (:mod:`.floating`) changes two things among its six coordinates: the
second derivatives are symmetric averages (:func:`~.kinematics.support_weights`), so there ``sdot_j =
1/2 V_base x s_j`` and each pair (i != j) of base coordinates gets ``-1/2 (s_i x s_j) . Hc`` in P (and in
dg/dq, with Ic a0); Mdot keeps the axes fixed in the base body, ``sdot_j = V_base x s_j``.

The loops are in :mod:`.composite_loops`, compiled with numba; this module turns a batch into their inputs,
and gives the compiled functions their disk cache (:func:`.jit_cache.cached`: compiled once per machine, then
loaded, in dynval's cache directory, ``dynval cache``). Every file of that cache carries a SHA-256 of its
content, checked before numba reads it: numba's own files are unchecked, and a truncated or garbled one ended
every run in a traceback (UnpicklingError, EOFError, OverflowError, UnicodeDecodeError) or killed the process
while loading or running its machine code (SIGILL, SIGSEGV, an LLVM abort), seen on truncated, emptied and
byte-flipped copies. A file that fails the check is removed, with a note on stderr, and the function compiled
again (as on a first run); where numba finds no writable cache directory, the functions compile for the run
only, with a note. Every array reaches the core C-ordered, aligned, writable float64 (int64, bool), so that no
input layout or dtype makes numba compile another specialisation (read-only, non-contiguous, Fortran-ordered,
float32, integer or big-endian arrays are copied, :func:`plain`).
"""

from __future__ import annotations

import atexit
import threading
import weakref

import numpy as np

from . import composite_numpy
from .composite_loops import BLOCK, WORK, Batch, CoreTables, Outputs, energy_core, mass_core
from .jit_cache import cached, compiled, fill_in_background, has_disk_cache, is_cached, spare_processor, wait_for
from .sincos import SINCOS_LIMIT, cos_sin_array
from .tables import Tables, batch, plain, tables  # noqa: F401  (the core's tables, re-exported)

#: the compiled entry points, each compiled (and cached) on its own: M alone needs the first only
CORES = (mass_core, energy_core)
for _core in (*CORES, cos_sin_array):
    cached(_core)
#: the workspaces kept between the two entry points, bytes: the samples of a call go through them in chunks of
#: as many blocks as fit (at least one), so that energy_core reads them back from the processor's cache. All terms of
#: 2e4 states, fastest of 3 (AMD EPYC, 512 KB L2 per core, 8 MB L3 shared): ur5 60 ms at 1 MB against 65 at 512 KB,
#: 61-66 at 2 MB and 75-84 at 4 MB; panda 97, 107, 100-102 and 114-120 ms (the one core of before: 54 and 88-95)
WORK_BYTES = 1 << 20
#: the child process that compiles energy_core into the disk cache while this one compiles mass_core
#: (:func:`.jit_cache.fill_in_background`: started at the first call when neither is compiled nor cached, whatever
#: that call needs, since a check's first calls ask for M alone; None when it cannot; killed at exit if unfinished)
_CHILD: list = []
_CHILD_LOCK = threading.Lock()
_PARALLEL: list = []  # compiles_in_parallel's answer, once asked


def _stop_child() -> None:
    """Kill the energy_core child if it still runs (this process interrupted, or exiting without needing it: a
    compile killed midway leaves nothing in the cache, :mod:`.jit_cache`)."""
    if _CHILD and _CHILD[0] is not None and _CHILD[0].poll() is None:
        _CHILD[0].kill()
        _CHILD[0].wait()


def compiles_in_parallel() -> bool:
    """Whether the first call compiles mass_core here and energy_core in a child process meanwhile: neither
    compiled nor cached, a disk cache to pass it through, and a :func:`.jit_cache.spare_processor` when first
    asked (the answer kept: the notice's expected time and the first call agree)."""
    if not _PARALLEL:
        _PARALLEL.append(not any(compiled(c) or is_cached(c) for c in CORES) and has_disk_cache(energy_core)
                         and spare_processor())
    return _PARALLEL[0]


#: each live Tables' CoreTables record, by id (a Tables is a frozen dataclass of arrays: unhashable; an entry goes
#: with its Tables, weakref.finalize)
_CORE_TABLES: dict[int, CoreTables] = {}


def core_tables(tab: Tables) -> CoreTables:
    """The :data:`.composite_loops.CoreTables` record of ``tab``, its arrays as the entry points are compiled
    (:func:`plain`), built on the first call and kept while ``tab`` lives: a one-state call (a simulation's
    right-hand side) rebuilt fourteen arrays' checks each time."""
    made = _CORE_TABLES.get(id(tab))
    if made is None:
        index = np.int64
        made = CoreTables(parent=plain(tab.parent, index), joint=plain(tab.joint), pair_a=plain(tab.pair_a, index),
                          pair_b=plain(tab.pair_b, index), pair_chart=plain(tab.pair_chart), chart=int(tab.chart),
                          column=plain(tab.column, index), gain=plain(tab.gain), offset=plain(tab.offset),
                          stores=plain(tab.stores, index), adds=plain(tab.adds, index),
                          pair_weight=plain(tab.pair_weight), pair_armature=plain(tab.pair_armature),
                          revolute=plain(tab.revolute, np.bool_))
        _CORE_TABLES[id(tab)] = made
        weakref.finalize(tab, _CORE_TABLES.pop, id(tab), None)
    return made


def terms(tab: Tables, q: np.ndarray, qd: np.ndarray | None, gravity: np.ndarray, placement=None,
          derivatives: bool = False, gravity_jacobian: bool = False, mass_matrix: bool = True,
          gravity_terms: bool = True, out: np.ndarray | None = None) -> dict:
    """The terms of Lagrange's equation on a batch, from the compiled core.

    Parameters
    ----------
    tab : Tables
        :func:`tables` of the tree.
    q : ndarray (N, nv), or (N, nv + 1) with a floating base's chart
        Independent coordinates (rad or m; ``tab.column``). With a chart (``tab.chart`` = 6) the free-flyer's
        pose comes first, position (m) and unit quaternion (x, y, z, w), then the joints' coordinates; the
        chart's six coordinates are 0 at the sample (:mod:`.floating`).
    qd : ndarray (N, nv) or None
        Their rates (rad/s or m/s; a chart's first, the base twist); None for the configuration terms only.
    gravity : ndarray (3,)
        Gravitational acceleration in world axes, m/s^2.
    placement : ndarray (4, 4), optional
        The root frame's pose in the world (a fixed root), or the frame the free-flyer moves in (a URDF
        floating joint's origin); default the identity.
    derivatives : bool
        Also R, P and Mdot (needs qd).
    gravity_jacobian : bool
        Also dg/dq.
    mass_matrix : bool
        M too (default); False for g, V (and T) alone, without the (N, nv, nv) array.
    gravity_terms : bool
        g and V too (default); False for M (and T, R, P, Mdot) without them.
    out : ndarray (N, nv, nv), optional
        Where to write M (numpy's convention: the result ``M`` is this array): float64, C-ordered, aligned and
        writable, so that the core writes it in place (no copy, no zeroing of a dense M); with ``mass_matrix``.

    Returns
    -------
    dict
        ``M`` (N, nv, nv) kg m^2, ``g`` (N, nv) N m, ``V`` (N,) J (with ``gravity_terms``); with qd ``T`` (N,)
        J; with ``derivatives`` ``R``, ``P``, ``Mdot`` (N, nv, nv) kg m^2/s; with ``gravity_jacobian`` ``dg``
        (N, nv, nv), ``[:, j, l] = dg_j/dq_l``; nv = n without mimic joints (``tab.nv``), the matrices
        projected G^T X G with them.
    """
    asked = dict(q=q, qd=qd, gravity=gravity, placement=placement, derivatives=derivatives,
                 gravity_jacobian=gravity_jacobian, mass_matrix=mass_matrix, gravity_terms=gravity_terms, out=out)
    q, rates, X, a0, out, wanted = batch(tab, q, qd, gravity, placement, derivatives=derivatives,
                                         gravity_jacobian=gravity_jacobian, mass_matrix=mass_matrix,
                                         gravity_terms=gravity_terms, out=out)
    rates = np.zeros((q.shape[0], 0)) if rates is None else rates  # the loops read qd.shape[1] == 0 as no rates
    tab_ = core_tables(tab)
    batch_ = Batch(q=q, qd=rates, placement=np.concatenate([X[:3, :3].ravel(), X[:3, 3]]), a0=a0,
                   derivatives=bool(derivatives), gravity_jacobian=bool(gravity_jacobian))
    M = out["M"].view()
    M.shape = (len(M), int(np.prod(M.shape[1:])))  # each sample's matrix flat (_mass_matrix): a view, never a copy
    out_ = Outputs(**{**out, "M": M})
    N, size = q.shape[0], (len(tab.revolute) + 1) * WORK.width * BLOCK
    alone = not (rates.shape[1] or gravity_jacobian or gravity_terms)  # M alone: one workspace, reused
    blocks = 1 if alone else max(1, min(-(-N // BLOCK), WORK_BYTES // (8 * size)))
    work = np.zeros((blocks, size))
    if not _CHILD and not compiled(mass_core) and compiles_in_parallel():  # both to compile: one in a child
        with _CHILD_LOCK:  # two threads' first calls start one child
            if not _CHILD:
                _CHILD.append(fill_in_background(energy_core, (tab_, batch_, out_, work, 0, N)))
                atexit.register(_stop_child)
    step, far = (max(N, 1) if alone else blocks * BLOCK), 0.0
    try:
        for first in range(0, N, step):
            last = min(N, first + step)
            far = max(far, mass_core(tab_, batch_, out_, work, first, last, not alone))
            if not alone:
                wait_for(_CHILD[0] if _CHILD else None)
                energy_core(tab_, batch_, out_, work, first, last)
    except BaseException:  # interrupted while compiling: the child goes too
        _stop_child()
        raise
    if far >= SINCOS_LIMIT:  # an angle the compiled cos and sin would reduce wrongly: numpy's (libm's) instead
        return composite_numpy.terms(tab, **asked)
    return {k: v for k, v in out.items() if wanted[k]}
