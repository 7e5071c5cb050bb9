"""The catalogue: each robot defined once, by named SI parameters with a literature source.

A :class:`RobotDefinition` turns parameters into a
:class:`~dynval.model.catalogue.urdf_writer.RobotSpec`, rendered to URDF text. What URDF
cannot hold (gravity magnitude, joint springs, input gains) stays here as
catalogue data, read by both dynamics engines through :class:`dynval.Robot`.

>>> sorted(definitions())[:3]
['anthropomorphic3', 'branching_tree', 'cartesian3']
"""

from __future__ import annotations

import difflib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from ...constants import STANDARD_GRAVITY  # also re-exported: dynval.model.catalogue.STANDARD_GRAVITY
from ...errors import ParameterError, UnknownRobotError
from ...foundation.inputs import finite_float, shown
from . import urdf_writer


@dataclass(frozen=True)
class Parameter:
    """A named catalogue parameter: default value in SI ``unit``."""

    name: str
    default: float
    unit: str
    description: str


@dataclass(frozen=True)
class RobotDefinition:
    """One catalogue robot.

    ``build(p)`` returns the URDF spec for the resolved parameter dict ``p``;
    ``springs(p)`` maps joint name to stiffness (N/m or N m/rad, rest position 0);
    ``input_gains(p)`` maps joint name to the input gain (tau = gain * u);
    ``poses(p)`` maps a pose name to {joint name: coordinate}.
    """

    name: str
    summary: str
    source: str
    parameters: tuple[Parameter, ...]
    build: Callable[[Mapping[str, float]], urdf_writer.RobotSpec]
    springs: Callable[[Mapping[str, float]], dict] = field(default=lambda p: {})
    input_gains: Callable[[Mapping[str, float]], dict] = field(default=lambda p: {})
    poses: Callable[[Mapping[str, float]], dict] = field(default=lambda p: {})

    def resolve(self, overrides: Mapping[str, object] | None = None) -> dict[str, float]:
        """Defaults updated by ``overrides``; unknown, non-numeric or non-finite values raise
        :class:`~dynval.errors.ParameterError`."""
        values = {p.name: p.default for p in self.parameters}
        for key, raw in (overrides or {}).items():
            if key not in values:
                hint = difflib.get_close_matches(key, values, n=1)
                near = f" (did you mean {hint[0]!r}?)" if hint else ""
                raise ParameterError(
                    f"robot {self.name!r} has no parameter {key!r}{near}; "
                    f"parameters: {', '.join(values)}"
                )
            values[key] = finite_float(raw, f"parameter {key!r} of {self.name!r}")
        return values

    def render(self, overrides: Mapping[str, object] | None = None) -> str:
        """URDF text for these parameters."""
        return urdf_writer.render(self.build(self.resolve(overrides)))

    def render_mjcf(self, overrides: Mapping[str, object] | None = None) -> str:
        """MJCF text for these parameters (:func:`dynval.model.catalogue.mjcf_writer.render`), with the catalogue data
        URDF cannot hold written in: gravity (0, 0, -g) and the joint springs."""
        from . import mjcf_writer

        p = self.resolve(overrides)
        return mjcf_writer.render(self.build(p), gravity=(0.0, 0.0, -p.get("g", STANDARD_GRAVITY)),
                                  stiffness=self.springs(p))


def definitions() -> dict[str, RobotDefinition]:
    """All catalogue robots by name, in catalogue order."""
    from . import (
        anthropomorphic3,
        branching_tree,
        cartesian3,
        lecture_example1,
        pelican,
        pendulum,
        puma560,
        scara,
        spring_mass_damper,
    )

    mods = (
        lecture_example1, spring_mass_damper, pendulum, pelican, cartesian3,
        anthropomorphic3, scara, puma560, branching_tree,
    )
    return {m.DEFINITION.name: m.DEFINITION for m in mods}


def get(name: str) -> RobotDefinition:
    """The catalogue definition called ``name``."""
    defs = definitions()
    if name not in defs:
        raise UnknownRobotError(unknown_name_message(name, defs))
    return defs[name]


def unknown_name_message(name: str, known) -> str:
    """One line: the unknown ``name`` and the closest known names."""
    hints = difflib.get_close_matches(name, list(known), n=3, cutoff=0.5)
    near = f"; did you mean {', '.join(map(repr, hints))}?" if hints else "; see 'dynval list'"
    return f"unknown robot {shown(repr(name))}{near}"
