"""Timing benchmark: Pinocchio adapter versus dynval's Euler-Lagrange engine, in both executions of its core.

For each robot, the Pinocchio adapter (``robot.pinocchio``) and the Lagrangian engine (``robot.lagrangian``)
with its core in numpy (``DYNVAL_CORE=numpy``, what a check computes with until a compile would pay) and
compiled (``DYNVAL_CORE=compiled``) evaluate mass_matrix, coriolis_matrix, gravity, inverse_dynamics,
forward_dynamics and ``terms`` (every quantity validate compares, in one call) on the same inputs
(``numpy.random.default_rng(0)`` per robot; q, qd, qdd, tau uniform in [-1, 1]), in two modes: *batch*, one
call with all N configurations (N, n), and *single*, a Python loop of (n,) calls over the first ``--single``
configurations. Each time is the best of ``--repeat`` runs (``time.perf_counter``, one untimed warm-up first;
loading the robots is not timed) divided by the number of configurations. The table gives µs per
configuration and each Lagrangian execution / pinocchio; for ``terms`` in a batch it also gives the estimate
:func:`dynval.engines.lagrange.core_choice.numpy_seconds` makes of the numpy time (the rule that picks the execution
charges that estimate) against the measured one.

Run from the repository root (``dynval`` installed, or else taken from ``src/``)::

    python benchmarks/bench_dynamics.py
    python benchmarks/bench_dynamics.py --robots ur5 panda --batch 200 --json out.json
"""

import argparse
import os
import time

import numpy as np

from common import dynval, machine_info, write_json
from dynval.engines.lagrange import core_choice

OPERATIONS = {"mass_matrix": ("q",), "coriolis_matrix": ("q", "qd"), "gravity": ("q",),  # name: arguments
              "inverse_dynamics": ("q", "qd", "qdd"), "forward_dynamics": ("q", "qd", "tau"),
              "terms": ("q", "qd", "qdd", "tau")}
#: column -> (engine attribute, DYNVAL_CORE while it runs)
ENGINES = {"pinocchio": ("pinocchio", None), "numpy": ("lagrangian", "numpy"), "compiled": ("lagrangian", "compiled")}


def _timed(setting, repeat, fn):
    """best_time of fn with DYNVAL_CORE set to ``setting`` (None: unset) while it runs."""
    saved = os.environ.pop("DYNVAL_CORE", None)
    if setting:
        os.environ["DYNVAL_CORE"] = setting
    try:
        return best_time(fn, repeat)
    finally:
        os.environ.pop("DYNVAL_CORE", None)
        if saved is not None:
            os.environ["DYNVAL_CORE"] = saved


def best_time(fn, repeat):
    """Best wall-clock time of ``fn()`` over ``repeat`` runs, after one warm-up call.

    Parameters
    ----------
    fn : callable
        Function of no arguments to time.
    repeat : int
        Number of timed runs.

    Returns
    -------
    float
        Smallest elapsed time, in seconds.
    """
    fn()
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def bench_robot(name, n_batch, n_single, repeat):
    """Time every operation of both engines for one robot.

    Parameters
    ----------
    name : str
        Catalogue name or URDF path given to :func:`dynval.load`.
    n_batch, n_single : int
        Configurations in the batched call and in the single-call loop.
    repeat : int
        Timed runs per measurement (best kept).

    Returns
    -------
    list of dict
        One record per (operation, mode) with times in µs per configuration.
    """
    robot = dynval.load(name)
    rng = np.random.default_rng(0)
    inputs = {k: rng.uniform(-1.0, 1.0, (n_batch, robot.nq)) for k in ("q", "qd", "qdd", "tau")}
    records = []
    for op, keys in OPERATIONS.items():
        args = [inputs[k] for k in keys]
        for mode, count in (("batch", n_batch), ("single", min(n_single, n_batch))):
            rec = {"robot": name, "n": robot.nq, "operation": op, "mode": mode, "count": count}
            for column, (engine, setting) in ENGINES.items():
                method = getattr(getattr(robot, engine), op)
                if mode == "batch":
                    fn = lambda method=method, args=args: method(*args)  # noqa: E731
                else:
                    one = (lambda a, i: a[i:i + 1]) if op == "terms" else (lambda a, i: a[i])  # terms: (1, n)
                    fn = lambda method=method, args=args, count=count, one=one: [  # noqa: E731
                        method(*(one(a, i) for a in args)) for i in range(count)
                    ]
                rec[column] = _timed(setting, repeat, fn) / count * 1e6
            rec["numpy_ratio"] = rec["numpy"] / rec["pinocchio"]
            rec["compiled_ratio"] = rec["compiled"] / rec["pinocchio"]
            if op == "terms":
                rec["numpy_estimate"] = core_choice.numpy_seconds(robot.lagrangian.tables, count, True) / count * 1e6
            records.append(rec)
    return records


def print_table(records):
    """Print ``records`` (from :func:`bench_robot`): engines side by side, batch then single."""
    by_key = {(r["robot"], r["operation"], r["mode"]): r for r in records}
    head = f"{'robot':<12}{'n':>3}  {'operation':<18}"
    sub = "".join(f"{'pin':>9}{'numpy':>9}{'compiled':>9}{'ratios':>12}" for _ in ("batch", "single"))
    print(f"{'':<35}{'batch (µs/config)':^39}{'single (µs/call)':^39}")
    print(head + sub + "   numpy estimate")
    print("-" * len(head + sub + "   numpy estimate"))
    for b in (r for r in records if r["mode"] == "batch"):
        line = f"{b['robot']:<12}{b['n']:>3}  {b['operation']:<18}"
        for r in (b, by_key[b["robot"], b["operation"], "single"]):
            ratios = f"{r['numpy_ratio']:.2f}/{r['compiled_ratio']:.2f}"
            line += f"{r['pinocchio']:>9.1f}{r['numpy']:>9.1f}{r['compiled']:>9.1f}{ratios:>12}"
        if "numpy_estimate" in b:
            line += f"   {b['numpy_estimate']:.1f} ({b['numpy_estimate'] / b['numpy']:.2f}x)"
        print(line)


def main(argv=None):
    """Parse the command line, run the benchmark, print the table, optionally save JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", nargs="+", default=["pelican", "puma560", "ur5", "panda"])
    parser.add_argument("--batch", type=int, default=1000, help="configurations in the batched call")
    parser.add_argument("--single", type=int, default=50, help="configurations in the single-call loop")
    parser.add_argument("--repeat", type=int, default=5, help="timed runs, best kept")
    parser.add_argument("--json", metavar="FILE", help="also write machine info and records to FILE")
    args = parser.parse_args(argv)
    info = machine_info("numpy", "pin", **{k: getattr(args, k) for k in ("batch", "single", "repeat")})
    start = time.perf_counter()
    records = [rec for name in args.robots for rec in bench_robot(name, args.batch, args.single, args.repeat)]
    print_table(records)
    print(f"\nratios = numpy / pinocchio and compiled / pinocchio; numpy estimate: core_choice's, µs/config "
          f"(estimate / measured); total benchmark time {time.perf_counter() - start:.1f} s")
    write_json(args.json, info, records)


if __name__ == "__main__":
    main()
