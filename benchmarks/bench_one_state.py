"""One state per call: the cost of a simulation's or a recording's right-hand side, side by side in one run.

``dynval simulate``, ``dynval step`` and ``dynval record`` call an engine's forward dynamics on one state at a
time, tens of thousands of times (solve_ivp's DOP853, record's RK4 at 1 kHz): there, what an engine's method costs
beyond the dynamics it wraps is the whole difference. For each robot, µs per call (the fastest of ``--repeat``
loops over ``--states`` seeded states, one thread, garbage collector off) of:

- ``pin.aba``: the bare Pinocchio call on states converted to Pinocchio's coordinates before timing (for a mimic
  robot, which pin 4.1's ABA refuses, ``solve(crba, tau - nle)``, as the adapter does);
- ``pinocchio``: ``robot.pinocchio.forward_dynamics(q, qd, tau)``, dynval's coordinates in and out;
- ``lagrangian numpy`` and ``lagrangian compiled``: ``robot.lagrangian.forward_dynamics`` with each execution of
  the Lagrangian core (``DYNVAL_CORE``; the compiled one loaded or compiled before timing);

and the adapter's overhead, pinocchio / pin.aba. Run from the repository root::

    python benchmarks/bench_one_state.py [--robots pelican ur5 panda talos] [--json FILE]
"""

import argparse
import gc
import os
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy is imported: one thread, as the other benchmarks

import pinocchio as pin  # noqa: E402

import dynval  # noqa: E402
from common import machine_info, write_json  # noqa: E402
from dynval.checks.validate import sample_states  # noqa: E402
from dynval.engines.pinocchio.calls import crba_forward_dynamics  # noqa: E402

ROBOTS = ("pelican", "ur5", "panda", "talos")


def fastest(run, calls: int, repeat: int) -> float:
    """µs per call of ``run()`` (which makes ``calls`` calls), the fastest of ``repeat`` runs."""
    best = float("inf")
    for _ in range(repeat):
        gc.disable()
        try:
            start = time.perf_counter()
            run()
            best = min(best, time.perf_counter() - start)
        finally:
            gc.enable()
    return best / calls * 1e6


def bench_robot(name: str, states: int, repeat: int, seed: int) -> dict:
    robot = dynval.load(name)
    s = sample_states(robot, states, seed)
    rows = list(zip(s.q, s.qd, s.tau))
    adapter, lagrangian = robot.pinocchio, robot.lagrangian
    raw_fn = crba_forward_dynamics if adapter.unmimicked is not None else pin.aba
    raw_rows = [(adapter._to_q(q), adapter._to_v(qd), adapter._to_v(tau - adapter.passive_forces(q, qd)))
                for q, qd, tau in rows]

    def raw():
        for q, v, u in raw_rows:
            raw_fn(adapter.model, adapter.data, q, v, u)

    def engine(dyn):
        def run():
            for q, qd, tau in rows:
                dyn.forward_dynamics(q, qd, tau)
        return run

    rec = {"robot": name, "nv": robot.nv, "states": states, "us_per_call": {}}
    rec["us_per_call"]["pin.aba"] = fastest(raw, states, repeat)
    rec["us_per_call"]["pinocchio"] = fastest(engine(adapter), states, repeat)
    for core in ("numpy", "compiled"):
        os.environ["DYNVAL_CORE"] = core
        engine(lagrangian)()  # warm-up (a compile, if the cache has none, happens here)
        rec["us_per_call"][f"lagrangian {core}"] = fastest(engine(lagrangian), states, repeat)
    os.environ.pop("DYNVAL_CORE")
    rec["adapter_over_raw"] = rec["us_per_call"]["pinocchio"] / rec["us_per_call"]["pin.aba"]
    return rec


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", nargs="+", default=list(ROBOTS))
    parser.add_argument("--states", type=int, default=300)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json")
    args = parser.parse_args(argv)
    info = machine_info("pin", "numpy", "numba", states=args.states, repeat=args.repeat, seed=args.seed)
    records = [bench_robot(name, args.states, args.repeat, args.seed) for name in args.robots]
    columns = list(records[0]["us_per_call"]) if records else []
    print(f"forward dynamics of one state per call, us (fastest of {args.repeat} loops over {args.states} states)")
    print(f"  {'robot':<9}{'nv':>4}" + "".join(f"{c:>20}" for c in columns) + f"{'pinocchio / pin.aba':>22}")
    for r in records:
        print(f"  {r['robot']:<9}{r['nv']:>4}" + "".join(f"{r['us_per_call'][c]:>20.1f}" for c in columns)
              + f"{r['adapter_over_raw']:>22.2f}")
    write_json(args.json, info, records)


if __name__ == "__main__":
    main()
