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
