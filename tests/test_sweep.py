"""Design sweeps (cosim.sweep, cosim.sweep_cli): VALUES parsing, designs, sweeps on dask.distributed.

The sweeps run the shipped wave-variable scenario (d) with its FMUs built into a temporary tree; their metrics
are checked against runs of ``cosim.run`` with the parameters set by hand and the metrics computed here with
numpy.  One test starts a real ``dask scheduler`` and ``dask worker`` as separate processes on 127.0.0.1.
"""

from __future__ import annotations

import argparse
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, shipped_teleop_tree

pytest.importorskip("dask.distributed")
pytest.importorskip("pyarrow")

import cosim
from cosim import sweep as sw
from cosim import sweep_cli
from cosim.system import ComponentSpec, System

SYSTEMS = ROOT / "examples" / "systems"
STOP = 0.5  # s: short runs
WINDOW = 0.1  # s: the window of Eq. (67) given to the sweep
# channel.delay 0 is refused by the strict wave channel at initialisation (failed); a force-reflection gain
# C2 = 100 makes the loop unstable (diverged); C2 = 1 is the shipped scenario
DELAYS = (0.0, 0.02, 0.05)
GAINS = (1.0, 100.0)
PARAMS = ("channel.delay", "feedback.C2")


# ----------------------------------------------------------------------------------------------- VALUES, RANGE


@pytest.mark.parametrize(
    "text, expected",
    [
        ("1,2,5", [1.0, 2.0, 5.0]),
        ("3", [3.0]),
        (" -1.5 , 2e3 ", [-1.5, 2000.0]),
        ("0:0.1:0.3", [0.0, 0.1, 0.2, 0.3]),  # decimal steps: no 0.30000000000000004
        ("0:0.25:1", [0.0, 0.25, 0.5, 0.75, 1.0]),
        ("1:2:6", [1.0, 3.0, 5.0]),  # 6 is not on the grid
        ("5:-2:1", [5.0, 3.0, 1.0]),
        ("2:1:2", [2.0]),
        ("lin:0:1:5", [0.0, 0.25, 0.5, 0.75, 1.0]),
        ("lin:1:-1:3", [1.0, 0.0, -1.0]),
        ("log:1:1000:4", [1.0, 10.0, 100.0, 1000.0]),
        ("LOG:1e-3:1:4", [0.001, 0.01, 0.1, 1.0]),
    ],
)
def test_values_exact(text, expected):
    assert sw.parse_values(text) == expected


def test_values_ranges_with_many_steps():
    values = sw.parse_values("0.01:0.1:10")
    assert len(values) == 100  # 0.01 + 99 * 0.1 = 9.91; 10.01 would pass the stop
    assert values[0] == 0.01 and values[1] == 0.11 and values[-1] == 9.91 and values[50] == 5.01
    assert sw.parse_values("0:0.1:1") == [k / 10 for k in range(11)]
    log7 = sw.parse_values("log:1e-3:1:7")
    assert log7[0] == 0.001 and log7[-1] == 1.0 and len(log7) == 7
    np.testing.assert_allclose(log7, [10 ** (-3 + k / 2) for k in range(7)], rtol=1e-14)
    np.testing.assert_allclose(np.diff(np.log10(log7)), 0.5, rtol=1e-12)


@pytest.mark.parametrize(
    "text, part",
    [
        ("", "expected VALUES"),
        ("1,,2", "is not a number"),
        ("a,b", "'a' is not a number"),
        ("nan", "not finite"),
        ("1:0:2", "step"),
        ("2:1:1", "step"),
        ("1:2:3:4", "start:step:stop"),
        ("lin:0:1", "lin:a:b:n"),
        ("lin:0:1:1", "n >= 2"),
        ("log:0:1:3", "a > 0"),
        ("log:1:10:2.5", "whole number"),
        ("log:1:10:0", "whole number"),
        ("0:1e-9:1", "at most"),
    ],
)
def test_values_errors_are_one_line(text, part):
    with pytest.raises(ValueError) as info:
        sw.parse_values(text)
    message = str(info.value)
    assert "\n" not in message and "expected" in message and part in message
    assert repr(text.strip()) in message


def test_ranges_and_params():
    assert sw.parse_range("0.5:2") == (0.5, 2.0, False)
    assert sw.parse_range("log:1e-3:1") == (0.001, 1.0, True)
    for bad in ("1:1", "2:1", "log:0:1", "1", "1:2:3", "log:1"):
        with pytest.raises(ValueError, match="expected"):
            sw.parse_range(bad)
    assert sw.parse_param("channel.b+tracker.b=1,2") == ("channel.b+tracker.b", "1,2")
    assert sw.targets("channel.b+tracker.b") == ["channel.b", "tracker.b"]
    for bad in ("channel.b", "b=1", "channel.b=", "=1", "a.x+b=1"):
        with pytest.raises(ValueError, match=r"COMP\.NAME=VALUES"):
            sw.parse_param(bad)


# ------------------------------------------------------------------------------------------------------ designs


def test_grid_size_and_order():
    d = sw.grid({"a.x": "1,2,3", "b.y": [10.0, 20.0]})
    assert d.names == ("a.x", "b.y") and len(d) == 6
    expected = [(1, 10), (1, 20), (2, 10), (2, 20), (3, 10), (3, 20)]  # the last parameter varies fastest
    assert [tuple(r) for r in d.values.tolist()] == [(float(a), float(b)) for a, b in expected]
    table = d.table()
    assert list(table.columns) == ["run", "a.x", "b.y"] and table["run"].tolist() == list(range(6))
    assert len(sw.grid({"a.x": "1,2", "b.y": "1,2,3", "c.z": "lin:0:1:4"})) == 24
    with pytest.raises(ValueError, match="twice"):
        sw.grid({"a.x": "1", "a.x+b.y": "2"})


def _strata(values: np.ndarray, lo: float, hi: float, log: bool, n: int) -> np.ndarray:
    if log:
        values, lo, hi = np.log10(values), math.log10(lo), math.log10(hi)
    return np.floor((values - lo) / (hi - lo) * n).astype(int)


def test_latin_hypercube_stratification_and_seed():
    ranges = {"a.x": "0:1", "b.y": "-5:5", "c.z": "log:1e-3:10"}
    limits = [(0.0, 1.0, False), (-5.0, 5.0, False), (1e-3, 10.0, True)]
    for n in (1, 7, 50):
        d = sw.lhs_design(ranges, n, seed=11)
        assert d.values.shape == (n, 3) and d.kind == "lhs"
        for j, (lo, hi, log) in enumerate(limits):
            column = d.values[:, j]
            assert ((column >= lo) & (column <= hi)).all()
            assert sorted(_strata(column, lo, hi, log, n).tolist()) == list(range(n))  # one sample per stratum
    a, b, c = (sw.lhs_design(ranges, 20, seed=s).values for s in (3, 3, 4))
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    # the pairing of strata is random: not the same permutation for every parameter
    assert not np.array_equal(_strata(a[:, 0], 0, 1, False, 20), _strata(a[:, 1], -5, 5, False, 20))


def test_random_design_by_seed():
    ranges = {"a.x": "2:3", "b.y": "log:1:100"}
    a, b, c = (sw.random_design(ranges, 200, seed=s).values for s in (1, 1, 2))
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert ((a[:, 0] >= 2) & (a[:, 0] < 3)).all() and ((a[:, 1] >= 1) & (a[:, 1] < 100)).all()
    assert np.median(np.log10(a[:, 1])) == pytest.approx(1.0, abs=0.2)  # log-uniform: median near 10
    u = np.random.default_rng(1).random((200, 2))  # numpy's Generator, as documented
    np.testing.assert_allclose(a[:, 0], 2 + u[:, 0], rtol=1e-15)
    d = sw.make_design(["a.x=0:1", "b.y=log:1:10"], "lhs", 5, 9)
    assert len(d) == 5 and d.seed == 9
    for args in ((["a.x=1,2"], "grid", 3), (["a.x=0:1"], "lhs", None), (["a.x=0:1"], "sobol", 3)):
        with pytest.raises(ValueError, match="expected"):
            sw.make_design(*args)


def test_linked_parameters_set_every_target():
    spec = ComponentSpec("a", Path("a.fmu"), {"x": 1.0, "k": 2.0})
    system = System("s", {"a": spec, "b": ComponentSpec("b", Path("b.fmu"), {})}, (), 0.1, 1.0)
    new = sw.with_parameters(system, ["a.x+b.y", "a.k"], [5.0, 7.0])
    assert new.components["a"].parameters == {"x": 5.0, "k": 7.0}
    assert new.components["b"].parameters == {"y": 5.0}
    assert system.components["a"].parameters == {"x": 1.0, "k": 2.0}  # a new System


# ---------------------------------------------------------------------------------------- sweeps on real FMUs


@pytest.fixture(scope="module")
def wave_system(tmp_path_factory) -> System:
    """The shipped scenario (d) wave-variable system, its FMI 2 FMUs built into a temporary tree, STOP s."""
    if shutil.which("gcc") is None:
        pytest.skip("needs gcc")
    systems = shipped_teleop_tree(tmp_path_factory.mktemp("sweep_tree"), "teleop_d_wave.yaml")
    return replace(cosim.load_system(systems / "teleop_d_wave.yaml"), stop_time=STOP)


@pytest.fixture(scope="module")
def cluster_address():
    """A LocalCluster (2 single-threaded worker processes) shared by the sweeps that pass ``scheduler=``."""
    from dask.distributed import LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    try:
        yield cluster.scheduler_address
    finally:
        cluster.close()


@pytest.fixture(scope="module")
def first_sweep(wave_system, tmp_path_factory):
    """The 3 x 2 grid swept on the default LocalCluster (2 workers), written to a folder: (table, folder)."""
    out = tmp_path_factory.mktemp("sweep") / "first"
    design = sw.grid({PARAMS[0]: list(DELAYS), PARAMS[1]: list(GAINS)})
    table = sw.sweep(wave_system, design, workers=2, batch=2, out=out, csv=True, window=WINDOW, progress=False)
    return table, out


def _direct(system: System, delay: float, gain: float) -> cosim.Result:
    """cosim.run with the two parameters set by hand (no cosim.sweep code)."""
    comps = dict(system.components)
    comps["channel"] = replace(comps["channel"], parameters={**comps["channel"].parameters, "delay": delay})
    comps["feedback"] = replace(comps["feedback"], parameters={**comps["feedback"].parameters, "C2": gain})
    return cosim.run(replace(system, components=comps))


def test_sweep_metrics_equal_direct_runs(first_sweep, wave_system):
    table, out = first_sweep
    assert list(table.columns) == ["run", *PARAMS, *sw.metric_names(wave_system), "status", "error"]
    assert table["run"].tolist() == list(range(6))
    assert [tuple(r) for r in table[list(PARAMS)].to_numpy().tolist()] == [(d, g) for d in DELAYS for g in GAINS]
    assert table["status"].tolist() == ["failed", "failed", "ok", "diverged", "ok", "diverged"]
    ok = table[table["status"] == "ok"]
    assert len(ok) == 2
    h = wave_system.step
    for _, row in ok.iterrows():
        r = _direct(wave_system, row["channel.delay"], row["feedback.C2"])
        dF = r["operator.F_h"] - r["environment.F_e"]
        dx = r["slave.x_s"] - r["master.x_m"]
        dv = r["slave.v_s"] - r["master.v_m"]
        assert row["max_force_error"] == np.abs(dF).max()
        assert row["final_force_error"] == abs(dF[-1])
        assert row["max_position_error"] == np.abs(dx).max()
        assert row["final_position_error"] == abs(dx[-1])
        assert row["max_velocity_error"] == np.abs(dv).max()
        n = round(WINDOW / h)  # samples per window; windows [k n, (k + 1) n], Eq. (67) by the trapezoidal rule
        ms = [np.sum((dv[k * n : (k + 1) * n] ** 2 + dv[k * n + 1 : (k + 1) * n + 1] ** 2) / 2) * h / WINDOW
              for k in range(round(STOP / WINDOW))]  # fmt: skip
        assert row["ms_velocity_error_max"] == pytest.approx(max(ms), rel=1e-12)
        assert row["ms_velocity_error_last"] == pytest.approx(ms[-1], rel=1e-12)
        first, last = np.abs(dv[:n]).max(), np.abs(dv[-n:]).max()  # t < window, t > T - window
        assert row["velocity_error_ratio"] == pytest.approx(last / first, rel=1e-12)
        assert row["max_abs_value"] == np.abs(r.values).max()
        assert row["error"] == ""
    for _, row in table[table["status"] == "diverged"].iterrows():
        assert "diverged" in row["error"] and "\n" not in row["error"]
        with pytest.raises(cosim.CosimError, match="diverged"):  # at the master's own limit too
            _direct(wave_system, row["channel.delay"], row["feedback.C2"])
        assert math.isnan(row["max_force_error"])
    for _, row in table[table["status"] == "failed"].iterrows():
        assert "channel" in row["error"] and "initialisation failed" in row["error"]
    assert (out / "results.parquet").is_file() and (out / "results.csv").is_file()
    assert len(list((out / "parts").glob("part-*.parquet"))) == 3  # 6 runs, 2 per batch


def test_rerun_gives_identical_bytes(first_sweep, wave_system, cluster_address, tmp_path):
    table, out = first_sweep
    design = sw.grid({PARAMS[0]: list(DELAYS), PARAMS[1]: list(GAINS)})
    again = sw.sweep(
        wave_system, design, scheduler=cluster_address, batch=1, out=tmp_path, csv=True, window=WINDOW, progress=False
    )  # other batches, another cluster: the same table
    assert again.equals(table)
    for name in ("results.parquet", "results.csv", "design.parquet", "sweep.json"):
        assert (tmp_path / name).read_bytes() == (out / name).read_bytes(), name
    assert sw.read_parquet(out / "results.parquet").equals(table)


def test_resume_runs_only_what_is_missing(first_sweep, wave_system, cluster_address, tmp_path):
    table, out = first_sweep
    work = tmp_path / "resumed"
    shutil.copytree(out, work)
    (work / "results.parquet").unlink()
    parts = sorted((work / "parts").glob("part-*.parquet"))
    removed, kept = parts[1:], parts[:1]
    done = set(sw.read_parquet(kept[0])["run"])
    stamps = {p.name: (p.stat().st_ino, p.stat().st_mtime_ns) for p in kept}
    for p in removed:
        p.unlink()
    design = sw.grid({PARAMS[0]: list(DELAYS), PARAMS[1]: list(GAINS)})
    resumed = sw.sweep(
        wave_system, design, scheduler=cluster_address, batch=4, out=work, csv=True, window=WINDOW, progress=False
    )
    assert resumed.equals(table)
    assert (work / "results.parquet").read_bytes() == (out / "results.parquet").read_bytes()
    assert {p.name: (p.stat().st_ino, p.stat().st_mtime_ns) for p in kept} == stamps  # not run again
    new = sorted(set((work / "parts").glob("part-*.parquet")) - set(kept))
    assert len(new) == 1  # the 4 missing runs, one batch of 4
    assert sorted(sw.read_parquet(new[0])["run"]) == sorted(set(range(6)) - done)
    # another design in the same folder is refused, not mixed in
    with pytest.raises(ValueError, match="another"):
        sw.sweep(wave_system, sw.grid({PARAMS[0]: [0.02]}), scheduler=cluster_address, out=work, progress=False)


def test_plots(first_sweep, tmp_path):
    import pandas as pd

    table, _ = first_sweep
    png = sw.plot_sweep(table, "max_position_error", tmp_path / "heat.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    line = pd.DataFrame(
        {"run": range(4), "a.x": [1e-3, 1e-2, 1e-1, 1.0], "m": [1.0, 2.0, 3.0, math.nan],
         "status": ["ok", "ok", "ok", "diverged"], "error": ["", "", "", "x diverged"]}
    )  # fmt: skip
    assert sw.log_spaced(line["a.x"]) and not sw.log_spaced([1.0, 2.0, 3.0])
    assert sw.plot_sweep(line, "m", tmp_path / "line.png").stat().st_size > 1000
    with pytest.raises(ValueError, match="expected"):
        sw.plot_sweep(line, "nope", tmp_path / "x.png")


# ------------------------------------------------------------------------------------------------ command line


def _cli(argv: list[str]) -> int:
    """``cosim sweep`` as the lead will wire it: a parser with the subcommand of :func:`sweep_cli.add_parser`."""
    parser = argparse.ArgumentParser(prog="cosim")
    sweep_cli.add_parser(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    return sweep_cli.main(args)


@pytest.mark.parametrize(
    "extra, part",
    [
        (["--param", "channel.delay=1:0:2"], "step"),
        (["--param", "nosuch.delay=1"], "COMP one of"),
        (["--param", "channel.nosuch=1"], "parameter or input of the FMU of channel"),
        (["--param", "channel.delay=1", "--plot", "nosuch"], "--plot nosuch"),
        (["--param", "channel.delay=0.02:0.05", "--design", "lhs"], "number of samples"),
        (["--param", "channel.delay=0.02", "--stop-time", "0.0005"], "whole number of macro steps"),
        (["--param", "channel.delay=0.02", "--workers", "0"], "--workers"),
        (["--param", "channel.delay=0.02", "--metric", "final_V"], "--metric final_V"),
        ([], "--param"),
    ],
)
def test_cli_bad_input_is_one_line_and_exit_2(wave_system, extra, part, capsys, tmp_path):
    code = _cli(["sweep", wave_system.source, "--out", str(tmp_path / "o"), *extra])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("cosim sweep: error: ") and err.count("\n") == 1 and part in err


def test_cli_latin_hypercube_twice_identical(wave_system, cluster_address, tmp_path, capsys):
    argv = ["sweep", wave_system.source, "--param", "channel.delay=0.02:0.05", "--param", "tracker.Kp=log:100:1000"]
    argv += ["--samples", "3", "--seed", "7", "--scheduler", cluster_address, "--stop-time", "0.2", "--quiet"]
    argv += ["--metric", "max_position_error", "--plot", "max_position_error", "--csv"]
    for k in (1, 2):
        assert _cli([*argv, "--out", str(tmp_path / f"o{k}")]) == 0
    assert "3 runs (3 ok, 0 diverged, 0 failed)" in capsys.readouterr().out
    for name in ("results.parquet", "results.csv", "max_position_error.png"):
        assert (tmp_path / "o1" / name).read_bytes() == (tmp_path / "o2" / name).read_bytes(), name
    table = sw.read_parquet(tmp_path / "o1" / "results.parquet")
    assert list(table.columns) == ["run", "channel.delay", "tracker.Kp", "max_position_error", "status", "error"]
    assert sorted(np.floor((table["channel.delay"] - 0.02) / 0.03 * 3).astype(int)) == [0, 1, 2]


def test_shipped_sweep_files_are_valid():
    for path in sorted((ROOT / "examples" / "sweeps").glob("*.yaml")):
        spec = sw.load_spec(path)
        assert sw.is_spec(path) and spec.system.is_file(), path
        assert (
            len(sw.make_design(list(spec.params), spec.design, spec.samples, spec.seed)) <= 40
        )  # shipped examples stay small: seconds on 2 workers
        assert set(spec.plot) <= set(spec.metrics or sw.METRICS)
    assert not sw.is_spec(SYSTEMS / "teleop_d_wave.yaml")


# ---------------------------------------------------------------------------- a real scheduler and worker


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=5)


def test_against_a_real_scheduler_and_worker(first_sweep, wave_system, tmp_path):
    """`dask scheduler` and `dask worker` started as separate processes on 127.0.0.1, stopped at the end."""
    from dask.distributed import Client

    dask_cli = shutil.which("dask") or (
        str(Path(sys.executable).parent / "dask") if (Path(sys.executable).parent / "dask").exists() else None
    )
    if dask_cli is None:
        pytest.skip("the `dask` command (dask[distributed]) is not installed")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    info = tmp_path / "scheduler.json"
    common = {"cwd": tmp_path, "env": env, "stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    scheduler = subprocess.Popen(
        [dask_cli, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard", "--scheduler-file", str(info)],
        **common,
    )
    worker = None
    try:
        deadline = time.monotonic() + 30
        while not info.exists() and time.monotonic() < deadline and scheduler.poll() is None:
            time.sleep(0.1)
        assert info.exists(), "the scheduler did not start within 30 s"
        import json

        address = json.loads(info.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        worker = subprocess.Popen(
            [dask_cli, "worker", address, "--nworkers", "1", "--nthreads", "1", "--host", "127.0.0.1",
             "--no-dashboard"],
            **common,
        )  # fmt: skip
        with Client(address, timeout=30) as client:
            client.wait_for_workers(1, timeout=30)
        design = sw.grid({PARAMS[0]: [0.02, 0.05], PARAMS[1]: [1.0]})
        table = sw.sweep(wave_system, design, scheduler=address, out=tmp_path / "out", window=WINDOW, progress=False)
        expected, _ = first_sweep
        ok = expected[expected["status"] == "ok"].reset_index(drop=True)
        assert table.drop(columns="run").equals(ok.drop(columns="run"))
    finally:
        for proc in (worker, scheduler):
            if proc is not None:
                _stop(proc)


def test_a_worker_unpacks_each_fmu_once_and_runs_alike(wave_system, monkeypatch):
    """run_batch (a worker's task) unpacks each FMU file once for all its runs (cosim.sweep.unpack_once through
    cosim.run's ``unpack``), and its rows equal those of runs that unpack every time."""
    import cosim.master as master

    calls: list[str] = []
    real = master.unpack_fmu

    def counting(spec, where):
        calls.append(str(spec.fmu))
        return real(spec, where)

    monkeypatch.setattr(master, "unpack_fmu", counting)
    monkeypatch.setattr(sw, "_UNPACKED", {})
    first, second = [d for d in DELAYS if d > 0][:2]
    runs = [(0, (first, GAINS[0])), (1, (second, GAINS[0])), (2, (first, GAINS[0]))]  # three runs that start
    settings = {"reuse_instances": False, "window": WINDOW}  # instances made anew: the unpacking is what's counted
    reused = sw.run_batch(wave_system, PARAMS, runs, {**settings, "reuse_extraction": True})
    fmus = {str(c.fmu) for c in wave_system.components.values()}
    assert sorted(calls) == sorted(fmus)  # once per FMU file, not per instance and run
    calls.clear()
    fresh = sw.run_batch(wave_system, PARAMS, runs, {**settings, "reuse_extraction": False})
    assert len(calls) == len(runs) * len(wave_system.components)
    assert reused == fresh and reused[0] == {**reused[2], "run": 0}


def test_a_worker_reuses_its_instances_and_runs_alike(wave_system, monkeypatch):
    """run_batch with reuse_instances (the default) makes each component's instance once per worker process and
    resets it between runs (cosim.sweep.instance_pool); its rows equal those of fresh instances."""
    from cosim.master import InstancePool

    pool = InstancePool()
    monkeypatch.setattr(sw, "_POOL", [pool])
    first, second = [d for d in DELAYS if d > 0][:2]
    runs = [(0, (first, GAINS[0])), (1, (second, GAINS[0])), (2, (first, GAINS[0]))]
    try:
        reused = sw.run_batch(wave_system, PARAMS, runs, {"window": WINDOW})
        n = len(wave_system.components)
        assert (pool.created, pool.reused, len(pool)) == (n, 2 * n, n)
    finally:
        pool.close()
    fresh = sw.run_batch(wave_system, PARAMS, runs, {"reuse_instances": False, "window": WINDOW})
    assert reused == fresh and reused[0] == {**reused[2], "run": 0} and reused[0] != {**reused[1], "run": 0}


def test_default_batch_balances_long_runs_and_amortises_short_ones(wave_system):
    """About four tasks per worker, at most 16 runs per task; runs estimated at a second or more go one per task
    (the tail leaves a worker idle for one run at most), short ones fill a task to about TASK_SECONDS."""
    assert sw.default_batch(16, 2) == 2
    assert sw.default_batch(16, 2, 1.0) == 1
    assert sw.default_batch(1000, 2, 0.01) == 16  # 50 runs would make 0.5 s: the cap of 16 holds
    assert sw.default_batch(1000, 2, 0.1) == 5
    assert sw.default_batch(3, 4, 0.001) == 1
    # 7 FMUs stepping every 1 ms for STOP s at about 2 us per FMU step
    n = len(wave_system.components)
    assert n == 7
    assert sw.estimated_run_seconds(wave_system) == pytest.approx(n * (STOP / 0.001) * sw.SECONDS_PER_FMU_STEP)


def test_a_client_of_the_caller_is_used_and_left_open(first_sweep, wave_system, cluster_address):
    """With a Client of this process connected to the scheduler (a notebook's), the sweep runs through it (a
    second Client in the process got its results late) and leaves it open; the table is the same."""
    from dask.distributed import Client

    table, _ = first_sweep
    with Client(cluster_address) as mine:
        design = sw.grid({PARAMS[0]: list(DELAYS), PARAMS[1]: list(GAINS)})
        again = sw.sweep(wave_system, design, scheduler=cluster_address, window=WINDOW, progress=False)
        assert mine.status == "running"
        assert mine.submit(sum, [1, 2]).result() == 3  # still usable
    assert again.equals(table)
