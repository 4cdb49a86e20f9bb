"""Co-simulation master benchmark (prints a table; ``--json`` one line).

Runs a system (default: the two-link arm under Slotine–Li tracking a sine,
examples/systems/planar2_slotine_li.yaml, 10 s at 1 kHz; build its FMUs with
``make generate`` first) and reports the wall time per FMU step, the part of
it spent outside the FMUs' doStep (the master's overhead: exchanging values,
ordering, recording; the FMUs' own get/set work is included there), and the
real-time factor.  The issue's default scenario is the teleoperator with
≥ 6 FMUs; until its FMUs exist this benchmark uses the 3-FMU system above.

    python bench/cosim.py [SYSTEM] [--stop-time 10] [--json]
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from cosim import load_system, run  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("system", nargs="?", default=str(ROOT / "examples" / "systems" / "planar2_slotine_li.yaml"))
    parser.add_argument("--stop-time", type=float, default=10.0)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    system = replace(load_system(args.system), stop_time=args.stop_time)
    best = None
    for _ in range(3):
        result = run(system, profile=True)
        if best is None or result.wall_time < best.wall_time:
            best = result
    per_step = 1e6 * best.wall_time / best.fmu_steps
    overhead = 1e6 * (best.wall_time - best.step_time) / best.fmu_steps
    rtf = system.stop_time / best.wall_time
    if args.json:
        print(
            json.dumps(
                {
                    "us_per_fmu_step": round(per_step, 2),
                    "master_overhead_us_per_fmu_step": round(overhead, 2),
                    "realtime_factor": round(rtf, 1),
                    "fmus": len(system.components),
                }
            )
        )
        return 0
    print(f"{'system':<24}{'FMUs':>5}{'macro steps':>13}{'us/FMU step':>13}{'overhead us':>13}{'x real time':>13}")
    print(
        f"{system.name:<24}{len(system.components):>5}{best.macro_steps:>13}{per_step:>13.2f}{overhead:>13.2f}"
        f"{rtf:>13.1f}"
    )
    print("overhead = wall time outside doStep per FMU step (value exchange, ordering, recording); best of 3 runs")
    return 0


if __name__ == "__main__":
    sys.exit(main())
