"""The compiled functions' disk cache never ends a run (issue 20, item 5), and no input layout compiles the core twice.

numba writes a cache entry as an index (.nbi) and a data file (.nbc) and reads them unchecked: a truncated or
garbled file ended every run in a traceback (UnpicklingError, EOFError, OverflowError) or killed the process
(SIGILL, SIGSEGV, an LLVM abort: a byte-flipped .nbc), and no writable cache directory at all ended it in
numba's "no locator available". dynval.lagrange.composite gives each compiled function a checked cache
(a SHA-256 per file): a damaged file is removed with one ``dynval: note:`` line naming it and the function is
compiled again; without a cache directory the functions compile for the run, with one note.

The fast tests run sincos.cos_sin_array, a small compiled function (about 2 s to compile) cached by the same
code as the core, in subprocesses whose cache is a temporary NUMBA_CACHE_DIR (or a copy of the package, whose
``__pycache__`` is numba's in-tree cache), never the cache in src/. Its values are held to libm's cos and sin
(1 ulp) and to a clean compile's bit for bit. The tests that run the core itself compile it (a minute or
more) and are marked slow.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import dynval
from dynval.lagrange import composite
from dynval.lagrange.composite_loops import core

SRC = Path(dynval.__file__).resolve().parents[1]
NOTE = "dynval: note: "

#: the small compiled function in a fresh process: values to argv[1], then its cache hits and misses
KERNEL = """
import sys
import numpy as np
import dynval.lagrange.composite  # gives the compiled functions their cache
from dynval.lagrange.sincos import cos_sin_array
x = np.linspace(-20.0, 20.0, 4001)
c, s = np.empty_like(x), np.empty_like(x)
cos_sin_array(x, c, s)
np.save(sys.argv[1], np.stack([x, c, s]))
print(sum(cos_sin_array.stats.cache_hits.values()), sum(cos_sin_array.stats.cache_misses.values()))
"""


def _env(tmp, numba_cache=None):
    """The environment of a subprocess: this dynval, its URDF cache and numba's cache under ``tmp``."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    env.update(PYTHONPATH=str(SRC), DYNVAL_CACHE_DIR=str(tmp / "dynval-cache"))
    if numba_cache is not None:
        env["NUMBA_CACHE_DIR"] = str(numba_cache)
    return env


def _run_kernel(tmp, env, name="values.npy"):
    """(values (3, 4001): x, cos x, sin x; cache hits; misses; stderr) of KERNEL run in a fresh process."""
    out = tmp / name
    proc = subprocess.run([sys.executable, "-c", KERNEL, str(out)], env=env, capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, f"exit {proc.returncode}: {proc.stderr[-2000:]}"
    hits, misses = map(int, proc.stdout.split())
    return np.load(out), hits, misses, proc.stderr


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


def _package_without_cache(tmp):
    """(PYTHONPATH, environment) of a copy of dynval where numba finds no writable cache directory: the copy's
    lagrange/__pycache__ is a regular file, and NUMBA_CACHE_DIR and the user's cache directory (XDG_CACHE_HOME)
    lie under a regular file (what a read-only install with an unwritable home gives a non-root user)."""
    shutil.copytree(SRC / "dynval", tmp / "pkg" / "dynval", ignore=shutil.ignore_patterns("__pycache__"))
    (tmp / "pkg" / "dynval" / "lagrange" / "__pycache__").write_text("not a directory\n")
    blocker = tmp / "a-file"
    blocker.write_text("")
    env = _env(tmp, blocker / "numba")
    env.update(PYTHONPATH=str(tmp / "pkg"), XDG_CACHE_HOME=str(blocker / "cache"), HOME=str(blocker))
    return env


def test_no_writable_cache_directory_compiles_for_the_run_with_one_note(tmp_path):
    """Before: RuntimeError "cannot cache function 'cos_sin_array': no locator available" at import."""
    env = _package_without_cache(tmp_path)
    values, hits, misses, err = _run_kernel(tmp_path, env)
    assert (hits, misses) == (0, 1)
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith(NOTE) and "no writable cache directory" in lines[0], err
    assert "NUMBA_CACHE_DIR" in lines[0]
    _assert_libm(values)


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
def test_any_input_layout_or_dtype_runs_the_one_compiled_core(name):
    """Read-only (before: a second compile of the core, 28 s or more), strided, Fortran-ordered, float32,
    integer, big-endian and unaligned q and qd: the one compiled specialisation, and the results of the same
    values as a C float64 array, bit for bit."""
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
    assert len(core.signatures) == 1, core.signatures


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
    assert len(core.signatures) == 1, core.signatures


# ----------------------------------------------------------------------------- the core itself (compiles)
def _check_pelican(env, tmp):
    return subprocess.run([sys.executable, "-m", "dynval", "check", "pelican", "--samples", "20", "--json",
                           str(tmp / "r.json")], env=env, capture_output=True, text=True, timeout=1800)


# The end-to-end runs compile the whole core in a fresh process (65 s each on an idle machine): CI (15 min, all
# tests) cannot afford them, so they run on request. The fast tests above show the same cache class on
# cos_sin_array, with numba's real locator list and the same damage (a flipped .nbc killed the process by SIGILL).
COMPILE_TESTS = "DYNVAL_COMPILE_TESTS"


@pytest.mark.slow
@pytest.mark.skipif(not os.environ.get(COMPILE_TESTS), reason=f"compiles the whole core (65 s); {COMPILE_TESTS}=1 "
                    "runs it (CI's 15 min budget)")
def test_check_with_a_garbled_core_cache_file(tmp_path):
    """The core's own entry (this session's, copied into a copy of the package's __pycache__, numba's in-tree
    cache) with 16 bytes flipped at 2 % of its .nbc: before, the process died of SIGILL running that code."""
    dynval.load("pelican").lagrangian.mass_matrix([0.1, 0.2])  # this session's core: compiled or loaded
    source = Path(core.stats.cache_path)
    entry = sorted(source.glob("composite_loops.core-*"))
    assert {p.suffix for p in entry} == {".nbi", ".nbc"}, entry
    package = tmp_path / "pkg" / "dynval"
    shutil.copytree(SRC / "dynval", package, ignore=shutil.ignore_patterns("__pycache__"))
    (package / "lagrange" / "__pycache__").mkdir()
    for p in entry:
        shutil.copy2(p, package / "lagrange" / "__pycache__" / p.name)
    damaged = [package / "lagrange" / "__pycache__" / p.name for p in entry if p.suffix == ".nbc"]
    for path in damaged:  # one per specialisation numba has compiled (one, since the inputs are normalised)
        _damage(path, "flip:0.02")
    env = _env(tmp_path)
    env["PYTHONPATH"] = str(tmp_path / "pkg")
    proc = _check_pelican(env, tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    notes = [line for line in proc.stderr.splitlines() if line.startswith(NOTE)]
    assert len(notes) == 1 and any(str(path) in notes[0] for path in damaged), proc.stderr
    assert "Traceback" not in proc.stderr and "pelican: PASS" in proc.stdout
