"""``dynval compare A B``: do two descriptions of one robot describe the same dynamics, and if not, what differs
and how much of the difference each part explains.

A and B are anything :func:`dynval.load` reads (a URDF, an MJCF file, a catalogue or zoo name), each read by the
reader of its format into dynval's :class:`~dynval.model.Model`; both are evaluated by the Lagrangian engine, so
that what is compared is the descriptions, not two engines. Joints are matched by name, else with a prefix or
suffix common to one side's names stripped (``panda_joint1`` and ``joint1``), else by a map the user gives; bodies
by the joint that moves them (fixed-joint children are merged into their moving body on both sides, so a URDF
and an MJCF of one robot line up).

Everything is compared in one frame, the world at q = 0, so that two files free to choose their link frames
still agree when they describe the same robot:

1. **Topology**: the same joints, of the same types, each under the same parent.
2. **Kinematics**: each joint's axis in the world (an angle, or "flipped") and, for a revolute joint, the
   distance between the two axis lines (mm). A difference common to every joint, a rigid transform of the
   whole robot (a base turned or moved), is named once as the base's placement.
3. **Inertia**: per moving body, its mass, its CoM relative to its joint's anchor, and its rotational inertia
   about the CoM, in world axes; the total mass; per joint armature, damping and friction.
4. **Dynamics**: M, g, tau and qdd over seeded states of A, B's in A's joint order (largest relative difference,
   worst sample and entry by joint names); at the same states every moving body's CoM in the world (m) and its
   orientation (degrees: B's body frame relative to A's, against that relative turn at q = 0, so that frames
   the two files place differently agree, and a body that turns differently does not).
5. **Why they differ**: each differing body's parameters of A replaced by B's (moved into A's body frame through
   the world at q = 0), and the share of A's difference from B in M, g, tau and qdd that this removes; armature the
   same way. Kinematic findings come first, then the inertial ones by the share they explain.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .. import tolerances as tol
from ..errors import ParameterError
from ..foundation.inputs import check_run_arguments
from ..robot import Robot, load
from .comparison import DYNAMICS, Comparison, DynamicsRow, Finding
from .lint import require_checkable
from .validate import sample_states, singular

#: an axis within this many degrees of the other's reversed is that axis flipped (the sign of q reversed), perhaps
#: turned a little too, rather than an axis turned by nearly 180 degrees
FLIP_DEGREES = 1.0


# ----------------------------------------------------------------------------------------------- mapping
def _strip_common(names: list[str]) -> list[str]:
    """``names`` without the prefix and the suffix all of them share (none when only one name)."""
    if len(names) < 2:
        return list(names)
    prefix = names[0]
    for n in names[1:]:
        while not n.startswith(prefix):
            prefix = prefix[:-1]
    suffix = names[0]
    for n in names[1:]:
        while not n.endswith(suffix):
            suffix = suffix[1:]
    cut = [n[len(prefix):len(n) - len(suffix) if suffix else None] for n in names]
    return cut if all(cut) else list(names)


def map_joints(a: tuple, b: tuple, user: dict | None = None) -> tuple[dict, str]:
    """({A's joint: B's joint}, how) for the moving joints ``a`` and ``b``: by name, else with a common prefix
    or suffix stripped, with ``user``'s pairs first. An incomplete or ambiguous mapping is a one-line
    ParameterError listing what matched and what did not."""
    user = dict(user or {})
    bad = [f"{k}={v}" for k, v in user.items() if k not in a or v not in b]
    if bad:
        raise ParameterError(f"--map {bad[0]}: no such joint in {'A' if bad[0].split('=')[0] not in a else 'B'}")
    if len(a) != len(b):
        raise ParameterError(f"A has {len(a)} moving joints and B {len(b)}: not one robot (A: {_few(a)}; "
                             f"B: {_few(b)})")
    rest_a = [n for n in a if n not in user]
    rest_b = [n for n in b if n not in user.values()]
    mapping, how = dict(user), "by the user's map" if user else "by name"
    if set(rest_a) == set(rest_b):
        mapping.update({n: n for n in rest_a})
        return mapping, how
    sa, sb = _strip_common(rest_a), _strip_common(rest_b)
    if len(set(sa)) == len(sa) and set(sa) == set(sb):
        by_stem = dict(zip(sb, rest_b))
        mapping.update({n: by_stem[s] for n, s in zip(rest_a, sa)})
        return mapping, how + " with a common prefix or suffix stripped"
    matched = [n for n in rest_a if n in rest_b]
    only_a = [n for n in rest_a if n not in rest_b]
    only_b = [n for n in rest_b if n not in rest_a]
    raise ParameterError(f"cannot map the joints of A and B: {len(matched)} of {len(rest_a)} match by name; A only: "
                         f"{_few(only_a)}; B only: {_few(only_b)} (give --map A_JOINT=B_JOINT)")


def _label(body) -> str:
    """A body by the name its file gives it: its moving link (a URDF), or the MJCF body that the reader's chain
    ``body@joint`` ends in (:mod:`dynval.formats.mjcf_mujoco`), else the body's own name."""
    return next((link for link in body.links if "@" not in link), body.link)


def _few(names, shown: int = 8) -> str:
    """Up to ``shown`` names, and how many more."""
    names = list(names)
    more = f" and {len(names) - shown} more" if len(names) > shown else ""
    return ", ".join(names[:shown]) + more


# ----------------------------------------------------------------------------------------------- geometry at q = 0
@dataclasses.dataclass(frozen=True)
class _World:
    """Per moving joint (A's order): world axis (3,), anchor (3,), body CoM relative to the anchor (3,), mass,
    inertia about the CoM (3, 3), body rotation (3, 3); at q = 0 (a floating base at the identity)."""

    axis: np.ndarray
    anchor: np.ndarray
    com: np.ndarray
    mass: np.ndarray
    inertia: np.ndarray
    rotation: np.ndarray


def _world(robot: Robot, order: list[int]) -> _World:
    model = robot.model
    eng = robot.lagrangian
    q0 = eng.layout.zero()  # every quaternion (a floating base's, a ball's) the identity
    poses = dict(zip(eng.link_names, eng.link_poses(q0)))
    T = np.array([poses[model.bodies[i].name] for i in order])
    R, p = T[:, :3, :3], T[:, :3, 3]
    axis = np.einsum("nij,nj->ni", R, np.array([model.joints[i].axis for i in order]))
    com = np.einsum("nij,nj->ni", R, np.array([model.bodies[i].com for i in order]))
    inertia = R @ np.array([model.bodies[i].inertia for i in order]) @ np.swapaxes(R, 1, 2)
    return _World(axis, p, com, np.array([model.bodies[i].mass for i in order]), inertia, R)


def _kabsch(P: np.ndarray, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(R, t) of the rigid transform that best maps the points P (k, 3) onto Q (Arun, Huang & Blostein 1987)."""
    cp, cq = P.mean(axis=0), Q.mean(axis=0)
    U, _, Vt = np.linalg.svd((P - cp).T @ (Q - cq))
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(Vt.T @ U.T))])
    R = Vt.T @ D @ U.T
    return R, cq - R @ cp


def _angle(u, v) -> float:
    return float(math.degrees(math.atan2(np.linalg.norm(np.cross(u, v)), float(u @ v))))


def _reference_points(world: _World, parent: list[int], revolute: np.ndarray) -> np.ndarray:
    """Per joint the point o_j its geometry is measured from, independent of where a file puts its frames: the foot
    of the parent's point (the world origin for a root joint) on a revolute joint's axis line; the parent's point
    for a prismatic joint (a slide's line has no place)."""
    o = np.zeros_like(world.anchor)
    for j, k in enumerate(parent):
        base = np.zeros(3) if k < 0 else o[k]
        if revolute[j]:
            u, p = world.axis[j], world.anchor[j]
            o[j] = p + ((base - p) @ u) * u
        else:
            o[j] = base
    return o


def _align(W: _World, R: np.ndarray, t: np.ndarray) -> _World:
    """``W`` moved by the rigid transform x -> R x + t."""
    return _World(W.axis @ R.T, W.anchor @ R.T + t, W.com @ R.T, W.mass, R @ W.inertia @ R.T, R @ W.rotation)


def _geometry(W: _World) -> np.ndarray:
    """The points a rigid transform of the whole robot moves and nothing else does: anchors and axis tips."""
    return np.concatenate([W.anchor, W.anchor + W.axis])


def _kinematic_findings(names, WA, WB, parent, revolute, position, angle) -> list[Finding]:
    """Per joint: its axis flipped, its axis turned relative to its parent's (the world's z for a root joint), or,
    for a revolute joint, its axis line moved relative to its parent's point (:func:`_reference_points`): each
    measured between neighbours, so that one changed joint is one finding, not one per joint below it."""
    out = []
    oA, oB = _reference_points(WA, parent, revolute), _reference_points(WB, parent, revolute)
    z = np.array([0.0, 0.0, 1.0])
    sign = np.ones(len(names))  # -1 where B's axis is A's flipped: its children are measured against A's sense
    for j, name in enumerate(names):
        k = parent[j]
        ua, ub = WA.axis[j], WB.axis[j]
        if _angle(ua, -ub) <= FLIP_DEGREES:
            tilt = _angle(ua, -ub)
            out.append(Finding("kinematics", f"joint {name!r}", "axis flipped: q turns the other way"
                               + (f", and turned {tilt:.3g} degrees" if tilt > angle else "")))
            sign[j] = -1.0
            continue
        ka, kb = (z, z) if k < 0 else (WA.axis[k], sign[k] * WB.axis[k])
        turn = abs(_angle(ka, ua) - _angle(kb, ub)) if k >= 0 else _angle(ua, ub)
        if turn > angle:
            whose = "the world's z axis" if k < 0 else f"joint {names[k]!r}"
            out.append(Finding("kinematics", f"joint {name!r}", f"axis turned {turn:.3g} degrees relative to {whose}"))
            continue
        ra = oA[j] - (0.0 if k < 0 else oA[k])
        rb = oB[j] - (0.0 if k < 0 else oB[k])
        gap = float(np.linalg.norm(ra - rb))
        if revolute[j] and gap > position:
            whose = "the world origin" if k < 0 else f"joint {names[k]!r}"
            out.append(Finding("kinematics", f"joint {name!r}", f"axis line {1e3 * gap:.3g} mm from where the other "
                                                                 f"has it, relative to {whose}"))
    return out


def _inertial_findings(names, bodies, WA, WB, parent, revolute, mass_rtol, position, inertia_rtol,
                       table: list | None = None) -> list[Finding]:
    """Per moving body (named by its first link in A): mass, CoM relative to its joint's point, rotational
    inertia about the CoM in world axes; each a finding with both values. ``table`` gets one row per body
    (name, mass A, mass B, CoM distance, inertia difference over the body's scale)."""
    out = []
    oA, oB = _reference_points(WA, parent, revolute), _reference_points(WB, parent, revolute)
    for j, body in enumerate(bodies):
        ma, mb = WA.mass[j], WB.mass[j]
        what = []
        if abs(ma - mb) > mass_rtol * max(ma, mb, 1e-12):
            what.append(f"mass {ma:.6g} vs {mb:.6g} kg")
        shift = float(np.linalg.norm((WA.anchor[j] + WA.com[j] - oA[j]) - (WB.anchor[j] + WB.com[j] - oB[j])))
        if (ma > 0 or mb > 0) and shift > position:
            what.append(f"CoM {1e3 * shift:.3g} mm apart")
        # the body's inertia about its joint's point sets the scale (a point mass has none about its CoM)
        arm = np.linalg.norm(WA.anchor[j] + WA.com[j] - oA[j])
        scale = max(np.abs(WA.inertia[j]).max(), np.abs(WB.inertia[j]).max(), ma * arm * arm, 1e-300)
        dI = float(np.abs(WA.inertia[j] - WB.inertia[j]).max())
        if table is not None:
            table.append((body, float(ma), float(mb), shift, dI / scale))
        if dI > inertia_rtol * scale:
            what.append(f"inertia about the CoM differs by {dI:.3g} kg m^2 ({100 * dI / scale:.3g} %)")
        if what:
            out.append(Finding("inertia", f"body {body!r}", ", ".join(what)))
    return out


def _joint_findings(names, A, B, order_b, rtol) -> list[Finding]:
    """Armature, damping, friction and limits per joint."""
    out = []
    ja, jb = A.model.joints, B.model.joints
    for i, name in enumerate(names):
        a, b = ja[i], jb[order_b[i]]
        what = [f"{attr} {getattr(a, attr):.6g} vs {getattr(b, attr):.6g}" for attr in ("armature", "damping",
                                                                                         "friction", "lower", "upper")
                if not _close(getattr(a, attr), getattr(b, attr), rtol)]
        if what:
            out.append(Finding("joint", f"joint {name!r}", ", ".join(what)))
    return out


def _close(x: float, y: float, rtol: float) -> bool:
    if math.isinf(x) or math.isinf(y):
        return x == y
    return abs(x - y) <= rtol * max(abs(x), abs(y), 1.0)


# ----------------------------------------------------------------------------------------------- dynamics
def _coordinates(A: Robot, B: Robot, mapping: dict) -> tuple[np.ndarray, np.ndarray]:
    """(B's configuration index, B's velocity index) of each of A's coordinates (a floating base's to itself)."""
    q = [B.configuration_names.index(mapping.get(n, n)) for n in A.configuration_names]
    v = [B.joint_names.index(mapping.get(n, n)) for n in A.joint_names]
    return np.array(q, dtype=int), np.array(v, dtype=int)


def _terms(engine, s, iq=None, iv=None) -> dict:
    """M, g, tau and qdd of ``engine`` at A's states ``s``, in A's coordinates (``iq``, ``iv``: the engine's index of
    each of A's coordinates; None: the engine is A's). Rigid-body terms only (the passive B qd + K q are joint
    findings): tau = M qdd + C qd + g at s.qdd, and qdd = M^-1 (tau - C qd - g) at the seeded torques s.tau, zero
    where M is singular (:func:`dynval.checks.validate.singular`: a massless subtree has no forward dynamics)."""
    if iq is None:
        q, qd, qdd, tau_s = s.q, s.qd, s.qdd, s.tau
    else:
        q, qd, qdd = np.zeros((len(s.q), engine.nq)), np.zeros((len(s.q), engine.nv)), np.zeros((len(s.q), engine.nv))
        tau_s = np.zeros((len(s.q), engine.nv))
        q[:, iq], qd[:, iv], qdd[:, iv], tau_s[:, iv] = s.q, s.qd, s.qdd, s.tau
    M, g = engine.mass_matrix(q), engine.gravity(q)
    passive = engine.passive_forces(q, qd)
    tau = engine.inverse_dynamics(q, qd, qdd) - passive
    accel = np.zeros_like(qd)
    ok = ~singular(M)
    if ok.any():
        accel[ok] = engine.forward_dynamics(q[ok], qd[ok], tau_s[ok] + passive[ok])
    if iv is not None:
        M, g, tau, accel = M[:, iv][:, :, iv], g[:, iv], tau[:, iv], accel[:, iv]
    return {"M": M, "g": g, "tau": tau, "qdd": accel}


def _poses(robot: Robot, q: np.ndarray, order: list[int]) -> np.ndarray:
    """World pose of each moving body's frame (``order``: the robot's body index of each of A's), (N, n, 4, 4)."""
    eng = robot.lagrangian
    where = {name: k for k, name in enumerate(eng.link_names)}
    return eng.link_poses(q)[:, [where[robot.model.bodies[i].name] for i in order]]


def _coms(robot: Robot, T: np.ndarray, order: list[int]) -> np.ndarray:
    """World CoM of each moving body (N, n, 3), m, from its frame's poses ``T`` (:func:`_poses`)."""
    c = np.array([robot.model.bodies[i].com for i in order])
    return np.einsum("nbij,bj->nbi", T[..., :3, :3], c) + T[..., :3, 3]


def _pose_rows(A, B, order_b, bodies, s, iq, position, angle, R, t, WA, WB) -> list[DynamicsRow]:
    """Every moving body at each seeded state, B's (turned and moved by the base placement found, if any) against
    A's: its CoM in the world (m), and the turn of B's body frame relative to A's away from that relative turn at
    the zero pose (degrees). Both are independent of where each file puts its link frames, so two descriptions
    that place them differently still agree, and a body that turns differently (an axis flipped, an origin
    rotated) differs at the samples even where the zero pose hides it."""
    n = len(order_b)
    qb = np.zeros((len(s.q), B.lagrangian.nq))
    qb[:, iq] = s.q
    TA, TB = _poses(A, s.q, list(range(n))), _poses(B, qb, order_b)
    ca, cb = _coms(A, TA, list(range(n))), _coms(B, TB, order_b) @ R.T + t
    # B's body frame in A's, Q = RA^T R RB (constant over the motion when both describe one rigid body); WA and
    # WB (B's already turned by R) hold the zero pose's
    Q = np.einsum("nbji,nbjk->nbik", TA[..., :3, :3], np.einsum("ij,nbjk->nbik", R, TB[..., :3, :3]))
    Q0 = np.einsum("bji,bjk->bik", WA.rotation, WB.rotation)
    E = np.einsum("nbij,bkj->nbik", Q, Q0)  # the turn Q Q0^T: its angle from both its cosine and its sine (an
    cosine = (np.trace(E, axis1=-2, axis2=-1) - 1.0) / 2.0  # arccos alone loses half the digits near 0)
    sine = np.linalg.norm(E[..., [2, 0, 1], [1, 2, 0]] - E[..., [1, 2, 0], [2, 0, 1]], axis=-1) / 2.0
    turn = np.degrees(np.arctan2(sine, cosine))  # (N, n)
    rows = []
    for d, tolerance, quantity, unit in ((np.linalg.norm(ca - cb, axis=-1), position, "body CoMs", "m"),
                                        (turn, angle, "body orientations", "deg")):
        k = np.unravel_index(int(np.argmax(d)), d.shape) if d.size else (-1, 0)
        rows.append(DynamicsRow(quantity, float(d.max()) if d.size else 0.0, tolerance, int(k[0]),
                                f"body {bodies[k[1]]!r}" if d.size else "", unit=unit))
    return rows


def _distance(X: dict, Y: dict) -> dict:
    return {k: float(np.sqrt(np.sum((X[k] - Y[k]) ** 2))) for k in DYNAMICS}


def _rows(X: dict, Y: dict, names, rtol) -> tuple[list[DynamicsRow], dict]:
    """The dynamics rows, and per quantity each sample's relative difference (its largest entry's difference
    over the sample's largest entry of A, at least 1e-3 of the median of those)."""
    out, per_sample = [], {}
    for k in DYNAMICS:
        N = len(X[k])
        diff = np.abs(X[k] - Y[k]).reshape(N, -1)
        ref = np.abs(X[k]).reshape(N, -1).max(axis=1)
        floor = 1e-3 * float(np.median(ref)) if N else 0.0
        rel = diff.max(axis=1) / np.maximum(np.maximum(ref, floor), 1e-300)
        worst = int(np.argmax(rel)) if N else -1
        entry = ""
        if N:
            flat = int(np.argmax(diff[worst]))
            entry = ", ".join(names[i] for i in np.unravel_index(flat, X[k].shape[1:]))
        out.append(DynamicsRow(k, float(rel.max()) if N else 0.0, rtol, worst, entry))
        per_sample[k] = rel
    return out, per_sample


def _with_body(robot: Robot, j: int, part: tuple, R: np.ndarray, p: np.ndarray) -> Robot:
    """``robot`` (A) with body j's mass, CoM and inertia replaced by ``part`` = (mass, world CoM, world inertia
    about the CoM) at q = 0, moved into A's body frame (rotation R, origin p in the world); j = -1: the floating
    base's root body."""
    m, c, I = part
    model = robot.model
    body = model.root_body if j < 0 else model.bodies[j]
    swapped = dataclasses.replace(body, mass=float(m), com=R.T @ (c - p), inertia=R.T @ I @ R)
    if j < 0:
        model = dataclasses.replace(model, root_body=swapped)
    else:
        model = dataclasses.replace(model, bodies=model.bodies[:j] + (swapped,) + model.bodies[j + 1:])
    return _robot_with(robot, model)


def _robot_with(robot: Robot, model) -> Robot:
    return Robot(robot.name, robot.urdf_path, model, gravity=robot.gravity, stiffness=robot.stiffness,
                 floating_base=robot.floating_base, format=robot.format)


def _explain(findings, A, B, parts, XA, XB, s, order_b) -> list[Finding]:
    """Each inertia and joint finding with the share of the M, g, tau, qdd difference that replacing A's part by B's
    removes (1 - |A' - B| / |A - B|, at least 0). ``parts`` {finding's where: (body index, B's part, R, p)}."""
    D = _distance(XA, XB)
    out = []
    for f in findings:
        if f.kind == "inertia":
            j, part, R, p = parts[f.where]
            swapped = _with_body(A, j, part, R, p)
        elif f.kind == "joint":
            i = A.model.joint_names.index(f.where.split("'")[1])
            b = B.model.joints[order_b[i]]
            joints = list(A.model.joints)
            joints[i] = dataclasses.replace(joints[i], armature=b.armature, damping=b.damping)
            swapped = _robot_with(A, dataclasses.replace(A.model, joints=tuple(joints)))
        else:
            out.append(f)
            continue
        Dp = _distance(_terms(swapped.lagrangian, s), XB)
        out.append(dataclasses.replace(f, share={k: max(0.0, 1.0 - Dp[k] / D[k]) for k in DYNAMICS if D[k] > 0}))
    return out


def _topology(names, A, B, order_b, mapping) -> list[Finding]:
    out = []
    inverse = {v: k for k, v in mapping.items()}
    for i, name in enumerate(names):
        a, b = A.model.joints[i], B.model.joints[order_b[i]]
        kinds = {a.type, b.type}
        if len(kinds) > 1 and kinds != {"revolute", "continuous"}:
            out.append(Finding("topology", f"joint {name!r}", f"a {a.type} joint in A, {b.type} in B"))
        pa, pb = A.model.parent[i], B.model.parent[order_b[i]]
        parent_a = names[pa] if pa >= 0 else None
        parent_b = inverse.get(B.model.joints[pb].name) if pb >= 0 else None
        if parent_a != parent_b:
            out.append(Finding("topology", f"joint {name!r}", f"under {parent_a or 'the root'} in A, under "
                                                              f"{parent_b or 'the root'} in B"))
    return out


def compare(a, b, *, samples: int = 200, seed: int = 0, joint_map: dict | None = None,
            floating_base: bool | None = None, position: float = tol.COMPARE_POSITION,
            angle: float = tol.COMPARE_ANGLE, mass_rtol: float = tol.COMPARE_RTOL,
            inertia_rtol: float = tol.COMPARE_RTOL, rtol: float = tol.COMPARE_RTOL) -> Comparison:
    """Compare two descriptions of one robot (see the module).

    Parameters
    ----------
    a, b : Robot or str
        Anything :func:`dynval.load` reads (with ``floating_base``, the same for both).
    samples, seed : int
        The seeded states of A the dynamics are compared at.
    joint_map : dict, optional
        {A's joint: B's joint}, matched before names.
    position : float
        Positions closer than this are the same, m (default :data:`~dynval.tolerances.COMPARE_POSITION`).
    angle : float
        Axes closer than this are the same, degrees (default :data:`~dynval.tolerances.COMPARE_ANGLE`).
    mass_rtol, inertia_rtol, rtol : float
        Relative tolerances of masses, of inertias (of the body's largest entry), of M, g, tau and qdd.

    Returns
    -------
    Comparison
        ``same``; findings (kinematic first, then by the share of the dynamics difference each explains);
        the dynamics rows; ``to_text``, ``to_json``, ``to_markdown``.
    """
    check_run_arguments(samples, rtol, 0.0, seed)
    for option, value in (("position", position), ("angle", angle), ("mass_rtol", mass_rtol),
                          ("inertia_rtol", inertia_rtol)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
            raise ParameterError(f"{option} must be a finite number >= 0, got {value!r}")
    A = a if isinstance(a, Robot) else load(a, floating_base=floating_base)
    B = b if isinstance(b, Robot) else load(b, floating_base=floating_base)
    for robot in (A, B):  # what dynval check refuses (magnitudes that overflow, a singular M, ...): so is comparing it
        require_checkable(robot)
    if A.floating_base != B.floating_base:
        raise ParameterError("A has a {} base and B a {} one: compare both with --floating-base or --fixed-base"
                             .format(*("floating" if r.floating_base else "fixed" for r in (A, B))))
    names = A.model.joint_names
    mapping, how = map_joints(names, B.model.joint_names, joint_map)
    order_b = [B.model.joint_names.index(mapping[n]) for n in names]
    parent = list(A.model.parent)
    revolute = np.array([j.type in ("revolute", "continuous") for j in A.model.joints])
    findings = _topology(names, A, B, order_b, mapping)
    WA, WB = _world(A, list(range(len(names)))), _world(B, order_b)
    kinematic = _kinematic_findings(names, WA, WB, parent, revolute, position, angle)
    R_base, t_base = np.eye(3), np.zeros(3)  # B's world in A's: a base placement found below
    if kinematic and not findings:  # one rigid transform of the whole robot: the base's placement
        R, t = _kabsch(_geometry(WB), _geometry(WA))
        moved = _align(WB, R, t)
        if not _kinematic_findings(names, WA, moved, parent, revolute, position, angle):
            turn = math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(R) - 1) / 2))))
            kinematic = [Finding("kinematics", "the base", f"B's robot is turned {turn:.3g} degrees and moved "
                                 f"{1e3 * float(np.linalg.norm(t)):.3g} mm from A's: the base's placement differs")]
            WB, R_base, t_base = moved, R, t
    findings += kinematic
    bodies = [_label(A.model.bodies[i]) for i in range(len(names))]
    table: list = []
    inertial = _inertial_findings(names, bodies, WA, WB, parent, revolute, mass_rtol, position, inertia_rtol, table)
    parts = {f"body {bodies[j]!r}": (j, (WB.mass[j], WB.anchor[j] + WB.com[j], WB.inertia[j]), WA.rotation[j],
                                     WA.anchor[j]) for j in range(len(names))}
    if A.floating_base:
        ra, rb = A.model.root_body, B.model.root_body
        root = _World(np.zeros((1, 3)), np.zeros((1, 3)), np.array([ra.com]), np.array([ra.mass]),
                      np.array([ra.inertia]), np.eye(3)[None])
        root_b = _World(np.zeros((1, 3)), np.zeros((1, 3)), np.array([rb.com]), np.array([rb.mass]),
                        np.array([rb.inertia]), np.eye(3)[None])
        root_b = _align(root_b, R_base, t_base)  # the base's placement, when one was found (else the identity)
        name = _label(ra)
        root_row: list = []
        inertial = _inertial_findings([name], [name], root, root_b, [-1], np.array([False]), mass_rtol, position,
                                      inertia_rtol, root_row) + inertial
        table = root_row + table
        parts[f"body {name!r}"] = (-1, (rb.mass, root_b.anchor[0] + root_b.com[0], root_b.inertia[0]), np.eye(3),
                                   np.zeros(3))
    s = sample_states(A, samples, seed)
    iq, iv = _coordinates(A, B, mapping)
    XA, XB = _terms(A.lagrangian, s), _terms(B.lagrangian, s, iq, iv)
    joint = _joint_findings(names, A, B, order_b, inertia_rtol)
    explained = _explain(inertial + joint, A, B, parts, XA, XB, s, order_b)
    explained.sort(key=lambda f: -max(f.share.values(), default=0.0))
    rows, per_sample = _rows(XA, XB, A.joint_names, rtol)
    rows += _pose_rows(A, B, order_b, bodies, s, iq, position, angle, R_base, t_base, WA, WB)
    return Comparison(A.name, B.name, tuple((n, mapping[n]) for n in names), how, tuple(findings + explained),
                      tuple(rows), (A.model.total_mass, B.model.total_mass), tuple(table), per_sample)
