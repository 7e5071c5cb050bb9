"""``dynval.sweep``: validate many robots, each in its own worker, on any executor.

One result per target, in the targets' order, whatever the executor (a process pool by default,
a dask.distributed cluster through ``Client.get_executor()``, or any other
:class:`concurrent.futures.Executor`). Workers return reports, not arrays, so memory stays bounded
however many robots there are; the same seeds give the same results on every executor. A robot
that cannot be loaded or checked comes back with its specific reason, never skipped.

Bounds: the default pool (:func:`default_executor`) starts at most one worker per usable core and no more
than the available memory holds at :data:`WORKER_MEMORY` each, says so on stderr when it starts fewer than
asked, spawns workers that do not re-run the caller's script, and ties them to their parent (they end when
it dies, SIGKILL included). A dask address is parsed, then probed for a scheduler's handshake, then
connected, each step bounded (:data:`DASK_BOUND` in all); a peer that is not a scheduler is named.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import ipaddress
import multiprocessing
import os
import signal
import socket
import struct
import sys
import threading
import time
import types
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field

from .errors import DynvalError, ParameterError, one_line
from .report import Report


@dataclass(frozen=True)
class SweepResult:
    """One target of a sweep: the robot's name and coordinates, and its report or the reason there is none.

    ``passed`` is True or False when the robot was checked, None when it could not be (then ``reason``
    says why, in one line). ``seconds`` is the worker's wall time for loading and checking it.
    """

    target: str
    robot: str
    nq: int = 0
    nv: int = 0
    floating_base: bool = False
    mimic_joints: tuple = ()
    passed: bool | None = None
    reason: str = ""
    seconds: float = 0.0
    report: Report | None = None
    lint: tuple = field(default_factory=tuple)

    def worst(self) -> dict[str, float]:
        """{quantity: largest relative error} over the comparisons (engine report.comparison) of the report; a
        skipped row (q̈ of a singular M) has none."""
        if self.report is None:
            return {}
        return {c.quantity: c.max_rel for c in self.report.checks
                if c.engine == self.report.comparison and not c.skipped}

    def to_dict(self) -> dict:
        out = {"robot": self.robot, "target": self.target, "nq": self.nq, "nv": self.nv,
               "floating_base": self.floating_base, "mimic_joints": list(self.mimic_joints), "passed": self.passed,
               "seconds": round(self.seconds, 3), "worst_relative_error": self.worst(), "lint": list(self.lint)}
        if self.reason:
            out["reason"] = self.reason
        if self.report is not None:
            out["report"] = self.report.to_dict()
        return out


def check_one(target: str, samples: int = 1000, seed: int = 0, floating_base: bool | None = None) -> SweepResult:
    """Load and validate one target (what each worker runs); a DynvalError becomes the result's reason."""
    from .lint import lint
    from .robot import load
    from .validate import validate

    start = time.perf_counter()
    name = os.path.basename(str(target))
    robot = None
    try:
        robot = load(target, floating_base=floating_base)
        report = validate(robot, samples=samples, seed=seed)
    except DynvalError as e:
        findings = ()
        try:
            findings = tuple(f"{f.severity} {f.code}: {f.element}: {f.message}"
                             for f in lint(target, floating_base=floating_base).errors)
        except DynvalError:
            pass
        info = {} if robot is None else {"robot": robot.name, "nq": robot.nq, "nv": robot.nv,
                                         "floating_base": robot.floating_base,
                                         "mimic_joints": tuple(robot.mimic_joints)}
        return SweepResult(str(target), **({"robot": name} | info), passed=None, reason=str(e),
                           seconds=time.perf_counter() - start, lint=findings)
    return SweepResult(str(target), robot.name, robot.nq, robot.nv, robot.floating_base, tuple(robot.mimic_joints),
                       report.passed, "", time.perf_counter() - start, report, tuple(report.lint))


# ------------------------------------------------------------------ workers: how many, tied to their parent
WORKER_MEMORY = 600 * 2**20
"""Memory budget of one worker, bytes (600 MiB): the pool starts no more workers than the available memory
holds at this much each. Measured: the peak RSS (VmHWM) of a fresh process that loads and checks one robot
with 1000 samples, numba cache warm: pelican 281 MB, a1 289, panda 294, solo12 378, talos 559; the budget
covers these. Above it: tiago_dual (101 joints) 1.73 GB at 1000 samples, 0.83 GB at 200, and a first run's
numba compile (cold cache) 0.80 GB."""

WATCHDOG_PERIOD = 0.5
"""Seconds between a worker's checks that its parent is alive (the fallback where the kernel's
parent-death signal is not set: not Linux, or a pool created off the main thread)."""

PR_SET_PDEATHSIG = 1
"""prctl(2) option: the signal the kernel sends this process when the thread that started it ends."""


def usable_cores() -> int:
    """CPUs this process may run on (its affinity mask where the platform has one, else the CPU count)."""
    try:
        return len(os.sched_getaffinity(0)) or 1
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def _read_int(path: str, key: str | None = None) -> int | None:
    """An integer from a /proc or /sys file: the whole content, or the number after ``key:``; None if absent."""
    try:
        with open(path) as f:
            text = f.read()
    except OSError:
        return None
    if key is not None:
        line = next((ln for ln in text.splitlines() if ln.startswith(key + ":")), "")
        text = line.partition(":")[2].split(" kB")[0]
    text = text.strip()
    return int(text) if text.isascii() and text.isdigit() else None


def available_memory() -> int | None:
    """Bytes that new processes can take without swapping: /proc/meminfo's MemAvailable (else the free
    physical pages), lowered to the room left under this cgroup's memory.max; None where neither is known."""
    kib = _read_int("/proc/meminfo", "MemAvailable")
    free = kib * 1024 if kib is not None else None
    if free is None:
        try:
            free = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
        except (AttributeError, ValueError, OSError):
            free = None
    limit, used = _read_int("/sys/fs/cgroup/memory.max"), _read_int("/sys/fs/cgroup/memory.current")
    if limit is not None and used is not None:
        free = max(limit - used, 0) if free is None else min(free, max(limit - used, 0))
    return free


def worker_count(jobs: int | None = None) -> tuple[int, str]:
    """How many workers to start for ``jobs`` asked (None: as many as the machine takes), and why fewer.

    The count is at most the usable cores (:func:`usable_cores`) and the workers the available memory holds
    at :data:`WORKER_MEMORY` each (:func:`available_memory`), and at least 1. The text is "" when nothing
    was capped, else one line saying what was asked, what is started and why.

    >>> n, why = worker_count(1)
    >>> n, why
    (1, '')
    """
    if jobs is not None and (isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1):
        raise ParameterError(f"jobs must be a positive integer, got {jobs!r}")
    cores = usable_cores()
    memory = available_memory()
    by_memory = None if memory is None else max(memory // WORKER_MEMORY, 1)
    n = min(k for k in (jobs, cores, by_memory) if k is not None)
    reasons = [f"{cores} cores"] if n == cores and (jobs or 0) > cores else []
    if by_memory is not None and n == by_memory and by_memory < (jobs or cores):
        reasons.append(f"{memory / 2**30:.1f} GiB available at {WORKER_MEMORY / 2**20:.0f} MiB per worker")
    if not reasons:
        return n, ""
    asked = f"{jobs} workers asked" if jobs else f"{cores} cores"
    return n, f"{asked}, {n} started ({'; '.join(reasons)})"


def _end_with_parent(parent: int, pdeathsig: bool) -> None:
    """Pool initializer: this worker ends when its parent process does (SIGKILL of the parent included).

    Linux: the kernel's parent-death signal (prctl PR_SET_PDEATHSIG, SIGKILL), set when the pool was
    created on the main thread (the signal follows the thread that started the worker). Everywhere: a
    daemon thread that exits the worker within :data:`WATCHDOG_PERIOD` of ``os.getppid()`` changing.
    """
    if pdeathsig and sys.platform.startswith("linux"):
        try:
            import ctypes

            ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent:  # the parent died before the signal was armed
        os._exit(1)

    def watch():
        while os.getppid() == parent:
            time.sleep(WATCHDOG_PERIOD)
        os._exit(1)

    threading.Thread(target=watch, name="dynval-parent-watchdog", daemon=True).start()


_MAIN_LOCK = threading.Lock()


@contextlib.contextmanager
def _main_hidden():
    """While workers are spawned, ``__main__`` is a bare module: "spawn" then does not re-run the user's
    script in each worker (an unguarded script would start pools from its workers: BrokenProcessPool)."""
    with _MAIN_LOCK:
        main = sys.modules.get("__main__")
        sys.modules["__main__"] = types.ModuleType("__main__")
        try:
            yield
        finally:
            if main is None:
                del sys.modules["__main__"]
            else:
                sys.modules["__main__"] = main


class WorkerPool(cf.ProcessPoolExecutor):
    """dynval's process pool: "spawn" workers that do not import the caller's ``__main__`` (so they run
    dynval's functions, not functions defined in a script) and that end with their parent."""

    def __init__(self, max_workers: int):
        on_main = threading.current_thread() is threading.main_thread()
        super().__init__(max_workers=max_workers, mp_context=multiprocessing.get_context("spawn"),
                         initializer=_end_with_parent, initargs=(os.getpid(), on_main))

    def submit(self, fn, /, *args, **kwargs):
        with _main_hidden():  # the pool spawns its workers inside submit
            return super().submit(fn, *args, **kwargs)


def default_executor(jobs: int | None = None, *, say: Callable[[str], None] | None = None) -> cf.Executor:
    """A :class:`WorkerPool` of ``jobs`` workers (default: one per usable core), capped by cores and memory.

    Parameters
    ----------
    jobs : int, optional
        Workers asked; fewer are started when the machine has fewer cores, or less available memory than
        ``jobs`` × :data:`WORKER_MEMORY` (see :func:`worker_count`).
    say : callable, optional
        Receives the one line that says so when the count was capped; default: printed on stderr.

    Workers are started by "spawn" (no worker inherits a parent's threads or open state), on the thread
    that submits; when the pool is created on the main thread the kernel kills them with their parent.
    """
    n, why = worker_count(jobs)
    if why:
        (say or (lambda line: print(f"dynval: {line}", file=sys.stderr, flush=True)))(why)
    return WorkerPool(n)


# ------------------------------------------------------------------ dask: bounded connect, handshake, client
DASK_CONNECT_TIMEOUT = 5.0
"""Seconds for the TCP connect to a dask scheduler (on a LAN it takes milliseconds; a host that drops the
SYN would otherwise hold the connect for the kernel's ~2 min of retries)."""

DASK_HANDSHAKE_TIMEOUT = 3.0
"""Seconds to wait for the scheduler's first bytes after connecting: a dask scheduler writes its handshake as
soon as it accepts (4-21 ms measured from a LocalCluster on a loaded 2-core machine). dask's own connect
reads it without a time limit, which is the silent hang on a listener that is not a scheduler."""

DASK_PROBE_TIMEOUT = 1.0
"""Seconds to wait for the answer to a ``HEAD / HTTP/1.0`` sent to a peer that stayed silent (to say
"an HTTP server answered" rather than only "no handshake")."""

DASK_CLIENT_TIMEOUT = 5.0
"""Seconds for ``dask.distributed.Client(...)`` once the handshake was seen (0.04-0.11 s measured on a
LocalCluster, the same machine)."""

DASK_BOUND = DASK_CONNECT_TIMEOUT + DASK_HANDSHAKE_TIMEOUT + DASK_PROBE_TIMEOUT + DASK_CLIENT_TIMEOUT + 1.0
"""Longest ``--executor dask://...`` takes to connect or fail, seconds (the sum of the steps' bounds, and 1 s
for the client thread to report)."""


def parse_dask_address(address, option: str = "executor") -> tuple[str, int]:
    """``dask://HOST:PORT`` (an IPv6 host in brackets) as (host, port), or a one-line ParameterError naming
    ``option`` and what is wrong.

    >>> parse_dask_address("dask://[::1]:8786")
    ('::1', 8786)
    """
    where = f"{option} {address!r}"
    if not isinstance(address, str) or not address.startswith("dask://"):
        raise ParameterError(f"{where}: expected dask://HOST:PORT")
    rest = address.removeprefix("dask://")
    if any(c in rest for c in "/?#@") or not rest.isprintable():
        raise ParameterError(f"{where}: expected dask://HOST:PORT, nothing else")
    if rest.startswith("["):
        host, bracket, port = rest[1:].partition("]")
        if not bracket:
            raise ParameterError(f"{where}: '[' is not closed (an IPv6 host is written dask://[::1]:8786)")
        if port and not port.startswith(":"):
            raise ParameterError(f"{where}: expected ':PORT' after ']' (dask://[::1]:8786)")
        try:
            ipaddress.IPv6Address(host)
        except ValueError:
            raise ParameterError(f"{where}: {host!r} is not an IPv6 address") from None
        port = port[1:]
    else:
        host, colon, port = rest.rpartition(":")
        if not colon:
            host, port = rest, ""
        if ":" in host:
            raise ParameterError(f"{where}: an IPv6 host is written in brackets, dask://[::1]:8786")
    if not host:
        raise ParameterError(f"{where}: no host (expected dask://HOST:PORT)")
    if not port:
        raise ParameterError(f"{where}: no port (expected dask://HOST:PORT; a scheduler's default is 8786)")
    if not (port.isascii() and port.isdigit()):
        raise ParameterError(f"{where}: port {port!r} is not a number")
    if not 1 <= int(port) <= 65535:
        raise ParameterError(f"{where}: port {int(port)} is out of range 1-65535")
    return host, int(port)


def _first_bytes(sock: socket.socket, n: int, seconds: float) -> bytes | None:
    """The first bytes the peer sends within ``seconds``, once there are ``n`` (or it closed, or time is up;
    at most 256): None if it sent nothing, b"" if it closed without a byte."""
    data = b""
    deadline = time.monotonic() + seconds
    while len(data) < n:
        left = deadline - time.monotonic()
        if left <= 0:
            break
        sock.settimeout(left)
        try:
            chunk = sock.recv(256 - len(data))
        except TimeoutError:
            break
        except OSError:
            chunk = b""
        if not chunk:
            return data
        data += chunk
    return data or None


def _is_dask_handshake(data: bytes) -> bool:
    """dask's TCP frames start with the message's length and its number of frames (two native uint64)."""
    if len(data) < 16:
        return False
    total, frames = struct.unpack("=QQ", data[:16])
    return 16 <= total < 2**24 and 1 <= frames <= 64


def _what_answered(data: bytes) -> str:
    """The peer's first bytes as a phrase: the protocol when known, else the bytes themselves."""
    head = data.split(b"\r\n")[0].split(b"\n")[0][:60].decode("latin-1")
    if data.startswith(b"HTTP/"):
        return f"an HTTP server answered ({head!r})"
    if data.startswith(b"SSH-"):
        return f"an SSH server answered ({head!r})"
    return f"something that is not a dask scheduler answered ({data[:24]!r})"


def probe_dask(host: str, port: int, where: str = "dask") -> None:
    """Connect to ``host:port`` and wait for a dask scheduler's handshake; a one-line ParameterError that says
    what answered otherwise, within ``DASK_CONNECT_TIMEOUT + DASK_HANDSHAKE_TIMEOUT + DASK_PROBE_TIMEOUT``."""
    try:
        sock = socket.create_connection((host, port), timeout=DASK_CONNECT_TIMEOUT)
    except ConnectionRefusedError:
        raise ParameterError(f"{where}: connection refused (nothing listens on port {port})") from None
    except socket.gaierror as e:
        raise ParameterError(f"{where}: cannot resolve host {host!r} ({e.strerror})") from None
    except TimeoutError:
        raise ParameterError(f"{where}: no answer to connect within {DASK_CONNECT_TIMEOUT:g} s") from None
    except OSError as e:
        raise ParameterError(f"{where}: cannot connect ({e.strerror or one_line(e)})") from None
    with sock:
        data = _first_bytes(sock, 16, DASK_HANDSHAKE_TIMEOUT)
        if data is None:  # silent: an HTTP server waits for a request, a bare listener for anything
            try:
                sock.sendall(b"HEAD / HTTP/1.0\r\n\r\n")
            except OSError:
                pass
            reply = _first_bytes(sock, 5, DASK_PROBE_TIMEOUT)
            if reply and reply.startswith(b"HTTP/"):
                raise ParameterError(f"{where}: {_what_answered(reply)}, not a dask scheduler")
            raise ParameterError(f"{where}: connected but no dask handshake within {DASK_HANDSHAKE_TIMEOUT:g} s "
                                 "(not a dask scheduler)")
        if data == b"":
            raise ParameterError(f"{where}: connected, then the peer closed without a dask handshake")
        if not _is_dask_handshake(data):
            raise ParameterError(f"{where}: {_what_answered(data)}, not a dask scheduler")


def dask_executor(address: str, option: str = "executor") -> tuple[cf.Executor, Callable[[], None]]:
    """(executor, close) of the dask.distributed scheduler at ``dask://HOST:PORT``, within :data:`DASK_BOUND`.

    The address is checked (:func:`parse_dask_address`), the port probed for a scheduler's handshake
    (:func:`probe_dask`), and ``Client(...)`` is given :data:`DASK_CLIENT_TIMEOUT`; each failure is a
    one-line ParameterError naming ``option`` and what answered. Needs the extra ``dynval[dask]``.
    """
    host, port = parse_dask_address(address, option)
    where = f"{option} {address}"
    try:
        from dask.distributed import Client
    except ImportError:
        raise ParameterError(f"{where}: dask.distributed is not installed (pip install 'dynval[dask]')") from None
    probe_dask(host, port, where)
    box: dict = {}

    def connect():
        try:
            box["client"] = Client(f"tcp://{f'[{host}]' if ':' in host else host}:{port}",
                                   timeout=DASK_CLIENT_TIMEOUT, set_as_default=False)
        except Exception as e:  # noqa: BLE001 - reported in one line below
            box["error"] = e

    thread = threading.Thread(target=connect, name="dynval-dask-client", daemon=True)
    thread.start()
    thread.join(DASK_CLIENT_TIMEOUT + 1.0)
    if "client" in box:
        return box["client"].get_executor(), box["client"].close
    if thread.is_alive():
        raise ParameterError(f"{where}: the scheduler's handshake came, but the client did not connect within "
                             f"{DASK_CLIENT_TIMEOUT:g} s")
    raise ParameterError(f"{where}: the scheduler answered, but the client failed: {one_line(box['error'])}")

def sweep(targets: Sequence[str], executor: cf.Executor | None = None, *, samples: int = 1000, seed: int = 0,
          floating_base: bool | None = None, progress: Callable[[int, int, SweepResult], None] | None = None
          ) -> list[SweepResult]:
    """Validate every target, each in its own worker; one :class:`SweepResult` per target, in order.

    Parameters
    ----------
    targets : sequence of str
        Anything :func:`dynval.load` accepts (catalogue names, example-robot-data names, URDF paths),
        a list even for one (a bare str is refused, not read letter by letter).
    executor : concurrent.futures.Executor, optional
        Where the workers run; default :func:`default_executor` (a process pool of one worker per core,
        fewer when memory is short, said on stderr), shut down afterwards. Its workers do not re-run the
        calling script, so a plain script needs no ``if __name__ == "__main__":`` guard. An executor passed
        in stays open (e.g. ``dask.distributed.Client(...).get_executor()``, or :func:`dask_executor`).
    samples, seed, floating_base
        As for :func:`dynval.validate` and :func:`dynval.load`, the same for every target.
    progress : callable, optional
        Called as ``progress(done, total, result)`` when each target finishes (in completion order).

    Examples
    --------
    >>> import concurrent.futures as cf
    >>> with cf.ThreadPoolExecutor(1) as pool:
    ...     results = sweep(["pendulum", "no_such_robot"], pool, samples=10)
    >>> [(r.robot, r.passed) for r in results], results[1].reason[:29]
    ([('pendulum', True), ('no_such_robot', None)], "unknown robot 'no_such_robot'")
    """
    if isinstance(targets, (str, bytes, os.PathLike)) or not isinstance(targets, Iterable):
        raise ParameterError(f"targets must be a list of robot names or URDF paths, got {type(targets).__name__} "
                             f"{str(targets)[:80]!r} (for one robot: [{str(targets)[:80]!r}])")
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise ParameterError(f"executor must be a concurrent.futures.Executor (with submit), got "
                             f"{type(executor).__name__}")
    targets = [str(t) for t in targets]
    own = executor is None
    executor = default_executor() if own else executor
    try:
        futures = {executor.submit(check_one, t, samples, seed, floating_base): k for k, t in enumerate(targets)}
        results: list[SweepResult | None] = [None] * len(targets)
        for done, future in enumerate(cf.as_completed(futures), 1):
            k = futures[future]
            try:
                results[k] = future.result()
            except Exception as e:  # a worker that died (or a bug): reported for this target, the sweep goes on
                results[k] = SweepResult(targets[k], os.path.basename(targets[k]), passed=None,
                                         reason=f"worker failed: {one_line(e)}")
            if progress is not None:
                progress(done, len(targets), results[k])
    finally:
        if own:
            executor.shutdown(wait=True, cancel_futures=True)
    return results
