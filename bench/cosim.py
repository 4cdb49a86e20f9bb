"""Co-simulation master benchmark (prints a table; ``--json`` one line).

Runs a system, by default the teleoperation scenario (e) with 9 FMUs
(examples/systems/teleop_e_two_link_slave.yaml: two operators, two masters, three
delay channels, the two-link arm's Slotine–Li controller and plant) for 10 s at its
macro step of 1 ms, and reports the wall time per FMU step, the part of it spent
outside the FMUs' doStep (the master's overhead: exchanging values, ordering,
recording; the FMUs' own get/set work is included there), and the real-time factor.
The issue's targets: ≤ 4 µs per FMU step and ≥ 20× real time.

Wall time per FMU step and real-time factor are the best of ``--repeat`` plain runs;
the overhead is the best of as many runs with doStep timed (``cosim.run(profile=True)``,
whose clock calls make that run slightly slower).

    python bench/cosim.py [SYSTEM] [--stop-time 10] [--repeat 3] [--json]

Exit status 2 (with a one-line hint) when the system's FMUs have not been built.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from cosim import SystemError_, load_system, run  # noqa: E402

DEFAULT = ROOT / "examples" / "systems" / "teleop_e_two_link_slave.yaml"
TARGET_US, TARGET_RTF = 4.0, 20.0
HINT = (
    "build the FMUs first: `make cosim`, or `modelgen generate-teleop --fmi 2` and "
    "`modelgen generate examples/robots/planar2.yaml` (the robots the system uses)"
)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("system", nargs="?", default=str(DEFAULT), help="system file (.yaml or .ssd)")
    parser.add_argument("--stop-time", type=float, default=10.0, help="simulated time in s (default 10)")
    parser.add_argument("--repeat", type=int, default=3, help="runs per measurement, best taken (default 3)")
    parser.add_argument("--json", action="store_true", help="print one JSON line")
    args = parser.parse_args()
    if args.stop_time <= 0 or args.repeat < 1:
        print("bench/cosim.py: error: --stop-time must be > 0 and --repeat >= 1", file=sys.stderr)
        return 2
    try:
        system = load_system(args.system)
    except SystemError_ as exc:
        missing = "an existing .fmu file" in str(exc)
        print(f"bench/cosim.py: {exc}" + (f"; {HINT}" if missing else ""), file=sys.stderr)
        return 2
    system = replace(system, stop_time=args.stop_time)
    plain = min((run(system) for _ in range(args.repeat)), key=lambda r: r.wall_time)
    timed = min((run(system, profile=True) for _ in range(args.repeat)), key=lambda r: r.wall_time)
    per_step = 1e6 * plain.wall_time / plain.fmu_steps
    overhead = 1e6 * (timed.wall_time - timed.step_time) / timed.fmu_steps
    rtf = system.stop_time / plain.wall_time
    fmus = len(system.components)
    if args.json:
        print(
            json.dumps(
                {
                    "us_per_fmu_step": round(per_step, 2),
                    "master_overhead_us_per_fmu_step": round(overhead, 2),
                    "realtime_factor": round(rtf, 1),
                    "fmus": fmus,
                }
            )
        )
        return 0
    head = ("system", "FMUs", "step s", "macro steps", "us/FMU step", "overhead us", "x real time")
    print(f"{head[0]:<26}{head[1]:>5}{head[2]:>8}{head[3]:>13}{head[4]:>13}{head[5]:>13}{head[6]:>13}")
    print(
        f"{system.name:<26}{fmus:>5}{system.step:>8g}{plain.macro_steps:>13}{per_step:>13.2f}{overhead:>13.2f}"
        f"{rtf:>13.1f}"
    )
    met = {True: "met", False: "NOT met"}
    print(
        f"targets: <= {TARGET_US:g} us per FMU step ({met[per_step <= TARGET_US]}), "
        f">= {TARGET_RTF:g}x real time ({met[rtf >= TARGET_RTF]})"
    )
    print(
        f"best of {args.repeat} runs of {system.stop_time:g} s; overhead = wall time outside doStep per FMU step "
        "(value exchange, ordering, recording), from runs with doStep timed"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
