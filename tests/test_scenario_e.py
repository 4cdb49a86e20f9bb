"""Scenario (e): the modelgen two-link arm as the slave of a delayed, unilateral teleoperator (9 FMUs).

Two operators (Eq. 60) drive two 1-DOF masters (Eq. 56); their x_m, v_m, a_m reach the arm's Slotine–Li
controller (Eqs. 13–14) through three delay channels (T = 0.1 s) as q_d, q̇_d, q̈_d of joints 1 and 2; the
backward directions carry q, q̇ and e back.  Checked against independent computations:

* the masters against the closed-form solution of (M_m + M_h) ẍ + (B_m + B_h) ẋ + (K_m + K_h) x = F_h*(t);
* the channels: q_d(t_k) = x_m(t_k − T) bit for bit (and q(t_k − T) at the master side);
* the arm against a monolithic SciPy simulation of the continuous-time closed loop (closed-form two-link
  dynamics and regressor of ERRATA.md, Slotine–Li law, the delayed closed-form master motion as reference),
  with first-order convergence in the macro step;
* the Slotine–Li theorem: e → 0, V = ½(sᵀDs + θ̃ᵀΓθ̃) (recomputed here) non-increasing, ‖θ̃(t)‖ ≤ √(2V(0)/Γ).
"""

from __future__ import annotations

import itertools
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import EXAMPLES, ROOT
from fmpy.model_description import read_model_description
from scipy.integrate import solve_ivp

import cosim
import modelgen
from modelgen.fmu.build import build_fmu
from modelgen.fmu.channel import channel_component
from modelgen.fmu.controllers import controller_component
from modelgen.fmu.plant import plant_component
from modelgen.fmu.robot_models import RobotModels
from modelgen.fmu.teleop import human_operator_component, master_component

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
SYSTEM = ROOT / "examples" / "systems" / "teleop_e_two_link_slave.yaml"
JOINTS = (1, 2)
CHANNELS = ("channel_x", "channel_v", "channel_a")


def value(system: cosim.System, comp: str, name: str) -> float:
    """A parameter of a component: the system file's value, else the FMU's start value."""
    spec = system.components[comp]
    if name in spec.parameters:
        return spec.parameters[name]
    md = read_model_description(str(spec.fmu))
    return float(next(v.start for v in md.modelVariables if v.name == name))


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The shipped system with FMUs built here, run at its step h and at h/2; plus the parsed system."""
    out = tmp_path_factory.mktemp("scenario_e")
    robot = modelgen.load_robot(EXAMPLES / "planar2.yaml")
    models = RobotModels.derive(robot)
    comps = {
        "teleop_operator_sine": human_operator_component("sine"),
        "teleop_master": master_component(),
        "channel_delay_strict": channel_component(delay_min_positive=True),
        "planar2_slotine_li": controller_component(models, "slotine_li"),
        "planar2_plant": plant_component(models),
    }
    for name, comp in comps.items():
        build_fmu(comp, 2, out / f"{name}.fmu")
    doc = yaml.safe_load(SYSTEM.read_text())
    for spec in doc["components"].values():
        spec["fmu"] = str(out / Path(spec["fmu"]).name)
    results = {}
    for factor in (1, 2):
        variant = yaml.safe_load(yaml.safe_dump(doc))
        variant["step"] = doc["step"] / factor
        for c in CHANNELS:
            variant["components"][c]["parameters"]["min_step"] = variant["step"]
        path = out / f"e_{factor}.yaml"
        path.write_text(yaml.safe_dump(variant))
        system = cosim.load_system(path)
        results[factor] = (system, cosim.run(system))
    return results


# ---------------------------------------------------------------------------------------------------------------
# independent models


def master_closed_form(M: float, B: float, K: float, A: float, f: float):
    """x, v, a of M ẍ + B ẋ + K x = A sin(2πft) from rest at t = 0 (and at rest before)."""
    w = 2 * np.pi * f
    a_p, b_p = np.linalg.solve([[K - M * w * w, -B * w], [B * w, K - M * w * w]], [A, 0.0])
    lam = np.roots([M, B, K]).astype(complex)
    c = np.linalg.solve(np.array([[1, 1], [lam[0], lam[1]]]), [-b_p, -a_p * w])

    def motion(t):
        t = np.asarray(t, float)
        ex = np.exp(np.multiply.outer(t, lam))
        x = np.real(a_p * np.sin(w * t) + b_p * np.cos(w * t) + ex @ c)
        v = np.real(a_p * w * np.cos(w * t) - b_p * w * np.sin(w * t) + ex @ (c * lam))
        acc = (A * np.sin(w * t) - B * v - K * x) / M
        on = t > 0
        return np.where(on, x, 0.0), np.where(on, v, 0.0), np.where(on, acc, 0.0)

    return motion


class TwoLink:
    """The two-link arm of the paper in closed form (ERRATA.md: D, C, φ, Y and θ*)."""

    def __init__(self, p: dict[str, float]):
        self.p = p
        M1, M2, l1, lc1, lc2, I1, I2, g = (p[k] for k in ("M1", "M2", "l1", "lc1", "lc2", "I1", "I2", "g"))
        self.theta = np.array(
            [M1 * lc1**2, M2 * l1**2, M2 * lc2**2, M2 * l1 * lc2, I1, I2, M1 * lc1 * g, M2 * l1 * g, M2 * lc2 * g]
        )

    def D(self, q):
        th = self.theta
        c2 = np.cos(q[1])
        d11 = th[0] + th[1] + th[2] + 2 * th[3] * c2 + th[4] + th[5]
        d12 = th[2] + th[3] * c2 + th[5]
        d22 = th[2] + th[5]
        return np.array([[d11, d12], [d12, d22]])

    def forward(self, q, qd, tau):
        return np.linalg.solve(self.D(q), tau - self.Y(q, qd, qd, np.zeros(2)) @ self.theta)

    @staticmethod
    def Y(q, qd, v, vd):
        c1, c2, s2, c12 = np.cos(q[0]), np.cos(q[1]), np.sin(q[1]), np.cos(q[0] + q[1])
        return np.array(
            [
                [
                    vd[0],
                    vd[0],
                    vd[0] + vd[1],
                    c2 * (2 * vd[0] + vd[1]) - s2 * (qd[1] * v[0] + (qd[0] + qd[1]) * v[1]),
                    vd[0],
                    vd[0] + vd[1],
                    c1,
                    c1,
                    c12,
                ],
                [0, 0, vd[0] + vd[1], c2 * vd[0] + s2 * qd[0] * v[0], 0, vd[0] + vd[1], 0, 0, c12],
            ]
        )


def test_closed_form_arm_matches_modelgen():
    """Guard of the reference itself: the closed forms against modelgen's numeric model (independent paths)."""
    num = modelgen.numeric(modelgen.derive(modelgen.load_robot(EXAMPLES / "planar2.yaml")), M2=2.0)
    arm = TwoLink({"M1": 1.0, "M2": 2.0, "l1": 1.0, "lc1": 0.5, "lc2": 0.5, "I1": 0.083333, "I2": 0.083333, "g": 9.81})
    rng = np.random.default_rng(5)
    for _ in range(5):
        q, qd, tau = rng.normal(size=(3, 2))
        np.testing.assert_allclose(arm.D(q), num.D(q), atol=1e-12)
        np.testing.assert_allclose(arm.forward(q, qd, tau), num.forward_dynamics(q, qd, tau), atol=1e-10)


def setup(system: cosim.System):
    """Everything the reference needs, read from the system file and the FMUs' defaults."""
    T = value(system, "channel_x", "delay")
    masters = []
    for j in JOINTS:
        M = value(system, f"master{j}", "M_m") + value(system, f"operator{j}", "M_h")
        B = value(system, f"master{j}", "B_m") + value(system, f"operator{j}", "B_h")
        K = value(system, f"master{j}", "K_m") + value(system, f"operator{j}", "K_h")
        assert value(system, f"operator{j}", "t_start") == 0.0
        A, f = value(system, f"operator{j}", "amplitude"), value(system, f"operator{j}", "frequency")
        masters.append(master_closed_form(M, B, K, A, f))
    names = ("M1", "M2", "l1", "lc1", "lc2", "I1", "I2", "g")
    arm = TwoLink({k: value(system, "arm", k) for k in names})
    ctrl = {
        "Lambda": np.array([value(system, "controller", f"Lambda[{i}]") for i in JOINTS]),
        "KD": np.array([value(system, "controller", f"KD[{i}]") for i in JOINTS]),
        "Gamma": np.array([value(system, "controller", f"Gamma[{k}]") for k in range(1, 10)]),
        "theta0": np.array([value(system, "controller", f"theta_hat0[{k}]") for k in range(1, 10)]),
    }
    # the controller's own model copy is the true arm (so that its V uses the true theta)
    assert all(value(system, "controller", k) == arm.p[k] for k in names)
    q0 = np.array([value(system, "arm", f"q0[{i}]") for i in JOINTS])
    qd0 = np.array([value(system, "arm", f"qd0[{i}]") for i in JOINTS])
    return T, masters, arm, ctrl, q0, qd0


@pytest.fixture(scope="module")
def reference(runs):
    """The monolithic continuous-time closed loop: arm + Slotine–Li + delayed closed-form master motion."""
    system, result = runs[1]
    T, masters, arm, ctrl, q0, qd0 = setup(system)
    Lam, KD, Gam = ctrl["Lambda"], ctrl["KD"], ctrl["Gamma"]

    def desired(t):
        x, v, a = zip(*(m(t - T) for m in masters))
        return np.array(x), np.array(v), np.array(a)

    def rhs(t, z):
        q, qd, th = z[:2], z[2:4], z[4:]
        q_d, qd_d, qdd_d = desired(t)
        e, de = q - q_d, qd - qd_d
        v, vd = qd_d - Lam * e, qdd_d - Lam * de
        s = qd - v
        Y = arm.Y(q, qd, v, vd)
        return np.concatenate([qd, arm.forward(q, qd, Y @ th - KD * s), -(Y.T @ s) / Gam])

    sol = solve_ivp(
        rhs,
        (0.0, system.stop_time),
        np.concatenate([q0, qd0, ctrl["theta0"]]),
        t_eval=result.time,
        method="DOP853",
        rtol=1e-9,
        atol=1e-11,
    )
    assert sol.success
    q_d = desired(result.time)[0]
    return {"q": sol.y[:2], "qd": sol.y[2:4], "theta": sol.y[4:], "q_d": q_d}


def lyapunov(system: cosim.System, q, qd, q_d, qd_d, theta_hat):
    """V = ½(sᵀDs + θ̃ᵀΓθ̃) (Eq. 15) with the closed-form D and the true θ; also s."""
    _, _, arm, ctrl, _, _ = setup(system)
    s = qd - (qd_d - ctrl["Lambda"][:, None] * (q - q_d))
    D = np.array([arm.D(q[:, k]) for k in range(q.shape[1])])
    tilde = theta_hat - arm.theta[:, None]
    V = 0.5 * np.einsum("ik,kij,jk->k", s, D, s) + 0.5 * np.einsum("ik,i,ik->k", tilde, ctrl["Gamma"], tilde)
    return V, s, tilde, ctrl


def series(r: cosim.Result, pattern: str, count: int = 2) -> np.ndarray:
    return np.array([r[pattern.format(i)] for i in range(1, count + 1)])


# ---------------------------------------------------------------------------------------------------------------
# claims


def test_system_has_the_expected_shape(runs):
    system, result = runs[1]
    assert len(system.components) == 9
    assert result.fmu_steps == 9 * result.macro_steps


def test_masters_follow_the_closed_form_and_converge_at_first_order(runs):
    errors = {}
    for factor, (system, r) in runs.items():
        _, masters, *_ = setup(system)
        errors[factor] = []
        for j, motion in zip(JOINTS, masters):
            x, v, _ = motion(r.time)
            err = np.abs(r[f"master{j}.x_m"] - x).max()
            assert err < 1e-3 * np.abs(x).max(), (j, err)  # measured 1.6e-4 and 3.1e-4 relative at 1 ms
            assert np.abs(r[f"master{j}.v_m"] - v).max() < 2e-3 * np.abs(v).max()  # measured 7e-4, 8e-4
            errors[factor].append(err)
    for e1, e2 in zip(errors[1], errors[2]):
        assert 1.7 < e1 / e2 < 2.3, (e1, e2)  # first order in h: the operator's a_m is one step old


def test_channels_delay_exactly_by_T(runs):
    """q_d(t_k) = x_m(t_k − T) bit for bit; initial value 0 before the first sample arrives; backward likewise."""
    for system, r in runs.values():
        T = value(system, "channel_x", "delay")
        k = round(T / system.step)
        assert k * system.step == pytest.approx(T, abs=1e-12)
        for j in JOINTS:
            for chan, src in (("channel_x", "x_m"), ("channel_v", "v_m"), ("channel_a", "a_m")):
                out = r[f"{chan}.fwd_out[{j}]"]
                np.testing.assert_array_equal(out[k:], r[f"master{j}.{src}"][:-k])
                np.testing.assert_array_equal(out[:k], 0.0)
            for chan, src in (
                ("channel_x", f"arm.q[{j}]"),
                ("channel_v", f"arm.qd[{j}]"),
                ("channel_a", f"controller.e[{j}]"),
            ):
                back = r[f"{chan}.bwd_out[{j}]"]
                np.testing.assert_array_equal(back[k:], r[src][:-k])
                np.testing.assert_array_equal(back[:k], 0.0)


def test_arm_tracks_the_delayed_master(runs, reference):
    system, r = runs[1]
    t = r.time
    q, q_d = series(r, "arm.q[{}]"), series(r, "channel_x.fwd_out[{}]")
    e = np.abs(q - q_d)
    e_ref = np.abs(reference["q"] - reference["q_d"])
    first, last = e[:, t < 1.0].max(axis=1), e[:, t >= system.stop_time - 1.0].max(axis=1)
    first_ref, last_ref = e_ref[:, t < 1.0].max(axis=1), e_ref[:, t >= system.stop_time - 1.0].max(axis=1)
    # measured (rad): first second 0.3, 0.2 (the initial offset q0); last second 3.7e-4, 7.7e-4
    # (reference 3.7e-4, 7.4e-4)
    np.testing.assert_allclose(first, first_ref, rtol=1e-12)
    np.testing.assert_allclose(last, last_ref, rtol=0.1)
    assert np.all(last < first / 100), (first, last)
    # the error is the controller's e output, and the whole motion agrees with the monolithic solution
    np.testing.assert_allclose(q - q_d, series(r, "controller.e[{}]"), atol=1e-15)
    assert np.abs(q - reference["q"]).max() < 5e-3  # measured 2.5e-3 rad (in the first transient)
    assert np.abs(q - reference["q"])[:, t >= system.stop_time - 1.0].max() < 3e-4  # measured 1.0e-4


def test_co_simulation_converges_to_the_monolithic_solution(runs, reference):
    """Halving the macro step halves the distance to the SciPy solution (ZOH torque and held references)."""
    dist = {}
    for factor, (_, r) in runs.items():
        stride = factor
        q = series(r, "arm.q[{}]")[:, ::stride]
        th = series(r, "controller.theta_hat[{}]", 9)[:, ::stride]
        dist[factor] = (np.abs(q - reference["q"]).max(), np.abs(th - reference["theta"]).max())
    # measured: q 2.5e-3 -> 1.2e-3 rad, theta_hat 0.37 -> 0.18
    for d1, d2 in zip(dist[1], dist[2]):
        assert 1.7 < d1 / d2 < 2.3, dist


def test_lyapunov_function_decreases_and_bounds_the_estimates(runs, reference):
    system, r = runs[1]
    t = r.time
    q, qd = series(r, "arm.q[{}]"), series(r, "arm.qd[{}]")
    q_d, qd_d = series(r, "channel_x.fwd_out[{}]"), series(r, "channel_v.fwd_out[{}]")
    theta_hat = series(r, "controller.theta_hat[{}]", 9)
    V, s, tilde, ctrl = lyapunov(system, q, qd, q_d, qd_d, theta_hat)
    np.testing.assert_allclose(r["controller.V"], V, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(r["controller.s[1]"], s[0], atol=1e-13)
    # V non-increasing: window maxima strictly decreasing, never above V(0)
    # measured window maxima 6.47, 3.87, 1.82, 1.65, 1.54, 1.24, 1.23, 1.22, 1.221, 1.2208
    windows = [V[(t >= a) & (t < a + 1.0)].max() for a in np.arange(0.0, system.stop_time, 1.0)]
    assert all(b < a for a, b in itertools.pairwise(windows)), windows
    assert V.max() <= V[0] * (1 + 1e-9)
    # the theorem's bound on the estimates: θ̃ᵀΓθ̃ ≤ 2 V(0)
    assert np.all(np.einsum("ik,i,ik->k", tilde, ctrl["Gamma"], tilde) <= 2 * V[0] * (1 + 1e-9))
    # and V is the continuous-time one: against V of the monolithic solution
    T, masters, *_ = setup(system)
    qd_d_ref = np.array([m(t - T)[1] for m in masters])
    V_ref, *_ = lyapunov(system, reference["q"], reference["qd"], reference["q_d"], qd_d_ref, reference["theta"])
    assert np.abs(V - V_ref).max() < 0.05 * V[0]  # measured 0.135 (0.065 at h/2) with V(0) = 6.47


def test_base_parameters_converge(runs, reference):
    """The reference (a sine force of 0.3 Hz on master 1, 0.5 Hz on master 2) excites the arm enough that the five
    identifiable combinations θ1+θ2+θ5, θ3+θ6, θ4, θ7+θ8, θ9 (ERRATA) approach the loaded arm's values."""
    system, r = runs[1]
    _, _, arm, ctrl, _, _ = setup(system)
    P = np.zeros((5, 9))
    for row, cols in enumerate(((0, 1, 4), (2, 5), (3,), (6, 7), (8,))):
        P[row, list(cols)] = 1.0
    theta_hat = series(r, "controller.theta_hat[{}]", 9)
    start = np.abs(P @ (ctrl["theta0"] - arm.theta))
    end = np.abs(P @ (theta_hat[:, -1] - arm.theta))
    end_ref = np.abs(P @ (reference["theta"][:, -1] - arm.theta))
    # measured start 1.0, 0.25, 0.5, 9.8, 4.9; end 0.011, 0.022, 0.005, 0.030, 0.087
    assert np.all(end < start / 5), (start, end)
    assert np.all(end_ref < start / 5), (start, end_ref)
