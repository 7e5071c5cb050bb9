"""``dynval urdf`` and ``dynval mjcf``: a catalogue robot rendered as a file, one function for both formats."""

from __future__ import annotations

import sys
from pathlib import Path

from ..errors import ParameterError, UnknownRobotError
from ..model import catalogue
from ..model.catalogue import example_robot_data as erd
from .commands import load_target, parse_sets
from .outputs import check_outputs, write


def cmd_urdf(args) -> int:
    return render_command(args, "urdf")


def cmd_mjcf(args) -> int:
    return render_command(args, "mjcf")


def render_command(args, fmt: str) -> int:
    """``dynval urdf`` and ``dynval mjcf``: a catalogue robot's text in ``fmt`` ("urdf" or "mjcf": file suffix
    .urdf or .xml), or every catalogue robot's into ``-o DIR`` with ``--all``. URDF also prints a zoo model's file
    (or a URDF path) as dynval reads it; MJCF is rendered from catalogue definitions only."""
    render, suffix = {"urdf": ("render", ".urdf"), "mjcf": ("render_mjcf", ".xml")}[fmt]
    if args.all:
        if not args.output or args.name or args.set:
            raise ParameterError("--all renders every catalogue robot with its defaults into the directory "
                                 "given by -o DIR")
        out = Path(args.output)
        try:
            out.mkdir(parents=True, exist_ok=True)
        except (FileExistsError, NotADirectoryError):
            raise ParameterError(f"-o {args.output}: not a directory") from None
        except OSError as e:
            raise ParameterError(f"-o {args.output}: cannot create it: {e.strerror}") from None
        for name, d in catalogue.definitions().items():
            write(out / f"{name}{suffix}", getattr(d, render)())
        return 0
    if not args.name:
        raise ParameterError("name a catalogue robot, or pass --all -o DIR")
    check_outputs(args)
    if args.name in catalogue.definitions():
        text = getattr(catalogue.get(args.name), render)(parse_sets(args.set))
    elif fmt == "mjcf":  # rendered from catalogue definitions only
        if args.name in erd.ZOO:
            raise ParameterError(f"{args.name!r} is an example-robot-data model: dynval mjcf renders catalogue "
                                 "robots only (see 'dynval list')")
        raise UnknownRobotError(catalogue.unknown_name_message(args.name, catalogue.definitions()))
    else:  # a zoo model (or a file): the URDF as dynval reads it, parameters are catalogue-only
        text = Path(load_target(args, args.name).urdf_path).read_text()
    if args.output:
        write(args.output, text)
    else:
        sys.stdout.write(text)
    return 0
