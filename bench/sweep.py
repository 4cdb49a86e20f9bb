"""Sweep throughput benchmark: runs per second on 1 and 2 Dask workers, parallel efficiency, per-run overhead.

    python bench/sweep.py [SYSTEM] [--run-seconds 1.0] [--runs 16] [--json]

The system (default examples/systems/teleop_d_wave.yaml, scenario (d) with wave variables: 7 FMUs) is given the
stop time whose run takes about ``--run-seconds`` of wall time here (measured first: a run of one simulated
second, then scaled), so that the issue's targets apply to "runs of >= 1 s".  Then, in this order:

1. direct: ``--runs`` runs one after another in a plain process of their own (spawned; not this one, whose
   event loop serves the clusters' schedulers) through :func:`cosim.sweep.run_batch` (the work of a worker's
   task, instances reused as a worker reuses them), each with a different delay: the time per run of the work
   itself, T_run;
2. the same design swept on a LocalCluster of 1 worker, then of 2 workers (one thread each), started before the
   clock starts and passed as ``scheduler=`` (cluster start-up is not the sweep's per-run cost): rates R_1, R_2
   (runs per second, wall time of :func:`cosim.sweep.sweep` from the call to the returned table, the Parquet
   parts and the result table written).

The four measurements are taken in turn, ``--repeat`` rounds (default 3), and the best of each kept: this
machine's speed varies by tens of per cent from minute to minute, so single measurements do not compare.

3. the machine's own ceiling: the same runs split between 2 plain processes (as in 1), started together after a
   warm-up run each: rate P_2, and the machine's efficiency P_2 / (2 / T_run) for two
   CPU-bound processes (on a machine whose two logical CPUs share a physical core, or with other load, it is
   below 100 % whatever the software does).

Reported: R_1, R_2, parallel efficiency R_2 / (2 R_1) (target >= 80 %), the same relative to the machine's
ceiling R_2 / P_2, and the per-run overhead of the sweep machinery (target <= 5 %) two ways: against the direct
runs, (1 / R_1 - T_run) / T_run (which the machine's drift between the two measurements enters), and within one
sweep on one worker, wall time / the time its tasks computed - 1 (the scheduler's task stream: scheduling,
transfers, result collection, Parquet, free of the drift); and the share of the two workers' time spent
computing.  The two workers share the machine's cores
with the scheduler and this process.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from cosim import SystemError_, load_system, run  # noqa: E402
from cosim import sweep as sw  # noqa: E402

DEFAULT = ROOT / "examples" / "systems" / "teleop_d_wave.yaml"
TARGET_EFFICIENCY, TARGET_OVERHEAD = 0.80, 0.05


def _stop_time_for(system, seconds: float) -> float:
    """A stop time (a whole number of macro steps) whose run takes about ``seconds`` of wall time: a run of 5
    simulated seconds timed (instances reused, as a worker reuses them), scaled, then checked once and rescaled."""
    from cosim.master import InstancePool

    stop = 5.0
    with InstancePool() as pool:
        run(replace(system, stop_time=1.0), pool=pool)  # warm: instances made
        for _ in range(2):
            probe = replace(system, stop_time=round(stop / system.step) * system.step)
            t = time.perf_counter()
            run(probe, pool=pool)
            stop *= seconds / (time.perf_counter() - t)
    return max(1, round(stop / system.step)) * system.step


def _sweep_rate(system, design, cluster, workers: int, out: Path) -> tuple[float, float]:
    """(runs per second of ``sw.sweep`` of the design on ``cluster``, the seconds its tasks computed): warmed up
    with one task per worker first; the compute time from the scheduler's task stream over the same interval."""
    import shutil

    from dask.distributed import Client, get_task_stream

    warm = sw.Design(design.names, design.values[: 2 * workers])
    sw.sweep(system, warm, scheduler=cluster.scheduler_address, workers=workers, batch=1, progress=False)
    shutil.rmtree(out, ignore_errors=True)  # no resume: every round runs the whole design
    with Client(cluster.scheduler_address) as client, get_task_stream(client) as stream:
        t = time.perf_counter()
        table = sw.sweep(system, design, scheduler=cluster.scheduler_address, workers=workers, out=out, progress=False)
        wall = time.perf_counter() - t
    compute = sum(
        part["stop"] - part["start"]
        for task in stream.data
        for part in task["startstops"]
        if part["action"] == "compute"
    )
    bad = table[table["status"] != "ok"]
    if len(bad):
        raise SystemExit(f"bench/sweep.py: {len(bad)} runs did not finish ok: {bad['error'].iloc[0]}")
    return len(design) / wall, compute / wall


def _plain_worker(path: str, stop: float, names, rows, barrier, out) -> None:
    """One plain process of step 3: warm up, wait for the other, then time its share of the runs."""
    system = replace(load_system(path), stop_time=stop)
    sw.run_batch(system, names, rows[:1], {})
    barrier.wait()
    t = time.perf_counter()
    sw.run_batch(system, names, rows, {})
    out.put(time.perf_counter() - t)


def _plain_rate(path: str, stop: float, design, processes: int) -> float:
    """Runs per second of the design split between ``processes`` plain processes (spawned, no Dask) started
    together after a warm-up run each."""
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    rows = list(enumerate(tuple(v) for v in design.values))
    parts = [rows[k::processes] for k in range(processes)]
    barrier, out = ctx.Barrier(processes), ctx.Queue()
    procs = [ctx.Process(target=_plain_worker, args=(path, stop, design.names, part, barrier, out)) for part in parts]
    for p in procs:
        p.start()
    walls = [out.get(timeout=3600) for _ in procs]
    for p in procs:
        p.join()
    return len(rows) / max(walls)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("system", nargs="?", default=str(DEFAULT), help="system file (default scenario (d), wave)")
    parser.add_argument("--run-seconds", type=float, default=1.0, help="wall time of one run (default 1 s)")
    parser.add_argument("--runs", type=int, default=16, help="runs in the design (default 16)")
    parser.add_argument("--param", default="channel.delay", help="the parameter varied (default channel.delay)")
    parser.add_argument("--repeat", type=int, default=3, help="rounds, the best of each kept (default 3)")
    parser.add_argument("--json", action="store_true", help="print one JSON line")
    args = parser.parse_args()
    if args.run_seconds <= 0 or args.runs < 2 or args.repeat < 1:
        print("bench/sweep.py: error: --run-seconds must be > 0, --runs >= 2 and --repeat >= 1", file=sys.stderr)
        return 2
    try:
        system = load_system(args.system)
    except SystemError_ as exc:
        print(f"bench/sweep.py: {exc}; build the FMUs first (`make teleop-fmus`)", file=sys.stderr)
        return 2
    system = replace(system, stop_time=_stop_time_for(system, args.run_seconds))
    base = float(system.components[args.param.split(".")[0]].parameters.get(args.param.split(".", 1)[1], 0.1))
    design = sw.grid({args.param: [round(base * (1 + 0.01 * k), 12) for k in range(args.runs)]})
    # --repeat rounds, each measuring all four in turn; the best of each (this machine's speed varies by tens of
    # per cent from minute to minute: interleaving and best-of keep the ratios fair)
    import dask
    from dask.distributed import LocalCluster

    times, r1s, r2s, p2s, busy1, busy2 = [], [], [], [], [], []
    with (
        tempfile.TemporaryDirectory(prefix="bench-sweep-") as tmp,
        dask.config.set({"distributed.worker.profile.enabled": False}),  # as cosim.sweep's own LocalCluster
        LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as one,
        LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as two,
    ):
        for _ in range(args.repeat):
            times.append(1.0 / _plain_rate(args.system, system.stop_time, design, 1))
            rate, busy = _sweep_rate(system, design, one, 1, Path(tmp) / "w1")
            r1s.append(rate)
            busy1.append(busy)
            rate, busy = _sweep_rate(system, design, two, 2, Path(tmp) / "w2")
            r2s.append(rate)
            busy2.append(busy / 2)
            p2s.append(_plain_rate(args.system, system.stop_time, design, 2))
    t_run, r1, r2, p2 = min(times), max(r1s), max(r2s), max(p2s)
    # the machinery's own cost, free of the machine's drift: the part of a sweep's wall time its worker(s) did not
    # spend computing tasks (scheduling, transfers, result collection, Parquet parts and table), per run
    machinery = 1.0 / max(busy1) - 1.0
    busy_2 = max(busy2)
    efficiency = r2 / (2 * r1)
    overhead = (1 / r1 - t_run) / t_run
    machine = p2 * t_run / 2
    out = {
        "system": system.name,
        "fmus": len(system.components),
        "stop_time": system.stop_time,
        "runs": len(design),
        "run_s": round(t_run, 4),
        "runs_per_s_1_worker": round(r1, 3),
        "runs_per_s_2_workers": round(r2, 3),
        "parallel_efficiency": round(efficiency, 3),
        "plain_processes_runs_per_s": round(p2, 3),
        "machine_efficiency": round(machine, 3),
        "efficiency_vs_machine": round(r2 / p2, 3),
        "overhead_per_run": round(overhead, 4),
        "machinery_overhead_per_run": round(machinery, 4),
        "workers_busy_2": round(busy_2, 3),
        "cpus": os.cpu_count(),
        "repeat": args.repeat,
        "spread": {
            "run_s": [round(x, 4) for x in times],
            "runs_per_s_1_worker": [round(x, 3) for x in r1s],
            "runs_per_s_2_workers": [round(x, 3) for x in r2s],
            "plain_processes_runs_per_s": [round(x, 3) for x in p2s],
            "busy_1_worker": [round(x, 3) for x in busy1],
            "busy_2_workers": [round(x, 3) for x in busy2],
        },
    }
    if args.json:
        print(json.dumps(out))
        return 0
    met = {True: "met", False: "NOT met"}
    print(
        f"{'system':<18}{'FMUs':>5}{'run s':>8}{'sim s':>8}{'runs':>6}{'1 worker/s':>12}{'2 workers/s':>13}"
        f"{'efficiency':>12}{'overhead':>10}{'2 plain/s':>11}{'machine':>9}"
    )
    print(
        f"{system.name:<18}{len(system.components):>5}{t_run:>8.3f}{system.stop_time:>8g}{len(design):>6}"
        f"{r1:>12.3f}{r2:>13.3f}{efficiency:>11.1%}{overhead:>10.1%}{p2:>11.3f}{machine:>8.1%}"
    )
    print(
        "2 plain/s: the same runs split between 2 plain processes (no Dask); machine: their efficiency, the "
        f"ceiling of this machine for two CPU-bound processes; the sweep on 2 workers reaches {r2 / p2:.0%} of it"
    )
    print(
        f"targets: parallel efficiency >= {TARGET_EFFICIENCY:.0%} ({met[efficiency >= TARGET_EFFICIENCY]}), "
        f"overhead per run <= {TARGET_OVERHEAD:.0%} (machinery {machinery:.1%}: {met[machinery <= TARGET_OVERHEAD]}; "
        f"against the direct runs {overhead:.1%}); {os.cpu_count()} CPUs"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
