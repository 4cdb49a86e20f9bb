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

The baseline, measured in the same process on the same FMUs: the loop a user writes with
fmpy's own API (``fmpy.fmi2.FMU2Slave``; per macro step, for every connection
``dst.setReal([vr], src.getReal([vr]))`` in the master's component order, then
``doStep`` on every FMU; the outputs read into a list per step).  It does what our
master does for these loop-free systems (Gauss-Seidel order, every connected value
exchanged, every connected output recorded), only through fmpy's Python wrappers.

    python bench/cosim.py [SYSTEM] [--stop-time 10] [--repeat 3] [--json]

Exit status 2 (with a one-line hint) when the system's FMUs have not been built.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import time  # noqa: E402

import numpy as np  # noqa: E402
from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402

from cosim import SystemError_, load_system, run  # noqa: E402
from cosim.master import direct_feedthrough, order_components  # noqa: E402

DEFAULT = ROOT / "examples" / "systems" / "teleop_e_two_link_slave.yaml"
TARGET_US, TARGET_RTF = 4.0, 20.0
HINT = (
    "build the FMUs first: `make cosim`, or `modelgen generate-teleop --fmi 2` and "
    "`modelgen generate examples/robots/planar2.yaml` (the robots the system uses)"
)


def plain_fmpy_loop(system) -> tuple[float, int, dict]:
    """(wall time of the stepping loop, FMU steps, {"comp.output": values per step}) of ``system`` driven by a
    hand-written fmpy loop (see the module docstring); every component steps every macro step (``every`` = 1 in
    the systems benchmarked here)."""
    import shutil
    import tempfile

    if any(spec.every != 1 for spec in system.components.values()):
        raise SystemExit("bench/cosim.py: the plain fmpy loop handles every = 1 only")
    folders, fmus, refs, descriptions = [], {}, {}, {}
    try:
        for name, spec in system.components.items():
            md = descriptions[name] = read_model_description(str(spec.fmu))
            refs[name] = {v.name: v.valueReference for v in md.modelVariables}
            folder = extract(str(spec.fmu), unzipdir=tempfile.mkdtemp(prefix="bench-fmpy-"))
            folders.append(folder)
            if not md.fmiVersion.startswith("2"):
                raise SystemExit("bench/cosim.py: the plain fmpy loop drives FMI 2 FMUs")
            fmu = FMU2Slave(
                guid=md.guid, unzipDirectory=folder, modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name
            )
            fmu.instantiate()
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
            if spec.parameters:
                fmu.setReal([refs[name][k] for k in spec.parameters], list(spec.parameters.values()))
            fmu.exitInitializationMode()
            fmus[name] = fmu
        # the master's order, from the same feedthrough graph (the model descriptions' ModelStructure)
        graph = {name: SimpleNamespace(feedthrough=direct_feedthrough(md)) for name, md in descriptions.items()}
        order = order_components(system, graph)
        into = {n: [c for c in system.connections if c.dst == n] for n in order}
        wires = [(fmus[c.src], [refs[c.src][c.src_var]], fmus[n], [refs[n][c.dst_var]]) for n in order for c in into[n]]
        steps = round(system.stop_time / system.step)
        h = system.step
        rows = []
        start = time.perf_counter()
        for k in range(steps + 1):
            row = []
            for src, out, dst, inp in wires:
                value = src.getReal(out)
                dst.setReal(inp, value)
                row.append(value[0])
            rows.append(row)
            if k == steps:
                break
            for name in order:
                fmus[name].doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        wall = time.perf_counter() - start
        names = [f"{c.src}.{c.src_var}" for n in order for c in into[n]]
        return wall, steps * len(fmus), {name: [row[j] for row in rows] for j, name in enumerate(names)}
    finally:
        for fmu in fmus.values():
            fmu.terminate()
            fmu.freeInstance()
        for folder in folders:
            shutil.rmtree(folder, ignore_errors=True)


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
    loops = [plain_fmpy_loop(system) for _ in range(args.repeat)]
    fmpy_per_step = 1e6 * min(w for w, _, _ in loops) / loops[0][1]
    # the same work: the plain loop's exchanged values are our master's, to the bit
    differ = max(float(np.max(np.abs(np.asarray(v) - np.asarray(plain[name])))) for name, v in loops[0][2].items())
    if differ != 0.0:
        print(f"bench/cosim.py: warning: the plain fmpy loop differs from cosim.run by {differ:g}", file=sys.stderr)
    rtf = system.stop_time / plain.wall_time
    fmus = len(system.components)
    if args.json:
        print(
            json.dumps(
                {
                    "us_per_fmu_step": round(per_step, 2),
                    "master_overhead_us_per_fmu_step": round(overhead, 2),
                    "realtime_factor": round(rtf, 1),
                    "fmpy_loop_us_per_fmu_step": round(fmpy_per_step, 2),
                    "speedup_vs_fmpy_loop": round(fmpy_per_step / per_step, 2),
                    "fmpy_loop_max_difference": differ,
                    "fmus": fmus,
                    "system": system.name,
                    "stop_time": system.stop_time,
                    "step": system.step,
                }
            )
        )
        return 0
    head = ("system", "FMUs", "step s", "macro steps", "us/FMU step", "overhead us", "x real time", "fmpy loop us")
    print(f"{head[0]:<26}{head[1]:>5}{head[2]:>8}{head[3]:>13}{head[4]:>13}{head[5]:>13}{head[6]:>13}{head[7]:>14}")
    print(
        f"{system.name:<26}{fmus:>5}{system.step:>8g}{plain.macro_steps:>13}{per_step:>13.2f}{overhead:>13.2f}"
        f"{rtf:>13.1f}{fmpy_per_step:>14.2f}"
    )
    ratio = fmpy_per_step / per_step
    print(f"fmpy loop us = the same system stepped by a plain fmpy loop (module docstring): {ratio:.1f}x slower")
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
