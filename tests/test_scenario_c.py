"""Scenario (c): smooth time-varying environment (Eq. 83) with the Design I/II laws (Theorems 5–7): all signals
bounded, mean errors smaller for larger K_D (Design II with a real disturbance, Eqs. 90 and 104), errors → 0
without disturbance (Design I, Eq. 97, Theorem 6; Eq. 90 with Δ = 0, Theorem 5).

Systems: ``examples/systems/teleop_c_{disturbed,unparam,param}.yaml`` (operator + force-design master (72) +
controller + teleop_slave + teleop_environment_smooth).  The disturbance: the environment's amplitudes, offsets
and frequencies differ from the controllers' model.  Mean squares are Eq. (67)'s windowed means
(:func:`cosim.metrics.windowed_mean_square`) over the second half of the run.  The explicit acceleration loop
(README, scenario (a)) is kept at a gain of about 0.3 by the small environment mass; halving the macro step
must reproduce the results to first order (checked), i.e. no spurious numerical oscillation."""

from __future__ import annotations

import itertools
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import ROOT

import cosim
from cosim.metrics import windowed_mean_square
from modelgen import teleop_laws as tl
from modelgen.fmu.build import build_fmu
from modelgen.fmu.teleop_bodies import environment_component, human_operator_component, slave_component
from modelgen.fmu.teleop_controllers import master_force_design_component, teleop_controller_component

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
SYSTEMS = ROOT / "examples" / "systems"
KDS = (25.0, 100.0, 400.0)
NOMINAL_ENV = {"M0": 0.05, "M1": 0.02}  # the controllers' own model (other parameters: the defaults)


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    out = tmp_path_factory.mktemp("teleop_c")
    comps = {
        "teleop_operator_sine": human_operator_component("sine"),
        "teleop_master_force_design": master_force_design_component(),
        "teleop_slave": slave_component(),
        "teleop_environment_smooth": environment_component("smooth"),
        "teleop_disturbed_tv_slave": teleop_controller_component("disturbed_tv"),
        "teleop_unparam_tv_slave": teleop_controller_component("unparam_tv"),
        "teleop_param_tv_slave": teleop_controller_component("param_tv"),
    }
    for name, comp in comps.items():
        build_fmu(comp, 2, out / f"{name}.fmu")
    return out


def run(fmus: Path, system: str, ctl=None, env=None, h=None):
    """The shipped system ``teleop_c_<system>.yaml`` on the freshly built FMUs, with overrides."""
    doc = yaml.safe_load((SYSTEMS / f"teleop_c_{system}.yaml").read_text())
    for spec in doc["components"].values():
        spec["fmu"] = str(fmus / Path(spec["fmu"]).name)
    doc["components"]["controller"]["parameters"].update(ctl or {})
    if env is not None:
        doc["components"]["environment"]["parameters"] = env
    if h is not None:
        doc["step"] = h
    path = fmus / f"c_{system}.yaml"
    path.write_text(yaml.safe_dump(doc))
    return cosim.run(cosim.load_system(path)), doc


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


def check_bounded(r) -> None:
    """Every recorded signal finite; positions, velocities, forces of the size the operator's 5 N produce."""
    assert np.isfinite(r.values).all()
    vm = np.abs(r["master.v_m"]).max()
    assert 0.01 < vm < 0.1
    assert np.abs(r["slave.v_s"]).max() < 3 * vm and np.abs(r["slave.x_s"]).max() < 0.02
    assert np.abs(r["controller.tau_s"]).max() < 20.0 and np.abs(r["environment.F_e"]).max() < 20.0
    assert np.abs(r["operator.F_h"] - r["environment.F_e"]).max() < 1e-10  # force design (72): F_h = F_e


@pytest.mark.parametrize("system", ["disturbed", "unparam"])
def test_design_ii_mean_errors_fall_with_KD(fmus, system):
    """Design II with the disturbance: bounded, and the second-half mean squares of e and ė fall with K_D.

    Measured (e², ė²) for K_D = 25, 100, 400: Eq. (90) 8.6e-7/9.2e-5, 1.6e-7/1.8e-5, 1.4e-8/1.6e-6; Eq. (104)
    3.8e-7/4.4e-5, 8.9e-8/1.0e-5, 9.2e-9/1.1e-6 — each 4× in K_D at least 4× smaller (faster than the 1/K_D
    of the bounds 111–112), 400 against 25: 0.016–0.024."""
    ms = []
    for KD in KDS:
        r, doc = run(fmus, system, ctl={"KD": KD})
        check_bounded(r)
        T = doc["stop_time"]
        ms.append(mean_squares(r, T))
        if system == "unparam":
            th = np.array([r[f"controller.theta_hat0[{j}]"] for j in range(1, 7)])
            norm = np.linalg.norm(th, axis=0)
            M1 = doc["components"]["controller"]["parameters"]["M1_bound"]
            assert norm.max() < 2 * M1  # σ_θ never saturates (measured max 1225 for K_D = 25, M_1 = 1200)
            np.testing.assert_allclose(
                r["controller.sigma_theta"], [tl.sigma_switch(n, M1, 1e-6) for n in norm], rtol=1e-9, atol=1e-21
            )
            if KD == KDS[0]:
                assert (r["controller.sigma_theta"] > 0).any()  # Eq. (107) switches on (1.6 % of the time)
            assert (r["controller.sigma_psi"] > 0).any()  # and Eq. (108) (36–71 % of the time)
            assert np.abs(r["controller.theta_hat0[1]"] - 2.1).max() < 0.2  # the mass estimate: no drift
    ms = np.array(ms)
    for a, b in itertools.pairwise(ms):
        assert (b < a / 3.0).all(), ms  # measured factors 4.3–11
    assert (ms[-1] / ms[0] < 0.05).all(), ms[-1] / ms[0]


def test_design_ii_step_halving_agrees_to_first_order(fmus):
    """The stiffest case (Eq. 90, K_D = 400) at h = 1, 0.5, 0.25 ms: differences to h/4 fall by 3 (first order:
    (h − h/4)/(h/2 − h/4) = 3; measured max|Δv_s| 5.1e-5, 1.7e-5 m/s) and the mean squares agree to 1 %
    (measured 0.3 %); no oscillation of the explicit acceleration loop.  Eq. (104) at K_D = 25 and 1 / 0.5 ms:
    mean squares within 1 % (measured 0.3 %)."""
    runs = {h: run(fmus, "disturbed", ctl={"KD": 400.0}, h=h)[0] for h in (1e-3, 5e-4, 2.5e-4)}
    fine = runs[2.5e-4]
    d = [float(np.abs(runs[h]["slave.v_s"] - fine["slave.v_s"][:: round(h / 2.5e-4)]).max()) for h in (1e-3, 5e-4)]
    assert 2.0 < d[0] / d[1] < 4.5, d
    assert d[0] < 3e-3 * np.abs(fine["master.v_m"]).max(), d
    ms = np.array([mean_squares(runs[h], 10.0) for h in (1e-3, 5e-4, 2.5e-4)])
    assert (np.abs(ms / ms[-1] - 1.0) < 0.01).all(), ms
    ms_u = np.array([mean_squares(run(fmus, "unparam", ctl={"KD": 25.0}, h=h)[0], 10.0) for h in (1e-3, 5e-4)])
    assert (np.abs(ms_u[0] / ms_u[1] - 1.0) < 0.01).all(), ms_u


def test_design_ii_without_disturbance_errors_vanish(fmus):
    """Eq. (90) with the environment equal to the nominal model (Δ_θ = Δ_M = 0, Theorem 5: e, ė → 0): the mean
    square of ė is 1e-5 of the disturbed one and is the co-simulation's O(h) floor — it falls 4× when h halves
    (measured 2.1e-10 at 1 ms, 5.3e-11 at 0.5 ms, against 1.8e-5 with the disturbance)."""
    r, _ = run(fmus, "disturbed", ctl={"KD": 100.0})
    ms_dist = mean_squares(r, 10.0)
    exact = [
        mean_squares(run(fmus, "disturbed", ctl={"KD": 100.0}, env=NOMINAL_ENV, h=h)[0], 10.0) for h in (1e-3, 5e-4)
    ]
    assert exact[0][1] < 1e-4 * ms_dist[1] and exact[0][0] < 1e-4 * ms_dist[0], (exact, ms_dist)
    for k in (0, 1):
        assert 3.0 < exact[0][k] / exact[1][k] < 5.0, exact  # second order in the mean square: O(h) errors


def test_design_i_param_tv_errors_go_to_zero(fmus):
    """Eq. (97) with (100–101), no disturbance (Theorem 6): V of Eq. (99) non-increasing (1 s window maxima;
    V̇ = −(B + K_D) s²), V(20 s) < 1e-2 V(0) (measured 7e-3), max|ė| and max|e| over the last 2 s < 1/20 of the
    first second's (measured 1/30 and 1/42), second-half mean squares tiny (measured e² 4.2e-11, ė² 4.0e-9)."""
    r, doc = run(fmus, "param")
    T = doc["stop_time"]
    check_bounded(r)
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
