"""Scenario (b): jumping environment (Eqs. 73–75), adaptive slave with per-interval estimates (76–81)
and force design (72): F_h = F_e, and the tracking error shrinks after each jump (Theorem 3).

The shipped system uses ``teleop_slave_ft`` (acceleration with direct feedthrough) and lets the master solve the
acceleration loop a_m → τ_s → a_s → F_e → a_m (Newton, ``loop_iterations``) at every communication point, so the
environment has its realistic default mass M_e = 0.5 kg (the explicit coupling of ``teleop_slave`` needed 0.05 kg,
tests/test_scenario_a.py).  Checked: the claims, Eq. (82) V̇ = −(K_D + B(t)) s² integrated along the run (which
needs the controller's monitoring M_ref = M_s + M_e), and first-order convergence of the co-simulation to a
monolithic SciPy model of the composed equations over both jumps."""

from __future__ import annotations

import copy
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import ROOT
from scipy.integrate import solve_ivp

import cosim
from modelgen.fmu.build import build_fmu
from modelgen.fmu.teleop import environment_component, human_operator_component, slave_component
from modelgen.fmu.teleop_controllers import master_force_design_component, teleop_controller_component

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
SYSTEM = ROOT / "examples" / "systems" / "teleop_b_jumping.yaml"
SIGNALS = ("master.x_m", "master.v_m", "slave.x_s", "slave.v_s")


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """The shipped system pointed at freshly built FMUs: (its document, the FMU folder, the components by name)."""
    out = tmp_path_factory.mktemp("teleop_b")
    comps = {
        "teleop_operator_sine": human_operator_component("sine"),
        "teleop_master_force_design": master_force_design_component(),
        "teleop_jumping_slave": teleop_controller_component("jumping"),
        "teleop_slave_ft": slave_component(feedthrough=True),
        "teleop_environment_jumping": environment_component("jumping"),
    }
    for name, comp in comps.items():
        build_fmu(comp, 2, out / f"{name}.fmu")
    doc = yaml.safe_load(SYSTEM.read_text())
    for spec in doc["components"].values():
        spec["fmu"] = str(out / Path(spec["fmu"]).name)
    return doc, out, comps


def _run(built, name: str = "b", **settings):
    doc, out, _ = built
    d = copy.deepcopy(doc)
    d.update(settings)
    path = out / f"{name}.yaml"
    path.write_text(yaml.safe_dump(d, sort_keys=False))  # the file's component order (the loop solver's order)
    system = cosim.load_system(path)
    return cosim.run(system), system


@pytest.fixture(scope="module")
def shipped(built):
    return _run(built)


def parameters(built, doc: dict, component: str) -> dict[str, float]:
    """The parameters of a component of ``doc``: the FMU's defaults (from its definition) with the file's values."""
    spec = doc["components"][component]
    comp = built[2][Path(spec["fmu"]).stem]
    defaults = {v.name: v.start for v in comp.variables if v.causality == "parameter"}
    return {**defaults, **spec.get("parameters", {})}


def test_errors_shrink_after_each_jump(shipped):
    r, system = shipped
    t = r.time
    # force design: F_h = F_e up to the loop's tolerance, which one more Gauss–Seidel sweep after the solve amplifies
    # by the loop's gains (measured 2.5e-11 N here, up to 1.2e-9 in scenario c; loop_tolerance 1e-10)
    assert np.abs(r["operator.F_h"] - r["environment.F_e"]).max() < 100 * system.loop_tolerance
    # the controller knows the switching times (Eq. 75) and follows the environment's material
    np.testing.assert_array_equal(r["controller.active"], r["environment.active"])
    assert set(np.unique(r["environment.active"])) == {1.0, 2.0, 3.0}
    dv = np.abs(r["slave.v_s"] - r["master.v_m"])
    # measured max |v_s - v_m|: first 0.5 s / last 0.5 s of each interval = 2.8e-3/1.9e-4, 4.8e-3/2.3e-3,
    # 3.6e-3/4.2e-4 (intervals [0, 3), [3, 6), [6, 9] s; ratios 0.066, 0.47, 0.11).  With the explicit coupling
    # and M_e = 0.05 kg: 2.4e-3/1.9e-4, 4.5e-3/2.3e-3, 3.7e-3/4.2e-4.
    for start, end in ((0.0, 3.0), (3.0, 6.0), (6.0, 9.0)):
        first = dv[(t >= start) & (t < start + 0.5)].max()
        last = dv[(t >= end - 0.5) & (t < end)].max() if end < 9.0 else dv[t >= end - 0.5].max()
        assert last < 0.6 * first, (start, first, last)


def test_lyapunov_function_follows_eq_82(built, shipped):
    """V of Eq. (78) (the FMU's output, from M_ref, B_ref[i], K_ref[i]) against V(0) − ∫(K_D + B(t)) s² dt with
    B(t) = B_s + B_e(t) (Eq. 82) by the trapezoidal rule on the recorded s: equal to 1e-3 of the total decrease
    (measured 2.2e-4; with the stale M_ref = 2.05 of the 0.05 kg environment 3.6e-3), and V falls (0.20 → 0.078)."""
    r, _ = shipped
    doc = built[0]
    ctl, env, slave = (parameters(built, doc, c) for c in ("controller", "environment", "slave"))
    # the monitoring parameters are the true slave + environment (Eq. 62)
    assert ctl["M_ref"] == pytest.approx(slave["M_s"] + env["M0"])
    for i in (1, 2, 3):
        assert ctl[f"B_ref[{i}]"] == pytest.approx(slave["B_s"] + env[f"B_k[{i}]"])
        assert ctl[f"K_ref[{i}]"] == pytest.approx(slave["K_s"] + env[f"K_k[{i}]"])
    t, V, s = r.time, r["controller.V"], r["controller.s"]
    B = slave["B_s"] + np.array([env[f"B_k[{int(i)}]"] for i in r["environment.active"]])
    rate = (ctl["KD"] + B) * s * s
    predicted = V[0] - np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(t))])
    assert np.abs(V - predicted).max() < 1e-3 * (V[0] - V[-1]), np.abs(V - predicted).max() / (V[0] - V[-1])
    assert V[-1] < 0.5 * V[0]


def monolithic(built, doc: dict, times: np.ndarray) -> np.ndarray:
    """The composed equations of scenario (b) by solve_ivp (restarted at the switching times): [x_m, v_m, x_s, v_s]
    at ``times``, shape (len(times), 4).

    With F_h = F_e (force design, Eq. 71), F_h = F* − M_h a_m − B_h v_m − K_h x_m (Eq. 60), F_e = M_e a_s + B_e v_s +
    K_e x_s (Eq. 61, B_e, K_e of the active interval i) and the slave (57) under Eq. (76), the accelerations solve
        M_h a_m + M_e a_s = F* − B_h v_m − K_h x_m − B_e v_s − K_e x_s
        −M̂ a_m + (M_s + M_e) a_s = −M̂ Λ(v_s − v_m) + B̂_i v + K̂_i x_s − K_D s − (B_s + B_e) v_s − (K_s + K_e) x_s
    (no lag), with v = v_m − Λe, e = x_s − x_m, s = v_s − v, v̇ = a_m − Λ(v_s − v_m) and Eqs. (79–81)
    M̂̇ = −γ_m v̇ s, B̂̇_i = −γ_bi v s, K̂̇_i = −γ_ki x_s s for the active i only."""
    op, master, ctl, slave, env = (
        parameters(built, doc, c) for c in ("operator", "master", "controller", "slave", "environment")
    )
    assert (master["M_h"], master["B_h"], master["K_h"]) == (op["M_h"], op["B_h"], op["K_h"])
    Mh, Bh, Kh = op["M_h"], op["B_h"], op["K_h"]
    Ms, Bs, Ks = slave["M_s"], slave["B_s"], slave["K_s"]
    Me = env["M0"]
    t_k = [env["t_k[1]"], env["t_k[2]"]]
    assert t_k == [ctl["t_k[1]"], ctl["t_k[2]"]]
    Be = [env[f"B_k[{i}]"] for i in (1, 2, 3)]
    Ke = [env[f"K_k[{i}]"] for i in (1, 2, 3)]
    Lam, KD, gm = ctl["Lambda"], ctl["KD"], ctl["gamma_m"]
    gb = [ctl[f"gamma_b[{i}]"] for i in (1, 2, 3)]
    gk = [ctl[f"gamma_k[{i}]"] for i in (1, 2, 3)]

    def rhs(t: float, y: np.ndarray, i: int) -> np.ndarray:
        xm, vm, xs, vs, M_hat = y[:5]
        B_hat, K_hat = y[5 + i], y[8 + i]
        fstar = op["amplitude"] * np.sin(2 * np.pi * op["frequency"] * t)
        e = xs - xm
        v = vm - Lam * e
        s = vs - v
        A = np.array([[Mh, Me], [-M_hat, Ms + Me]])
        b = np.array(
            [
                fstar - Bh * vm - Kh * xm - Be[i] * vs - Ke[i] * xs,
                -M_hat * Lam * (vs - vm) + B_hat * v + K_hat * xs - KD * s - (Bs + Be[i]) * vs - (Ks + Ke[i]) * xs,
            ]
        )
        am, as_ = np.linalg.solve(A, b)
        dy = np.zeros_like(y)
        dy[:5] = [vm, am, vs, as_, -gm * (am - Lam * (vs - vm)) * s]
        dy[5 + i] = -gb[i] * v * s
        dy[8 + i] = -gk[i] * xs * s
        return dy

    y = np.array(
        [0.0, 0.0, 0.0, 0.0, ctl["M_hat0"]]
        + [ctl[f"B_hat0[{i}]"] for i in (1, 2, 3)]
        + [ctl[f"K_hat0[{i}]"] for i in (1, 2, 3)]
    )
    bounds = [0.0, *t_k, float(times[-1])]
    out = np.full((len(times), 4), np.nan)
    for i in range(3):
        a, b = bounds[i], bounds[i + 1]
        if b <= a:
            break
        sol = solve_ivp(rhs, (a, b), y, args=(i,), method="DOP853", rtol=1e-11, atol=1e-13, dense_output=True)
        assert sol.success, sol.message
        inside = (times >= a) & ((times < b) | (i == 2))
        out[inside] = sol.sol(times[inside])[:4].T
        y = sol.y[:, -1]
    assert np.isfinite(out).all()
    return out


def test_cosimulation_converges_to_the_monolithic_reference(built):
    """The shipped system over [0, 6.5] s (both jumps) at h = 1, 0.5, 0.25 ms against the monolithic model on the
    1 ms grid: the largest error of x_m, v_m, x_s, v_s (each relative to its own maximum) halves with h — first
    order (held inputs).  Measured 9.5e-3, 4.7e-3, 2.3e-3 (v_s the worst; orders 1.02, 1.01)."""
    T = 6.5
    grid = np.arange(round(T / 1e-3) + 1) * 1e-3
    ref = monolithic(built, built[0], grid)
    scale = np.abs(ref).max(axis=0)
    errors = []
    for h in (1e-3, 5e-4, 2.5e-4):
        r, _ = _run(built, f"b_{h}", step=h, stop_time=T)
        every = round(1e-3 / h)
        co = np.array([r[n][::every] for n in SIGNALS]).T
        np.testing.assert_allclose(r.time[::every], grid, rtol=0, atol=1e-9)
        errors.append(float((np.abs(co - ref).max(axis=0) / scale).max()))
    orders = np.log2([errors[0] / errors[1], errors[1] / errors[2]])
    assert errors[-1] < 5e-3, errors
    assert all(0.8 < o < 1.25 for o in orders), (errors, orders)


def test_figure_truths_are_the_slave_and_environment_physics(built, shipped):
    """The true values the report dots under the estimates (cosim.verify.scenarios.true_parameters) are the slave +
    environment of Eqs. (73–75) — M_s + M0, B_s + B_k[i], K_s + K_k[i], the current θ̂ following the environment's
    interval — and the jump markers are its switching times."""
    from cosim.verify.scenarios import parameter_jumps, true_parameters

    result, system = shipped
    doc = built[0]
    slave, env = parameters(built, doc, "slave"), parameters(built, doc, "environment")
    truths = true_parameters(system, result)
    active = result["environment.active"].round().astype(int)
    B = np.array([slave["B_s"] + env[f"B_k[{i}]"] for i in (1, 2, 3)])
    K = np.array([slave["K_s"] + env[f"K_k[{i}]"] for i in (1, 2, 3)])
    estimates = [n for n in result.names if "_hat" in n]
    assert sorted(truths) == sorted(estimates) and "controller.theta_hat[2]" in estimates
    expected = {1: np.full(len(active), slave["M_s"] + env["M0"]), 2: B[active - 1], 3: K[active - 1]}
    for k, truth in expected.items():
        if f"controller.theta_hat[{k}]" in truths:
            np.testing.assert_array_equal(truths[f"controller.theta_hat[{k}]"], truth)
    assert len(set(active)) == 3  # all three intervals are in the run
    for i in (1, 2, 3):
        if f"controller.B_hat_k[{i}]" in result.names:
            np.testing.assert_array_equal(truths[f"controller.B_hat_k[{i}]"], B[i - 1])
    assert parameter_jumps(system) == [env["t_k[1]"], env["t_k[2]"]] == [3.0, 6.0]
