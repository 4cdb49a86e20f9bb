"""``cosim report``: run every shipped scenario, write its results and plot, and a Markdown report.

For each ``*.yaml``/``*.yml`` system in the scenario folder (default ``examples/systems``), sorted
by file name:

* if an FMU it names does not exist, the scenario is skipped, and the report says which files
  are missing and how to build them;
* otherwise it is run, and ``OUT/<scenario>/<system>.csv``, ``.npz`` and ``.png`` are written;
* ``OUT/report.md`` gets one section per scenario: its description (the ``description:`` field,
  or else the comment block at the top of the file), the run summary (stop time, macro step,
  FMUs, wall time, real-time factor), the transparency metrics of ``cosim.metrics`` when F_h,
  F_e, v_m and v_s are recorded (max |F_h − F_e|; max |v_s − v_m| over the first and the last
  10 % of the run; the windowed mean squares of Eq. 67 over ten windows of 10 % each), the
  tracking error over the last 10 % when ``e`` (or q and q_d) is recorded, V(0) and V(T), the
  final parameter estimates, the plot, and the scenario's **claims** (:mod:`cosim.verify.scenarios`):
  each predicted number, computed from the scenario's parameters, against the measured one, pass or fail.

Every file is written atomically (temporary file, then rename).  A scenario that fails (bad file,
FMU error) or whose claims do not hold is reported as failed, one whose FMUs are not built as skipped; either
makes ``cosim report`` exit with status 1, after the report is written.
"""

from __future__ import annotations

import os
import re
import time as _time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from ..analysis.metrics import transparency
from ..load import load_system
from ..master import CosimError, Result, run
from ..results import atomic_write, column_of, write_csv, write_npz
from ..system import System, SystemError_
from .check import Check
from .report import CHECK_HEADER, check_row
from .scenarios import parameter_jumps, scenario_checks, true_parameters

WINDOWS = 10  # Eq. (67) windows per run; "last 10 %" is the last window
_INDEXED = re.compile(r"^(?P<base>[A-Za-z_]\w*?)(?P<index>\[\d+\])?$")


@dataclass(frozen=True)
class TransparencyRow:
    """Metrics of Definitions 2–5 for one run (columns named by their full names)."""

    columns: tuple[str, str, str, str]  # F_h, F_e, v_m, v_s
    force_unit: str
    velocity_unit: str
    window: float
    max_force_error: float
    max_velocity_error_first: float
    max_velocity_error_last: float
    window_starts: tuple[float, ...]
    mean_squares: tuple[float, ...]


@dataclass(frozen=True)
class TrackingRow:
    """Largest |e| over the last 10 % of the run and |e(T)| for one error signal."""

    label: str
    unit: str
    max_last: float
    final: float


@dataclass
class Outcome:
    """What happened to one scenario file."""

    stem: str
    path: Path
    status: str  # "ok" | "skipped" | "failed" (a run that failed, or a claim that does not hold)
    note: str = ""
    description: str = ""
    system: System | None = None
    result: Result | None = None
    files: dict[str, Path] = field(default_factory=dict)
    total_time: float = 0.0  # loading, run, files and plot
    transparency: TransparencyRow | None = None
    tracking: list[TrackingRow] = field(default_factory=list)
    lyapunov: tuple[str, float, float] | None = None
    estimates: list[tuple[str, float]] = field(default_factory=list)
    checks: list[Check] = field(default_factory=list)  # the scenario's claims


class ReportError(ValueError):
    """Bad arguments to the report (one line: what, field, expectation)."""


def discover(systems: Path) -> list[Path]:
    """The scenario files of ``systems``, sorted by name."""
    return sorted(p for p in systems.iterdir() if p.is_file() and p.suffix.lower() in (".yaml", ".yml"))


def leading_comment(path: Path) -> str:
    """The block of ``#`` comment lines at the top of a file, without the ``#`` marks."""
    lines = []
    for line in path.read_text(encoding="utf-8").splitlines():
        stripped = line.strip()
        if not stripped.startswith("#"):
            break
        lines.append(stripped[1:].removeprefix(" ").rstrip())
    return "\n".join(lines).strip("\n")


def missing_fmus(path: Path) -> list[str]:
    """FMU files named by a system file that do not exist (as written in the file); [] if unreadable."""
    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (yaml.YAMLError, UnicodeDecodeError):
        return []  # load_system reports the error
    comps = doc.get("components") if isinstance(doc, dict) else None
    if not isinstance(comps, dict):
        return []
    missing = []
    for spec in comps.values():
        if isinstance(spec, dict) and isinstance(spec.get("fmu"), str):
            if not (path.parent / spec["fmu"]).is_file() and spec["fmu"] not in missing:
                missing.append(spec["fmu"])
    return missing


def _first(result: Result, var: str) -> int | None:
    return column_of(result.names, var)


def _transparency(result: Result) -> TransparencyRow | None:
    idx = [_first(result, v) for v in ("F_h", "F_e", "v_m", "v_s")]
    if any(i is None for i in idx) or result.time.size < 3:
        return None
    t = result.time
    window = (t[-1] - t[0]) / WINDOWS
    fh, fe, vm, vs = (result.values[:, i] for i in idx)
    m = transparency(t, fh, fe, vm, vs, window=window)
    return TransparencyRow(
        tuple(result.names[i] for i in idx),
        result.units[idx[0]] or result.units[idx[1]],
        result.units[idx[2]] or result.units[idx[3]],
        float(window),
        m.max_force_error,
        m.max_velocity_error_first,
        m.max_velocity_error_last,
        tuple(float(x) for x in m.window_starts),
        tuple(float(x) for x in m.mean_square_velocity_error),
    )


def _last_fraction(t: np.ndarray) -> np.ndarray:
    """Mask of the last 10 % of the run (the same window as ``cosim.metrics.transparency``)."""
    return t > t[-1] - (t[-1] - t[0]) / WINDOWS


def _tracking(result: Result) -> list[TrackingRow]:
    t = result.time
    last = _last_fraction(t)
    rows = []
    for k, name in enumerate(result.names):
        m = _INDEXED.match(name.split(".", 1)[-1])
        if m and m.group("base") == "e":
            e = result.values[:, k]
            rows.append(TrackingRow(name, result.units[k], float(np.abs(e[last]).max()), float(abs(e[-1]))))
    if rows:
        return rows
    for k, name in enumerate(result.names):  # no controller error recorded: e = q − q_d
        m = _INDEXED.match(name.split(".", 1)[-1])
        if m and m.group("base") == "q":
            d = _first(result, f"q_d{m.group('index') or ''}")
            if d is not None:
                e = result.values[:, k] - result.values[:, d]
                label = f"{name} − {result.names[d]}"
                rows.append(TrackingRow(label, result.units[k], float(np.abs(e[last]).max()), float(abs(e[-1]))))
    return rows


def run_scenario(path: Path, out: Path, plot: bool = True) -> Outcome:
    """Run one scenario file into ``out/<stem>/`` (skipped if FMUs are missing, failed on errors)."""
    stem = path.stem
    try:
        description = leading_comment(path)
    except (OSError, UnicodeDecodeError):
        description = ""
    missing = missing_fmus(path)
    if missing:
        note = "FMU files missing: " + ", ".join(f"`{m}`" for m in missing)
        return Outcome(stem, path, "skipped", note, description)
    start = _time.perf_counter()
    try:
        system = load_system(path)
    except SystemError_ as exc:
        return Outcome(stem, path, "failed", f"invalid system file: {exc}", description)
    description = system.description or description
    try:
        result = run(system)
    except CosimError as exc:
        return Outcome(stem, path, "failed", f"co-simulation failed: {exc}", description, system)
    folder = out / stem
    files = {
        "csv": write_csv(result, folder / f"{system.name}.csv"),
        "npz": write_npz(result, folder / f"{system.name}.npz"),
    }
    if plot and result.names:
        from ..analysis.plot import plot_result

        title = system.name if system.name == stem else f"{stem}: {system.name}"
        # the first sentence ("Eq. 70" and "Eqs. 13-15" do not end one)
        design = re.split(r"(?<!Eq)(?<!Eqs)\.\s", system.description.split(" Claims:")[0], maxsplit=1)[0].strip()
        if design:  # the scenario and its design, as its description opens
            title += "\n" + (design if len(design) <= 150 else design[:147] + "…")
        truths, jumps = true_parameters(system, result), parameter_jumps(system)
        files["png"] = plot_result(result, folder / f"{system.name}.png", title=title, truths=truths, events=jumps)
    outcome = Outcome(stem, path, "ok", "", description, system, result, files)
    outcome.total_time = _time.perf_counter() - start
    outcome.transparency = _transparency(result)
    outcome.tracking = _tracking(result)
    v = _first(result, "V")
    if v is not None:
        outcome.lyapunov = (result.names[v], float(result.values[0, v]), float(result.values[-1, v]))
    outcome.estimates = [
        (name, float(result.values[-1, k])) for k, name in enumerate(result.names) if "_hat" in name.split(".", 1)[-1]
    ]
    try:
        outcome.checks = scenario_checks(system, result)
    except (CosimError, KeyError, ValueError) as exc:  # a claim that cannot be evaluated is a failed claim
        outcome.status, outcome.note = "failed", f"its claims could not be evaluated: {type(exc).__name__}: {exc}"
    failed = [c.name for c in outcome.checks if not c.passed]
    if failed:
        outcome.status, outcome.note = "failed", "claim(s) not met: " + ", ".join(failed)
    outcome.total_time = _time.perf_counter() - start
    return outcome


def _g(x: float) -> str:
    return f"{x:.3e}"


def _unit(u: str) -> str:
    return f" {u}" if u else ""


def _link(target: Path, base: Path) -> str:
    return Path(os.path.relpath(target.resolve(), base.resolve())).as_posix()


def _section(o: Outcome, base: Path) -> list[str]:
    md = [f"## {o.stem}", "", f"Scenario file: [`{o.path.name}`]({_link(o.path, base)}) — **{o.status}**", ""]
    if o.description:
        md += [f"> {line}" if line else ">" for line in o.description.splitlines()] + [""]
    if o.status != "ok" and o.result is None:
        md += [o.note.replace("\n", " "), ""]
        return md
    if o.checks:
        md += [
            "Claims (predictions computed from the scenario's parameters):",
            "",
            CHECK_HEADER.replace("| check ", "", 1),
            "|---|---|---|---|---|---|---|",
            *(check_row(c, name=False) for c in o.checks),
            "",
        ]
    if o.note:
        md += [f"**{o.note}**", ""]
    s, r = o.system, o.result
    assert s is not None and r is not None
    fmus = ", ".join(f"{c.name} (`{c.fmu.name}`)" for c in s.components.values())
    rtf = s.stop_time / max(r.wall_time, 1e-9)
    md += [
        "| run | |",
        "|---|---|",
        f"| stop time | {s.stop_time:g} s |",
        f"| macro step | {s.step:g} s ({r.macro_steps} steps, {s.algorithm}) |",
        f"| FMUs | {len(s.components)}: {fmus} |",
        f"| wall time (master loop) | {r.wall_time:.3f} s |",
        f"| real-time factor | {rtf:.1f} |",
        f"| per FMU step | {1e6 * r.wall_time / max(r.fmu_steps, 1):.2f} µs |",
        f"| scenario total (loading, run, files, plot) | {o.total_time:.2f} s |",
        "",
    ]
    tr = o.transparency
    if tr is not None:
        fh, fe, vm, vs = tr.columns
        fu, vu = _unit(tr.force_unit), _unit(tr.velocity_unit)
        md += [
            f"Transparency (Definitions 2–5) from `{fh}`, `{fe}`, `{vm}`, `{vs}`:",
            "",
            "| metric | value |",
            "|---|---|",
            f"| max \\|F_h − F_e\\| | {_g(tr.max_force_error)}{fu} |",
            f"| max \\|v_s − v_m\\|, first 10 % | {_g(tr.max_velocity_error_first)}{vu} |",
            f"| max \\|v_s − v_m\\|, last 10 % | {_g(tr.max_velocity_error_last)}{vu} |",
            f"| ratio last / first | {_g(tr.max_velocity_error_last / max(tr.max_velocity_error_first, 1e-300))} |",
            "",
            f"Eq. (67) windowed mean square (1/Δ)∫(v_s − v_m)² dt, Δ = {tr.window:g} s:",
            "",
            "| window start [s] | " + " | ".join(f"{a:g}" for a in tr.window_starts) + " |",
            "|---|" + "---|" * len(tr.window_starts),
            f"| mean square{' [(' + tr.velocity_unit + ')²]' if tr.velocity_unit else ''} | "
            + " | ".join(_g(x) for x in tr.mean_squares)
            + " |",
            "",
        ]
    if o.tracking:
        md += ["| tracking error | max \\|e\\|, last 10 % | \\|e(T)\\| |", "|---|---|---|"]
        md += [
            f"| `{row.label}` | {_g(row.max_last)}{_unit(row.unit)} | {_g(row.final)}{_unit(row.unit)} |"
            for row in o.tracking
        ]
        md.append("")
    if o.lyapunov is not None:
        name, v0, v1 = o.lyapunov
        md += [f"Lyapunov value `{name}`: V(0) = {_g(v0)}, V(T) = {_g(v1)}.", ""]
    if o.estimates:
        md += ["Final estimates: " + ", ".join(f"`{n}` = {_g(x)}" for n, x in o.estimates) + ".", ""]
    if "png" in o.files:
        md += [f"![{o.stem}]({_link(o.files['png'], base)})", ""]
    md += [" · ".join(f"[{k}]({_link(p, base)})" for k, p in o.files.items() if k != "png"), ""]
    return md


def render(outcomes: Sequence[Outcome], base: Path, only: Sequence[str] = ()) -> str:
    """The Markdown text of the report (links relative to ``base``, the report's folder)."""
    md = ["# Co-simulation report", "", "Written by `cosim report`"]
    md[-1] += f" (only: {', '.join(only)})." if only else " (every scenario file)."
    md += [
        "",
        "| scenario | status | claims met | FMUs | wall time [s] | real-time factor |",
        "|---|---|---|---|---|---|",
    ]
    for o in outcomes:
        if o.system is not None and o.result is not None:
            rtf = o.system.stop_time / max(o.result.wall_time, 1e-9)
            passed = sum(c.passed for c in o.checks)
            claims = f"{passed}/{len(o.checks)}" if o.checks else "—"
            md.append(
                f"| [{o.stem}](#{o.stem}) | {o.status} | {claims} | {len(o.system.components)} | "
                f"{o.result.wall_time:.3f} | {rtf:.1f} |"
            )
        else:
            md.append(f"| [{o.stem}](#{o.stem}) | {o.status} | | | | |")
    md.append("")
    for o in outcomes:
        md += _section(o, base)
    return "\n".join(md).rstrip() + "\n"


def write_report(
    systems: str | Path = Path("examples") / "systems",
    out: str | Path = Path("generated") / "cosim",
    only: Sequence[str] = (),
    progress: Callable[[str], None] | None = None,
    plot: bool = True,
) -> tuple[Path, list[Outcome]]:
    """Run the scenarios of ``systems`` (or those named in ``only``: file stem or system name) into ``out``.

    Returns the path of ``out/report.md`` and the outcomes.  Raises :class:`ReportError` for a
    missing scenario folder or an unknown name in ``only``.
    """
    systems, out = Path(systems), Path(out)
    if not systems.is_dir():
        raise ReportError(f"{systems}: <folder>: expected a folder of scenario files (*.yaml)")
    files = discover(systems)
    if only:
        names = {p: {p.stem} for p in files}
        for p in files:
            if not missing_fmus(p):
                try:
                    names[p].add(load_system(p).name)
                except SystemError_:
                    pass
        unknown = [n for n in only if not any(n in v for v in names.values())]
        if unknown:
            known = ", ".join(p.stem for p in files)
            raise ReportError(f"{systems}: --only {unknown[0]}: expected one of the scenarios ({known})")
        files = [p for p in files if names[p] & set(only)]
    outcomes = []
    for path in files:
        o = run_scenario(path, out, plot=plot)
        outcomes.append(o)
        if progress is not None:
            if o.result is not None and o.system is not None:
                rtf = o.system.stop_time / max(o.result.wall_time, 1e-9)
                passed = sum(c.passed for c in o.checks)
                claims = f", claims {passed}/{len(o.checks)} met" if o.checks else ""
                line = f"{o.stem}: {o.status}{claims}, {o.result.wall_time:.2f} s wall ({rtf:.1f}x real time)"
                progress(line + f" -> {out / o.stem}" + (f": {o.note}" if o.note else ""))
            else:
                progress(f"{o.stem}: {o.status}: {o.note}")
    report = out / "report.md"
    text = render(outcomes, out, only)

    def write(tmp: str) -> None:
        Path(tmp).write_text(text, encoding="utf-8")

    atomic_write(report, write)
    return report, outcomes
