"""The Pinocchio adapter: the only dynval module that imports ``pinocchio``.

It builds Pinocchio's model from the robot's URDF file (never from dynval's own
model), maps joints to dynval's order by name, converts dynval's one-angle-per-joint
coordinates to Pinocchio's (cos, sin) pair for continuous joints, and sets what
Pinocchio's URDF parser does not read: armature (``model.armature``), joint damping
(added outside RNEA/ABA) and gravity. Armature and damping are read from the URDF
file by this module's own few lines of XML (:func:`read_joint_extras`), not taken
from dynval's model, so that the validator cross-checks those readers too. Springs
and gravity are catalogue data (no URDF element), taken from the Robot.

A floating base is Pinocchio's ``JointModelFreeFlyer`` (q = position, quaternion x y z w; v = the
base twist in the base frame), or the URDF's own floating joint. An MJCF ball joint is its parser's
``JointModelSpherical`` (q the quaternion x y z w, v the angular velocity in the child frame): dynval's
``<ball>_wx``, ``_wy``, ``_wz``, its quaternion where :func:`dynval.model.configuration` puts it. Mimic joints are
built as such (``mimic=True``); where pin 4.1 refuses mimic joints (ABA, energies, derivatives) or its
``computeCoriolisMatrix`` breaks C v = nle - g, the adapter evaluates the same URDF built without
mimic and projects it by x = G q + b from its own reading of the ``<mimic>`` elements. Where pin 4.1
cannot build the mimic model at all (a chain of mimic joints; talos_full's "The parent joint of the mimic
joint is not in the kinematic tree") or is given a multiplier of 0, every method is that projection
(``projected``): G^T M G, G^T g, G^T h, G^T rnea, the energies, and qdd from M qdd = u - h.

All methods take one configuration (n,) or a batch (N, n) and return the matching
shape; the batch is a loop over Pinocchio calls (C++ per sample).

Symbols: dynval's qd, qdd are Pinocchio's v, a; dynval's mass_matrix is crba (with
armature), nonlinear_effects is h = C qd + g.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

from ...errors import UnsupportedModelError, URDFError
from ...foundation.inputs import batch, batch_state, check_base_quaternions, unbatch
from ...foundation.native import captured_stderr, crashes
from ...model import BALL_VELOCITY_SUFFIXES, BASE_VELOCITY_NAMES, configuration
from ..interface import QUANTITIES, joint_passive_forces, joint_passive_rows, terms_by_methods
from .calls import crba_forward_dynamics, half_ad, rnea_velocity_derivative, skew, solve_mass_matrix  # noqa: F401
from .extras import mimic_map, onto_sources, pin_takes_mimic, read_joint_extras, read_mjcf_couplings, xml_root


def _cpp_message(e: Exception) -> str:
    """The message of a Pinocchio C++ exception in one line: its "message:" part when it has one (the lines
    before it name the C++ file, function and line), else its first line."""
    lines = [line.strip() for line in str(e).splitlines() if line.strip()]
    if "message:" in lines[:-1]:
        return " ".join(lines[lines.index("message:") + 1:])
    return lines[0] if lines else type(e).__name__


def _parser_messages(said: list[str]) -> tuple[str, ...]:
    """urdfdom's messages as one line each: "Error: <what>" (its "at line N in link.cpp" dropped)."""
    lines = [line.strip() for text in said for line in text.splitlines()]
    return tuple(" ".join(line.split()) for line in lines if line and not line.startswith("at line "))


class PinocchioDynamics:
    """Pinocchio's answers for a :class:`dynval.Robot`, in dynval's coordinates.

    Implements :class:`dynval.engines.interface.Dynamics`; the reference engine of :func:`dynval.validate`.
    """

    name = "pinocchio"
    #: dynval's q layout when the model has ball joints (:func:`dynval.model.configuration`), else None; and each
    #: ball's (dynval's q column, Pinocchio's idx_q)
    layout = None
    _ball_q = ()

    def __init__(self, robot, joints: tuple | None = None, mimic: bool = True):
        """``joints`` names dynval's coordinates (default ``robot.joint_names``; "all": every joint of
        Pinocchio's model, in its order); ``mimic`` builds mimic joints as such (pin's ``mimic=True``) where
        pin 4.1 can (:func:`pin_takes_mimic`), else reduces the model built without them (``projected``)."""
        self.floating = bool(getattr(robot, "floating_base", False))
        self._robot_model = robot.model  # joint names and order only: never its numbers
        #: the file is MJCF: Pinocchio's MJCF parser reads it (armature, damping and gravity with it)
        self.mjcf = getattr(robot, "format", "urdf") == "mjcf"
        try:
            armature, damping, follows = ({}, {}, read_mjcf_couplings(robot.urdf_path)) if self.mjcf else \
                read_joint_extras(robot.urdf_path)
        except (ET.ParseError, ValueError, TypeError) as e:
            raise URDFError(f"{robot.urdf_path}: cannot read armature, damping or mimic joints: {e}") from None
        follows = follows if mimic else {}
        #: True when every method is the model built without mimic, reduced by x = G q + b (:meth:`_project`):
        #: a mimic tree pin 4.1's ``mimic=True`` refuses or gets wrong (:func:`pin_takes_mimic`), and every MJCF
        #: joint coupling (Pinocchio's MJCF parser builds none)
        self.projected = bool(follows) and (self.mjcf or not pin_takes_mimic(follows))
        if not self.projected:
            try:
                self.model, self.parser_messages = self._build(robot, mimic=bool(follows))
            except URDFError:
                if not follows:
                    raise
                self.projected = True  # e.g. talos_full: "The parent joint of the mimic joint is not in the tree"
        names = joints if joints == "all" else tuple(robot.joint_names if joints is None else joints)
        self.unmimicked = None
        if follows:
            onto_sources(follows, armature, damping)
            # pin 4.1 refuses mimic joints in ABA, the energies and the derivatives, and its computeCoriolisMatrix
            # disagrees with its own nonLinearEffects there (C v != nle - g): those come from the same URDF built
            # without mimic (every joint a coordinate), projected onto the independent ones (see _project)
            self.unmimicked = PinocchioDynamics(robot, "all", mimic=False)
        if self.projected:
            self.model, self.data = self.unmimicked.model, self.unmimicked.data
            #: what Pinocchio's C++ URDF parser printed while building the model (see below)
            self.parser_messages = self.unmimicked.parser_messages
            self.nv = self.n = len(names)
            self.nq = self.nv + (1 if self.floating else 0)
            self.joint_names = names
        else:
            self._coordinates(robot, names)
        names = self.joint_names
        #: what a report should say of how Pinocchio read the file (an MJCF file's gravity: its parser's reading)
        self.notes = (f"Pinocchio's MJCF parser read gravity {tuple(float(x) for x in self.model.gravity.linear)}",
                      ) if self.mjcf else ()
        if self.mjcf:  # Pinocchio's own reading of <joint armature= damping=> (default classes resolved)
            own = self.unmimicked if self.projected else self
            armature, damping = (dict(zip(own.joint_names, own.model_values(v))) for v in ("armature", "damping"))
            onto_sources(follows, armature, damping)
        if follows:
            self.G, self.offset = mimic_map(self.unmimicked.joint_names, self.joint_names, follows)
        #: armature in dynval's coordinates, kg m^2 or kg (a mimic joint's moved onto its source, as above)
        self.armature = np.array([armature.get(n, 0.0) for n in names])
        if not self.projected:
            self.model.armature = self._to_v(self.armature)
        self.damping = np.array([damping.get(n, 0.0) for n in names])
        springs = robot.springs  # catalogue data by joint name (no URDF element)
        self.stiffness = np.array([springs.get(n, 0.0) for n in names])

    def _build(self, robot, mimic: bool):
        """(Pinocchio's model of the robot's URDF, what its C++ parser printed): a free-flyer first when the
        robot floats and the URDF has no floating joint of its own; mimic joints as such with ``mimic``."""
        try:
            # a free-flyer comes first: q[:7] = (position, quaternion x y z w), v[:6] = the base twist in the base frame
            if self.mjcf:  # a free joint of the file's is Pinocchio's free-flyer; no mimic joints (see projected)
                def build():
                    return pin.buildModelFromMJCF(str(robot.urdf_path))
            else:
                own = xml_root(robot.urdf_path).find("joint[@type='floating']") is not None
                root = (pin.JointModelFreeFlyer(),) if self.floating and not own else ()  # a URDF's own: free-flyer

                def build():
                    return pin.buildModelFromUrdf(str(robot.urdf_path), *root, mimic=mimic)

            crash = crashes(build)
            if crash:
                raise UnsupportedModelError(f"Pinocchio's {'MJCF' if self.mjcf else 'URDF'} reader crashes on "
                                            f"{robot.urdf_path} ({crash}, in a "
                                            "child process dynval started to try it): not checked")
            with captured_stderr() as said:
                model = build()
        except (RuntimeError, ValueError) as e:
            raise URDFError(f"Pinocchio cannot build {robot.urdf_path}: {_cpp_message(e)}") from None
        #: what Pinocchio's C++ URDF parser printed while building the model (urdfdom's "Error: ..." for an
        #: element it skipped, e.g. a visual's mesh scale of four numbers), one line each; validate notes them
        return model, _parser_messages(said)

    def _coordinates(self, robot, names: tuple) -> None:
        """dynval's coordinates ``names`` in Pinocchio's model: indices, continuous joints, gravity."""
        self.data = self.model.createData()
        base = 6 if self.floating else 0
        if names == "all":  # after the universe (and the free-flyer); an MJCF body's joints in dynval's order
            names = BASE_VELOCITY_NAMES[:base] + (robot.model.joint_names if self.mjcf else
                                                  tuple(self.model.names)[1 + (1 if self.floating else 0):])
        if self.model.nv != len(names):
            raise UnsupportedModelError(
                f"Pinocchio built nv = {self.model.nv} for {robot.name!r}, dynval's model has {len(names)} coordinates")
        where, self._pin_balls = self._joint_indices(robot.model.joint_names)
        idx_q, idx_v, continuous = [], [], []
        for name in names[base:]:
            if name not in where:
                raise UnsupportedModelError(f"joint {name!r} is not in Pinocchio's model of {robot.name!r}")
            iq, iv, two = where[name]
            idx_q.append(iq)
            idx_v.append(iv)
            continuous.append(two)
        self.idx_q = np.array(idx_q, dtype=int)
        self.idx_v = np.array(list(range(base)) + idx_v, dtype=int)  # dynval's velocity order -> Pinocchio's
        self._reorder = not np.array_equal(self.idx_v, np.arange(self.model.nv))  # often the same order
        # dynval's order from Pinocchio's: a result's flat entries to take, per kind of result (see _call)
        self._order = {"v": self.idx_v, "vv": (self.idx_v[:, None] * self.model.nv + self.idx_v[None, :]).ravel()}
        self.continuous = np.array(continuous, dtype=bool)
        self.nv = self.n = len(names)
        self.nq = self.nv + (1 if self.floating else 0)
        self.joint_names = names
        #: where dynval's coordinates sit in q (ball joints' quaternions), and each coordinate's q column
        self.layout = configuration(robot.coordinates, self.floating) if self._pin_balls else None
        self._q_columns = np.arange(len(names) - base) + (7 if self.floating else 0)
        if self.layout is not None:  # and each ball's (dynval's q column, Pinocchio's idx_q) of its quaternion
            self.nq, self._q_columns = self.layout.nq, self.layout.column[base:]
            self._ball_q = [(int(c), self._pin_balls[n]) for (_, c), n in
                            zip(self.layout.balls, self.layout.ball_names)]
        # _to_q's gathers, once: dynval's q columns of the one-number joints and of the continuous ones (cos, sin),
        # and where they go in Pinocchio's q; _q_is_ours when Pinocchio's q is dynval's (one-number joints in order)
        cols, cont = self._q_columns, self.continuous
        rev = ~cont & (cols >= 0)  # a ball's coordinates have no column of their own: its quaternion (_to_q)
        self._q_gather = (cols[rev], self.idx_q[rev], cols[cont], self.idx_q[cont])
        same = not (self.floating or self._ball_q or cont.any()) and self.model.nq == len(cols)
        self._q_is_ours = same and np.array_equal(self.idx_q, np.arange(self.model.nq))
        if not self.mjcf:  # URDF has no gravity; an MJCF's <option gravity> is Pinocchio's own reading
            self.model.gravity.linear = np.asarray(robot.gravity, dtype=float)

    def _joint_indices(self, order: tuple) -> dict:
        """({joint name: (idx_q, idx_v, continuous)}, {ball joint: idx_q}) of Pinocchio's model. Its MJCF parser makes
        the joints of one MJCF body one composite joint, ``Composite_<first>``; its parts are the joints that follow
        the first in dynval's ``order`` (the file's), one coordinate each. A spherical joint is dynval's three
        coordinates of a ball joint, ``<name>_wx`` ... (idx_v + 0, 1, 2)."""
        out, balls = {}, {}
        for name, j in zip(self.model.names, self.model.joints):
            if j.shortname() == "JointModelComposite" and name.startswith("Composite_"):
                first = name[len("Composite_"):]
                if first not in order or j.nq != j.nv:
                    raise UnsupportedModelError(f"Pinocchio's composite joint {name!r} has no counterpart in "
                                                "dynval's model")
                k = order.index(first)
                out.update({part: (j.idx_q + i, j.idx_v + i, False) for i, part in enumerate(order[k:k + j.nv])})
            elif j.shortname() == "JointModelSpherical":
                balls[name] = j.idx_q
                out.update({name + s: (j.idx_q, j.idx_v + i, False) for i, s in enumerate(BALL_VELOCITY_SUFFIXES)})
            else:
                out[name] = (j.idx_q, j.idx_v, j.nq == 2 and j.nv == 1)
        return out, balls

    def model_values(self, what: str) -> np.ndarray:
        """Pinocchio's per-coordinate ``model.armature`` or ``model.damping`` (an MJCF file's, as its parser read
        them) in dynval's coordinates, (nv,)."""
        return np.asarray(getattr(self.model, what), dtype=float)[self.idx_v]

    # ------------------------------------------------------------ coordinates
    def _to_v(self, x: np.ndarray) -> np.ndarray:
        """Velocities (..., nv) in dynval's order as Pinocchio's (..., model.nv) (``x`` itself, as float, when the
        orders agree)."""
        if not self._reorder:
            return np.ascontiguousarray(x, dtype=float)
        x = np.asarray(x, dtype=float)
        out = np.zeros(x.shape[:-1] + (self.model.nv,))
        out[..., self.idx_v] = x
        return out

    def _to_q(self, q: np.ndarray) -> np.ndarray:
        """Configurations (..., nq) in dynval's coordinates as Pinocchio's (..., model.nq): (cos, sin) for a
        continuous joint; a floating base's quaternion must have unit norm (QUATERNION_ATOL)."""
        if self._q_is_ours:
            return np.ascontiguousarray(q, dtype=float)
        q = np.asarray(q, dtype=float)
        out = np.zeros(q.shape[:-1] + (self.model.nq,))
        if self.floating:
            check_base_quaternions(q)
            out[..., :7] = q[..., :7]
        if self.layout is not None:
            self.layout.check_quaternions(q)
        rev_from, rev_to, cont_from, cont_to = self._q_gather
        out[..., rev_to] = q[..., rev_from]
        if len(cont_from):
            angle = q[..., cont_from]
            out[..., cont_to], out[..., cont_to + 1] = np.cos(angle), np.sin(angle)
        for c, iq in self._ball_q:
            out[..., iq:iq + 4] = q[..., c:c + 4]
        return out

    def _call(self, fn, kind: str, **arrays):
        """``fn(model, data, *arrays of one state)`` (a Pinocchio function, or one of this module's that calls
        several) on every state of the batch, the arrays checked by ``batch_state`` (:meth:`_map_states`).
        (n,) or (N, n) in, the matching shape out."""
        rows, single = batch_state(self.nq, self.nv, **arrays)
        return self._map_states(fn, kind, dict(zip(arrays, rows)), single)

    def _map_states(self, fn, kind: str, rows: dict, single: bool):
        """:meth:`_call` of checked (N, nq) / (N, nv) ``rows`` by name: the batch is converted to Pinocchio's
        coordinates once (``q`` by :meth:`_to_q`, every other array by :meth:`_to_v`), the bare calls run in one
        loop over the states, and each result is put in dynval's order as it arrives: ``kind`` "vv" a matrix,
        "v" a vector, "s" a scalar."""
        args = [self._to_q(r) if name == "q" else self._to_v(r) for name, r in rows.items()]
        model, data = self.model, self.data
        order = self._order.get(kind) if self._reorder else None
        N = len(args[0])
        if N == 1:  # one state (a simulation's right-hand side): no batch to fill
            x = np.array(fn(model, data, *(a[0] for a in args)), dtype=float)  # a copy: data holds Pinocchio's
            return unbatch((x if order is None else x.ravel()[order].reshape(x.shape))[None], single)
        shape = {"vv": (self.nv, self.nv), "v": (self.nv,), "s": ()}[kind]
        out = np.empty((N,) + shape)
        if order is None:
            for k, state in enumerate(zip(*args)):
                out[k] = fn(model, data, *state)
        else:  # one gather per state, no second pass
            flat = out.reshape(N, -1)
            for k, state in enumerate(zip(*args)):
                np.take(fn(model, data, *state).ravel(), order, out=flat[k])
        return unbatch(out, single)

    def integrate(self, q, v):
        """q (+) v by pin.integrate for a floating base (q . exp(v)) and a ball joint, q + v for the joints, (nq,) or
        (N, nq)."""
        (q, v), single = batch_state(self.nq, self.nv, q=q, v=v)
        if not (self.floating or self._ball_q):
            return unbatch(q + v, single)
        if self.projected:  # the same free-flyer in the unmimicked model
            out = np.concatenate([q[:, :7], q[:, 7:] + v[:, 6:]], axis=1)
            x = np.concatenate([q[:, :7], q[:, 7:] @ self.G[6:, 6:].T + self.offset[6:]], axis=1)
            out[:, :7] = self.unmimicked.integrate(x, v @ self.G.T)[:, :7]
            return unbatch(out, single)
        out, own, pose = np.array(q, dtype=float), self._q_columns >= 0, 7 if self.floating else 0
        out[:, self._q_columns[own]] += v[:, 6 if self.floating else 0:][:, own]  # the joints: q + v
        for k, (qp, vp) in enumerate(zip(self._to_q(q), self._to_v(v))):  # the free-flyer, the spherical joints
            x = pin.integrate(self.model, qp, vp)
            out[k, :pose] = x[:pose]
            for c, iq in self._ball_q:
                out[k, c:c + 4] = x[iq:iq + 4]
        return unbatch(out, single)

    def passive_forces(self, q, qd):
        """Joint damping and spring forces ``B qd + K q``, (n,) or (N, n), N m or N (a ball's three: no spring)."""
        if self.layout is None:
            return joint_passive_forces(self, q, qd)
        return self.layout.passive_forces(self, q, qd)

    # ------------------------------------------------------------ dynamics
    def mass_matrix(self, q):
        """M(q) by CRBA, armature included, (n, n) or (N, n, n); ``projected``: G^T M G (:meth:`_project`)."""
        if self.projected:
            return self._project("mass_matrix", q)
        return self._call(pin.crba, "vv", q=q)

    def rigid_inverse_dynamics(self, q, qd, qdd):
        """rnea(q, qd, qdd) (armature included, no damping or springs), (n,) or (N, n), N m or N."""
        if self.projected:
            return self._project("rigid_inverse_dynamics", q, qd, qdd)
        return self._call(pin.rnea, "v", q=q, qd=qd, qdd=qdd)

    def inverse_dynamics(self, q, qd, qdd):
        """tau = rnea(q, qd, qdd) + B qd + K q."""
        return self.rigid_inverse_dynamics(q, qd, qdd) + self.passive_forces(q, qd)

    def nonlinear_effects(self, q, qd):
        """h(q, qd) = C qd + g by Pinocchio's nonLinearEffects; ``projected``: G^T h (:meth:`_project`)."""
        if self.projected:
            return self._project("nonlinear_effects", q, qd)
        return self._call(pin.nonLinearEffects, "v", q=q, qd=qd)

    def gravity(self, q):
        """g(q) by computeGeneralizedGravity; ``projected``: G^T g (:meth:`_project`)."""
        if self.projected:
            return self._project("gravity", q)
        return self._call(pin.computeGeneralizedGravity, "v", q=q)

    def gravity_jacobian(self, q):
        """dg/dq, (n, n) or (N, n, n), by computeGeneralizedGravityDerivatives (analytic)."""
        if self.unmimicked is not None:
            return self._project("gravity_jacobian", q)
        return self._call(pin.computeGeneralizedGravityDerivatives, "vv", q=q)

    def _project(self, method: str, q, *rates, rows_only: bool = False):
        """``method`` of the unmimicked model at x = G q + b and the rates (qd, qdd, ...) times G, projected
        back: G^T X G for a matrix (G^T X with ``rows_only``: a regressor's rows), G^T x for a generalised force
        (virtual work), the value itself for an energy (the energies are the same function of the state)."""
        names = ("qd", "qdd")[:len(rates)]
        (q, *rates), single = batch_state(self.nq, self.nv, q=q, **dict(zip(names, rates)))
        nb = 6 if self.floating else 0  # a free-flyer's 7 / 6 coordinates are the same in both models
        x = np.concatenate([q[:, :nb + nb // 6], q[:, nb + nb // 6:] @ self.G[nb:, nb:].T + self.offset[nb:]], axis=1)
        args = (x,) + tuple(v @ self.G.T for v in rates)
        value = getattr(self.unmimicked, method)(*args)
        if np.ndim(value) == 3:
            value = self.G.T @ value if rows_only else self.G.T @ value @ self.G
        elif np.ndim(value) == 2:
            value = value @ self.G
        return unbatch(value, single)

    @property
    def link_names(self) -> tuple[str, ...]:
        """Pinocchio's BODY frames (a URDF's links, an MJCF's bodies), the order of :meth:`link_poses`."""
        model = self.unmimicked.model if self.projected else self.model
        return tuple(f.name for f in model.frames if f.type == pin.FrameType.BODY)

    def link_poses(self, q):
        """World pose ``oMf`` of each of :attr:`link_names`, (L, 4, 4) or (N, L, 4, 4), m: ``oMi`` of its parent
        joint (``pin.forwardKinematics``) times the frame's placement in it (what ``updateFramePlacements`` does)."""
        if self.projected:
            return self._project("link_poses", q)
        (q,), single = batch_state(self.nq, self.nv, q=q)
        frames = [f for f in self.model.frames if f.type == pin.FrameType.BODY]
        parent = np.array([f.parentJoint for f in frames], dtype=int)
        placement = np.array([f.placement.homogeneous for f in frames])  # each frame in its joint's frame
        joints = np.empty((len(q), self.model.njoints, 4, 4))  # oMi of every joint, per state
        for n, x in enumerate(self._to_q(q)):
            pin.forwardKinematics(self.model, self.data, x)
            joints[n] = [M.homogeneous for M in self.data.oMi]
        return unbatch(joints[:, parent] @ placement, single)  # oMf = oMi[parent] iMf

    def terms(self, q, qd, qdd, tau, quantities=tuple(QUANTITIES)) -> dict:
        """:meth:`dynval.engines.interface.Dynamics.terms`, one Pinocchio call per method and sample."""
        return terms_by_methods(self, q, qd, qdd, tau, quantities)

    def coriolis_matrix(self, q, qd):
        """Pinocchio's C(q, qd) (computeCoriolisMatrix), with Mdot = C + C^T; with mimic joints, G^T C G of the
        unmimicked model (pin 4.1's C of a mimic model breaks C qd = nle - g; :meth:`_project`)."""
        if self.unmimicked is not None:
            return self._project("coriolis_matrix", q, qd)
        return self._call(pin.computeCoriolisMatrix, "vv", q=q, qd=qd)

    def forward_dynamics(self, q, qd, tau):
        """qdd = aba(q, qd, tau - B qd - K q); with mimic joints (which pin 4.1's ABA refuses) M qdd = u - h from
        crba and nonLinearEffects."""
        (q, qd, tau), single = batch_state(self.nq, self.nv, q=q, qd=qd, tau=tau)
        if self.projected:
            u = tau - self.passive_forces(q, qd) - self.nonlinear_effects(q, qd)
            return unbatch(solve_mass_matrix(self.mass_matrix(q), u), single)
        fn = crba_forward_dynamics if self.unmimicked is not None else pin.aba
        # B qd + K q of the checked arrays (passive_forces would check them again: a simulation calls this per step)
        passive = joint_passive_rows(self, q, qd) if self.layout is None else self.passive_forces(q, qd)
        (u,), _ = batch(self.nv, **{"tau - B qd - K q": tau - passive})  # finite (damping times a huge qd is not)
        return self._map_states(fn, "v", {"q": q, "qd": qd, "tau": u}, single)

    def kinetic_energy(self, q, qd):
        """T(q, qd) in J by computeKineticEnergy (pin 4.1 includes the rotors' 1/2 armature qd^2); with mimic
        joints (which it refuses), of the unmimicked model at the same state (:meth:`_project`)."""
        if self.unmimicked is not None:
            return self._project("kinetic_energy", q, qd)
        return self._call(pin.computeKineticEnergy, "s", q=q, qd=qd)

    def potential_energy(self, q):
        """V(q) = -sum m g^T c in J (computePotentialEnergy; springs not included); with mimic joints (which it
        refuses), of the unmimicked model (:meth:`_project`)."""
        if self.unmimicked is not None:
            return self._project("potential_energy", q)
        return self._call(pin.computePotentialEnergy, "s", q=q)

    def mass_matrix_derivative(self, q, qd):
        """Mdot = d/dt M(q(t)) along q(t) = q (+) qd t from one ``computeRNEADerivatives`` per state: (D + D^T) / 2,
        D = d tau/d v, plus a free-flyer's term. With mimic joints (which pin 4.1's derivatives refuse): G^T Mdot G
        of the unmimicked model (:meth:`_project`).

        tau = M(q) a + h(q, v) + g(q) with h quadratic in v; Lagrange's equations give dh/dv = Mdot + A with
        A_im = sum_j (dM_ij/dq_m - dM_mj/dq_i) v_j skew, so the symmetric part of d tau/d v is Mdot (a does not
        enter). A free-flyer's v[:6] is the base twist in the base frame: Lagrange's equations hold in the chart
        q (+) delta, whose Mdot differs from the one along q (+) v t by J's rate at delta = 0, -ad(v[:6]) / 2
        (``dIntegrate``): Mdot = (D + D^T) / 2 + W + W^T, W = M[:, :6] ad(v[:6]) / 2. Measured against the
        definition (nv + 1 RNEA derivatives per state, tests/test_mass_matrix_rate.py): 1e-13 relative or better
        on ur5, solo12, a1, panda, talos; nv + 1 calls took 27 s of tiago_dual's 103 s check (nv 101).
        """
        if self.unmimicked is not None:
            return self._project("mass_matrix_derivative", q, qd)
        D = self._call(rnea_velocity_derivative, "vv", q=q, qd=qd)
        Mdot = D + np.swapaxes(D, -1, -2)
        Mdot *= 0.5
        if self.floating:  # the free-flyer's twist term, for the whole batch at once
            W = self.mass_matrix(q)[..., :6] @ half_ad(np.asarray(qd, dtype=float)[..., :6])
            Mdot[..., :6] += W
            Mdot[..., :6, :] += np.swapaxes(W, -1, -2)
        if self._ball_q:  # a spherical joint's likewise, J' = -[w]x / 2 on its three (dIntegrate)
            qd, M = np.asarray(qd, dtype=float), self.mass_matrix(q)
            for first, _ in self.layout.balls:
                b = slice(first, first + 3)
                W = M[..., b] @ (0.5 * skew(qd[..., b]))
                Mdot[..., b] += W
                Mdot[..., b, :] += np.swapaxes(W, -1, -2)
        return Mdot


    # ------------------------------------------------------------ linear in the inertial parameters
    def _body_joints(self, model) -> list[int]:
        """Pinocchio's joint ids of dynval's regressor bodies: a floating base's first, then every URDF joint in
        the order of dynval's model (the one Pinocchio holds the body that joint moves, fixed links merged; a ball
        joint's body, :attr:`dynval.model.Model.file_bodies`)."""
        base = [1] if self.floating else []
        own = self._robot_model
        names = [own.joints[i].ball or own.joints[i].name for i in own.file_bodies]  # a ball's body: its joint's
        missing = [name for name in names if not model.existJointName(name)]
        if missing:
            raise UnsupportedModelError(f"Pinocchio holds joint {missing[0]!r} in a composite joint (an MJCF body "
                                        "with several joints): its bodies are not dynval's, one by one")
        return base + [model.getJointId(name) for name in names]

    def inertial_parameters(self):
        """pi (10 n_bodies,) as Pinocchio read the URDF: ``Inertia.toDynamicParameters`` of each body, dynval's
        order of bodies (:mod:`dynval.model.inertial`)."""
        model = self.model if self.unmimicked is None else self.unmimicked.model
        return np.concatenate([model.inertias[j].toDynamicParameters() for j in self._body_joints(model)] or
                              [np.zeros(0)])

    def regressor(self, q, qd, qdd):
        """Y (nv, 10 n_bodies) or (N, nv, 10 n_bodies) by ``computeJointTorqueRegressor`` (rows in dynval's
        order, columns by body as :meth:`inertial_parameters`): rnea - armature qdd = Y pi."""
        if self.unmimicked is not None:  # pin 4.1's regressor has no mimic joints: the full tree, projected
            return self._project("regressor", q, qd, qdd, rows_only=True)
        (q, qd, qdd), single = batch_state(self.nq, self.nv, q=q, qd=qd, qdd=qdd)
        cols = np.concatenate([np.arange(10 * (j - 1), 10 * j) for j in self._body_joints(self.model)]
                              or [np.zeros(0, dtype=int)])
        out = np.empty((len(q), self.nv, len(cols)))
        for k, state in enumerate(zip(self._to_q(q), self._to_v(qd), self._to_v(qdd))):
            Y = pin.computeJointTorqueRegressor(self.model, self.data, *state).reshape(self.model.nv, -1)
            out[k] = Y[self.idx_v][:, cols]
        return unbatch(out, single)
