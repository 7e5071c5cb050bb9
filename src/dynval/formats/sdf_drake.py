"""The SDF reader: an SDF file (Gazebo's format) to dynval's :class:`~dynval.model.Model`, through Drake's parser.

Pinocchio's wheel here has no SDFormat (``buildModelsFromSdf`` raises AttributeError), so the SDF that Drake
parses is the only reading of the file: dynval reads the numbers of Drake's ``MultibodyPlant`` after Finalize
(each body's spatial inertia, each joint's frames on its parent and child bodies, its axis, limits and damping),
never its dynamics, and the Lagrangian engine works from that Model while the Drake engine
(:mod:`dynval.engines.drake`) computes from the plant. The parse is shared: a check of an SDF file compares
two dynamics algorithms on one reading, and its notes say so. This module imports ``pydrake``; it is Drake's,
as the name says, inside its functions (``import dynval`` and :func:`dynval.formats.kind.is_sdf` need no Drake;
without the ``drake`` extra an SDF file is a one-line refusal). :func:`parse` is also the Drake engine's way in
(URDF and SDF alike).

Mapping (Drake's ``Joint``): the child body's pose in the parent's is ``X_PF X_FM(q) X_MC``, with F the joint
frame on the parent (``frame_on_parent``), M the one on the child and ``X_FM(q)`` a turn about (revolute) or a
slide along (prismatic) the axis, expressed in F. A joint whose M is the child's own frame moves the child
directly (a URDF joint at ``X_PF``); otherwise it moves a massless link ``child@joint`` and the child hangs
``X_MC`` under it (a fixed joint ``child:joint-frame``, merged by :func:`~dynval.model.assemble.assemble`). A weld
is a fixed joint; the root body that no joint holds is free in Drake (a floating base, :attr:`SDF.floating_base`);
``world`` is a link without mass when the file welds to it. A body's inertia about its origin becomes the
inertia about its centre of mass (parallel axis). Drake's warnings (an inertia it refuses and replaces) are
notes, one line each: the Model holds what Drake holds.
"""

from __future__ import annotations

import logging
import math
import os
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import UnsupportedModelError, URDFError
from ..foundation.inputs import plural, shown
from ..model import Joint, Model, frozen
from ..model.assemble import assemble
from .urdf import normalise_xml, parse_xml

#: the note every SDF robot carries: there is one reading of the file
SHARED_PARSE = ("the parse is shared: Pinocchio cannot read SDF, so the Lagrangian engine reads Drake's parse of "
                "the file (dynval.formats.sdf_drake) and the check compares two dynamics algorithms on one reading")
#: a joint frame on the child within this of the child's own frame (m, and rotation entries) is that frame
SAME_FRAME_ATOL = 1e-15


def drake_message(text: str) -> str:
    """Drake's message as one line, without its C++ source location (``Failure at external/...cc:27 in F():``)."""
    return re.sub(r"Failure at \S+:\d+ in (\w+)\(\): ", r"\1: ", " ".join(str(text).split()))


class _Said(logging.Handler):
    """Collects the messages of Drake's logger while a file is parsed (instead of its stderr)."""

    def __init__(self):
        super().__init__(logging.WARNING)
        self.messages = []

    def emit(self, record):
        self.messages.append(record.getMessage())


def pydrake_multibody():
    """Drake's ``pydrake.multibody`` (its parsing, plant and tree modules), or a one-line UnsupportedModelError
    saying how to install it."""
    try:
        from pydrake import multibody
        from pydrake.multibody import parsing, plant, tree  # noqa: F401  (loaded as multibody's attributes)
    except ImportError:
        raise UnsupportedModelError("Drake is not installed: it reads SDF files and is the drake engine "
                                    "(pip install 'dynval[drake]')") from None
    return multibody


def parse(path: str | os.PathLike, kind: str, world_as: str | None = None) -> tuple:
    """(a continuous MultibodyPlant (``time_step=0``, no SceneGraph: no geometry) with the file's model, not
    finalised; its model instances; Drake's warnings as notes, repeats counted) of the URDF or SDF file at
    ``path`` (``kind`` "urdf" or "sdf"), its XML quirks mended. A file Drake cannot parse is a one-line
    URDFError naming it and Drake's message. ``world_as``: a URDF link named ``world`` is read under that name
    (Drake makes a link named world the world itself, welded: a floating base on such a root needs it free)."""
    path = Path(path)
    if not path.is_file():
        raise URDFError(f"no such {kind.upper()} file: {shown(path)}")
    if kind == "sdf":  # the hardened parse first (no entities, no DTD, bounded size), as for URDF and MJCF
        parse_xml(path, root_tags=("sdf",))
    multibody = pydrake_multibody()
    plant = multibody.plant.MultibodyPlant(0.0)
    said, logger = _Said(), logging.getLogger("drake")
    propagate, logger.propagate = logger.propagate, False
    logger.addHandler(said)
    where = f"<literal-string>.{kind}"
    try:
        text = normalise_xml(path.read_bytes())[0].decode()
        if world_as:
            text = re.sub(r"((?:<link\s+name|link)\s*=\s*)([\"'])world\2", rf"\1\2{world_as}\2", text)
        instances = multibody.parsing.Parser(plant).AddModelsFromString(text, kind)
    except (RuntimeError, ValueError, UnicodeDecodeError) as e:
        raise URDFError(f"Drake cannot parse {shown(path)}: {drake_message(e).replace(where, path.name)}") from None
    finally:
        logger.removeHandler(said)
        logger.propagate = propagate
    lines = {}  # Drake's message without its place: the lines it was said at
    for message in said.messages:
        text = drake_message(message).replace(where, path.name)
        place = re.match(r"^\S+?:(\d+): warning: ", text)
        lines.setdefault(text[place.end():] if place else text, []).append(place.group(1) if place else "")
    notes = tuple(f"Drake's parser said ({'line ' + at[0] if at[0] else 'no line'}"
                  f"{f', and {len(at) - 1} more' if len(at) > 1 else ''}): {text}" for text, at in lines.items())
    return plant, instances, notes


@dataclass(frozen=True)
class SDF:
    """What an SDF file holds for dynval.

    Attributes
    ----------
    model : Model
    floating_base : bool
        The root body is welded to nothing (Drake makes it a free body).
    notes : tuple of str
        Drake's warnings and :data:`SHARED_PARSE`.
    """

    model: Model
    floating_base: bool
    notes: tuple


def _inertial(body) -> tuple[float, np.ndarray, np.ndarray]:
    """(mass kg, CoM (3,) m, inertia about the CoM (3, 3) kg m^2), in the body frame, of a Drake body."""
    si = body.default_spatial_inertia()
    m, c = float(si.get_mass()), np.array(si.get_com(), dtype=float)
    about_origin = np.array(si.CalcRotationalInertia().CopyToFullMatrix3(), dtype=float)
    return m, c, about_origin - m * (c @ c * np.eye(3) - np.outer(c, c))


def read_sdf(path: str | os.PathLike) -> SDF:
    """Read the SDF file at ``path`` into an :class:`SDF` (dynval's Model of Drake's parse).

    >>> # see tests/test_drake_engine.py: SDF files the tests write, Drake against the Lagrangian engine
    """
    path = Path(path)
    plant, instances, notes = parse(path, "sdf")
    tree = pydrake_multibody().tree
    plant.Finalize()
    where = shown(path)
    world = plant.world_body()
    inertials = {}
    joints: list[Joint] = []
    floating = False
    for b in range(1, plant.num_bodies()):
        inertials[plant.get_body(tree.BodyIndex(b)).name()] = _inertial(plant.get_body(tree.BodyIndex(b)))
    for index in range(plant.num_joints()):
        j = plant.get_joint(tree.JointIndex(index))
        kind, parent, child = j.type_name(), j.parent_body().name(), j.child_body().name()
        if kind == "quaternion_floating" and j.parent_body().index() == world.index():
            floating = True  # the root Drake left free: the Model starts at it
            continue
        if j.parent_body().index() == world.index():
            parent = "world"
            inertials.setdefault("world", (0.0, np.zeros(3), np.zeros((3, 3))))
        X_PF = j.frame_on_parent().GetFixedPoseInBodyFrame().GetAsMatrix4()
        X_CM = j.frame_on_child().GetFixedPoseInBodyFrame().GetAsMatrix4()
        if kind == "weld":
            joints.append(Joint(name=j.name(), type="fixed", parent=parent, child=child,
                                origin=frozen(X_PF @ np.linalg.inv(X_CM)), axis=frozen([1.0, 0.0, 0.0])))
            continue
        if kind not in ("revolute", "prismatic"):
            raise UnsupportedModelError(f"{where}: joint {j.name()!r} is a {kind} joint in Drake's model: only "
                                        "revolute, prismatic and fixed joints are supported")
        axis = np.array(j.revolute_axis() if kind == "revolute" else j.translation_axis(), dtype=float)
        lower, upper = float(j.position_lower_limits()[0]), float(j.position_upper_limits()[0])
        moved = child if np.allclose(X_CM, np.eye(4), rtol=0.0, atol=SAME_FRAME_ATOL) else f"{child}@{j.name()}"
        joints.append(Joint(
            name=j.name(), type=("continuous" if math.isinf(lower) and math.isinf(upper) else "revolute")
            if kind == "revolute" else "prismatic", parent=parent, child=moved, origin=frozen(X_PF),
            axis=frozen(axis / np.linalg.norm(axis)), lower=lower, upper=upper,
            velocity=float(j.velocity_upper_limits()[0]), damping=float(j.default_damping_vector()[0])))
        if moved != child:
            inertials[moved] = (0.0, np.zeros(3), np.zeros((3, 3)))
            joints.append(Joint(name=f"{child}:joint-frame", type="fixed", parent=moved, child=child,
                                origin=frozen(np.linalg.inv(X_CM)), axis=frozen([1.0, 0.0, 0.0])))
    tops = [name for name in inertials if name not in {j.child for j in joints}]
    if len(tops) != 1:
        raise UnsupportedModelError(f"{where}: Drake's model has {len(tops)} root bodies ({', '.join(tops)}): "
                                    "one tree is supported")
    model = assemble(instances and plant.GetModelInstanceName(instances[0]) or path.stem, inertials, joints)
    if plant.num_constraints():  # a continuous plant's M, bias and inverse dynamics do not apply them either
        notes += (f"not checked: {plural(plant.num_constraints(), 'constraint')} Drake's parser made (a coupler, "
                  "a closed loop); the joints are independent coordinates",)
    mimics = [j.get("name") for j in parse_xml(path, root_tags=("sdf",)).iter("joint") if j.find("axis/mimic")
              is not None]
    if mimics:  # Drake 1.51's SDF parser keeps no coupling for a continuous plant, and says nothing
        notes += (f"not checked: <mimic> of joint(s) {', '.join(mimics)} (Drake keeps no coupling from an SDF "
                  "<mimic>): the joints are independent coordinates",)
    return SDF(model=model, floating_base=floating, notes=notes + (SHARED_PARSE,))
