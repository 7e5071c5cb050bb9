"""The MuJoCo adapter per method against the raw MuJoCo calls it wraps, side by side in one run.

For each method of :class:`dynval.engines.mujoco.MujocoDynamics`, the adapter on a batch of N states (dynval's
coordinates in, dynval's out: what validate calls) against a Python loop of the bare MuJoCo calls the method
makes, on the same states converted to MuJoCo's coordinates before timing, each result written into one
preallocated array. The ratio adapter / raw is the adapter's overhead (conversions of q, the free joint's
T = diag(R, 1) and its rate term, mimic projection G, reordering, passive forces). A mimic robot's q̈ is
``solve(M, u - h)`` in the adapter (two loops and a solve) against MuJoCo's mj_forward on the full model: the
ratio there is the reduction's price, not overhead of one call.

    PYTHONPATH=src python benchmarks/bench_mujoco_adapter.py [--samples 1000] [--repeat 5] [--json out.json]
"""

import argparse
import time

import mujoco
import numpy as np

import dynval
from common import machine_info, write_json
from dynval.checks.validate import sample_states
from dynval.engines.mujoco import MujocoDynamics
from dynval.foundation.spatial import quaternion_to_matrix

ROBOTS = (("ur5", None), ("solo12", None), ("panda", None))


def mujoco_states(mj: MujocoDynamics, s):
    """(qpos, qvel, qacc, qfrc, rate) (N, nq_mj) / (N, nv_mj): the samples in MuJoCo's coordinates, written out
    here from the conventions (free joint: quaternion w x y z, linear velocity R v, acceleration R (a + w x v);
    mimic: x = G q + b); ``rate`` is the free joint's acceleration at zero dynval acceleration, (R (w x v), 0)."""
    m = mj.model
    joints = [j for j in range(m.njnt) if m.jnt_type[j] != mujoco.mjtJoint.mjJNT_FREE]
    qadr, dadr = m.jnt_qposadr[joints], m.jnt_dofadr[joints]
    N, base = len(s.q), 6 if mj.floating else 0
    qpos, qvel, qacc, qfrc, rate = np.zeros((N, m.nq)), *np.zeros((4, N, m.nv))
    if mj.floating:
        R = quaternion_to_matrix(s.q[:, 3:7])
        qpos[:, :3], qpos[:, 3], qpos[:, 4:7] = s.q[:, :3], s.q[:, 6], s.q[:, 3:6]
        for out, x in ((qvel, s.qd), (qacc, s.qdd), (qfrc, s.tau)):
            out[:, :3], out[:, 3:6] = np.einsum("nij,nj->ni", R, x[:, :3]), x[:, 3:6]
        rate[:, :3] = np.einsum("nij,nj->ni", R, np.cross(s.qd[:, 3:6], s.qd[:, :3]))
        qacc += rate
    qpos[:, qadr] = s.q[:, mj.nq - mj.nv + base:] @ mj.G.T + mj.offset
    for out, x in ((qvel, s.qd), (qacc, s.qdd), (qfrc, s.tau)):
        out[:, dadr] = x[:, base:] @ mj.G.T
    return qpos, qvel, qacc, qfrc, rate


def raw_loops(mj: MujocoDynamics, qpos, qvel, qacc, qfrc, rate) -> dict:
    """method -> a function that runs the bare MuJoCo calls of that method on every state."""
    m, d = mj.model, mujoco.MjData(mj.model)
    N, nv = len(qpos), m.nv
    arm = m.dof_armature

    def loop(calls, shape, vel=None, acc=None, applied=None):
        def run():
            out = np.empty((N,) + shape)
            d.qvel[:] = 0.0
            for k in range(N):
                d.qpos[:] = qpos[k]
                if vel is not None:
                    d.qvel[:] = vel[k]
                if acc is not None:
                    d.qacc[:] = acc[k]
                if applied is not None:
                    d.qfrc_applied[:] = applied[k]
                out[k] = calls(m, d, out[k])
            return out
        return run

    def kin(m, d, vel=True):
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        if vel:
            mujoco.mj_comVel(m, d)

    def M(m, d, row):
        kin(m, d, False)
        mujoco.mj_crb(m, d)
        mujoco.mj_fullM(m, d, row)
        return row

    def rne0(m, d, row):
        kin(m, d)
        mujoco.mj_rne(m, d, 0, row)
        return row

    def rne1(m, d, row):
        kin(m, d)
        mujoco.mj_rne(m, d, 1, row)
        return row + arm * d.qacc

    def forward(m, d, row):
        mujoco.mj_forward(m, d)
        return d.qacc

    def T(m, d, row):
        kin(m, d, False)
        mujoco.mj_crb(m, d)
        mujoco.mj_energyVel(m, d)
        return d.energy[1]

    def V(m, d, row):
        mujoco.mj_kinematics(m, d)
        mujoco.mj_energyPos(m, d)
        return d.energy[0]

    return {
        "mass_matrix": loop(M, (nv, nv)),
        "gravity": loop(rne0, (nv,)),
        "nonlinear_effects": loop(rne1, (nv,), qvel, rate) if mj.floating else loop(rne0, (nv,), qvel),
        "inverse_dynamics": loop(rne1, (nv,), qvel, qacc),
        "forward_dynamics": loop(forward, (nv,), qvel, applied=qfrc),
        "kinetic_energy": loop(T, (), qvel),
        "potential_energy": loop(V, ()),
    }


def adapter_calls(mj: MujocoDynamics, s) -> dict:
    return {
        "mass_matrix": lambda: mj.mass_matrix(s.q), "gravity": lambda: mj.gravity(s.q),
        "nonlinear_effects": lambda: mj.nonlinear_effects(s.q, s.qd),
        "inverse_dynamics": lambda: mj.inverse_dynamics(s.q, s.qd, s.qdd),
        "forward_dynamics": lambda: mj.forward_dynamics(s.q, s.qd, s.tau),
        "kinetic_energy": lambda: mj.kinetic_energy(s.q, s.qd), "potential_energy": lambda: mj.potential_energy(s.q),
    }


def side_by_side(raw, adapter, repeat: int) -> tuple[float, float]:
    """The fastest of ``repeat`` wall-clock timings of raw() and of adapter(), seconds, taken in turn (raw,
    adapter, raw, ...) so that both see the same load of a shared machine; the minimum is the least disturbed."""
    times = ([], [])
    for _ in range(repeat):
        for fn, out in zip((raw, adapter), times):
            t = time.perf_counter()
            fn()
            out.append(time.perf_counter() - t)
    return min(times[0]), min(times[1])


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=1000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--json")
    args = parser.parse_args(argv)
    info = machine_info("mujoco", "numpy", samples=args.samples, repeat=args.repeat)
    records = []
    print(f"{'robot':8} {'method':18} {'raw us/state':>13} {'adapter us/state':>17} {'ratio':>6}")
    for name, floating in ROBOTS:
        robot = dynval.load(name, floating_base=floating)
        mj = MujocoDynamics(robot)
        s = sample_states(robot, args.samples, seed=0)
        raw, ours = raw_loops(mj, *mujoco_states(mj, s)), adapter_calls(mj, s)
        for method in raw:
            r, a = side_by_side(raw[method], ours[method], args.repeat)  # the same states
            records.append({"robot": name, "method": method, "raw_s": r, "adapter_s": a, "ratio": a / r})
            print(f"{name:8} {method:18} {1e6 * r / args.samples:13.2f} {1e6 * a / args.samples:17.2f} "
                  f"{a / r:6.2f}")
    write_json(args.json, info, records)


if __name__ == "__main__":
    main()
