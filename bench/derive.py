"""Derivation benchmark: time and peak memory per robot (prints a table).

Each robot is derived in a fresh Python process, so that the timings include
nothing cached and the peak resident memory (ru_maxrss) is that robot's.
Stages: load (parse + validate), derive (D, C, φ, Y, θ), base parameters,
C expressions (D, C, φ, Y, Y_b as C99 source), numeric (CasADi functions).

    python bench/derive.py [--json] [ROBOT ...]

Targets (issue "Foundation"): 2-DOF < 1 s; 6-DOF spatial ≤ 10 s for D, C, φ,
Y, base parameters and the C expressions together; 7-DOF ≤ 60 s.  Issue 11, on the
random spatial robots of ``bench/random_robots.py``: 14 DOF ≤ 15 s, 20 DOF ≤ 60 s and
≤ 500 MB, growth ≤ n³ between 7 and 20 DOF, a 1 + 2 × 7-DOF tree ≤ 20 s.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = ["planar2.yaml", "arm3.yaml", "arm3_dh.urdf", "rrp3.yaml", "puma560.yaml", "arm7.yaml"]

CHILD = r"""
import json, resource, sys, time
t0 = time.perf_counter()
import modelgen
from modelgen.emit.model_functions import dynamics_files, model_functions
t1 = time.perf_counter()
robot = modelgen.load_robot(sys.argv[1])
t2 = time.perf_counter()
model = modelgen.derive(robot)
t3 = time.perf_counter()
base = modelgen.base_parameters(model)
t4 = time.perf_counter()
code = dynamics_files("bench", model_functions(model, base=base))
t5 = time.perf_counter()
num = modelgen.numeric(model)
t6 = time.perf_counter()
from modelgen.evaluation.checks import run_checks
ok = all(c.passed for c in run_checks(model, samples=10))
t7 = time.perf_counter()
print(json.dumps({
    "robot": robot.name, "dof": robot.dof, "theta": len(model.theta), "base": base.count,
    "intermediates": len(model.tape.definitions), "c_bytes": len(code["bench_dynamics.c"]),
    "load_s": t2 - t1, "derive_s": t3 - t2, "base_s": t4 - t3, "ccode_s": t5 - t4, "numeric_s": t6 - t5,
    "checks_s": t7 - t6, "checks_ok": ok,
    "target_s": (t5 - t2), "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
}))
"""


def run(path: Path) -> dict[str, float | str | int]:
    """Benchmark one robot in a child process."""
    out = subprocess.run([sys.executable, "-c", CHILD, str(path)], capture_output=True, text=True)
    if out.returncode:
        raise SystemExit(f"{path}: the benchmark failed:\n{out.stderr.strip()}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("robots", nargs="*", help="robot files (default: the shipped examples)")
    parser.add_argument("--json", action="store_true", help="print one JSON list instead of a table")
    args = parser.parse_args()
    paths = [Path(p) for p in args.robots] or [ROOT / "examples" / "robots" / name for name in DEFAULT]
    rows = [run(p) for p in paths if p.exists()]
    if args.json:
        print(json.dumps(rows))
        return 0
    head = (
        f"{'robot':<14}{'dof':>4}{'theta':>6}{'base':>6}{'interm.':>9}{'load s':>8}{'derive s':>10}"
        f"{'base s':>8}{'C code s':>10}{'D..C s':>8}{'numeric s':>11}{'checks s':>10}{'peak MB':>9}"
    )
    print(head)
    print("-" * len(head))
    for r in rows:
        print(
            f"{r['robot']:<14}{r['dof']:>4}{r['theta']:>6}{r['base']:>6}{r['intermediates']:>9}"
            f"{r['load_s']:>8.2f}{r['derive_s']:>10.2f}{r['base_s']:>8.2f}{r['ccode_s']:>10.2f}"
            f"{r['target_s']:>8.2f}{r['numeric_s']:>11.2f}{r['checks_s']:>10.2f}{r['peak_rss_mb']:>9.0f}"
        )
    print("\nD..C s = load + derive + base parameters + C expressions (the issue's target quantity);")
    print(
        "numeric s = CasADi functions; checks s = the property checks (10 samples), all passed:",
        all(r["checks_ok"] for r in rows),
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
