"""Controller FMUs: conformance, and closed loops with the plant FMU (paper's two-link arm)."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
from conftest import EXAMPLES
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu
from fmu_driver import FmuDriver

import modelgen
from modelgen.fmu.build import build_fmu
from modelgen.fmu.controllers import LAWS, controller_component
from modelgen.fmu.plant import plant_component
from modelgen.fmu.robot_models import RobotModels

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
CASES = [(law, "eq27") for law in LAWS] + [("robust_unmodeled", "eq41"), ("robust_unmodeled", "eq44")]


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    out = tmp_path_factory.mktemp("controllers")
    result = {}
    for name in ("planar2", "planar2_payload"):
        robot = modelgen.load_robot(EXAMPLES / f"{name}.yaml")
        models = RobotModels.derive(robot)
        result[name, "plant"] = build_fmu(plant_component(models), 2, out / f"{name}_plant.fmu")
    robot = modelgen.load_robot(EXAMPLES / "planar2.yaml")
    models = RobotModels.derive(robot)
    for law, structure in CASES:
        comp = controller_component(models, law, structure)
        for version in (2, 3):
            result[law, structure, version] = build_fmu(comp, version, out / f"fmi{version}" / f"{law}_{structure}.fmu")
    return result


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("law,structure", CASES)
def test_controller_fmus_validate(built, law, structure, version):
    assert validate_fmu(str(built[law, structure, version])) == []


def desired(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q_d = (0.5 sin t, 0.3 sin 2t) and its derivatives."""
    return (
        np.array([0.5 * np.sin(t), 0.3 * np.sin(2 * t)]),
        np.array([0.5 * np.cos(t), 0.6 * np.cos(2 * t)]),
        np.array([-0.5 * np.sin(t), -1.2 * np.sin(2 * t)]),
    )


def closed_loop(plant_path, controller_path, T: float, h: float = 1e-3, controller_start=None, plant_start=None):
    """Gauss–Seidel loop: plant outputs → controller → torque → plant; returns time series."""
    n = 2
    qd0 = desired(0.0)
    plant = FmuDriver(plant_path, {"q0[1]": 0.2, "q0[2]": -0.1, **(plant_start or {})})
    ctl = FmuDriver(controller_path, controller_start or {})
    rec = {"t": [], "e": [], "V": [], "theta_hat": [], "tau": []}
    names_q = [f"q[{i + 1}]" for i in range(n)]
    names_qd = [f"qd[{i + 1}]" for i in range(n)]
    has_theta = any(v.name.startswith("theta_hat[") for v in ctl.md.modelVariables)
    r = sum(1 for v in ctl.md.modelVariables if v.name.startswith("theta_hat["))
    del qd0
    for k in range(round(T / h) + 1):
        t = k * h
        q, qd = plant.get(names_q), plant.get(names_qd)
        q_d, qd_d, qdd_d = desired(t)
        values = {}
        for i in range(n):
            values.update(
                {
                    f"q_d[{i + 1}]": q_d[i],
                    f"qd_d[{i + 1}]": qd_d[i],
                    f"qdd_d[{i + 1}]": qdd_d[i],
                    f"q[{i + 1}]": q[i],
                    f"qd[{i + 1}]": qd[i],
                }
            )
        ctl.set(values)
        tau = ctl.get([f"tau[{i + 1}]" for i in range(n)])
        rec["t"].append(t)
        rec["e"].append(q - q_d)
        rec["V"].append(ctl.get(["V"])[0])
        rec["tau"].append(tau)
        if has_theta:
            rec["theta_hat"].append(ctl.get([f"theta_hat[{j + 1}]" for j in range(r)]))
        if k == round(T / h):
            break
        plant.set({f"tau[{i + 1}]": tau[i] for i in range(n)})
        plant.step(h)
        ctl.step(h)
    plant.close()
    ctl.close()
    return {key: np.array(val) for key, val in rec.items()}


def test_slotine_li_with_wrong_initial_estimates(built):
    """θ̂(0) = 0.5 θ*: V non-increasing (Eq. 15), ‖e‖ < 1e-3 rad after the transient, θ̂ bounded.

    The loop holds the torque over each 1 ms step (ZOH), so V may rise within a
    step by O(h²) (measured: 1.4e-4 at h = 2 ms, 2.6e-5 at 1 ms, early in the
    transient); over 50 ms windows it never rises.
    """
    num = modelgen.numeric(modelgen.derive(modelgen.load_robot(EXAMPLES / "planar2.yaml")))
    theta = num.theta
    start = {f"theta_hat0[{k + 1}]": 0.5 * theta[k] for k in range(len(theta))}
    start.update({f"Gamma[{k + 1}]": 0.1 if k < 6 else 0.002 for k in range(len(theta))})
    res = closed_loop(built["planar2", "plant"], built["slotine_li", "eq27", 2], T=8.0, controller_start=start)
    V = res["V"]
    assert (V[50:] - V[:-50]).max() <= 1e-9 * V[0]
    assert V[-1] < V[0]
    err = np.abs(res["e"][res["t"] > 4.0]).max()
    assert err < 1e-3, err
    assert np.isfinite(res["theta_hat"]).all() and np.abs(res["theta_hat"]).max() < 10 * np.abs(theta).max()
    # the within-step rise is a discretisation effect: it shrinks at least like h² when h halves
    rises = [
        np.diff(
            closed_loop(built["planar2", "plant"], built["slotine_li", "eq27", 2], T=0.1, h=h, controller_start=start)[
                "V"
            ]
        ).max()
        for h in (2e-3, 1e-3)
    ]
    assert rises[1] < rises[0] / 3.5, rises


# -- each controller FMU against the Python reference laws (modelgen.control_laws) ------------------------------
from reference import control_laws as cl  # noqa: E402


def reference_run(law: str, structure: str, num, inputs: list[dict], h: float, gains: dict) -> list[dict]:
    """The same law in Python, fed the same held inputs, with the FMU's sampling rule."""
    n, theta = num.n, num.theta
    th = np.array(gains["theta_hat0"], dtype=float)
    m3 = 0.0
    out = []
    for x in inputs:
        q, qd, q_d, qd_d, qdd_d = (x[k] for k in ("q", "qd", "q_d", "qd_d", "qdd_d"))
        e, _ed, v, vd, s = cl.slotine_li_signals(q, qd, q_d, qd_d, qdd_d, gains["Lambda"])
        Y = num.Y(q, qd, v, vd)
        sigma = 0.0
        if law == "pd":
            u = cl.pd_joint(q, qd, q_d, gains["Kp"], gains["Kd"])
        elif law == "pd_gravity":
            u = cl.pd_gravity(q, qd, q_d, gains["Kp"], gains["Kd"], num.phi(q))
        elif law == "inverse_dynamics":
            M, hb = num.mass_and_bias(q, qd)
            u = cl.inverse_dynamics_control(q, qd, q_d, qd_d, qdd_d, M, hb, gains["chi0"], gains["chi1"])
        elif law == "slotine_li":
            u = cl.slotine_li_torque(Y, th, s, gains["KD"])
        elif law == "robust_sigma":
            m = cl.bounding_signal(qd, v, gains["k0"])
            u = cl.robust_adaptive_torque(Y, th, s, gains["KD"], m)
            sigma = gains["sigma0"]
        else:
            m1, m2 = cl.unmodeled_bounding_signals(gains["k10"], gains["k20"], n, float(np.linalg.norm(qd)), 1.0)
            lam = np.array([gains["lambda1"], gains["lambda2"], gains["lambda3"]])
            if structure == "eq27":
                u = cl.unmodeled_torque(Y, th, s, gains["KD"], m1, m2, m3, gains["lambda3"], gains["delta3"])
            else:
                delta = None if structure == "eq44" else np.array([gains["delta1"], gains["delta2"], gains["delta3"]])
                u = cl.unmodeled_torque_known_bounds(Y, th, s, gains["KD"], (m1, m2, m3), lam, delta)
            sigma = gains["sigma0"] if structure != "eq44" else 0.0
        out.append({"tau": u, "theta_hat": th.copy(), "e": e, "s": s})
        m3 = max(m3, float(np.abs(u).max()))
        if law in ("slotine_li", "robust_sigma", "robust_unmodeled"):
            use_sigma = sigma > 0.0

            def rate(t_, Y=Y, s=s, use_sigma=use_sigma):
                sig = cl.switching_sigma(t_, gains["M_bound"], gains["sigma0"]) if use_sigma else 0.0
                return cl.robust_adaptive_update(Y, s, t_, gains["Gamma"], sig)

            th = cl.rk4_step(rate, th, h)
    del theta
    return out


@pytest.mark.parametrize("law,structure", CASES)
def test_controller_fmu_matches_python_reference(built, law, structure):
    robot = modelgen.load_robot(EXAMPLES / "planar2.yaml")
    num = modelgen.numeric(modelgen.derive(robot))
    n, r = 2, len(num.theta)
    rng = np.random.default_rng(5)
    gains = {
        "Lambda": np.array([4.0, 6.0]),
        "KD": np.array([8.0, 12.0]),
        "Kp": np.array([90.0, 70.0]),
        "Kd": np.array([15.0, 11.0]),
        "chi0": np.array([81.0, 64.0]),
        "chi1": np.array([18.0, 16.0]),
        "Gamma": rng.uniform(0.5, 2.0, r),
        "theta_hat0": num.theta * rng.uniform(0.3, 1.7, r),
        "k0": 0.7,
        "sigma0": 0.4,
        "M_bound": 5.0,
        "k10": 0.3,
        "k20": 0.2,
        "lambda1": np.array([0.4, 0.6]),
        "lambda2": np.array([0.5, 0.3]),
        "lambda3": np.array([0.7, 0.2]),
        "delta1": np.array([0.5, 0.8]),
        "delta2": np.array([0.6, 0.4]),
        "delta3": np.array([2.0, 3.0]),
    }
    h = 0.01
    start = {"solver_step": h} if law in ("slotine_li", "robust_sigma", "robust_unmodeled") else {}
    for key in (
        "Lambda",
        "KD",
        "Kp",
        "Kd",
        "chi0",
        "chi1",
        "lambda1",
        "lambda2",
        "lambda3",
        "delta1",
        "delta2",
        "delta3",
        "Gamma",
        "theta_hat0",
    ):
        for i, value in enumerate(gains[key]):
            start[f"{key}[{i + 1}]"] = float(value)
    for key in ("k0", "sigma0", "M_bound", "k10", "k20"):
        start[key] = gains[key]
    ctl = FmuDriver(built[law, structure, 2], {})
    known = {v.name for v in ctl.md.modelVariables}
    ctl.close()
    ctl = FmuDriver(built[law, structure, 2], {k: v for k, v in start.items() if k in known})
    inputs = [{k: rng.uniform(-1.5, 1.5, n) for k in ("q", "qd", "q_d", "qd_d", "qdd_d")} for _ in range(40)]
    expected = reference_run(law, structure, num, inputs, h, gains)
    adaptive = "theta_hat[1]" in known
    for x, ref in zip(inputs, expected):
        ctl.set({f"{k}[{i + 1}]": x[k][i] for k in x for i in range(n)})
        tau = ctl.get(["tau[1]", "tau[2]"])
        np.testing.assert_allclose(tau, ref["tau"], rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(ctl.get(["e[1]", "e[2]"]), ref["e"], rtol=1e-14, atol=1e-14)
        if "Lambda[1]" in known:
            np.testing.assert_allclose(ctl.get(["s[1]", "s[2]"]), ref["s"], rtol=1e-12, atol=1e-12)
        if adaptive:
            th = ctl.get([f"theta_hat[{k + 1}]" for k in range(r)])
            np.testing.assert_allclose(th, ref["theta_hat"], rtol=1e-10, atol=1e-10)
        ctl.step(h)
    ctl.close()


def test_sigma_modification_with_payload_jump_follows_eq20_trend(built, tmp_path):
    """Payload jump (θ*(t) piecewise constant): bounded, mean error smaller for larger k0 (Eq. 20)."""
    robot = modelgen.load_robot(EXAMPLES / "planar2.yaml")
    models = RobotModels.derive(robot)
    comp = controller_component(models, "robust_sigma")
    path = build_fmu(comp, 2, tmp_path / "sigma.fmu")
    loaded = modelgen.numeric(modelgen.derive(modelgen.load_robot(EXAMPLES / "planar2_payload.yaml")))
    theta_loaded = loaded.theta_at(2.0)
    start = {f"theta_hat0[{k + 1}]": 1.5 * theta_loaded[k] for k in range(9)}
    start.update({f"KD[{i}]": 5.0 for i in (1, 2)})
    start.update({"sigma0": 1.0, "M_bound": 30.0})
    mse, peak = [], []
    for k0 in (0.0, 2.0, 5.0):
        res = closed_loop(built["planar2_payload", "plant"], path, T=4.0, controller_start={**start, "k0": k0})
        window = (res["t"] >= 2.0) & (res["t"] <= 4.0)
        mse.append(float(np.mean(np.sum(res["e"][window] ** 2, axis=1))))
        peak.append(float(np.abs(res["theta_hat"]).max()))
    assert all(np.isfinite(mse)) and max(peak) < 2 * 30.0  # bounded: ‖θ̂‖ stays below 2M
    assert mse[1] < 0.8 * mse[0] and mse[2] < 0.5 * mse[1], mse


@pytest.mark.parametrize("law", ["pd", "pd_gravity", "inverse_dynamics"])
def test_monitored_s_and_V_of_the_non_adaptive_laws_use_their_Lambda(built, law):
    """Λ of the PD and inverse-dynamics FMUs is monitoring only: s = ė + Λe (Eq. 7), V = ½ sᵀ D(q) s (Eq. 15),
    with D from the numeric model; the torque does not change with Λ."""
    num = modelgen.numeric(modelgen.derive(modelgen.load_robot(EXAMPLES / "planar2.yaml")))
    q, qd, q_d, qd_d, qdd_d = [0.3, -0.2], [0.5, 0.1], [0.1, 0.2], [-0.3, 0.4], [0.2, -0.1]
    inputs = {}
    for i in range(2):
        inputs.update({f"q[{i + 1}]": q[i], f"qd[{i + 1}]": qd[i], f"q_d[{i + 1}]": q_d[i], f"qd_d[{i + 1}]": qd_d[i]})
        inputs[f"qdd_d[{i + 1}]"] = qdd_d[i]
    taus = []
    for Lambda in (5.0, [2.0, 7.5]):
        lam = np.broadcast_to(np.asarray(Lambda, dtype=float), (2,))
        ctl = FmuDriver(built[law, "eq27", 2], {f"Lambda[{i + 1}]": lam[i] for i in range(2)})
        ctl.set(inputs)
        s = ctl.get(["s[1]", "s[2]"])
        V = ctl.get(["V"])[0]
        taus.append(ctl.get(["tau[1]", "tau[2]"]))
        ctl.close()
        s_expected = np.subtract(qd, qd_d) + lam * np.subtract(q, q_d)
        np.testing.assert_allclose(s, s_expected, rtol=1e-14, atol=1e-15)
        np.testing.assert_allclose(V, 0.5 * s_expected @ num.D(q) @ s_expected, rtol=1e-12)
    np.testing.assert_array_equal(taus[0], taus[1])


@pytest.mark.parametrize(
    "law, structure, bad, boundary",
    [
        ("pd", "eq27", {"Kp[2]": 0.0}, {"Kd[1]": 0.0}),  # Kd = 0: an undamped loop, still a law
        ("pd_gravity", "eq27", {"Kd[1]": -1.0}, {"Kd[2]": 0.0}),
        ("inverse_dynamics", "eq27", {"chi0[1]": -100.0}, {"chi1[1]": 0.0}),
        ("slotine_li", "eq27", {"Lambda[2]": 0.0}, {"KD[1]": 1e-9}),
        ("robust_sigma", "eq27", {"KD[1]": -10.0}, {"sigma0": 0.0}),
        ("robust_unmodeled", "eq27", {"lambda3[1]": 0.0}, {"delta3[2]": 0.0}),  # delta = 0: the sign of Eq. 44
        ("robust_unmodeled", "eq41", {"delta2[1]": -0.01}, {"delta1[1]": 0.0}),
        ("robust_unmodeled", "eq44", {"lambda1[2]": -0.5}, {"Lambda[1]": 0.1}),
    ],
)
def test_gains_the_law_needs_positive_are_checked(built, law, structure, bad, boundary):
    """Initialization ends in an error for a gain the proof needs positive (K_p, chi0, Lambda, K_D, lambda_j)
    or non-negative (K_d, chi1, delta_j); the boundary value of a non-negative gain is accepted."""
    with pytest.raises(FMICallException):
        FmuDriver(built[law, structure, 2], bad)
    FmuDriver(built[law, structure, 2], boundary).close()


@pytest.mark.parametrize("law", ["slotine_li", "robust_sigma"])
def test_theta_star_output_is_eq10_at_the_parameters_set(built, law):
    """θ* (the reference of V and the true value a figure dots under θ̂) is Eq. (10)'s θ at the controller's own
    parameter values, set here off their defaults: M1 lc1², M2 l1², M2 lc2², M2 l1 lc2, I1, I2, M1 lc1 g, …"""
    p = {"M1": 1.7, "M2": 0.8, "l1": 0.9, "lc1": 0.4, "lc2": 0.35, "I1": 0.12, "I2": 0.2, "g": 9.7}
    ctl = FmuDriver(built[law, "eq27", 2], p)
    ctl.set({f"q[{i}]": 0.1 * i for i in (1, 2)})
    got = np.array(ctl.get([f"theta_star[{k}]" for k in range(1, 10)]))
    ctl.step(1e-3)
    after = np.array(ctl.get([f"theta_star[{k}]" for k in range(1, 10)]))
    ctl.close()
    M1, M2, l1, lc1, lc2, I1, I2, g = (p[k] for k in ("M1", "M2", "l1", "lc1", "lc2", "I1", "I2", "g"))
    eq10 = [M1 * lc1**2, M2 * l1**2, M2 * lc2**2, M2 * l1 * lc2, I1, I2, M1 * lc1 * g, M2 * l1 * g, M2 * lc2 * g]
    np.testing.assert_allclose(got, eq10, rtol=1e-15)
    np.testing.assert_array_equal(after, got)  # constant parameters: a constant θ*
