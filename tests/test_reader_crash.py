"""A URDF reader that crashes the process (Pinocchio's urdfdom: a segfault deep in its recursion) takes only a
child process with it: Pinocchio's model is first built in a forked child, and a file whose build kills the child
is refused in one line; the run goes on with the other robots (issue 20, item 1). dynval's own limits
(schema.MAX_TREE_DEPTH, MAX_LINKS) keep the crash it knows from the reader; this holds for the others."""

import ctypes
import os
import signal

import pytest

from dynval.app.cli import main
from dynval.engines import pinocchio as pinocchio_backend
from dynval.foundation import native

pytestmark = pytest.mark.skipif(not hasattr(os, "fork"), reason="the trial build needs os.fork (POSIX)")


def test_a_child_that_crashes_is_named_by_its_signal():
    assert native.crashes(lambda: ctypes.string_at(0)) == "SIGSEGV"
    assert native.crashes(lambda: os.kill(os.getpid(), signal.SIGABRT)) == "SIGABRT"


def test_a_child_that_returns_or_raises_is_no_crash():
    assert native.crashes(lambda: 42) == ""
    assert native.crashes(lambda: 1 / 0) == ""  # the real build, in-process, reports its own error


@pytest.mark.parametrize("pidfd", [True, False], ids=["pidfd", "polling"])
def test_the_probe_waits_for_the_child_or_its_bound(pidfd, monkeypatch):
    """Woken by the child's exit (a pidfd on Linux; polling where there is none): the answer as above; a child that
    outlives PROBE_SECONDS is stopped and counts as no crash (the real build then runs in this process)."""
    import time

    if not pidfd:
        monkeypatch.delattr(os, "pidfd_open", raising=False)
    assert native.crashes(lambda: ctypes.string_at(0)) == "SIGSEGV" and native.crashes(lambda: 42) == ""
    monkeypatch.setattr(native, "PROBE_SECONDS", 0.2)
    start = time.monotonic()
    assert native.crashes(lambda: time.sleep(30)) == ""
    assert time.monotonic() - start < 10  # stopped at its bound, not after the child's 30 s


def test_the_probe_works_with_many_files_open():
    """With descriptors past 1024 in use (select() refuses those; a long-running process may hold many), the probe
    still tells a crash from a return (before: ValueError, a valid model refused as unbuildable)."""
    import resource

    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    if max(soft, hard if hard != resource.RLIM_INFINITY else 4096) < 1200:
        pytest.skip(f"this process may open {hard} files, fewer than the 1200 the test needs")
    resource.setrlimit(resource.RLIMIT_NOFILE, (max(soft, 1200), hard))
    held = [os.open(os.devnull, os.O_RDONLY) for _ in range(1100)]
    try:
        assert native.crashes(lambda: ctypes.string_at(0)) == "SIGSEGV" and native.crashes(lambda: 42) == ""
    finally:
        for fd in held:
            os.close(fd)
        resource.setrlimit(resource.RLIMIT_NOFILE, (soft, hard))


def test_a_reader_that_crashes_on_one_file_costs_that_file_only(tmp_path, monkeypatch, capsys):
    """check pendulum crash.urdf pelican: Pinocchio's reader (here made to segfault on that one file) kills only
    the trial child; crash.urdf is one line naming the signal, the other two are checked, exit 2."""
    crash = tmp_path / "crash.urdf"
    assert main(["urdf", "pelican", "-o", str(crash)]) == 0
    real = pinocchio_backend.pin.buildModelFromUrdf

    def reader(path, *args, **kwargs):
        if os.path.basename(str(path)) == "crash.urdf":
            ctypes.string_at(0)  # what urdfdom did on a 6000-link chain
        return real(path, *args, **kwargs)

    monkeypatch.setattr(pinocchio_backend.pin, "buildModelFromUrdf", reader)
    capsys.readouterr()
    assert main(["check", "pendulum", str(crash), "pelican", "--samples", "5", "-q"]) == 2
    out, err = capsys.readouterr()
    assert "pendulum: PASS" in out and "pelican: PASS" in out and "1 not checked: crash.urdf" in out
    assert "Pinocchio's URDF reader crashes on" in err and "(SIGSEGV" in err and "Traceback" not in err
