"""Issue 20 on the validator's side: bounded memory for any samples (chunks), bad arguments refused in one line,
overflow named by its input, singular M (qdd skipped, said why), lint findings in the report, plurals,
Report.to_json, control characters escaped in every rendering."""

import importlib
import json
import subprocess
import sys

import numpy as np
import pytest

import dynval
import dynval.checks.lint
import dynval.checks.sampling
import dynval.foundation.inputs
from dynval.checks.model_check import validate_model
from dynval.checks.report import Check, Report, to_markdown, to_text
from dynval.checks.validate import sample_chunks, sample_states, validate
from dynval.errors import DynvalError
from references import base_links, joint, link, urdf

dv = importlib.import_module("dynval.checks.validate")  # dynval.validate is the function


def _write(tmp_path, name, text):
    path = tmp_path / f"{name}.urdf"
    path.write_text(text)
    return str(path)


# ---------------------------------------------------------------- chunks
PEAK = """
import sys, tracemalloc
import importlib, dynval
dv = importlib.import_module("dynval.checks.validate")
dv.SAMPLE_CHUNK = 200
robot = dynval.load("pelican")
dv.validate(robot, samples=5)  # warm up: compiles, caches
tracemalloc.start()
report = dv.validate(robot, samples=int(sys.argv[1]))
print(tracemalloc.get_traced_memory()[1], len(report.samples), report.passed)
"""


def _peak(samples: int) -> tuple:
    out = subprocess.run([sys.executable, "-c", PEAK, str(samples)], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    peak, kept, passed = out.stdout.split()
    return int(peak), int(kept), passed


@pytest.mark.slow
def test_memory_of_a_check_does_not_grow_with_samples():
    """10x the chunk needs about the memory of one chunk (today: 10x), and the report keeps one chunk's labels."""
    (one, kept1, ok1), (ten, kept10, ok10) = _peak(200), _peak(2000)
    assert ok1 == ok10 == "True"
    assert kept1 == kept10 == 200 + len(dynval.load("pelican").poses)  # the named poses join the first chunk
    assert ten < 1.5 * one, (one, ten)


def test_first_chunk_is_todays_draw_and_later_chunks_continue_the_generator():
    robot = dynval.load("pelican")
    whole = sample_states(robot, 30, seed=4)
    chunks = list(sample_chunks(robot, 75, seed=4, chunk=30))
    assert [len(c.q) for c in chunks] == [30 + len(robot.poses), 30, 15]
    np.testing.assert_array_equal(chunks[0].q, whole.q)
    np.testing.assert_array_equal(chunks[0].tau, whole.tau)
    assert chunks[2].labels[-1] == "random 74" and chunks[2].index[-1] == 74
    assert list(chunks[0].index[30:]) == [75 + k for k in range(len(robot.poses))]  # the poses: n_samples + k
    assert not np.array_equal(chunks[1].q, chunks[0].q[:30])


class WrongAt:
    """The Lagrangian engine, with g off at exactly one configuration."""

    def __init__(self, robot, q):
        self.engine, self.q = robot.lagrangian, np.asarray(q, dtype=float)

    def __getattr__(self, attribute):
        return getattr(self.engine, attribute)

    def terms(self, q, qd, qdd, tau, quantities=tuple(dynval.engines.interface.QUANTITIES)):
        out = self.engine.terms(q, qd, qdd, tau, quantities=quantities)
        if "g" in out:
            at = np.all(np.asarray(q) == self.q, axis=1)
            out["g"] = out["g"] + at[:, None] * 1e-3
        return out


def test_a_failure_in_a_later_chunk_is_found_with_its_global_index_and_label(monkeypatch):
    robot = dynval.load("pelican")
    monkeypatch.setattr(dv, "SAMPLE_CHUNK", 20)
    target = list(sample_chunks(robot, 70, seed=1, chunk=20))[2]  # random 40 .. 59
    report = validate(robot, samples=70, seed=1, candidate=WrongAt(robot, target.q[7]))
    g = report.check("g")
    assert not g.passed and g.worst_sample == 47 and g.worst_label == "random 47"
    assert report.check("M").passed and report.check("tau").passed
    assert len(report.samples) == 20 + len(robot.poses) and len(g.ratios) == len(report.samples)
    assert "(random 47)" in to_text(report)
    assert g.margin > 1 and json.loads(report.to_json())["robots"][0]["checks"][3]["error_over_tolerance"] > 1


# ---------------------------------------------------------------- arguments
@pytest.mark.parametrize("kwargs, name", [
    (dict(samples=0), "samples"), (dict(samples=-3), "samples"), (dict(samples=True), "samples"),
    (dict(samples=1.5), "samples"), (dict(samples="3"), "samples"), (dict(samples=2**63), "samples"),
    (dict(samples=10**9 + 1), "samples"), (dict(rtol=float("inf")), "rtol"), (dict(rtol=float("nan")), "rtol"),
    (dict(rtol=-1e-9), "rtol"), (dict(rtol=True), "rtol"), (dict(atol_factor=float("inf")), "atol_factor"),
    (dict(candidate=object()), "candidate"), (dict(reference=5), "reference"), (dict(seed=-1), "seed"),
])
def test_bad_arguments_are_one_line_errors_naming_them(kwargs, name):
    with pytest.raises(DynvalError) as e:
        validate("pendulum", **kwargs)
    assert str(e.value).startswith(name) and "\n" not in str(e.value)


@pytest.mark.parametrize("kwargs, name", [(dict(M="x"), "M"), (dict(g=lambda q: q, samples=1.5), "samples"),
                                          (dict(g=lambda q: q, rtol=float("nan")), "rtol")])
def test_bad_arguments_of_validate_model(kwargs, name):
    with pytest.raises(DynvalError) as e:
        validate_model("pendulum", **kwargs)
    assert str(e.value).startswith(name) and "\n" not in str(e.value)


# ---------------------------------------------------------------- overflow
LIMITS = '<limit lower="-1" upper="1" effort="10" velocity="2"/>'
OVERFLOWS = {
    "damping of 'j2'": lambda: urdf(joints=[joint("j1", "revolute", "base", "l1"),
                                            joint("j2", "revolute", "l1", "l2", xyz="0.2 0 0",
                                                  extra='<dynamics damping="1e308"/>')]),
    "origin of joint 'j2'": lambda: urdf(joints=[joint("j1", "revolute", "base", "l1"),
                                                 joint("j2", "revolute", "l1", "l2", xyz="1e300 0 0")]),
    "mass of link 'l1'": lambda: urdf(links=['<link name="base"/>', link("l1", 1e307, 1e305, 1e305, 1e305),
                                             link("l2", 1e307, 1e305, 1e305, 1e305)]),
    "gravity": lambda: dynval.load("pelican", g=1e300),
}


#: what the refusal says: a mass, inertia or origin beyond lint's MAX_MAGNITUDE is refused by lint (naming the element
#: and field) before any engine computes; what lint does not bound (damping, gravity) by validate, naming the input
SAID = {"damping of 'j2'": ("damping of 'j2' = 1e+308", "overflows float64"),
        "origin of joint 'j2'": ("joint 'j2': origin xyz", "overflow double precision"),
        "mass of link 'l1'": ("link 'l1': mass", "overflow double precision"),
        "gravity": ("gravity", "overflows float64")}


@pytest.mark.parametrize("what", list(OVERFLOWS))
def test_an_input_that_overflows_is_named(what, tmp_path):
    made = OVERFLOWS[what]()
    target = made if isinstance(made, dynval.Robot) else _write(tmp_path, "huge", made)
    with pytest.raises(DynvalError) as e:
        validate(target, samples=5)
    message = str(e.value)
    assert all(part in message for part in SAID[what]) and "\n" not in message, message


def test_limits_wider_than_a_float_are_sampled_within_a_bound(tmp_path):
    """lower=-1e308 upper=1e308: hi - lo overflows; sampled within +-SAMPLE_COORDINATE_LIMIT, said in a note."""
    path = _write(tmp_path, "wide", urdf(joints=[
        joint("j1", "prismatic", "base", "l1", limit='<limit lower="-1e308" upper="1e308" effort="1" velocity="2"/>'),
        joint("j2", "revolute", "l1", "l2", xyz="0.2 0 0")]))
    robot = dynval.load(path)
    s = sample_states(robot, 50, seed=0)
    assert np.all(np.isfinite(s.q)) and np.abs(s.q[:, 0]).max() <= dynval.checks.sampling.SAMPLE_COORDINATE_LIMIT
    assert np.abs(s.q[:, 0]).max() > 0.1 * dynval.checks.sampling.SAMPLE_COORDINATE_LIMIT
    assert np.all(np.isfinite(s.qd)) and np.all(np.isfinite(s.tau))
    (note,) = dv.sampling_notes(robot)
    assert "'j1'" in note and "1e+308" in note


# ---------------------------------------------------------------- singular M
def test_a_massless_last_link_is_checked_with_qdd_skipped(tmp_path, monkeypatch):
    """M is singular at every sample (l2 massless): M, g, tau, T, V and the properties are checked, qdd is a
    skipped row (not a pass) and the report says why. (lint's massless-subtree is made non-blocking elsewhere.)"""
    monkeypatch.setattr(dynval.checks.lint, "BLOCKING",
                        dynval.checks.lint.BLOCKING - {"massless-subtree", "singular-mass-matrix"})
    report = validate(_write(tmp_path, "massless", urdf(links=base_links('<link name="l2"/>'))), samples=20)
    qdd = report.check("qdd")
    assert qdd.skipped and "singular" in qdd.skipped and report.skipped == [qdd]
    assert report.passed and all(c.passed for c in report.checks if c is not qdd)
    for quantity in ("M", "g", "tau", "T", "V"):
        assert report.check(quantity).max_abs < 1e-12
    text = to_text(report)
    assert "skipped  (M singular" in text and "1 skipped" in text.splitlines()[0]
    total = 20 + len(report.samples) - 20
    assert any(f"M singular at {total} of {total} samples" in n for n in report.notes)
    row = next(r for r in json.loads(report.to_json())["robots"][0]["checks"] if r["quantity"] == "qdd")
    assert row["passed"] is None and row["skipped"]


def test_a_partly_singular_M_skips_qdd_at_those_samples_only(monkeypatch):
    robot = dynval.load("pelican")
    singular = dv.singular
    monkeypatch.setattr(dv, "singular", lambda M, eig=None: singular(M, eig) | (np.arange(len(M)) % 3 == 0))
    report = validate(robot, samples=30)
    qdd = report.check("qdd")
    singular = len(range(0, 30 + len(robot.poses), 3))
    assert not qdd.skipped and qdd.passed and f"M singular at {singular} samples" in qdd.note
    assert np.isnan(qdd.ratios[::3]).all() and not np.isnan(qdd.ratios[1::3]).any()
    assert qdd.worst_sample % 3 != 0


# ---------------------------------------------------------------- lint findings, plurals, to_json, names
def test_lint_warnings_reach_the_report_text_and_json(tmp_path):
    report = validate(_write(tmp_path, "heavy", urdf(links=base_links(link("l2", 1.0, 50, 50, 50)))), samples=5)
    codes = [(f["severity"], f["code"]) for f in report.lint_findings]
    assert ("warning", "implausible-inertia") in codes and report.passed
    robot = json.loads(report.to_json())["robots"][0]
    assert robot["lint_findings"] == report.lint_findings
    (line,) = [x for x in to_text(report).splitlines() if x.strip().startswith("lint:")]
    assert "1 warning" in line and "do not change PASS/FAIL" in line and "infos" not in line


def _report(checks, samples=("random 0", "pose 'home'"), robot="r"):
    return Report(robot, ("q1",), 1, 0, list(samples), checks, n_poses=len(samples) - 1)


def test_counts_are_singular_for_one():
    row = Check("M", "both", 0.0, 0.0, 1e-9, 1e-9, True, 0)
    text = to_text(_report([row]))
    assert "(1 check, 1 sample + 1 pose, seed 0)" in text.splitlines()[0]
    assert "1 sample + 1 named pose" in to_markdown([_report([row])])
    assert "2 checks, 1 sample + 0 poses" in to_text(_report([row, row], samples=("random 0",)))


def test_report_to_json_is_the_module_renderer_of_that_report():
    report = validate("pendulum", samples=3)
    assert report.to_json() == dynval.checks.report.to_json([report])
    assert json.loads(report.to_json())["robots"][0]["robot"] == "pendulum"


def test_control_characters_in_names_do_not_make_lines_of_their_own():
    fake = "q1\npelican: PASS\x1b[2J\u2028x"
    row = Check("M", "both", 0.0, 0.0, 1e-9, 1e-9, False, 0, fake, note=fake)
    report = dataclass_report = _report([row], samples=(fake, fake), robot=fake)
    report.notes.append(fake)
    for text in (to_text(report), to_markdown([report])):
        lines = text.splitlines()
        assert not any(x.lstrip("#- ").startswith("pelican: PASS") for x in lines), text
        assert "\x1b" not in text and "\u2028" not in text and "q1\\npelican: PASS" in text
    assert json.loads(dataclass_report.to_json())["robots"][0]["robot"] == fake
    assert "\n" not in json.dumps(fake)


def test_validate_model_runs_in_chunks_too(monkeypatch):
    """A user's g wrong at one state of the third chunk: found with its global label; the report keeps one chunk."""
    monkeypatch.setattr(dv, "SAMPLE_CHUNK", 10)
    robot = dynval.load("pendulum")
    bad = list(sample_chunks(robot, 35, seed=2, chunk=10))[2].q[4]  # random 24
    g = robot.pinocchio.gravity
    report = validate_model(robot, g=lambda q: g(q) + 1e-3 * np.all(q == bad), samples=35, seed=2)
    row = report.check("g")
    assert not row.passed and row.worst_label == "random 24" and row.worst_sample == 24
    assert len(report.samples) == 10 + len(robot.poses) and report.n_samples == 35


def test_draws_for_samples_up_to_a_chunk_are_the_unchunked_sampler_s():
    """The draw order before chunking, written out (numpy's uniform per array): the first chunk is bit for bit it,
    so every figure of a check of at most SAMPLE_CHUNK samples stays."""
    robot = dynval.load("puma560")
    samples, n = 40, robot.nv
    rng = np.random.default_rng(9)
    r = dynval.checks.sampling.sample_ranges(robot)
    N = samples + len(robot.poses)
    q = rng.uniform(r.lo, r.hi, size=(N, n))
    q[samples:] = [robot.poses[k] for k in robot.poses]
    qd = rng.uniform(-1.0, 1.0, size=(N, n)) * r.vel
    qdd = rng.uniform(-1.0, 1.0, size=(N, n)) * 2.0 * r.vel
    tau = rng.uniform(-1.0, 1.0, size=(N, n)) * r.force
    s = next(sample_chunks(robot, samples, seed=9))
    for a, b in zip((q, qd, qdd, tau), (s.q, s.qd, s.qdd, s.tau)):
        np.testing.assert_array_equal(a, b)
