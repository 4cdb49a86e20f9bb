"""DC-motor drive (Eqs. 45–50): the linearisation of `modelgen linearize`, the voltage-driven plant FMU, the
motor-angle PD FMU (Eq. 47) and the `pd_joint` checks of `cosim check`.

Independent numbers: the Jacobians against central finite differences of the numeric forward dynamics and
against the two-link arm's closed form at rest (∂q̈/∂q = −(D + J)⁻¹ ∂φ/∂q with the ERRATA's φ); the voltage plant
against the torque plant driven by K_m/(r R) V_a; the PD's outputs against Eq. (47) by hand.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from conftest import EXAMPLES
from fmpy.fmi1 import FMICallException
from fmu_driver import FmuDriver

import modelgen
from modelgen.evaluation.linearize import operating_point
from modelgen.fmu.build import build_fmu
from modelgen.fmu.joint_pd import default_gains, joint_pd_component
from modelgen.fmu.plant import plant_component
from modelgen.fmu.robot_models import RobotModels

MOTORS = EXAMPLES / "planar2_motors.yaml"


@pytest.fixture(scope="module")
def models():
    return RobotModels.derive(modelgen.load_robot(MOTORS))


@pytest.fixture(scope="module")
def fmus(models, tmp_path_factory):
    out = tmp_path_factory.mktemp("motor")
    return {
        "torque": build_fmu(plant_component(models), 2, out / "torque.fmu"),
        "voltage": build_fmu(plant_component(models, voltage=True), 2, out / "voltage.fmu"),
        "pd": build_fmu(joint_pd_component(models), 2, out / "pd.fmu"),
    }


def test_jacobians_equal_finite_differences_of_the_forward_dynamics(models):
    model = models.parametrized
    num = modelgen.numeric(model)
    q, qd, tau = np.array([0.3, -0.7]), np.array([0.4, -0.2]), np.array([3.0, -1.0])
    op = operating_point(model, q, qd, tau)
    A, B = np.array(op["A"]), np.array(op["B"])
    eps = 1e-6

    def f(x, u):
        return np.concatenate([x[2:], num.forward_dynamics(x[:2], x[2:], u)])

    x = np.concatenate([q, qd])
    A_fd = np.column_stack([(f(x + eps * e, tau) - f(x - eps * e, tau)) / (2 * eps) for e in np.eye(4)])
    B_fd = np.column_stack([(f(x, tau + eps * e) - f(x, tau - eps * e)) / (2 * eps) for e in np.eye(2)])
    np.testing.assert_allclose(A, A_fd, rtol=1e-7, atol=1e-7)
    np.testing.assert_allclose(B, B_fd, rtol=1e-7, atol=1e-9)


def test_at_rest_the_jacobian_is_the_closed_form_of_the_two_link_arm(models):
    """At rest with the holding torque, ∂q̈/∂q = −(D + J)⁻¹ ∂φ/∂q, ∂q̈/∂q̇ = −(D + J)⁻¹ B̄ (no Coriolis at q̇ = 0),
    B = [0; (D + J)⁻¹]; φ and D from the ERRATA, J = J_m/r², B̄ = (B_m + K_b K_m/R)/r² from the robot file."""
    q1, q2 = 0.3, 0.5
    op = operating_point(models.parametrized, [q1, q2], overrides={"shoulder_r": 0.01})
    M1 = M2 = l1 = 1.0
    lc1 = lc2 = 0.5
    I1 = I2 = 0.083333
    g = 9.81
    d11 = M1 * lc1**2 + M2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * np.cos(q2)) + I1 + I2
    d12 = M2 * (lc2**2 + l1 * lc2 * np.cos(q2)) + I2
    d22 = M2 * lc2**2 + I2
    J = np.array([1e-4 / 0.01**2, 1e-4 / 0.02**2])
    Bbar = np.array([(1e-4 + 0.05 * 0.05 / 1.0) / 0.01**2, (1e-4 + 0.05 * 0.05) / 0.02**2])
    M = np.array([[d11, d12], [d12, d22]]) + np.diag(J)
    # φ = ∂P/∂q with P = (M1 lc1 + M2 l1) g sin q1 + M2 lc2 g sin(q1 + q2)
    phi = np.array(
        [(M1 * lc1 + M2 * l1) * g * np.cos(q1) + M2 * lc2 * g * np.cos(q1 + q2), M2 * lc2 * g * np.cos(q1 + q2)]
    )
    s1, s12 = np.sin(q1), np.sin(q1 + q2)
    dphi = np.array(
        [[-(M1 * lc1 + M2 * l1) * g * s1 - M2 * lc2 * g * s12, -M2 * lc2 * g * s12], [-M2 * lc2 * g * s12] * 2]
    )
    Minv = np.linalg.inv(M)
    A = np.array(op["A"])
    np.testing.assert_allclose(op["phi"], phi, rtol=1e-5)
    np.testing.assert_allclose(op["dphi_dq"], dphi, rtol=1e-5)
    np.testing.assert_allclose(A[:2], np.hstack([np.zeros((2, 2)), np.eye(2)]), atol=0)
    np.testing.assert_allclose(A[2:, :2], -Minv @ dphi, rtol=1e-5)
    np.testing.assert_allclose(A[2:, 2:], -Minv @ np.diag(Bbar), rtol=1e-5)
    np.testing.assert_allclose(np.array(op["B"])[2:], Minv, rtol=1e-5)
    gain = np.array([0.05 / (0.01 * 1.0), 0.05 / (0.02 * 1.0)])  # K_m/(r R)
    np.testing.assert_allclose(np.array(op["B_voltage"])[2:], Minv * gain, rtol=1e-5)


def test_the_command_prints_json_and_rejects_bad_input():
    run = [sys.executable, "-m", "modelgen", "linearize", str(MOTORS)]
    ok = subprocess.run([*run, "--q", "0.1", "0.2", "--set", "elbow_r=0.04"], capture_output=True, text=True)
    data = json.loads(ok.stdout)
    assert data["motors"][1]["r"] == 0.04 and len(data["A"]) == 4 and data["qdd"] == pytest.approx([0, 0], abs=1e-12)
    for extra, field in ((["--q", "0.1"], "--q: expected 2 numbers"), (["--q", "0", "0", "--set", "nope=1"], "--set")):
        bad = subprocess.run([*run, *extra], capture_output=True, text=True)
        assert bad.returncode == 2 and field in bad.stderr and bad.stderr.count("\n") == 1, bad.stderr


def test_the_voltage_plant_is_the_torque_plant_driven_by_km_over_r_r(fmus):
    """Same parameters off their defaults (q0, a motor constant, the H3 lag): V_a = (r R / K_m) τ gives the torque
    plant's trajectory; θ_m = q/r, θ̇_m = q̇/r, i_a = (V_a − K_b θ̇_m)/R."""
    r, R, Km, Kb = 1 / 50, 1.3, 0.06, 0.05
    start = {"q0[1]": 0.2, "q0[2]": -0.4, "shoulder_R": R, "shoulder_Km": Km, "h3_gain": 0.5}
    torque, voltage = FmuDriver(fmus["torque"], start), FmuDriver(fmus["voltage"], start)
    tau = np.array([2.0, -0.5])
    V = tau * np.array([r * R / Km, r * 1.0 / 0.05])
    for _ in range(200):
        torque.set({"tau[1]": tau[0], "tau[2]": tau[1]})
        voltage.set({"V_a[1]": V[0], "V_a[2]": V[1]})
        torque.step(1e-3)
        voltage.step(1e-3)
    names = ["q[1]", "q[2]", "qd[1]", "qd[2]", "tau_applied[1]"]
    np.testing.assert_allclose(voltage.get(names), torque.get(names), rtol=1e-12, atol=1e-14)
    q, qd = voltage.get(["q[1]", "q[2]"]), voltage.get(["qd[1]", "qd[2]"])
    np.testing.assert_allclose(voltage.get(["theta_m[1]", "theta_m[2]"]), q / r, rtol=1e-14)
    np.testing.assert_allclose(voltage.get(["thetad_m[1]", "thetad_m[2]"]), qd / r, rtol=1e-14)
    i_a = (V - np.array([Kb, 0.05]) * qd / r) / np.array([R, 1.0])
    np.testing.assert_allclose(voltage.get(["i_a[1]", "i_a[2]"]), i_a, rtol=1e-12)
    torque.close()
    voltage.close()


def test_motor_pd_is_eq47_and_its_defaults_place_the_roots(fmus, models):
    pd = FmuDriver(fmus["pd"], {"Kp[1]": 7.5, "Kd[2]": 0.2, "theta_d[1]": 3.0, "theta_d[2]": -1.0})
    pd.set({"theta_m[1]": 1.0, "theta_m[2]": 0.5, "thetad_m[1]": 2.0, "thetad_m[2]": -4.0})
    kp, kd = default_gains(models)
    V = pd.get(["V_a[1]", "V_a[2]", "e[1]", "e[2]"])
    np.testing.assert_allclose(V, [7.5 * 2.0 - kd[0] * 2.0, kp[1] * -1.5 - 0.2 * -4.0, 2.0, -1.5], rtol=1e-14)
    pd.close()
    # the defaults: Ω(s) = J_eff s² + (B_eff + K̄ K_d) s + K̄ K_p (Eq. 48) with both roots at −20 rad/s at q = 0
    D = modelgen.numeric(models.model).D([0.0, 0.0])
    for k in range(2):
        J_eff, B_eff, K_bar = 1e-4 + (1 / 50) ** 2 * D[k, k], 1e-4 + 0.05 * 0.05 / 1.0, 0.05
        np.testing.assert_allclose(np.roots([J_eff, B_eff + K_bar * kd[k], K_bar * kp[k]]), [-20.0, -20.0], rtol=1e-6)
    with pytest.raises(FMICallException):
        FmuDriver(fmus["pd"], {"Kp[2]": 0.0})
    with pytest.raises(ValueError, match="actuator"):
        joint_pd_component(RobotModels.derive(modelgen.load_robot(EXAMPLES / "planar2.yaml")))


def test_pd_joint_quick_checks_pass(check_fmus):
    from cosim.verify import Context
    from cosim.verify.pd_joint import GROUPS, step_run

    quick = next(g for g in GROUPS if g.name == "pd_joint.quick")
    ctx = Context(check_fmus, robots=EXAMPLES)
    checks = quick.run(ctx)
    assert len(checks) == 4 and all(c.passed for c in checks), [c.line() for c in checks if not c.passed]
    # the paper's printed sign, e_ss = −r d̄/(K̄ K_p), is not what the co-simulation shows (ERRATA)
    run = step_run(ctx, "planar2_motors", np.array([0.3, 0.4]), np.array([0.02, -0.01]))
    j = run.loops[0]
    printed = -j.r * run.op_end["phi"][0] / (j.K_bar * j.Kp)
    assert abs(run.e[-1, 0] - printed) > 1.0 * abs(printed)
    assert abs(run.e[-1, 0] + printed) < 1e-6 * abs(printed)


@pytest.mark.parametrize("joint,index", [("shoulder", 1), ("elbow", 2)])
def test_a_non_positive_armature_resistance_is_refused_naming_its_joint(fmus, capsys, joint, index):
    """R ≤ 0 on one motor: initialisation fails with a logged error that names R of that joint (R[index]), the
    value set, and nothing is stepped."""
    with pytest.raises(FMICallException):
        FmuDriver(fmus["voltage"], {f"{joint}_R": -0.5})
    log = capsys.readouterr().out
    assert f"the armature resistance R must be positive (R[{index}] = -0.5)" in log, log
