"""The equivalence suite: every catalogue robot x every quantity, and the zoo.

One seeded ``dynval.validate`` run per robot (1000 samples + named poses), then one
test per report row, with ids like ``pelican-M`` or ``puma560-Mdot - 2C skew[lagrangian]``.
"""

import functools

import pytest

import dynval
from dynval.checks.validate import validate
from dynval.model.catalogue import example_robot_data as erd
from references import CATALOGUE, MUJOCO_REFUSES, ZOO_UNCHECKABLE

COMPARED = ["M", "Mdot", "C qd", "g", "h", "tau", "qdd", "T", "V", "B qd + K q", "C", "frames"]
PROPERTIES = ["M symmetric", "M positive definite", "Mdot - 2C skew", "T = 1/2 qd^T M qd",
              "h = C qd + g", "g = dV/dq (finite diff.)"]
COMPARED += ["pi (URDF)", "Y"]  # the inertial parameters as each engine read them, the regressors
PROPERTIES += ["Y pi = tau"]
ROWS = [(q, "both") for q in COMPARED] + [(p, e) for e in ("pinocchio", "lagrangian") for p in PROPERTIES]


@functools.cache
def report_for(name, samples=1000):
    return validate(name, samples=samples, seed=0)


@pytest.mark.parametrize("quantity, checked_on", ROWS, ids=[q if e == "both" else f"{q}[{e}]" for q, e in ROWS])
@pytest.mark.parametrize("name", CATALOGUE)
def test_catalogue(name, quantity, checked_on):
    check = report_for(name).check(quantity, checked_on)
    assert check.passed, f"{name}: {check}"


def test_report_covers_every_row():
    assert {(c.quantity, c.engine) for c in report_for("pelican").checks} == set(ROWS)


@pytest.mark.slow
@pytest.mark.parametrize("name", list(erd.ZOO))
def test_zoo(name):
    """Every URDF example-robot-data ships passes with its own base (floating or fixed, mimic joints as such),
    or is refused with its specific reason (tests/references.py ZOO_UNCHECKABLE)."""
    if name in ZOO_UNCHECKABLE:
        with pytest.raises(dynval.DynvalError, match=ZOO_UNCHECKABLE[name]):
            report_for(name, samples=50)
        return
    report = report_for(name, samples=50)
    assert report.passed, str(report)


THREE = ("pinocchio", "lagrangian", "mujoco")


def passes_or_is_refused_by_mujoco(name, target, samples, engines=None):
    """The check of ``target`` with three engines passes on every pair, or MuJoCo's compiler refuses it with the
    reason tests/references.py names for ``name``."""
    if name in MUJOCO_REFUSES:
        with pytest.raises(dynval.DynvalError, match=MUJOCO_REFUSES[name]):
            validate(target, samples=samples, engines=engines)
        return
    report = validate(target, samples=samples, engines=engines)
    assert report.passed, str(report)
    assert {c.engine for c in report.checks} >= {"both", "mujoco vs pinocchio", "mujoco vs lagrangian"}


@pytest.mark.parametrize("name", CATALOGUE)
def test_catalogue_as_mjcf_passes_with_three_engines(name, tmp_path):
    """Each catalogue robot written as MJCF (``dynval mjcf``) and checked as a user's MJCF file is (three engines by
    default: Pinocchio's MJCF parser, MuJoCo's compiler for the Lagrangian side, MuJoCo's engine), or refused by
    MuJoCo's compiler with its reason (puma560's published link 3 breaks the triangle inequality)."""
    path = tmp_path / f"{name}.xml"
    path.write_text(dynval.model.catalogue.get(name).render_mjcf())
    passes_or_is_refused_by_mujoco(name, path, 50)


@pytest.mark.parametrize("name", CATALOGUE)
def test_catalogue_urdf_passes_with_three_engines(name):
    """Each catalogue robot's URDF with MuJoCo added (its URDF importer)."""
    passes_or_is_refused_by_mujoco(name, name, 50, THREE)


@pytest.mark.slow
@pytest.mark.parametrize("name", [n for n in erd.ZOO if n not in ZOO_UNCHECKABLE])
def test_zoo_with_mujoco(name):
    """Every checkable URDF of example-robot-data with MuJoCo added (its URDF importer)."""
    passes_or_is_refused_by_mujoco(name, name, 20, THREE)


def test_zoo_holds_every_file_once():
    """The zoo is the models directory walked: every *.urdf exactly once, under a unique name."""
    files = sorted(p.relative_to(erd.models_dir()).as_posix() for p in erd.models_dir().rglob("*.urdf"))
    assert sorted(e.path for e in erd.ZOO.values()) == files and len(files) >= 69
    assert set(ZOO_UNCHECKABLE) <= set(erd.ZOO)
    assert {"solo12", "talos", "anymal", "go2", "g1", "panda"} <= set(erd.ZOO)
    assert not erd.ZOO["g1"].fixed_base and erd.ZOO["panda"].fixed_base


def test_validation_is_reproducible():
    a, b = validate("anthropomorphic3", samples=50, seed=7), validate("anthropomorphic3", samples=50, seed=7)
    assert a.to_dict() == b.to_dict()
    c = validate("anthropomorphic3", samples=50, seed=8)
    assert a.to_dict()["checks"] != c.to_dict()["checks"]
