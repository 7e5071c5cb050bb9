"""The Pinocchio adapter's own reading of a robot file, beside Pinocchio's parser: what Pinocchio's URDF parser
does not read (armature from a ``<transmission>``, damping, ``<mimic>``), an MJCF file's joint couplings, and the
rules for pin 4.1's mimic joints. The standard library's XML parser, never dynval's readers."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from ...errors import UnsupportedModelError
from ...formats.urdf import normalise_xml
from ...foundation.xmlns import DRAKE_TAG


def xml_root(path):
    """This module's own reading of the file (the standard library's parser, not dynval.model's), after the
    XML quirks Pinocchio's parser accepts are mended (:func:`dynval.formats.urdf.normalise_xml`)."""
    return ET.fromstring(normalise_xml(Path(path).read_bytes())[0])


def read_joint_extras(path) -> tuple[dict, dict, dict]:
    """(armature, damping, mimic) read straight from the URDF file: {joint name: value} twice, and
    {mimic joint: (source joint, multiplier, offset)}.

    Armature is Drake's convention, ``rotor_inertia * gear_ratio**2`` from a
    ``<transmission>``'s ``<actuator>`` (``drake:gear_ratio``, else ``mechanicalReduction``);
    damping is ``<joint><dynamics damping=...>``; mimic is ``<joint><mimic joint= multiplier=>``.
    The file has already passed dynval's hardened parse (dynval.model) when a Robot exists.
    """
    root = xml_root(path)
    damping, mimic = {}, {}
    for joint in root.findall("joint"):
        dyn = joint.find("dynamics")
        if dyn is not None and dyn.get("damping") is not None:
            damping[joint.get("name")] = float(dyn.get("damping"))
        follows = joint.find("mimic")
        if follows is not None and joint.get("type") != "fixed":  # a fixed joint's <mimic> moves nothing
            mimic[joint.get("name")] = (follows.get("joint"), float(follows.get("multiplier", 1.0)),
                                        float(follows.get("offset", 0.0)))
    armature = {}
    for trans in root.findall("transmission"):
        names = [j.get("name") for j in trans.findall("joint")]
        for act in trans.findall("actuator"):
            rotor = act.find(DRAKE_TAG + "rotor_inertia")
            if rotor is None:
                continue
            ratio = act.find(DRAKE_TAG + "gear_ratio")
            if ratio is not None:
                G = float(ratio.get("value"))
            else:
                red = act.find("mechanicalReduction")
                G = 1.0 if red is None else float(red.text)
            for name in names:
                armature[name] = armature.get(name, 0.0) + float(rotor.get("value")) * G * G
    return armature, damping, mimic


def read_mjcf_couplings(path) -> dict:
    """{joint1: (joint2, a1, a0)} of an MJCF file's ``<equality><joint joint1= joint2= polycoef="a0 a1 0 0 0">``
    (``joint1 = a0 + a1 joint2``, MuJoCo's default polycoef "0 1 0 0 0"), read straight from the file (and the files
    it includes) as this module's own reading; nonlinear and one-joint equalities are not couplings."""
    out = {}
    folder = Path(path).parent
    todo = [Path(path)]
    while todo:
        root = xml_root(todo.pop())
        todo += [folder / inc.get("file") for inc in root.iter("include") if inc.get("file")]
        for eq in root.iter("equality"):
            for j in eq.findall("joint"):
                a = [float(x) for x in (j.get("polycoef") or "0 1 0 0 0").split()] + [0.0] * 5
                if j.get("joint2") and not any(a[2:5]) and j.get("active", "true") == "true":
                    out[j.get("joint1")] = (j.get("joint2"), a[1], a[0])
    return out


def onto_sources(follows: dict, *extras: dict) -> None:
    """Move a mimic joint's armature and damping (each of ``extras``, {joint: value}) onto its independent source,
    times gain^2: its rotor and damper act on the source through q_mimic = gain q_source + offset."""
    for name, (source, gain, _) in resolve_mimic(follows).items():
        for extra in extras:
            if name in extra:
                extra[source] = extra.get(source, 0.0) + gain * gain * extra.pop(name)


def resolve_mimic(follows: dict) -> dict:
    """{mimic joint: (independent source, gain, offset)} through chains of mimic joints."""
    out = {}
    for name, (source, gain, offset) in follows.items():
        seen = {name}
        while source in follows and source not in seen:
            seen.add(source)
            nxt, more, shift = follows[source]
            source, gain, offset = nxt, gain * more, offset + gain * shift
        out[name] = (source, gain, offset)
    return out


def pin_takes_mimic(follows: dict) -> bool:
    """Whether pin 4.1's ``mimic=True`` models these {mimic joint: (source, multiplier, offset)} right: not a
    chain (a source that is itself a mimic joint: "Pinocchio cannot build"), no multiplier 0 (it builds an M
    that is not positive definite). Otherwise the adapter reduces the model built without mimic itself."""
    return all(source not in follows and gain != 0.0 for source, gain, _ in follows.values())


def mimic_map(full: tuple, names: tuple, follows: dict) -> tuple[np.ndarray, np.ndarray]:
    """(G, b): the coordinates ``full`` of the model built without mimic joints from dynval's ``names``, x = G q + b,
    from this module's own reading of the <mimic> elements ``follows`` (Featherstone 2008, sec. 10 explicit
    constraints); a joint of ``full`` that is neither one of ``names`` nor a mimic joint of one is an
    UnsupportedModelError."""
    column = {name: k for k, name in enumerate(names)}
    G, b = np.zeros((len(full), len(names))), np.zeros(len(full))
    resolved = resolve_mimic(follows)
    for row, name in enumerate(full):
        if name not in column and (name not in resolved or resolved[name][0] not in column):
            raise UnsupportedModelError(f"joint {name!r} of Pinocchio's model is neither one of dynval's "
                                        f"coordinates nor a mimic joint of one")
        if name in column:
            G[row, column[name]] = 1.0
        else:
            source, gain, offset = resolved[name]
            G[row, column[source]], b[row] = gain, offset
    return G, b
