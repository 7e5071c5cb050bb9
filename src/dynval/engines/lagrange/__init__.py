"""The hand-written Euler-Lagrange engine. Never imports Pinocchio.

It works from dynval's own :class:`~dynval.model.Model` (parsed by yourdfpy) and
derives everything from energies and Jacobians: one concept per module
(kinematics, energy, mass_matrix, coriolis, gravity, dynamics; floating for a floating
base's exponential chart, ball for a ball joint's, mimic for the reduction to independent joints), each a pure
function of (model, q, qd, ...) on batches (N, n). :class:`LagrangianDynamics` binds a robot's
model, gravity and passive terms and implements :class:`dynval.engines.interface.Dynamics`.

Per-state sharing: :meth:`LagrangianDynamics.terms` runs the core once per batch, in numpy
(:mod:`.composite_numpy`) or compiled (:mod:`.composite`), whichever :mod:`.core_choice` picks: one pass
computes the kinematics, M, dM/dq contracted with qd (never the whole tensor), Mdot, g, T and V of every
state, O(n d) per state for tree depth d. The core reads the states as given (mimic
joints filled in, x = G q + b, and its terms projected, G^T X G: :mod:`.mimic`; a floating base's pose
turned into the root pose, a ball's quaternion into its chart's rotation, :mod:`.ball`); the dynamics are
arithmetic on those terms (:mod:`.dynamics`, :mod:`.coriolis`), then the charts' change of velocity basis
(:mod:`.floating`, :mod:`.ball`). Each single-quantity method is
``terms`` with one name. The numpy
modules :mod:`.kinematics`, :mod:`.mass_matrix`, :mod:`.gravity` and :mod:`.energy` compute the same
terms from CoM Jacobians; they are the reference the tests compare the core with, not used here.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from ...constants import STANDARD_GRAVITY
from ...foundation.inputs import batch_state, check_base_quaternions, unbatch
from ...model import Model, configuration
from ..interface import QUANTITIES, check_quantities
from . import ball, core_choice, coriolis, dynamics, floating, mimic, regressor
from .core_choice import engine_seconds, planned, planned_states  # noqa: F401  (the plan, for the analyses)
from .floating import floating_model
from .kinematics import forward_kinematics, link_poses
from .tables import Tables, plain
from .tables import tables as core_tables

# batch chunk so that the (N, n, n) terms of one chunk stay around 40 MB together
_CHUNK_ELEMENTS = 1_000_000
#: quantities that need dM/dq contracted with qd (Christoffel symbols, dT/dq in Lagrange's equation) and Mdot
_NEEDS_DM = frozenset({"C", "C qd", "Mdot", "h", "tau", "qdd"})
#: quantities of the configuration alone (the core skips the velocity pass)
_CONFIGURATION = frozenset({"M", "g", "V"})


class LagrangianDynamics:
    """Euler-Lagrange dynamics of a :class:`~dynval.model.Model`; inputs (n,) or (N, n).

    Implements :class:`dynval.engines.interface.Dynamics` (nq = nv = n, one coordinate per joint; a floating base adds
    the free-flyer's 7 / 6, a ball joint has 4 / 3: :mod:`.ball`).

    Parameters
    ----------
    model : dynval.model.Model
        dynval's own model of the URDF (joint damping and armature included).
    gravity : array_like (3,)
        Gravitational acceleration in the root frame, m/s^2.
    stiffness : array_like (n,), optional
        Joint springs K (rest at q = 0), N m/rad or N/m; default none.
    floating : bool
        A floating base (free-flyer) under the root link: nq = 7 + n, nv = 6 + n, see :mod:`.floating`.

    >>> import dynval
    >>> pend = dynval.load("pendulum").lagrangian          # point mass 1 kg on a 1 m rod
    >>> round(float(pend.gravity([0.5])[0]), 6), pend.mass_matrix([0.5]).tolist()
    (4.703165, [[1.0]])
    """

    name = "lagrangian"

    def __init__(self, model: Model, gravity=(0.0, 0.0, -STANDARD_GRAVITY), stiffness=None, floating: bool = False):
        self.model = model
        self.floating = bool(floating)
        self.tree = floating_model(model) if self.floating else model  # the tree Lagrange's equations see
        self._base = base = self.tree.n - model.n  # the chart's coordinates, 0 without a floating base
        G, self._mimic_offset = model.mimic_map()  # the joints from the independent ones, G q + b
        self.G = None if G.shape[1] == model.n else np.block([[np.eye(base), np.zeros((base, G.shape[1]))],
                                                               [np.zeros((model.n, base)), G]])  # with the base
        if self.G is not None:  # x = G q as a gather, not a matmul
            self._x_column, self._x_gain = mimic.gather_map(self.G)
        self.n = self.nv = base + G.shape[1]
        #: where the coordinates sit in q (:func:`dynval.model.configuration`: ball joints' quaternions)
        self.layout = configuration((model.joints[i] for i in model.independent), self.floating)
        self.nq = self.layout.nq
        self._balls = bool(len(self.layout.balls))
        self._blocks = ball.blocks(self.layout, self.floating)  # the charts' velocity blocks
        self.joint_names = self.tree.joint_names[:base] + tuple(model.joints[i].name for i in model.independent)
        self.gravity_vector = np.asarray(gravity, dtype=float)
        k = np.zeros(model.n) if stiffness is None else np.asarray(stiffness, dtype=float)
        self._damping_x, self._stiffness_x = self.tree.damping, np.concatenate([np.zeros(base), k])
        # each row of G has one entry, so G^T diag(B) G is diagonal: B_q = sum over the rows of G^2 B
        squares = np.eye(self.nv) if self.G is None else self.G**2
        self.damping = self._damping_x @ squares
        self.stiffness = self._stiffness_x @ squares
        self.armature = self.tree.armature @ squares
        self._offset = np.concatenate([np.zeros(base), self._mimic_offset])  # x = G q + b, the base's rows too
        self._preload = self._stiffness_x * self._offset @ (np.eye(self.nv) if self.G is None else self.G)  # G^T K b

    # ------------------------------------------------------------ all quantities of a batch
    def terms(self, q, qd, qdd, tau, quantities=tuple(QUANTITIES)) -> dict:
        """:meth:`dynval.engines.interface.Dynamics.terms`: the quantities of one batch (N, nq) of states,
        with kinematics, Jacobians, dM/dq and Mdot computed once per chunk of states."""
        quantities = check_quantities(quantities)
        (q, qd, qdd, tau), _ = batch_state(self.nq, self.nv, q=q, qd=qd, qdd=qdd, tau=tau)
        return self._terms(q, qd, qdd, tau, quantities)

    def _terms(self, q, qd, qdd, tau, quantities) -> dict:
        """:meth:`terms` of checked (N, nq), (N, nv) arrays."""
        # C-ordered, aligned, native float64 (no copy when they are): the same values give the same bits whatever
        # the caller's layout or dtype (numpy's sums over qd, qdd and tau run in one order; the core, which also
        # needs them writable, is compiled once: composite.plain)
        q, qd, qdd, tau = (plain(a, writable=False) for a in (q, qd, qdd, tau))
        N = q.shape[0]
        # the configuration terms need no memory beyond their results: one chunk; else bound the temporaries
        step = N if set(quantities) <= _CONFIGURATION else max(1, _CHUNK_ELEMENTS // max(1, self.tree.n ** 2))
        parts = [self._chunk(q[s:s + step], qd[s:s + step], qdd[s:s + step], tau[s:s + step], quantities)
                 for s in range(0, max(N, 1), max(step, 1))]
        return parts[0] if len(parts) == 1 else {k: np.concatenate([p[k] for p in parts]) for k in quantities}

    @cached_property
    def tables(self) -> Tables:
        """The core's :class:`~.tables.Tables` of the tree (built on first use): what both executions of the
        core read, the independent coordinates' map included."""
        return core_tables(self.tree, self.G, self._offset, self.layout)

    def tree_state(self, q, qd=None) -> tuple[np.ndarray, np.ndarray | None, tuple | None]:
        """(x, xd, root): the tree's coordinates and rates for states q (N, nq), qd (N, nv) (mimic joints filled
        in, x = G q + b, xd = G qd; a floating base's chart coordinates at delta = 0) and the root frame's pose
        per sample (R (N, 3, 3), p (N, 3); None for a fixed base), as the numpy reference modules take them
        (the core reads q itself, :meth:`_core`)."""
        pose = q[:, :floating.NQ_BASE] if self.floating else q[:, :0]
        x = self.layout.values(q)[:, self._base:] if self._balls else q[:, pose.shape[1]:]  # a ball's three: 0
        if self.G is not None:
            base = self._base
            x = x[:, self._x_column[base:] - base] * self._x_gain[base:] + self._mimic_offset
            qd = None if qd is None else qd[:, self._x_column] * self._x_gain
        if not self.floating:
            return x, qd, None
        R, p = floating.base_pose(pose)
        X = self.model.floating_origin  # a URDF floating joint's origin: the free-flyer moves in that frame
        if X is not None:
            R, p = X[:3, :3] @ R, X[:3, 3] + p @ X[:3, :3].T
        return np.concatenate([np.zeros((len(x), floating.NV_BASE)), x], axis=1), qd, (R, p)

    def _core(self, q, qd=None, **wanted) -> dict:
        """The core's terms (:func:`.composite.terms` or :func:`.composite_numpy.terms`, by :mod:`.core_choice`;
        ``wanted`` its flags) of states q (N, nq), qd (N, nv) (None without rates): the core reads the
        independent coordinates and the free-flyer's pose."""
        if self.floating:
            check_base_quaternions(q)
        self.layout.check_quaternions(q)
        tab = self.tables
        core = core_choice.execution(tab, q.shape[0], velocities=qd is not None)
        return core.terms(tab, q, qd, self.gravity_vector, self.model.floating_origin, **wanted)

    def _chunk(self, q, qd, qdd, tau, quantities) -> dict:
        wanted = set(quantities)
        if wanted <= _CONFIGURATION:  # the configuration alone: no velocity pass
            t = self._core(q, mass_matrix="M" in wanted, gravity_terms=bool(wanted & {"g", "V"}))
            return {k: v for k, v in t.items() if k in wanted}
        # the core's terms are in the independent coordinates already (G^T X G, see .mimic)
        t = self._core(q, qd, derivatives=bool(wanted & _NEEDS_DM))
        M, g = t["M"], t["g"]
        Mdot = t.get("Mdot")
        h = dynamics.bias_force(qd, t["P"], Mdot, g) if wanted & {"h", "tau", "qdd"} else None
        # G^T (B_x G qd + K_x (G q + b)): diagonal B and K (one entry per row of G), and the springs' preload
        passive = qd * self.damping
        joints = slice(self._base, None)
        values = self.layout.values(q)[:, self._base:] if self._balls else q[:, self.nq - self.nv + self._base:]
        passive[:, joints] += values * self.stiffness[joints] + self._preload[joints]
        C = coriolis.coriolis_matrix(t["R"], t["P"]) if wanted & {"C", "C qd"} else None
        if self._blocks:  # from the charts to Pinocchio's velocity basis (see .floating, .ball)
            h = None if h is None else h + floating.bias_chart_term(M, qd, self._blocks)
            # a ball's armature (a rotor about each of its three axes, the same on all three) adds no Coriolis term in
            # Pinocchio's basis (constant there, w x (a w) = 0): its 1/2 a [w]x, skew, is left out, as Pinocchio does
            rigid = M - np.diag(self.armature) if self._balls and self.armature.any() else M
            C = None if C is None else floating.coriolis_to_twist_basis(C, rigid, qd, self._blocks)
        out = {}
        for quantity in quantities:
            out[quantity] = {
                "M": lambda: M, "C": lambda: C, "Mdot": lambda: Mdot, "g": lambda: g, "h": lambda: h,
                "C qd": lambda: np.einsum("nij,nj->ni", C, qd),
                "tau": lambda: dynamics.inverse_dynamics(M, h, qdd, passive),
                "qdd": lambda: dynamics.forward_dynamics(M, h, tau, passive),
                "T": lambda: t["T"], "V": lambda: t["V"], "B qd + K q": lambda: passive,
            }[quantity]()
        return out

    def _one(self, quantity: str, **arrays):
        """One quantity through :meth:`terms`; missing inputs are zeros (they do not enter it)."""
        rows, single = batch_state(self.nq, self.nv, **arrays)
        full = dict(zip(arrays, rows))
        zeros = np.broadcast_to(np.zeros(self.nv), (rows[0].shape[0], self.nv))  # no memory per sample
        args = [full.get(k, zeros) for k in ("q", "qd", "qdd", "tau")]
        return unbatch(self._terms(*args, (quantity,))[quantity], single)

    # ------------------------------------------------------------ the interface, one quantity each
    @cached_property
    def link_names(self) -> tuple[str, ...]:
        """Every link (URDF) or body (MJCF) of the model, the order of :meth:`link_poses`."""
        return tuple(self.model.frames)

    def link_poses(self, q):
        """World pose of each of :attr:`link_names`, (L, 4, 4) or (N, L, 4, 4), m (numpy forward kinematics,
        :func:`.kinematics.link_poses`)."""
        (q,), single = batch_state(self.nq, self.nv, q=q)
        x, _, root = self.tree_state(q)
        kin = forward_kinematics(self.tree, x, root, ball.rotations(self.tree, self.layout, q))
        return unbatch(link_poses(self.model, kin, root, self._base), single)

    def passive_forces(self, q, qd):
        """B qd + K q: joint damping and springs, (n,) or (N, n), N m or N."""
        return self._one("B qd + K q", q=q, qd=qd)

    def mass_matrix(self, q, out=None):
        """M(q), (n, n) or (N, n, n), kg m^2 or kg (Spong Eq 7.50); with ``out`` (N, n, n), a batch's M written
        into that array (numpy's convention: float64, C-ordered, aligned, writable; returned)."""
        if out is None:
            return self._one("M", q=q)
        (q,), _ = batch_state(self.nq, self.nv, q=q)
        return self._core(q, mass_matrix=True, gravity_terms=False, out=out)["M"]  # the core makes q plain

    def coriolis_matrix(self, q, qd):
        """C(q, qd) from Christoffel symbols of the analytic dM/dq, (n, n) or (N, n, n), kg m^2/s."""
        return self._one("C", q=q, qd=qd)

    def mass_matrix_derivative(self, q, qd):
        """Mdot(q, qd) by differentiating M along the motion (Jacobian rates), analytic, (n, n) or (N, n, n)."""
        return self._one("Mdot", q=q, qd=qd)

    def gravity(self, q):
        """g(q) = dV/dq, (n,) or (N, n), N m or N (Spong Eq 7.56)."""
        return self._one("g", q=q)

    def gravity_jacobian(self, q):
        """dg/dq, (n, n) or (N, n, n), N m/rad or N/m, analytic (the core's, :mod:`.composite`)."""
        (q,), single = batch_state(self.nq, self.nv, q=q)
        t = self._core(q, gravity_jacobian=True)
        H = t["dg"]
        if self._blocks:
            H = floating.gravity_jacobian_to_twist_basis(H, t["g"], self._blocks)
        return unbatch(H, single)

    def integrate(self, q, v):
        """q (+) v, (nq,) or (N, nq): joints q + v; a floating base's pose times exp(v_base) (own SE(3) exp), a ball's
        rotation times exp([w]x) (:meth:`dynval.model.Configuration.integrate`)."""
        (q, v), single = batch_state(self.nq, self.nv, q=q, v=v)
        if not self._balls:
            return unbatch(floating.integrate(q, v) if self.floating else q + v, single)
        out = np.array(q, dtype=float)
        if self.floating:
            out[:, :floating.NQ_BASE] = floating.integrate(q[:, :floating.NQ_BASE], v[:, :floating.NV_BASE])
        return unbatch(self.layout.integrate(q, v, out), single)

    def nonlinear_effects(self, q, qd):
        """h = Mdot qd - dT/dq + g (= C qd + g), (n,) or (N, n), N m or N."""
        return self._one("h", q=q, qd=qd)

    def inverse_dynamics(self, q, qd, qdd):
        """tau = M qdd + h + B qd + K q, h from Lagrange's equation, (n,) or (N, n), N m or N."""
        return self._one("tau", q=q, qd=qd, qdd=qdd)

    def forward_dynamics(self, q, qd, tau):
        """qdd = M^{-1}(tau - h - B qd - K q), by Cholesky, (n,) or (N, n), rad/s^2 or m/s^2."""
        return self._one("qdd", q=q, qd=qd, tau=tau)

    def kinetic_energy(self, q, qd):
        """T(q, qd) in J, from body velocities, float or (N,)."""
        return self._one("T", q=q, qd=qd)

    def potential_energy(self, q):
        """V(q) in J (gravity only; springs are a passive force term), float or (N,)."""
        return self._one("V", q=q)

    # ------------------------------------------------------------ linear in the inertial parameters
    def inertial_parameters(self):
        """pi (10 n_bodies,): the URDF's inertial parameters, body by body (:func:`.regressor.bodies`:
        a floating base's root body first), each m, m c, I about the body origin (:mod:`dynval.model.inertial`)."""
        return regressor.parameters(self.model, self.floating)

    def regressor(self, q, qd, qdd):
        """Y (nv, 10 n_bodies) or (N, nv, 10 n_bodies) with tau - B qd - K q - armature qdd = Y pi, each column
        Lagrange's equation of one parameter's share of T and V (:mod:`.regressor`)."""
        return regressor.regressor(self, q, qd, qdd)
