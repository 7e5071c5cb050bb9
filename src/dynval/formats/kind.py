"""Which reader a robot file needs, from its name alone (nothing is read, nothing heavy imported): URDF by
default, MJCF (:mod:`dynval.formats.mjcf_mujoco`) for ``.xml`` and ``.mjcf``, SDF (:mod:`dynval.formats.sdf_drake`)
for ``.sdf``. ``import dynval`` loads this module and not the readers, which import on first use."""

from __future__ import annotations

import os
from pathlib import Path

#: file suffixes of each format but URDF (the default)
SUFFIXES = {"mjcf": (".xml", ".mjcf"), "sdf": (".sdf",)}


def file_format(path: str | os.PathLike) -> str:
    """"urdf", "mjcf" or "sdf" for the file at ``path``, by its suffix.

    >>> file_format("robot.urdf"), file_format("scene/panda.xml"), file_format("arm.SDF")
    ('urdf', 'mjcf', 'sdf')
    """
    suffix = Path(path).suffix.lower()
    return next((kind for kind, suffixes in SUFFIXES.items() if suffix in suffixes), "urdf")


def is_mjcf(path: str | os.PathLike) -> bool:
    """True when ``path`` names an MJCF file (:func:`file_format`)."""
    return file_format(path) == "mjcf"


def is_sdf(path: str | os.PathLike) -> bool:
    """True when ``path`` names an SDF file (:func:`file_format`)."""
    return file_format(path) == "sdf"
