"""Fuzzing the command line: random subcommands, options and values, and URDFs whose numbers are replaced by
hostile ones (+-1e308, subnormals, 1e-300, huge exponents that read as inf or 0). Every run must end with exit
code 0, 1 or 2, never a traceback, within a time bound and a memory bound.

Each case is drawn by its own seeded generator (``random.Random(case)``), uniformly over the commands, options and
values (hypothesis's draws lean to the simplest options, which never reached a hostile value), so that case 17 is
``-k "fuzz_cli[17]"`` on any machine. ``DYNVAL_FUZZ_EXAMPLES`` (as for tests/test_fuzz.py) / 4 sets the number
of cases (default 75); marked slow.
"""

import os
import random
import re
import resource

import pytest

from dynval.app.cli import main
from dynval.model import catalogue
from references import time_limit

CASES = max(20, int(os.environ.get("DYNVAL_FUZZ_EXAMPLES", "300")) // 4)
#: each run's wall-time bound (s): the slowest legitimate run drawn here (a 5 s simulation of a 2-DOF arm with its
#: figure, or a check of 1000 samples with a figure) takes a few seconds; anything accepted that runs away trips it
SECONDS = 90
#: the process's peak resident memory bound (bytes): the suite itself peaks near 1 GiB; a run that grows with a
#: hostile --samples, --t-end or point count trips it
PEAK_BYTES = 4 << 30

NUMBERS = ["0", "-0", "1", "-1", "0.5", "3", "1e308", "-1e308", "1.7976931348623157e308", "1e-308", "5e-324",
           "-5e-324", "1e-300", "1e300", "1e99999", "-1e99999", "1e-99999", "nan", "inf", "-inf", "abc", "",
           "3000000000", "9223372036854775808", "1e5", "1e10", "-1e10", "0x10"]
#: the integer options' values (--samples, --seed, --points): what argparse reads as an int, and a few it does not
INTEGERS = ["0", "-1", "1", "2", "5", "40", "3000000000", "9223372036854775808", "1e3", "abc"]
ROBOTS = ["pendulum", "pelican", "spring_mass_damper", "{urdf}"]
OPTIONS = {  # option: its arity (a count of numbers), "int", "kv" (--set), a file name (an output), or choices
    "check": {"--samples": "int", "--seed": "int", "--set": "kv", "--floating-base": 0, "-q": 0, "--json": "out.json",
              "--plot": "out.png", "--markdown": "out.md"},
    "lint": {"--json": "out.json", "--floating-base": 0, "--ignore": ["triangle-inequality", "x"]},
    "step": {"--t-end": 1, "--q0": 2, "--points": "int", "--amplitude": 1, "--set": "kv",
             "--engine": ["pinocchio", "banana"]},
    "simulate": {"--t-end": 1, "--q0": 2, "--points": "int", "--qd0": 2, "--tau": 2, "--set": "kv", "--csv": "out.csv"},
    "equations": {"--set": "kv", "--latex": 0},
    "params": {"--samples": "int", "--seed": "int", "--floating-base": 0},
    "show": {"--set": "kv"},
    "compare": {"--samples": "int", "--seed": "int", "--set-a": "kv", "--set-b": "kv", "--position": 1, "--angle": 1,
                "--rtol": 1, "--json": "out.json", "--plot": "out.png", "--floating-base": 0},
    "excite": {"--duration": 1, "--harmonics": "int", "--period": 1, "--seed": "int", "--max-acceleration": 1,
               "--rate": 1, "--evaluations": "int", "--set": "kv", "-o": "out.csv"},
    "record": {"--rate": 1, "--internal-rate": 1, "--torque-noise": 1, "--encoder-bits": "int", "--friction": "pair",
               "--seed": "int", "--engine": ["pinocchio", "mujoco", "banana"], "--set": "kv", "-o": "out.csv"},
    "identify": {"--cutoff": 1, "--decimate": "int", "--no-friction": 0, "--offsets": 0, "--armature": 0,
                 "--alpha": 1, "--json": "out.json", "--plot": "out.png", "--write-urdf": "out.urdf"},
}
#: the file each command reads after its robot: an excitation (record) and its recording (identify) of pelican,
#: written once per module (:func:`logs`)
INPUT_FILE = {"record": "{traj}", "identify": "{log}"}


def hostile_urdf(rng: random.Random) -> str:
    """pelican's URDF with one to three numbers (mass, inertia, origin, axis, limit, ...) replaced by a hostile
    one."""
    text = catalogue.get("pelican").render()
    for _ in range(rng.randint(1, 3)):
        m = rng.choice(list(re.finditer(r'(\w+)="(-?[0-9][0-9.e+-]*(?: -?[0-9][0-9.e+-]*)*)"', text)))
        parts = m.group(2).split()
        parts[rng.randrange(len(parts))] = rng.choice(NUMBERS)
        text = text.replace(m.group(0), f'{m.group(1)}="{" ".join(parts)}"', 1)
    return text


def command_line(case: int) -> tuple[list[str], str]:
    """Case ``case``'s argv (``{urdf}`` and ``{out}`` placeholders) and its hostile URDF's text."""
    rng = random.Random(case)
    cmd = rng.choice(sorted(OPTIONS))
    two_dof = ["pelican", "{urdf}"]
    target = rng.choice({"step": two_dof, "simulate": two_dof, "equations": ["pendulum", "pelican"]}.get(cmd, ROBOTS))
    target = rng.choice(two_dof) if cmd in ("excite", "record", "identify") else target
    argv = [cmd, target] + (["pendulum"] if cmd in ("check", "lint") and rng.random() < 0.3 else [])
    argv += [rng.choice(ROBOTS)] if cmd == "compare" else [INPUT_FILE[cmd]] if cmd in INPUT_FILE else []
    for option in rng.sample(sorted(OPTIONS[cmd]), rng.randint(0, min(3, len(OPTIONS[cmd])))):
        kind = OPTIONS[cmd][option]
        argv.append(option)
        if kind == "kv":
            argv.append(rng.choice(["m1", "m2", "l1", "g", "I2", "b1", "nope"]) + "=" + rng.choice(NUMBERS))
        elif kind == "int":
            argv.append(rng.choice(INTEGERS))
        elif kind == "pair":
            argv.append(f"{rng.choice(NUMBERS)},{rng.choice(NUMBERS)}")
        elif isinstance(kind, list):
            argv.append(rng.choice(kind))
        elif isinstance(kind, str):
            argv.append("{out}/" + kind)
        else:
            argv += [rng.choice(NUMBERS) for _ in range(kind)]
    return argv, hostile_urdf(rng)


def _cases():
    """Every case; those that simulate (step, simulate: the "auto" rule may give them the compiled core) marked
    ``compiled_core`` (tests/conftest.py)."""
    simulates = ("step", "simulate", "record")
    return [pytest.param(case, marks=pytest.mark.compiled_core) if command_line(case)[0][0] in simulates else case
            for case in range(CASES)]


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    """(excitation CSV, its recording CSV) of pelican: 4 s at 100 Hz, recorded at 200 Hz."""
    folder = tmp_path_factory.mktemp("fuzz_logs")
    traj, log = folder / "traj.csv", folder / "log.csv"
    assert main(["excite", "pelican", "--duration", "4", "--rate", "100", "--evaluations", "0", "-o", str(traj)]) == 0
    assert main(["record", "pelican", str(traj), "--rate", "200", "-o", str(log)]) == 0
    return traj, log


@pytest.mark.slow
@pytest.mark.parametrize("case", _cases())
def test_fuzz_cli(case, tmp_path, capsys, logs):
    argv, text = command_line(case)
    (tmp_path / "hostile.urdf").write_text(text)
    argv = [a.replace("{urdf}", str(tmp_path / "hostile.urdf")).replace("{out}", str(tmp_path))
            .replace("{traj}", str(logs[0])).replace("{log}", str(logs[1])) for a in argv]
    with time_limit(SECONDS):
        try:
            code = main(argv)
        except SystemExit as e:  # argparse: usage errors exit 2
            code = e.code
    out, err = capsys.readouterr()
    assert code in (0, 1, 2), (argv, code, err)
    assert "Traceback" not in err + out and "internal error" not in err, (argv, err)
    assert all(line.startswith(("dynval", "  ", "[")) or not line.strip() for line in err.splitlines()), (argv, err)
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 < PEAK_BYTES, argv
