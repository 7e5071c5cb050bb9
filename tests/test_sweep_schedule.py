"""A sweep's order and its progress: the longest robots start first (issue 21: tiago_dual started last and ran
alone for its last ~50 s), no more targets are handed to a pool than it has workers, every target comes back
once, in the targets' order, and the progress names the robots still running."""

import concurrent.futures as cf
import io
import os
import sys
import threading
import time

import pytest

import dynval
from dynval.app import progress as progress_module
from dynval.app.cli import main
from dynval.app.progress import Running
from dynval.checks.sweep.schedule import Size, expected_seconds, longest_first, size_of

sw = sys.modules["dynval.checks.sweep"]  # the module (dynval.sweep is the function)


def test_longest_first_orders_by_cost_and_keeps_ties_in_order():
    assert longest_first([1.0, 5.0, 1.0, 3.0, 5.0]) == [1, 4, 3, 0, 2]
    assert longest_first([]) == []


@pytest.mark.parametrize("name", ["ur5", "panda", "solo12", "talos_arm", "tiago_dual", "pelican", "branching_tree"])
def test_the_size_read_off_the_urdf_is_the_loaded_robots(name):
    """The text count (no parse) against the model dynval builds: mimic joints are counted in ``nv`` (they cost
    work in both engines) and are the only difference."""
    size, robot = size_of(name), dynval.load(name)
    assert size.nv - size.mimic == robot.nv
    assert size.mimic == len(robot.mimic_joints)


def test_the_size_of_what_cannot_be_read_is_zero():
    assert size_of("no_such_robot") == Size() == size_of("/no/such/file.urdf")


def test_a_floating_base_adds_six_velocities(tmp_path):
    path = tmp_path / "two.urdf"
    path.write_text("<robot name='two'><link name='a'/><link name='b'/>"
                    "<joint name='j' type='revolute'><parent link='a'/><child link='b'/></joint></robot>")
    assert size_of(str(path)) == Size(1, 0, 2)
    assert size_of(str(path), floating_base=True) == Size(7, 0, 2)


def test_the_cost_model_orders_the_zoo_tiago_dual_first():
    costs = {n: expected_seconds(size_of(n), 1000) for n in ("ur5", "panda", "talos", "romeo", "tiago_dual")}
    assert sorted(costs, key=costs.get, reverse=True)[:2] == ["tiago_dual", "romeo"]
    assert costs["ur5"] < costs["panda"] < costs["talos"]
    assert expected_seconds(Size(10, 0, 11), 2000) > expected_seconds(Size(10, 0, 11), 1000)


class FakePool(cf.Executor):
    """A pool of ``workers`` threads that records what was handed over and how much ran at once; each target's
    work is a fake result after a short wait (no robot is loaded)."""

    def __init__(self, workers, refuse=()):
        self._max_workers = workers
        self._pool = cf.ThreadPoolExecutor(workers)
        self.submitted, self.busy, self.most, self.refuse = [], 0, 0, set(refuse)
        self._lock = threading.Lock()

    def submit(self, fn, target, *args):
        if target in self.refuse:
            raise RuntimeError("pool is broken")
        self.submitted.append(target)
        return self._pool.submit(self._run, target)

    def _run(self, target):
        with self._lock:
            self.busy += 1
            self.most = max(self.most, self.busy)
        time.sleep(0.02)
        with self._lock:
            self.busy -= 1
        return sw.SweepResult(target, target, nq=int(target[1:]), passed=True)

    def shutdown(self, wait=True, **kwargs):
        self._pool.shutdown(wait=wait)


@pytest.fixture
def fake_sizes(monkeypatch):
    """Target "tN" has N velocities: the cost model then orders by N."""
    monkeypatch.setattr(sw, "size_of", lambda target, floating_base=None: Size(int(target[1:]), 0, 1))


def test_a_sweep_hands_the_longest_first_and_no_more_than_the_workers(fake_sizes):
    targets = ["t3", "t40", "t1", "t101", "t7", "t40", "t12"]
    pool, started, finished = FakePool(2), [], []
    results = sw.sweep(targets, pool, started=lambda k, t: started.append((k, t)),
                       progress=lambda done, total, r: finished.append((done, total, r.target)))
    assert pool.submitted == ["t101", "t40", "t40", "t12", "t7", "t3", "t1"]
    assert [t for _, t in started] == pool.submitted and sorted(k for k, _ in started) == list(range(7))
    assert pool.most <= 2
    assert [r.target for r in results] == targets and [r.nq for r in results] == [3, 40, 1, 101, 7, 40, 12]
    assert [d for d, _, _ in finished] == list(range(1, 8)) and sorted(t for *_, t in finished) == sorted(targets)
    pool.shutdown()


def test_an_executor_without_a_worker_count_gets_everything_at_once_longest_first(fake_sizes):
    class Open(FakePool):
        pass

    pool = Open(3)
    del pool._max_workers  # like dask's ClientExecutor
    assert sw.in_flight(pool) is None
    results = sw.sweep(["t1", "t9", "t5"], pool)
    assert pool.submitted == ["t9", "t5", "t1"] and [r.target for r in results] == ["t1", "t9", "t5"]
    pool.shutdown()


def test_a_target_the_pool_refuses_is_reported_and_the_rest_goes_on(fake_sizes):
    pool = FakePool(2, refuse={"t5"})
    results = sw.sweep(["t1", "t5", "t9"], pool)
    assert [r.passed for r in results] == [True, None, True]
    assert results[1].reason == "worker failed: RuntimeError: pool is broken"
    pool.shutdown()


# ------------------------------------------------------------------ progress naming the running robots
@pytest.fixture
def fast(monkeypatch):
    monkeypatch.setattr(Running, "QUIET_FOR", 0.0)
    monkeypatch.setattr(Running, "REDRAW", 0.01)
    monkeypatch.setattr(Running, "EVERY", 0.05)


def _stderr(monkeypatch, tty=False):
    class Err(io.StringIO):
        def isatty(self):
            return tty

    err = Err()
    monkeypatch.setattr(progress_module.sys, "stderr", err)
    return err


def test_a_finished_line_names_the_robots_still_running(monkeypatch):
    err = _stderr(monkeypatch)
    running = Running(3)
    for name in ("tiago_dual", "talos", "ur5"):
        running.started(name, name)
    running.finished("talos", "[1/3] talos: pass (3.0 s)")
    running.finished("ur5", "[2/3] ur5: pass (0.5 s)")
    running.finished("tiago_dual", "[3/3] tiago_dual: pass (40.0 s)")
    assert err.getvalue().splitlines() == ["[1/3] talos: pass (3.0 s); running: tiago_dual (0 s), ur5 (0 s)",
                                           "[2/3] ur5: pass (0.5 s); running: tiago_dual (0 s)",
                                           "[3/3] tiago_dual: pass (40.0 s)"]


def test_many_running_robots_fit_one_line(monkeypatch):
    err = _stderr(monkeypatch)
    running = Running(40)
    for k in range(30):
        running.started(k, f"robot_number_{k}")
    running.finished(0, "[1/40] robot_number_0: pass (1.0 s)")
    line = err.getvalue().rstrip("\n")
    assert "\n" not in line and len(line) <= Running.WIDTH and line.endswith(", robot_number_2 (0 s) and 27 more")
    assert line.startswith("[1/40] robot_number_0: pass (1.0 s); running: robot_number_1 (0 s), ")


def test_the_heartbeat_in_a_log_names_who_runs_one_line_now_and_then(fast, monkeypatch):
    err = _stderr(monkeypatch)
    with Running(2) as running:
        running.started("a", "tiago_dual")
        time.sleep(0.4)
    lines = err.getvalue().splitlines()
    assert 2 <= len(lines) <= 10, lines
    assert all(line.startswith("dynval: [0/2] running: tiago_dual (") for line in lines), lines


def test_the_heartbeat_on_a_terminal_is_one_redrawn_line_cleared_for_a_finished_one(fast, monkeypatch):
    err = _stderr(monkeypatch, tty=True)
    with Running(2) as running:
        running.started("a", "tiago_dual")
        running.started("b", "ur5")
        time.sleep(0.2)
        running.finished("b", "[1/2] ur5: pass (0.1 s)")
        time.sleep(0.2)
    text = err.getvalue()
    before, after = text.split("[1/2] ur5: pass (0.1 s); running: tiago_dual (0 s)\n")
    assert "\n" not in before and before.count("\r[0/2] running: tiago_dual (0 s), ur5 (0 s)") >= 3
    assert before.endswith("\r" + " " * Running.WIDTH + "\r")
    assert "\n" not in after and "\r[1/2] running: tiago_dual (0 s)" in after
    assert after.endswith("\r" + " " * Running.WIDTH + "\r")


def test_the_cli_names_the_robots_still_running(fast, monkeypatch, capsys):
    """`dynval check --jobs 2` on two threads (the same sweep as on processes): pendulum's check waits until
    lecture_example1's has ended, so the line of lecture_example1 names pendulum as still running."""
    real, first_done = sw.check_one, threading.Event()

    def ordered(target, *args):
        if target == "pendulum":
            assert first_done.wait(timeout=120)
        result = real(target, *args)
        first_done.set()
        return result

    monkeypatch.setattr(sw, "check_one", ordered)
    monkeypatch.setattr("dynval.app.commands._executor", lambda args: (cf.ThreadPoolExecutor(2), None))
    assert main(["check", "lecture_example1", "pendulum", "--jobs", "2", "--samples", "5", "-q"]) == 0
    err = capsys.readouterr().err
    assert "[1/2] lecture_example1: pass (" in err and "); running: pendulum (" in err
    assert "[2/2] pendulum: pass (" in err


# ------------------------------------------------------------------ BLAS threads of the workers
def test_workers_use_their_share_of_the_cores_for_blas(monkeypatch):
    """Each of a pool's workers gets cores // workers BLAS threads (numpy's OpenBLAS otherwise starts one per
    core in every worker: tiago_dual's check took 2.3x the CPU); a variable the caller set stays."""
    for k in sw.BLAS_THREAD_VARIABLES:
        monkeypatch.delenv(k, raising=False)
    monkeypatch.setenv("MKL_NUM_THREADS", "3")
    monkeypatch.setattr(sw, "usable_cores", lambda: 4)
    with sw.WorkerPool(2) as pool:
        seen = [pool.submit(os.getenv, k).result(timeout=120) for k in sw.BLAS_THREAD_VARIABLES]
    assert dict(zip(sw.BLAS_THREAD_VARIABLES, seen)) == {"OPENBLAS_NUM_THREADS": "2", "OMP_NUM_THREADS": "2",
                                                         "MKL_NUM_THREADS": "3"}
    assert "OPENBLAS_NUM_THREADS" not in os.environ and "OMP_NUM_THREADS" not in os.environ


def test_blas_threads_are_the_workers_share_of_the_cores(monkeypatch):
    monkeypatch.setattr(sw, "usable_cores", lambda: 2)
    assert [sw.blas_threads(n) for n in (1, 2, 3)] == [2, 1, 1]
