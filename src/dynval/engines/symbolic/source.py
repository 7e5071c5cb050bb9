"""What a derivation reads, when it is not a catalogue build: a URDF file, by name or path.

:func:`dynval.engines.symbolic.derive` takes a catalogue name (derived from the catalogue's
build with symbolic parameters), a loaded robot, or anything :func:`dynval.load` would
read as a URDF: an example-robot-data name (:mod:`dynval.model.catalogue.example_robot_data`)
or a path. This module finds that URDF (:mod:`dynval.model.catalogue.resolve`) and reads it with
:func:`dynval.formats.urdf.load_model`, with the lower layers only (not :mod:`dynval.robot`):
the same rules, names and error messages as :func:`dynval.load`, whose robot then has
the standard gravity (0, 0, -:data:`dynval.constants.STANDARD_GRAVITY`) and no springs.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from ...constants import STANDARD_GRAVITY
from ...errors import ParameterError, UnsupportedModelError
from ...formats.urdf import load_model
from ...model import Model
from ...model.catalogue import example_robot_data as erd
from ...model.catalogue.resolve import file_label, resolve_urdf


@dataclass(frozen=True)
class URDFSource:
    """A URDF model to derive, with what URDF cannot hold.

    Attributes
    ----------
    name : str
        The robot's name (the zoo name, or for a path its file name,
        :func:`~dynval.model.catalogue.resolve.file_label`).
    path : pathlib.Path
        The URDF file.
    model : dynval.model.Model
        Its numbers, read through yourdfpy.
    stiffness : tuple of float
        Joint spring stiffness (n,), N m/rad or N/m, rest position q = 0.
    gravity : tuple of float
        Gravitational acceleration (3,) in the world frame, m/s^2.
    """

    name: str
    path: Path
    model: Model
    stiffness: tuple
    gravity: tuple


def is_robot(x) -> bool:
    """Whether ``x`` is a loaded robot (duck-typed like :class:`dynval.Robot`: ``.model``, ``.urdf_path``, ...)."""
    return hasattr(x, "urdf_path") and hasattr(x, "model")


def from_robot(robot) -> URDFSource:
    """The URDF of a loaded robot, with its springs and gravity."""
    return URDFSource(robot.name, Path(robot.urdf_path), robot.model, tuple(float(k) for k in robot.stiffness),
                      tuple(float(x) for x in robot.gravity))


def from_name(name_or_path, params: dict) -> URDFSource:
    """The URDF of an example-robot-data name or a path, as :func:`dynval.load` reads it
    (:func:`dynval.model.catalogue.resolve.resolve_urdf` finds the file).

    Raises
    ------
    dynval.errors.ParameterError
        ``params`` given (they apply to catalogue robots only).
    dynval.errors.UnsupportedModelError
        An example-robot-data robot with a floating base (symbolic derivation is fixed-base only).
    dynval.errors.UnknownRobotError
        Neither a catalogue name nor a zoo name nor a path.
    dynval.errors.URDFError
        An unreadable URDF file.
    """
    name = os.fspath(name_or_path)
    if params:
        raise ParameterError(f"parameters ({', '.join(params)}) apply to catalogue robots only, not to {name!r}")
    entry = erd.ZOO.get(name)
    if entry is not None and not entry.fixed_base:
        raise UnsupportedModelError(f"example-robot-data robot {name!r} has a floating base; symbolic derivation "
                                    "handles fixed bases only (derive(dynval.load(name, floating_base=False)))")
    name, path = resolve_urdf(name)
    model = load_model(path)
    if entry is None:  # a path: named as dynval.load names it
        name = file_label(path, model.name)
    gravity = (0.0, 0.0, -float(STANDARD_GRAVITY))
    return URDFSource(name, path, model, (0.0,) * model.n, gravity)
