"""Cold start: what a new user, or a fresh CI runner, waits for before dynval's first answer.

Each figure is the wall-clock time of a fresh process with every cache dynval keeps empty (a new
DYNVAL_CACHE_DIR, NUMBA_CACHE_DIR and XDG_CACHE_HOME each time, unless said otherwise):

- ``import dynval`` (median of 3);
- the first ``dynval check pelican``, then a second one on the caches the first left (warm);
- the first ``dynval check --all``;
- the first ``pytest --dynval ROBOT.urdf`` on a 7-DOF arm (panda's URDF from example-robot-data, written
  to a temporary directory with a one-line test file beside it);
- the compile of the Lagrangian core, which no check above waits for: ``DYNVAL_CORE=compiled dynval check
  pelican`` on empty caches, minus the first check's time (what a large sweep pays once per machine); beside
  it its CPU time (the process's and its children's, minus a check's), the load average before it, and whether
  the compile ran in two processes (energy_core in a child meanwhile: a second processor was free).

``--venv`` first creates a fresh virtual environment and installs this checkout into it
(``pip install ".[test]"``), so that nothing the development environment holds (compiled caches, bytecode)
helps; without it the current interpreter runs the commands. The targets are issue 21's: first check
<= 3 s, first ``--all`` <= 8 s, first plugin run <= 6 s, warm check <= 1 s, import <= 0.3 s, compile <= 10 s.

Run: ``python benchmarks/cold_start.py --venv --json cold_start.json``.
"""

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common import machine_info, write_json

ROOT = Path(__file__).resolve().parents[1]
#: issue 21's targets, s
TARGETS = {"import_dynval_s": 0.3, "check_pelican_first_s": 3.0, "check_pelican_warm_s": 1.0,
           "check_all_first_s": 8.0, "pytest_plugin_7dof_first_s": 6.0, "compile_core_s": 10.0}
LABELS = {"import_dynval_s": "python -c 'import dynval'", "check_pelican_first_s": "dynval check pelican, first",
          "check_pelican_warm_s": "dynval check pelican, warm (second)",
          "check_all_first_s": "dynval check --all, first",
          "pytest_plugin_7dof_first_s": "pytest --dynval panda.urdf (7-DOF arm), first",
          "compile_core_s": "the core's compile (DYNVAL_CORE=compiled, minus a check)"}


def fresh_venv(where: Path) -> str:
    """A new virtual environment under ``where`` with this checkout installed (and its test extra); its python."""
    subprocess.run([sys.executable, "-m", "venv", str(where)], check=True)
    python = str(where / "bin" / "python")
    subprocess.run([python, "-m", "pip", "install", "--quiet", "--upgrade", "pip"], check=True)
    subprocess.run([python, "-m", "pip", "install", "--quiet", f"{ROOT}[test]"], check=True)
    return python


def empty_caches(base: Path) -> dict:
    """An environment whose every cache directory is new and empty, under ``base``."""
    base.mkdir(parents=True)
    env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "DYNVAL_"))}
    env.update(DYNVAL_CACHE_DIR=str(base / "dynval"), NUMBA_CACHE_DIR=str(base / "numba"),
               XDG_CACHE_HOME=str(base / "xdg"), PYTHONDONTWRITEBYTECODE="1")
    return env


def timed(cmd, env, cwd=None) -> tuple[float, float, str]:
    """(wall-clock seconds, CPU seconds of the process and of the children it waited for, stderr) of one run of
    ``cmd`` (which must succeed)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    out = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True)
    elapsed = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if out.returncode != 0:
        tail = out.stdout[-2000:] + out.stderr[-2000:]
        raise SystemExit(f"{' '.join(map(str, cmd))} exited {out.returncode}:\n{tail}")
    cpu = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
    return elapsed, cpu, out.stderr


def seconds(cmd, env, cwd=None) -> float:
    """Wall-clock seconds of one run of ``cmd`` (which must succeed)."""
    return timed(cmd, env, cwd)[0]


def measure(python: str, work: Path) -> dict:
    dynval = [python, "-m", "dynval"]
    fresh = iter(range(100))

    def env():
        return empty_caches(work / f"caches-{next(fresh)}")

    rec = {"import_dynval_s": statistics.median(seconds([python, "-c", "import dynval"], env()) for _ in range(3))}
    pelican = env()
    rec["check_pelican_first_s"] = seconds(dynval + ["check", "pelican"], pelican)
    rec["check_pelican_warm_s"] = seconds(dynval + ["check", "pelican"], pelican)
    rec["check_all_first_s"] = seconds(dynval + ["check", "--all"], env())
    project = work / "arm"
    project.mkdir()
    urdf = subprocess.run([python, "-c", "import dynval; print(dynval.load('panda').urdf_path)"], env=env(),
                          capture_output=True, text=True, check=True).stdout.strip()
    (project / "panda.urdf").write_text(Path(urdf).read_text())
    rec["pytest_plugin_7dof_first_s"] = seconds([python, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                                                 "--dynval", "panda.urdf"], env(), cwd=project)
    check_cpu = timed(dynval + ["check", "pelican"], env())[1]
    compiled = {**env(), "DYNVAL_CORE": "compiled"}
    rec["load_average_before_compile"] = os.getloadavg()[0]
    wall, cpu, err = timed(dynval + ["check", "pelican"], compiled)
    rec["compile_core_s"] = wall - rec["check_pelican_first_s"]
    rec["compile_core_cpu_s"] = cpu - check_cpu  # both processes' when energy_core compiles in a child meanwhile
    rec["compile_in_parallel"] = "compiling the Lagrangian core (about 10 s" in err
    return rec


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--venv", action="store_true", help="install this checkout into a fresh venv first")
    parser.add_argument("--json", metavar="FILE", help="write the machine record and the figures to FILE")
    args = parser.parse_args()
    info = machine_info("pin", "numba", "numpy", fresh_venv=args.venv)
    with tempfile.TemporaryDirectory(prefix="dynval_cold_start_") as tmp:
        work = Path(tmp)
        python = fresh_venv(work / "venv") if args.venv else sys.executable
        rec = measure(python, work)
    print("cold start, fresh processes, every cache empty:")
    for key, value in rec.items():
        if key not in TARGETS:  # the compile's CPU time, the load before it, whether in two processes
            print(f"  {key:<58}{str(value) if isinstance(value, bool) else f'{value:.2f}':>7}")
            continue
        verdict = "meets" if value <= TARGETS[key] else "MISSES"
        print(f"  {LABELS[key]:<58}{value:>7.2f} s   target <= {TARGETS[key]:g} s: {verdict}")
    write_json(args.json, info, [rec])


if __name__ == "__main__":
    main()
