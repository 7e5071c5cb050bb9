"""The compiled functions' disk cache never ends a run (issue 20, item 5; issue 21, target 2), and no input layout
compiles the core twice.

numba writes a cache entry as an index (.nbi) and a data file (.nbc) and reads them unchecked: a truncated or
garbled file ended every run in a traceback (UnpicklingError, EOFError, OverflowError) or killed the process
(SIGILL, SIGSEGV, an LLVM abort: a byte-flipped .nbc), and no writable cache directory at all ended it in
numba's "no locator available". dynval.engines.lagrange.jit_cache gives each compiled function a checked cache
(a SHA-256 per file) in dynval's cache directory (DYNVAL_CACHE_DIR; NUMBA_CACHE_DIR when set): a damaged file is
removed with one ``dynval: note:`` line naming it and the function is compiled again; fills are locked, so that
concurrent first runs agree and leave one entry; a process killed mid-fill leaves nothing the next run trips on;
a read-only cache directory falls back to a temporary one, with one note; without any cache directory the
functions compile for the run, with one note.

The fast tests run sincos.cos_sin_array, a small compiled function (about 2 s to compile) cached by the same
code as the core, in subprocesses whose cache is a temporary DYNVAL_CACHE_DIR or NUMBA_CACHE_DIR, never the user's.
Its values are held to libm's cos and sin (1 ulp) and to a clean compile's bit for bit. The tests that run the
core itself compile it (a minute or more) and are marked slow.
"""

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numba
import numpy as np
import pytest

import dynval
from dynval.engines.lagrange import composite
from dynval.engines.lagrange.composite import CORES
from dynval.engines.lagrange.composite_loops import mass_core
from dynval.engines.lagrange.jit_cache import source_stamp

SRC = Path(dynval.__file__).resolve().parents[1]
NOTE = "dynval: note: "

#: the small compiled function in a fresh process: values to argv[1], then its cache hits and misses (the last
#: line of stdout); PRELUDE is replaced by a test's code to run just before the call
KERNEL = """
import os, sys
import numpy as np
import dynval.engines.lagrange.composite  # gives the compiled functions their cache
from dynval.engines.lagrange.sincos import cos_sin_array
x = np.linspace(-20.0, 20.0, 4001)
c, s = np.empty_like(x), np.empty_like(x)
PRELUDE
cos_sin_array(x, c, s)
np.save(sys.argv[1], np.stack([x, c, s]))
print(sum(cos_sin_array.stats.cache_hits.values()), sum(cos_sin_array.stats.cache_misses.values()))
"""


def _env(tmp, numba_cache=None):
    """The environment of a subprocess: this dynval, its caches under ``tmp`` (DYNVAL_CACHE_DIR; the per-user
    fallback under TMPDIR), and numba's cache there too when ``numba_cache`` is given (NUMBA_CACHE_DIR)."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    (tmp / "tmpdir").mkdir(exist_ok=True)
    env.update(PYTHONPATH=str(SRC), DYNVAL_CACHE_DIR=str(tmp / "dynval-cache"), TMPDIR=str(tmp / "tmpdir"))
    if numba_cache is not None:
        env["NUMBA_CACHE_DIR"] = str(numba_cache)
    return env


def _start_kernel(tmp, env, name="values.npy", prelude="", command=()):
    """KERNEL started in a fresh process (``command`` before python: a wrapper such as unshare)."""
    return subprocess.Popen([*command, sys.executable, "-c", KERNEL.replace("PRELUDE", prelude), str(tmp / name)],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _finish_kernel(proc, tmp, name="values.npy"):
    """(values (3, 4001): x, cos x, sin x; cache hits; misses; stderr) of a KERNEL process, once it exits 0."""
    out, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, f"exit {proc.returncode}: {err[-2000:]}"
    hits, misses = map(int, out.splitlines()[-1].split())
    return np.load(tmp / name), hits, misses, err


def _run_kernel(tmp, env, name="values.npy", prelude="", command=()):
    """KERNEL run in a fresh process: :func:`_finish_kernel`'s (values, hits, misses, stderr)."""
    return _finish_kernel(_start_kernel(tmp, env, name, prelude, command), tmp, name)


def _assert_libm(values):
    """cos_sin_array's values within 1 ulp of numpy's (libm's) cos and sin."""
    x, c, s = values
    np.testing.assert_allclose(c, np.cos(x), rtol=0, atol=np.spacing(1.0))
    np.testing.assert_allclose(s, np.sin(x), rtol=0, atol=np.spacing(1.0))


@pytest.fixture(scope="session")
def clean_kernel(tmp_path_factory):
    """(numba cache directory holding cos_sin_array's entry, the values of that clean compile)."""
    tmp = tmp_path_factory.mktemp("kernel")
    values, hits, misses, err = _run_kernel(tmp, _env(tmp, tmp / "numba"))
    assert (hits, misses, err) == (0, 1, "")
    _assert_libm(values)
    return tmp / "numba", values


def _entry(cache, suffix):
    """The one cos_sin_array cache file of ``suffix`` (.nbi or .nbc) under ``cache``."""
    (path,) = cache.rglob(f"sincos.cos_sin_array-*{suffix}")
    return path


def _damage(path, how):
    """Damage a cache file as a crash, a full disk or a bad sector would: cut it in half, empty it, or flip 16
    bytes at a fraction of its length (``"flip:0.3"``)."""
    data = bytearray(path.read_bytes())
    if how == "truncated":
        data = data[:len(data) // 2]
    elif how == "empty":
        data = b""
    else:
        start = int(len(data) * float(how.split(":")[1]))
        data[start:start + 16] = bytes(b ^ 0xFF for b in data[start:start + 16])
    path.write_bytes(bytes(data))


# before the checksum each of these was: UnpicklingError (truncated), EOFError (empty), OverflowError (a
# flipped index header) in a traceback; a flipped .nbc at 2 % of its length SIGILL, at 30 % an LLVM abort
@pytest.mark.parametrize(("suffix", "how"), [(".nbi", "truncated"), (".nbc", "empty"), (".nbi", "flip:0.02"),
                                             (".nbc", "flip:0.02"), (".nbc", "flip:0.3")])
def test_damaged_cache_file_is_removed_with_a_note_and_recompiled(clean_kernel, tmp_path, suffix, how):
    cache = tmp_path / "numba"
    shutil.copytree(clean_kernel[0], cache)
    damaged = _entry(cache, suffix)
    _damage(damaged, how)
    values, hits, misses, err = _run_kernel(tmp_path, _env(tmp_path, cache))
    assert (hits, misses) == (0, 1)  # compiled again
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith(NOTE) and str(damaged) in lines[0] and "removed" in lines[0], err
    assert values.tobytes() == clean_kernel[1].tobytes()  # what a clean compile computes, bit for bit
    _assert_libm(values)


#: the prelude of a KERNEL run whose entry a child process compiles first (jit_cache.fill_in_background, as
#: composite.terms does for energy_core); FILL replaced by the child's script (the real one by default)
CHILD_FILL = """
from dynval.engines.lagrange import jit_cache
jit_cache._FILL = FILL
child = jit_cache.fill_in_background(cos_sin_array, (x, c, s))
assert child is not None
jit_cache.wait_for(child)
print("child", child and child.returncode)
"""


@pytest.mark.parametrize("fails", [False, True])
def test_an_entry_compiled_in_a_child_process_is_loaded(clean_kernel, tmp_path, fails):
    """What a child compiles into the cache (issue 21: energy_core compiled in parallel with mass_core) is loaded,
    not compiled again, and gives a clean compile's values bit for bit; a child that fails (here: exits 3 at once)
    costs only the time: the function is compiled in the process, with the same values, and no note."""
    script = "'import sys; sys.exit(3)'" if fails else "jit_cache._FILL"
    proc = _start_kernel(tmp_path, _env(tmp_path), prelude=CHILD_FILL.replace("= FILL", f"= {script}"))
    out, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err[-2000:]
    assert f"child {3 if fails else 0}" in out and err == ""
    hits, misses = map(int, out.splitlines()[-1].split())
    assert (hits, misses) == ((0, 1) if fails else (1, 0))
    assert np.load(tmp_path / "values.npy").tobytes() == clean_kernel[1].tobytes()


def test_no_child_process_for_an_entry_already_cached(clean_kernel, tmp_path):
    """fill_in_background starts nothing for an entry the cache holds (the first call loads it)."""
    cache = tmp_path / "numba"
    shutil.copytree(clean_kernel[0], cache)
    prelude = CHILD_FILL.replace("jit_cache._FILL = FILL\n", "").replace("child is not None", "child is None")
    proc = _start_kernel(tmp_path, _env(tmp_path, cache), prelude=prelude)
    out, err = proc.communicate(timeout=600)
    assert proc.returncode == 0 and err == "", err[-2000:]
    assert out.splitlines()[-1].split() == ["1", "0"]


def test_recompiled_entry_is_cached_again(clean_kernel, tmp_path):
    """After the recovery the entry is whole again: the next run loads it, silently."""
    cache = tmp_path / "numba"
    shutil.copytree(clean_kernel[0], cache)
    _damage(_entry(cache, ".nbc"), "truncated")
    _run_kernel(tmp_path, _env(tmp_path, cache))
    values, hits, misses, err = _run_kernel(tmp_path, _env(tmp_path, cache))
    assert (hits, misses, err) == (1, 0, "")
    assert values.tobytes() == clean_kernel[1].tobytes()


def test_unreadable_and_unwritable_entry_costs_the_cache_not_the_run(clean_kernel, tmp_path):
    """A directory where the index should be (open and rename fail with IsADirectoryError): the run compiles
    and completes; the notes say the cache could not be read and written."""
    cache = tmp_path / "numba"
    shutil.copytree(clean_kernel[0], cache)
    index = _entry(cache, ".nbi")
    index.unlink()
    index.mkdir()
    values, hits, misses, err = _run_kernel(tmp_path, _env(tmp_path, cache))
    assert (hits, misses) == (0, 1)
    notes = err.splitlines()
    assert notes and all(line.startswith(NOTE) for line in notes), err
    assert "could not write" in notes[-1]
    assert values.tobytes() == clean_kernel[1].tobytes()


def _no_cache_directory(tmp):
    """The environment of a process where no cache directory can be written: DYNVAL_CACHE_DIR and NUMBA_CACHE_DIR
    under a regular file, and the per-user fallback in the temporary directory (TMPDIR) a regular file too (what a
    read-only home and a hostile or full /tmp give)."""
    blocker = tmp / "a-file"
    blocker.write_text("")
    env = _env(tmp, blocker / "numba")
    env["DYNVAL_CACHE_DIR"] = str(blocker / "cache")
    (tmp / "tmpdir" / f"dynval-{os.getuid()}").write_text("not a directory\n")
    return env


def test_no_writable_cache_directory_compiles_for_the_run_with_one_note(tmp_path):
    """Before: RuntimeError "cannot cache function 'cos_sin_array': no locator available" at import."""
    values, hits, misses, err = _run_kernel(tmp_path, _no_cache_directory(tmp_path))
    assert (hits, misses) == (0, 1)
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith(NOTE) and "no writable cache directory" in lines[0], err
    assert "DYNVAL_CACHE_DIR" in lines[0] and "NUMBA_CACHE_DIR" in lines[0]
    _assert_libm(values)


# ----------------------------------------------------------------------------- where it lives, who fills it
def _files(cache):
    """The names of every file under ``cache``, sorted."""
    return sorted(p.name for p in cache.rglob("*") if p.is_file())


def _package_entries():
    """cos_sin_array's files in the package's own __pycache__ (numba's in-tree cache), with their mtimes."""
    cache = SRC / "dynval" / "engines" / "lagrange" / "__pycache__"
    return {p.name: p.stat().st_mtime_ns for p in cache.glob("sincos.*.nb?")}


def test_compiled_cache_lives_under_dynval_cache_dir(tmp_path):
    """Without NUMBA_CACHE_DIR the entry goes to DYNVAL_CACHE_DIR/numba/py3X-numbaV/sincos-<stamp>/ (before: the
    package's __pycache__, which pip uninstall leaves behind), and nothing is written into the package."""
    before = _package_entries()
    values, hits, misses, err = _run_kernel(tmp_path, _env(tmp_path))
    assert (hits, misses, err) == (0, 1, "")
    numba_dir = tmp_path / "dynval-cache" / "numba"
    (entry,) = numba_dir.glob("py*-numba*/sincos-*/sincos.cos_sin_array-*.nbi")
    assert entry.parent.parent.name == f"py{sys.version_info[0]}{sys.version_info[1]}-numba{numba.__version__}"
    assert _package_entries() == before
    _assert_libm(values)


def test_numba_cache_dir_still_overrides(tmp_path):
    """NUMBA_CACHE_DIR, numba's own setting, is obeyed: the entry is in its dynval/ directory, none under
    DYNVAL_CACHE_DIR."""
    values, hits, misses, err = _run_kernel(tmp_path, _env(tmp_path, tmp_path / "nb"))
    assert (hits, misses, err) == (0, 1, "")
    assert len(list((tmp_path / "nb" / "dynval").rglob("sincos.cos_sin_array-*.nbc"))) == 1
    assert not (tmp_path / "dynval-cache" / "numba").exists() or not _files(tmp_path / "dynval-cache" / "numba")


@pytest.mark.slow
def test_four_concurrent_first_runs_all_succeed_agree_and_leave_one_entry(tmp_path):
    """Four processes compile into one empty cache at once: each exits 0 silently with the same values bit for
    bit, the cache then holds one index, one data file and the lock (no temporary file), and a fifth run loads
    that entry."""
    env = _env(tmp_path)
    procs = [_start_kernel(tmp_path, env, f"v{k}.npy") for k in range(4)]
    results = [_finish_kernel(p, tmp_path, f"v{k}.npy") for k, p in enumerate(procs)]
    assert all(r[3] == "" for r in results), [r[3] for r in results]
    assert sum(r[2] for r in results) >= 1
    for values, *_ in results[1:]:
        assert values.tobytes() == results[0][0].tobytes()
    _assert_libm(results[0][0])
    names = _files(tmp_path / "dynval-cache" / "numba")
    assert [n.rsplit(".", 1)[-1] for n in names] == ["nbc", "lock", "nbi"], names
    values, hits, misses, err = _run_kernel(tmp_path, env, "v5.npy")
    assert (hits, misses, err) == (1, 0, "")
    assert values.tobytes() == results[0][0].tobytes()


#: a prelude that SIGKILLs the process at its Nth os.replace (numba's atomic rename of a cache file: 1 the data
#: file, 2 the index), after the temporary file is written: a process killed mid-write
KILL_AT_RENAME = """
import signal
_calls = []
def _replace(*a, _real=os.replace):
    _calls.append(a)
    if len(_calls) == {n}:
        os.kill(os.getpid(), signal.SIGKILL)
    return _real(*a)
os.replace = _replace
"""


@pytest.mark.slow
@pytest.mark.parametrize("n", [1, 2], ids=["data", "index"])
def test_a_process_killed_mid_write_leaves_nothing_the_next_run_trips_on(tmp_path, n):
    """Killed between writing a cache file and renaming it into place: the next run compiles silently, removes
    the dead writer's temporary file (before: left forever) and leaves a whole entry that a third run loads."""
    env = _env(tmp_path)
    proc = _start_kernel(tmp_path, env, prelude=KILL_AT_RENAME.format(n=n))
    proc.communicate(timeout=600)
    assert proc.returncode == -signal.SIGKILL
    cache = tmp_path / "dynval-cache" / "numba"
    assert any(".tmp." in name for name in _files(cache)), _files(cache)
    values, hits, misses, err = _run_kernel(tmp_path, env)
    assert (hits, misses, err) == (0, 1, "")
    assert not any(".tmp." in name for name in _files(cache)), _files(cache)
    _assert_libm(values)
    assert _run_kernel(tmp_path, env)[1:] == (1, 0, "")


@pytest.mark.slow
def test_a_process_killed_mid_compile_leaves_nothing_the_next_run_trips_on(tmp_path):
    """SIGKILL from outside while numba compiles (0.3 s after the call starts; the compile takes 2 s or more):
    no cache file is left, and the next run compiles and caches, silently."""
    env = _env(tmp_path)
    proc = _start_kernel(tmp_path, env, prelude='print("compiling", flush=True)')
    assert proc.stdout.readline() == "compiling\n"
    time.sleep(0.3)
    proc.send_signal(signal.SIGKILL)
    proc.communicate(timeout=600)
    assert proc.returncode == -signal.SIGKILL
    assert not [n for n in _files(tmp_path / "dynval-cache" / "numba") if n.endswith((".nbi", ".nbc"))]
    values, hits, misses, err = _run_kernel(tmp_path, env)
    assert (hits, misses, err) == (0, 1, "")
    _assert_libm(values)
    assert _run_kernel(tmp_path, env)[1:] == (1, 0, "")


#: calls cos_sin_array on float32 too: a second signature, so a second data file (numba numbers them .1, .2)
BOTH_DTYPES = "x32 = x.astype(np.float32); cos_sin_array(x32, np.empty_like(x32), np.empty_like(x32))"


@pytest.mark.slow
def test_a_data_file_of_another_key_is_never_run(tmp_path):
    """Two entries' data files swapped (what two processes with different keys, e.g. two machines' CPUs sharing
    a home directory, could leave when their index updates race): each checksum holds, but the data file's key
    does not match the index, so both are compiled again; before, numba loaded the float64 machine code for the
    float32 call, and the run ended in a TypeError traceback ("can't unbox array from PyObject")."""
    env = _env(tmp_path)
    clean = _run_kernel(tmp_path, env, prelude=BOTH_DTYPES)
    assert clean[1:3] == (0, 2)
    one, two = sorted((tmp_path / "dynval-cache" / "numba").rglob("sincos.cos_sin_array-*.nbc"))
    tmp = one.with_name("swap")
    one.rename(tmp)
    two.rename(one)
    tmp.rename(two)
    values, hits, misses, err = _run_kernel(tmp_path, env, prelude=BOTH_DTYPES)
    assert (hits, misses, err) == (0, 2, "")
    assert values.tobytes() == clean[0].tobytes()
    assert _run_kernel(tmp_path, env, prelude=BOTH_DTYPES)[1:] == (2, 0, "")


def _read_only(path):
    """(command prefix, cleanup) that runs a process with ``path`` read-only: a read-only bind mount in a
    private mount namespace for root (whom permissions do not stop), else mode 0555 on it and every directory
    under it; skip when neither works."""
    if os.geteuid() != 0:
        for d in [path, *(p for p in path.rglob("*") if p.is_dir())]:
            d.chmod(0o555)
        return ()
    if shutil.which("unshare") is None or subprocess.run(["unshare", "-m", "true"], capture_output=True).returncode:
        pytest.skip("running as root without unshare -m: no way to make a directory read-only")
    script = 'mount --bind "$0" "$0" && mount -o remount,bind,ro "$0" "$0" && exec "$@"'
    return ("unshare", "-m", "sh", "-c", script, str(path))


@pytest.mark.slow
def test_read_only_cache_directory_falls_back_with_one_note(tmp_path):
    """DYNVAL_CACHE_DIR read-only and empty: the run compiles, caches in the per-user directory under TMPDIR and
    says so in one note; the next run (still read-only) loads from there."""
    cache = tmp_path / "dynval-cache"
    cache.mkdir()
    wrap = _read_only(cache)
    env = _env(tmp_path)
    values, hits, misses, err = _run_kernel(tmp_path, env, command=wrap)
    assert (hits, misses) == (0, 1)
    lines = err.splitlines()
    fallback = tmp_path / "tmpdir" / f"dynval-{os.getuid()}"
    assert len(lines) == 1 and lines[0].startswith(NOTE) and "not writable" in lines[0], err
    assert str(cache) in lines[0] and str(fallback) in lines[0]
    _assert_libm(values)
    assert len(list((fallback / "numba").rglob("sincos.cos_sin_array-*.nbc"))) == 1
    assert _run_kernel(tmp_path, env, command=wrap)[1:3] == (1, 0)


@pytest.mark.slow
def test_read_only_cache_filled_beforehand_is_loaded(tmp_path):
    """A cache filled, then made read-only (a CI image): cos_sin_array's entry loads from it, nothing of it goes
    to the fallback; the one note is the core's (not in this cache: it would be compiled into the fallback)."""
    env = _env(tmp_path)
    clean = _run_kernel(tmp_path, env)
    values, hits, misses, err = _run_kernel(tmp_path, env, command=_read_only(tmp_path / "dynval-cache"))
    assert (hits, misses) == (1, 0)
    assert values.tobytes() == clean[0].tobytes()
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith(NOTE) and "not writable" in lines[0], err
    assert not list((tmp_path / "tmpdir").rglob("sincos*"))


def test_source_stamp_covers_the_modules_the_core_imports(tmp_path):
    """The core's entry is keyed to composite_loops.py and to sincos.py and spatial_tuples.py, which it imports
    (before: numba's stamp was composite_loops.py's alone, and an edit to sincos.py ran stale machine code), not
    to a module it does not import; cos_sin_array's to sincos.py and spatial_tuples.py (its compile flags), not
    to composite_loops.py."""
    shutil.copytree(SRC / "dynval", tmp_path / "dynval", ignore=shutil.ignore_patterns("__pycache__"))
    lagrange = tmp_path / "dynval" / "engines" / "lagrange"

    def stamps():
        return source_stamp(lagrange / "composite_loops.py"), source_stamp(lagrange / "sincos.py")

    first = stamps()
    installed = SRC / "dynval" / "engines" / "lagrange"
    assert first == (source_stamp(installed / "composite_loops.py"),
                     source_stamp(installed / "sincos.py"))  # the path is not in the stamp
    with open(lagrange / "regressor.py", "a") as f:
        f.write("# an edit the core does not import\n")
    assert stamps() == first
    with open(lagrange / "spatial_tuples.py", "a") as f:
        f.write("# an edit\n")
    second = stamps()
    assert second[0] != first[0] and second[1] != first[1]
    with open(lagrange / "sincos.py", "a") as f:
        f.write("# an edit\n")
    third = stamps()
    assert third[0] not in (first[0], second[0]) and third[1] not in (first[1], second[1])
    with open(lagrange / "composite_loops.py", "a") as f:
        f.write("# an edit\n")
    assert stamps()[1] == third[1] and stamps()[0] != third[0]


@pytest.mark.parametrize(("edited", "changes"), [("b.py", True), ("c.py", True), ("e.py", True), ("d.py", False),
                                                  ("__init__.py", False)])
def test_source_stamp_follows_every_import_form(tmp_path, edited, changes):
    """Modules imported from their package in parentheses over several lines, with a comment between them (c, b),
    an absolute import (sub.e): each is in a.py's stamp; a module only named in comments (d), and the package's
    __init__, are not. (A line of a string that reads as an import at column 0 would count: a compile more, never
    stale code.)"""
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    files = {"__init__.py": "", "sub/__init__.py": "", "b.py": "x = y = 1\n", "c.py": "", "d.py": "",
             "sub/e.py": "", "a.py": 'from . import (\n    c,  # from .d import x\n    b,\n)\n'
                                     'import pkg.sub.e\n# from .d import z\n'}
    for name, text in files.items():
        (pkg / name).write_text(text)
    first = source_stamp(pkg / "a.py")
    with open(pkg / ("sub/e.py" if edited == "e.py" else edited), "a") as f:
        f.write("# an edit\n")
    assert (source_stamp(pkg / "a.py") != first) == changes


# ----------------------------------------------------------------------------- one specialisation of the core
def _layouts(a):
    """``a`` (float64, C, integer values: exact in every dtype here) as every array a caller may hand over."""
    readonly = a.copy()
    readonly.setflags(write=False)
    buffer = np.zeros(a.size * 8 + 1, dtype=np.uint8)  # float64 at an odd address
    unaligned = np.frombuffer(buffer.data, dtype=np.float64, count=a.size, offset=1).reshape(a.shape)
    unaligned[...] = a
    return {"read-only": readonly, "strided": np.repeat(a, 2, axis=1)[:, ::2], "Fortran": np.asfortranarray(a),
            "float32": a.astype(np.float32), "int64": a.astype(np.int64), "int32": a.astype(np.int32),
            "big-endian": a.astype(">f8"), "unaligned": unaligned}


@pytest.mark.parametrize("name", ["pelican", "solo12"])
def test_any_input_layout_or_dtype_runs_the_one_compiled_core(name, monkeypatch):
    """Read-only (before: a second compile of the core, 28 s or more), strided, Fortran-ordered, float32,
    integer, big-endian and unaligned q and qd: the one compiled specialisation, and the results of the same
    values as a C float64 array, bit for bit. The compiled core forced (DYNVAL_CORE): a batch of 9 runs on numpy
    by default (.core_choice), and the test held nothing when run alone (before: the core's signatures empty)."""
    monkeypatch.setenv("DYNVAL_CORE", "compiled")
    eng = dynval.load(name).lagrangian
    rng = np.random.default_rng(7)
    N = 9
    q = rng.integers(-3, 4, (N, eng.nq)).astype(float)
    if eng.floating:  # an integer unit quaternion: one of +-x, +-y, +-z, +-w (rotations by pi, or none)
        q[:, 3:7] = np.eye(4)[rng.integers(0, 4, N)] * rng.choice([-1.0, 1.0], (N, 1))
    qd = rng.integers(-4, 5, (N, eng.nv)).astype(float)
    qdd, tau = np.zeros_like(qd), np.ones_like(qd)
    quantities = ("M", "Mdot", "g", "h", "tau", "qdd", "T", "V")
    want = eng.terms(q, qd, qdd, tau, quantities)
    want_dg = eng.gravity_jacobian(q)
    rates = _layouts(qd)
    for label, x in _layouts(q).items():
        got = eng.terms(x, rates[label], qdd, tau, quantities)
        for k in quantities:
            assert got[k].tobytes() == want[k].tobytes(), f"{label}: {k}"
        assert eng.gravity_jacobian(x).tobytes() == want_dg.tobytes(), label
    rows = np.repeat(q[:1], N, axis=0)  # a broadcast batch (stride 0) of one row
    assert eng.terms(np.broadcast_to(q[0], q.shape), qd, qdd, tau, ("M",))["M"].tobytes() == \
        eng.terms(rows, qd, qdd, tau, ("M",))["M"].tobytes()
    assert [len(c.signatures) for c in CORES] == [1, 1], [c.signatures for c in CORES]


def test_core_tables_and_flags_of_any_dtype_run_the_one_compiled_core():
    """composite.terms itself: read-only tables (a frozen model's arrays), int32 indices, NumPy booleans and
    integers as flags still call the one specialisation."""
    eng = dynval.load("branching_tree").lagrangian
    tab = composite.tables(eng.tree)
    q = np.linspace(-1.0, 1.0, 3 * tab.nv).reshape(3, tab.nv)
    want = composite.terms(tab, q, q, eng.gravity_vector, derivatives=True, gravity_jacobian=True)
    frozen = {}
    for field in ("parent", "joint", "pair_a", "pair_b", "column", "gain", "offset", "stores", "adds"):
        a = getattr(tab, field).copy()
        a = a.astype(np.int32) if a.dtype == np.int64 else a
        a.setflags(write=False)
        frozen[field] = a
    odd = composite.Tables(**{**tab.__dict__, **frozen})
    got = composite.terms(odd, q, q, eng.gravity_vector.astype(">f8"), derivatives=np.True_,
                          gravity_jacobian=np.int64(1))
    assert set(got) == set(want)
    for k in want:
        assert got[k].tobytes() == want[k].tobytes(), k
    assert [len(c.signatures) for c in CORES] == [1, 1], [c.signatures for c in CORES]


# ----------------------------------------------------------------------------- the core itself (compiles)
def _check_pelican(env, tmp):
    return subprocess.run([sys.executable, "-m", "dynval", "check", "pelican", "--samples", "20", "--json",
                           str(tmp / "r.json")], env=env, capture_output=True, text=True, timeout=1800)


# The end-to-end runs compile the whole core in a fresh process (65 s each on an idle machine): CI (15 min, all
# tests) cannot afford them, so they run on request. The fast tests above show the same cache class on
# cos_sin_array, with numba's real locator list and the same damage (a flipped .nbc killed the process by SIGILL).
COMPILE_TESTS = "DYNVAL_COMPILE_TESTS"


@pytest.mark.slow
@pytest.mark.skipif(not os.environ.get(COMPILE_TESTS), reason=f"compiles the whole core (25 s); {COMPILE_TESTS}=1 "
                    "runs it (CI's 15 min budget)")
def test_check_with_a_garbled_core_cache_file(tmp_path, monkeypatch):
    """The core's own entry (this session's, copied into a fresh DYNVAL_CACHE_DIR) with 16 bytes flipped at 2 %
    of its .nbc: before, the process died of SIGILL running that code. The compiled core forced (DYNVAL_CORE, the
    check's process too): one configuration runs on numpy by default, and no entry was written."""
    monkeypatch.setenv("DYNVAL_CORE", "compiled")
    dynval.load("pelican").lagrangian.gravity_jacobian([0.1, 0.2])  # this session's core (both entry points)
    source = Path(mass_core.stats.cache_path)
    entry = sorted(source.glob("composite_loops.*_core-*.nb?"))
    assert sorted(p.suffix for p in entry) == [".nbc", ".nbc", ".nbi", ".nbi"], entry
    target = tmp_path / "dynval-cache" / "numba" / source.parent.name / source.name  # py3X-numbaV/composite_loops-…
    target.mkdir(parents=True)
    for p in entry:
        shutil.copy2(p, target / p.name)
    damaged = [target / p.name for p in entry if p.suffix == ".nbc" and ".mass_core-" in p.name]
    for path in damaged:  # one per specialisation numba has compiled (one, since the inputs are normalised)
        _damage(path, "flip:0.02")
    env = _env(tmp_path)
    proc = _check_pelican(env, tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    notes = [line for line in proc.stderr.splitlines() if line.startswith(NOTE)]
    assert len(notes) == 1 and any(str(path) in notes[0] for path in damaged), proc.stderr
    assert "Traceback" not in proc.stderr and "pelican: PASS" in proc.stdout


NO_JIT = """\
import numpy as np, dynval
from dynval.engines.lagrange import composite, composite_numpy
e = dynval.load("pelican").lagrangian
q = np.array([[0.3, -0.7], [1.1, 0.2]])
got = composite.terms(e.tables, q, q, e.gravity_vector, derivatives=True, gravity_jacobian=True)
want = composite_numpy.terms(e.tables, q, q, e.gravity_vector, derivatives=True, gravity_jacobian=True)
print(max(float(np.abs(got[k] - want[k]).max()) for k in want))
"""


def test_the_core_runs_as_python_under_numba_disable_jit(tmp_path):
    """NUMBA_DISABLE_JIT=1 (numba's njit returns the Python function, without ``signatures``): the two entry points
    run as Python and agree with the numpy execution (before: AttributeError 'signatures', an internal error)."""
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1", "DYNVAL_CACHE_DIR": str(tmp_path)}
    done = subprocess.run([sys.executable, "-c", NO_JIT], env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert float(done.stdout) < 1e-12
