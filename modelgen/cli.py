"""Command line: ``modelgen derive|check ROBOT``.

Exit status: 0 success, 1 a check failed, 2 bad input (one-line message on
stderr naming file, field and expectation; no traceback).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from collections.abc import Sequence

from .derivation import derive
from .errors import InputError
from .evaluation import ModelCheckError, base_parameters, latex_report, numeric, run_checks, summary_dict, summary_text
from .export.vectors import ExportFailure
from .fmu.build import BuildError
from .generate import generate, generate_teleop
from .package import __version__, copy_examples, list_examples
from .progress import progress_bar
from .spec import load_robot


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="modelgen",
        description="Symbolic manipulator dynamics (Euler-Lagrange) from a YAML or URDF robot description.",
    )
    parser.add_argument("--version", action="version", version=f"modelgen (teleop-fmi) {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def chain_args(p: argparse.ArgumentParser) -> None:
        """--lock, --tip: the arm of a URDF robot."""
        p.add_argument(
            "--lock",
            action="append",
            default=[],
            metavar="JOINT=VALUE",
            help="URDF: freeze a moving joint at VALUE (rad or m); its links' mass is merged (repeatable)",
        )
        p.add_argument(
            "--tip",
            metavar="LINK",
            help="URDF: the chain from the root to LINK; every moving joint off it is frozen (at --lock, else 0)",
        )

    def robot_args(p: argparse.ArgumentParser) -> None:
        p.add_argument("robot", metavar="ROBOT", help="robot description (.yaml, .yml or .urdf)")
        p.add_argument(
            "--gravity", nargs=3, type=float, metavar=("GX", "GY", "GZ"), help="override the gravity vector (m/s^2)"
        )
        chain_args(p)

    derive = sub.add_parser(
        "derive",
        help="derive D, C, phi, Y, theta and the base parameters; print a summary",
        description="Derive D(q), C(q, qd), phi(q), the regressor Y and theta, the base parameters, "
        "and run the property checks; print a summary.",
    )
    robot_args(derive)
    fmt = derive.add_mutually_exclusive_group()
    fmt.add_argument("--latex", action="store_true", help="print LaTeX of theta, D, C, phi, Y (robots up to 3 joints)")
    fmt.add_argument("--json", action="store_true", help="print one JSON object")

    check = sub.add_parser(
        "check",
        help="run the property checks (exit 1 if one fails)",
        description="D symmetric positive definite, Ddot - 2C skew (Eq. 4), D vd + C v + phi = Y theta (Eq. 8), "
        "forward/inverse dynamics consistency, and the time-varying forms.",
    )
    robot_args(check)
    check.add_argument("--samples", type=int, default=20, help="random states per check (default 20)")
    check.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    check.add_argument("--json", action="store_true", help="print one JSON object")
    gen = sub.add_parser(
        "generate",
        help="write C model functions and 14 FMUs (16 with DC motors): plant, 8 controllers, 5 trajectories",
        description="Derive the model and check it, then write into DIR: c/ (C99 model functions D, h, C, phi, Y, "
        "Y_b, forward and inverse dynamics), fmi2/ and/or fmi3/ with 14 co-simulation FMUs — the plant, the "
        "controllers pd, pd_gravity, inverse_dynamics, slotine_li, robust_sigma and robust_unmodeled (structures "
        "eq27, eq41, eq44), and the trajectories cubic, quintic, lspb, via and sine; robots with DC motors on "
        "every joint add the voltage-driven plant and the motor PD (16) — and manifest.json with SHA-256 hashes.",
    )
    robot_args(gen)
    gen.add_argument("--out", metavar="DIR", help="output folder (default generated/<robot>/)")
    gen.add_argument("--fmi", choices=["2", "3", "both"], default="both", help="FMI version(s) (default both)")
    gen.add_argument("--quiet", action="store_true", help="no progress messages")
    tele = sub.add_parser(
        "generate-teleop",
        help="build the teleoperator component FMUs (operator, master, slave, environment, channel)",
        description="Build the robot-independent FMUs of the 1-DOF teleoperator into DIR (default generated/teleop).",
    )
    tele.add_argument("--out", metavar="DIR", default="generated/teleop", help="output folder")
    tele.add_argument("--fmi", choices=["2", "3", "both"], default="both", help="FMI version(s) (default both)")
    tele.add_argument(
        "--operator-table",
        metavar="FILE",
        help="CSV table (time [s], force [N]) of teleop_operator_csv, shipped in its resources "
        "(default examples/operator/push_release.csv)",
    )
    tele.add_argument("--quiet", action="store_true", help="no progress messages")
    bench = sub.add_parser(
        "bench",
        help="time the generated C model functions (ns per call, median)",
        description="Compile the generated C model functions with a timing harness and report the median time "
        "per call of D, C, phi, Y, forward and inverse dynamics.",
    )
    robot_args(bench)
    bench.add_argument("--json", action="store_true", help='print {"robot": ..., "ns_per_call": {...}}')
    bench.add_argument("--cflags", default="-O2", help="compiler flags (default -O2)")
    lin = sub.add_parser(
        "linearize",
        help="the robot at an operating point and its linearisation there (CasADi), as JSON",
        description="D, C, phi, d phi/dq, J, Bbar and the motor constants at (q, qd), and A = df/dx, B = df/du of "
        "the forward dynamics x' = f(x, u) (x = [q; qd], u = joint torques; B_voltage for armature voltages) by "
        "CasADi's algorithmic differentiation; u defaults to the torque that holds the state.  Parameters are "
        "those of the robot's FMUs (every inertial and motor number by name, e.g. shoulder_r).",
    )
    robot_args(lin)
    lin.add_argument("--q", nargs="+", type=float, required=True, metavar="Q", help="joint positions (one per joint)")
    lin.add_argument("--qd", nargs="+", type=float, metavar="QD", help="joint velocities (default 0)")
    lin.add_argument("--tau", nargs="+", type=float, metavar="U", help="joint torques (default: holding torque)")
    lin.add_argument("--set", action="append", default=[], metavar="NAME=VALUE", help="a parameter value (repeatable)")
    exp = sub.add_parser(
        "export",
        help="export a controller's C code as a standalone library for a target, with its test vectors",
        description="Write the controller's C code (the model core its FMU is built from), the model functions "
        "and runtime it needs, build files, a README and a test program with vectors recorded from the FMU in a "
        "closed loop; `make -C DIR test` runs them on the target.",
    )
    exp.add_argument(
        "controller", metavar="CONTROLLER", help="e.g. slotine_li, trajectory_quintic, teleop_adaptive_slave"
    )
    exp.add_argument("--robot", metavar="ROBOT", help="robot file (manipulator controllers, trajectories)")
    chain_args(exp)
    exp.add_argument("--target", default="host", help="host (default), aarch64-linux or cortex-m4f")
    exp.add_argument("--precision", default=None, help="double (default; single on cortex-m4f) or single")
    exp.add_argument(
        "--out", metavar="DIR", help="output folder (default generated/export/<name>-<target>-<precision>)"
    )
    exp.add_argument("--quiet", action="store_true", help="no progress messages")
    examples = sub.add_parser(
        "examples",
        help="list the shipped example robots and scenarios, or copy them into DIR/examples",
        description="Without DIR: list the example robots (examples/robots), co-simulation scenarios "
        "(examples/systems) and the operator table shipped with the package.  With DIR: copy them to "
        "DIR/examples, so that from DIR `modelgen generate examples/robots/planar2.yaml`, "
        "`modelgen generate-teleop --fmi 2` and `cosim run examples/systems/teleop_a_adaptive.yaml` work as "
        "in the source tree.",
    )
    examples.add_argument("dir", metavar="DIR", nargs="?", help="folder to copy examples/ into")
    return parser


def _examples(dest: str | None) -> int:
    if dest is None:
        for name in list_examples():
            print(name)
        return 0
    print(copy_examples(dest))
    return 0


def _linearize(args: argparse.Namespace, robot) -> int:
    from .evaluation.linearize import operating_point
    from .spec.parametrize import parametrize

    n = robot.dof
    for flag in ("q", "qd", "tau"):
        values = getattr(args, flag)
        if values is not None and len(values) != n:
            raise InputError(args.robot, f"--{flag}", f"{n} numbers (one per joint of {robot.name})", str(len(values)))
    model = derive(parametrize(robot))
    known = ", ".join(list(model.robot.parameters)[:6])
    expected = f"NAME=VALUE with a parameter of {robot.name} ({known}, ...)"
    overrides = _assignments(args.robot, "--set", args.set, expected)
    for name in overrides:
        if name not in model.robot.parameters:
            raise InputError(args.robot, "--set", expected, name)
    print(json.dumps(operating_point(model, args.q, args.qd, args.tau, overrides), indent=1))
    return 0


def _assignments(source: str, option: str, items: Sequence[str], expected: str) -> dict[str, float]:
    """``NAME=VALUE`` options as a dict of finite numbers (a name given twice is an error)."""
    values: dict[str, float] = {}
    for item in items:
        name, sep, value = item.partition("=")
        try:
            number = float(value) if sep and name else math.nan
        except ValueError:
            number = math.nan
        if not math.isfinite(number):
            raise InputError(source, option, expected, item)
        if name in values:
            raise InputError(source, f"{option} {name}", "each name given once", item)
        values[name] = number
    return values


def _locks(robot: str, items: Sequence[str]) -> dict[str, float]:
    """``--lock JOINT=VALUE`` options."""
    return _assignments(robot, "--lock", items, "JOINT=VALUE with a finite number (rad or m)")


#: options whose value may start with "-" (compiler flags): argparse would take "-O2" for an option
_DASH_VALUES = ("--cflags",)


def _join_dash_values(argv: Sequence[str]) -> list[str]:
    """``--cflags -O2`` → ``--cflags=-O2``, so that ``modelgen bench ROBOT --cflags "-O2 -march=native"`` parses."""
    out: list[str] = []
    args = list(argv)
    k = 0
    while k < len(args):
        if args[k] in _DASH_VALUES and k + 1 < len(args):
            out.append(f"{args[k]}={args[k + 1]}")
            k += 2
            continue
        out.append(args[k])
        k += 1
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``modelgen`` console script (output into a closed pipe, ``| head``, ends quietly)."""
    try:
        return _main(argv)
    except BrokenPipeError:
        # the reader went away: nothing more to say, and no traceback when Python flushes stdout at exit
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


def _main(argv: Sequence[str] | None = None) -> int:
    """The command line of :func:`main`."""
    args = _parser().parse_args(_join_dash_values(sys.argv[1:] if argv is None else argv))
    try:
        if args.command == "examples":
            return _examples(args.dir)
        if args.command == "export":
            from .export import TARGETS, export_controller

            precision = args.precision
            if precision is None:
                precision = TARGETS[args.target].precisions[0] if args.target in TARGETS else "double"
            made = export_controller(
                args.controller,
                args.robot,
                args.target,
                precision,
                args.out,
                progress=None if args.quiet else print,
                lock=_locks(args.robot or "modelgen export", args.lock),
                tip=args.tip,
            )
            if args.quiet:
                print(made.folder)
            return 0
        if args.command == "generate-teleop":
            generate_teleop(
                args.out, args.fmi, progress=None if args.quiet else print, operator_table=args.operator_table
            )
            return 0
        gravity = tuple(args.gravity) if getattr(args, "gravity", None) else None
        lock = _locks(args.robot, args.lock) if hasattr(args, "lock") else {}
        if args.command == "generate":
            generate(
                args.robot, args.out, args.fmi, None if args.quiet else print, gravity=gravity, lock=lock, tip=args.tip
            )
            return 0
        robot = load_robot(args.robot, gravity=gravity, lock=lock, tip=args.tip)
        if args.command == "linearize":
            return _linearize(args, robot)
        with progress_bar(f"deriving {robot.name}") as tick:
            model = derive(robot, progress=tick)
        if args.command == "bench":
            from .bench import bench_model

            times = bench_model(model, args.cflags)
            if args.json:
                print(json.dumps({"robot": robot.name, "ns_per_call": times}))
            else:
                print(f"{'function':<18}{'ns/call':>10}   ({robot.name}, {model.n} joints, {args.cflags})")
                for name, value in times.items():
                    print(f"{name:<18}{value:>10.1f}")
            return 0
        num = numeric(model)
        if args.command == "derive":
            checks = run_checks(model, samples=10, num=num)
            if args.latex:
                sys.stdout.write(latex_report(model))
            elif args.json:
                print(json.dumps(summary_dict(model, checks, base_parameters(model, num=num)), indent=2))
            else:
                print(summary_text(model, checks, base_parameters(model, num=num)))
            return 0 if all(c.passed for c in checks) else 1
        if args.samples < 1:
            raise SystemExit("modelgen: error: --samples must be at least 1")
        checks = run_checks(model, samples=args.samples, seed=args.seed, num=num)
        if args.json:
            print(json.dumps([c.as_dict() for c in checks], indent=2))
        else:
            for c in checks:
                mark = "ok  " if c.passed else "FAIL"
                print(f"{mark}  {c.name}: worst {c.worst:.2e} (tolerance {c.tolerance:.0e}) {c.detail}".rstrip())
        return 0 if all(c.passed for c in checks) else 1
    except InputError as exc:
        print(f"modelgen: error: {exc}", file=sys.stderr)
        return 2
    except (ModelCheckError, BuildError, ExportFailure) as exc:  # a failed check, compiler or loop: not the input
        print(f"modelgen: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("modelgen: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `modelgen examples | head`: the reader went away, not an error
        sys.stdout = open(os.devnull, "w")  # no flush error at exit
        return 0


if __name__ == "__main__":
    sys.exit(main())
