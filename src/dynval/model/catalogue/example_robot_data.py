"""Locating example-robot-data's URDFs without its Python loaders: every file it ships.

example-robot-data 6.x ships the URDFs (in its cmeel prefix) but no Python loader,
and example-robot-data-loaders pins example-robot-data 5.0.0. dynval therefore
resolves names itself: the models directory is ``$EXAMPLE_ROBOT_DATA_MODEL_DIR``
(the variable the upstream loaders honour) if set, else the installed
distribution's ``cmeel.prefix/share/example-robot-data/robots``, found through
``importlib.metadata`` so that any site-packages layout works. :data:`ZOO` is every
``*.urdf`` file found there (walked once), so a new release's robots appear without a code
change; names and the floating or fixed base follow the upstream loaders where they have one.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from ...errors import UnknownRobotError


@dataclass(frozen=True)
class ZooEntry:
    """One URDF file of example-robot-data: its dynval name, its path under the models directory,
    whether it has a fixed base, and where the base choice comes from ("loader": the upstream
    loaders' own free-flyer flag; "folder": a sibling file's; "default": no loader, fixed)."""

    name: str
    path: str
    fixed_base: bool = True
    base_source: str = "loader"


#: the upstream loaders' names and free-flyer flags (example_robot_data.robots_loader, 2025-2026 releases),
#: by file under the models directory; files without a loader get a name from their file name
_LOADERS = {
    "a1_description/urdf/a1.urdf": ("a1", True),
    "alex_description/urdf/alex_nub_hands.urdf": ("alex_nub_hands", False),
    "alex_description/urdf/alex_psyonic_hands.urdf": ("alex_psyonic_hands", False),
    "alex_description/urdf/alex_sake_hands.urdf": ("alex_sake_hands", False),
    "allegro_hand_description/urdf/allegro_left_hand.urdf": ("allegro_left_hand", False),
    "allegro_hand_description/urdf/allegro_right_hand.urdf": ("allegro_right_hand", False),
    "anymal_b_simple_description/robots/anymal-kinova.urdf": ("anymal_kinova", True),
    "anymal_b_simple_description/robots/anymal.urdf": ("anymal", True),
    "anymal_c_simple_description/urdf/anymal.urdf": ("anymal_c", True),
    "asr_twodof_description/urdf/TwoDofs.urdf": ("asr_twodof", False),
    "b1_description/urdf/b1-z1.urdf": ("b1_z1", True),
    "b1_description/urdf/b1.urdf": ("b1", True),
    "baxter_description/urdf/baxter.urdf": ("baxter", False),
    "bolt_description/robots/bolt.urdf": ("bolt", True),
    "borinot_description/urdf/borinot_flying_arm_2.urdf": ("borinot", True),
    "double_pendulum_description/urdf/double_pendulum.urdf": ("double_pendulum", False),
    "double_pendulum_description/urdf/double_pendulum_continuous.urdf": ("double_pendulum_continuous", False),
    "double_pendulum_description/urdf/double_pendulum_simple.urdf": ("double_pendulum_simple", False),
    "finger_edu_description/robots/finger_edu.urdf": ("finger_edu", False),
    "g1_description/urdf/g1_29dof_rev_1_0.urdf": ("g1", True),
    "g1_description/urdf/g1_29dof_with_hand_rev_1_0.urdf": ("g1_with_hand", True),
    "go1_description/urdf/go1.urdf": ("go1", True),
    "go2_description/urdf/go2.urdf": ("go2", True),
    "hector_description/robots/quadrotor_base.urdf": ("hector", True),
    "hextilt_description/urdf/hextilt_flying_arm_5.urdf": ("hextilt", True),
    "human_description/robots/human.urdf": ("human", True),
    "hyq_description/robots/hyq_no_sensors.urdf": ("hyq", True),
    "icub_description/robots/icub.urdf": ("icub", True),
    "icub_description/robots/icub_reduced.urdf": ("icub_reduced", True),
    "iris_description/robots/iris_simple.urdf": ("iris", True),
    "kinova_description/robots/kinova.urdf": ("kinova", False),
    "laikago_description/urdf/laikago.urdf": ("laikago", True),
    "panda_description/urdf/panda.urdf": ("panda", False),
    "panda_description/urdf/panda_collision.urdf": ("panda_collision", False),
    "pr2_description/urdf/pr2.urdf": ("pr2", True),
    "quadruped_description/urdf/quadruped.urdf": ("quadruped", True),
    "romeo_description/urdf/romeo.urdf": ("romeo", True),
    "simple_humanoid_description/urdf/simple_humanoid.urdf": ("simple_humanoid", True),
    "simple_humanoid_description/urdf/simple_humanoid_classical.urdf": ("simple_humanoid_classical", True),
    "solo_description/robots/solo.urdf": ("solo8", True),
    "solo_description/robots/solo12.urdf": ("solo12", True),
    "talos_data/robots/talos_full_v2.urdf": ("talos_full", True),
    "talos_data/robots/talos_full_v2_box.urdf": ("talos_full_box", True),
    "talos_data/robots/talos_left_arm.urdf": ("talos_arm", False),
    "talos_data/robots/talos_reduced.urdf": ("talos", True),
    "talos_data/robots/talos_reduced_box.urdf": ("talos_box", True),
    "tiago_description/robots/tiago.urdf": ("tiago", False),
    "tiago_description/robots/tiago_dual.urdf": ("tiago_dual", False),
    "tiago_description/robots/tiago_no_hand.urdf": ("tiago_no_hand", False),
    "tiago_pro_description/robots/tiago_pro.urdf": ("tiago_pro", False),
    "ur_description/urdf/ur10_joint_limited_robot.urdf": ("ur10_limited", False),
    "ur_description/urdf/ur10_robot.urdf": ("ur10", False),
    "ur_description/urdf/ur3_gripper.urdf": ("ur3_gripper", False),
    "ur_description/urdf/ur3_joint_limited_robot.urdf": ("ur3_limited", False),
    "ur_description/urdf/ur3_robot.urdf": ("ur3", False),
    "ur_description/urdf/ur5_gripper.urdf": ("ur5_gripper", False),
    "ur_description/urdf/ur5_joint_limited_robot.urdf": ("ur5_limited", False),
    "ur_description/urdf/ur5_robot.urdf": ("ur5", False),
    "z1_description/urdf/z1.urdf": ("z1", False),
}
#: names dynval used before it walked the models directory, kept working
ALIASES = {"solo": "solo8", "talos_left_arm": "talos_arm"}


def _derived_name(path: str, taken: set) -> str:
    """A name for a file no loader names: its file name (lower case, - and . as _), else prefixed by its folder."""
    stem = Path(path).stem.lower().replace("-", "_").replace(".", "_")
    if stem not in taken:
        return stem
    folder = Path(path).parts[0].removesuffix("_description").removesuffix("_data").lower()
    return f"{folder}_{stem}"


def walk(root: Path) -> dict[str, ZooEntry]:
    """Every ``*.urdf`` under ``root`` (a models directory), sorted by path, as {name: ZooEntry}.

    Names and bases come from :data:`_LOADERS`; another file takes its folder's base when a loader
    names a sibling there (talos_reduced_corrected, romeo_small), else a fixed base."""
    files = sorted(p.relative_to(root).as_posix() for p in root.rglob("*.urdf") if p.is_file())
    entries, taken = {}, {name for name, _ in _LOADERS.values()}
    floating_folders = {p.split("/")[0] for p, (_, floating) in _LOADERS.items() if floating}
    for path in files:
        if path in _LOADERS:
            name, floating = _LOADERS[path]
            source = "loader"
        else:
            name = _derived_name(path, taken)
            taken.add(name)
            floating = path.split("/")[0] in floating_folders
            source = "folder" if floating else "default"
        entries[name] = ZooEntry(name, path, not floating, source)
    return entries


class _Zoo(Mapping):
    """{name: ZooEntry} of the installed example-robot-data, walked on first use (:func:`walk`)."""

    @functools.cached_property
    def _entries(self) -> dict[str, ZooEntry]:
        try:
            root = models_dir()
        except UnknownRobotError:
            return {}
        return walk(root) if root.is_dir() else {}

    def __getitem__(self, name: str) -> ZooEntry:
        return self._entries[ALIASES.get(name, name)]

    def __contains__(self, name) -> bool:
        return ALIASES.get(name, name) in self._entries

    def __iter__(self):
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)


#: every URDF file of the installed example-robot-data, by name (a lazy mapping)
ZOO = _Zoo()


def models_dir() -> Path:
    """The directory holding example-robot-data's ``*_description`` folders."""
    env = os.environ.get("EXAMPLE_ROBOT_DATA_MODEL_DIR")
    if env:
        return Path(env)
    import importlib.metadata  # on first use: its import costs 25 ms of every dynval import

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
