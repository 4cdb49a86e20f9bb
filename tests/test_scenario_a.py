"""Scenario (a): 1-DOF teleoperation, no delay, unknown constant environment, adaptive slave (Eq. 70)
and force design (Eq. 72) — the claim (asymptotic weak transparency, Definition 3).

The accelerations couple master, slave controller, slave and environment (a_m → τ_s → a_s → F_e → a_m).
The shipped system uses ``teleop_slave_ft`` (acceleration with direct feedthrough) and lets the master solve
that algebraic loop (Newton) at every communication point: the co-simulation converges to the monolithic
solution at first order with the FMUs' default environment mass 0.5 kg.  With ``teleop_slave`` (a_s held one
step) the loop is explicit with per-step gain (M_e/M_h)(θ̂_1/M_s) = 1.04 at 0.5 kg and does not converge
(measured: 2 % in v_s at 0.2 s, not shrinking with the step), which the last test records."""

from __future__ import annotations

import itertools
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import ROOT
from scipy.integrate import solve_ivp

import cosim
from cosim.analysis.metrics import transparency
from modelgen.fmu.build import build_fmu
from modelgen.fmu.teleop import environment_component, human_operator_component, slave_component
from modelgen.fmu.teleop_controllers import master_force_design_component, teleop_controller_component

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
SYSTEM = ROOT / "examples" / "systems" / "teleop_a_adaptive.yaml"


@pytest.fixture(scope="module")
def system_file(tmp_path_factory):
    """The shipped system file, pointed at freshly built FMUs."""
    out = tmp_path_factory.mktemp("teleop_a")
    comps = {
        "teleop_operator_sine": human_operator_component("sine"),
        "teleop_master_force_design": master_force_design_component(),
        "teleop_adaptive_slave": teleop_controller_component("adaptive"),
        "teleop_slave": slave_component(),
        "teleop_slave_ft": slave_component(feedthrough=True),
        "teleop_environment_constant": environment_component("constant"),
    }
    for name, comp in comps.items():
        build_fmu(comp, 2, out / f"{name}.fmu")
    doc = yaml.safe_load(SYSTEM.read_text())
    for spec in doc["components"].values():
        spec["fmu"] = str(out / Path(spec["fmu"]).name)
    path = out / "teleop_a.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path, doc


def test_asymptotic_weak_transparency(system_file):
    """F_h = F_e exactly (force design) and |v_s − v_m| decays (adaptive slave), V decreasing."""
    path, _ = system_file
    r = cosim.run(cosim.load_system(path))
    t = r.time
    dF = np.abs(r["operator.F_h"] - r["environment.F_e"])
    dv = np.abs(r["slave.v_s"] - r["master.v_m"])
    V = r["controller.V"]
    assert dF.max() < 1e-9  # measured 3.2e-11: the loop tolerance (1e-10) sets it
    # the slave-environment loop is linear: one Newton update a step, plus its check (measured 3.2 evaluations)
    assert 2.0 <= r.loop_evaluations / (r.macro_steps + 1) < 4.0
    vmax = np.abs(r["master.v_m"]).max()
    # measured: max |v_s − v_m| 2.6e-3 on [0, 0.5) s, 2.2e-4 on [8, 10] s (1.2 % of max |v_m|)
    assert dv[t >= 8.0].max() < 0.15 * dv[t < 0.5].max()
    assert dv[t >= 8.0].max() < 0.03 * vmax
    # V of Eq. 70's Lyapunov function decreases (measured 0.021 → 0.0065)
    windows = [V[(t >= a) & (t < a + 1.0)].max() for a in np.arange(0.0, 10.0, 1.0)]
    assert all(b <= a * (1 + 1e-9) for a, b in itertools.pairwise(windows)), windows
    assert V[-1] < 0.5 * V[0]
    # the same through the metrics of Definitions 2–5: Eq. (67) windowed mean squares fall
    m = transparency(t, r["operator.F_h"], r["environment.F_e"], r["master.v_m"], r["slave.v_s"], window=2.0)
    assert m.max_force_error < 1e-10 and m.velocity_error_ratio < 0.15
    assert m.mean_square_velocity_error[-1] < 0.05 * m.mean_square_velocity_error[0]


def monolithic(doc: dict, T: float, Me: float | None = None) -> np.ndarray:
    """The composed equations of scenario (a), solved by solve_ivp; returns [x_m, v_m, x_s, v_s](T).

    Unknown accelerations a_m, a_s solved together at every evaluation (no lag):
        M_h a_m + M_e a_s = F* − B_h v_m − K_h x_m − B_e v_s − K_e x_s            (Eqs. 60, 61, 71: F_h = F_e)
        −θ̂1 a_m + (M_s + M_e) a_s = −θ̂1 Λ(v_s − v_m) + θ̂2 v + θ̂3 x_s − K_D s − (B_s + B_e) v_s − (K_s + K_e) x_s
    with τ_s = Y θ̂ − K_D s, Y = [v̇, v, x_s] and θ̂̇ = −Γ Yᵀ s (Eq. 70).
    """
    op = {"M_h": 0.3, "B_h": 10.0, "K_h": 100.0, **doc["components"]["operator"].get("parameters", {})}
    amp, freq = op.get("amplitude", 1.0), op.get("frequency", 1.0)
    Mh, Bh, Kh = op["M_h"], op["B_h"], op["K_h"]
    Ms, Bs, Ks = 2.0, 5.0, 0.0  # teleop_slave defaults
    env = doc["components"]["environment"].get("parameters", {})
    Me = env.get("M0", 0.5) if Me is None else Me
    Be, Ke = env.get("B0", 20.0), env.get("K0", 1000.0)
    Lam, KD = 20.0, 100.0  # teleop_adaptive_slave defaults
    Gam = np.array([1000.0, 1.0e4, 1.0e7])

    def rhs(t: float, y: np.ndarray) -> list[float]:
        xm, vm, xs, vs, th1, th2, th3 = y
        fstar = amp * np.sin(2 * np.pi * freq * t)
        e = xs - xm
        v = vm - Lam * e
        s = vs - v
        A = np.array([[Mh, Me], [-th1, Ms + Me]])
        b = np.array(
            [
                fstar - Bh * vm - Kh * xm - Be * vs - Ke * xs,
                -th1 * Lam * (vs - vm) + th2 * v + th3 * xs - KD * s - (Bs + Be) * vs - (Ks + Ke) * xs,
            ]
        )
        am, as_ = np.linalg.solve(A, b)
        Y = np.array([am - Lam * (vs - vm), v, xs])
        return [vm, am, vs, as_, *(-Gam * Y * s)]

    sol = solve_ivp(rhs, (0.0, T), [0.0, 0.0, 0.0, 0.0, 1.25, 12.5, 500.0], method="DOP853", rtol=1e-11, atol=1e-13)
    return sol.y[:4, -1]


def _cosim_final(doc: dict, tmp_path: Path, h: float, T: float, Me: float | None = None, explicit=False):
    d = yaml.safe_load(yaml.safe_dump(doc, sort_keys=False))
    d.update(step=h, stop_time=T)
    if Me is not None:
        d["components"]["environment"]["parameters"] = {"M0": Me}
    if explicit:  # the slave without feedthrough: the acceleration loop is broken by a one-step lag
        slave = d["components"]["slave"]
        slave["fmu"] = str(Path(slave["fmu"]).with_name("teleop_slave.fmu"))
        d["loop_iterations"] = 0
    p = tmp_path / f"a_{h}_{Me}_{explicit}.yaml"
    p.write_text(yaml.safe_dump(d, sort_keys=False))
    r = cosim.run(cosim.load_system(p))
    return np.array([r["master.x_m"][-1], r["master.v_m"][-1], r["slave.x_s"][-1], r["slave.v_s"][-1]])


def test_cosimulation_converges_to_the_monolithic_reference(system_file, tmp_path):
    """Difference to the composed equations shrinks with the macro step, at first order (held inputs)."""
    _path, doc = system_file
    T = 0.5
    ref = monolithic(doc, T)
    errors = [
        float(np.abs(_cosim_final(doc, tmp_path, h, T) - ref).max() / np.abs(ref).max()) for h in (1e-3, 5e-4, 2.5e-4)
    ]
    orders = np.log2([errors[0] / errors[1], errors[1] / errors[2]])
    assert errors[-1] < 1e-3, errors
    assert all(0.7 < o < 1.6 for o in orders), (errors, orders)


def test_heavy_environment_breaks_the_explicit_acceleration_coupling(system_file, tmp_path):
    """Why the loop is solved: with M_e = 0.5 kg the lagged loop gain exceeds 1 and refining the step does not help;
    with a light environment (0.05 kg, gain 0.1) the explicit coupling converges as well."""
    _path, doc = system_file
    T = 0.2
    ref = monolithic(doc, T, Me=0.5)
    errors = [
        float(np.abs(_cosim_final(doc, tmp_path, h, T, Me=0.5, explicit=True) - ref).max() / np.abs(ref).max())
        for h in (5e-4, 2.5e-4)
    ]
    assert min(errors) > 5e-3 and errors[1] > 0.5 * errors[0], errors
    ref = monolithic(doc, T, Me=0.05)
    errors = [
        float(np.abs(_cosim_final(doc, tmp_path, h, T, Me=0.05, explicit=True) - ref).max() / np.abs(ref).max())
        for h in (5e-4, 2.5e-4)
    ]
    assert errors[1] < 1e-3 and 0.35 < errors[1] / errors[0] < 0.65, errors


def test_heavier_environments_converge_with_the_solved_loop(system_file, tmp_path):
    """The solved loop works whatever the mass ratio (explicit coupling: gain 10 at 5 kg)."""
    _path, doc = system_file
    T = 0.2
    ref = monolithic(doc, T, Me=5.0)
    errors = [
        float(np.abs(_cosim_final(doc, tmp_path, h, T, Me=5.0) - ref).max() / np.abs(ref).max()) for h in (5e-4, 2.5e-4)
    ]
    assert errors[1] < 2e-3 and 0.35 < errors[1] / errors[0] < 0.65, errors


def test_figure_truths_are_the_slave_and_environment_physics(system_file):
    """The true θ the report dots under θ̂ (cosim.verify.scenarios.true_parameters) is that of slave + environment,
    [M_s + M_e, B_s + B_e, K_s + K_e] (Eq. 70's Y = [v̇, v, x_s]), from the two FMUs' parameters; no jumps."""
    from cosim.verify.scenarios import parameter_jumps, true_parameters, value

    path, doc = system_file
    doc = {**doc, "stop_time": 0.01}
    short = path.with_name("teleop_a_short.yaml")
    short.write_text(yaml.safe_dump(doc, sort_keys=False))
    system = cosim.load_system(short)
    result = cosim.run(system)
    truths = true_parameters(system, result)
    physics = [
        value(system, "slave", "M_s") + value(system, "environment", "M0"),
        value(system, "slave", "B_s") + value(system, "environment", "B0"),
        value(system, "slave", "K_s") + value(system, "environment", "K0"),
    ]
    assert sorted(truths) == [f"controller.theta_hat[{k}]" for k in (1, 2, 3)]
    for k in (1, 2, 3):
        np.testing.assert_array_equal(truths[f"controller.theta_hat[{k}]"], physics[k - 1])
    assert parameter_jumps(system) == []
