"""``cosim check``'s report: one table per group (claim, measured, predicted, tolerance, verdict), its notes
(what is co-simulated and why the tolerances), and its figures."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Sequence
from pathlib import Path

from . import GroupResult


def _g(x: float) -> str:
    return f"{x:.4g}"


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def render(results: Sequence[GroupResult], title: str = "Verification") -> str:
    """The report as Markdown (figures linked relative to the report's folder)."""
    n_checks = sum(len(r.checks) for r in results)
    n_failed = sum(1 for r in results for c in r.checks if not c.passed) + sum(1 for r in results if r.error)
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
        failed = sum(1 for c in r.checks if not c.passed) + (1 if r.error else 0)
        lines.append(
            f"| [{r.group.name}](#{r.group.name.replace('.', '')}) | {len(r.checks)} | {failed} | {r.seconds:.1f} |"
        )
    for r in results:
        lines += ["", f'<a id="{r.group.name.replace(".", "")}"></a>', f"## {r.group.name}: {r.group.title}", ""]
        if r.group.notes:
            lines += [r.group.notes, ""]
        if r.error:
            lines += [f"**The group failed to run:** `{_cell(r.error)}`", ""]
        if r.checks:
            lines += [
                "| | check | claim | measured | | predicted | tolerance | why this tolerance |",
                "|---|---|---|---|---|---|---|---|",
            ]
            for c in r.checks:
                unit = f" {c.unit}" if c.unit else ""
                lines.append(
                    f"| {'✅' if c.passed else '❌ FAIL'} | `{c.name}` | {_cell(c.claim)} | {_g(c.measured)}{unit} | "
                    f"{c.sign} | {_g(c.predicted)}{unit} | {_g(c.tolerance)} | {_cell(c.why)} |"
                )
        figures = list(dict.fromkeys(c.figure for c in r.checks if c.figure))
        for f in figures:
            lines += ["", f"![{f}]({f})"]
    return "\n".join(lines) + "\n"


def write_check_report(results: Sequence[GroupResult], out: Path) -> Path:
    """Write ``out/check.md`` (atomically) and return its path."""
    out.mkdir(parents=True, exist_ok=True)
    path = out / "check.md"
    fd, tmp = tempfile.mkstemp(prefix=".check.", suffix=".md", dir=out)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(render(results))
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path
