"""Mass-matrix benchmark: dynval's batched Euler-Lagrange M(q) against Pinocchio (and others), side by side.

What it measures, in one process and one run. For each robot (``pelican``, ``puma560``, ``ur5``,
``panda``, ``talos`` with its floating base, ``talos-fixed`` welded, and serial chains ``chainN`` of
N = 2 ... 64 revolute links with alternating axes and full inertia tensors, written as URDF text to a
temporary folder), the same N seeded configurations (:func:`dynval.checks.validate.sample_states`, seed
``--seed``: uniform within the joint limits, floating bases a random unit quaternion) go through:

- ``dynval batched``: ``robot.lagrangian.mass_matrix(Q)``, one call on the whole (N, nq) batch (the engine's
  compiled core, :mod:`dynval.engines.lagrange.composite`: ``DYNVAL_CORE=compiled`` unless set);
- ``dynval batched out=``: the same core writing M into an (N, nv, nv) array allocated once before timing
  (numpy's ``out=`` convention, ``mass_matrix(Q, out=)``): no fresh pages to zero;
- ``dynval reference``: the numpy path the tests compare the core against (CoM Jacobians and einsums,
  :func:`dynval.engines.lagrange.mass_matrix.mass_matrix`), in chunks of 500 configurations;
- ``pin.crba loop``: a Python loop of ``pin.crba(model, data, q)`` over configurations converted to
  Pinocchio's q once, before timing (every result copied into one (N, nv, nv) array, allocated in each
  run as every method's result is: a fresh array, as dynval's methods return);
- ``pin.rnea columns``: nv + 1 ``pin.rnea`` calls per configuration, column j of M being
  ``rnea(q, 0, e_j) - rnea(q, 0, 0)``;
- ``dynval adapter``: ``robot.pinocchio.mass_matrix(Q)`` (the loop above plus dynval's conversions);
- when importable: MuJoCo (``MjModel.from_xml_path`` on the same URDF, armature set from the URDF's
  transmissions; ``mj_kinematics``, ``mj_comPos``, ``mj_crb``, ``mj_fullM``), adam-robotics' numpy
  backend and, for the Puma 560 only, roboticstoolbox-python's ``models.DH.Puma560().inertia``.
  A library that is missing or cannot load the robot is skipped with the reason printed.

A method slow enough that one run over the batch would take more than ``RUN_BUDGET`` seconds (dynval's
numpy reference, the rnea columns and adam on the larger robots; judged from a run on the first ``PROBE``
configurations) is checked and timed on the first n of the same configurations instead, n chosen to fit the
budget (at least ``PROBE``); its record (``n_configs``) and the printed table say n. dynval batched (the
check's reference) and the ratio's reference always run the whole batch.

Before any timing, each method's M on all its configurations is checked against dynval batched's:
``max|dM| <= 1e-12 max|M|`` per configuration, after reordering by joint name (and, for libraries
that ignore ``<mimic>``, projecting ``G^T M G`` onto the independent joints). A method that
disagrees, or raises, is reported with its error and excluded from the timings.

Timing: each method runs over its batch ``--repeat`` times, the methods in turn (round robin, so that each
sees the same state of caches and allocator; ``time.perf_counter``, garbage collector off during a run, as
in ``timeit``), first those that run the whole batch, then the slow ones among themselves (adam's pure
Python among them was seen to double the others' times); the fastest run divided by its n is µs per
configuration (as ``timeit`` advises: on a shared machine the slower runs measure the neighbours, and a
median of 5 was seen to keep three runs of a method slowed twofold), the median is kept beside it in the
JSON; the ratio is to ``pin.crba loop``.
Conversions into dynval's joint order are not timed, except inside ``dynval adapter``, which is the
adapter as users call it. Over the chains, the exponent k of time per configuration ~ n^k is fitted by
least squares on log-log.

BLAS and OpenMP threads are fixed to 1 (OMP_NUM_THREADS, OPENBLAS_NUM_THREADS, MKL_NUM_THREADS, set
below before numpy is imported, since the BLAS reads them when it loads): the Pinocchio loops are
single-threaded, and the per-configuration times of numpy's small matrix products should not
depend on a BLAS thread pool spinning up, competing with other jobs on a small machine, or not.

A second part (``--terms``, on by default) times every quantity of a state, ``engine.terms(q, qd,
qdd, tau)`` (M, C, Mdot, C qd, g, h, tau, qdd, T, V, B qd + K q), per state for both engines on
``--terms-states`` sampled states, and fits its exponent over the chains (the cost per state of what
validate asks each engine for).

A third part (``--validate``, on by default) times ``dynval.validate(robot, samples=S, seed=0)`` per robot
(default: every catalogue robot, ur5, panda, baxter, talos and talos-fixed) and splits it into the
Lagrangian engine, Pinocchio and the rest (sampling, lint, comparisons, property checks) by passing both
engines to ``validate`` through a proxy that times every method call (``terms``, and the
``potential_energy`` / ``integrate`` calls of the finite-difference check g = dV/dq).

A fourth part (``--adapter``) times each method of the Pinocchio adapter against the raw Pinocchio calls
it wraps, and a fifth (``--startup``) the start-up: ``import dynval``, ``dynval --help`` and a first (numba
cache emptied: the core compiles) and a later ``dynval check pelican`` (:mod:`overheads`).

Run from the repository root. The command behind the README table (and its figure)::

    python benchmarks/bench_mass_matrix.py --json bench_mass_matrix.json --plot docs/bench_mass_matrix.png

A short check (N = 200, 2 repeats, chains up to 16 links, validate with S = 20)::

    python benchmarks/bench_mass_matrix.py --quick --json /tmp/bmm.json --plot /tmp/bmm.png
"""

import os

THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
os.environ.update(dict.fromkeys(THREAD_VARIABLES, "1"))  # before numpy (through dynval) is imported
# the engine's compiled core, whatever the batch (a check computes with numpy until a compile pays: core_choice);
# DYNVAL_CORE=numpy set by the caller times the numpy execution instead
os.environ.setdefault("DYNVAL_CORE", "compiled")

import argparse  # noqa: E402
import contextlib  # noqa: E402
import gc  # noqa: E402
import importlib.metadata  # noqa: E402
import io  # noqa: E402
import re  # noqa: E402
import statistics  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import pinocchio as pin  # noqa: E402

from common import dynval, machine_info, write_json  # noqa: E402
from dynval.checks.validate import sample_states  # noqa: E402
from dynval.engines.lagrange import mimic  # noqa: E402
from dynval.engines.lagrange.kinematics import State  # noqa: E402
from dynval.engines.lagrange.mass_matrix import mass_matrix  # noqa: E402
from overheads import bench_adapter, bench_startup, print_adapter, print_startup  # noqa: E402

NAMED = ("pelican", "puma560", "ur5", "panda", "talos", "talos-fixed")
CHAINS = (2, 4, 8, 16, 32, 64)
QUICK_CHAINS = (2, 4, 8, 16)
#: method names, in table order; the ratio column divides by REFERENCE
METHODS = ("dynval batched", "dynval batched out=", "dynval reference", "pin.crba loop", "pin.rnea columns",
           "dynval adapter", "mujoco mj_crb loop", "adam numpy loop", "rtb Puma560.inertia loop")
REFERENCE = "pin.crba loop"
RTOL = 1e-12
#: the second exponent fit uses the chains of at least this many links (per-call overheads dominate below)
LARGE_N = 16
OPTIONAL = {"mujoco": "mujoco", "adam-robotics": "adam", "roboticstoolbox-python": "roboticstoolbox"}
#: a method whose run over the whole batch would take longer (seconds) runs on a prefix of it that fits
RUN_BUDGET = 1.0
#: configurations of the first run that judges a method's speed, and the fewest a slow method runs on
PROBE = 20


class Skip(Exception):
    """A method that does not apply to this robot (library missing, model not loadable): the reason."""


# ------------------------------------------------------------------ robots


def chain_urdf(n: int) -> str:
    """URDF text of an n-link serial chain: revolute joints about z, y, z, y, ... 0.25 m apart, limits
    +-pi, each link 1-2 kg with its CoM off the axis and a full (rotated) inertia tensor."""
    rng = np.random.default_rng(n)
    parts = [f'<?xml version="1.0"?>\n<robot name="chain{n}">', '  <link name="link0"/>']
    for i in range(1, n + 1):
        mass = 1.0 + 0.5 * (i % 3)
        com = (0.02 * (1 + i % 2), -0.01 * (1 + i % 3), 0.125)
        Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))  # a rotation of the principal axes
        I = Q @ np.diag([0.010, 0.014, 0.018]) @ Q.T * mass
        parts += [
            f'  <link name="link{i}">',
            '    <inertial>',
            f'      <origin xyz="{com[0]:.6g} {com[1]:.6g} {com[2]:.6g}" rpy="0 0 0"/>',
            f'      <mass value="{mass:.6g}"/>',
            f'      <inertia ixx="{I[0, 0]:.12g}" ixy="{I[0, 1]:.12g}" ixz="{I[0, 2]:.12g}" '
            f'iyy="{I[1, 1]:.12g}" iyz="{I[1, 2]:.12g}" izz="{I[2, 2]:.12g}"/>',
            '    </inertial>',
            '  </link>',
            f'  <joint name="joint{i}" type="revolute">',
            f'    <parent link="link{i - 1}"/>',
            f'    <child link="link{i}"/>',
            f'    <origin xyz="0 0 {0.0 if i == 1 else 0.25}" rpy="0 0 0"/>',
            f'    <axis xyz="{"0 0 1" if i % 2 else "0 1 0"}"/>',
            '    <limit lower="-3.14159265" upper="3.14159265" effort="100" velocity="5"/>',
            '  </joint>',
        ]
    return "\n".join(parts + ["</robot>", ""])


def load_robot(name: str, folder: Path):
    """A robot by benchmark name: a catalogue or example-robot-data name, ``talos-fixed`` (Talos welded to
    the world, 32 DOF) or ``chainN`` (an N-link chain written to ``folder``)."""
    chain = re.fullmatch(r"chain(\d+)", name)
    if chain:
        path = folder / f"{name}.urdf"
        path.write_text(chain_urdf(int(chain.group(1))), encoding="utf-8")
        return dynval.load(path)
    if name == "talos-fixed":
        return dynval.load("talos", floating_base=False)
    return dynval.load(name)


def full_joints(robot, Q):
    """Every joint of the URDF (mimic joints included) as a library that ignores ``<mimic>`` sees them:
    (joint names, their coordinates X (N, n_all), G (nv_all, nv) with the base's six first when floating,
    the armature (nv_all,)) so that dynval's M = G^T M_all G."""
    G, b = robot.model.mimic_map()
    base = 6 if robot.floating_base else 0
    X = Q[:, base + base // 6:] @ G.T + b
    Gv = np.block([[np.eye(base), np.zeros((base, G.shape[1]))], [np.zeros((G.shape[0], base)), G]])
    return robot.model.joint_names, X, Gv, np.concatenate([np.zeros(base), robot.model.armature])


def project(Gv, M_all):
    """G^T M G for a batch (N, nv_all, nv_all)."""
    return np.einsum("ai,nab,bj->nij", Gv, M_all, Gv)


# ------------------------------------------------------------------ methods
# each setup(robot, Q) returns (run, to_dynval): run() computes M for every row of Q in the method's own
# order (timed), to_dynval(raw) maps it to dynval's (N, nv, nv) for the check (not timed)


def setup_dynval_batched(robot, Q):
    engine = robot.lagrangian
    return (lambda: engine.mass_matrix(Q)), (lambda M: M)


def setup_dynval_out(robot, Q):
    """dynval batched with numpy's ``out=``: M written into one (N, nv, nv) array the caller allocated once, before
    timing (beside the fresh result of ``dynval batched``), by the engine's ``mass_matrix(q, out=)``."""
    engine = robot.lagrangian
    out = np.empty((len(Q), robot.nv, robot.nv))
    return (lambda: engine.mass_matrix(Q, out=out)), (lambda M: M)


def setup_dynval_reference(robot, Q):
    """The numpy reference path of the engine's M: the tree's coordinates as the engine forms them
    (``tree_state``: mimic joints filled in, a floating base's chart with its pose as the root), CoM
    Jacobians, G^T M G; in chunks of 500 configurations."""
    engine, chunk = robot.lagrangian, 500

    def run():
        parts = []
        for start in range(0, len(Q), chunk):
            x, _, root = engine.tree_state(Q[start:start + chunk])
            M = mass_matrix(engine.tree, x, state=State(engine.tree, x, None, root))
            parts.append(M if engine.G is None else mimic.project_matrix(engine.G, M))
        return np.concatenate(parts)
    return run, (lambda M: M)


def _pin_order(robot):
    iv = robot.pinocchio.idx_v
    return lambda M: M[:, iv[:, None], iv[None, :]]


def setup_pin_crba(robot, Q):
    p = robot.pinocchio
    model, data, crba = p.model, p.data, pin.crba
    qs = [p._to_q(q) for q in Q]  # converted once, outside the timing
    def run():
        out = np.empty((len(Q), model.nv, model.nv))
        for i, q in enumerate(qs):
            out[i] = crba(model, data, q)
        return out
    return run, _pin_order(robot)


def setup_pin_rnea(robot, Q):
    p = robot.pinocchio
    model, data, rnea, nv = p.model, p.data, pin.rnea, p.model.nv
    qs = [p._to_q(q) for q in Q]
    zero, unit = np.zeros(nv), list(np.eye(nv))
    def run():
        out = np.empty((len(Q), nv, nv))
        for i, q in enumerate(qs):
            g = rnea(model, data, q, zero, zero)
            Mi = out[i]
            for j, e in enumerate(unit):
                Mi[:, j] = rnea(model, data, q, zero, e) - g
        return out
    return run, _pin_order(robot)


def setup_adapter(robot, Q):
    engine = robot.pinocchio
    return (lambda: engine.mass_matrix(Q)), (lambda M: M)


def _explicit_urdf(path, geometry: bool = True) -> str:
    """The URDF with its defaults written out, for parsers that need them: an identity <origin> in every
    <joint> and <inertial> that has none, ``<axis xyz="1 0 0"/>`` in every moving joint that has none (the
    URDF defaults); without ``geometry``, no <visual> and <collision> either (meshes a library may not find;
    they do not enter M when every moving link has an <inertial>)."""
    import xml.etree.ElementTree as ET

    root = ET.parse(path).getroot()
    for element in [*root.iter("joint"), *root.iter("inertial")]:
        if element.find("origin") is None and (element.tag == "inertial" or element.get("type")):
            ET.SubElement(element, "origin", xyz="0 0 0", rpy="0 0 0")
    for joint in root.iter("joint"):
        if joint.get("type") not in (None, "fixed") and joint.find("axis") is None:
            ET.SubElement(joint, "axis", xyz="1 0 0")
    if not geometry:
        for link in root.findall("link"):
            for tag in ("visual", "collision"):
                for element in link.findall(tag):
                    link.remove(element)
    return ET.tostring(root, encoding="unicode")


def _base_rotations(Q):
    """The free-flyer's rotation matrices (N, 3, 3) from the batch's quaternions Q[:, 3:7] (x, y, z, w, as
    dynval and Pinocchio), by SciPy: the other libraries' base poses, independent of dynval's own."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_quat(Q[:, 3:7]).as_matrix()


def setup_mujoco(robot, Q):
    """MuJoCo on the URDF without its geometry (meshes it may not find; links without <inertial> would get
    inertia from their geoms, which no other method gives them), with a free joint on the root body for a
    floating base (its URDF import welds the root to the world). A free joint's velocity is the linear
    velocity in world axes then the angular velocity in the body's, Pinocchio's both in the body's:
    ``nu_mujoco = T nu``, ``T = diag(R, 1, 1)``, so M = T^T M_mujoco T (not timed)."""
    try:
        import mujoco
    except ImportError as e:
        raise Skip(f"mujoco not importable ({e})") from None
    if robot.floating_base and robot.model.floating_origin is not None:
        raise Skip("a URDF floating joint with an origin: MuJoCo's free joint would move another frame")
    text = _explicit_urdf(robot.urdf_path, geometry=False)
    try:
        if robot.floating_base:
            spec = mujoco.MjSpec.from_string(text)
            spec.worldbody.first_body().add_freejoint()
            m = spec.compile()
        else:
            m = mujoco.MjModel.from_xml_string(text)
    except Exception as e:  # any load failure: skip, with MuJoCo's reason
        raise Skip(f"MuJoCo cannot load the URDF: {str(e).splitlines()[0]}") from None
    names, X, Gv, armature = full_joints(robot, Q)
    base = 6 if robot.floating_base else 0
    if m.nv != base + len(names):
        raise Skip(f"MuJoCo built nv = {m.nv} from the URDF, it has {base} + {len(names)} coordinates")
    ids = np.array([mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in names])
    if (ids < 0).any():
        raise Skip(f"joints missing in MuJoCo's model: {', '.join(np.array(names)[ids < 0])}")
    qadr, dadr = m.jnt_qposadr[ids], np.concatenate([np.arange(base), m.jnt_dofadr[ids]])
    m.dof_armature[dadr] = armature  # MuJoCo's URDF import has no armature (Drake's transmission tags)
    d = mujoco.MjData(m)
    if hasattr(d, "qM"):  # MuJoCo 3: the sparse inertia is d.qM; MuJoCo 4 reads it from d
        def full_matrix(dst):
            mujoco.mj_fullM(m, dst, d.qM)
    else:
        def full_matrix(dst):
            mujoco.mj_fullM(m, d, dst)
    qpos = np.tile(m.qpos0, (len(Q), 1))
    qpos[:, qadr] = X
    if base:  # the free joint's qpos: position, then the quaternion w, x, y, z
        qpos[:, :7] = Q[:, [0, 1, 2, 6, 3, 4, 5]]

    def run():
        out = np.empty((len(Q), m.nv, m.nv))
        for i in range(len(qpos)):
            d.qpos[:] = qpos[i]
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            mujoco.mj_crb(m, d)
            full_matrix(out[i])
        return out

    def to_dynval(M):
        M = M[:, dadr[:, None], dadr[None, :]]
        if base:
            R = _base_rotations(Q)
            M[:, :3, :] = np.swapaxes(R, 1, 2) @ M[:, :3, :]
            M[:, :, :3] = M[:, :, :3] @ R
        return project(Gv, M)
    return run, to_dynval


def setup_adam(robot, Q):
    try:
        from adam.numpy import KinDynComputations
    except ImportError as e:
        raise Skip(f"adam-robotics not importable ({e})") from None
    names, X, Gv, armature = full_joints(robot, Q)
    try:
        with tempfile.TemporaryDirectory() as folder, contextlib.redirect_stderr(io.StringIO()):
            urdf = Path(folder) / "robot.urdf"  # its parser wants the defaults written out (panda's, talos's)
            urdf.write_text(_explicit_urdf(robot.urdf_path))
            kd = KinDynComputations(str(urdf), list(names))  # (stderr: urdf_parser_py's line per unknown tag)
        if robot.floating_base:  # Pinocchio's free-flyer twist is in the base frame: adam's body-fixed one
            from adam import Representations

            kd.set_frame_velocity_representation(Representations.BODY_FIXED_REPRESENTATION)
    except Exception as e:
        raise Skip(f"adam cannot load the URDF: {str(e).splitlines()[0]}") from None
    H = np.tile(np.eye(4), (len(Q), 1, 1))
    if robot.floating_base:
        H[:, :3, :3], H[:, :3, 3] = _base_rotations(Q), Q[:, :3]
    base = 6 if robot.floating_base else 0
    def run():
        out = np.empty((len(Q), 6 + len(names), 6 + len(names)))
        for i in range(len(Q)):
            out[i] = kd.mass_matrix(H[i], X[i])
        return out
    # adam has no armature: added to the diagonal (not timed)
    return run, lambda M: project(Gv, M[:, 6 - base:, 6 - base:] + np.diag(armature))


def setup_rtb(robot, Q):
    if robot.name != "puma560":
        raise Skip("roboticstoolbox: Puma 560 only")
    try:
        import roboticstoolbox as rtb
    except ImportError as e:
        raise Skip(f"roboticstoolbox not importable ({e})") from None
    puma = rtb.models.DH.Puma560()  # Corke's mdl_puma560, the catalogue's parameter set; joints 1..6 in order

    def run():
        return np.array([puma.inertia(q) for q in Q])
    return run, lambda M: M


SETUPS = dict(zip(METHODS, (setup_dynval_batched, setup_dynval_out, setup_dynval_reference, setup_pin_crba,
                            setup_pin_rnea, setup_adapter, setup_mujoco, setup_adam, setup_rtb)))


# ------------------------------------------------------------------ measurement


def timed_runs(run, repeat: int) -> list[float]:
    """Wall-clock seconds of ``repeat`` calls of ``run()``, garbage collector off during each."""
    times = []
    for _ in range(repeat):
        enabled = gc.isenabled()
        gc.disable()
        try:
            start = time.perf_counter()
            run()
            times.append(time.perf_counter() - start)
        finally:
            if enabled:
                gc.enable()
    return times


def configurations_within_budget(setup, robot, Q) -> int:
    """How many of the configurations Q a method runs on: all of them if a run over them fits ``RUN_BUDGET``,
    judged by the second of two runs on the first PROBE (the first warms up), else as many as fit, at least
    PROBE."""
    probe = Q[:PROBE]
    run = setup(robot, probe)[0]
    run()
    start = time.perf_counter()
    run()
    per_config = (time.perf_counter() - start) / len(probe)
    return len(Q) if per_config * len(Q) <= RUN_BUDGET else max(len(probe), int(RUN_BUDGET / per_config))


def relative_error(M, M_ref) -> float:
    """max over configurations of max|M - M_ref| / max|M_ref| (inf for a wrong shape)."""
    if M.shape != M_ref.shape:
        return float("inf")
    N = len(M_ref)
    err = np.abs(M - M_ref).reshape(N, -1).max(axis=1)
    scale = np.abs(M_ref).reshape(N, -1).max(axis=1)
    return float(np.max(err / np.where(scale > 0, scale, 1.0)))


def bench_robot(label, robot, n_configs, repeat, seed) -> dict:
    """Check then time every method on one robot; the record of :func:`print_robot`."""
    Q = np.ascontiguousarray(sample_states(robot, n_configs, seed).q[:n_configs])
    rec = {"robot": label, "nq": robot.nq, "nv": robot.nv, "floating_base": robot.floating_base,
           "n_configs": n_configs, "repeat": repeat, "methods": {}, "excluded": {}, "skipped": {}}
    runs, M_ref = {}, None
    for method in METHODS:  # dynval batched first: the reference of the check
        try:
            n = n_configs if method in (*METHODS[:2], REFERENCE) else configurations_within_budget(
                SETUPS[method], robot, Q)  # the check's reference and the ratio's run the whole batch
            run, to_dynval = SETUPS[method](robot, Q[:n])
            M = np.asarray(to_dynval(np.array(run(), copy=True)), dtype=float)  # also the warm-up run
        except Skip as e:
            rec["skipped"][method] = str(e)
            continue
        except Exception as e:  # a method that raises is reported and excluded
            rec["excluded"][method] = f"raised {type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}"
            continue
        if M_ref is None:
            M_ref = M
        err = relative_error(M, M_ref[:n])
        if not err <= RTOL:
            rec["excluded"][method] = f"disagrees with dynval batched: max|dM| / max|M| = {err:.3g} > {RTOL:g}"
            continue
        runs[method] = (run, err, n)
    times = {method: [] for method in runs}
    # round robin, so that every method sees the same state of caches and allocator: first the methods that
    # run the whole batch, then the slow ones on their prefixes (seen to slow the others down when among them)
    whole = [method for method, (_run, _err, n) in runs.items() if n == n_configs]
    for phase in (whole, [method for method in runs if method not in whole]):
        for _ in range(repeat):
            for method in phase:
                times[method] += timed_runs(runs[method][0], 1)
    for method, (_run, err, n) in runs.items():
        rec["methods"][method] = {"us_per_config": min(times[method]) / n * 1e6,
                                  "us_per_config_median": statistics.median(times[method]) / n * 1e6,
                                  "max_rel_error": err, "n_configs": n, "seconds": times[method]}
    ref = rec["methods"].get(REFERENCE, {}).get("us_per_config")
    for m in rec["methods"].values():
        m["ratio_to_pin_crba_loop"] = m["us_per_config"] / ref if ref else None
    return rec


def bench_terms(label, robot, n_states, repeat, seed) -> dict:
    """Every quantity validate compares, per state: ``engine.terms(q, qd, qdd, tau)`` of each engine on the same
    sampled states (the Lagrangian engine shares kinematics, Jacobians, dM/dq contracted with qd and Mdot)."""
    s = sample_states(robot, n_states, seed)
    args = (s.q[:n_states], s.qd[:n_states], s.qdd[:n_states], s.tau[:n_states])
    rec = {"robot": label, "nv": robot.nv, "n_states": n_states, "us_per_state": {}}
    for engine in ("lagrangian", "pinocchio"):
        e = getattr(robot, engine)
        e.terms(*(a[:2] for a in args))  # warm-up
        times = timed_runs(lambda e=e: e.terms(*args), repeat)
        rec["us_per_state"][engine] = min(times) / n_states * 1e6
    return rec


def print_robot(rec) -> None:
    print(f"\n{rec['robot']}: nq = {rec['nq']}, nv = {rec['nv']}"
          f"{', floating base' if rec['floating_base'] else ''}; N = {rec['n_configs']}, fastest of {rec['repeat']}")
    print(f"  {'method':<26}{'µs/config':>12}{'/ crba':>9}{'max rel err':>13}")
    for method, m in rec["methods"].items():
        ratio = "" if m["ratio_to_pin_crba_loop"] is None else f"{m['ratio_to_pin_crba_loop']:.2f}"
        err = "(ref)" if method == METHODS[0] else f"{m['max_rel_error']:.1e}"
        subset = "" if m["n_configs"] == rec["n_configs"] else f"   (on the first {m['n_configs']})"
        print(f"  {method:<26}{m['us_per_config']:>12.2f}{ratio:>9}{err:>13}{subset}")
    for method, why in rec["excluded"].items():
        print(f"  {method:<26}EXCLUDED: {why}")
    for method, why in rec["skipped"].items():
        print(f"  {method:<26}skipped: {why}")


def fit_exponents(records, min_n: int = 0) -> dict:
    """{method: k} of us_per_config ~ n^k over the chains of at least ``min_n`` links (least squares on
    log-log), methods timed on at least two of them."""
    chains = [r for r in records if re.fullmatch(r"chain\d+", r["robot"]) and r["nv"] >= min_n]
    out = {}
    for method in METHODS:
        pts = [(r["nv"], r["methods"][method]["us_per_config"]) for r in chains if method in r["methods"]]
        if len({n for n, _ in pts}) >= 2:
            n, t = np.log(np.array(pts, dtype=float)).T
            out[method] = float(np.polyfit(n, t, 1)[0])
    return out


def plot(records, path) -> None:
    """Time per configuration against DOF, log-log: a line per method through the chains, the named robots
    as labelled markers in the method's colour."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    fig, ax = plt.subplots(figsize=(8, 5.5))
    chains = sorted((r for r in records if re.fullmatch(r"chain\d+", r["robot"])), key=lambda r: r["nv"])
    named = [r for r in records if r not in chains]
    markers = "osD^v<>ph"
    for k, method in enumerate(METHODS):
        colour = f"C{k}"
        pts = [(r["nv"], r["methods"][method]["us_per_config"]) for r in chains if method in r["methods"]]
        if pts:
            ax.plot(*zip(*pts), "-", marker=markers[k], color=colour, label=f"{method} (chains)")
        own = [r for r in named if method in r["methods"]]
        if own:
            ax.plot([r["nv"] for r in own], [r["methods"][method]["us_per_config"] for r in own], linestyle="none",
                    marker=markers[k], mfc="none", ms=9, color=colour, label=None if pts else method)
    for k, nv in enumerate(sorted({r["nv"] for r in named})):  # a label per DOF (puma560 and ur5 share 6),
        same = [r for r in named if r["nv"] == nv and r["methods"]]  # every other one higher (talos 32, 38)
        if same:
            top = max(m["us_per_config"] for r in same for m in r["methods"].values())
            ax.annotate(" / ".join(r["robot"] for r in same), (nv, top), textcoords="offset points",
                        xytext=(0, 6 + 10 * (k % 2)), ha="center", fontsize=8)
    ax.set_xscale("log", base=2)
    ax.xaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
    ax.set_yscale("log")
    ax.set_xlabel("degrees of freedom nv")
    ax.set_ylabel("time per configuration (µs)")
    n = records[0]["n_configs"] if records else 0
    ax.set_title(f"Mass matrix M(q), N = {n} configurations per robot (open markers: named robots)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    print(f"wrote {path}")


# ------------------------------------------------------------------ part 2: dynval.validate


class TimedEngine:
    """Forwards every attribute to ``engine``; every method call is counted and timed in ``calls``
    ({method: [calls, seconds]}). Calls the engine makes to itself are inside the caller's time."""

    def __init__(self, engine):
        self._engine = engine
        self.calls = {}

    def __getattr__(self, name):
        attr = getattr(self._engine, name)
        if not callable(attr):
            return attr

        def timed(*args, **kwargs):
            start = time.perf_counter()
            try:
                return attr(*args, **kwargs)
            finally:
                entry = self.calls.setdefault(name, [0, 0.0])
                entry[0] += 1
                entry[1] += time.perf_counter() - start
        return timed

    @property
    def seconds(self) -> float:
        return sum(s for _, s in self.calls.values())


def bench_validate(label, robot, samples) -> dict:
    """``dynval.validate(robot, samples, seed=0)`` timed, split between the engines and the rest."""
    lagr, pino = TimedEngine(robot.lagrangian), TimedEngine(robot.pinocchio)
    start = time.perf_counter()
    report = dynval.validate(robot, samples=samples, seed=0, reference=pino, candidate=lagr)
    total = time.perf_counter() - start
    return {"robot": label, "nv": robot.nv, "samples": samples, "passed": bool(report.passed), "total_s": total,
            "lagrangian_s": lagr.seconds, "pinocchio_s": pino.seconds,
            "overhead_s": total - lagr.seconds - pino.seconds,
            "lagrangian_over_pinocchio": lagr.seconds / pino.seconds if pino.seconds else None,
            "lagrangian_calls": lagr.calls, "pinocchio_calls": pino.calls}


def _calls(calls: dict) -> str:
    """'terms 1x 0.12 s, potential_energy 24x 0.03 s, ...'"""
    return ", ".join(f"{k} {n}x {s:.3f} s" for k, (n, s) in calls.items())


def print_validate(records) -> None:
    print(f"\ndynval.validate(robot, samples=S, seed=0), one run each; overhead = sampling, lint, comparisons, "
          f"property checks\n{'robot':<13}{'nv':>3}{'S':>5}{'total s':>9}{'lagr s':>9}{'pin s':>9}"
          f"{'other s':>9}{'lagr/pin':>9}  passed")
    for r in records:
        ratio = "" if r["lagrangian_over_pinocchio"] is None else f"{r['lagrangian_over_pinocchio']:.1f}"
        print(f"{r['robot']:<13}{r['nv']:>3}{r['samples']:>5}{r['total_s']:>9.3f}{r['lagrangian_s']:>9.3f}"
              f"{r['pinocchio_s']:>9.3f}{r['overhead_s']:>9.3f}{ratio:>9}  {r['passed']}")
    print("engine calls (count, seconds):")
    for r in records:
        print(f"  {r['robot']:<12} lagrangian: {_calls(r['lagrangian_calls'])}")
        print(f"  {'':<12} pinocchio:  {_calls(r['pinocchio_calls'])}")


# ------------------------------------------------------------------ command line


def main(argv=None):
    """Parse the command line, run both parts, print the tables, optionally write JSON and the figure."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter,
                                     epilog="robots: " + ", ".join(NAMED) + ", chainN (N links), or a URDF path")
    parser.add_argument("--robots", nargs="+", metavar="ROBOT",
                        help=f"default: {' '.join(NAMED)} chain{' chain'.join(map(str, CHAINS))} "
                             f"(--quick: chains up to {QUICK_CHAINS[-1]})")
    parser.add_argument("--n", type=int, help="configurations per robot (default 10000; --quick 200)")
    parser.add_argument("--repeat", type=int, help="timed runs per method, the fastest kept (default 5; --quick 2)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the configurations (default 0)")
    parser.add_argument("--quick", action="store_true", help="a short run: N = 200, 2 repeats, chains up to 16, S = 20")
    parser.add_argument("--validate", action=argparse.BooleanOptionalAction, default=True,
                        help="also time dynval.validate per named robot, split by engine (default: on)")
    parser.add_argument("--samples", type=int, help="validate's samples S (default 200; --quick 20)")
    parser.add_argument("--validate-robots", nargs="+", metavar="ROBOT",
                        help="robots for the validate part (default: the --robots that are not chains)")
    parser.add_argument("--adapter", action=argparse.BooleanOptionalAction, default=True,
                        help="also time each Pinocchio adapter method against its raw calls (default: on)")
    parser.add_argument("--startup", action=argparse.BooleanOptionalAction, default=True,
                        help="also time import, --help and a first / later 'dynval check pelican' (default: on)")
    parser.add_argument("--terms", action=argparse.BooleanOptionalAction, default=True,
                        help="also time every quantity of a state, engine.terms, per robot (default: on)")
    parser.add_argument("--terms-states", type=int, metavar="N", help="states for --terms (default 500; --quick 50)")
    parser.add_argument("--json", metavar="FILE", help="write machine record, timings and exponents to FILE")
    parser.add_argument("--plot", metavar="FILE.png", help="write the log-log figure to FILE.png")
    args = parser.parse_args(argv)
    q = args.quick
    n_configs = args.n or (200 if q else 10_000)
    repeat = args.repeat or (2 if q else 5)
    samples = args.samples or (20 if q else 200)
    robots = args.robots or [*NAMED, *(f"chain{n}" for n in (QUICK_CHAINS if q else CHAINS))]
    validate_robots = args.validate_robots or (
        [r for r in robots if not re.fullmatch(r"chain\d+", r)] if args.robots
        else [*dynval.model.catalogue.definitions(), "ur5", "panda", "baxter", "talos", "talos-fixed"])
    optional = [p for p in OPTIONAL if _installed(p)]
    info = machine_info("numpy", "pin", *optional, **{v: os.environ[v] for v in THREAD_VARIABLES},
                        n_configs=n_configs, repeat=repeat, seed=args.seed,
                        validate_samples=samples if args.validate else None)
    missing = [p for p in OPTIONAL if p not in optional]
    if missing:
        print(f"not installed (their methods are skipped): {', '.join(missing)}")
    start = time.perf_counter()
    records, validate_records, loaded, terms_records, terms_exponents = [], [], {}, [], {}
    with tempfile.TemporaryDirectory(prefix="bench_mass_matrix_") as folder:
        for name in robots:
            loaded[name] = robot = load_robot(name, Path(folder))
            rec = bench_robot(name, robot, n_configs, repeat, args.seed)
            print_robot(rec)
            records.append(rec)
        exponents, large = fit_exponents(records), fit_exponents(records, LARGE_N)
        if exponents:
            ns = sorted(r["nv"] for r in records if re.fullmatch(r"chain\d+", r["robot"]))
            print(f"\nfitted exponent k of µs/config ~ n^k over the chains n = {', '.join(map(str, ns))}"
                  + (f" (and over n >= {LARGE_N} only)" if large else "") + ":")
            for method, k in exponents.items():
                print(f"  {method:<26}k = {k:.2f}" + (f"   (n >= {LARGE_N}: {large[method]:.2f})" if method in large
                                                      else ""))
        if args.terms:
            n_states = args.terms_states or (50 if q else 500)
            terms = [bench_terms(name, loaded[name], n_states, repeat, args.seed) for name in robots]
            print(f"\nall terms of one state (engine.terms: M, C, Mdot, C qd, g, h, tau, qdd, T, V, B qd + K q), "
                  f"{n_states} states, µs per state")
            print(f"  {'robot':<14}{'nv':>4}  {'lagrangian':>12}  {'pinocchio':>12}  {'lagr/pin':>9}")
            for t in terms:
                u = t["us_per_state"]
                print(f"  {t['robot']:<14}{t['nv']:>4}  {u['lagrangian']:>12.1f}  {u['pinocchio']:>12.1f}  "
                      f"{u['lagrangian'] / u['pinocchio']:>9.2f}")
            chains = [t for t in terms if re.fullmatch(r"chain\d+", t["robot"])]
            if len(chains) >= 2:
                for engine in ("lagrangian", "pinocchio"):
                    for lo, key in ((0, "terms_exponent"), (LARGE_N, f"terms_exponent_n_ge_{LARGE_N}")):
                        pts = [(t["nv"], t["us_per_state"][engine]) for t in chains if t["nv"] >= lo]
                        if len(pts) >= 2:
                            k = float(np.polyfit(np.log([p[0] for p in pts]), np.log([p[1] for p in pts]), 1)[0])
                            terms_exponents.setdefault(key, {})[engine] = k
                print("  fitted exponent of µs/state ~ n^k over the chains: " + ", ".join(
                    f"{e} k = {terms_exponents['terms_exponent'][e]:.2f}"
                    + (f" (n >= {LARGE_N}: {terms_exponents[f'terms_exponent_n_ge_{LARGE_N}'][e]:.2f})"
                       if f"terms_exponent_n_ge_{LARGE_N}" in terms_exponents else "")
                    for e in ("lagrangian", "pinocchio")))
            terms_records = terms
        if args.validate:
            for name in validate_robots:
                robot = loaded.get(name) or load_robot(name, Path(folder))
                validate_records.append(bench_validate(name, robot, samples))
            print_validate(validate_records)
        adapter_records, startup = [], None
        if args.adapter:
            adapter_records = [bench_adapter(name, loaded.get(name) or load_robot(name, Path(folder)),
                                             args.terms_states or (50 if q else 500), repeat, args.seed, timed_runs)
                               for name in validate_robots]
            print_adapter(adapter_records)
        if args.startup:
            startup = bench_startup(repeat)
            print_startup(startup)
    print(f"\ntotal benchmark time {time.perf_counter() - start:.1f} s")
    results = {"mass_matrix": {r["robot"]: r for r in records},
               "exponent_dynval_batched": exponents.get("dynval batched"), "exponents": exponents,
               f"exponents_n_ge_{LARGE_N}": large,
               "validate": {r["robot"]: r for r in validate_records},
               "terms": {r["robot"]: r for r in terms_records}, **terms_exponents,
               "adapter": {r["robot"]: r for r in adapter_records}, "startup": startup}
    write_json(args.json, info, results)
    if args.plot:
        plot(records, args.plot)


def _installed(package: str) -> bool:
    try:
        importlib.metadata.version(package)
        return True
    except importlib.metadata.PackageNotFoundError:
        return False


if __name__ == "__main__":
    main()
