"""The catalogue: URDFs in sync, parameters, DH conversion."""

import math
from pathlib import Path

import numpy as np
import pytest

import dynval
from dynval.errors import DynvalError, ParameterError, UnknownRobotError
from dynval.model import catalogue
from dynval.model.catalogue.dh import DHRow, dh_to_spec
from dynval.model.catalogue.urdf_writer import render

URDF_DIR = Path(__file__).resolve().parents[1] / "urdf"


@pytest.mark.parametrize("name", list(catalogue.definitions()))
def test_checked_in_urdf_matches_generator(name):
    """urdf/NAME.urdf is what the generator renders now (regenerate: dynval urdf --all -o urdf)."""
    assert (URDF_DIR / f"{name}.urdf").read_text() == catalogue.get(name).render()


def test_no_stray_urdf_files():
    assert sorted(p.stem for p in URDF_DIR.glob("*.urdf")) == sorted(catalogue.definitions())


def test_required_robots_are_in_the_catalogue():
    required = {"lecture_example1", "spring_mass_damper", "pendulum", "pelican", "cartesian3",
                "anthropomorphic3", "scara", "puma560", "branching_tree"}
    assert required <= set(catalogue.definitions())


def test_parametric_variant_changes_the_model():
    robot = dynval.load("lecture_example1", phi=0.3, m2=2.0, l2=0.7)
    M = robot.lagrangian.mass_matrix([0.0])
    assert M[0, 0] == pytest.approx(2.0 * 0.7**2 * math.cos(0.3) ** 2, rel=1e-12, abs=0.0)
    assert robot.params["phi"] == 0.3


@pytest.mark.parametrize("kwargs, message", [
    ({"m9": 1.0}, "no parameter 'm9'"),
    ({"m2": "heavy"}, "must be a number"),
    ({"m2": float("nan")}, "must be finite"),
], ids=["unknown-parameter", "not-a-number", "nan"])
def test_bad_parameters_are_refused(kwargs, message):
    with pytest.raises(ParameterError, match=message):
        dynval.load("pelican", **kwargs)


def test_unknown_robot_suggests_close_names():
    with pytest.raises(UnknownRobotError, match="did you mean 'pelican'"):
        dynval.load("pelikan")
    with pytest.raises(DynvalError, match="did you mean 'ur5'"):
        dynval.load("ur55")


def test_spring_and_gain_are_catalogue_data_and_said_so_in_the_urdf():
    robot = dynval.load("spring_mass_damper")
    text = robot.urdf_path.read_text()
    assert "spring stiffness k = 0.1 N/m" in text and "input gain p = 1" in text
    assert robot.stiffness.tolist() == [0.1] and robot.input_gain.tolist() == [1.0]
    assert robot.model.damping.tolist() == [0.5]
    assert robot.model.mass.tolist() == [10.0]


def test_puma_armature_is_rotor_inertia_times_gear_ratio_squared():
    """Corke & Armstrong-Helouvry (ICRA 1994) Jm and G, as armature Jm G^2, read back from the URDF."""
    Jm = [200e-6, 200e-6, 200e-6, 33e-6, 33e-6, 33e-6]
    G = [-62.6111, 107.815, -53.7063, 76.0364, 71.923, 76.686]
    robot = dynval.load("puma560")
    np.testing.assert_allclose(robot.model.armature, [j * g * g for j, g in zip(Jm, G)], rtol=1e-12, atol=0.0)
    np.testing.assert_allclose(robot.pinocchio.model.armature, robot.model.armature, rtol=0.0, atol=0.0)


def _dh_chain_T(rows, q, convention):
    """Product of DH transforms written out directly (independent of dh.py)."""
    def rz(t):
        c, s = math.cos(t), math.sin(t)
        return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])

    def rx(t):
        c, s = math.cos(t), math.sin(t)
        return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])

    def tr(x, z):
        T = np.eye(4)
        T[0, 3], T[2, 3] = x, z
        return T

    T = np.eye(4)
    frames = []
    for r, qi in zip(rows, q):
        theta = r.theta + (qi if r.joint == "revolute" else 0.0)
        d = r.d + (qi if r.joint == "prismatic" else 0.0)
        if convention == "standard":
            T = T @ rz(theta) @ tr(0, d) @ tr(r.a, 0) @ rx(r.alpha)
        else:
            T = T @ rx(r.alpha) @ tr(r.a, 0) @ rz(theta) @ tr(0, d)
        frames.append(T.copy())
    return frames


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_dh_converter_places_com_at_the_dh_frame(convention, tmp_path, rng):
    rows = [
        DHRow(a=0.1, alpha=math.pi / 2, d=0.3, theta=0.2, mass=2.0, com=(0.05, -0.02, 0.1)),
        DHRow(a=0.4, alpha=-0.3, d=0.05, joint="prismatic", mass=1.5, com=(-0.1, 0.03, 0.0), lower=0.0, upper=0.5),
        DHRow(a=0.2, alpha=0.7, d=-0.1, theta=-0.4, mass=1.0, com=(0.0, 0.02, -0.05)),
    ]
    path = tmp_path / "dh.urdf"
    path.write_text(render(dh_to_spec("dh_test", rows, convention)))
    robot = dynval.load(str(path))
    from dynval.engines.lagrange.kinematics import forward_kinematics

    for q in rng.uniform(-1, 1, (5, 3)):
        kin = forward_kinematics(robot.model, q[None])
        for i, T in enumerate(_dh_chain_T(rows, q, convention)):
            np.testing.assert_allclose(kin.c[0, i], (T @ np.append(rows[i].com, 1.0))[:3], rtol=0.0, atol=1e-12)


def test_standard_and_modified_dh_describe_the_same_arm(tmp_path, rng):
    """A planar 2R arm in both conventions: same M(q) from Pinocchio."""
    std = [DHRow(a=0.5, alpha=0.0, d=0.0, mass=2.0, com=(-0.25, 0, 0), inertia=(0.01, 0, 0, 0.05, 0, 0.05)),
           DHRow(a=0.4, alpha=0.0, d=0.0, mass=1.0, com=(-0.2, 0, 0), inertia=(0.01, 0, 0, 0.03, 0, 0.03))]
    mod = [DHRow(a=0.0, alpha=0.0, d=0.0, mass=2.0, com=(0.25, 0, 0), inertia=(0.01, 0, 0, 0.05, 0, 0.05)),
           DHRow(a=0.5, alpha=0.0, d=0.0, mass=1.0, com=(0.2, 0, 0), inertia=(0.01, 0, 0, 0.03, 0, 0.03))]
    robots = []
    for name, rows, conv in (("std", std, "standard"), ("mod", mod, "modified")):
        p = tmp_path / f"{name}.urdf"
        p.write_text(render(dh_to_spec(name, rows, conv)))
        robots.append(dynval.load(str(p)))
    q = rng.uniform(-2, 2, (6, 2))
    np.testing.assert_allclose(robots[0].pinocchio.mass_matrix(q), robots[1].pinocchio.mass_matrix(q),
                               rtol=1e-12, atol=1e-14)
