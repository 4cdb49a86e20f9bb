"""``cosim run SYSTEM [--stop-time T] [--step H] [--out DIR]``.

Runs a co-simulation (compact YAML system or SSP ``.ssd``), writes
``DIR/<system>.csv`` and ``DIR/<system>.npz`` and prints a run summary.
Exit status 0 on success, 1 if an FMU failed, 2 for a bad system file.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``cosim`` console script."""
    parser = argparse.ArgumentParser(prog="cosim", description="Co-simulate FMUs (FMI 2.0/3.0) with a fixed step.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    run_p = sub.add_parser("run", help="run a system (.yaml or .ssd)", description="Run a co-simulation system.")
    run_p.add_argument("system", metavar="SYSTEM")
    run_p.add_argument("--stop-time", type=float, help="override the stop time (s)")
    run_p.add_argument("--step", type=float, help="override the macro step (s)")
    run_p.add_argument("--out", default="generated/cosim", help="output folder (default generated/cosim)")
    run_p.add_argument("--quiet", action="store_true", help="no progress bar")
    ssp_p = sub.add_parser(
        "export-ssp",
        help="write a system as an SSP 1.0 .ssd",
        description="Convert a compact YAML system to an SSP 1.0 System Structure Description.",
    )
    ssp_p.add_argument("system", metavar="SYSTEM")
    ssp_p.add_argument("out", metavar="OUT.ssd")
    args = parser.parse_args(argv)
    from .master import CosimError, run
    from .results import write_csv, write_npz
    from .system import SystemError_, load_system

    try:
        system = load_system(args.system)
        if args.command == "export-ssp":
            from .ssp import write_ssd

            print(write_ssd(system, args.out))
            return 0
        if args.stop_time is not None:
            if not args.stop_time > 0:
                raise SystemError_(args.system, "--stop-time", "a positive number", str(args.stop_time))
            system = replace(system, stop_time=args.stop_time)
        if args.step is not None:
            if not args.step > 0:
                raise SystemError_(args.system, "--step", "a positive number", str(args.step))
            system = replace(system, step=args.step)

        def bar(fraction: float) -> None:
            if not args.quiet:
                filled = int(40 * fraction)
                print(f"\r[{'#' * filled}{'.' * (40 - filled)}] {100 * fraction:5.1f}%", end="", file=sys.stderr)

        result = run(system, progress=bar)
        if not args.quiet:
            print(file=sys.stderr)
        out = Path(args.out)
        csv = write_csv(result, out / f"{system.name}.csv")
        write_npz(result, out / f"{system.name}.npz")
        per_step = 1e6 * result.wall_time / max(result.fmu_steps, 1)
        print(
            f"{system.name}: {result.macro_steps} macro steps of {system.step:g} s, {len(system.components)} FMUs, "
            f"{result.wall_time:.2f} s wall ({system.stop_time / max(result.wall_time, 1e-9):.1f}x real time, "
            f"{per_step:.1f} us per FMU step) -> {csv}"
        )
        return 0
    except SystemError_ as exc:
        print(f"cosim: error: {exc}", file=sys.stderr)
        return 2
    except CosimError as exc:
        print(f"cosim: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
