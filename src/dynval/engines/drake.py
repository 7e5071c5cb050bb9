"""The Drake adapter: the only dynval engine module that imports ``pydrake`` (besides the SDF reader built on
Drake's parser, :mod:`dynval.formats.sdf_drake`).

It parses the robot's file with Drake's own parser (:func:`dynval.formats.sdf_drake.parse`) into a continuous
``MultibodyPlant`` (``time_step=0``, no SceneGraph: geometry is not read), never from dynval's model, whose joint
names and order only it reads. A URDF
is read as it is (its XML quirks mended as for Pinocchio): Drake reads ``<dynamics damping>`` (B) and a
``<transmission>``'s ``drake:rotor_inertia`` and ``drake:gear_ratio`` itself (reflected inertia
``rotor_inertia * gear_ratio**2``, how dynval writes armature), which its M and inverse dynamics include. An SDF
file is read the same way. Springs and gravity are catalogue data, taken from the Robot; B qd + K q is added
outside Drake's calls, as in the other adapters. Drake's parser warnings (an inertia it refuses and replaces, a
``mechanicalReduction`` it ignores) become the engine's ``notes``, one line each.

Routes: M ``CalcMassMatrix``; g = -``CalcGravityGeneralizedForces`` (Drake's tau_g is the generalised force of
gravity, -g); h = ``CalcBiasTerm`` (C(q, v) v) + g; tau = ``CalcInverseDynamics`` (zero applied forces: M vdot
+ C v) + g + B qd + K q; qdd from M qdd = tau - h - B qd - K q; T and V ``CalcKineticEnergy`` and
``CalcPotentialEnergy`` (no Drake force element is added, so V is gravity only; the constant term of the bodies
welded to the world is removed); body poses ``EvalBodyPoseInWorld``. Drake has no Coriolis matrix and no dM/dt:
C and Mdot are absent (:attr:`DrakeDynamics.quantities`), C qd is h - g.

Coordinates are Pinocchio's (dynval's). A robot with a floating base is Drake's free body (its root link left
unwelded; a fixed base is welded to the world): Drake's q is (quaternion w x y z, position in world) and v
(angular velocity in world axes, linear velocity of the body origin in world axes), where dynval has (position,
quaternion x y z w) and the body twist (linear, angular, both in body axes). With R the base orientation,
nu_drake = T nu with T = [[0, R], [R, 0]] on the free body (identity on the joints), so vdot_drake = T a + (0,
R (w x v)), a generalised force f = T^T f_drake and M = T^T M_drake T (virtual work). Drake ignores a URDF
``floating`` joint (its child is left free, its parent a second root): the parent is welded and the base pose
mapped through the joint's origin, as Pinocchio places its free-flyer; Drake makes a link named ``world`` the
world, so a floating base on such a root reads it under another name (:data:`WORLD_LINK`). A mimic joint (URDF
``<mimic>``: Drake 1.51 makes it a coupler constraint, which a continuous plant's M, bias and inverse dynamics do
not apply) is reduced by x = G q + b from this module's own reading of the ``<mimic>`` elements: G^T M G, G^T h,
the energies at x.

All methods take one state (n,) or a batch (N, n); a loop sets one state at a time in Drake's context.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import BodyIndex, JointIndex, MultibodyForces

from .. import tolerances as tol
from ..errors import UnsupportedModelError
from ..formats.sdf_drake import SHARED_PARSE, parse
from ..formats.urdf import normalise_xml
from ..foundation.inputs import batch_state, check_base_quaternions, unbatch
from ..foundation.spatial import matrix_to_quaternion, quaternion_to_matrix, rpy_to_matrix, se3_exp
from .interface import QUANTITIES, check_quantities, joint_passive_forces, terms_by_methods

#: what Drake computes for dynval (C qd as h - g); C, Mdot and dg/dq have no Drake route
PROVIDED = tuple(q for q in QUANTITIES if q not in ("C", "Mdot"))
#: Drake's one-coordinate joints, dynval's revolute, continuous and prismatic joints
ONE_DOF = ("revolute", "prismatic")
#: the type name of Drake's free body joint
FREE = "quaternion_floating"
#: the name under which Drake reads a URDF's root link "world" when the robot floats
WORLD_LINK = "dynval_world"


def roots(plant: MultibodyPlant, instances) -> list:
    """The bodies of ``instances`` that no joint moves (before Finalize): a tree's root link, welded or free."""
    children = {plant.get_joint(j).child_body().index() for j in plant.GetJointIndices()}
    return [plant.get_body(b) for i in instances for b in plant.GetBodyIndices(i)
            if b not in children and b != plant.world_body().index()]


def read_joints(path: Path) -> tuple[dict, tuple | None]:
    """({mimic joint: (source joint, multiplier, offset)} of a URDF's ``<mimic>`` elements (defaults 1 and 0),
    (parent link, child link, origin R (3, 3), origin p (3,)) of its ``floating`` joint or None): what Drake's
    plant does not keep (its coupler constraints are not readable; it leaves a floating joint's child free)."""
    root = ET.fromstring(normalise_xml(path.read_bytes())[0])
    follows, floating = {}, None
    for joint in root.findall("joint"):
        m = joint.find("mimic")
        if m is not None:
            follows[joint.get("name")] = (m.get("joint"), float(m.get("multiplier", 1.0)),
                                          float(m.get("offset", 0.0)))
        if joint.get("type") == "floating":
            origin = joint.find("origin")
            xyz, rpy = ((origin.get(k, "0 0 0") if origin is not None else "0 0 0").split() for k in ("xyz", "rpy"))
            floating = (joint.find("parent").get("link"), joint.find("child").get("link"),
                        rpy_to_matrix([float(a) for a in rpy]), np.array([float(a) for a in xyz]))
    return follows, floating


def mimic_map(full: list, names: tuple, follows: dict, what: str) -> tuple[np.ndarray, np.ndarray]:
    """(G, b): Drake's joint coordinates ``full`` from dynval's ``names``, x = G q + b, following ``follows``
    (:func:`read_mimic`) through chains."""
    column = {name: k for k, name in enumerate(names)}

    def source(name: str, seen: tuple) -> tuple[int, float, float]:
        """(dynval's coordinate, gain, offset) that joint ``name`` follows: x_name = gain q_k + offset."""
        if name in column:
            return column[name], 1.0, 0.0
        if name not in follows or name in seen:
            raise UnsupportedModelError(f"joint {name!r} of Drake's model of {what} is neither one of dynval's "
                                        "coordinates nor a mimic joint of one")
        parent, multiplier, shift = follows[name]
        k, gain, offset = source(parent, seen + (name,))
        return k, multiplier * gain, multiplier * offset + shift

    G, b = np.zeros((len(full), len(names))), np.zeros(len(full))
    for row, name in enumerate(full):
        k, gain, b[row] = source(name, ())
        G[row, k] = gain
    missing = sorted(set(names) - set(full))
    if missing:
        raise UnsupportedModelError(f"joint {missing[0]!r} is not in Drake's model of {what}")
    return G, b


def absent(what: str, noun: str):
    """A method of :class:`DrakeDynamics` that Drake has no route for: it raises a one-line UnsupportedModelError
    naming ``what``."""
    def method(self, *args):
        self._absent(what)
    method.__doc__ = f"Absent: Drake has no {noun} (an UnsupportedModelError)."
    return method


class DrakeDynamics:
    """Drake's answers for a :class:`dynval.Robot` (URDF or SDF), in dynval's (Pinocchio's) coordinates:
    :class:`dynval.engines.interface.Dynamics` but for C, Mdot and dg/dq; ``quantities`` lists what it computes
    and ``derived`` what it forms from others (C qd = h - g, so h = C qd + g is no check of it).
    """

    name, quantities, derived = "drake", PROVIDED, {"C qd": "h - g"}

    def __init__(self, robot):
        path = Path(robot.urdf_path)
        kind = getattr(robot, "format", "urdf")
        if kind not in ("urdf", "sdf"):
            raise UnsupportedModelError(f"{path.name}: the drake engine reads URDF and SDF files, not {kind}")
        plant, instances, notes = parse(path, kind)
        self.notes = notes
        self.floating = bool(robot.floating_base)
        follows, mount = read_joints(path) if kind == "urdf" else ({}, None)
        free_roots = roots(plant, instances)
        if self.floating and not free_roots and mount is None and kind == "urdf":  # its root is a link "world"
            plant, instances, notes = parse(path, kind, world_as=WORLD_LINK)
            free_roots, self.notes = roots(plant, instances), notes + (
                f"the URDF's link 'world' is Drake's {WORLD_LINK!r}, free (Drake welds a link named world)",)
        #: the base's pose in Drake's world is (R_o, p_o) times dynval's: a URDF floating joint's origin
        self._mount = (np.eye(3), np.zeros(3)) if mount is None else mount[2:]
        if mount is not None and self.floating:  # its parent is the world's side, welded; its child floats
            free_roots = [b for b in free_roots if b.name() != mount[1]]
        if len(free_roots) > 1:
            raise UnsupportedModelError(f"{path.name}: Drake's model has {len(free_roots)} root bodies "
                                        f"({', '.join(b.name() for b in free_roots)}): one tree is supported")
        if free_roots and (not self.floating or mount is not None):
            plant.WeldFrames(plant.world_frame(), free_roots[0].body_frame())
        plant.Finalize()
        self.plant, self.context = plant, plant.CreateDefaultContext()
        self.forces = MultibodyForces(plant)
        joints = [plant.get_joint(JointIndex(j)) for j in range(plant.num_joints())]
        free = [j for j in joints if j.type_name() == FREE]
        other = [j for j in joints if j.num_velocities() and j.type_name() not in ONE_DOF + (FREE,)]
        if other or len(free) != int(self.floating):
            what = f"a {other[0].type_name()} joint ({other[0].name()})" if other else \
                f"{len(free)} free bodies for a {'floating' if self.floating else 'fixed'} base"
            raise UnsupportedModelError(f"{path.name}: Drake's model has {what}: not supported")
        names = tuple(robot.joint_names)
        base = 6 if self.floating else 0
        self.nv, self.nq, self.joint_names = len(names), len(names) + (1 if self.floating else 0), names
        one = [j for j in joints if j.type_name() in ONE_DOF]
        self.G, self.offset = mimic_map([j.name() for j in one], names[base:], follows, repr(robot.name))
        self._qadr = np.array([j.position_start() for j in one], dtype=int)
        #: Drake's velocities from dynval's on the joints (the free body's rows are set per state: R)
        S = np.zeros((plant.num_velocities(), self.nv))
        S[[j.velocity_start() for j in one], base:] = self.G
        self._S = S
        if self.floating:
            self._fq, self._fv = free[0].position_start(), free[0].velocity_start()
            if np.any(free[0].default_angular_damping()) or np.any(free[0].default_translational_damping()):
                raise UnsupportedModelError(f"{path.name}: damping on the free body is not supported")
        damping = np.concatenate([j.default_damping_vector() for j in one]) if one else np.zeros(0)
        self.damping = np.concatenate([np.zeros(base), np.diag(self.G.T @ (damping[:, None] * self.G))])
        springs = robot.springs  # catalogue data by joint name (no URDF element)
        self.stiffness = np.array([springs.get(n, 0.0) for n in names])
        plant.mutable_gravity_field().set_gravity_vector(np.asarray(robot.gravity, dtype=float))
        # the bodies welded to the world never move: their potential is a constant that dynval's V leaves out
        world = plant.world_body().index()
        welded = [b for b in plant.GetBodiesWeldedTo(plant.world_body()) if b.index() != world]
        self._static_V = -sum(b.default_mass() * float(np.asarray(robot.gravity) @ plant.EvalBodyPoseInWorld(
            self.context, b).multiply(b.default_com())) for b in welded)
        self._bodies = [plant.get_body(BodyIndex(b)) for b in range(1, plant.num_bodies())]  # 0 is the world
        if kind == "sdf" and SHARED_PARSE not in getattr(robot, "notes", ()):
            self.notes += (SHARED_PARSE,)

    # ------------------------------------------------------------ coordinates
    def _transforms(self, q, with_rate=None):
        """(Drake's q (N, nq_d), T (N, nv_d, nv): Drake's velocities from dynval's, the rate term (N, nv_d) of
        velocities ``with_rate`` (or None)) of dynval's batch ``q`` (N, nq)."""
        N, plant = len(q), self.plant
        x = np.zeros((N, plant.num_positions()))
        T = np.broadcast_to(self._S, (N,) + self._S.shape).copy()
        joints, rate = q, None
        if self.floating:
            check_base_quaternions(q)
            fq, fv = self._fq, self._fv
            R_o, p_o = self._mount
            R = R_o @ quaternion_to_matrix(q[:, 3:7])
            x[:, fq:fq + 4] = np.roll(matrix_to_quaternion(R), 1, axis=1)  # w x y z
            x[:, fq + 4:fq + 7] = p_o + q[:, :3] @ R_o.T
            T[:, fv:fv + 3, 3:6] = R
            T[:, fv + 3:fv + 6, 0:3] = R
            joints = q[:, 7:]
            if with_rate is not None:
                rate = np.zeros((N, plant.num_velocities()))
                rate[:, fv + 3:fv + 6] = np.einsum("nij,nj->ni", R, np.cross(with_rate[:, 3:6], with_rate[:, :3]))
        x[:, self._qadr] = joints @ self.G.T + self.offset
        return x, T, rate

    def _loop(self, call, shape, x, v=None):
        """(N,) + shape: ``call(plant, context, k)`` at each state k (Drake's positions ``x``, velocities ``v``)."""
        plant, context = self.plant, self.context
        out = np.empty((len(x),) + shape)
        zero = np.zeros(plant.num_velocities())
        for k in range(len(x)):
            plant.SetPositions(context, x[k])
            plant.SetVelocities(context, zero if v is None else v[k])
            out[k] = call(plant, context, k)
        return out

    @staticmethod
    def _force(f, T):
        """Drake's generalised forces (N, nv_d) as dynval's, T^T f."""
        return np.einsum("nij,ni->nj", T, f)

    # ------------------------------------------------------------ kinematics
    @property
    def link_names(self) -> tuple[str, ...]:
        """Drake's bodies but the world (a URDF's links: Drake merges no fixed joint), the order of
        :meth:`link_poses`."""
        return tuple(b.name() for b in self._bodies)

    def link_poses(self, q):
        """World pose of each of :attr:`link_names` (``EvalBodyPoseInWorld``), (L, 4, 4) or (N, L, 4, 4), m."""
        (q,), single = batch_state(self.nq, self.nv, q=q)
        x = self._transforms(q)[0]
        bodies = self._bodies
        return unbatch(self._loop(lambda p, c, k: [p.EvalBodyPoseInWorld(c, b).GetAsMatrix4() for b in bodies],
                                  (len(bodies), 4, 4), x), single)

    # ------------------------------------------------------------ dynamics
    def mass_matrix(self, q):
        """M(q) = T^T M_drake T by CalcMassMatrix (reflected inertia included), (n, n) or (N, n, n)."""
        (q,), single = batch_state(self.nq, self.nv, q=q)
        x, T, _ = self._transforms(q)
        nvd = self.plant.num_velocities()
        M = self._loop(lambda p, c, k: p.CalcMassMatrix(c), (nvd, nvd), x)
        return unbatch(np.swapaxes(T, 1, 2) @ M @ T, single)

    def gravity(self, q):
        """g(q) = -T^T CalcGravityGeneralizedForces, (n,) or (N, n), N m or N."""
        (q,), single = batch_state(self.nq, self.nv, q=q)
        x, T, _ = self._transforms(q)
        tau_g = self._loop(lambda p, c, k: p.CalcGravityGeneralizedForces(c), (self.plant.num_velocities(),), x)
        return unbatch(self._force(-tau_g, T), single)

    def nonlinear_effects(self, q, qd):
        """h(q, qd) = T^T (CalcBiasTerm - CalcGravityGeneralizedForces + M_drake rate): C v + g at zero dynval
        acceleration (the free body's rate term times M), (n,) or (N, n), N m or N."""
        (q, qd), single = batch_state(self.nq, self.nv, q=q, qd=qd)
        x, T, rate = self._transforms(q, qd)
        v = np.einsum("nij,nj->ni", T, qd)

        def bias(p, c, k):
            out = p.CalcBiasTerm(c) - p.CalcGravityGeneralizedForces(c)
            return out if rate is None else out + p.CalcMassMatrix(c) @ rate[k]
        return unbatch(self._force(self._loop(bias, (self.plant.num_velocities(),), x, v), T), single)

    def rigid_inverse_dynamics(self, q, qd, qdd):
        """M qdd + h by CalcInverseDynamics (zero applied forces: M vdot + C v, reflected inertia included) minus
        CalcGravityGeneralizedForces, vdot = T qdd + rate, (n,) or (N, n), N m or N."""
        (q, qd, qdd), single = batch_state(self.nq, self.nv, q=q, qd=qd, qdd=qdd)
        x, T, rate = self._transforms(q, qd)
        v, a = np.einsum("nij,nj->ni", T, qd), np.einsum("nij,nj->ni", T, qdd)
        if rate is not None:
            a = a + rate
        forces = self.forces

        def inverse(p, c, k):
            return p.CalcInverseDynamics(c, a[k], forces) - p.CalcGravityGeneralizedForces(c)
        return unbatch(self._force(self._loop(inverse, (self.plant.num_velocities(),), x, v), T), single)

    def inverse_dynamics(self, q, qd, qdd):
        """tau = M qdd + h + B qd + K q."""
        return self.rigid_inverse_dynamics(q, qd, qdd) + self.passive_forces(q, qd)

    def forward_dynamics(self, q, qd, tau):
        """qdd of M qdd = tau - h - B qd - K q (Drake's M and h; a continuous plant has no other route that
        takes a generalised force without an actuation port)."""
        (q, qd, tau), single = batch_state(self.nq, self.nv, q=q, qd=qd, tau=tau)
        M, h = self.mass_matrix(q), self.nonlinear_effects(q, qd)
        try:
            return unbatch(np.linalg.solve(M, (tau - h - self.passive_forces(q, qd))[..., None])[..., 0], single)
        except np.linalg.LinAlgError:
            raise UnsupportedModelError("mass matrix is singular (massless subtree?): forward dynamics "
                                        "undefined") from None

    def kinetic_energy(self, q, qd):
        """T by CalcKineticEnergy (reflected inertia included), float or (N,), J."""
        (q, qd), single = batch_state(self.nq, self.nv, q=q, qd=qd)
        x, T, _ = self._transforms(q)
        return unbatch(self._loop(lambda p, c, k: p.CalcKineticEnergy(c), (), x, np.einsum("nij,nj->ni", T, qd)),
                       single)

    def potential_energy(self, q):
        """V(q) by CalcPotentialEnergy (gravity only: no spring element in the plant), the bodies welded to the
        world left out, float or (N,), J."""
        (q,), single = batch_state(self.nq, self.nv, q=q)
        static = self._static_V
        return unbatch(self._loop(lambda p, c, k: p.CalcPotentialEnergy(c) - static, (), self._transforms(q)[0]),
                       single)

    def passive_forces(self, q, qd):
        """Joint damping (Drake's reading) and spring forces ``B qd + K q``, (n,) or (N, n), N m or N (K is 0 on
        a floating base's six coordinates, so q's last nv entries serve)."""
        return joint_passive_forces(self, q, qd)

    def integrate(self, q, v):  # dynval's coordinates: the URDF floating joint's origin plays no part
        """q (+) v: the base pose times exp(v) for a floating base (Pinocchio's pin.integrate), q + v for the
        joints; the new quaternion on the side of the old one (as the product q exp(w) is for |w| < pi)."""
        (q, v), single = batch_state(self.nq, self.nv, q=q, v=v)
        out = q + np.pad(v, ((0, 0), (self.nq - self.nv, 0)))
        if self.floating:
            step_R, step_p = se3_exp(v[:, :6])
            base_R = quaternion_to_matrix(q[:, 3:7])
            out[:, :3] = q[:, :3] + np.einsum("nij,nj->ni", base_R, step_p)
            turned = matrix_to_quaternion(base_R @ step_R)
            out[:, 3:7] = turned * np.sign(np.sum(turned * q[:, 3:7], axis=1) + 0.5 * tol.QUATERNION_ATOL)[:, None]
        return unbatch(out, single)

    def _absent(self, what: str):
        raise UnsupportedModelError(f"Drake has no route for {what}: absent from the drake engine's quantities")

    coriolis_matrix = absent("C(q, qd)", "a Coriolis matrix")
    mass_matrix_derivative = absent("Mdot", "dM/dt")
    gravity_jacobian = absent("dg/dq", "dg/dq")

    def terms(self, q, qd, qdd, tau, quantities=PROVIDED) -> dict:
        """:meth:`dynval.engines.interface.Dynamics.terms` for :attr:`quantities`; "C qd" is h - g."""
        quantities = check_quantities(quantities)
        absent = [x for x in quantities if x not in PROVIDED]
        if absent:
            self._absent(absent[0])
        wanted = list(dict.fromkeys(x for quantity in quantities for x in (("h", "g") if quantity == "C qd"
                                                                             else (quantity,))))
        out = terms_by_methods(self, q, qd, qdd, tau, wanted)
        out["C qd"] = out["h"] - out["g"] if "C qd" in quantities else None
        return {x: out[x] for x in quantities}
