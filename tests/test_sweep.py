"""Sweeps: one result per target, in order, the same on every executor; reports, not arrays, come back."""

import concurrent.futures as cf
import json
import os
import subprocess
import sys

import pytest

import dynval
from dynval.checks.sweep import SweepResult, sweep
from dynval.model.catalogue import example_robot_data as erd

TARGETS = ["pelican", "no_such_robot", "solo12", "panda"]


def _essence(results):
    """What must not depend on the executor: names, sizes, verdicts, reasons and every number of every row."""
    return [(r.robot, r.nq, r.nv, r.floating_base, r.mimic_joints, r.passed, r.reason,
             None if r.report is None else [(c.quantity, c.engine, c.max_abs, c.max_rel, c.worst_sample)
                                            for c in r.report.checks]) for r in results]


@pytest.fixture(scope="module")
def in_threads():
    with cf.ThreadPoolExecutor(2) as pool:
        return sweep(TARGETS, pool, samples=30, seed=3)


def test_results_come_in_target_order_with_reasons(in_threads):
    assert [r.robot for r in in_threads] == ["pelican", "no_such_robot", "solo12", "panda"]
    assert [r.passed for r in in_threads] == [True, None, True, True]
    assert "unknown robot 'no_such_robot'" in in_threads[1].reason
    solo, panda = in_threads[2], in_threads[3]
    assert (solo.nq, solo.nv, solo.floating_base) == (19, 18, True)
    assert panda.mimic_joints == ("panda_finger_joint2",) and panda.nv == 8
    assert all(isinstance(r, SweepResult) for r in in_threads)


def test_a_process_pool_gives_the_same_results(in_threads):
    results = sweep(TARGETS, samples=30, seed=3)  # the default: a process pool
    assert _essence(results) == _essence(in_threads)


def test_a_dask_cluster_gives_the_same_results(in_threads):
    distributed = pytest.importorskip("dask.distributed", reason="dask.distributed is the optional extra dynval[dask]")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            results = sweep(TARGETS, client.get_executor(), samples=30, seed=3)
    assert _essence(results) == _essence(in_threads)


def test_results_are_the_same_as_validate(in_threads):
    direct = dynval.validate("pelican", samples=30, seed=3)
    assert in_threads[0].report.to_dict() == direct.to_dict()


def test_check_zoo_json_has_one_object_per_robot(tmp_path):
    """The CLI on a small models directory (EXAMPLE_ROBOT_DATA_MODEL_DIR): a new robot appears without a code
    change, a broken one is listed with its reason, exit 2 (an input that could not be checked: the one rule)."""
    root = tmp_path / "robots"
    (root / "pend_description" / "urdf").mkdir(parents=True)
    (root / "broken_description" / "urdf").mkdir(parents=True)
    src = (erd.models_dir() / "double_pendulum_description/urdf/double_pendulum.urdf").read_text()
    (root / "pend_description" / "urdf" / "my_pendulum.urdf").write_text(src)
    (root / "broken_description" / "urdf" / "broken.urdf").write_text("<robot name='x'><link/></robot>")
    out = tmp_path / "zoo.json"
    env = dict(os.environ, EXAMPLE_ROBOT_DATA_MODEL_DIR=str(root))
    run = subprocess.run([sys.executable, "-m", "dynval", "check", "--zoo", "--samples", "20", "--jobs", "1",
                          "--json", str(out)], capture_output=True, text=True, env=env, timeout=300)
    assert run.returncode == 2, run.stderr
    assert "Traceback" not in run.stderr and "[2/2]" in run.stderr
    data = json.loads(out.read_text())
    robots = {r["robot"]: r for r in data["robots"]}
    assert set(robots) == {"my_pendulum", "broken"}
    assert robots["my_pendulum"]["passed"] is True and robots["my_pendulum"]["nv"] == 2
    assert robots["broken"]["passed"] is None and "has no name" in robots["broken"]["reason"]
    assert {"robot", "nq", "nv", "floating_base", "passed"} <= set(robots["broken"])
    assert "not checked: " in run.stdout and "my_pendulum" in run.stdout
