"""Where a robot's URDF file is: catalogue names, example-robot-data names, paths.

A catalogue robot is rendered to URDF text and written once into a content-addressed
cache (one file per parameter variant, named ``NAME-DIGEST.urdf``); example-robot-data
names resolve to the installed package's files (:mod:`.example_robot_data`); anything
that looks like a path is taken as one. Nothing here reads the file.
"""

from __future__ import annotations

import functools
import hashlib
import os
from pathlib import Path

from ...errors import ParameterError, UnknownRobotError
from ...foundation.cache_dir import directory
from ...foundation.inputs import shown
from . import definitions, unknown_name_message
from . import example_robot_data as erd


def cache_dir() -> Path:
    """The directory of rendered catalogue URDFs (every ``--set`` variant, content-addressed), created: the
    ``urdf`` cache of :func:`dynval.foundation.cache_dir.directory` (``$DYNVAL_CACHE_DIR/urdf``, else the
    platform's user
    cache directory, e.g. ``~/.cache/dynval/urdf``, else a per-user temporary directory, with a note)."""
    return directory("urdf")


def write_urdf(name: str, text: str) -> Path:
    """Write URDF text (rendered, or a file's UTF-8 re-encoding) to the content-addressed cache, in UTF-8, and
    return its path."""
    data = text.encode("utf-8")
    digest = hashlib.sha256(data).hexdigest()[:16]
    path = cache_dir() / f"{name}-{digest}.urdf"
    if not path.exists():
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_bytes(data)
        os.replace(tmp, path)
    return path


def target_name(value, what: str = "name_or_path") -> str:
    """``value``, a robot name or a URDF path, as a str; a one-line ParameterError naming ``what`` for anything
    else. Accepted: str and os.PathLike (whose path is a str). Bytes are refused, not guessed at: a path in bytes
    (``os.fsdecode`` makes it a str) and URDF text (:func:`dynval.formats.urdf.load_model` reads that) look alike.

    >>> target_name(5, "target")
    Traceback (most recent call last):
    ...
    dynval.errors.ParameterError: target must be a robot name or a URDF path (str or os.PathLike), got int 5
    """
    try:
        name = os.fspath(value)
    except TypeError:
        name = None
    if isinstance(name, str) and name and "\x00" not in name:
        return name
    hint = ": os.fsdecode(path) gives the str of a path in bytes" if isinstance(name, bytes) else ""
    raise ParameterError(f"{what} must be a robot name or a URDF path (str or os.PathLike), "
                         f"got {type(value).__name__} {shown(repr(value))}{hint}")


def looks_like_path(name: str) -> bool:
    """True when ``name`` reads as a file path rather than a robot name."""
    return name.endswith((".urdf", ".xml", ".sdf")) or os.sep in name or "/" in name or os.path.exists(name)


def resolve_urdf(name_or_path: str | os.PathLike) -> tuple[str, Path]:
    """(name, URDF path) for a catalogue name (default parameters), an example-robot-data
    name (floating bases included) or a path, without reading the file."""
    name = target_name(name_or_path, "target")
    defs = definitions()
    if name in defs:
        return name, write_urdf(name, defs[name].render())
    if name in erd.ZOO:
        return name, erd.urdf_path(name)
    if looks_like_path(name):
        return Path(name).name, Path(name).resolve()
    raise UnknownRobotError(unknown_name_message(name, list(defs) + list(erd.ZOO)))


def file_label(path: str | os.PathLike, robot_name: str) -> str:
    """How reports name a robot loaded from a file: its file name, with the URDF's ``<robot name>`` beside it
    when that differs from the file's stem (``p7.urdf (pelican)``; ``pelican.urdf``)."""
    path = Path(path)
    return path.name if path.stem == robot_name else f"{path.name} ({robot_name})"


def default_floating_base(path: str | os.PathLike) -> bool:
    """Whether the URDF file at ``path`` gets a floating base by default: example-robot-data's choice
    (its loaders' free-flyer) for a file of its models directory, found by path; else False."""
    try:
        return _zoo_floating_by_path().get(Path(path).resolve(), False)
    except (OSError, UnknownRobotError):
        return False


@functools.lru_cache(maxsize=1)
def _zoo_floating_by_path() -> dict:
    """{resolved path of each example-robot-data URDF: whether it floats by default}, resolved once per process
    (a path resolved per zoo entry per load was a fifth of a small check's time)."""
    root = erd.models_dir().resolve()
    out = {}
    for entry in erd.ZOO.values():  # the first entry of a path decides, as the loop over ZOO did
        out.setdefault((root / entry.path).resolve(), not entry.fixed_base)
    return out
