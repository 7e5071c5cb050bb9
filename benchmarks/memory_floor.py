"""What a fresh (N, nv, nv) result costs before any dynamics: the memory floor under every M(q) method.

Every method of ``bench_mass_matrix.py`` returns a new (N, nv, nv) array, as dynval's methods do. For
N = 10⁴ that is 2.9 MB (ur5) to 115 MB (talos with its free-flyer), more than the caches hold, so the
operating system hands out fresh pages (numpy asks for huge pages beyond 4 MB) and zeroes them, and every
entry written travels to memory. This script times, side by side in one process (round robin, the
fastest of ``--repeat`` runs, one thread, as ``bench_mass_matrix.py``):

- ``zeroed pages``: ``np.zeros((N, nv, nv))`` and one write per 2 MiB, so that every page is handed out
  and zeroed by the kernel, nothing more;
- ``zeroed + filled``: the same array with every entry written once (``fill``);
- ``written (out=)``: every entry of one array allocated once, before timing, written once (``fill``): the
  write-only floor of a method that writes into a caller's array;
- ``pin.crba loop``, ``dynval batched`` (a fresh M) and ``dynval batched out=`` (M into a caller's array): the
  methods of the main benchmark (same setup functions);

and prints µs per configuration with each method's time beyond the zeroed pages, and the ratios that target 3
of issue 21 names: a fresh M to the ``zeroed + filled`` floor (a fresh array written once), M with ``out=`` to
the write-only floor. Run from the repository
root::

    python benchmarks/memory_floor.py [--robots ur5 panda talos-fixed talos] [--json FILE]
"""

import argparse
import tempfile
from pathlib import Path

# first: it fixes the BLAS and OpenMP threads to 1 before numpy is imported
from bench_mass_matrix import (load_robot, setup_dynval_batched, setup_dynval_out, setup_pin_crba,  # isort: skip
                               timed_runs)

import numpy as np  # noqa: E402

from common import machine_info, write_json  # noqa: E402
from dynval.checks.validate import sample_states  # noqa: E402

#: doubles per 2 MiB: one write each hands out (and zeroes) every page of the array
HUGE_PAGE = 2**21 // 8


def methods(robot, Q):
    """name -> run() for one robot's batch Q (N, nq)."""
    N, nv = len(Q), robot.nv

    def zeroed():
        out = np.zeros((N, nv, nv))
        out.reshape(-1)[::HUGE_PAGE] = 1.0
        return out

    def filled():
        out = np.zeros((N, nv, nv))
        out.fill(1.0)
        return out

    kept = np.empty((N, nv, nv))

    def written():
        kept.fill(1.0)
        return kept

    return {"zeroed pages": zeroed, "zeroed + filled": filled, "written (out=)": written,
            "pin.crba loop": setup_pin_crba(robot, Q)[0], "dynval batched": setup_dynval_batched(robot, Q)[0],
            "dynval batched out=": setup_dynval_out(robot, Q)[0]}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", nargs="+", default=["ur5", "panda", "talos-fixed", "talos"])
    parser.add_argument("--samples", type=int, default=10_000)
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--json", help="write the records to this file")
    args = parser.parse_args(argv)
    info = machine_info("numpy", "pin", "numba", samples=args.samples, repeat=args.repeat)
    records = []
    print(f"{'robot':12s} {'nv':>3s} {'KiB/config':>10s}  µs per configuration (beyond the zeroed pages)")
    with tempfile.TemporaryDirectory() as folder:
        for name in args.robots:
            robot = load_robot(name, Path(folder))
            Q = sample_states(robot, args.samples, 0).q[:args.samples]
            runs = methods(robot, Q)
            for run in runs.values():
                run()  # compile, warm the caches
            times = {k: [] for k in runs}
            for _ in range(args.repeat):
                for k, run in runs.items():
                    times[k] += timed_runs(run, 1)
            us = {k: min(v) / args.samples * 1e6 for k, v in times.items()}
            floor = us["zeroed pages"]
            ratios = {"fresh_to_zeroed_filled": us["dynval batched"] / us["zeroed + filled"],
                      "out_to_written": us["dynval batched out="] / us["written (out=)"]}
            record = {"robot": name, "nv": robot.nv, "kib_per_config": robot.nv**2 * 8 / 1024,
                      "us_per_config": us, "beyond_zeroed_pages": {k: v - floor for k, v in us.items()},
                      "ratio_to_floor": ratios}
            records.append(record)
            print(f"{name:12s} {robot.nv:3d} {record['kib_per_config']:10.2f}  "
                  + "  ".join(f"{k} {v:.3f} ({v - floor:+.3f})" for k, v in us.items())
                  + f"  | fresh / (zeroed + filled) {ratios['fresh_to_zeroed_filled']:.2f}, out= / written "
                    f"{ratios['out_to_written']:.2f}", flush=True)
    write_json(args.json, info, records)


if __name__ == "__main__":
    main()
