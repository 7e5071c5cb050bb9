"""Rendering a :class:`~dynval.validate.Report` as a text table, Markdown or JSON."""

from __future__ import annotations

import json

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
