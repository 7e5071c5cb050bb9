"""Shared fixtures: catalogue robots, example-robot-data arms and the two engines, with readable ids.

Helpers and references shared by several test modules live in tests/references.py.
"""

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


def _runs_compiled_core(item) -> bool:
    if item.get_closest_marker("compiled_core"):
        return True
    if item.path.name not in COMPILED_CORE_TESTS:
        return False
    names = COMPILED_CORE_TESTS[item.path.name]
    return names is None or getattr(item, "originalname", item.name) in names


def pytest_collection_modifyitems(items):
    """Every test that runs the compiled core goes to one pytest-xdist worker (``--dist loadgroup``, group
    "compiled-core"): from an empty cache the core compiles once per run (18-60 s), not once per worker."""
    for item in items:
        if _runs_compiled_core(item):
            item.add_marker(pytest.mark.xdist_group("compiled-core"))


#: tests of other helpers' modules that assert on the compiled core's signatures after calling the engine (whose
#: "auto" rule gives 9 states numpy): they passed only after an earlier test of the same process had loaded the
#: core, and failed alone or on an xdist worker that had not; DYNVAL_CORE=compiled is what they mean to run
FORCED_COMPILED = {("test_compiled_cache.py", "test_any_input_layout_or_dtype_runs_the_one_compiled_core")}


@pytest.fixture(autouse=True)
def _forced_compiled_core(request, monkeypatch):
    """DYNVAL_CORE=compiled for the tests of :data:`FORCED_COMPILED`."""
    if (request.node.path.name, getattr(request.node, "originalname", request.node.name)) in FORCED_COMPILED:
        monkeypatch.setenv("DYNVAL_CORE", "compiled")
