"""Locating example-robot-data's URDFs without its Python loaders.

example-robot-data 6.x ships the URDFs (in its cmeel prefix) but no Python loader,
and example-robot-data-loaders pins example-robot-data 5.0.0. dynval therefore
resolves names itself: the models directory is ``$EXAMPLE_ROBOT_DATA_MODEL_DIR``
(the variable the upstream loaders honour) if set, else the installed
distribution's ``cmeel.prefix/share/example-robot-data/robots``, found through
``importlib.metadata`` so that any site-packages layout works.
"""

from __future__ import annotations

import importlib.metadata
import os
from dataclasses import dataclass
from pathlib import Path

from ..errors import UnknownRobotError


@dataclass(frozen=True)
class ZooEntry:
    name: str
    path: str
    fixed_base: bool = True


_FIXED = {
    "ur3": "ur_description/urdf/ur3_robot.urdf",
    "ur3_limited": "ur_description/urdf/ur3_joint_limited_robot.urdf",
    "ur3_gripper": "ur_description/urdf/ur3_gripper.urdf",
    "ur5": "ur_description/urdf/ur5_robot.urdf",
    "ur5_limited": "ur_description/urdf/ur5_joint_limited_robot.urdf",
    "ur5_gripper": "ur_description/urdf/ur5_gripper.urdf",
    "ur10": "ur_description/urdf/ur10_robot.urdf",
    "ur10_limited": "ur_description/urdf/ur10_joint_limited_robot.urdf",
    "panda": "panda_description/urdf/panda.urdf",
    "kinova": "kinova_description/robots/kinova.urdf",
    "xarm7": "xarm_description/urdf/xarm7.urdf",
    "z1": "z1_description/urdf/z1.urdf",
    "so100": "so_arm_description/urdf/so100.urdf",
    "so101": "so_arm_description/urdf/so101.urdf",
    "double_pendulum": "double_pendulum_description/urdf/double_pendulum.urdf",
    "double_pendulum_continuous": "double_pendulum_description/urdf/double_pendulum_continuous.urdf",
    "double_pendulum_simple": "double_pendulum_description/urdf/double_pendulum_simple.urdf",
    "asr_twodof": "asr_twodof_description/urdf/TwoDofs.urdf",
    "finger_edu": "finger_edu_description/robots/finger_edu.urdf",
    "talos_left_arm": "talos_data/robots/talos_left_arm.urdf",
    "allegro_right_hand": "allegro_hand_description/urdf/allegro_right_hand.urdf",
    "allegro_left_hand": "allegro_hand_description/urdf/allegro_left_hand.urdf",
    "baxter": "baxter_description/urdf/baxter.urdf",
}
_FLOATING = {
    "a1": "a1_description/urdf/a1.urdf",
    "anymal": "anymal_b_simple_description/robots/anymal.urdf",
    "anymal_c": "anymal_c_simple_description/urdf/anymal.urdf",
    "bolt": "bolt_description/robots/bolt.urdf",
    "go1": "go1_description/urdf/go1.urdf",
    "go2": "go2_description/urdf/go2.urdf",
    "hyq": "hyq_description/robots/hyq_no_sensors.urdf",
    "icub": "icub_description/robots/icub.urdf",
    "romeo": "romeo_description/urdf/romeo.urdf",
    "solo": "solo_description/robots/solo.urdf",
    "solo12": "solo_description/robots/solo12.urdf",
    "talos": "talos_data/robots/talos_reduced.urdf",
    "tiago": "tiago_description/robots/tiago.urdf",
    "pr2": "pr2_description/urdf/pr2.urdf",
    "simple_humanoid": "simple_humanoid_description/urdf/simple_humanoid.urdf",
}
ZOO = {n: ZooEntry(n, p, True) for n, p in _FIXED.items()} | {n: ZooEntry(n, p, False) for n, p in _FLOATING.items()}


def models_dir() -> Path:
    """The directory holding example-robot-data's ``*_description`` folders."""
    env = os.environ.get("EXAMPLE_ROBOT_DATA_MODEL_DIR")
    if env:
        return Path(env)
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        raise UnknownRobotError("example-robot-data is not installed (pip install example-robot-data)") from None
    return Path(dist.locate_file("cmeel.prefix/share/example-robot-data/robots"))


def urdf_path(name: str) -> Path:
    """Absolute path of the URDF of zoo robot ``name``."""
    path = models_dir() / ZOO[name].path
    if not path.is_file():
        raise UnknownRobotError(f"example-robot-data robot {name!r}: {path} is missing from this installation")
    return path
