"""The ``dynval`` command line.

Exit codes: 0 success / everything passed, 1 a check failed, 2 bad input. Every
refusal is one line on stderr, never a traceback.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from . import catalogue, plots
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


def cmd_lint(args) -> int:
    from .lint import lint, to_json

    reports = [lint(t) for t in args.targets]
    for r in reports:
        print(r.to_text())
    if args.json:
        _write(args.json, to_json(reports))
    return 0 if all(r.passed for r in reports) else 1


def _progress(i: int, total: int, label: str) -> None:
    if sys.stderr.isatty():
        bar = "#" * int(30 * i / total)
        sys.stderr.write(f"\r[{bar:<30}] {i}/{total} {label:<30}")
        if i == total:
            sys.stderr.write("\n")
        sys.stderr.flush()


def _lint_notes(report) -> None:
    """The lint errors a check ran despite (they do not block it), one line each on stderr."""
    for line in report.lint:
        print(f"dynval: lint {report.robot}: {line} (checked anyway; see 'dynval lint')", file=sys.stderr)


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
        _lint_notes(reports[-1])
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


# ------------------------------------------------------------------ step and simulate
def _floats(values, option: str, robot):
    """``--q0 0.1 0.2`` or ``--q0 0.1,0.2`` as an (n,) array, or a one-line ParameterError."""
    import numpy as np

    if values is None:
        return None
    items = [s for v in values for s in v.replace(",", " ").split()]
    nums = []
    for s in items:
        try:
            x = float(s)
        except ValueError:
            raise ParameterError(f"{option}: {s!r} is not a number") from None
        if x != x or x in (float("inf"), float("-inf")):
            raise ParameterError(f"{option}: {s!r} is not a finite number")
        nums.append(x)
    if len(nums) != robot.nv:
        raise ParameterError(f"{option} expects {robot.nv} value{'s' if robot.nv != 1 else ''} for {robot.name} "
                             f"({', '.join(robot.joint_names)}), got {len(nums)}")
    return np.array(nums)


def _t_end(value):
    from .statespace import check_horizon

    return None if value is None else check_horizon(value, "--t-end")


def _check_output(path, option: str, plot: bool = False) -> None:
    """Refuse an output path that cannot be written before any integration runs."""
    if path is None:
        return
    p = Path(path)
    parent = p.parent if str(p.parent) else Path(".")
    if p.is_dir():
        raise ParameterError(f"{option} {path}: is a directory")
    if not parent.is_dir():
        raise ParameterError(f"{option} {path}: no such directory {str(parent)!r}")
    if not os.access(parent, os.W_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise ParameterError(f"{option} {path}: permission denied")
    if plot:
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        kinds = FigureCanvasAgg.get_supported_filetypes()
        if p.suffix.lower().lstrip(".") not in kinds:
            raise ParameterError(f"{option} {path}: unsupported file type {p.suffix or '(none)'!r}; use .png, .pdf or .svg")


def _write_output(path, text: str, option: str) -> None:
    try:
        _write(path, text)
    except ParameterError as e:
        raise ParameterError(f"{option}: {e}") from None


def _fmt(x: float, unit: str = "") -> str:
    if x != x:
        return "-"
    return f"{x:.6g}{' ' + unit if unit else ''}"


def cmd_step(args) -> int:
    import numpy as np

    from . import statespace as ss
    from . import tolerances as tol
    from .robot import load

    t_end = _t_end(args.t_end)
    _check_output(args.plot, "--plot", plot=True)
    _check_output(args.csv, "--csv")
    robot = load(args.name, **_parse_sets(args.set))
    q0 = _floats(args.q0, "--q0", robot)
    r = ss.step_response(robot, t_end, q0=q0, amplitude=args.amplitude, engine=args.engine)
    A, B, C, D = r.model
    n = robot.nv
    vec = lambda x: "[" + ", ".join(f"{v:.6g}" for v in x) + "]"  # noqa: E731
    print(f"{robot.name}: step response, step of {r.amplitude:g} on each input (tau = p u, p = {vec(robot.input_gain)}) "
          f"about q0 = {vec(r.x0[:n])}, u0 = {vec(r.u0)}")
    how = ("analytic" if r.engine == "lagrangian" else "5-point difference of Pinocchio's g, step "
           f"{tol.LINEARIZE_FD_STEP:g}")
    print(f"linear model (Eq 2.15-2.16) from {r.engine}, x = (q, qd), y = x; M, B, K, p exact, dg/dq {how}:")
    if n <= 2:
        for label, X in (("A", A), ("B", B)):
            print(f"  {label} = [" + ", ".join("[" + ", ".join(f"{v + 0.0:.6g}" for v in row) + "]" for row in X) + "]")
        print(f"  C = I ({2 * n}x{2 * n}), D = 0 ({2 * n}x{n})")
    lam = np.linalg.eigvals(A)
    tiny = tol.EIGENVALUE_RTOL * max(1.0, float(np.max(np.abs(lam))))
    lam = np.where(np.abs(lam.real) <= tiny, 0.0, lam.real) + 1j * np.where(np.abs(lam.imag) <= tiny, 0.0, lam.imag)
    print(f"  eigenvalues of A: {', '.join(f'{z.real + 0.0:.6g}{z.imag + 0.0:+.6g}j' for z in lam)} "
          f"({'asymptotically stable' if r.stable else 'not asymptotically stable: no final value or settling time'})")
    print(f"horizon 0-{r.t[-1]:g} s, {len(r.t)} samples; peak: largest |y| on the horizon; settling time: "
          f"|y - y_final| stays within {100 * r.settling_fraction:g} % of max|y - y_final| (MATLAB stepinfo)")
    w = max(len(s) for s in r.output_labels) + 5
    for j, inp in enumerate(r.input_labels):
        if B.shape[1] > 1:
            print(f"input {inp}:")
        print(f"  {'output':<{w}} {'final value':>12} {'peak value':>12} {'peak time':>12} {'settling time':>14}")
        for i, out in enumerate(r.output_labels):
            info = r.info[i][j]
            print(f"  {f'x{i + 1} = {out}':<{w}} {_fmt(info.final_value):>12} {_fmt(info.peak_value):>12} "
                  f"{_fmt(info.peak_time, 's'):>12} {_fmt(info.settling_time, 's'):>14}")
    scale = float(np.max(np.abs(r.linear))) or 1.0
    diffs = ", ".join(f"{e}: {r.max_difference(e):.3g} ({r.max_difference(e) / scale:.2g} of max|y|)" for e in r.nonlinear)
    print(f"nonlinear model (solve_ivp {ss.METHOD}, rtol {r.rtol:g}, atol {r.atol:g}) vs linear, max |dy|: {diffs}")
    if any(r.max_difference(e) > tol.LINEAR_AGREEMENT_FACTOR * r.rtol * scale for e in r.nonlinear):
        print("  (the curves part: the plant is nonlinear at this step size; a smaller --amplitude stays closer "
              "to the linear model)")
    if args.csv:
        _write_output(args.csv, plots.step_csv(r), "--csv")
    if args.plot:
        plots.plot_step(r, args.plot)
    return 0


def cmd_simulate(args) -> int:
    from . import statespace as ss
    from .robot import load

    t_end = _t_end(args.t_end)
    _check_output(args.plot, "--plot", plot=True)
    _check_output(args.csv, "--csv")
    robot = load(args.name, **_parse_sets(args.set))
    q0, qd0, tau = (_floats(v, o, robot) for v, o in ((args.q0, "--q0"), (args.qd0, "--qd0"), (args.tau, "--tau")))
    sim = ss.simulate(robot, q0, qd0, tau, t_end)
    units = dict(zip(robot.joint_names, ("rad" if rev else "m" for rev in robot.model.revolute)))
    vec = lambda x: "[" + ", ".join(f"{v:.6g}" for v in x) + "]"  # noqa: E731
    print(f"{robot.name}: simulated 0-{t_end:g} s from q0 = {vec(sim.q0)}, qd0 = {vec(sim.qd0)}, tau = {vec(sim.tau)} "
          f"(solve_ivp {ss.METHOD}, rtol {sim.rtol:g}, atol {sim.atol:g}, {len(sim.t)} samples)")
    for e, tr in sim.trajectories.items():
        print(f"  {e:<10} {tr.nfev:>6} RHS evaluations; E(0) = {tr.energy[0]:.10g} J, E(t_end) = {tr.energy[-1]:.10g} J, "
              f"max |E - E(0) - W_in + W_diss| = {tr.energy_balance_error:.3g} J")
    d = sim.difference()
    (dq, tq, jq), (dv, tv, jv) = d["q"], d["qd"]
    print(f"largest trajectory difference pinocchio vs lagrangian: |dq| = {dq:.3g} {units[jq]} (joint {jq}, t = {tq:.4g} s), "
          f"|dqd| = {dv:.3g} {units[jv]}/s (joint {jv}, t = {tv:.4g} s)")
    if args.csv:
        _write_output(args.csv, plots.simulation_csv(sim), "--csv")
    if args.plot:
        plots.plot_simulation(sim, robot, args.plot)
    return 0


# ------------------------------------------------------------------ symbolic equations, a user's model


def cmd_equations(args) -> int:
    from .lagrange import symbolic
    from .robot import load

    values = _parse_sets(args.set)
    if args.name in catalogue.definitions():
        catalogue.get(args.name).resolve(values)  # unknown names or non-numbers: one-line ParameterError
        eom = symbolic.derive(args.name)
    else:
        eom = symbolic.derive(load(args.name))
    if values:
        eom = eom.substitute(values)
    text = symbolic.render(eom, latex=args.latex)
    if args.output:
        _write(args.output, text)
    else:
        sys.stdout.write(text)
    return 0


def _load_model_functions(path: str) -> dict:
    """The callables M, C, g, tau defined by the Python file ``path`` (run with importlib)."""
    import importlib.machinery
    import importlib.util

    from .model_check import MODEL_FUNCTIONS

    file = Path(path)
    if not file.is_file():
        raise ParameterError(f"no such model file: {path}")
    name = "dynval_user_model_" + "".join(ch if ch.isalnum() else "_" for ch in file.stem)
    loader = importlib.machinery.SourceFileLoader(name, str(file))
    spec = importlib.util.spec_from_loader(name, loader)
    module = importlib.util.module_from_spec(spec)
    folder = str(file.resolve().parent)
    sys.path.insert(0, folder)  # so that the model can import its neighbours
    try:
        loader.exec_module(module)
    except (Exception, SystemExit) as e:  # the user's code: anything it raises (or exits with) is one line
        text = " ".join(str(e).split())
        raise DynvalError(f"model file {path} cannot be loaded: {type(e).__name__}" + (f": {text}" if text else "")) from None
    finally:
        if folder in sys.path:
            sys.path.remove(folder)
    functions = {}
    for key in MODEL_FUNCTIONS:
        value = getattr(module, key, None)
        if value is None:
            continue
        if callable(value):
            functions[key] = value
        else:
            print(f"dynval: note: {path}: {key} is a {type(value).__name__}, not a function; not checked", file=sys.stderr)
    if not functions:
        raise ParameterError(f"model file {path} defines none of the functions "
                             + ", ".join(f"{k}({', '.join(a)})" for k, (a, _) in MODEL_FUNCTIONS.items()))
    return functions


def cmd_check_model(args) -> int:
    from . import report as rep
    from .model_check import validate_model
    from .robot import load

    robot = load(args.robot, **_parse_sets(args.set))
    functions = _load_model_functions(args.model)
    report = validate_model(robot, samples=args.samples, seed=args.seed, **functions)
    _lint_notes(report)
    print(f"{args.model}: checking {', '.join(functions)} against Pinocchio")
    print(rep.summary(report) if args.quiet else rep.to_text(report))
    for path, render in ((args.json, rep.to_json), (args.markdown, rep.to_markdown)):
        if path:
            _write(path, render([report]))
    return 0 if report.passed else 1


def _report_options(s) -> None:
    """The options 'check' and 'check-model' share: sampling, parameters, report files."""
    s.add_argument("--samples", type=int, default=1000, help="random states per robot (default 1000)")
    s.add_argument("--seed", type=int, default=0, help="sampler seed (default 0)")
    s.add_argument("--set", action="append", metavar="K=V", help="override a catalogue parameter (single robot)")
    s.add_argument("--json", metavar="FILE", help="also write the report(s) as JSON")
    s.add_argument("--markdown", metavar="FILE", help="also write the report(s) as Markdown")
    s.add_argument("-q", "--quiet", action="store_true", help="one summary line per robot")


def _add_model_commands(sub) -> None:
    """Add the ``equations`` and ``check-model`` subcommands to ``sub`` (build_parser's subparsers)."""
    s = sub.add_parser("equations", help="derive the equations of motion symbolically, step by step",
                       description="Derive a robot's equations of motion in SymPy the lecture's way (ch. 2, Example 1, "
                                   "Eq 2.4-2.9): kinetic energy, potential energy, the Lagrangian, Lagrange's equation, "
                                   "then M, C, g and, for one DOF, the state-space form. Catalogue parameters stay "
                                   "symbols (l1, m2, phi, ...). At most 4 DOF. Exit 0, or 2 on bad input.")
    s.add_argument("name", metavar="NAME|URDF", help="catalogue name, example-robot-data name or URDF path")
    s.add_argument("--latex", action="store_true", help="write the expressions in LaTeX")
    s.add_argument("--set", action="append", metavar="K=V",
                   help="put the number V for parameter K into the equations, exactly (0.3 -> 3/10; repeatable)")
    s.add_argument("-o", "--output", metavar="FILE", help="write to FILE instead of stdout")
    s.set_defaults(func=cmd_equations)

    s = sub.add_parser("check-model", help="check a hand-derived M, C, g, tau against Pinocchio",
                       description="Check the functions M(q), C(q, qd), g(q), tau(q, qd, qdd) defined in a Python file "
                                   "(numpy in, numpy out, one configuration per call) against Pinocchio on the seeded "
                                   "samples of 'dynval check', including the Mdot - 2C skew test. Exit 0 when every "
                                   "row passes, 1 on any disagreement, 2 on bad input.")
    s.add_argument("robot", metavar="ROBOT", help="catalogue name, example-robot-data name or URDF path")
    s.add_argument("model", metavar="MODEL.py", help="Python file defining any of M, C, g, tau")
    _report_options(s)
    s.set_defaults(func=cmd_check_model)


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

    s = sub.add_parser("lint", help="physical consistency of a URDF's inertial data",
                       description="Lint URDFs: inertial data (mass, inertia, triangle inequality, CoM, plausibility), "
                                   "joints (axes, limits, types, mimic, loops) and names. One line per finding. "
                                   "Exit 0 clean (warnings allowed), 1 on any error finding, 2 when unreadable.")
    s.add_argument("targets", nargs="+", metavar="URDF|NAME", help="URDF path, catalogue or example-robot-data name")
    s.add_argument("--json", metavar="FILE", help="also write the findings as JSON")
    s.set_defaults(func=cmd_lint)

    s = sub.add_parser("check", help="cross-check Pinocchio and the Lagrangian engine",
                       description="Cross-check Pinocchio against the Euler-Lagrange engine, term by term. "
                                   "Exit 0 when everything passes, 1 on any disagreement, 2 on bad input.")
    s.add_argument("targets", nargs="*", metavar="NAME|URDF", help="catalogue name, example-robot-data name or URDF path")
    s.add_argument("--all", action="store_true", help="check every catalogue robot")
    _report_options(s)
    s.set_defaults(func=cmd_check)

    s = sub.add_parser("step", help="step response: linear model and nonlinear model, both engines",
                       description="Step response of a robot about q0 (lecture Algorithm 2.1, Fig 2.3): the linear model "
                                   "(A, B, C = I, D = 0; Eq 2.15-2.16) by scipy.signal, and the nonlinear model integrated "
                                   "with the forward dynamics of Pinocchio and of the Lagrangian engine. Prints final value, "
                                   "peak value and time, settling time (2 %%). Outputs x1..xn = q (rad or m), "
                                   "xn+1..x2n = qd (rad/s or m/s); input u with tau = p u.")
    s.add_argument("name", metavar="NAME|URDF")
    s.add_argument("--t-end", type=float, metavar="S", help="horizon in s (default: from the slowest mode; 250 s for spring_mass_damper)")
    s.add_argument("--q0", nargs="+", metavar="Q", help="operating point, one value per joint (rad or m; default 0)")
    s.add_argument("--amplitude", type=float, default=1.0, help="step size in input units (default 1)")
    s.add_argument("--engine", choices=("pinocchio", "lagrangian"), default="pinocchio", help="engine of the linear model (default pinocchio)")
    s.add_argument("--set", action="append", metavar="K=V", help="override a catalogue parameter (repeatable)")
    s.add_argument("--plot", metavar="FILE.png", help="write the figure (Fig 2.3 layout)")
    s.add_argument("--csv", metavar="FILE", help="write t, x1, x2, ... (linear model), then the nonlinear curves")
    s.set_defaults(func=cmd_step)

    s = sub.add_parser("simulate", help="integrate the equations of motion with both engines",
                       description="Integrate M qdd + C qd + g + B qd + K q = tau (constant tau) with Pinocchio's ABA and "
                                   "with the Lagrangian engine; print the energy balance and the largest difference "
                                   "between the two trajectories.")
    s.add_argument("name", metavar="NAME|URDF")
    s.add_argument("--tau", nargs="+", metavar="TAU", help="constant joint force, one value per joint (N m or N; default 0)")
    s.add_argument("--q0", nargs="+", metavar="Q", help="initial position, one value per joint (rad or m; default 0)")
    s.add_argument("--qd0", nargs="+", metavar="QD", help="initial velocity, one value per joint (rad/s or m/s; default 0)")
    s.add_argument("--t-end", type=float, default=5.0, metavar="S", help="horizon in s (default 5)")
    s.add_argument("--set", action="append", metavar="K=V", help="override a catalogue parameter (repeatable)")
    s.add_argument("--plot", metavar="FILE.png", help="write joint trajectories of both engines, total energy, their difference")
    s.add_argument("--csv", metavar="FILE", help="write t, then q, qd, E of each engine")
    s.set_defaults(func=cmd_simulate)
    _add_model_commands(sub)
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
