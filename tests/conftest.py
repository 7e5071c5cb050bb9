"""Shared fixtures: catalogue robots, example-robot-data arms and the two engines, with readable ids.

Helpers and references shared by several test modules live in tests/references.py.
"""

import os

import numpy as np
import pytest

import dynval
from references import CATALOGUE, ENGINE_NAMES, ZOO_FIXED


@pytest.fixture(scope="session", params=CATALOGUE)
def robot(request):
    """Each catalogue robot with default parameters."""
    return dynval.load(request.param)


@pytest.fixture(scope="session", params=ZOO_FIXED)
def zoo_robot(request):
    """Each fixed-base example-robot-data model (tests using it are marked slow)."""
    return dynval.load(request.param)


@pytest.fixture(params=ENGINE_NAMES, ids=ENGINE_NAMES)
def engine(request):
    """The name of each engine, "pinocchio" and "lagrangian": ``getattr(robot, engine)``
    is that engine of any robot (the ``robot`` fixture's, or one a test loads itself)."""
    return request.param


@pytest.fixture
def rng():
    """A seeded generator, fresh for each test (so each test's draws do not depend on the others)."""
    return np.random.default_rng(12345)


#: the tests that run the compiled core (dynval.engines.lagrange.composite), by module: every test (None), or these
#: functions; a test elsewhere that runs it (DYNVAL_CORE=compiled, or work the "auto" rule of
#: dynval.engines.lagrange.core_choice gives it) carries the ``compiled_core`` marker
COMPILED_CORE_TESTS = {
    "test_composite.py": None,
    "test_composite_numpy.py": None,
    "test_compiled_cache.py": {"test_any_input_layout_or_dtype_runs_the_one_compiled_core",
                               "test_core_tables_and_flags_of_any_dtype_run_the_one_compiled_core"},
}
#: the tests that derive a catalogue robot's equations symbolically (dynval.engines.symbolic, cached per process:
#: anthropomorphic3's derivation is 12 s of CPU, which four tests on two workers paid once each)
SYMBOLIC_TESTS = {
    "test_symbolic.py": None,
    "test_cli_symbolic.py": None,
    "test_regressor.py": {"test_base_parameter_counts", "test_symbolic_regressor_is_pinocchios",
                          "test_pelican_base_parameters_are_kellys"},
}


def _listed(item, tests: dict) -> bool:
    if item.path.name not in tests:
        return False
    names = tests[item.path.name]
    return names is None or getattr(item, "originalname", item.name) in names


def _runs_compiled_core(item) -> bool:
    return bool(item.get_closest_marker("compiled_core")) or _listed(item, COMPILED_CORE_TESTS)


def pytest_collection_modifyitems(items):
    """Tests that share costly per-process work go to one pytest-xdist worker each (``--dist loadgroup``): every
    test that runs the compiled core (group "compiled-core": from an empty cache the core compiles once per run,
    not once per worker), and every symbolic derivation's (group "symbolic")."""
    for item in items:
        if _runs_compiled_core(item):
            item.add_marker(pytest.mark.xdist_group("compiled-core"))
        elif _listed(item, SYMBOLIC_TESTS):
            item.add_marker(pytest.mark.xdist_group("symbolic"))


#: tests of other helpers' modules that assert on the compiled core's signatures after calling the engine (whose
#: "auto" rule gives 9 states numpy): they passed only after an earlier test of the same process had loaded the
#: core, and failed alone or on an xdist worker that had not; DYNVAL_CORE=compiled is what they mean to run
FORCED_COMPILED = {("test_compiled_cache.py", "test_any_input_layout_or_dtype_runs_the_one_compiled_core")}


@pytest.fixture(autouse=True)
def _forced_compiled_core(request, monkeypatch):
    """DYNVAL_CORE=compiled for the tests of :data:`FORCED_COMPILED`."""
    if (request.node.path.name, getattr(request.node, "originalname", request.node.name)) in FORCED_COMPILED:
        monkeypatch.setenv("DYNVAL_CORE", "compiled")


#: whether this process has loaded (or compiled) the compiled core for the ``compiled_core`` tests
_CORE_LOADED: list[bool] = []


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_setup(item):
    """Before the first test marked ``compiled_core`` (experiments whose "auto" rule takes the compiled core when
    the disk cache holds it) and before its fixtures (module-scoped ones run experiments too), the core is loaded,
    or compiled into an empty cache, once per process: those tests then run as on a machine whose cache holds it,
    whatever the order of the run (from an empty cache, a step response that ran before the compile took 18 s in
    numpy, 2 s after it). Not under DYNVAL_CORE=numpy, which never compiles."""
    if _CORE_LOADED or not item.get_closest_marker("compiled_core"):
        return
    _CORE_LOADED.append(True)
    if os.environ.get("DYNVAL_CORE", "auto").strip().lower() == "numpy":
        return
    with pytest.MonkeyPatch.context() as forced:
        forced.setenv("DYNVAL_CORE", "compiled")
        pelican = dynval.load("pelican").lagrangian
        q = np.zeros((1, pelican.nq))
        pelican.terms(q, q, q, q)
        pelican.gravity_jacobian(q)
