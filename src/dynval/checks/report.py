"""The result of a check: :class:`Check` rows in a :class:`Report`, and its renderings
as a text table, Markdown or JSON.

:func:`dynval.validate` and :func:`dynval.validate_model` fill a Report; the CLI prints it.
This module needs nothing from either (records and renderers only).
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import asdict, dataclass, field

import numpy as np

from ..errors import ParameterError
from ..foundation.inputs import plural, printable


@dataclass(frozen=True)
class Check:
    """One row of a report.

    ``engine`` names a comparison's two sides, "both" (the Lagrangian engine against the Pinocchio
    reference, :func:`dynval.validate`) or "model vs pinocchio" (a user's model,
    :func:`dynval.validate_model`), or the engine a property check ran on (its ``name``: "pinocchio",
    "lagrangian", "symbolic", or "model"). Errors are max-abs over entries and samples;
    ``max_rel`` divides by the sample's reference norm, or by the robot's scale
    of the quantity when that is larger (so that a reference near zero does not make
    rounding look like a 100 % error). ``worst_sample`` is the worst sample's index in the run (random
    sample i: i, named pose k: ``n_samples + k``; -1: the row compares no sampled state) and ``worst_label``
    its label; ``worst_entry`` names joints (row, column for matrices). ``skipped`` says why a row compared
    nothing (forward dynamics where M is singular): such a row is neither a pass nor a failure.
    """

    quantity: str
    engine: str
    max_abs: float
    max_rel: float
    rtol: float
    atol: float
    passed: bool
    worst_sample: int
    worst_entry: str = ""
    note: str = ""
    #: the worst sample's state, {"q": [...], "qd": [...], "qdd": [...], "tau": [...]} (lists, dynval's
    #: coordinates), so that a failure can be reproduced without dynval's internals
    worst_state: dict | None = field(default=None, compare=False, hash=False)
    #: each sample's error over its bound (N,), 1 at the tolerance (``dynval check --plot``); not in the JSON
    #: (first chunk only: ``report.samples`` labels them; nan where the row skipped a sample)
    ratios: object = field(default=None, compare=False, hash=False, repr=False)
    worst_label: str = ""
    skipped: str = ""
    #: how bad the worst sample of the whole run is, larger is worse: its error over tolerance (what ``margin``
    #: gives), or for a row without ``ratios`` the row's own measure (merges chunks); not in the JSON
    order: float | None = field(default=None, compare=False, hash=False, repr=False)

    @property
    def margin(self) -> float:
        """The worst sample's error over its tolerance (< 1 passes; nan when the row has no per-sample bound)."""
        if self.ratios is None or self.skipped:
            return float("nan")
        if self.order is not None:  # over every sample (the ratios may hold only the first chunk)
            return float(self.order)
        return float(np.nanmax(self.ratios)) if np.any(~np.isnan(self.ratios)) else float("nan")


@dataclass
class Report:
    """Result of :func:`dynval.validate`; ``passed`` is True when every check passed.

    ``lint`` holds one line per lint error of the robot that did not block the check
    (e.g. a triangle-inequality violation), so that callers can show it; ``lint_findings`` every lint
    finding (errors that did not block, warnings, infos) as ``{"severity", "code", "element", "message"}``:
    none of them changes ``passed``. ``notes`` what the
    report should say about how the robot was loaded (a base welded on request, mimic joints).
    ``samples`` labels the samples whose per-sample ``ratios`` the rows hold (at most the first chunk,
    :data:`dynval.checks.validate.SAMPLE_CHUNK` random samples and the named poses; all of them for a check of at
    most that size); ``n_poses`` counts the named poses.
    ``nq``, ``nv`` and ``floating_base`` describe the coordinates (0 when unknown); ``comparison`` is
    the engine label of the comparison rows ("both", or "model vs pinocchio" for a user's model).
    """

    robot: str
    joint_names: tuple
    n_samples: int
    seed: int
    samples: list = field(default_factory=list)
    checks: list = field(default_factory=list)
    lint: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    nq: int = 0
    nv: int = 0
    floating_base: bool = False
    comparison: str = "both"
    n_poses: int | None = None
    lint_findings: list = field(default_factory=list)

    @property
    def poses(self) -> int:
        """How many named poses were evaluated besides the ``n_samples`` random samples."""
        return len(self.samples) - self.n_samples if self.n_poses is None else self.n_poses

    @property
    def passed(self) -> bool:
        """True when no row failed (skipped rows and lint findings do not change it)."""
        return all(c.passed for c in self.checks)

    @property
    def failures(self) -> list[Check]:
        return [c for c in self.checks if not c.passed]

    @property
    def skipped(self) -> list[Check]:
        return [c for c in self.checks if c.skipped]

    def to_json(self) -> str:
        """This report as :func:`to_json` writes it (``{"passed": ..., "robots": [this report]}``)."""
        return to_json([self])

    def check(self, quantity: str, engine: str | None = None) -> Check:
        """The row for ``quantity`` on ``engine`` (default: the comparison row, :attr:`comparison`)."""
        engine = self.comparison if engine is None else engine
        for c in self.checks:
            if c.quantity == quantity and c.engine == engine:
                return c
        rows = ", ".join(f"{c.quantity!r} [{c.engine}]" for c in self.checks)
        raise ParameterError(f"report of {self.robot} has no row {quantity!r} [{engine}]; rows: {rows}")

    def to_dict(self) -> dict:
        return {"robot": self.robot, "passed": self.passed, "nq": self.nq, "nv": self.nv,
                "floating_base": self.floating_base, "joint_names": list(self.joint_names),
                "n_samples": self.n_samples, "seed": self.seed, "samples": self.samples,
                "n_poses": self.poses, "checks": [_row_dict(c) for c in self.checks], "lint": list(self.lint),
                "lint_findings": [dict(f) for f in self.lint_findings], "notes": list(self.notes)}

    def __str__(self) -> str:
        return to_text(self)

    def __repr__(self) -> str:
        return (f"Report({self.robot!r}, passed={self.passed}, checks={len(self.checks)}, "
                f"samples={self.n_samples} + {plural(self.poses, 'pose')}, seed={self.seed})")


def _row_dict(c: Check) -> dict:
    """A row for the JSON: its fields, the per-sample ratios as their maximum ``error_over_tolerance``; a skipped
    row's ``passed`` is null."""
    row = {k: v for k, v in asdict(c).items() if k not in ("ratios", "order")}
    row["error_over_tolerance"] = None if c.ratios is None or c.skipped else c.margin
    if c.skipped:
        row["passed"] = None
    return row


# ---- merging the rows of chunks (dynval.validate), lint findings as report data
def merge_rows(rows: list[Check] | None, chunk: list[Check]) -> list[Check]:
    """The rows of the chunks so far merged with the next chunk's (:func:`merge`); a row only the earlier chunks
    have (the regressor's, first chunk only) stays."""
    if rows is None:
        return chunk
    new = {(c.quantity, c.engine): c for c in chunk}
    return [merge(c, new[(c.quantity, c.engine)]) if (c.quantity, c.engine) in new else c for c in rows]


def _badness(c: Check) -> tuple:
    """Sorts a failing row above a passing one, then by how bad its worst sample is (``Check.order``)."""
    return (not c.passed, -math.inf if c.order is None or c.order != c.order else c.order)


def merge(a: Check, b: Check) -> Check:
    """One row from two chunks' rows ``a`` (earlier) and ``b``: the larger errors, passed when both passed,
    the worse of the two worst samples (with its state and note), ``a``'s per-sample ratios (the first chunk's);
    a skipped side gives the other."""
    if b.skipped:
        return a
    if a.skipped:
        return dataclasses.replace(b, ratios=a.ratios)
    worst = b if _badness(b) > _badness(a) else a
    return dataclasses.replace(worst, max_abs=float(np.max([a.max_abs, b.max_abs])),
                               max_rel=float(np.max([a.max_rel, b.max_rel])), passed=a.passed and b.passed,
                               ratios=a.ratios, order=max(_badness(a)[1], _badness(b)[1]))


def lint_lines(lint) -> list[str]:
    """The lint errors that did not block the check, one line each (``Report.lint``)."""
    return [f"{f.severity} {f.code}: {f.element}: {f.message}" for f in lint.errors]


def lint_findings(lint) -> list[dict]:
    """Every finding of the lint report as {"severity", "code", "element", "message"} (``Report.lint_findings``)."""
    return [{"severity": f.severity, "code": f.code, "element": f.element, "message": f.message}
            for f in lint.findings]


#: how a row's note begins when its tolerance was widened (q̈ for an ill-conditioned M): shown even when it passes
WIDENED = "tolerance widened"
#: how a note says that M is singular at some samples (forward dynamics skipped there): shown even when it passes
SINGULAR_NOTE = "M singular"

_HEAD = ("quantity", "engine", "max abs err", "max rel err", "rtol", "atol", "worst sample", "worst entry", "result")


def _sample_label(report, c) -> str:
    """The worst sample's label; "-" for a row of no sample (worst_sample -1: the URDF's parameters)."""
    if c.worst_sample < 0 or c.skipped:
        return "-"
    if c.worst_label:
        return c.worst_label
    return report.samples[c.worst_sample] if c.worst_sample < len(report.samples) else str(c.worst_sample)


def _result(c: Check) -> str:
    """pass, FAIL or skipped; failing rows, C (whether the factorisations differ), widened tolerances and
    skipped rows say their note."""
    if c.skipped:
        return f"skipped  ({c.skipped})"
    show_note = c.note and (not c.passed or c.quantity == "C" or c.note.startswith((WIDENED, SINGULAR_NOTE)))
    return ("pass" if c.passed else "FAIL") + (f"  ({c.note})" if show_note else "")


def _rows(report):
    """The table's rows, each cell printable (control characters of names escaped)."""
    for c in report.checks:
        yield tuple(printable(x) for x in (
            c.quantity, c.engine, f"{c.max_abs:.2e}", f"{c.max_rel:.2e}", f"{c.rtol:.0e}", f"{c.atol:.1e}",
            _sample_label(report, c), c.worst_entry, _result(c)))


def _counts(report) -> str:
    """"N checks, N samples + N poses, seed S" (singular nouns for one)."""
    return (f"{plural(len(report.checks), 'check')}, {plural(report.n_samples, 'sample')} + "
            f"{plural(report.poses, 'pose')}, seed {report.seed}")


def summary(report) -> str:
    """One line: robot, verdict, counts."""
    bad = report.failures
    verdict = "PASS" if not bad else "FAIL (" + ", ".join(f"{c.quantity} [{c.engine}]" for c in bad) + ")"
    skipped = f", {len(report.skipped)} skipped" if report.skipped else ""
    return printable(f"{report.robot}: {verdict}  ({_counts(report)}{skipped})")


#: what a lint finding means for the verdict, said beside the findings in every rendering
LINT_VERDICT = "they do not change PASS/FAIL (errors that would block the check refuse it instead); see 'dynval lint'"


def lint_line(report) -> str:
    """One line counting the report's lint findings by severity, with their codes, and what they mean for the
    verdict; "" if none."""
    findings = report.lint_findings
    if not findings:
        return ""
    parts = []
    for severity in ("error", "warning", "info"):
        codes = [f["code"] for f in findings if f["severity"] == severity]
        if codes:
            noun = "info finding" if severity == "info" else severity
            parts.append(f"{plural(len(codes), noun)} ({', '.join(sorted(set(codes)))})")
    return f"lint: {', '.join(parts)}: {LINT_VERDICT}"


def _worst_states(report) -> list[str]:
    """One line per failing row: the worst sample's state, to reproduce it (``engine.terms(q, qd, qdd, tau)``)."""
    out = []
    for c in report.failures:
        if c.worst_state:
            sample = _sample_label(report, c)
            out.append(printable(f"worst sample of {c.quantity} [{c.engine}] ({sample}): "
                                 + ", ".join(f"{k} = {_vec(v)}" for k, v in c.worst_state.items())))
    return out


def to_text(report) -> str:
    """A fixed-width table with a summary line on top, and the worst sample's state of each failing row."""
    rows = [_HEAD] + list(_rows(report))
    widths = [max(len(r[i]) for r in rows) for i in range(len(_HEAD) - 1)]
    lint = lint_line(report)
    lines = [summary(report)] + [f"  note: {printable(note)}" for note in report.notes]
    lines += [f"  {lint}"] if lint else []
    for k, r in enumerate(rows):
        lines.append("  " + "  ".join(r[i].ljust(widths[i]) for i in range(len(widths))) + "  " + r[-1])
        if k == 0:
            lines.append("  " + "  ".join("-" * w for w in widths) + "  ------")
    lines += [f"  {line}" for line in _worst_states(report)]
    return "\n".join(lines)


def to_markdown(reports) -> str:
    """Markdown: a section per robot, one table each."""
    out = []
    for report in reports:
        out.append(f"## {printable(report.robot)}: {'PASS' if report.passed else 'FAIL'}\n")
        out.append(f"{plural(report.n_samples, 'sample')} + {plural(report.poses, 'named pose')}, "
                   f"seed {report.seed}.\n")
        lint = lint_line(report)
        notes = [printable(note) for note in report.notes] + ([lint] if lint else [])
        out += [f"- {note}" for note in notes] + ([""] if notes else [])
        out.append("| " + " | ".join(_HEAD) + " |")
        out.append("|" + "---|" * len(_HEAD))
        for r in _rows(report):
            out.append("| " + " | ".join(x.replace("|", "\\|") for x in r) + " |")
        worst = _worst_states(report)
        out += ([""] if worst else []) + [f"- {line}" for line in worst]
        out.append("")
    return "\n".join(out)


def to_json(reports) -> str:
    """JSON: ``{"passed": bool, "robots": [report.to_dict(), ...]}``."""
    return json.dumps({"passed": all(r.passed for r in reports), "robots": [r.to_dict() for r in reports]}, indent=2)


# ---- step responses and simulations
# Renderers of :class:`dynval.sim.step_response.StepResponse` and :class:`dynval.sim.simulation.Simulation`
# (``dynval step`` and ``dynval simulate``); they receive the result objects and import neither module.


def _vec(x) -> str:
    return "[" + ", ".join(f"{v:.6g}" for v in x) + "]"


def _fmt(x: float, unit: str = "") -> str:
    """``x`` to 6 digits with its unit, or "-" for nan (no final value, not settled)."""
    if x != x:
        return "-"
    return f"{x:.6g}{' ' + unit if unit else ''}"


def step_text(r, robot) -> str:
    """``dynval step``'s report of a step response ``r`` of ``robot``: the linear model (A and B up to
    2 DOF), its eigenvalues, a table of final value, peak and settling time per output and input,
    and the largest difference of each engine's nonlinear curves from the linear ones."""
    import numpy as np

    from .. import tolerances as tol

    A, B, C, D = r.model
    n = robot.nv
    lines = [f"{robot.name}: step response, step of {r.amplitude:g} on each input "
             f"(tau = p u, p = {_vec(robot.input_gain)}) about q0 = {_vec(r.x0[:n])}, u0 = {_vec(r.u0)}",
             f"linear model (Eq 2.15-2.16) from {r.engine}, x = (q, qd), y = x; M, B, K, p exact, dg/dq analytic:"]
    if n <= 2:
        for label, X in (("A", A), ("B", B)):
            rows = ("[" + ", ".join(f"{v + 0.0:.6g}" for v in row) + "]" for row in X)
            lines.append(f"  {label} = [" + ", ".join(rows) + "]")
        lines.append(f"  C = I ({2 * n}x{2 * n}), D = 0 ({2 * n}x{n})")
    lam = np.linalg.eigvals(A)
    tiny = tol.EIGENVALUE_RTOL * max(1.0, float(np.max(np.abs(lam))))
    lam = np.where(np.abs(lam.real) <= tiny, 0.0, lam.real) + 1j * np.where(np.abs(lam.imag) <= tiny, 0.0, lam.imag)
    stability = "asymptotically stable" if r.stable else "not asymptotically stable: no final value or settling time"
    lines.append(f"  eigenvalues of A: {', '.join(f'{z.real + 0.0:.6g}{z.imag + 0.0:+.6g}j' for z in lam)} "
                 f"({stability})")
    lines.append(f"horizon 0-{r.t[-1]:g} s, {len(r.t)} samples; peak: largest |y| on the horizon; settling time: "
                 f"|y - y_final| stays within {100 * r.settling_fraction:g} % of max|y - y_final| (MATLAB stepinfo)")
    w = max(len(s) for s in r.output_labels) + 5
    for j, inp in enumerate(r.input_labels):
        if B.shape[1] > 1:
            lines.append(f"input {inp}:")
        lines.append(f"  {'output':<{w}} {'final value':>12} {'peak value':>12} {'peak time':>12} "
                     f"{'settling time':>14}")
        for i, out in enumerate(r.output_labels):
            info = r.info[i][j]
            lines.append(f"  {f'x{i + 1} = {out}':<{w}} {_fmt(info.final_value):>12} {_fmt(info.peak_value):>12} "
                         f"{_fmt(info.peak_time, 's'):>12} {_fmt(info.settling_time, 's'):>14}")
    scale = float(np.max(np.abs(r.linear))) or 1.0
    diffs = ", ".join(f"{e}: {r.max_difference(e):.3g} ({r.max_difference(e) / scale:.2g} of max|y|)"
                      for e in r.nonlinear)
    lines.append(f"nonlinear model (solve_ivp {r.method}, rtol {r.rtol:g}, atol {r.atol:g}) vs linear, "
                 f"max |dy|: {diffs}")
    for e, times in (r.escaped or {}).items():
        for j, te in enumerate(times):
            if te == te:  # not nan
                lines.append(f"  {e}, input {r.input_labels[j]}: the nonlinear model left the operating point after "
                             f"t = {te:g} s (a joint moved {tol.STEP_ESCAPE:g}x farther than the larger of the "
                             f"linear model's largest deflection and {tol.STEP_DEFLECTION_REVOLUTE:g} rad); "
                             "its curve ends there")
    if any(r.max_difference(e) > tol.LINEAR_AGREEMENT_FACTOR * r.rtol * scale for e in r.nonlinear):
        lines.append("  (the curves part: the plant is nonlinear at this step size; a smaller --amplitude stays closer "
                     "to the linear model)")
    return "\n".join(printable(line) for line in lines)  # names are data: no line of their own


def simulation_text(sim, robot) -> str:
    """``dynval simulate``'s report of a simulation ``sim`` of ``robot``: the run, each engine's energy
    balance, and the largest difference between the two engines' trajectories."""
    units = dict(zip(robot.joint_names, ("rad" if rev else "m" for rev in robot.model.revolute)))
    lines = [f"{robot.name}: simulated 0-{sim.t[-1]:g} s from q0 = {_vec(sim.q0)}, qd0 = {_vec(sim.qd0)}, "
             f"tau = {_vec(sim.tau)} (solve_ivp {sim.method}, rtol {sim.rtol:g}, atol {sim.atol:g}, "
             f"{len(sim.t)} samples)"]
    for e, tr in sim.trajectories.items():
        lines.append(f"  {e:<10} {tr.nfev:>6} RHS evaluations; E(0) = {tr.energy[0]:.10g} J, "
                     f"E(t_end) = {tr.energy[-1]:.10g} J, "
                     f"max |E - E(0) - W_in + W_diss| = {tr.energy_balance_error:.3g} J")
    if len(sim.trajectories) == 2:
        a, b = sim.trajectories
        (dq, tq, jq), (dv, tv, jv) = (sim.difference(a, b)[key] for key in ("q", "qd"))
        lines.append(f"largest trajectory difference {a} vs {b}: "
                     f"|dq| = {dq:.3g} {units[jq]} (joint {jq}, t = {tq:.4g} s), "
                     f"|dqd| = {dv:.3g} {units[jv]}/s (joint {jv}, t = {tv:.4g} s)")
    return "\n".join(printable(line) for line in lines)  # names are data: no line of their own


# ---------------------------------------------------------------- sweeps (dynval check --zoo)
#: the comparisons a sweep table shows, one column each (the worst relative error over the samples)
SWEEP_COLUMNS = ("M", "Mdot", "C qd", "g", "tau", "qdd", "T", "V")


def sweep_table(results) -> str:
    """One row per :class:`dynval.checks.sweep.SweepResult`: robot, nq, nv, base, mimic joints, the worst relative
    error per quantity, seconds, and pass / FAIL / the reason it was not checked."""
    head = ("robot", "nq", "nv", "base", "mimic") + SWEEP_COLUMNS + ("s", "result")
    rows = [head]
    for r in results:
        worst = r.worst()
        verdict = {True: "pass", False: "FAIL"}.get(r.passed, f"not checked: {r.reason}")
        rows.append(tuple(printable(x) for x in (
            r.robot, str(r.nq or "-"), str(r.nv or "-"), "floating" if r.floating_base else "fixed",
            str(len(r.mimic_joints)), *(f"{worst[q]:.1e}" if q in worst else "-" for q in SWEEP_COLUMNS),
            f"{r.seconds:.1f}", verdict)))
    widths = [max(len(row[i]) for row in rows) for i in range(len(head) - 1)]
    lines = ["  ".join(c.ljust(w) for c, w in zip(row[:-1], widths)) + "  " + row[-1] for row in rows]
    lines.insert(1, "  ".join("-" * w for w in widths) + "  ------")
    return "\n".join(lines)


def sweep_json(results) -> str:
    """JSON: ``{"passed": ..., "robots": [one object per robot]}``; each has "robot", "nq", "nv",
    "floating_base", "passed" (null when not checked), "reason" when not checked, and the report."""
    checked = [r for r in results if r.passed is not None]
    return json.dumps({"passed": all(r.passed for r in checked), "checked": len(checked), "total": len(results),
                       "robots": [r.to_dict() for r in results]}, indent=2)
