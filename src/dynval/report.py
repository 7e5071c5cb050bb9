"""The result of a check: :class:`Check` rows in a :class:`Report`, and its renderings
as a text table, Markdown or JSON.

:func:`dynval.validate` and :func:`dynval.validate_model` fill a Report; the CLI prints it.
This module needs nothing from either (records and renderers only).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field

from .errors import ParameterError


@dataclass(frozen=True)
class Check:
    """One row of a report.

    ``engine`` is "both" for a comparison (the candidate, i.e. the Lagrangian engine or
    a user's model, against the Pinocchio reference) or the engine a property check ran
    on (its ``name``: "pinocchio", "lagrangian", "symbolic", or "model" for
    :func:`dynval.validate_model`). Errors are max-abs over entries and samples;
    ``max_rel`` divides by the sample's reference norm, or by the robot's scale
    of the quantity when that is larger (so that a reference near zero does not make
    rounding look like a 100 % error). ``worst_sample`` indexes the
    report's ``samples``; ``worst_entry`` names joints (row, column for matrices).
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


@dataclass
class Report:
    """Result of :func:`dynval.validate`; ``passed`` is True when every check passed.

    ``lint`` holds one line per lint error of the robot that did not block the check
    (e.g. a triangle-inequality violation), so that callers can show it.
    """

    robot: str
    joint_names: tuple
    n_samples: int
    seed: int
    samples: list = field(default_factory=list)
    checks: list = field(default_factory=list)
    lint: list = field(default_factory=list)

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    def failures(self) -> list[Check]:
        return [c for c in self.checks if not c.passed]

    def check(self, quantity: str, engine: str = "both") -> Check:
        """The row for ``quantity`` on ``engine``."""
        for c in self.checks:
            if c.quantity == quantity and c.engine == engine:
                return c
        rows = ", ".join(f"{c.quantity!r} [{c.engine}]" for c in self.checks)
        raise ParameterError(f"report of {self.robot} has no row {quantity!r} [{engine}]; rows: {rows}")

    def to_dict(self) -> dict:
        return {"robot": self.robot, "passed": self.passed, "joint_names": list(self.joint_names),
                "n_samples": self.n_samples, "seed": self.seed, "samples": self.samples,
                "checks": [asdict(c) for c in self.checks], "lint": list(self.lint)}

    def __str__(self) -> str:
        return to_text(self)


_HEAD = ("quantity", "engine", "max abs err", "max rel err", "rtol", "atol", "worst sample", "worst entry", "result")


def _rows(report):
    for c in report.checks:
        sample = report.samples[c.worst_sample] if c.worst_sample < len(report.samples) else str(c.worst_sample)
        show_note = c.note and (not c.passed or c.quantity == "C")  # C: say whether the factorisations differ
        yield (c.quantity, c.engine, f"{c.max_abs:.2e}", f"{c.max_rel:.2e}", f"{c.rtol:.0e}", f"{c.atol:.1e}",
               sample, c.worst_entry, ("pass" if c.passed else "FAIL") + (f"  ({c.note})" if show_note else ""))


def summary(report) -> str:
    """One line: robot, verdict, counts."""
    bad = report.failures()
    verdict = "PASS" if not bad else "FAIL (" + ", ".join(f"{c.quantity} [{c.engine}]" for c in bad) + ")"
    return f"{report.robot}: {verdict}  ({len(report.checks)} checks, {report.n_samples} samples + {len(report.samples) - report.n_samples} poses, seed {report.seed})"


def to_text(report) -> str:
    """A fixed-width table with a summary line on top."""
    rows = [_HEAD] + list(_rows(report))
    widths = [max(len(r[i]) for r in rows) for i in range(len(_HEAD) - 1)]
    lines = [summary(report)]
    for k, r in enumerate(rows):
        lines.append("  " + "  ".join(r[i].ljust(widths[i]) for i in range(len(widths))) + "  " + r[-1])
        if k == 0:
            lines.append("  " + "  ".join("-" * w for w in widths) + "  ------")
    return "\n".join(lines)


def to_markdown(reports) -> str:
    """Markdown: a section per robot, one table each."""
    out = []
    for report in reports:
        out.append(f"## {report.robot}: {'PASS' if report.passed else 'FAIL'}\n")
        out.append(f"{report.n_samples} samples + {len(report.samples) - report.n_samples} named poses, seed {report.seed}.\n")
        out.append("| " + " | ".join(_HEAD) + " |")
        out.append("|" + "---|" * len(_HEAD))
        for r in _rows(report):
            out.append("| " + " | ".join(x.replace("|", "\\|") for x in r) + " |")
        out.append("")
    return "\n".join(out)


def to_json(reports) -> str:
    """JSON: ``{"passed": bool, "robots": [report.to_dict(), ...]}``."""
    return json.dumps({"passed": all(r.passed for r in reports), "robots": [r.to_dict() for r in reports]}, indent=2)
