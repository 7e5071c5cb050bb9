"""Sweeps that cannot hang or run away: dask addresses and peers that are not schedulers fail in bounded
time saying what answered; workers are capped by cores and memory and end with their parent; dynval.sweep
is the function and works from a plain script, guarded or not (issue 20, items 2, 3, 14)."""

import http.server
import os
import signal
import socket
import subprocess
import sys
import textwrap
import threading
import time

import pytest

import dynval
from dynval import sweep as sweep_function
from dynval.app.cli import main
from dynval.errors import ParameterError
from references import time_limit

sw = sys.modules["dynval.checks.sweep"]  # the module (dynval.sweep is the function)
SRC = os.path.dirname(os.path.dirname(dynval.__file__))


# ------------------------------------------------------------------ item 14: dynval.sweep is the function
def test_dynval_sweep_is_the_function():
    assert dynval.sweep is sw.sweep and callable(dynval.sweep) and dynval.sweep is sweep_function
    assert "sweep" in dynval.__all__


@pytest.mark.parametrize("targets", ["pelican", b"pelican", 5, None])
def test_targets_that_are_not_a_list_are_refused(targets):
    with pytest.raises(ParameterError, match="targets must be a list of robot names or URDF paths"):
        dynval.sweep(targets)


def test_an_executor_without_submit_is_refused():
    with pytest.raises(ParameterError, match="executor must be a concurrent.futures.Executor"):
        dynval.sweep(["pelican"], executor="dask://localhost:8786")


SCRIPT = """\
import os, sys
sys.path.insert(0, {src!r})
with open({log!r}, "a") as f:
    f.write(f"{{os.getpid()}}\\n")
import dynval
{body}
"""
BODY = """\
results = dynval.sweep(["pendulum", "no_such_robot"], samples=5)
print("RESULT", [(r.robot, r.passed) for r in results])
"""


@pytest.mark.slow
@pytest.mark.parametrize("guarded", [False, True], ids=["unguarded", "guarded"])
def test_a_plain_script_sweeps_on_a_process_pool(tmp_path, guarded):
    """Without the guard, "spawn" used to re-run the script in every worker (each worker then started a pool:
    BrokenProcessPool). The script body runs once either way and the results come back."""
    log = tmp_path / "ran.log"
    body = ('if __name__ == "__main__":\n' + textwrap.indent(BODY, "    ")) if guarded else BODY
    script = tmp_path / "script.py"
    script.write_text(SCRIPT.format(src=SRC, log=str(log), body=body))
    run = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=240,
                         cwd=tmp_path, env=dict(os.environ, PYTHONPATH=SRC))
    assert run.returncode == 0, run.stderr[-2000:]
    assert "RESULT [('pendulum', True), ('no_such_robot', None)]" in run.stdout
    assert "Traceback" not in run.stderr and "BrokenProcessPool" not in run.stderr
    assert len(log.read_text().split()) == 1  # the script body ran once (in the parent), not once per worker


# ------------------------------------------------------------------ item 3: workers capped, said, tied to the parent
def test_workers_are_capped_by_cores(monkeypatch):
    monkeypatch.setattr(sw, "usable_cores", lambda: 2)
    monkeypatch.setattr(sw, "available_memory", lambda: 64 * 2**30)
    assert sw.worker_count(1000) == (2, "1000 workers asked, 2 started (2 cores)")
    assert sw.worker_count(2) == (2, "")
    assert sw.worker_count(1) == (1, "")
    assert sw.worker_count(None) == (2, "")


def test_workers_are_capped_by_memory(monkeypatch):
    monkeypatch.setattr(sw, "usable_cores", lambda: 64)
    free = 3 * sw.WORKER_MEMORY + 1
    monkeypatch.setattr(sw, "available_memory", lambda: free)
    assert sw.worker_count(1000) == (3, f"1000 workers asked, 3 started ({free / 2**30:.1f} GiB available at "
                                        f"{sw.WORKER_MEMORY // 2**20} MiB per worker)")
    assert sw.worker_count(None)[0] == 3 and "3 started" in sw.worker_count(None)[1]
    monkeypatch.setattr(sw, "available_memory", lambda: 10)  # less than one worker's budget: one, not none
    assert sw.worker_count(8)[0] == 1


def test_available_memory_is_read_from_the_system():
    kib = next(int(ln.split()[1]) for ln in open("/proc/meminfo") if ln.startswith("MemAvailable:"))
    assert abs(sw.available_memory() - kib * 1024) <= max(kib * 1024 * 0.5, 2**30)  # it moves while we read
    assert sw.available_memory() <= os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")


@pytest.mark.parametrize("jobs", [0, -1, 1.5, True, "2"])
def test_bad_jobs_are_refused(jobs):
    with pytest.raises(ParameterError, match="jobs must be a positive integer"):
        sw.default_executor(jobs)


def test_the_cli_says_when_it_caps_jobs(monkeypatch, capsys):
    monkeypatch.setattr(sw, "usable_cores", lambda: 2)
    monkeypatch.setattr(sw, "available_memory", lambda: 64 * 2**30)
    started = []
    monkeypatch.setattr(sw, "WorkerPool", lambda n: started.append(n) or _NoPool())
    assert main(["check", "no_such_robot", "--jobs", "1000", "-q"]) == 2  # not checked: the one exit-code rule
    err = capsys.readouterr().err
    assert started == [2]
    said = [ln for ln in err.splitlines() if "workers asked" in ln]
    assert said == ["dynval: 1000 workers asked, 2 started (2 cores)"]


class _NoPool:
    """An executor that runs nothing in a worker (the CLI's path without processes)."""

    def submit(self, fn, *args):
        import concurrent.futures as cf

        f = cf.Future()
        f.set_result(fn(*args))
        return f

    def shutdown(self, **_):
        pass


def test_jobs_with_executor_is_refused(capsys):
    assert main(["check", "pelican", "--jobs", "2", "--executor", "dask://127.0.0.1:1"]) == 2
    assert "--jobs sizes the local process pool" in capsys.readouterr().err


ORPHAN = """\
import os, sys, threading, time
sys.path.insert(0, {src!r})
from dynval.checks.sweep import default_executor


def start():
    n = min(2, len(os.sched_getaffinity(0)))  # 2, or 1 on a machine with one core
    pool = default_executor(n)
    busy = "import os, time; open(os.path.join({ready!r}, str(os.getpid())), 'w').close(); time.sleep(600)"
    futures = [pool.submit(exec, busy) for _ in range(n)]  # each worker, once started, says so and works on
    while len(os.listdir({ready!r})) < n:
        time.sleep(0.05)
    print(*os.listdir({ready!r}), flush=True)
    time.sleep(600)


if __name__ == "__main__" and {in_thread}:
    thread = threading.Thread(target=start)
    thread.start()
    thread.join()
elif __name__ == "__main__":
    start()
"""


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("in_thread", [False, True], ids=["main-thread", "other-thread"])
def test_workers_end_when_their_parent_is_killed(tmp_path, in_thread):
    """SIGKILL of the process that started a pool: its busy workers are gone within a few seconds (they used
    to run on, orphaned). From the main thread the kernel kills them (PR_SET_PDEATHSIG); from another
    thread their watchdog does."""
    script = tmp_path / "parent.py"
    (tmp_path / "ready").mkdir()
    script.write_text(ORPHAN.format(src=SRC, in_thread=in_thread, ready=str(tmp_path / "ready")))
    parent = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    workers = []
    try:
        workers = [int(p) for p in parent.stdout.readline().split()]
        assert workers and all(_alive(p) for p in workers)
        parent.send_signal(signal.SIGKILL)
        parent.wait(10)
        deadline = time.monotonic() + 5
        while any(_alive(p) for p in workers) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not [p for p in workers if _alive(p)]
    finally:
        parent.kill()
        for p in workers:
            if _alive(p):
                os.kill(p, signal.SIGKILL)


# ------------------------------------------------------------------ item 2: dask addresses and peers
@pytest.mark.parametrize("address, says", [
    ("dask://", "no host"),
    ("dask://[::1", "'[' is not closed"),
    ("dask://[::1]8786", "expected ':PORT' after ']'"),
    ("dask://[nonsense]:8786", "'nonsense' is not an IPv6 address"),
    ("dask://host:notaport", "port 'notaport' is not a number"),
    ("dask://host:99999", "port 99999 is out of range 1-65535"),
    ("dask://host:0", "port 0 is out of range 1-65535"),
    ("dask://host", "no port"),
    ("dask://:8786", "no host"),
    ("dask://a:b:8786", "an IPv6 host is written in brackets"),
    ("dask://host:8786/path", "nothing else"),
    ("dask://host:87\n86", "nothing else"),
    ("tcp://x", "expected dask://HOST:PORT"),
    ("x", "expected dask://HOST:PORT"),
])
def test_bad_dask_addresses_are_one_line(capsys, address, says):
    assert main(["check", "pelican", "--executor", address]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"dynval: error: --executor {address!r}: ") and says in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


@pytest.fixture
def listener():
    """A socket on 127.0.0.1 that accepts and never answers; yields its port."""
    server = socket.create_server(("127.0.0.1", 0))
    held, stop = [], threading.Event()

    def accept():
        server.settimeout(0.2)
        while not stop.is_set():
            try:
                held.append(server.accept()[0])
            except TimeoutError:
                pass

    thread = threading.Thread(target=accept, daemon=True)
    thread.start()
    yield server.getsockname()[1], held
    stop.set()
    thread.join()
    for conn in held:
        conn.close()
    server.close()


@pytest.fixture
def http_port():
    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *_):
            pass

    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Quiet)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield server.server_address[1]
    server.shutdown()
    server.server_close()


def _talker(text: bytes):
    """A server that sends ``text`` on every connection, then closes it."""
    server = socket.create_server(("127.0.0.1", 0))

    def serve():
        while True:
            try:
                conn = server.accept()[0]
            except OSError:
                return
            with conn:
                conn.sendall(text)

    threading.Thread(target=serve, daemon=True).start()
    return server


def _closed_port() -> int:
    with socket.create_server(("127.0.0.1", 0)) as s:
        return s.getsockname()[1]


HANG_GUARD = 30
"""Seconds a refusal of --executor may take before the test calls it a hang (the bound is DASK_BOUND, 14 s;
before it, a silent listener held the CLI for minutes)."""


@pytest.fixture
def quick_timeouts(monkeypatch):
    """The dask handshake's and client's timeouts shortened to a second: the refusals below wait them out (3 s and
    5 s: 13 s of the suite's time), and their messages quote them (the tests read them from ``sw``). The probe's
    1 s stays: an answering peer (the HTTP server's thread) must answer within it on a loaded machine."""
    cluster = sys.modules["dynval.checks.sweep.cluster"]
    for name, seconds in (("DASK_HANDSHAKE_TIMEOUT", 1.0), ("DASK_CLIENT_TIMEOUT", 1.5)):
        monkeypatch.setattr(cluster, name, seconds)
        monkeypatch.setattr(sw, name, seconds)


def _refusal(port: int, capsys) -> str:
    """The CLI's one-line error for ``--executor dask://127.0.0.1:PORT``, within a hang guard."""
    with time_limit(HANG_GUARD):
        code = main(["check", "pelican", "--executor", f"dask://127.0.0.1:{port}"])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert err.startswith(f"dynval: error: --executor dask://127.0.0.1:{port}: ")
    return err


def test_a_silent_listener_fails_in_bounded_time(listener, capsys, quick_timeouts):
    port, held = listener
    err = _refusal(port, capsys)
    assert f"connected but no dask handshake within {sw.DASK_HANDSHAKE_TIMEOUT:g} s" in err
    assert held  # it did connect


def test_an_http_server_is_named(http_port, capsys, quick_timeouts):
    err = _refusal(http_port, capsys)
    assert "an HTTP server answered ('HTTP/1.0 200 OK')" in err and "not a dask scheduler" in err


def test_a_closed_port_is_connection_refused(capsys):
    err = _refusal(_closed_port(), capsys)
    assert "connection refused" in err


@pytest.mark.parametrize("banner, says", [
    (b"SSH-2.0-OpenSSH_9.2\r\n", "an SSH server answered ('SSH-2.0-OpenSSH_9.2')"),
    (b"220 smtp ready\r\n", "something that is not a dask scheduler answered (b'220 smtp ready\\r\\n')"),
    (b"", "connected, then the peer closed without a dask handshake"),
])
def test_a_peer_that_speaks_another_protocol_is_named(capsys, banner, says, quick_timeouts):
    server = _talker(banner)
    try:
        err = _refusal(server.getsockname()[1], capsys)
    finally:
        server.close()
    assert says in err


def test_the_bounds_are_within_15_seconds():
    assert sw.DASK_BOUND <= 15
    assert sw.DASK_CONNECT_TIMEOUT + sw.DASK_HANDSHAKE_TIMEOUT + sw.DASK_PROBE_TIMEOUT + sw.DASK_CLIENT_TIMEOUT < 15


def test_a_dask_scheduler_passes_the_probe():
    distributed = pytest.importorskip("dask.distributed", reason="dask.distributed is the optional extra dynval[dask]")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp",
                                   host="127.0.0.1", dashboard_address=None) as cluster:
        port = int(cluster.scheduler_address.rsplit(":", 1)[1])
        sw.probe_dask("127.0.0.1", port)
        executor, close = sw.dask_executor(f"dask://127.0.0.1:{port}")
        try:
            assert executor.submit(pow, 2, 10).result(timeout=30) == 1024
        finally:
            close()


class _Mute:
    """A server that sends ``text`` on each connection and then holds it, silent."""

    def __init__(self, text: bytes):
        self.server = socket.create_server(("127.0.0.1", 0))
        self.port, self.held = self.server.getsockname()[1], []
        threading.Thread(target=self._serve, args=(text,), daemon=True).start()

    def _serve(self, text):
        while True:
            try:
                conn = self.server.accept()[0]
            except OSError:
                return
            conn.sendall(text)
            self.held.append(conn)

    def close(self):
        for conn in self.held:
            conn.close()
        self.server.close()


def test_a_handshake_that_never_completes_is_bounded_in_the_client(capsys, quick_timeouts):
    """A peer that sends the start of a dask handshake (the prelude a real scheduler sends first) and then
    nothing passes the probe; Client(...) is bounded too."""
    peer = _Mute(bytes.fromhex("3a00000000000000" "0100000000000000"))
    try:
        err = _refusal(peer.port, capsys)
    finally:
        peer.close()
    assert f"did not connect within {sw.DASK_CLIENT_TIMEOUT:g} s" in err


def test_without_dask_installed_the_cli_says_which_extra(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "dask.distributed", None)  # import fails as if not installed
    assert main(["check", "pelican", "--executor", "dask://127.0.0.1:8786"]) == 2
    assert "dask.distributed is not installed (pip install 'dynval[dask]')" in capsys.readouterr().err
