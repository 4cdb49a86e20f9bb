"""``cosim check``'s report: one table per group (claim, measured, predicted, tolerance, verdict), its notes
(what is co-simulated and why the tolerances), and its figures."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from ..results import atomic_write
from . import GroupResult
from .check import Check


def _g(x: float) -> str:
    return f"{x:.4g}"


def _cell(text: str) -> str:
    """Text for a Markdown table cell (pipes escaped, on one line)."""
    return text.replace("|", "\\|").replace("\n", " ")


CHECK_HEADER = "| | check | claim | measured | | predicted | tolerance | why this tolerance |"


def check_row(c: Check, name: bool = True) -> str:
    """One check as a Markdown table row: verdict, (name), claim, measured, relation, predicted, tolerance, why."""
    unit = f" {c.unit}" if c.unit else ""
    first = f"| {'✅' if c.passed else '❌ FAIL'} |" + (f" `{c.name}` |" if name else "")
    return (
        f"{first} {_cell(c.claim)} | {_g(c.measured)}{unit} | {c.sign} | {_g(c.predicted)}{unit} | "
        f"{_g(c.tolerance)} | {_cell(c.why)} |"
    )


def render(results: Sequence[GroupResult], title: str = "Verification") -> str:
    """The report as Markdown (figures linked relative to the report's folder)."""
    n_checks = sum(len(r.checks) for r in results)
    n_failed = sum(r.failed for r in results)
    seconds = sum(r.seconds for r in results)
    lines = [
        f"# {title}",
        "",
        f"{n_checks} checks in {len(results)} groups, {n_failed} failed; {seconds:.0f} s.  Every predicted number is "
        "computed when the check runs (python-control, the modelgen model, closed forms); the tolerance of each "
        "check says where it comes from.",
        "",
        "| group | checks | failed | s |",
        "|---|---|---|---|",
    ]
    for r in results:
        lines.append(
            f"| [{r.group.name}](#{r.group.name.replace('.', '')}) | {len(r.checks)} | {r.failed} | {r.seconds:.1f} |"
        )
    for r in results:
        lines += ["", f'<a id="{r.group.name.replace(".", "")}"></a>', f"## {r.group.name}: {r.group.title}", ""]
        if r.group.notes:
            lines += [r.group.notes, ""]
        if r.error:
            lines += [f"**The group failed to run:** `{_cell(r.error)}`", ""]
        if r.checks:
            lines += [CHECK_HEADER, "|---|---|---|---|---|---|---|---|"]
            lines += [check_row(c) for c in r.checks]
        figures = list(dict.fromkeys(c.figure for c in r.checks if c.figure))
        for f in figures:
            lines += ["", f"![{f}]({f})"]
    return "\n".join(lines) + "\n"


def write_check_report(results: Sequence[GroupResult], out: Path) -> Path:
    """Write ``out/check.md`` (atomically) and return its path."""
    path = out / "check.md"
    atomic_write(path, lambda tmp: Path(tmp).write_text(render(results), encoding="utf-8"))
    return path
