"""API input: wrong shapes, NaN, inf and mixed batch/single are refused by name."""

import numpy as np
import pytest

import dynval
from dynval.errors import DynvalError, InputError, ParameterError
from dynval.foundation.inputs import check_horizon, finite_float, finite_vector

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


def test_a_passive_force_that_overflows_is_refused_by_name():
    """Finite q, qd and tau whose B qd + K q overflows (damping 0.05 x 1.6e308): Pinocchio's forward dynamics refuses
    the net force by name (the adapter checks its own arrays once: ABA on it returned -inf silently)."""
    robot = dynval.load("spring_mass_damper")
    with pytest.raises(InputError, match=r"^tau - B qd - K q contains NaN or inf"), np.errstate(over="ignore"):
        robot.pinocchio.forward_dynamics([0.0], [1.6e308], [-1.6e308])


def test_parameters_only_for_catalogue_robots():
    with pytest.raises(DynvalError, match="catalogue robots only"):
        dynval.load("ur5", m1=2.0)


# --------------------------------------------------------------------------- the one number parser
@pytest.mark.parametrize("value, expected", [("2.5", 2.5), (3, 3.0), (" -1e-3 ", -1e-3), (np.float32(0.5), 0.5)])
def test_finite_float_accepts_numbers(value, expected):
    assert finite_float(value, "x") == expected


@pytest.mark.parametrize("value, message", [
    ("abc", "x must be a number, got 'abc'"),
    (None, "x must be a number, got None"),
    ([1.0], "x must be a number, got [1.0]"),
    ("nan", "x must be finite, got 'nan'"),
    (float("-inf"), "x must be finite, got -inf"),
    ("1e400", "x must be finite, got '1e400'"),
])
def test_finite_float_refuses_in_one_line(value, message):
    with pytest.raises(ParameterError) as info:
        finite_float(value, "x")
    assert str(info.value) == message


def test_finite_float_error_class_and_templates():
    with pytest.raises(InputError, match=r"^--q0: 'z' is not a number$"):
        finite_float("z", "--q0", error=InputError, not_a_number="{name}: {value!r} is not a number")


@pytest.mark.parametrize("call, message", [
    (lambda: dynval.load("pelican", m2="heavy"), "parameter 'm2' of 'pelican' must be a number, got 'heavy'"),
    (lambda: dynval.load("pelican", m2="inf"), "parameter 'm2' of 'pelican' must be finite, got 'inf'"),
    (lambda: check_horizon("soon"), "t_end must be a positive number of seconds, got 'soon'"),
    (lambda: check_horizon(float("nan"), "--t-end"), "--t-end must be a positive, finite number of seconds, got nan"),
    (lambda: check_horizon(0), "t_end must be a positive, finite number of seconds, got 0"),
    (lambda: check_horizon(1e6), "t_end = 1e+06 s is longer than dynval integrates (100000 s)"),
])
def test_users_of_the_parser_keep_their_messages(call, message):
    """catalogue parameters, horizons (and, in test_cli*.py, the CLI vectors) all parse through finite_float."""
    with pytest.raises(ParameterError) as info:
        call()
    assert str(info.value) == message


def test_finite_vector_names_the_argument():
    np.testing.assert_array_equal(finite_vector([1, 2], "q0", 2), [1.0, 2.0])
    with pytest.raises(InputError, match=r"^q0 must have shape \(2,\) for 'pelican', got shape \(3,\)$"):
        finite_vector([1, 2, 3], "q0", 2, "pelican")
    with pytest.raises(InputError, match=r"^tau must be 1 number, got \['x'\]$"):
        finite_vector(["x"], "tau", 1)
    with pytest.raises(InputError, match="^qd0 contains NaN or inf$"):
        finite_vector([np.inf], "qd0", 1)
