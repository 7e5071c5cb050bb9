"""Progress of long work on stderr, for the commands: a redrawn line on a terminal, one line now and then in
a log (CI), nothing for work that ends within a couple of seconds."""

from __future__ import annotations

import contextlib
import sys
import threading
import time


class Progress:
    """Progress on stderr of work that takes more than QUIET_FOR seconds: on a terminal one line redrawn in
    place; otherwise (a log, CI) one line every EVERY seconds. ``progress(done, total, label)``, or
    ``with progress.during(done, total, label):`` around one long call that reports nothing itself (a heartbeat
    thread then draws the label and the seconds it has taken)."""

    QUIET_FOR, REDRAW, EVERY = 2.0, 0.2, 10.0
    WIDTH = 100  # a line drawn in place is blanked over this many characters

    def __init__(self):
        self.start = self.last = time.monotonic()
        self.tty, self.drawn = sys.stderr.isatty(), False
        self._lock = threading.Lock()

    def __call__(self, done: float, total: float, label: str = "", since: float | None = None) -> None:
        now = time.monotonic()
        if now - self.start < self.QUIET_FOR or now - self.last < (self.REDRAW if self.tty else self.EVERY):
            return
        with self._lock:
            self.last = now
            share = min(max(done / total, 0.0), 1.0) if total else 0.0
            line = f"{label}: {100 * share:.0f} % ({now - (self.start if since is None else since):.0f} s)"
            self._draw(f"\r[{'#' * int(30 * share):<30}] {line:<60}", line)

    def _draw(self, redrawn: str, line: str) -> None:
        """Write ``redrawn`` in place on a terminal (the caller holds the lock), else ``line`` as a log line."""
        if self.tty:
            sys.stderr.write(redrawn)
            self.drawn = True
        else:
            sys.stderr.write(f"dynval: {line}\n")
        sys.stderr.flush()

    @contextlib.contextmanager
    def during(self, done: float, total: float, label: str):
        """Draw ``label`` (at ``done`` of ``total``) every REDRAW / EVERY seconds while the block runs; the line
        is cleared when it ends, so that what the block's caller prints next starts on a clean line."""
        since = time.monotonic()
        with self._heartbeat(lambda: self(done, total, label, since=since)):
            yield self

    @contextlib.contextmanager
    def _heartbeat(self, beat):
        """Call ``beat()`` every REDRAW seconds from a thread while the block runs, then clear the line."""
        stop = threading.Event()

        def loop():
            while not stop.wait(self.REDRAW):
                beat()

        thread = threading.Thread(target=loop, name="dynval-progress", daemon=True)
        thread.start()
        try:
            yield
        finally:
            stop.set()
            thread.join()
            self.close()

    def _clear(self) -> None:
        """Blank a line drawn in place (the caller holds the lock)."""
        if self.drawn:
            sys.stderr.write("\r" + " " * self.WIDTH + "\r")
            self.drawn = False

    def close(self) -> None:
        with self._lock:
            self._clear()
            sys.stderr.flush()


class Running(Progress):
    """Progress of a sweep on stderr, naming the targets still running: one permanent line per target that
    ends (the caller's text, then ``; running: ...``), and while none ends a heartbeat ``[done/total]
    running: a (41 s), b (3 s)`` (redrawn in place on a terminal, one line every EVERY seconds in a log),
    after QUIET_FOR seconds without a line. Every line fits in WIDTH characters (names past it are counted).

    ``started(key, name)`` when a target is handed to a worker, ``finished(key, text)`` when it ends;
    ``with running:`` around the sweep runs the heartbeat."""

    def __init__(self, total: int):
        super().__init__()
        self.total, self.done, self.since = total, 0, []  # (key, name, start), in start order
        self._beating = None

    def started(self, key, name: str) -> None:
        with self._lock:
            self.since.append((key, name, time.monotonic()))

    def running(self, room: int) -> str:
        """The running targets, longest running first, with their seconds, in at most ``room`` characters (the
        first one always; the others past ``room`` counted)."""
        now = time.monotonic()
        items = [f"{name} ({now - t:.0f} s)" for _, name, t in self.since]
        for k in range(len(items), 0, -1):
            text = ", ".join(items[:k]) + (f" and {len(items) - k} more" if k < len(items) else "")
            if len(text) <= room or k == 1:
                return text
        return "none"

    def finished(self, key, text: str) -> None:
        """Print ``text`` for the target ``key`` that ended, then the targets still running, on one line."""
        with self._lock:
            keys = [k for k, _, _ in self.since]
            if key in keys:  # the first of equal keys (a target named twice)
                del self.since[keys.index(key)]
            self.done += 1
            self._clear()
            tail = f"; running: {self.running(self.WIDTH - len(text) - 11)}" if self.since else ""
            sys.stderr.write(f"{text}{tail}\n")
            sys.stderr.flush()
            self.last = time.monotonic()

    def beat(self) -> None:
        """The heartbeat line, when QUIET_FOR seconds passed since the last line (and REDRAW / EVERY since the
        last beat)."""
        now = time.monotonic()
        with self._lock:
            wait = (self.REDRAW if self.drawn else self.QUIET_FOR) if self.tty else max(self.EVERY, self.QUIET_FOR)
            if not self.since or now - self.last < wait:
                return
            head = f"[{self.done}/{self.total}] running: "
            line = head + self.running(self.WIDTH - len(head) - 8)
            self._draw(f"\r{line:<{self.WIDTH}}", line)
            self.last = now

    def __enter__(self):
        self._beating = self._heartbeat(self.beat)
        self._beating.__enter__()
        return self

    def __exit__(self, *exc) -> None:
        self._beating.__exit__(*exc)
