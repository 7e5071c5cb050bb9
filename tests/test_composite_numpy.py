"""The core's numpy execution (dynval.engines.lagrange.composite_numpy) against its compiled one, and the rule that
picks between them (dynval.engines.lagrange.core_choice).

The two executions compute the same sums on the same tables (the compiled loops scalar by scalar, numpy over
arrays of samples, its spatial inertias as 6x6 matrices where the loops use ten numbers); tests/test_composite.py
holds the compiled one to the numpy reference modules (CoM Jacobians). Here every term of every catalogue
robot, three floating bases and two mimic trees agree to 1e-12 of their family's size.
"""

import os
import subprocess
import sys

import numpy as np
import pytest

import dynval
from dynval.engines.lagrange import composite, composite_numpy, core_choice
from dynval.errors import InputError

#: the terms by family: inertial (kg m^2, their rates) and gravitational (N m, J)
INERTIAL, GRAVITATIONAL = ("M", "R", "P", "Mdot", "T"), ("g", "dg", "V")
ALL = dict(derivatives=True, gravity_jacobian=True)


def _batch(eng, N, rng):
    """N random states (q (N, nq), qd (N, nv)) of an engine, unit quaternions on a floating base."""
    q = rng.uniform(-1.5, 1.5, (N, eng.nq))
    if eng.floating:
        q[:, 3:7] /= np.linalg.norm(q[:, 3:7], axis=1, keepdims=True)
    return q, rng.uniform(-2.0, 2.0, (N, eng.nv))


def _both(eng, q, qd, **kw):
    """(numpy's terms, the compiled core's) of one batch, as the engine calls them."""
    args = (eng.tables, q, qd, eng.gravity_vector, eng.model.floating_origin)
    return composite_numpy.terms(*args, **kw), composite.terms(*args, **kw)


def assert_executions_agree(eng, rng, N=37):
    got, want = _both(eng, *_batch(eng, N, rng), **ALL)
    assert set(got) == set(want) == set(INERTIAL + GRAVITATIONAL)
    weight = eng.model.mass.sum() * np.linalg.norm(eng.gravity_vector)
    scales = {INERTIAL: max(np.abs(want[k]).max() for k in INERTIAL),
              GRAVITATIONAL: max(np.abs(want[k]).max() for k in GRAVITATIONAL) + weight}
    for family, scale in scales.items():
        for k in family:
            assert got[k].shape == want[k].shape, k
            np.testing.assert_allclose(got[k], want[k], rtol=1e-12, atol=1e-13 * scale, err_msg=k)


def test_numpy_execution_matches_the_compiled_core(robot, rng):
    assert_executions_agree(robot.lagrangian, rng)


@pytest.mark.parametrize("name", ["solo12", "talos", "anymal"])
def test_numpy_execution_matches_on_floating_bases(name, rng):
    """The chart's terms among the six base coordinates (halved sdot, the E_ab term of P and dg/dq)."""
    eng = dynval.load(name).lagrangian
    assert eng.floating
    assert_executions_agree(eng, rng)


@pytest.mark.parametrize("name", ["panda", "baxter"])
def test_numpy_execution_matches_with_mimic_joints(name, rng):
    """Independent coordinates, x = G q + b: repeated entries of M (panda's fingers) and G^T X G scatters."""
    eng = dynval.load(name).lagrangian
    assert eng.G is not None
    assert_executions_agree(eng, rng, N=1100)  # more than one numpy pass (SAMPLES_PER_PASS)


def test_configuration_terms_alone_and_the_empty_batch(rng):
    eng = dynval.load("ur5").lagrangian
    q, qd = _batch(eng, 5, rng)
    alone, _ = _both(eng, q, None)
    full, _ = _both(eng, q, qd, derivatives=True)
    assert set(alone) == {"M", "g", "V"} and set(full) == {"M", "g", "V", "T", "R", "P", "Mdot"}
    for k in alone:
        np.testing.assert_array_equal(alone[k], full[k])
    empty, want = _both(eng, q[:0], qd[:0], **ALL)
    assert {k: v.shape for k, v in empty.items()} == {k: v.shape for k, v in want.items()}


def test_a_wrong_batch_shape_names_the_expected_one():
    eng = dynval.load("ur5").lagrangian
    with pytest.raises(ValueError, match=r"q is \(N, 6\)"):
        composite_numpy.terms(eng.tables, np.zeros((2, 5)), None, eng.gravity_vector)
    with pytest.raises(ValueError, match=r"qd is \(2, 6\)"):
        composite_numpy.terms(eng.tables, np.zeros((2, 6)), np.zeros((2, 5)), eng.gravity_vector)


# ----------------------------------------------------------------------------- the rule
@pytest.mark.parametrize("cached", [False, True])
def test_the_planned_work_decides_and_not_the_history(cached, monkeypatch):
    """A batch alone, or the work planned around it, goes to numpy up to LOAD_SECONDS of estimated numpy time,
    to the compiled core past COMPILE_SECONDS, and in between to the compiled core only when the disk cache
    holds it; nothing accumulates from batch to batch."""
    monkeypatch.delenv("DYNVAL_CORE", raising=False)
    monkeypatch.setattr(core_choice, "compiled_core_cached", lambda: cached)
    tab = dynval.load("talos").lagrangian.tables
    per_batch = core_choice.numpy_seconds(tab, 1000, velocities=True)
    assert per_batch < core_choice.LOAD_SECONDS < core_choice.COMPILE_SECONDS  # a check's 1000 samples: numpy
    states = {k: int(1000 * f / per_batch) for k, f in (("between", 0.5 * (core_choice.LOAD_SECONDS
                                                                        + core_choice.COMPILE_SECONDS)),
                                                        ("past", 2.0 * core_choice.COMPILE_SECONDS))}
    assert core_choice.LOAD_SECONDS < core_choice.numpy_seconds(tab, states["between"], True) \
        < core_choice.COMPILE_SECONDS < core_choice.numpy_seconds(tab, states["past"], True)
    between = composite if cached else composite_numpy
    for _ in range(3 * int(core_choice.COMPILE_SECONDS / per_batch)):  # more than the price, batch by batch
        assert core_choice.execution(tab, 1000, True) is composite_numpy
    assert core_choice.execution(tab, states["between"], True) is between
    assert core_choice.execution(tab, states["past"], True) is composite
    with core_choice.planned(2 * core_choice.COMPILE_SECONDS):
        assert core_choice.execution(tab, 1, False) is composite
        with core_choice.planned(0.5 * core_choice.LOAD_SECONDS):  # the innermost plan
            assert core_choice.execution(tab, states["past"], True) is composite_numpy
        with core_choice.planned(0.5 * (core_choice.LOAD_SECONDS + core_choice.COMPILE_SECONDS)):
            assert core_choice.execution(tab, 1, True) is between
    assert core_choice.execution(tab, 1000, True) is composite_numpy


def test_a_plan_counts_only_lagrangian_engines():
    robot = dynval.load("ur5")
    expected = core_choice.numpy_seconds(robot.lagrangian.tables, 500, True)
    assert core_choice.engine_seconds(robot.lagrangian, 500) == expected
    assert core_choice.engine_seconds(robot.pinocchio, 500) == 0.0


def test_the_estimate_grows_with_the_tree_and_the_batch():
    small, large = (dynval.load(n).lagrangian.tables for n in ("pelican", "talos"))
    for tab in (small, large):
        assert core_choice.numpy_seconds(tab, 1000, True) > core_choice.numpy_seconds(tab, 10, True)
        assert core_choice.numpy_seconds(tab, 1000, True) > core_choice.numpy_seconds(tab, 1000, False)
    assert core_choice.numpy_seconds(large, 1000, True) > 10 * core_choice.numpy_seconds(small, 1000, True)


@pytest.mark.parametrize("setting, expected", [("numpy", composite_numpy), ("compiled", composite),
                                               (" Compiled ", composite)])
def test_dynval_core_fixes_the_execution(setting, expected, monkeypatch):
    monkeypatch.setenv("DYNVAL_CORE", setting)
    tab = dynval.load("pelican").lagrangian.tables
    big = int(1e9)  # past the compile's price: "numpy" keeps numpy all the same
    assert core_choice.execution(tab, big if expected is composite_numpy else 1, True) is expected


def test_a_bad_dynval_core_is_one_line_naming_it(monkeypatch):
    monkeypatch.setenv("DYNVAL_CORE", "fast")
    with pytest.raises(InputError, match=r"^DYNVAL_CORE='fast': expected one of auto, numpy, compiled$"):
        core_choice.execution(dynval.load("pelican").lagrangian.tables, 1, True)


def test_a_check_does_not_import_numba(tmp_path):
    """A first check of a catalogue robot needs no compile: numba is not even imported (a fresh process,
    an empty numba cache)."""
    script = ("import sys, dynval; report = dynval.validate(dynval.load('panda'), samples=1000); "
              "print(report.passed, 'numba' in sys.modules)")  # and a plan of a million samples would compile
    env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "DYNVAL_CORE"))}
    env.update(NUMBA_CACHE_DIR=str(tmp_path / "numba"), DYNVAL_CACHE_DIR=str(tmp_path / "dynval"))
    out = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["True", "False"]
    assert "compiling" not in out.stderr



@pytest.mark.parametrize("setting", ["numpy", "compiled"])
@pytest.mark.parametrize("name", ["panda", "talos"])
def test_mass_matrix_out_in_either_execution(setting, name, monkeypatch, rng):
    """engine.mass_matrix(q, out=M): M written into the caller's array, which is returned, the numbers of a fresh
    M in the same execution (panda's mimic finger adds into entries; talos's M is not dense: a NaN-filled out is
    zeroed where no pair writes)."""
    monkeypatch.setenv("DYNVAL_CORE", setting)
    eng = dynval.load(name).lagrangian
    q, _ = _batch(eng, 9, rng)
    buffer = np.full((9, eng.nv, eng.nv), np.nan)
    got = eng.mass_matrix(q, out=buffer)
    assert got is buffer
    np.testing.assert_array_equal(buffer, eng.mass_matrix(q))
    with pytest.raises(InputError, match=r"out= must be an ndarray of shape \(9, "):
        eng.mass_matrix(q, out=buffer[:3])


@pytest.mark.parametrize("cached, parallel", [(False, False), (False, True), (True, False)])
def test_a_compile_is_announced_before_it_starts(cached, parallel, monkeypatch, capsys):
    """The first batch that goes to the compiled core says so on stderr, with the expected time (shorter when the
    second entry point compiles in a child process meanwhile), when the disk cache has no compiled core; once per
    process, and never when the cache has it."""
    from dynval.engines.lagrange import jit_cache

    monkeypatch.setattr(core_choice, "_COMPILED", [])
    monkeypatch.setattr(jit_cache, "is_cached", lambda dispatcher: cached)
    monkeypatch.setattr(composite, "compiles_in_parallel", lambda: parallel)
    monkeypatch.setenv("DYNVAL_CORE", "compiled")
    tab = dynval.load("pelican").lagrangian.tables
    assert core_choice.execution(tab, 1, True) is composite
    assert core_choice.execution(tab, 1, True) is composite
    err = capsys.readouterr().err.splitlines()
    seconds = core_choice.PARALLEL_COMPILE_SECONDS if parallel else core_choice.COMPILE_SECONDS
    assert seconds < 30.0  # issue 21: a compile is said on stderr with its time, and takes <= 10 s (in parallel)
    expected = [] if cached else [f"dynval: note: compiling the Lagrangian core (about "
                                  f"{seconds:.0f} s, once per machine, for work that would take "
                                  "longer in numpy; DYNVAL_CORE=numpy never compiles)"]
    assert err == expected
