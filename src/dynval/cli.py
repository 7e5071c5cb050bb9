"""The ``dynval`` command line.

Exit codes: 0 success / everything passed, 1 a check failed, 2 bad input. Every
refusal is one line on stderr, never a traceback.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from . import catalogue
from .catalogue import example_robot_data as erd
from .errors import DynvalError, ParameterError


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's usage errors: one line, exit 2
        self.exit(2, f"dynval: error: {message} (see '{self.prog} --help')\n")


def _parse_sets(pairs) -> dict:
    params = {}
    for item in pairs or []:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise ParameterError(f"--set expects NAME=VALUE, got {item!r}")
        params[key.strip()] = value.strip()
    return params


def _joint_types(model) -> str:
    counts = {}
    for j in model.joints:
        counts[j.type] = counts.get(j.type, 0) + 1
    return ", ".join(f"{v} {k}" for k, v in counts.items())


def cmd_list(args) -> int:
    from .model import load_model

    rows = [("name", "DOF", "joints", "source")]
    for name, d in catalogue.definitions().items():
        m = load_model(d.render().encode())
        rows.append((name, str(m.n), _joint_types(m), d.source))
    w = [max(len(r[i]) for r in rows) for i in range(3)]
    for r in rows:
        print(f"{r[0]:<{w[0]}}  {r[1]:>{w[1]}}  {r[2]:<{w[2]}}  {r[3]}")
    if args.zoo:
        print("\nexample-robot-data (models directory: %s):" % erd.models_dir())
        for name, e in erd.ZOO.items():
            print(f"  {name:<28} {'fixed base' if e.fixed_base else 'floating base (not supported yet)':<34} {e.path}")
    else:
        print(f"\nAlso loadable: {len(erd.ZOO)} example-robot-data models ('dynval list --zoo'), or any URDF path.")
    return 0


def cmd_show(args) -> int:
    from .robot import load

    d = catalogue.get(args.name)
    robot = load(args.name, **_parse_sets(args.set))
    print(f"{d.name}: {d.summary}")
    print(f"source: {d.source}")
    print(f"URDF: {robot.urdf_path}")
    print(f"joints ({robot.nq}): {', '.join(f'{j.name} ({j.type})' for j in robot.model.joints)}")
    print("parameters:")
    for p in d.parameters:
        print(f"  {p.name:<16} = {robot.params[p.name]:<12.6g} {p.unit:<8} {p.description}")
    if robot.poses:
        print("named poses: " + ", ".join(robot.poses))
    return 0


def _write(path, text: str) -> None:
    try:
        Path(path).write_text(text)
    except OSError as e:
        raise ParameterError(f"cannot write {path}: {e.strerror}") from None


def cmd_urdf(args) -> int:
    if args.all:
        if not args.output or args.name or args.set:
            raise ParameterError("--all renders every catalogue robot with its defaults into the directory given by -o DIR")
        out = Path(args.output)
        if not out.is_dir():
            raise ParameterError(f"-o {args.output}: not a directory")
        for name, d in catalogue.definitions().items():
            _write(out / f"{name}.urdf", d.render())
        return 0
    if not args.name:
        raise ParameterError("name a catalogue robot, or pass --all -o DIR")
    text = catalogue.get(args.name).render(_parse_sets(args.set))
    if args.output:
        _write(args.output, text)
    else:
        sys.stdout.write(text)
    return 0


def _progress(i: int, total: int, label: str) -> None:
    if sys.stderr.isatty():
        bar = "#" * int(30 * i / total)
        sys.stderr.write(f"\r[{bar:<30}] {i}/{total} {label:<30}")
        if i == total:
            sys.stderr.write("\n")
        sys.stderr.flush()


def cmd_check(args) -> int:
    from . import report as rep
    from .robot import load
    from .validate import validate

    targets = list(args.targets)
    if args.all:
        targets += [n for n in catalogue.definitions() if n not in targets]
    if not targets:
        raise ParameterError("name at least one robot or URDF, or pass --all")
    params = _parse_sets(args.set)
    if params and len(targets) != 1:
        raise ParameterError("--set applies to a single catalogue robot")
    robots = [load(t, **params) for t in targets]  # refuse bad input before any work
    reports = []
    for i, robot in enumerate(robots):
        _progress(i, len(robots), robot.name)
        reports.append(validate(robot, samples=args.samples, seed=args.seed))
        _progress(i + 1, len(robots), robot.name)
    for r in reports:
        print(rep.summary(r) if args.quiet else rep.to_text(r))
        if not args.quiet:
            print()
    ok = sum(r.passed for r in reports)
    print(f"{ok}/{len(reports)} robots passed")
    for path, render in ((args.json, rep.to_json), (args.markdown, rep.to_markdown)):
        if path:
            _write(path, render(reports))
    return 0 if ok == len(reports) else 1


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="dynval", description="Rigid-body dynamics validator: Pinocchio vs. an independent Euler-Lagrange engine.")
    sub = p.add_subparsers(dest="command", parser_class=_Parser, metavar="COMMAND")
    sub.required = True

    s = sub.add_parser("list", help="list the catalogue robots", description="List the catalogue robots (name, DOF, joint types, source).")
    s.add_argument("--zoo", action="store_true", help="also list the example-robot-data models dynval can locate")
    s.set_defaults(func=cmd_list)

    s = sub.add_parser("show", help="parameters of a catalogue robot", description="Show a catalogue robot's parameters (SI units) and URDF path.")
    s.add_argument("name")
    s.add_argument("--set", action="append", metavar="K=V", help="override a parameter (repeatable)")
    s.set_defaults(func=cmd_show)

    s = sub.add_parser("urdf", help="render a catalogue robot to URDF",
                       description="Render a catalogue robot to URDF text (the files under urdf/ are 'dynval urdf --all -o urdf').")
    s.add_argument("name", nargs="?")
    s.add_argument("--all", action="store_true", help="render every catalogue robot (defaults) into -o DIR")
    s.add_argument("--set", action="append", metavar="K=V", help="override a parameter (repeatable)")
    s.add_argument("-o", "--output", metavar="FILE", help="write to FILE instead of stdout (a directory with --all)")
    s.set_defaults(func=cmd_urdf)

    s = sub.add_parser("check", help="cross-check Pinocchio and the Lagrangian engine",
                       description="Cross-check Pinocchio against the Euler-Lagrange engine, term by term. "
                                   "Exit 0 when everything passes, 1 on any disagreement, 2 on bad input.")
    s.add_argument("targets", nargs="*", metavar="NAME|URDF", help="catalogue name, example-robot-data name or URDF path")
    s.add_argument("--all", action="store_true", help="check every catalogue robot")
    s.add_argument("--samples", type=int, default=1000, help="random states per robot (default 1000)")
    s.add_argument("--seed", type=int, default=0, help="sampler seed (default 0)")
    s.add_argument("--set", action="append", metavar="K=V", help="override a catalogue parameter (single robot)")
    s.add_argument("--json", metavar="FILE", help="also write the reports as JSON")
    s.add_argument("--markdown", metavar="FILE", help="also write the reports as Markdown")
    s.add_argument("-q", "--quiet", action="store_true", help="one summary line per robot")
    s.set_defaults(func=cmd_check)
    return p


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except DynvalError as e:
        print(f"dynval: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("dynval: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
