"""API input: wrong shapes, NaN, inf and mixed batch/single are refused by name."""

import numpy as np
import pytest

import dynval
from dynval.errors import DynvalError, InputError

ENGINES = ["pinocchio", "lagrangian"]


@pytest.fixture(scope="module")
def pelican():
    return dynval.load("pelican")


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("call, message", [
    (lambda e: e.mass_matrix([0.0, 0.0, 0.0]), r"q has shape \(3,\); expected \(2,\) or \(N, 2\)"),
    (lambda e: e.mass_matrix(np.zeros((2, 2, 2))), r"q has shape \(2, 2, 2\)"),
    (lambda e: e.gravity([np.nan, 0.0]), "q contains NaN or inf"),
    (lambda e: e.inverse_dynamics([0, 0], [0, np.inf], [0, 0]), "qd contains NaN or inf"),
    (lambda e: e.inverse_dynamics([0, 0], np.zeros((3, 2)), [0, 0]), "mix a single configuration and a batch"),
    (lambda e: e.forward_dynamics(np.zeros((3, 2)), np.zeros((4, 2)), np.zeros((3, 2))), "batches of different sizes"),
    (lambda e: e.kinetic_energy("ab", [0, 0]), "q must be a numeric array"),
])
def test_bad_arrays(pelican, engine, call, message):
    with pytest.raises(InputError, match=message) as info:
        call(getattr(pelican, engine))
    assert isinstance(info.value, ValueError) and isinstance(info.value, DynvalError)


def test_parameters_only_for_catalogue_robots():
    with pytest.raises(DynvalError, match="catalogue robots only"):
        dynval.load("ur5", m1=2.0)
