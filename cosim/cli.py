"""The ``cosim`` command line.

* ``cosim run SYSTEM [--stop-time T] [--step H] [--set COMP.NAME=VALUE ...] [--set-file FILE]
  [--record COMP.VAR ...] [--fmi-logging] [--out DIR]``: runs a co-simulation (compact YAML system, SSP
  ``.ssd`` or ``.ssp``), writes ``DIR/<system>.csv``, ``.npz`` and ``.units.json`` and prints a run summary;
* ``cosim export-ssp SYSTEM OUT.ssd|OUT.ssp``: an SSP 1.0 description (FMUs by relative path) or a
  self-contained SSP package (the FMUs inside, under ``resources/``);
* ``cosim plot RESULT [--out PNG]``: a PNG of a result (``.csv`` or ``.npz`` from ``cosim run``),
  default ``RESULT`` with the suffix ``.png``;
* ``cosim report [--systems DIR] [--out DIR] [--only NAME ...]``: runs every scenario of DIR
  (default ``examples/systems``) whose FMUs exist and writes results, plots and ``report.md``;
* ``cosim check [--only NAME ...] [--quick] [--fmus DIR] [--robots DIR] [--out DIR]``: the verification checks
  (:mod:`cosim.verify`): one line per check, ``DIR/check.md`` with figures; exit 1 if one fails;
* ``cosim sweep SYSTEM|SWEEPFILE --param COMP.NAME=VALUES ... [--design grid|random|lhs] [--samples N]
  [--seed S] [--workers K] [--scheduler ADDRESS] [--out DIR]``: a design sweep on Dask (:mod:`cosim.sweep`).

Exit status 0 on success, 1 if an FMU failed (or a scenario of the report failed, or one asked for
with ``--only`` was skipped), 2 for bad input (one line on stderr: file, field, expectation).
"""

from __future__ import annotations

import argparse
import importlib.metadata
import math
import os
import signal
import sys
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import NoReturn

from .files import make_dirs, remove_dirs
from .system import _show


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``cosim`` console script (output into a closed pipe, ``| head``, ends quietly)."""
    try:
        return _main(argv)
    except BrokenPipeError:
        # the reader went away: nothing more to say, and no traceback when Python flushes stdout at exit
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error (``cosim run: error: ...``, exit status 2) instead of the usage block."""

    def error(self, message: str) -> NoReturn:
        from .system import _one_line

        self.exit(2, f"{self.prog}: error: {_one_line(message)} (see {self.prog} --help)\n")


class _Terminated(KeyboardInterrupt):
    """SIGTERM, raised as an exception so that every ``finally`` (FMUs freed, folders removed) runs."""


def _on_sigterm(signum: int, frame: object) -> None:
    raise _Terminated()


def _main(argv: Sequence[str] | None = None) -> int:
    """The command line of :func:`main`."""
    parser = _Parser(prog="cosim", description="Co-simulate FMUs (FMI 2.0/3.0) with a fixed step.")
    parser.add_argument("--version", action="version", version=f"cosim (teleop-fmi) {_version()}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", parser_class=_Parser)
    run_p = sub.add_parser(
        "run",
        help="run a system (.yaml, .ssd or .ssp); write DIR/<system>.csv, .npz and .units.json",
        description="Run a co-simulation system (compact YAML, SSP .ssd, or an .ssp package) with a fixed step; "
        "write OUT/<system>.csv (plain column names), OUT/<system>.npz and OUT/<system>.units.json.",
    )
    run_p.add_argument("system", metavar="SYSTEM")
    run_p.add_argument("--stop-time", type=float, help="override the stop time (s)")
    run_p.add_argument("--step", type=float, help="override the macro step (s)")
    run_p.add_argument("--out", default="generated/cosim", help="output folder (default generated/cosim)")
    run_p.add_argument("--quiet", action="store_true", help="no progress bar (there is none off a terminal anyway)")
    run_p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="COMP.NAME=VALUE",
        help="a parameter or start value of a component (repeatable; after the system's own and --set-file)",
    )
    run_p.add_argument(
        "--set-file", metavar="FILE", help="a YAML or JSON mapping {COMP.NAME: VALUE} of parameters and start values"
    )
    run_p.add_argument(
        "--record",
        action="extend",
        nargs="+",
        default=[],
        metavar="COMP.VAR",
        help="outputs to record besides the connected ones (repeatable)",
    )
    run_p.add_argument("--fmi-logging", action="store_true", help="FMU logging on, every message on stderr")
    ssp_p = sub.add_parser(
        "export-ssp",
        help="write a system as an SSP 1.0 .ssd, or as a self-contained .ssp package",
        description="Convert a system to an SSP 1.0 System Structure Description (OUT.ssd, FMUs by relative "
        "path) or to an SSP package (OUT.ssp: a zip with SystemStructure.ssd and the FMUs under resources/).",
    )
    ssp_p.add_argument("system", metavar="SYSTEM")
    ssp_p.add_argument("out", metavar="OUT.ssd|OUT.ssp")
    plot_p = sub.add_parser(
        "plot",
        help="plot a result (.csv or .npz written by `cosim run`) as a PNG",
        description="Plot positions, velocities, forces, tracking error, parameter estimates and V(t), "
        "each panel only if its signals were recorded.",
    )
    plot_p.add_argument("result", metavar="RESULT")
    plot_p.add_argument("--out", metavar="PNG", help="output PNG (default: RESULT with the suffix .png)")
    plot_p.add_argument("--title", help="figure title (default: the result's file name)")
    rep_p = sub.add_parser(
        "report",
        help="run every scenario whose FMUs exist; write results, plots and report.md",
        description="Run the scenario files of a folder (skipping those whose FMUs are missing) and write "
        "OUT/<scenario>/<system>.{csv,npz,png} and OUT/report.md.",
    )
    rep_p.add_argument("--systems", default="examples/systems", help="scenario folder (default examples/systems)")
    rep_p.add_argument("--out", default="generated/cosim", help="output folder (default generated/cosim)")
    rep_p.add_argument(
        "--only", action="append", default=[], metavar="NAME", help="only this scenario (file stem or system name)"
    )
    rep_p.add_argument("--no-plot", action="store_true", help="no PNG plots")
    chk_p = sub.add_parser(
        "check",
        help="judge co-simulations by linear theory and the paper's claims: one line per check",
        description="Run the verification checks (cosim.verify): each co-simulates, computes the prediction "
        "(python-control, the modelgen model, closed forms) and compares.  Prints one line per check "
        "(PASS/FAIL, measured, predicted, tolerance), writes OUT/check.md with figures; exit status 1 if a "
        "check fails.",
    )
    chk_p.add_argument("--only", action="append", default=[], metavar="NAME", help="only this group (repeatable)")
    chk_p.add_argument("--quick", action="store_true", help="the fast subset (fewer frequencies, shorter runs)")
    chk_p.add_argument("--fmus", default="generated", help="folder of the built FMUs (default generated)")
    chk_p.add_argument("--out", default="generated/check", help="report folder (default generated/check)")
    chk_p.add_argument(
        "--robots", default="examples/robots", help="folder of the robot files (default examples/robots)"
    )
    chk_p.add_argument("--no-figures", action="store_true", help="no PNG figures")
    chk_p.add_argument("--list", action="store_true", help="list the groups and exit")
    from . import sweep_cli  # the design sweeps on Dask (imports dask only when a sweep runs)

    sweep_cli.add_parser(sub)
    args = parser.parse_args(argv)
    if args.command == "sweep":
        return sweep_cli.main(args)
    if args.command == "check":
        return _check(args)
    if args.command == "plot":
        return _plot(args)
    if args.command == "report":
        return _report(args)
    from .load import load_system
    from .master import CosimError, FMUError, run
    from .results import write_csv, write_npz
    from .system import SystemError_, set_parameters, split_endpoint, whole_steps

    created: list[Path] = []  # output folders made by this run: removed again if it fails
    done = False
    system = None
    previous = signal.signal(signal.SIGTERM, _on_sigterm) if hasattr(signal, "SIGTERM") else None
    try:
        system = load_system(args.system)
        if args.command == "export-ssp":
            from .ssp import write_ssd, write_ssp

            suffix = Path(args.out).suffix.lower()
            if suffix not in (".ssd", ".ssp"):
                raise SystemError_(str(args.out), "OUT", "a file name ending in .ssd or .ssp", repr(suffix or "none"))
            if Path(args.out).is_dir():
                raise SystemError_(str(args.out), "OUT", "a file path", "an existing directory")
            try:
                print((write_ssp if suffix == ".ssp" else write_ssd)(system, args.out))
            except OSError as exc:
                reason = exc.strerror or str(exc)
                raise SystemError_(
                    str(args.out), "OUT", "a writable path", f"{reason} ({exc.filename})" if exc.filename else reason
                ) from None
            done = True
            return 0
        for option, value in (("--stop-time", args.stop_time), ("--step", args.step)):
            if value is not None and not (math.isfinite(value) and value > 0):
                raise SystemError_(args.system, option, "a finite positive number (s)", repr(value))
        if args.stop_time is not None:
            system = replace(system, stop_time=args.stop_time)
        if args.step is not None:
            system = replace(system, step=args.step)
        overrides = _overrides(args, system)
        system = set_parameters(system, overrides)
        for item in args.record:
            split_endpoint(item, system.components, args.system, f"--record {item}")
        if args.record:
            system = replace(system, record=tuple(dict.fromkeys((*system.record, *args.record))))
        if args.stop_time is not None or args.step is not None:
            whole_steps(system.step, system.stop_time, args.system, "--stop-time" if args.step is None else "--step")

        from tqdm import tqdm

        out = Path(args.out)
        if out.exists() and not out.is_dir():
            raise SystemError_(str(out), "--out", "a folder", "an existing file")
        created = make_dirs(out)  # before the run: an unwritable --out fails at once
        # a bar on a terminal only (disable=None), and only for a run longer than a second (delay)
        with tqdm(
            total=system.stop_time,
            desc=system.name,
            unit="s",
            unit_scale=False,
            bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.3g}/{total:.3g} s simulated [{elapsed}<{remaining}]",
            disable=True if args.quiet else None,
            delay=1.0,
            leave=False,
            file=sys.stderr,
        ) as pbar:

            def bar(fraction: float) -> None:
                pbar.update(fraction * system.stop_time - pbar.n)

            log = (lambda line: pbar.write(line, file=sys.stderr)) if args.fmi_logging else None
            result = run(system, progress=bar, fmi_log=log)
        csv = write_csv(result, out / f"{system.name}.csv")
        write_npz(result, out / f"{system.name}.npz")
        done = True
        per_step = 1e6 * result.wall_time / max(result.fmu_steps, 1)
        loops = (
            f", {result.loop_evaluations / (result.macro_steps + 1):.1f} loop evaluations per step"
            if result.loop_evaluations
            else ""
        )
        print(
            f"{system.name}: {result.macro_steps} macro steps of {system.step:g} s, {len(system.components)} FMUs, "
            f"{result.wall_time:.2f} s wall ({system.stop_time / max(result.wall_time, 1e-9):.1f}x real time, "
            f"{per_step:.1f} us per FMU step{loops}) -> {csv}"
        )
        return 0
    except (SystemError_, FMUError) as exc:  # the system as given: bad input
        print(f"cosim: error: {exc}", file=sys.stderr)
        return 2
    except CosimError as exc:  # the run itself: divergence, a loop not converged, an FMU failing while stepping
        advice = ""
        if "diverg" in str(exc) and system is not None:  # a stiff contact: name the step it needs
            from .analysis.contact import contact_advice

            advice = contact_advice(system)
        print(f"cosim: error: {exc}" + (f"; {advice}" if advice else ""), file=sys.stderr)
        return 1
    except BrokenPipeError:
        raise
    except OSError as exc:
        print(f"cosim: error: {_os_error(exc, args.out)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        what = "terminated (SIGTERM)" if isinstance(exc, _Terminated) else "interrupted"
        print(f"cosim: error: {what}; nothing written", file=sys.stderr)
        return 143 if isinstance(exc, _Terminated) else 130
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
        if not done:
            remove_dirs(created)


def _overrides(args: argparse.Namespace, system: object) -> dict[tuple[str, str], float]:
    """``--set-file`` then ``--set``: {(component, variable): value} (a later one wins), each name checked against
    the system."""
    from .system import SystemError_, check_variable, load_yaml, read_text, settable

    pairs: list[tuple[str, str, object]] = []  # (where, COMP.NAME, value)
    if args.set_file:
        path = Path(args.set_file)
        doc = load_yaml(read_text(path, str(path), "YAML or JSON file"), str(path))
        if not isinstance(doc, dict):
            raise SystemError_(str(path), "<file>", "a mapping COMP.NAME: VALUE", type(doc).__name__)
        pairs += [(f"{path}: {key}", str(key), value) for key, value in doc.items()]
    for item in args.set:
        key, sep, text = item.partition("=")
        try:
            value: object = float(text) if sep else None
        except ValueError:
            value = text
        pairs.append((f"--set {item}", key, value))
    out: dict[tuple[str, str], float] = {}
    variables: dict[str, dict] = {}  # per component, its FMU's variables (one read of its model description)
    for where, key, value in pairs:
        comp, dot, name = key.partition(".")
        if not dot or not name or comp not in system.components:  # type: ignore[attr-defined]
            known = ", ".join(system.components)  # type: ignore[attr-defined]
            raise SystemError_(args.system, where, f"COMP.NAME=VALUE with COMP one of {known}", repr(key))
        check_variable(name, args.system, where)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not _finite(value):
            raise SystemError_(args.system, where, "a finite number", _show(value))
        if comp not in variables:
            variables[comp] = _variables(system.components[comp].fmu)  # type: ignore[attr-defined]
        variable = variables[comp].get(name)
        if variable is None or not settable(variable):
            raise SystemError_(args.system, where, f"a parameter or input of the FMU of {comp}", repr(name))
        out[comp, name] = float(value)
    return out


def _finite(value: float) -> bool:
    try:
        return math.isfinite(value)
    except OverflowError:  # an int beyond the float range
        return False


def _variables(fmu: Path) -> dict:
    """The model variables of an FMU by name (its modelDescription.xml)."""
    from fmpy import read_model_description

    from .system import SystemError_

    try:
        return {v.name: v for v in read_model_description(str(fmu)).modelVariables}
    except Exception as exc:  # fmpy raises plain exceptions for a bad zip or XML
        raise SystemError_(str(fmu), "<file>", "a readable FMU", str(exc).splitlines()[0] if str(exc) else "") from None


def _version() -> str:
    try:
        return importlib.metadata.version("teleop-fmi")
    except importlib.metadata.PackageNotFoundError:  # a source tree that was never installed
        return "(not installed)"


def _plot(args: argparse.Namespace) -> int:
    from .results import ResultFileError, load_result

    try:
        table = load_result(args.result)
        out = Path(args.out) if args.out else Path(args.result).with_suffix(".png")
        if out.suffix.lower() != ".png":
            raise ResultFileError(out, "--out", "a .png file name", repr(out.suffix))
        if not table.names:
            raise ResultFileError(args.result, "<header>", "at least one recorded column")
        from .analysis.plot import plot_result

        print(plot_result(table, out, title=args.title or Path(args.result).name))
        return 0
    except ResultFileError as exc:
        print(f"cosim: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        raise
    except OSError as exc:
        print(f"cosim: error: {_os_error(exc, args.out)}", file=sys.stderr)
        return 2


def _os_error(exc: OSError, default: str | None) -> str:
    """One line for a file that cannot be written: path, field, expectation."""
    return f"{exc.filename or default}: --out: expected a writable path ({exc.strerror or exc})"


def _report(args: argparse.Namespace) -> int:
    from .verify.scenario_report import ReportError, write_report

    try:
        path, outcomes = write_report(args.systems, args.out, args.only, progress=print, plot=not args.no_plot)
    except ReportError as exc:
        print(f"cosim: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        raise
    except OSError as exc:
        print(f"cosim: error: {_os_error(exc, args.out)}", file=sys.stderr)
        return 2
    print(f"-> {path}")
    failed = [o.stem for o in outcomes if o.status == "failed"]
    skipped = [o.stem for o in outcomes if o.status == "skipped"]
    if failed or skipped:
        parts = [f"failed: {', '.join(failed)}"] * bool(failed) + [
            f"skipped (FMUs missing): {', '.join(skipped)}"
        ] * bool(skipped)
        print(f"cosim: error: scenario(s) {'; '.join(parts)} (see {path})", file=sys.stderr)
        return 1
    return 0


def _check(args: argparse.Namespace) -> int:
    from .verify import CheckSetupError, Context, run_checks, select
    from .verify.report import write_check_report

    try:
        if args.list:
            for g in select(args.only, args.quick):
                print(f"{g.name:<32} {'quick' if g.quick else 'full ':<6} {g.title}")
            return 0
        out = Path(args.out)
        ctx = Context(Path(args.fmus), None if args.no_figures else out, args.quick, Path(args.robots))

        def show(result) -> None:
            for c in result.checks:
                print(c.line(), flush=True)
            if result.error:
                print(f"FAIL {result.group.name}: the group did not run: {result.error}", flush=True)
            print(
                f"-- {result.group.name}: {len(result.checks)} checks, {result.failed} failed, {result.seconds:.1f} s",
                flush=True,
            )

        results = run_checks(ctx, args.only, progress=show)
        path = write_check_report(results, out)
    except CheckSetupError as exc:
        print(f"cosim: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        raise
    except OSError as exc:
        print(f"cosim: error: {_os_error(exc, args.out)}", file=sys.stderr)
        return 2
    checks = [c for r in results for c in r.checks]
    failed = sum(r.failed for r in results)
    seconds = sum(r.seconds for r in results)
    print(f"{len(checks)} checks, {failed} failed, {seconds:.0f} s -> {path}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
