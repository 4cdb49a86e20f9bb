"""``cosim sweep``: a design sweep from the command line (:mod:`cosim.sweep`).

``cosim sweep SYSTEM --param COMP.NAME=VALUES ... [--design grid|random|lhs] [--samples N] [--seed S]
[--metric NAME ...] [--scheduler ADDRESS] [--workers K] [--batch B] [--stop-time T] [--bound B] [--window W]
[--out DIR] [--csv] [--plot METRIC ...] [--margin KIND] [--quiet]``

SYSTEM is a system file (``.yaml``, ``.ssd``, ``.ssp``) or a sweep file (``examples/sweeps/*.yaml``, a mapping under
``sweep``), whose settings the options override (``--param`` replaces its parameters).  Writes
``DIR/results.parquet`` (``DIR/results.csv`` with ``--csv``, ``DIR/<metric>.png`` with ``--plot``) and prints a
summary.  Exit status 0 when the sweep ran (failed and diverged runs are rows of the table), 1 if the cluster could
not be used, 2 for bad input (one line on stderr).
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import replace
from pathlib import Path
from typing import Any


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``sweep`` subcommand to ``subparsers`` (what ``ArgumentParser.add_subparsers`` returns)."""
    p = subparsers.add_parser(
        "sweep",
        help="run a system over a grid or a sample of parameter values (on Dask); write DIR/results.parquet",
        description="Co-simulate SYSTEM for every run of a design (a full grid over --param COMP.NAME=VALUES, or "
        "--samples random / Latin-hypercube samples over --param COMP.NAME=RANGE) on dask.distributed (a "
        "LocalCluster of --workers processes, or --scheduler ADDRESS) and write one table: run, parameters, "
        "metrics, status (ok, diverged, failed), error.  VALUES: 1,2,5 | start:step:stop | lin:a:b:n | "
        "log:a:b:n.  RANGE: lo:hi | log:lo:hi.  A.x+B.y=VALUES sets both to each value.  An interrupted "
        "sweep resumes from DIR.",
    )
    p.add_argument("system", metavar="SYSTEM", help="a system file (.yaml, .ssd, .ssp) or a sweep file")
    p.add_argument(
        "--param", action="append", default=[], metavar="COMP.NAME=VALUES", help="a design parameter (repeatable)"
    )
    p.add_argument("--design", choices=("grid", "random", "lhs"), help="default grid; lhs with --samples")
    p.add_argument("--samples", type=int, metavar="N", help="number of random / Latin-hypercube samples")
    p.add_argument("--seed", type=int, metavar="S", help="seed of the samples (default 0)")
    p.add_argument(
        "--metric", action="append", default=None, metavar="NAME", help="a metric column (repeatable; default all)"
    )
    p.add_argument("--scheduler", metavar="ADDRESS", help="a Dask scheduler (tcp://host:port); default a LocalCluster")
    p.add_argument("--workers", type=int, metavar="K", help="LocalCluster worker processes (default 2)")
    p.add_argument("--batch", type=int, metavar="B", help="runs per task (default: about 4 tasks per worker)")
    p.add_argument("--stop-time", type=float, metavar="T", help="override the system's stop time (s)")
    p.add_argument("--bound", type=float, metavar="B", help="|value| beyond which a run has diverged (default 1e6)")
    p.add_argument("--window", type=float, metavar="W", help="window of Definitions 3-5 (s; default min(1, T/4))")
    p.add_argument("--out", metavar="DIR", help="output folder (default generated/sweeps/<name>)")
    p.add_argument("--csv", action="store_true", help="also write DIR/results.csv")
    p.add_argument("--plot", action="append", default=None, metavar="METRIC", help="write DIR/<METRIC>.png")
    p.add_argument(
        "--margin",
        choices=("force_reflection",),
        help="draw an analytic stability boundary on the heat maps: force_reflection = the one-way delay margin T* "
        "of direct force reflection (python-control) over the design's delay and other parameter",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar (there is none off a terminal anyway)")
    p.set_defaults(handler=main)
    return p


def _error(message: str) -> int:
    from .system import _one_line

    print(f"cosim sweep: error: {_one_line(message)}", file=sys.stderr)
    return 2


def main(args: argparse.Namespace) -> int:
    """Run the sweep of the parsed ``args``; the exit status."""
    from . import sweep as sw
    from .load import load_system
    from .system import whole_steps

    try:
        spec = sw.load_spec(args.system) if sw.is_spec(args.system) else None
        system_path = spec.system if spec else Path(args.system)
        params = list(args.param) or list(spec.params if spec else [])
        if not params:
            raise ValueError("--param: expected at least one COMP.NAME=VALUES")

        def pick(name: str, default: Any = None) -> Any:
            value = getattr(args, name)
            if value is not None:
                return value
            return getattr(spec, name) if spec is not None and getattr(spec, name) is not None else default

        samples = pick("samples")
        kind = pick("design", "lhs" if samples is not None else "grid")
        design = sw.make_design(params, kind, samples, pick("seed", 0))
        system = load_system(system_path)
        stop = pick("stop_time")
        if stop is not None:
            system = replace(system, stop_time=float(stop))
            whole_steps(system.step, system.stop_time, str(system_path), "--stop-time")
        workers = pick("workers", 2)
        batch = pick("batch")
        for option, value in (("--workers", workers), ("--batch", batch)):
            if value is not None and value < 1:
                raise ValueError(f"{option}: expected a whole number >= 1, got {value}")
        bound = pick("bound", sw.DEFAULT_BOUND)
        window = pick("window")
        for option, value in (("--bound", bound), ("--window", window)):
            if value is not None and not (math.isfinite(value) and value > 0):
                raise ValueError(f"{option}: expected a finite positive number, got {value}")
        metrics = args.metric if args.metric is not None else (list(spec.metrics) if spec and spec.metrics else None)
        plots = args.plot if args.plot is not None else list(spec.plot if spec else [])
        out = Path(args.out) if args.out else Path("generated") / "sweeps" / (Path(args.system).stem)
        if out.exists() and not out.is_dir():
            raise ValueError(f"{out}: --out: expected a folder, got an existing file")
        available = sw.metric_names(system)
        for m in plots:
            if m not in (metrics or available):
                raise ValueError(f"--plot {m}: expected one of {', '.join(metrics or available)}")
        sw.check_parameters(system, design.names)
        margin = pick("margin")
        boundary = sw.margin_curve(system, design, margin) if margin and plots else None
    except ValueError as exc:  # SystemError_ is one
        return _error(str(exc))
    except OSError as exc:
        return _error(f"{exc.filename or args.system}: {exc.strerror or exc}")
    try:
        table = sw.sweep(
            system,
            design,
            metrics=metrics,
            scheduler=args.scheduler,
            workers=workers,
            batch=batch,
            out=out,
            csv=args.csv or bool(spec and spec.csv),
            progress=False if args.quiet else None,
            bound=bound,
            window=window,
        )
        label = f"{sw.MARGINS[margin]}" if margin else ""
        pngs = [
            sw.plot_sweep(table, m, out / f"{m}.png", boundary=boundary, boundary_label=label, subject=system.name)
            for m in plots
        ]
    except ValueError as exc:
        return _error(str(exc))
    except (OSError, TimeoutError) as exc:
        from .system import _one_line

        if getattr(exc, "filename", None):
            return _error(f"{exc.filename}: --out: expected a writable path ({exc.strerror or exc})")

        where = f" {args.scheduler}" if args.scheduler else ""
        print(f"cosim sweep: error: cluster{where}: {_one_line(str(exc))}", file=sys.stderr)
        return 1
    counts = table["status"].value_counts()
    summary = ", ".join(f"{int(counts.get(s, 0))} {s}" for s in sw.STATUSES)
    extra = "".join(f", {p}" for p in pngs)
    print(f"{system.name}: {len(table)} runs ({summary}) -> {out / 'results.parquet'}{extra}")
    return 0
