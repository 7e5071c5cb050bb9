"""Progress on stderr: a heartbeat while one long call runs (a single robot's check, whose first run waits for a
compile), nothing for short work, the line cleared on a terminal before the report is printed."""

import io
import time

import pytest

from dynval.app import progress as progress_module
from dynval.app.cli import main
from dynval.app.progress import Progress


@pytest.fixture
def fast_progress(monkeypatch):
    """Progress that speaks at once and often (the real one waits QUIET_FOR = 2 s, then every 10 s in a log)."""
    monkeypatch.setattr(Progress, "QUIET_FOR", 0.0)
    monkeypatch.setattr(Progress, "REDRAW", 0.01)
    monkeypatch.setattr(Progress, "EVERY", 0.05)


def test_heartbeat_during_one_call_in_a_log(fast_progress, monkeypatch):
    err = io.StringIO()
    monkeypatch.setattr(progress_module.sys, "stderr", err)
    p = Progress()
    with p.during(0, 1, "checking x (1/1)"):
        time.sleep(0.4)
    lines = err.getvalue().splitlines()
    assert 3 <= len(lines) <= 12 and all(line.startswith("dynval: checking x (1/1): 0 % (") for line in lines), lines


def test_heartbeat_on_a_terminal_is_one_line_cleared_after(fast_progress, monkeypatch):
    class Tty(io.StringIO):
        def isatty(self):
            return True

    err = Tty()
    monkeypatch.setattr(progress_module.sys, "stderr", err)
    with Progress().during(0, 1, "checking x (1/1)"):
        time.sleep(0.2)
    text = err.getvalue()
    assert "\n" not in text and text.count("\r[") >= 3 and text.endswith("\r" + " " * 100 + "\r")


def test_short_work_says_nothing(monkeypatch):
    err = io.StringIO()
    monkeypatch.setattr(progress_module.sys, "stderr", err)
    with Progress().during(0, 1, "checking x"):
        time.sleep(0.05)
    assert err.getvalue() == ""


def test_a_single_robot_check_shows_progress(fast_progress, capsys, monkeypatch):
    """`dynval check ROBOT` was silent for the 23-30 s of a first run (the heartbeat names the robot). The check is
    made to last 0.3 s (a warm check of the pendulum can end before the first beat)."""
    import importlib

    module = importlib.import_module("dynval.checks.validate")  # dynval.validate is the function
    real = module.validate

    def slow(*args, **kwargs):
        time.sleep(0.3)
        return real(*args, **kwargs)

    monkeypatch.setattr(module, "validate", slow)
    assert main(["check", "pendulum", "--samples", "5", "-q"]) == 0
    assert "dynval: checking pendulum (1/1): 0 % (" in capsys.readouterr().err
