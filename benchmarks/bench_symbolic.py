"""Timing benchmark: symbolic derivation (dynval.symbolic) of the catalogue robots.

For each robot, ``dynval.engines.symbolic.derive`` runs the lecture's four steps in SymPy
(dynval's derivation cache is cleared before every run, so each run derives from
scratch; SymPy itself is imported once, untimed, before). The table gives the first
run (SymPy's own internal caches cold, as in a fresh process) and the best of
``--repeat`` runs (``time.perf_counter``), the issue's budget (Pelican under 2 s, the
3-DOF arms under 30 s; checked on the first run, reported, never asserted), the size of the
result (SymPy operation count of M, C, g), and the lambdified model's cross-check:
``dynval.validate`` with ``SymbolicDynamics`` as the engine against Pinocchio (seed 0,
``--samples`` states), its verdict and largest relative error over M, C qd, g, h, tau,
qdd, T, V. Models over 4 DOF are shown refused.

Run from the repository root (``dynval`` installed, or else taken from ``src/``)::

    python benchmarks/bench_symbolic.py
    python benchmarks/bench_symbolic.py --robots pelican anthropomorphic3 --repeat 5 --json out.json
"""

import argparse
import time

from common import dynval, machine_info, write_json

ROBOTS = ["lecture_example1", "spring_mass_damper", "pendulum", "pelican", "cartesian3", "anthropomorphic3", "scara",
          "puma560", "branching_tree"]
#: the issue's cost bounds, in s (dynval issue 5)
BUDGET = {"pelican": 2.0, "anthropomorphic3": 30.0, "cartesian3": 30.0}
COMPARED = ("M", "C qd", "g", "h", "tau", "qdd", "T", "V")


def time_derivation(name, repeat):
    """Best wall-clock time of a fresh derivation of catalogue robot ``name``.

    Parameters
    ----------
    name : str
        Catalogue name.
    repeat : int
        Timed runs (the derivation cache is cleared before each).

    Returns
    -------
    tuple
        (list of the run times in s, the EquationsOfMotion of the last run), or
        (None, error text) for a model symbolic derivation refuses.
    """
    from dynval.engines import symbolic
    from dynval.errors import DynvalError

    times, eom = [], None
    for _ in range(repeat):
        symbolic.cache_clear()
        start = time.perf_counter()
        try:
            eom = symbolic.derive(name)
        except DynvalError as e:
            return None, str(e)
        times.append(time.perf_counter() - start)
    return times, eom


def bench_robot(name, repeat, samples):
    """Derive, measure and cross-check one robot; returns a record (dict)."""
    import sympy

    from dynval.checks.validate import validate
    from dynval.engines import symbolic

    times, eom = time_derivation(name, repeat)
    rec = {"robot": name}
    if times is None:
        rec["refused"] = eom
        return rec
    robot = dynval.load(name)
    ops = sum(sympy.count_ops(e) for m in (eom.M, eom.C, eom.g) for e in m)
    start = time.perf_counter()
    report = validate(robot, samples=samples, seed=0, candidate=symbolic.SymbolicDynamics(eom))
    worst = max((report.check(q) for q in COMPARED), key=lambda c: c.max_rel)
    rec.update(n=eom.n, first_s=times[0], best_s=min(times), budget_s=BUDGET.get(name), ops=ops, passed=report.passed,
               worst_rel=worst.max_rel, worst_quantity=worst.quantity, validate_s=time.perf_counter() - start)
    return rec


def print_table(records):
    """Print ``records`` (from :func:`bench_robot`)."""
    head = (f"{'robot':<18}{'n':>3}{'first (s)':>11}{'best (s)':>10}{'budget':>10}{'ops M,C,g':>11}"
            f"{'validate':>10}{'worst rel err':>15}  {'(quantity)':<12}")
    print(head)
    print("-" * len(head))
    for r in records:
        if "refused" in r:
            print(f"{r['robot']:<18}  refused: {r['refused']}")
            continue
        budget = "" if r["budget_s"] is None else (
            f"< {r['budget_s']:g}s ok" if r["first_s"] < r["budget_s"] else "OVER")
        print(f"{r['robot']:<18}{r['n']:>3}{r['first_s']:>11.3f}{r['best_s']:>10.3f}{budget:>10}{r['ops']:>11}"
              f"{'PASS' if r['passed'] else 'FAIL':>10}{r['worst_rel']:>15.1e}  ({r['worst_quantity']})")


def main(argv=None):
    """Parse the command line, run the benchmark, print the table, optionally save JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", nargs="+", default=ROBOTS)
    parser.add_argument("--repeat", type=int, default=3, help="timed derivations per robot, best kept")
    parser.add_argument("--samples", type=int, default=1000, help="states of the validate cross-check")
    parser.add_argument("--json", metavar="FILE", help="also write machine info and records to FILE")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    import sympy  # noqa: F401  (imported once, untimed by the derivations)

    sympy_import = time.perf_counter() - start
    info = machine_info("sympy", "pin", **{"sympy import (s)": round(sympy_import, 3), "repeat": args.repeat,
                                           "samples": args.samples})
    start = time.perf_counter()
    records = [bench_robot(name, args.repeat, args.samples) for name in args.robots]
    print_table(records)
    print(f"\nfirst = first derivation in this process, best = best of {args.repeat}; "
          f"total benchmark time {time.perf_counter() - start:.1f} s")
    write_json(args.json, info, records)


if __name__ == "__main__":
    main()
