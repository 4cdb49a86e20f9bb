"""Scenario (c): smooth time-varying environment (Eq. 83) with the Design I/II laws (Theorems 5–7): all signals
bounded, mean errors smaller for larger K_D (Design II with a real disturbance, Eqs. 90 and 104), errors → 0
without disturbance (Design I, Eq. 97, Theorem 6; Eq. 90 with Δ = 0, Theorem 5).

Systems: ``examples/systems/teleop_c_{disturbed,unparam,param}.yaml`` (operator + force-design master (72) +
controller + teleop_slave_ft + teleop_environment_smooth with the environment mass M0 = 0.5 kg, M1 = 0.2–0.3 kg).
The disturbance: the environment's amplitudes, offsets and frequencies differ from the controllers' model.  Mean
squares are Eq. (67)'s windowed means (:func:`cosim.metrics.windowed_mean_square`) over the second half of the run.
The acceleration loop a_m → τ_s → a_s → F_e → a_m is solved by the master at every communication point (Newton,
``loop_iterations``); with the explicit coupling of ``teleop_slave`` its per-step gain (M_e/M_h)(θ̂_1/M_s) would be
3–4 here (up to 12 with the drifting mass estimate of Eq. 104), README scenario (a).  Halving the macro step must
reproduce the results to first order (checked)."""

from __future__ import annotations

import itertools
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import ROOT
from reference import teleop_laws as tl

import cosim
from cosim.analysis.metrics import windowed_mean_square
from modelgen.fmu.build import build_fmu
from modelgen.fmu.teleop import environment_component, human_operator_component, slave_component
from modelgen.fmu.teleop_controllers import master_force_design_component, teleop_controller_component

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
SYSTEMS = ROOT / "examples" / "systems"
KDS = (25.0, 100.0, 400.0)
COMPONENTS = {
    "teleop_operator_sine": lambda: human_operator_component("sine"),
    "teleop_master_force_design": master_force_design_component,
    "teleop_slave_ft": lambda: slave_component(feedthrough=True),
    "teleop_environment_smooth": lambda: environment_component("smooth"),
    "teleop_disturbed_tv_slave": lambda: teleop_controller_component("disturbed_tv"),
    "teleop_unparam_tv_slave": lambda: teleop_controller_component("unparam_tv"),
    "teleop_param_tv_slave": lambda: teleop_controller_component("param_tv"),
}
# the smooth environment's parameters, which the controllers repeat as their (nominal) model
ENV_NAMES = ("M0", "M1", "omega_M", "B0", "B1", "omega_B", "K0", "K1", "omega_K")


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    """The FMU folder and the components by name; runs are cached (deterministic), several tests share some."""
    out = tmp_path_factory.mktemp("teleop_c")
    comps = {name: make() for name, make in COMPONENTS.items()}
    for name, comp in comps.items():
        build_fmu(comp, 2, out / f"{name}.fmu")
    return out, comps, {}


def load(fmus, system: str) -> dict:
    doc = yaml.safe_load((SYSTEMS / f"teleop_c_{system}.yaml").read_text())
    for spec in doc["components"].values():
        spec["fmu"] = str(fmus[0] / Path(spec["fmu"]).name)
    return doc


def parameters(fmus, doc: dict, component: str) -> dict[str, float]:
    """A component's parameters in ``doc``: the FMU's defaults (from its definition) with the file's values."""
    spec = doc["components"][component]
    comp = fmus[1][Path(spec["fmu"]).stem]
    return {**{v.name: v.start for v in comp.variables if v.causality == "parameter"}, **spec.get("parameters", {})}


def run(fmus, system: str, ctl=None, env=None, h=None):
    """The shipped system ``teleop_c_<system>.yaml`` on the freshly built FMUs, with overrides: (result, document,
    System)."""
    doc = load(fmus, system)
    key = (system, repr(sorted((ctl or {}).items())), repr(env and sorted(env.items())), h or doc["step"])
    cache = fmus[2]
    if key in cache:
        return cache[key]
    doc["components"]["controller"]["parameters"].update(ctl or {})
    if env is not None:
        doc["components"]["environment"]["parameters"] = env
    if h is not None:
        doc["step"] = h
    path = fmus[0] / f"c_{system}_{len(cache)}.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))  # the file's component order (the loop solver's order)
    system = cosim.load_system(path)
    cache[key] = cosim.run(system), doc, system
    return cache[key]


def mean_squares(r, T: float) -> tuple[float, float]:
    """Eq. (67) over the second half [T/2, T]: (mean e², mean ė²) with ė = v_s − v_m."""
    t = r.time
    late = t >= T / 2 - 1e-12
    e = r["slave.x_s"] - r["master.x_m"]
    de = r["slave.v_s"] - r["master.v_m"]
    np.testing.assert_allclose(r["controller.e"], e, rtol=0, atol=1e-15)
    _, ms_e = windowed_mean_square(t[late], e[late], T / 2)
    _, ms_de = windowed_mean_square(t[late], de[late], T / 2)
    return float(ms_e[0]), float(ms_de[0])


def check_bounded(r, system) -> None:
    """Every recorded signal finite; positions, velocities, forces of the size the operator's 5 N produce."""
    assert np.isfinite(r.values).all()
    vm = np.abs(r["master.v_m"]).max()
    assert 0.01 < vm < 0.1
    assert np.abs(r["slave.v_s"]).max() < 3 * vm and np.abs(r["slave.x_s"]).max() < 0.02
    assert np.abs(r["controller.tau_s"]).max() < 20.0 and np.abs(r["environment.F_e"]).max() < 20.0
    # force design (72): F_h = F_e up to the loop's tolerance, which one more Gauss–Seidel sweep after the solve
    # amplifies by the loop's gains (measured 3.6e-10 to 1.2e-9 N, loop_tolerance 1e-10)
    assert np.abs(r["operator.F_h"] - r["environment.F_e"]).max() < 100 * system.loop_tolerance


def test_environment_masses_are_the_physical_ones(fmus):
    """Regression guard for the workaround of the explicit coupling (M0 = 0.05 kg): every system has the slave with
    direct feedthrough, solves the loop, and its environment and models carry the realistic masses."""
    for system in ("disturbed", "unparam", "param"):
        doc = load(fmus, system)
        assert Path(doc["components"]["slave"]["fmu"]).stem == "teleop_slave_ft" and doc["loop_iterations"] > 0
        env, ctl, slave = (parameters(fmus, doc, c) for c in ("environment", "controller", "slave"))
        assert env["M0"] == 0.5 and abs(env["M1"]) <= env["M0"]
        if system == "disturbed":  # the nominal model (Eq. 88): the controller's own defaults
            assert (ctl["M_s"], ctl["M0"]) == (slave["M_s"], 0.5)
        else:  # θ_0 (Eq. 95): θ_0,1 = M_s + M0 of the true (param) or nominal (unparam) environment
            assert ctl["theta0_init[1]"] in (slave["M_s"] + env["M0"], 0.5 * (slave["M_s"] + env["M0"]))


@pytest.mark.parametrize("system", ["disturbed", "unparam"])
def test_design_ii_mean_errors_fall_with_KD(fmus, system):
    """Design II with the disturbance: bounded, and the second-half mean squares of e and ė fall with K_D.

    Measured (e², ė²) for K_D = 25, 100, 400: Eq. (90) 8.1e-7/8.5e-5, 1.6e-7/1.7e-5, 1.4e-8/1.6e-6 (factors
    4.9–11, 400 against 25: 0.017–0.018); Eq. (104) 1.3e-7/1.3e-5, 4.9e-8/5.3e-6, 7.5e-9/8.2e-7 (factors 2.5–6.4,
    400 against 25: 0.059–0.062).  Eq. (104) runs with the default mass gains Γ_θ[1..2] = 1e3: its mass estimate
    drifts (below) and absorbs part of the stiffness mismatch, so the errors at small K_D are smaller and fall less
    steeply than with Γ_θ[1..2] = 10 (the value the explicit coupling forced: 3.9e-7/4.4e-5 at K_D = 25, factors
    4.4–9.6, 0.024)."""
    ms = []
    drift = []
    for KD in KDS:
        r, doc, sys_ = run(fmus, system, ctl={"KD": KD})
        check_bounded(r, sys_)
        T = doc["stop_time"]
        ms.append(mean_squares(r, T))
        if system == "unparam":
            ctl, env, slave = (parameters(fmus, doc, c) for c in ("controller", "environment", "slave"))
            th = np.array([r[f"controller.theta_hat0[{j}]"] for j in range(1, 7)])
            norm = np.linalg.norm(th, axis=0)
            M1, M2 = ctl["M1_bound"], ctl["M2_bound"]
            assert M2 > abs(env["M1"])  # the bound of Eq. (108) holds ψ_0 = M1 of the true environment
            assert norm.max() < 2 * M1  # σ_θ never saturates (measured max 1225 for K_D = 25, M_1 = 1200)
            np.testing.assert_allclose(
                r["controller.sigma_theta"],
                [tl.sigma_switch(n, M1, ctl["sigma_theta0"]) for n in norm],
                rtol=1e-9,
                atol=1e-21,
            )
            np.testing.assert_allclose(
                r["controller.sigma_psi"],
                [tl.sigma_switch(abs(p), M2, ctl["sigma_psi0"]) for p in r["controller.psi_hat0"]],
                rtol=1e-9,
                atol=1e-21,
            )
            if KD == KDS[0]:
                assert (r["controller.sigma_theta"] > 0).any()  # Eq. (107) switches on (1.7 % of the time)
            assert (r["controller.sigma_psi"] > 0).any()  # and Eq. (108) (14–33 % of the time, M_2 = 0.4)
            # the mass estimate (true θ_0,1 = M_s + M0 = 2.5 kg) drifts, bounded, less for larger K_D: measured
            # max 9.0, 6.2, 4.0 kg over 10 s (still rising at 60 s: 15.6 kg at K_D = 25, 9.7 kg at K_D = 100)
            mass = slave["M_s"] + env["M0"]
            assert 0.9 * mass < r["controller.theta_hat0[1]"].min() and r["controller.theta_hat0[1]"].max() < 5 * mass
            drift.append(r["controller.theta_hat0[1]"].max())
    ms = np.array(ms)
    fall, overall = (3.0, 0.05) if system == "disturbed" else (2.0, 0.1)
    for a, b in itertools.pairwise(ms):
        assert (b < a / fall).all(), ms
    assert (ms[-1] / ms[0] < overall).all(), ms[-1] / ms[0]
    assert drift == sorted(drift, reverse=True), drift


def _first_order(runs: dict, name: str) -> list[float]:
    """max |y_h − y_{h/4}| for h and h/2 on the coarse grid (first order: their ratio is (h − h/4)/(h/2 − h/4) = 3)."""
    hs = sorted(runs, reverse=True)
    fine = runs[hs[-1]]
    return [float(np.abs(runs[h][name] - fine[name][:: round(h / hs[-1])]).max()) for h in hs[:-1]]


def test_design_ii_step_halving_agrees_to_first_order(fmus):
    """At h = 1, 0.5, 0.25 ms the differences to h/4 fall by 3 (first order) and the mean squares agree.

    The stiffest case, Eq. (90) at K_D = 400: max|Δv_s| 1.2e-4, 3.9e-5 m/s (0.4 % of max|v_m|, ratio 3.03; with the
    0.05 kg environment and the explicit coupling 5.1e-5, 1.7e-5), mean squares within 0.4 % of h/4.  Eq. (104) at
    K_D = 25 with its drifting mass estimate: max|Δv_s| 1.4e-4, 4.5e-5 (ratio 3.03), max|Δθ̂_0,1| 1.0e-2,
    3.5e-3 kg (ratio 2.9) against a drift of 6.5 kg — the drift is the law's, not the co-simulation's; mean squares
    within 1.4 % of h/4 (0.9 % between h and h/2)."""
    hs = (1e-3, 5e-4, 2.5e-4)
    runs = {h: run(fmus, "disturbed", ctl={"KD": 400.0}, h=h)[0] for h in hs}
    d = _first_order(runs, "slave.v_s")
    assert 2.0 < d[0] / d[1] < 4.5, d
    assert d[0] < 6e-3 * np.abs(runs[hs[-1]]["master.v_m"]).max(), d
    ms = np.array([mean_squares(runs[h], 10.0) for h in hs])
    assert (np.abs(ms / ms[-1] - 1.0) < 0.01).all(), ms
    runs = {h: run(fmus, "unparam", ctl={"KD": 25.0}, h=h)[0] for h in hs}
    for name in ("slave.v_s", "controller.theta_hat0[1]"):
        d = _first_order(runs, name)
        assert 2.0 < d[0] / d[1] < 4.5, (name, d)
    drift = np.ptp(runs[hs[-1]]["controller.theta_hat0[1]"])
    assert d[0] < 0.01 * drift, (d, drift)
    ms_u = np.array([mean_squares(runs[h], 10.0) for h in hs])
    assert (np.abs(ms_u / ms_u[-1] - 1.0) < 0.025).all(), ms_u


def test_design_ii_without_disturbance_errors_vanish(fmus):
    """Eq. (90) with the environment equal to the nominal model (Δ_θ = Δ_M = 0, Theorem 5: e, ė → 0): the mean
    squares are 2–3e-5 of the disturbed ones and are the co-simulation's O(h) floor — they fall 4× when h halves
    (measured ė² 3.9e-10 at 1 ms, 9.6e-11 at 0.5 ms, against 1.7e-5 with the disturbance)."""
    r, doc, _ = run(fmus, "disturbed", ctl={"KD": 100.0})
    ms_dist = mean_squares(r, 10.0)
    ctl = parameters(fmus, doc, "controller")
    nominal = {k: ctl[k] for k in ENV_NAMES}
    slave = parameters(fmus, doc, "slave")
    assert (ctl["M_s"], ctl["B_s"], ctl["K_s"]) == (slave["M_s"], slave["B_s"], slave["K_s"])
    exact = [mean_squares(run(fmus, "disturbed", ctl={"KD": 100.0}, env=nominal, h=h)[0], 10.0) for h in (1e-3, 5e-4)]
    assert exact[0][1] < 1e-4 * ms_dist[1] and exact[0][0] < 1e-4 * ms_dist[0], (exact, ms_dist)
    for k in (0, 1):
        assert 3.0 < exact[0][k] / exact[1][k] < 5.0, exact  # second order in the mean square: O(h) errors


def test_design_i_param_tv_errors_go_to_zero(fmus):
    """Eq. (97) with (100–101), no disturbance (Theorem 6): V of Eq. (99) non-increasing (1 s window maxima;
    V̇ = −(B + K_D) s²), V(20 s) < 1e-2 V(0) (measured 5.0e-3), max|ė| and max|e| over the last 2 s < 1/20 of the
    first second's (measured 1/29 and 1/41), second-half mean squares tiny (measured e² 5.0e-11, ė² 4.6e-9)."""
    r, doc, system = run(fmus, "param")
    T = doc["stop_time"]
    check_bounded(r, system)
    ctl, env, slave = (parameters(fmus, doc, c) for c in ("controller", "environment", "slave"))
    # the monitoring θ_0, ψ_0 of V (Eq. 99) are the true slave + environment (Eq. 95)
    true = [
        slave["M_s"] + env["M0"],
        env["M1"],
        slave["B_s"] + env["B0"],
        env["B1"],
        slave["K_s"] + env["K0"],
        env["K1"],
    ]
    np.testing.assert_allclose([ctl[f"theta0_ref[{j}]"] for j in range(1, 7)], true)
    assert ctl["psi0_ref"] == env["M1"]
    assert [ctl[k] for k in ("omega_M", "omega_B", "omega_K")] == [env[k] for k in ("omega_M", "omega_B", "omega_K")]
    t, V = r.time, r["controller.V"]
    windows = [V[(t >= a) & (t < a + 1.0)].max() for a in np.arange(0.0, T, 1.0)]
    assert all(b <= a for a, b in itertools.pairwise(windows)), windows
    assert V[-1] < 1e-2 * V[0], V[-1] / V[0]
    dv = np.abs(r["slave.v_s"] - r["master.v_m"])
    e = np.abs(r["controller.e"])
    first, last = t < 1.0, t >= T - 2.0
    assert dv[last].max() < dv[first].max() / 20 and e[last].max() < e[first].max() / 20
    ms_e, ms_de = mean_squares(r, T)
    assert ms_e < 1e-10 and ms_de < 1e-8, (ms_e, ms_de)
    th = np.array([r[f"controller.theta_hat0[{j}]"] for j in range(1, 7)])
    assert np.isfinite(th).all() and np.abs(th).max() < 2000.0


@pytest.mark.parametrize("system", ["param", "unparam"])
def test_figure_truths_are_the_environment_of_eq_83(fmus, system):
    """The true θ_0 and ψ_0 the report dots under the estimates (cosim.verify.scenarios.true_parameters):
    θ_0 = [M_s + M0, M1, B_s + B0, B1, K_s + K0, K1] of the smooth environment (Eq. 83) and ψ_0 = M1 (its Ṁ term),
    from the slave and environment FMUs' parameters."""
    from cosim.verify.scenarios import true_parameters

    r, doc, sys_ = run(fmus, system)
    env, slave = parameters(fmus, doc, "environment"), parameters(fmus, doc, "slave")
    theta0 = [slave["M_s"] + env["M0"], env["M1"], slave["B_s"] + env["B0"], env["B1"], slave["K_s"] + env["K0"]]
    theta0.append(env["K1"])
    truths = true_parameters(sys_, r)
    if system == "param":  # Design I's environment is exactly parametrized: its θ_0 is the truth
        for j in range(1, 7):
            np.testing.assert_array_equal(truths[f"controller.theta_hat0[{j}]"], theta0[j - 1])
        np.testing.assert_array_equal(truths["controller.psi_hat0"], env["M1"])
    else:  # Design II: the environment's frequencies are not the controller's, no θ_0 is true, none is drawn
        assert env["omega_M"] != parameters(fmus, doc, "controller")["omega_M"]
        assert not any("_hat0" in name for name in truths)
