"""Shared fixtures: catalogue robots and example-robot-data arms, with readable ids."""

import numpy as np
import pytest

import dynval
from dynval import catalogue
from dynval.catalogue import example_robot_data as erd

CATALOGUE = list(catalogue.definitions())
ZOO_FIXED = [name for name, e in erd.ZOO.items() if e.fixed_base]


@pytest.fixture(scope="session", params=CATALOGUE)
def robot(request):
    """Each catalogue robot with default parameters."""
    return dynval.load(request.param)


@pytest.fixture(scope="session", params=ZOO_FIXED)
def zoo_robot(request):
    """Each fixed-base example-robot-data model."""
    return dynval.load(request.param)


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


def random_states(robot, rng, N=8):
    """Random (q, qd, qdd) batches of shape (N, n) in a moderate range."""
    n = robot.nq
    return (rng.uniform(-1.5, 1.5, (N, n)), rng.uniform(-2, 2, (N, n)), rng.uniform(-3, 3, (N, n)))
