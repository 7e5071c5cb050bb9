"""The compiled functions' disk cache: numba's own files, in dynval's cache directory, each checked by a SHA-256.

numba writes a compiled function as an index (.nbi) and a data file (.nbc) and reads them unchecked: a
truncated or garbled file ends a run in a traceback or kills the process. :func:`cached` gives a dispatcher
:class:`_CheckedCache`: a damaged file is removed with one ``dynval: note:`` line and the function compiled
again; a cache that cannot be read or written costs a compile, never the run.

Where (:class:`_Locator`): ``<NUMBA_CACHE_DIR>/dynval/...`` when numba's own setting is given (numba users expect
it to be obeyed), else ``<dynval cache dir>/numba/...``
(:func:`dynval.foundation.cache_dir.directory`: DYNVAL_CACHE_DIR, or
the platform's user cache directory, or a per-user temporary directory with a note), never the installed
package. Below that, one directory per Python, numba and source: ``py311-numba0.68.1/composite_loops-<16 hex>``,
the hex a SHA-256 of the function's module and of every dynval module it imports at its top level, transitively
(an edit to sincos.py is a new entry for the core, never stale machine code). Inside, numba's index keys each entry by
signature, target triple, CPU name and CPU features, and the function's bytecode; dynval writes that key's
digest into the data file and checks it on load, so that two machines (or two processes) that share a
directory never run each other's code, even where file locks do not work (NFS).

A compile in parallel (:func:`fill_in_background`): a child process compiles one entry point into the cache while
this one compiles another, then this one loads it (the machine's second core; what the child leaves behind, or
fails to, changes nothing but the time: a missing entry is compiled here).

Concurrent fills (:meth:`_CheckedCacheFile.save`): the index's read-modify-write, the data file and the index
are written under an exclusive lock on ``<entry>.lock`` (flock; released by the kernel when a process dies),
data first, then the index, each by numba's temporary file and atomic rename; a reader needs no lock (a file
is whole or absent, and checked). A process killed mid-compile leaves nothing; one killed mid-write leaves a
``.tmp.`` file, removed by the next writer (under the lock no other writer is alive).
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import os
import pickle
import re
import subprocess
import sys
import time
from pathlib import Path

import numba
from numba.core import caching

from ...foundation.cache_dir import directory, note, numba_user_dir, root

#: what each file of the compiled functions' disk cache starts with, before the SHA-256 (32 bytes) of the rest,
#: numba's own content (:class:`_CheckedCacheFile`); a new format gets a new tag (2: the data file holds its
#: index key's digest beside numba's payload)
CACHE_TAG = b"dynval numba cache 2\n"


def _package_root(path: Path) -> Path | None:
    """The top package directory that the module file ``path`` belongs to (``.../dynval``), or None."""
    top = None
    for parent in path.parents:
        if not (parent / "__init__.py").is_file():
            return top
        top = parent
    return top


#: a module's top-level imports (column 0): ``from MODULE import NAMES`` (NAMES possibly in parentheses over
#: several lines) or ``import MODULES``; a regular expression, not ast: parsing composite_loops.py costs more
#: than the rest of the cache's set-up
_IMPORT = re.compile(r"^(?:from[ \t]+(\.*[\w.]*)[ \t]+import[ \t]+(\([^)]*\)|[^\n]*)|import[ \t]+([^\n]*))", re.M)


def _names(text: str) -> list[list[str]]:
    """The dotted names of an import list (``a, b.c as d`` -> [["a"], ["b", "c"]])."""
    text = re.sub(r"#[^\n]*", "", text).strip("() \t\n").replace("\n", " ")
    names = (n.split(" as ")[0].strip() for n in text.split(","))
    return [n.split(".") for n in names if n and n != "\\"]


def _imported_sources(path: Path, top: Path) -> set[Path]:
    """The files of the modules of package ``top`` that the module at ``path`` imports at its top level
    (relative imports, or absolute ones from ``top``'s name; a name imported from a package is its submodule
    when there is one, else the package's ``__init__``)."""
    package = list(path.relative_to(top.parent).with_suffix("").parts)[:-1]

    def module_file(parts):
        rel = top.parent.joinpath(*parts)
        return next((c for c in (rel.with_suffix(".py"), rel / "__init__.py") if c.is_file()), None)

    found = set()
    for source, names, modules in _IMPORT.findall(path.read_text(encoding="utf-8")):
        if modules:
            files = [module_file(parts) for parts in _names(modules)]
        else:
            level = len(source) - len(source.lstrip("."))
            base = package[:len(package) - level + 1] if level else []
            target = base + [p for p in source.lstrip(".").split(".") if p]
            files = [module_file(target + parts) or module_file(target) for parts in _names(names)]
        found |= {f for f in files if f is not None and f.is_relative_to(top)}
    return found


def source_stamp(py_file) -> str:
    """SHA-256 (hex) of the module file ``py_file`` and of every module of its package that it imports,
    transitively (numba's own stamp is the one file's: an edit to sincos.py ran the core's stale machine code)."""
    path = Path(py_file).resolve()
    top = _package_root(path)
    files, todo = set(), [path]
    while todo:
        p = todo.pop()
        if p not in files:
            files.add(p)
            todo += _imported_sources(p, top) if top is not None else []
    h = hashlib.sha256()
    for p in sorted(files):
        h.update(f"{p.relative_to(top.parent) if top else p.name}\0".encode() + hashlib.sha256(p.read_bytes()).digest())
    return h.hexdigest()


class _Locator(caching._CacheLocator):
    """numba's cache locator for dynval's functions: the directory and source stamp of the module docstring."""

    def __init__(self, py_func, py_file, path, stamp):
        self._py_file, self._lineno = py_file, py_func.__code__.co_firstlineno
        self._cache_path, self._stamp = str(path), stamp

    def get_cache_path(self):
        return self._cache_path

    def get_source_stamp(self):
        return self._stamp

    def get_disambiguator(self):
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file):
        """The first usable directory: NUMBA_CACHE_DIR's, then dynval's, each when writable or already holding
        this function's index (a read-only cache filled beforehand: its entries load); then dynval's fallback
        (with its note). None when there is none (the function then compiles for the run, :func:`cached`)."""
        if not os.path.isfile(py_file):
            return None
        stamp = source_stamp(py_file)
        sub = Path(f"py{sys.version_info[0]}{sys.version_info[1]}-numba{numba.__version__}",
                   f"{Path(py_file).stem}-{stamp[:16]}")
        bases = [b for b in (numba_user_dir(), root() / "numba") if b is not None]
        index = f"{Path(py_file).stem}.{py_func.__qualname__}-{py_func.__code__.co_firstlineno}"
        for base in bases:
            self = cls(py_func, py_file, base / sub, stamp)
            try:
                self.ensure_cache_path()
                return self
            except OSError:
                if any((base / sub).glob(f"{index}.*.nbi")):
                    return self
        try:
            self = cls(py_func, py_file, directory("numba") / sub, stamp)
            self.ensure_cache_path()
            return self
        except OSError:
            return None


class _CheckedImpl(caching.CompileResultCacheImpl):
    """numba's compile-result cache with :class:`_Locator` as its only locator (nothing in the package)."""

    _locator_classes = [_Locator]


def _key_digest(key) -> str:
    """A digest of numba's index key (signature, target triple, CPU name and features, bytecode hashes)."""
    return hashlib.sha256(repr(key).encode()).hexdigest()


@contextlib.contextmanager
def _locked(path):
    """An exclusive lock on the file ``path`` for the block (flock, or msvcrt on Windows); without one where the
    file cannot be opened or locked (a read-only directory: then nothing can be written anyway)."""
    try:
        f = open(path, "a+b")
    except OSError:
        yield
        return
    with f:
        with contextlib.suppress(OSError, ImportError):
            if os.name == "nt":
                import msvcrt

                msvcrt.locking(f.fileno(), msvcrt.LK_LOCK, 1)
            else:
                import fcntl

                fcntl.flock(f.fileno(), fcntl.LOCK_EX)
        yield


class _CheckedCacheFile(caching.IndexDataCacheFile):
    """numba's index (.nbi) and data (.nbc) files, each written as :data:`CACHE_TAG`, the SHA-256 of the
    content and the content, and checked before numba unpickles it; the data file holds the digest of its index
    key beside numba's payload. A file that fails (truncated, garbled, written by another dynval, or unreadable
    once checked) is removed with a note and read as absent, so that numba compiles again and writes it anew; a
    data file of another key (two processes that raced without a lock) is read as absent, silently."""

    def __init__(self, cache_path, filename_base, source_stamp):
        super().__init__(cache_path, filename_base, source_stamp)
        self._lock_path = os.path.join(cache_path, f"{filename_base}.lock")
        self._base = filename_base

    @contextlib.contextmanager
    def _open_for_write(self, filepath):
        content = io.BytesIO()
        yield content
        data = content.getvalue()
        with super()._open_for_write(filepath) as f:  # numba's: a temporary file, then an atomic rename
            f.write(CACHE_TAG + hashlib.sha256(data).digest() + data)

    def save(self, key, data):
        """numba's save, under the lock, data before index, then the leftovers of killed writers removed."""
        with _locked(self._lock_path):
            overloads = self._load_index()
            name = overloads.get(key)
            if name is None:
                used = set(overloads.values())
                name = next(n for i in range(1, len(used) + 2) if (n := self._data_name(i)) not in used)
            self._save_data(name, (_key_digest(key), data))
            if overloads.get(key) != name:
                overloads[key] = name
                self._save_index(overloads)
            for left in Path(self._cache_path).glob(f"{self._base}.*.tmp.*"):  # no other writer holds the lock
                with contextlib.suppress(OSError):
                    left.unlink()

    def load(self, key):
        name = self._load_index().get(key)
        stored = None if name is None else self._load_data(name)
        if isinstance(stored, tuple) and len(stored) == 2 and stored[0] == _key_digest(key):
            return stored[1]
        return None  # absent, damaged (removed, noted) or another key's: numba compiles, save() rewrites it

    def flush(self):
        with _locked(self._lock_path):
            super().flush()

    def _checked(self, path, parse, absent):
        """``parse(content)`` of cache file ``path`` once its checksum holds; ``absent`` when there is no such
        file, or (after removing it, with a note) when it fails."""
        try:
            with open(path, "rb") as f:
                raw = f.read()
        except FileNotFoundError:
            return absent
        except OSError as e:  # a directory in its place, no permission: as absent (numba will fail to write it)
            note(f"cannot read numba cache file {path} ({e.strerror}); compiling again")
            return absent
        head = len(CACHE_TAG) + hashlib.sha256().digest_size
        data = raw[head:]
        if raw[:len(CACHE_TAG)] == CACHE_TAG and raw[len(CACHE_TAG):head] == hashlib.sha256(data).digest():
            try:
                return parse(data)
            except Exception:  # numba's content that no longer loads: as damaged (a compile)
                pass
        with contextlib.suppress(OSError):
            os.unlink(path)
        note(f"numba cache file {path} is damaged (fails its checksum: truncated, garbled or written by "
             f"another dynval); removed, compiling again (as on a first run)")
        return absent

    def _load_index(self):
        def parse(data):
            stream = io.BytesIO(data)
            if pickle.load(stream) != self._version:  # another numba's index: stale, not damaged
                return {}
            stamp, overloads = pickle.loads(stream.read())
            return overloads if stamp == self._source_stamp else {}  # the source changed: stale

        return self._checked(self._index_path, parse, {})

    def _load_data(self, name):
        return self._checked(self._data_path(name), pickle.loads, None)  # None: numba compiles


class _CheckedCache(caching.FunctionCache):
    """numba's per-function disk cache, located by :class:`_Locator`, with :class:`_CheckedCacheFile` files; a
    load or a save that fails anyway (a numba that cannot rebuild a checked entry; a full or read-only disk)
    costs a compile or the cache, with a note, never the run."""

    _impl_class = _CheckedImpl

    def __init__(self, py_func):
        super().__init__(py_func)
        self._cache_file = _CheckedCacheFile(self._cache_path, self._impl.filename_base,
                                             self._impl.locator.get_source_stamp())

    def load_overload(self, sig, target_context):
        try:
            return super().load_overload(sig, target_context)
        except Exception as e:  # any failure to load a cache entry means: compile
            note(f"numba could not load {self._py_func.__name__} from its cache in {self._cache_path} "
                 f"({type(e).__name__}: {e}); compiling again")
            with contextlib.suppress(Exception):
                self.flush()  # an empty index: the entry is compiled and written anew
            return None

    def save_overload(self, sig, data):
        try:
            super().save_overload(sig, data)
        except Exception as e:  # the function is compiled; only the cache is lost
            note(f"numba could not write {self._py_func.__name__}'s cache in {self._cache_path} "
                 f"({type(e).__name__}: {e}); compiled for this run only")


def cached(dispatcher):
    """Give a numba dispatcher the checked disk cache (:class:`_CheckedCache`, located by :class:`_Locator`) and
    return it; where no cache directory is usable, leave it compiling in memory, with a note (every run then
    compiles)."""
    if not hasattr(dispatcher, "py_func"):  # NUMBA_DISABLE_JIT: a plain Python function
        return dispatcher
    try:
        dispatcher._cache = _CheckedCache(dispatcher.py_func)  # what numba's enable_caching() does, checked
    except (RuntimeError, OSError):  # numba's "cannot cache function ...: no locator available for file ..."
        note("numba finds no writable cache directory (NUMBA_CACHE_DIR when set, the dynval cache directory: "
             "DYNVAL_CACHE_DIR or the user's cache directory, a temporary directory): the compiled core is "
             "compiled for this run only; set DYNVAL_CACHE_DIR to a writable directory to keep it")
    return dispatcher


def has_disk_cache(dispatcher) -> bool:
    """Whether ``dispatcher`` has the checked disk cache (:func:`cached` found a usable directory)."""
    return isinstance(getattr(dispatcher, "_cache", None), _CheckedCache)


def is_cached(dispatcher) -> bool:
    """Whether the checked disk cache holds a compiled entry of ``dispatcher`` (its index lists one; the entry
    itself is checked when numba loads it): False without a cache, or when the index is absent or damaged."""
    cache = getattr(dispatcher, "_cache", None)
    if not isinstance(cache, _CheckedCache):
        return False
    try:
        return bool(cache._cache_file._load_index())
    except Exception:  # an index numba cannot read: as absent (the load will compile)
        return False


#: the child of :func:`fill_in_background`: the entry point's module and name and its signature (pickled numba
#: types) on stdin; the entry points get their cache where :mod:`.composite` is imported
_FILL = """import importlib, pickle, sys
data = sys.stdin.buffer.read()
importlib.import_module("dynval.engines.lagrange.composite")
module, name, sig = pickle.loads(data)
getattr(importlib.import_module(module), name).compile(sig)
"""


def _busy_fraction(interval: float = 0.1) -> float | None:
    """The machine's processors' busy share over ``interval`` seconds (/proc/stat: user, nice, system, irq,
    softirq, steal against the whole, this process asleep meanwhile), or None where there is no /proc/stat."""
    def sample():
        with open("/proc/stat", encoding="ascii") as f:
            ticks = [int(x) for x in f.readline().split()[1:9]]
        return ticks[3] + ticks[4], sum(ticks)  # idle + iowait, all

    try:
        idle0, all0 = sample()
        time.sleep(interval)
        idle1, all1 = sample()
    except (OSError, ValueError, IndexError):
        return None
    return 1.0 - (idle1 - idle0) / max(all1 - all0, 1)


#: the processors other processes may keep busy for a child's compile to pay (:func:`spare_processor`): this one's
#: compile and the child's each need one; with another's job on one of 2 cores the two only took turns (forced, at
#: a load of 3: 19.7 s against 16.2 s in one process, and 4.7 s more CPU; measured)
OTHERS_BUSY = 0.5


def spare_processor() -> bool:
    """Whether a second processor is free for a child's compile: at least 2 processors, of which other processes
    keep at most OTHERS_BUSY busy (sampled over 0.1 s; the 1-minute load average where /proc/stat is missing)."""
    try:  # the processors this process may run on (taskset, a container's cpuset), not the machine's
        processors = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        processors = os.cpu_count() or 1
    if processors < 2:
        return False
    busy = _busy_fraction()
    if busy is None:
        try:
            return os.getloadavg()[0] <= OTHERS_BUSY
        except (AttributeError, OSError):  # Windows: neither
            return True
    # /proc/stat counts the whole machine: its busy share in processors, against the two this compile needs
    return processors - busy * (os.cpu_count() or processors) >= 2 - OTHERS_BUSY


def compiled(dispatcher) -> bool:
    """Whether ``dispatcher`` needs no compile in this process: it has compiled a signature, or it is a plain Python
    function (NUMBA_DISABLE_JIT=1: numba's njit returns the function itself, without ``signatures``)."""
    return bool(getattr(dispatcher, "signatures", True))


def fill_in_background(dispatcher, args) -> subprocess.Popen | None:
    """Start a child process that compiles ``dispatcher`` for the types of ``args`` into the checked disk cache
    (this dynval, this Python, the same environment: the same cache directory), for :func:`wait_for` before the
    first call; None where it cannot help (no disk cache, the entry compiled in this process or cached already,
    no child process possible). Whether a processor is free for it is the caller's to ask (:func:`spare_processor`)."""
    if not has_disk_cache(dispatcher) or compiled(dispatcher) or is_cached(dispatcher):
        return None
    src = str(_package_root(Path(__file__).resolve()).parent)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([src, *filter(None, [os.environ.get("PYTHONPATH")])])}
    payload = pickle.dumps((dispatcher.py_func.__module__, dispatcher.py_func.__name__,
                            tuple(numba.typeof(a) for a in args)))
    try:
        # -P: the working directory is not put first on the child's sys.path (its numpy.py or pickle.py would run)
        child = subprocess.Popen([sys.executable, "-P", "-c", _FILL], stdin=subprocess.PIPE,
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
        child.dynval_parent = os.getpid()  # a forked process inherits the handle, not the child (wait_for)
        child.stdin.write(payload)
        child.stdin.close()
    except (OSError, ValueError):
        return None
    return child


#: how long a compile waits for its child's (:func:`wait_for`), s: 3 times the child's compile on a loaded machine
#: (energy_core, 15-20 s of wall there); past it, this process compiles the entry itself (6-8 s of CPU)
FILL_TIMEOUT = 60.0


def wait_for(child: subprocess.Popen | None) -> None:
    """Wait for a :func:`fill_in_background` child to exit (killed past FILL_TIMEOUT): its entry then loads from
    the cache, or, if the child failed, is compiled by the caller's first call as without it."""
    if child is None or child.returncode is not None or getattr(child, "dynval_parent", None) != os.getpid():
        return  # none, done, or another process's (forked after it started: its entry is compiled here as without)
    try:
        child.wait(timeout=FILL_TIMEOUT)
    except subprocess.TimeoutExpired:
        child.kill()
        child.wait()
