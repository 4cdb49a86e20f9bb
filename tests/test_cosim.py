"""The co-simulation master: agreement with a hand-written loop, ordering, loops, multi-rate, files, errors."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest
import yaml
from conftest import EXAMPLES

import cosim
import modelgen
from modelgen.fmu.build import build_fmu
from modelgen.fmu.controllers import controller_component
from modelgen.fmu.plant import plant_component
from modelgen.fmu.robot_models import RobotModels
from modelgen.fmu.trajectory import trajectory_component

SINE = {
    "amplitude[1]": 0.5,
    "amplitude[2]": 0.3,
    "omega[1]": 1.0,
    "omega[2]": 2.0,
    "phase[1]": 0.0,
    "phase[2]": 0.0,
    "offset[1]": 0.0,
    "offset[2]": 0.0,
}


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    out = tmp_path_factory.mktemp("cosim_fmus")
    robot = modelgen.load_robot(EXAMPLES / "planar2.yaml")
    models = RobotModels.derive(robot)
    return {
        "plant": build_fmu(plant_component(models), 2, out / "plant.fmu"),
        "plant3": build_fmu(plant_component(models), 3, out / "plant3.fmu"),
        "slotine_li": build_fmu(controller_component(models, "slotine_li"), 2, out / "sl.fmu"),
        "pd": build_fmu(controller_component(models, "pd"), 2, out / "pd.fmu"),
        "sine": build_fmu(trajectory_component("sine", 2), 2, out / "sine.fmu"),
    }


def loop_system(fmus, tmp_path, **overrides) -> cosim.System:
    conns = []
    for i in (1, 2):
        conns += [[f"trajectory.{s}[{i}]", f"controller.{s}[{i}]"] for s in ("q_d", "qd_d", "qdd_d")]
        conns += [
            [f"plant.q[{i}]", f"controller.q[{i}]"],
            [f"plant.qd[{i}]", f"controller.qd[{i}]"],
            [f"controller.tau[{i}]", f"plant.tau[{i}]"],
        ]
    doc = {
        "name": "loop",
        "step": 1e-3,
        "stop_time": 1.0,
        "components": {
            "controller": {"fmu": str(fmus["slotine_li"])},
            "trajectory": {"fmu": str(fmus["sine"]), "parameters": SINE},
            "plant": {"fmu": str(fmus[overrides.pop("plant", "plant")]), "parameters": {"q0[1]": 0.2, "q0[2]": -0.1}},
        },
        "connections": conns,
        **overrides,
    }
    path = tmp_path / "system.yaml"
    path.write_text(yaml.safe_dump(doc))
    return cosim.load_system(path)


def test_gauss_seidel_equals_the_hand_written_loop(fmus, tmp_path):
    """Same FMUs, same ordering (plant → controller → plant): identical numbers."""
    from test_controller_fmus import closed_loop

    system = loop_system(fmus, tmp_path)
    # component order in the file is controller first: the dependency graph must still put it after the plant
    result = cosim.run(system)
    ref = closed_loop(fmus["plant"], fmus["slotine_li"], T=1.0)
    np.testing.assert_allclose(result["controller.tau[1]"], ref["tau"][:, 0], rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(result["plant.q[2]"] - result["trajectory.q_d[2]"], ref["e"][:, 1], atol=1e-13)


def test_fmi3_plant_in_the_same_loop_gives_the_same_result(fmus, tmp_path):
    a = cosim.run(loop_system(fmus, tmp_path))
    b = cosim.run(loop_system(fmus, tmp_path, plant="plant3"))
    np.testing.assert_allclose(a.values, b.values, rtol=0, atol=0)


def test_jacobi_lags_one_step_and_converges_with_the_step(fmus, tmp_path):
    errors = []
    for h in (2e-3, 1e-3):
        gs = cosim.run(loop_system(fmus, tmp_path, step=h))
        ja = cosim.run(loop_system(fmus, tmp_path, step=h, algorithm="jacobi"))
        errors.append(np.abs(gs["plant.q[1]"] - ja["plant.q[1]"]).max())
    assert errors[0] > 0
    assert 1.5 < errors[0] / errors[1] < 3.0, errors  # about first order in h (measured 2.5)


def test_multirate_controller(fmus, tmp_path):
    system = loop_system(fmus, tmp_path)
    slow = cosim.System(
        **{
            **system.__dict__,
            "components": {
                **system.components,
                "controller": cosim.ComponentSpec("controller", fmus["slotine_li"], {}, 2),
            },
        }
    )
    result = cosim.run(slow)
    steps = result.macro_steps
    assert result.fmu_steps == 2 * steps + steps // 2
    tau = result["controller.tau[1]"]
    assert np.all(tau[0:-1:2] == tau[1::2])  # sampled at 2h: held over two macro steps
    assert not np.all(tau[1:-1:2] == tau[2::2])


def test_algebraic_loop_is_refused_and_named(fmus, tmp_path):
    doc = {
        "name": "bad",
        "step": 1e-3,
        "stop_time": 0.01,
        "components": {"a": {"fmu": str(fmus["pd"])}, "b": {"fmu": str(fmus["pd"])}},
        "connections": [["a.tau[1]", "b.q[1]"], ["b.tau[1]", "a.q[1]"]],
    }
    path = tmp_path / "loop.yaml"
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(cosim.CosimError, match=r"algebraic loop .*a -> b -> a|algebraic loop .*b -> a -> b"):
        cosim.run(cosim.load_system(path))
    # iterated instead.  With q̇ = 0: tau_a = Kp (qd_a − tau_b), tau_b = Kp (qd_b − tau_a), so the fixed point is
    # tau_a = Kp (qd_a − Kp qd_b) / (1 − Kp²), tau_b = Kp (qd_b − Kp qd_a) / (1 − Kp²) (off zero: q_d ≠ 0).
    qd_a, qd_b = 0.3, -0.2

    def solved(kp: float, solver: str):
        doc["components"] = {
            "a": {"fmu": str(fmus["pd"]), "parameters": {"Kp[1]": kp, "q_d[1]": qd_a}},
            "b": {"fmu": str(fmus["pd"]), "parameters": {"Kp[1]": kp, "q_d[1]": qd_b}},
        }
        doc.update(loop_iterations=50, algorithm="jacobi", loop_solver=solver)
        path.write_text(yaml.safe_dump(doc))
        return cosim.run(cosim.load_system(path))

    for kp, solver, tol in ((0.5, "fixed-point", 1e-9), (100.0, "newton", 1e-9)):
        # fixed-point sweeps contract with the loop gain Kp² = 0.25 (residual <= 1e-10: error <= 1.4e-10); Newton
        # solves the linear loop whatever its gain (Kp² = 1e4)
        result = solved(kp, solver)
        want_a = kp * (qd_a - kp * qd_b) / (1 - kp**2)
        want_b = kp * (qd_b - kp * qd_a) / (1 - kp**2)
        assert abs(want_a) > 0.1 and abs(want_b) > 0.1
        np.testing.assert_allclose(result["a.tau[1]"], want_a, rtol=0, atol=tol)
        np.testing.assert_allclose(result["b.tau[1]"], want_b, rtol=0, atol=tol)
    with pytest.raises(cosim.CosimError, match="not converged"):  # sweeps diverge when the loop gain is 1e4
        solved(100.0, "fixed-point")


def test_cli_writes_csv_and_npz_with_units(fmus, tmp_path):
    """Plain CSV column names (units in <system>.units.json and the npz) that fmpy reads as they are; --set
    changes a start value and a parameter (q0[1] = 0.35 shows in the first row of plant.q[1]; the plant's h1_gain
    off its default 0 changes the run), --record adds an output, --set-file works like --set."""
    from fmpy.util import read_csv

    loop_system(fmus, tmp_path)

    def cli(*extra: str) -> subprocess.CompletedProcess:
        cmd = [sys.executable, "-m", "cosim", "run", str(tmp_path / "system.yaml"), "--stop-time", "0.05", "--quiet"]
        return subprocess.run([*cmd, *extra], capture_output=True, text=True)

    out = cli("--out", str(tmp_path / "out"))
    assert out.returncode == 0, out.stderr
    assert "us per FMU step" in out.stdout
    header = (tmp_path / "out" / "loop.csv").read_text().splitlines()[0]
    assert (
        header.startswith("time,")
        and "plant.q[1]," in header
        and "[" not in header.replace("[1]", "").replace("[2]", "")
    )
    units = json.loads((tmp_path / "out" / "loop.units.json").read_text())
    assert units["time"] == "s" and units["plant.q[1]"] == "rad" and units["controller.tau[1]"] == "N.m"
    table = read_csv(str(tmp_path / "out" / "loop.csv"))
    assert table["time"][0] == 0.0 and table["plant.q[1]"][0] == 0.2
    assert cosim.load_result(tmp_path / "out" / "loop.csv").units[table.dtype.names.index("plant.q[1]") - 1] == "rad"
    data = np.load(tmp_path / "out" / "loop.npz")
    assert data["values"].shape == (51, len(data["names"]))
    base = read_csv(str(tmp_path / "out" / "loop.csv"))
    (tmp_path / "set.yaml").write_text("plant.h1_gain: 0.5\n")
    out = cli(
        "--out",
        str(tmp_path / "set"),
        "--set",
        "plant.q0[1]=0.35",
        "--set-file",
        str(tmp_path / "set.yaml"),
        "--record",
        "controller.V",
    )
    assert out.returncode == 0, out.stderr
    changed = read_csv(str(tmp_path / "set" / "loop.csv"))
    assert changed["plant.q[1]"][0] == 0.35 and "controller.V" in changed.dtype.names
    assert not np.allclose(changed["plant.q[2]"][1:], base["plant.q[2]"][1:], rtol=0, atol=1e-9)
    for bad, code, text in (
        (["--set", "plant.q0[1]=x"], 2, "--set plant.q0[1]=x: expected a finite number"),
        (["--set", "nobody.q=1"], 2, "--set nobody.q=1: expected COMP.NAME=VALUE with COMP one of"),
        (["--set", "plant.nope=1"], 2, "--set plant.nope=1: expected a parameter or input of the FMU"),
        (["--stop-time", "0.0105"], 2, "--stop-time: expected a stop time that is a whole number of macro steps"),
    ):
        out = cli("--out", str(tmp_path / "bad"), *bad)
        assert out.returncode == code and text in out.stderr and out.stderr.count("\n") == 1, out.stderr


@pytest.mark.parametrize(
    "change,field",
    [
        ({"step": -1}, "step"),
        ({"algorithm": "newton"}, "algorithm"),
        ({"connections": [["plant.q[1]", "nobody.q[1]"]]}, "connections[0]"),
        ({"components": {"plant": {"fmu": "missing.fmu"}}}, "components.plant.fmu"),
        ({"connections": [["plant.q[1]", "plant.tau[1]"], ["plant.q[2]", "plant.tau[1]"]]}, "connections"),
    ],
)
def test_bad_system_files_give_one_line_errors(fmus, tmp_path, change, field):
    loop_system(fmus, tmp_path)
    doc = yaml.safe_load((tmp_path / "system.yaml").read_text())
    doc.update(change)
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(doc))
    out = subprocess.run(
        [sys.executable, "-m", "cosim", "run", str(bad), "--quiet"], capture_output=True, text=True, cwd=tmp_path
    )
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and field in lines[0] and "bad.yaml" in lines[0] and "Traceback" not in out.stderr


def test_ssp_round_trip_runs_identically(fmus, tmp_path):
    from cosim.ssp import read_ssd, write_ssd

    system = loop_system(fmus, tmp_path)
    ssd = write_ssd(system, tmp_path / "ssp" / "loop.ssd")
    text = ssd.read_text()
    assert "http://ssp-standard.org/SSP1/SystemStructureDescription" in text and 'source="../' in text
    again = read_ssd(ssd)
    assert again.connections == system.connections and again.step == system.step
    assert {k: v.parameters for k, v in again.components.items()} == {
        k: v.parameters for k, v in system.components.items()
    }
    np.testing.assert_array_equal(cosim.run(again).values, cosim.run(system).values)


def _channel_system(tmp_path, fmu, step, parameters) -> cosim.System:
    doc = {
        "name": "chan",
        "step": step,
        "stop_time": 0.1,
        "components": {"channel": {"fmu": str(fmu), "parameters": parameters}},
        "connections": [],
    }
    path = tmp_path / "chan.yaml"
    path.write_text(yaml.safe_dump(doc))
    return cosim.load_system(path)


def test_fmu_errors_stop_the_run_with_the_fmus_log(tmp_path):
    """An FMU that fails during a step or at initialisation stops the run; the error names the component and
    time and carries the FMU's own log message (FMI 2 through fmpy's logger proxy, FMI 3 directly)."""
    from modelgen.fmu.channel import channel_component

    for version in (2, 3):
        fmu = build_fmu(channel_component(delay_min_positive=True), version, tmp_path / f"strict{version}.fmu")
        # initialisation passes (delay 2 ms >= min_step 1 ms), the first 5 ms step exceeds the delay
        with pytest.raises(cosim.CosimError) as err:
            cosim.run(_channel_system(tmp_path, fmu, 5e-3, {"delay": 2e-3, "min_step": 1e-3}))
        msg = str(err.value)
        assert msg.startswith("channel: ") and "at t = 0" in msg, msg
        assert "the communication step exceeds the minimum delay" in msg, msg
        assert "step = 0.005, minimum delay = 0.002" in msg, msg
        # a bad parameter fails at initialisation, with the FMU's reason
        with pytest.raises(cosim.CosimError) as err:
            cosim.run(_channel_system(tmp_path, fmu, 1e-3, {"delay": 1e-3, "min_step": -1.0}))
        msg = str(err.value)
        assert "initialisation failed" in msg and "min_step must be positive (min_step = -1)" in msg, msg


def test_connections_join_outputs_to_inputs_and_loops_must_converge(fmus, tmp_path):
    doc = {
        "name": "bad",
        "step": 1e-3,
        "stop_time": 0.01,
        "components": {"a": {"fmu": str(fmus["pd"])}, "b": {"fmu": str(fmus["pd"])}},
        "connections": [["a.Kp[1]", "b.q[1]"]],
    }
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(cosim.CosimError, match=r"a\.Kp\[1\] is a parameter, expected an output"):
        cosim.run(cosim.load_system(path))
    doc["connections"] = [["a.tau[1]", "b.tau[1]"]]
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(cosim.CosimError, match=r"b\.tau\[1\] is a output, expected an input"):
        cosim.run(cosim.load_system(path))
    # a.tau = Kp (q_d - b.tau), b.tau = -Kp a.tau: the fixed-point sweep's gain is Kp^2 = 1e4, it diverges and must
    # not pass silently
    doc["connections"] = [["a.tau[1]", "b.q[1]"], ["b.tau[1]", "a.q[1]"]]
    doc.update(loop_iterations=30, loop_solver="fixed-point")
    doc["components"]["a"]["parameters"] = {"q_d[1]": 0.1}
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(cosim.CosimError, match=r"algebraic loop not converged at t = 0: .* after 30 fixed-point"):
        cosim.run(cosim.load_system(path))
    # Newton solves the same linear loop whatever its gain: a.tau = Kp q_d / (1 - Kp^2), b.tau = -Kp a.tau
    for algorithm in ("gauss-seidel", "jacobi"):
        doc.update(loop_solver="newton", algorithm=algorithm, loop_iterations=5)
        path.write_text(yaml.safe_dump(doc))
        r = cosim.run(cosim.load_system(path))
        np.testing.assert_allclose(r["a.tau[1]"], 100 * 0.1 / (1 - 100**2), rtol=0, atol=1e-10)  # loop_tolerance
        # the loop gain (100 each way) magnifies the residual tolerance: 100 x 1e-10 on a.tau, again on b.tau
        np.testing.assert_allclose(r["b.tau[1]"], -100 * r["a.tau[1]"], rtol=0, atol=1e-6)
    # with small gains the fixed-point sweep is a contraction (gain 0.25): a.tau = 0.05 / 0.75
    for comp in ("a", "b"):
        doc["components"][comp]["parameters"] = {"Kp[1]": 0.5, "Kd[1]": 0.0, **({"q_d[1]": 0.1} if comp == "a" else {})}
    doc.update(loop_iterations=100, loop_solver="fixed-point")
    path.write_text(yaml.safe_dump(doc))
    r = cosim.run(cosim.load_system(path))
    np.testing.assert_allclose(r["a.tau[1]"], 0.05 / 0.75, rtol=1e-8)


def test_fmpy_default_logging_still_works_after_a_run(fmus, tmp_path):
    """fmpy's C logger proxy keeps the Python logger in one global slot shared by all FMI 2 instances; a run must
    leave a logger there that outlives it (regression: a freed per-run callback crashed the next FMU that logged).
    In a fresh process: run a system, collect garbage, then let an FMU on fmpy's default callbacks log an error."""
    system = loop_system(fmus, tmp_path, stop_time=0.01)
    script = f"""
import gc
import fmpy
from fmpy.fmi2 import FMU2Slave
import cosim
cosim.run(cosim.load_system({str(tmp_path / "system.yaml")!r}))
gc.collect()
path = {str(fmus["plant"])!r}
md = fmpy.read_model_description(path)
fmu = FMU2Slave(guid=md.guid, unzipDirectory=fmpy.extract(path), modelIdentifier=md.coSimulation.modelIdentifier,
                instanceName="plant")
fmu.instantiate()
fmu.setupExperiment(startTime=0.0)
fmu.enterInitializationMode()
fmu.exitInitializationMode()
vr = next(v.valueReference for v in md.modelVariables if v.name == "tau[1]")
try:
    fmu.setReal([vr], [float("nan")])
except Exception as exc:
    print("refused:", exc)
"""
    assert system.stop_time == 0.01
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    assert "[ERROR]" in out.stdout and "refused:" in out.stdout, out.stdout


def test_two_loops_in_series_through_a_feedthrough_component(fmus, tmp_path):
    """Loop {a, b} -> m -> loop {c, d} (PD FMUs, tau = Kp (q_d - q)): each loop is solved in topological order
    and m passes the solved value on, so the second loop sees it at the same communication point.  Exact:
    a.tau = 0.05 / 0.75, m.tau = -Kp a.tau, c.tau = Kp m.tau / (1 - Kp^2)."""
    p = {"Kp[1]": 0.5, "Kd[1]": 0.0}
    doc = {
        "name": "series",
        "step": 1e-3,
        "stop_time": 0.005,
        "loop_iterations": 5,
        # file order against the data flow: the ordering must come from the graph
        "components": {k: {"fmu": str(fmus["pd"]), "parameters": dict(p)} for k in ("d", "c", "m", "b", "a")},
        "connections": [
            ["a.tau[1]", "b.q[1]"],
            ["b.tau[1]", "a.q[1]"],
            ["a.tau[1]", "m.q[1]"],
            ["m.tau[1]", "c.q_d[1]"],
            ["c.tau[1]", "d.q[1]"],
            ["d.tau[1]", "c.q[1]"],
        ],
    }
    doc["components"]["a"]["parameters"]["q_d[1]"] = 0.1
    path = tmp_path / "series.yaml"
    path.write_text(yaml.safe_dump(doc))
    r = cosim.run(cosim.load_system(path))
    a = 0.05 / 0.75
    np.testing.assert_allclose(r["a.tau[1]"], a, rtol=1e-9)
    np.testing.assert_allclose(r["m.tau[1]"], -0.5 * a, rtol=1e-9)
    np.testing.assert_allclose(r["c.tau[1]"], 0.5 * (-0.5 * a) / 0.75, rtol=1e-9)


@pytest.mark.parametrize(
    "attribute,value,field",
    [
        ('every=""', 'every="controller:0"', "components.controller.every"),
        ('every=""', 'every="controller:x"', "components.controller.every"),
        ('every=""', 'every="nobody:2"', "Annotation every"),
        ('stepSize="0.001"', 'stepSize="0"', "step"),
        ('loopIterations="0"', 'loopIterations="-1"', "loop_iterations"),
        ('loopTolerance="1e-10"', 'loopTolerance="-1.0"', "loop_tolerance"),
        ('algorithm="gauss-seidel"', 'algorithm="simultaneous"', "algorithm"),
        ('name="loop"', 'name="../../escape"', "name"),
    ],
)
def test_bad_ssd_values_are_one_line_errors(fmus, tmp_path, attribute, value, field):
    """An .ssd goes through the same validation as the YAML form (regression: tracebacks, a zero division and a
    system name that wrote outside --out)."""
    from cosim.ssp import write_ssd

    ssd = write_ssd(loop_system(fmus, tmp_path), tmp_path / "loop.ssd")
    text = ssd.read_text()
    assert attribute in text, attribute
    ssd.write_text(text.replace(attribute, value, 1))
    out = subprocess.run(
        [sys.executable, "-m", "cosim", "run", str(ssd), "--out", str(tmp_path / "out"), "--quiet"],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and str(ssd) in lines[0] and f": {field}: expected" in lines[0], out.stderr
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_bad_components_and_outputs_are_one_line_errors(fmus, tmp_path):
    system = loop_system(fmus, tmp_path)
    path = tmp_path / "system.yaml"
    doc = yaml.safe_load(path.read_text())

    scratch = tmp_path / "scratch"  # the child's TMPDIR: where fmpy unpacks FMUs
    scratch.mkdir()

    def run_cli(doc, out="out"):
        path.write_text(yaml.safe_dump(doc))
        return subprocess.run(
            [sys.executable, "-m", "cosim", "run", str(path), "--out", str(tmp_path / out), "--quiet"],
            capture_output=True,
            text=True,
            env={**os.environ, "TMPDIR": str(scratch)},
        )

    bad = yaml.safe_load(yaml.safe_dump(doc))
    bad["components"]["plant"]["parameters"]["no_such[1]"] = 1.0
    r = run_cli(bad)
    assert r.returncode == 2 and r.stderr.count("\n") == 1, r.stderr
    assert "plant" in r.stderr and "parameters.no_such[1]: no such variable" in r.stderr
    bad["components"]["plant"]["parameters"] = {"q[1]": 1.0}  # an output
    r = run_cli(bad)
    assert r.returncode == 2 and "parameters.q[1]: expected a parameter or an input, got a output" in r.stderr
    junk = tmp_path / "junk.fmu"
    junk.write_text("not a zip")
    bad["components"]["plant"] = {"fmu": str(junk)}
    r = run_cli(bad)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "not a readable FMU" in r.stderr, r.stderr
    assert list(scratch.iterdir()) == []  # nothing unpacked is left behind
    (tmp_path / "blocker").write_text("a file")
    r = run_cli(doc, out="blocker/sub")
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "--out: expected a writable path" in r.stderr
    assert system.name == "loop"
