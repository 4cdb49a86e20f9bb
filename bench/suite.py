"""Every benchmark of bench/ in one run, written as one Markdown table with the machine's details (``make bench``).

    python bench/suite.py [--out generated/bench.md] [--quick]

Runs, each in its own process (``--json``), one after another:

* ``bench/derive.py`` on random spatial serial chains of 6, 7, 9, 12, 14 and 20 DOF (``bench/random_robots.py``,
  seed 7): load + derivation + base parameters + C expressions, CasADi functions, peak memory;
* ``bench/pinocchio_compare.py`` on the 7-DOF example arm, the PUMA 560 and UR5 (example-robot-data), when the
  ``pin`` wheel is installed: ns per call of the generated C and of Pinocchio's C++ (same states, same compiler);
* ``bench/cosim.py``: the master's µs per FMU step on the default 9-FMU teleoperation scenario, and a plain fmpy
  loop over the same FMUs in the same process;
* ``bench/sweep.py``: sweep runs per second on 1 and 2 Dask workers for runs of about 1 s, parallel efficiency
  and the per-run overhead of the sweep machinery.

``--quick``: fewer chains (6, 7, 12 DOF), one robot against Pinocchio, shorter runs (a check that the suite
works, not a measurement).  The file starts with the CPU, cores, memory, OS, compilers, Python and library
versions and the git commit; each section states its targets and whether they are met.  Writes atomically.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import importlib.metadata as md
import json
import os
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / "bench"
PY = sys.executable


def _run_json(args: list[str], timeout: float = 3600) -> list[dict]:
    """Run a benchmark script with ``--json``; its JSON lines (a list printed whole counts as its items)."""
    proc = subprocess.run([PY, *args, "--json"], capture_output=True, text=True, timeout=timeout, cwd=ROOT)
    if proc.returncode:
        raise RuntimeError(f"{' '.join(args)}: exit {proc.returncode}: {proc.stderr.strip().splitlines()[-1:]}")
    out: list[dict] = []
    for line in proc.stdout.splitlines():
        line = line.strip()
        if line.startswith("[") or line.startswith("{"):
            item = json.loads(line)
            out += item if isinstance(item, list) else [item]
    return out


def _command(cmd: list[str]) -> str:
    try:
        return subprocess.run(cmd, capture_output=True, text=True, timeout=30).stdout.splitlines()[0].strip()
    except (OSError, IndexError, subprocess.TimeoutExpired):
        return "not found"


def machine() -> list[str]:
    """The machine's details as Markdown list items."""
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        cpu = platform.processor() or "unknown"
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:
        usable = os.cpu_count()
    mem = "unknown"
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal"):
                mem = f"{int(line.split()[1]) / 1024**2:.1f} GiB"
    except OSError:
        pass
    load = " ".join(f"{x:.2f}" for x in os.getloadavg()) if hasattr(os, "getloadavg") else "n/a"
    versions = []
    for dist in ("numpy", "sympy", "casadi", "fmpy", "control", "dask", "distributed", "pyarrow", "pin"):
        try:
            versions.append(f"{dist} {md.version(dist)}")
        except md.PackageNotFoundError:
            pass
    commit = _command(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"])
    return [
        f"- date: {_dt.datetime.now(_dt.UTC).strftime('%Y-%m-%d %H:%M UTC')}, commit {commit}",
        f"- CPU: {cpu}; {os.cpu_count()} logical CPUs ({usable} usable); memory {mem}; load average at start {load}",
        f"- OS: {platform.platform()}",
        f"- compilers: {_command(['gcc', '--version'])}; {_command(['clang', '--version'])}",
        f"- Python {platform.python_version()}; {', '.join(versions)}",
    ]


def _met(ok: bool) -> str:
    return "met" if ok else "**not met**"


def derivation(quick: bool) -> list[str]:
    dofs = (6, 7, 12) if quick else (6, 7, 9, 12, 14, 20)
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench-chains-") as tmp:
        for n in dofs:
            path = Path(tmp) / f"chain{n}.urdf"
            subprocess.run(
                [PY, str(BENCH / "random_robots.py"), "chain", str(n), str(path), "--seed", "7"], check=True, cwd=ROOT
            )
            rows += _run_json([str(BENCH / "derive.py"), str(path)])
    lines = [
        "## Derivation time vs DOF (`bench/derive.py`, random spatial chains, a fresh process each)",
        "",
        "| DOF | θ | base | load+derive+base+C s | of it derive s | CasADi s | checks s | peak MB |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        lines.append(
            f"| {r['dof']} | {r['theta']} | {r['base']} | {r['target_s']:.2f} | {r['derive_s']:.2f} | "
            f"{r['numeric_s']:.2f} | {r['checks_s']:.2f} | {r['peak_rss_mb']:.0f} |"
        )
    by = {r["dof"]: r for r in rows}
    notes = []
    if 7 in by and 20 in by:
        import math

        growth = math.log(by[20]["target_s"] / by[7]["target_s"]) / math.log(20 / 7)
        notes.append(f"growth between 7 and 20 DOF: n^{growth:.2f} (target ≤ n³: {_met(growth <= 3)})")
    if 14 in by:
        notes.append(f"14 DOF {by[14]['target_s']:.1f} s (target ≤ 15 s: {_met(by[14]['target_s'] <= 15)})")
    if 20 in by:
        r = by[20]
        ok = r["target_s"] <= 60 and r["peak_rss_mb"] <= 500
        notes.append(f"20 DOF {r['target_s']:.1f} s, {r['peak_rss_mb']:.0f} MB (target ≤ 60 s, ≤ 500 MB: {_met(ok)})")
    notes.append("property checks passed on every chain: " + str(all(r["checks_ok"] for r in rows)).lower())
    return [*lines, "", *(f"- {n}" for n in notes), ""]


def _ur5() -> Path | None:
    try:
        dist = md.distribution("example-robot-data")
    except md.PackageNotFoundError:
        return None
    path = Path(
        str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"))
    )
    return path if path.is_file() else None


def pinocchio(quick: bool) -> list[str]:
    head = "## Generated C vs Pinocchio (`bench/pinocchio_compare.py`, median ns per call, ratio = Pinocchio / ours)"
    try:
        md.version("pin")
    except md.PackageNotFoundError:
        return [head, "", "not run: the `pin` wheel is not installed (`pip install -e .[test]`)", ""]
    robots = [str(ROOT / "examples" / "robots" / "arm7.yaml")]
    if not quick:
        robots.append(str(ROOT / "examples" / "robots" / "puma560.yaml"))
        ur5 = _ur5()
        if ur5 is not None:
            robots.append(str(ur5))
    results = _run_json([str(BENCH / "pinocchio_compare.py"), *robots])
    functions = list(results[0]["mapping"])
    lines = [
        head,
        "",
        "| function (Pinocchio's) | " + " | ".join(f"{r['robot']} ours / Pin. / ratio" for r in results) + " |",
    ]
    lines.append("|---|" + "---:|" * len(results))
    worst = float("inf")
    for f in functions:
        cells = []
        for r in results:
            ratio = r["ratio"].get(f, float("nan"))
            worst = min(worst, ratio)
            cells.append(f"{r['ours'][f]:.0f} / {r['pinocchio'][f]:.0f} / {ratio:.1f}×")
        lines.append(f"| {f} ({results[0]['mapping'][f]}) | " + " | ".join(cells) + " |")
    lines += [
        "",
        f"- smallest ratio {worst:.2f} (target: every function ≥ 2× faster than Pinocchio's: {_met(worst >= 2)}); "
        f"ours gcc {results[0]['cflags']}, Pinocchio {results[0]['pinocchio_version']} g++ {results[0]['cxxflags']}",
        "",
    ]
    return lines


def master(quick: bool) -> list[str]:
    (r,) = _run_json([str(BENCH / "cosim.py"), "--stop-time", "2" if quick else "10", "--repeat", "3"])
    return [
        "## Co-simulation master (`bench/cosim.py`, best of 3 runs)",
        "",
        "| system | FMUs | simulated s | µs per FMU step | master overhead µs | × real time | plain fmpy loop µs "
        "| speed-up |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
        f"| {r['system']} | {r['fmus']} | {r['stop_time']:g} | {r['us_per_fmu_step']:.2f} | "
        f"{r['master_overhead_us_per_fmu_step']:.2f} | {r['realtime_factor']:.1f} | "
        f"{r['fmpy_loop_us_per_fmu_step']:.2f} | "
        f"{r['speedup_vs_fmpy_loop']:.1f}× |",
        "",
        f"- targets ≤ 4 µs per FMU step ({_met(r['us_per_fmu_step'] <= 4)}), ≥ 20× real time "
        f"({_met(r['realtime_factor'] >= 20)}); the plain fmpy loop exchanges the same values (largest difference "
        f"{r['fmpy_loop_max_difference']:g})",
        "",
    ]


def sweeps(quick: bool) -> list[str]:
    args = [str(BENCH / "sweep.py"), "--runs", "6" if quick else "16", "--run-seconds", "0.3" if quick else "1.0"]
    if quick:
        args += ["--repeat", "1"]
    (r,) = _run_json(args)
    return [
        "## Sweeps (`bench/sweep.py`, Dask LocalCluster, one thread per worker; best of "
        f"{r['repeat']} interleaved rounds)",
        "",
        "| system | FMUs | run s (direct) | runs | runs/s, 1 worker | runs/s, 2 workers | parallel efficiency "
        "| machinery overhead per run | 2 workers busy | runs/s, 2 plain processes | machine's efficiency |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
        f"| {r['system']} | {r['fmus']} | {r['run_s']:.3f} | {r['runs']} | {r['runs_per_s_1_worker']:.3f} | "
        f"{r['runs_per_s_2_workers']:.3f} | {r['parallel_efficiency']:.1%} | {r['machinery_overhead_per_run']:.1%} | "
        f"{r['workers_busy_2']:.1%} | {r['plain_processes_runs_per_s']:.3f} | {r['machine_efficiency']:.1%} |",
        "",
        "- targets: parallel efficiency R_2 / (2 R_1) ≥ 80 % on 2 workers for runs of ≥ 1 s "
        f"({_met(r['parallel_efficiency'] >= 0.8)}), overhead of the sweep machinery ≤ 5 % of a 1 s run "
        f"({_met(r['machinery_overhead_per_run'] <= 0.05)})",
        "- machinery overhead: one sweep on one worker, its wall time over the time its tasks computed (the "
        "scheduler's task stream), minus 1: scheduling, transfers, result collection, Parquet; against separately "
        f"timed direct runs it reads {r['overhead_per_run']:.1%}, which includes this machine's drift between "
        f"measurements (per-round rates, 1 worker: {r['spread']['runs_per_s_1_worker']})",
        "- 2 workers busy: the share of the two workers' time spent computing; 2 plain processes: the same runs "
        "split between two plain Python processes (no Dask) — the machine's own efficiency for two CPU-bound "
        "processes, a ceiling no scheduler can pass",
        "",
    ]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "generated" / "bench.md"), help="Markdown file written")
    parser.add_argument("--quick", action="store_true", help="a short run that checks the suite works")
    parser.add_argument("--only", nargs="*", choices=("derive", "pinocchio", "cosim", "sweep"), help="some sections")
    args = parser.parse_args()
    sections = {"derive": derivation, "pinocchio": pinocchio, "cosim": master, "sweep": sweeps}
    chosen = args.only or list(sections)
    lines = ["# teleop-fmi benchmarks" + (" (quick run: not a measurement)" if args.quick else ""), "", *machine(), ""]
    for name in chosen:
        print(f"bench/suite.py: {name} ...", file=sys.stderr, flush=True)
        try:
            lines += sections[name](args.quick)
        except (RuntimeError, subprocess.SubprocessError) as exc:
            lines += [f"## {name}", "", f"failed: {exc}", ""]
            print(f"bench/suite.py: {name} failed: {exc}", file=sys.stderr)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.tmp")
    tmp.write_text("\n".join(lines), encoding="utf-8")
    os.replace(tmp, out)
    print("\n".join(lines))
    print(f"bench/suite.py: wrote {out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
