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
            if self.tty:
                sys.stderr.write(f"\r[{'#' * int(30 * share):<30}] {line:<60}")
                self.drawn = True
            else:
                sys.stderr.write(f"dynval: {line}\n")
            sys.stderr.flush()

    @contextlib.contextmanager
    def during(self, done: float, total: float, label: str):
        """Draw ``label`` (at ``done`` of ``total``) every REDRAW / EVERY seconds while the block runs; the line
        is cleared when it ends, so that what the block's caller prints next starts on a clean line."""
        stop, since = threading.Event(), time.monotonic()

        def beat():
            while not stop.wait(self.REDRAW):
                self(done, total, label, since=since)

        thread = threading.Thread(target=beat, name="dynval-progress", daemon=True)
        thread.start()
        try:
            yield self
        finally:
            stop.set()
            thread.join()
            self.close()

    def close(self) -> None:
        with self._lock:
            if self.drawn:
                sys.stderr.write("\r" + " " * 100 + "\r")
                sys.stderr.flush()
                self.drawn = False
