"""Running native code (C++ behind a Python binding) so that it cannot take dynval with it: what it writes to file
descriptor 2 captured (:func:`captured_stderr`), and a trial run in a forked child that tells whether it crashes
the process (:func:`crashes`). The Pinocchio adapter reads URDF files through both."""

from __future__ import annotations

import contextlib
import faulthandler
import os
import select
import signal
import sys
import tempfile
import time


@contextlib.contextmanager
def captured_stderr():
    """Collect what C++ code writes to file descriptor 2 in the block (urdfdom prints its parse errors there,
    past Python's sys.stderr); yields a list that holds the text afterwards."""
    said: list[str] = []
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile() as sink:
        os.dup2(sink.fileno(), 2)
        try:
            yield said
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            said.append(sink.read().decode(errors="replace"))


#: how long a trial build in a child process may take (s) before the child is stopped and the build runs in this
#: process anyway (a child that hangs is not a child that crashed); MAX_LINKS files build in about 2 s
PROBE_SECONDS = 60.0


def crashes(build) -> str:
    """Run ``build()`` (Pinocchio's URDF reader) once in a forked child and tell how it ended: "" when it returned
    or raised (the real build, in this process, then gives its result or its error), else the signal that killed
    it ("SIGSEGV"). A reader that crashes kills only the child: that file gets a one-line refusal, and the run
    goes on with the next (dynval's own limits keep the crashes it knows from the reader; this catches the others).
    Where there is no fork (Windows), "" at once."""
    if not hasattr(os, "fork"):
        return ""
    sys.stdout.flush()
    sys.stderr.flush()
    pid = os.fork()
    if pid == 0:  # the child: build, say nothing (urdfdom prints to fd 2), leave without Python's clean-up
        code = 0
        try:
            faulthandler.disable()  # a crash here is the answer, not news (pytest's handler would print it)
            os.dup2(os.open(os.devnull, os.O_WRONLY), 2)
            build()
        except BaseException:  # noqa: BLE001 (any error is the real build's to report)
            code = 1
        os._exit(code)
    status = None
    try:
        status = _exit_status(pid, PROBE_SECONDS)
    finally:
        if status is None:  # past its bound, or this process interrupted while waiting: the child goes too
            with contextlib.suppress(ProcessLookupError, ChildProcessError):  # (unless it is gone already)
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
    if status is None:
        return ""
    return signal.Signals(os.WTERMSIG(status)).name if os.WIFSIGNALED(status) else ""


def _exit_status(pid: int, seconds: float) -> int | None:
    """Child ``pid``'s wait status once it ends (reaped), or None when it has not ended within ``seconds``: woken
    by its exit through a pidfd where there is one (Linux), else by polling every 2 ms (a small file's trial build
    takes a few ms, the poll's sleeps were most of it)."""
    try:
        fd = os.pidfd_open(pid)
    except (AttributeError, OSError):
        fd = None
    if fd is not None:
        try:  # poll, not select: select refuses a descriptor of 1024 or more (a process with many files open)
            poller = select.poll()
            poller.register(fd, select.POLLIN)
            if not poller.poll(seconds * 1000.0):
                return None
        finally:
            os.close(fd)
        return os.waitpid(pid, 0)[1]
    deadline = time.monotonic() + seconds
    while True:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            return status
        if time.monotonic() > deadline:
            return None
        time.sleep(0.002)
