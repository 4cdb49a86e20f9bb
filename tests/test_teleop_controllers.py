"""Teleoperation controller FMUs (Eqs. 58–87): conformance, each FMU against the Python reference of
``modelgen.teleop_laws`` (same random held inputs, same sampling rule, 1e-10), and closed loops with the
plant-side FMUs of ``modelgen.fmu.teleop_bodies``:

- adaptive slave (Eq. 70) + teleop_slave + teleop_environment_constant, x_m(t) a known smooth signal:
  |v_s − v_m| small after the transient, V non-increasing over 50 ms windows (V̇ = −(K_D + B) s²);
- jumping law (Eqs. 76–81) + jumping environment: errors decay after each jump, V (Eq. 78) non-increasing;
- master with the force design (Eq. 72) + operator FMU (+ adaptive slave loop): F_h = F_e to rounding;
- known time-varying parameters (Eq. 84) + smooth environment (Eq. 83): V = ½ M(t) s² decays, errors → small;
- four-channel hybrid matrix (Eq. 68, ERRATA) of Lawrence's transparent design and of the force design.
"""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu
from fmu_driver import FmuDriver

from modelgen import teleop_laws as tl
from modelgen.fmu.build import build_fmu
from modelgen.fmu.teleop_bodies import environment_component, human_operator_component, slave_component
from modelgen.fmu.teleop_controllers import LAWS, teleop_controller_component

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
VERSIONS = (2, 3)


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    out = tmp_path_factory.mktemp("teleop_controllers")
    result = {}
    for law in LAWS:
        comp = teleop_controller_component(law)
        for version in VERSIONS:
            result[law, version] = build_fmu(comp, version, out / f"fmi{version}" / f"{comp.model_identifier}.fmu")
    for key, comp in (
        ("slave", slave_component()),
        ("env_constant", environment_component("constant")),
        ("env_jumping", environment_component("jumping", jumps=2)),
        ("env_smooth", environment_component("smooth")),
        ("operator_sine", human_operator_component("sine")),
    ):
        result[key] = build_fmu(comp, 2, out / f"{comp.model_identifier}.fmu")
    return result


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("law", LAWS)
def test_fmpy_validate(built, law, version):
    assert validate_fmu(str(built[law, version])) == []


def test_model_structure_and_arguments(built):
    from fmpy.model_description import read_model_description

    def deps(law):
        md = read_model_description(str(built[law, 3]))
        return {u.variable.name: sorted(d.name for d in (u.dependencies or [])) for u in md.outputs}

    assert deps("adaptive")["tau_s"] == sorted(["x_m", "v_m", "a_m", "x_s", "v_s"])
    assert deps("adaptive")["theta_hat[1]"] == []
    fd = deps("force_design")
    assert fd["x_m"] == fd["v_m"] == [] and fd["a_m"] == fd["tau_m"] == ["F_e", "F_h_star"]
    assert "F_h" in deps("four_channel")["tau_s"] and "F_e" in deps("four_channel")["tau_m"]
    with pytest.raises(ValueError, match="law"):
        teleop_controller_component("pd")
    for jumps in (0, 1.5, True):
        with pytest.raises(ValueError, match="jumps"):
            teleop_controller_component("jumping", jumps=jumps)
    names = {v.name for v in teleop_controller_component("jumping", jumps=3).variables}
    assert {"t_k[3]", "B_hat_k[4]", "gamma_k[4]", "K_ref[4]"} <= names and "t_k[4]" not in names


def test_bad_parameters_are_rejected(built):
    for law, bad in (("adaptive", {"Gamma[2]": 0.0}), ("jumping", {"t_k[2]": 0.5}), ("force_design", {"M_h": 0.0})):
        with pytest.raises(FMICallException):
            FmuDriver(built[law, 2], bad)


# ---------------------------------------------------------------------------------------------------------------
# each FMU against the Python reference (random held inputs, h = 10 ms)

H = 0.01
N_STEPS = 40


def _slave_inputs(rng):
    return [dict(zip(("x_m", "v_m", "a_m", "x_s", "v_s"), rng.uniform(-1.5, 1.5, 5))) for _ in range(N_STEPS)]


@pytest.mark.parametrize("version", VERSIONS)
def test_adaptive_matches_reference(built, version):
    rng = np.random.default_rng(11)
    Lam, KD = 7.0, 13.0
    Gamma, th, theta = rng.uniform(0.5, 3.0, 3), rng.uniform(0.5, 5.0, 3), rng.uniform(1.0, 4.0, 3)
    start = {"Lambda": Lam, "KD": KD}
    for k in range(3):
        start.update({f"Gamma[{k + 1}]": Gamma[k], f"theta_hat0[{k + 1}]": th[k], f"theta_ref[{k + 1}]": theta[k]})
    fmu = FmuDriver(built["adaptive", version], start)
    for x in _slave_inputs(rng):
        fmu.set(x)
        e, _v, _vd, s, Y = tl.slave_signals(x["x_m"], x["v_m"], x["a_m"], x["x_s"], x["v_s"], Lam)
        got = fmu.get(["tau_s", "e", "s", "V", "theta_hat[1]", "theta_hat[2]", "theta_hat[3]"])
        want = [tl.adaptive_torque(Y, th, s, KD), e, s, tl.adaptive_lyapunov(s, th, theta, Gamma), *th]
        np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-10)
        fmu.step(H)
        th = tl.adaptive_step(th, Y, s, Gamma, H)
    fmu.close()


@pytest.mark.parametrize("version", VERSIONS)
def test_jumping_matches_reference(built, version):
    rng = np.random.default_rng(12)
    Lam, KD, L = 6.0, 9.0, 3
    t_k = [0.1234, 0.2718]  # off the communication grid: the steps containing them are split
    gm, gb, gk = 1.7, rng.uniform(0.5, 3.0, L), rng.uniform(0.5, 3.0, L)
    M_hat, B_hat, K_hat = 1.1, rng.uniform(0.5, 5.0, L), rng.uniform(0.5, 5.0, L)
    M_ref, B_ref, K_ref = 2.2, rng.uniform(1.0, 4.0, L), rng.uniform(1.0, 4.0, L)
    start = {"Lambda": Lam, "KD": KD, "gamma_m": gm, "M_hat0": M_hat, "M_ref": M_ref}
    start.update({f"t_k[{k + 1}]": t for k, t in enumerate(t_k)})
    for i in range(L):
        start.update({f"gamma_b[{i + 1}]": gb[i], f"gamma_k[{i + 1}]": gk[i], f"B_hat0[{i + 1}]": B_hat[i]})
        start.update({f"K_hat0[{i + 1}]": K_hat[i], f"B_ref[{i + 1}]": B_ref[i], f"K_ref[{i + 1}]": K_ref[i]})
    fmu = FmuDriver(built["jumping", version], start)
    names = ["tau_s", "e", "s", "V", "active", *(f"theta_hat[{k}]" for k in (1, 2, 3))]
    names += [f"B_hat_k[{i + 1}]" for i in range(L)] + [f"K_hat_k[{i + 1}]" for i in range(L)]
    t = 0.0
    seen = set()
    for x in _slave_inputs(rng):
        fmu.set(x)
        e, _v, _vd, s, Y = tl.slave_signals(x["x_m"], x["v_m"], x["a_m"], x["x_s"], x["v_s"], Lam)
        i = tl.active_interval(t, t_k)
        seen.add(i)
        want = [
            tl.jumping_torque(t, t_k, M_hat, B_hat, K_hat, Y, s, KD),
            e,
            s,
            tl.jumping_lyapunov(s, M_ref, B_ref, K_ref, M_hat, B_hat, K_hat, gm, gb, gk),
            i + 1,
            *tl.jumping_estimates(t, t_k, M_hat, B_hat, K_hat),
            *B_hat,
            *K_hat,
        ]
        np.testing.assert_allclose(fmu.get(names), want, rtol=1e-10, atol=1e-10)
        fmu.step(H)
        M_hat, B_hat, K_hat = tl.jumping_step(t, H, t_k, M_hat, B_hat, K_hat, Y, s, gm, gb, gk)
        t += H
    assert seen == {0, 1, 2}
    fmu.close()


@pytest.mark.parametrize("version", VERSIONS)
def test_four_channel_matches_reference(built, version):
    rng = np.random.default_rng(13)
    keys = ("Kv_m", "Kx_m", "Kv_s", "Kx_s", "C1_a", "C1_v", "C1_x", "C2", "C3", "C4_a", "C4_v", "C4_x")
    gains = dict(zip(keys, rng.uniform(-3.0, 3.0, len(keys))))
    fmu = FmuDriver(built["four_channel", version], gains)
    for _ in range(N_STEPS):
        sig = dict(zip(("x_m", "v_m", "a_m", "x_s", "v_s", "a_s", "F_h", "F_e"), rng.uniform(-2.0, 2.0, 8)))
        fmu.set(sig)
        np.testing.assert_allclose(
            fmu.get(["tau_m", "tau_s"]), tl.four_channel_torques(sig, gains), rtol=1e-12, atol=1e-12
        )
        fmu.step(H)
    fmu.close()


@pytest.mark.parametrize("version", VERSIONS)
def test_master_force_design_matches_reference(built, version):
    rng = np.random.default_rng(14)
    p = {"M_m": 1.3, "B_m": 2.1, "K_m": 7.0, "M_h": 0.4, "B_h": 6.0, "K_h": 80.0, "x0": 0.05, "v0": -0.1}
    solver_step = 0.004  # 3 RK4 sub-steps per 10 ms step
    fmu = FmuDriver(built["force_design", version], {**p, "solver_step": solver_step})
    x, v = p["x0"], p["v0"]
    for _ in range(N_STEPS):
        Fs, Fe = rng.uniform(-2.0, 2.0, 2)
        fmu.set({"F_h_star": Fs, "F_e": Fe})
        a = tl.force_design_acceleration(x, v, Fs, Fe, p["M_h"], p["B_h"], p["K_h"])
        tau = tl.force_design_torque(x, v, a, Fe, p["M_m"], p["B_m"], p["K_m"])
        np.testing.assert_allclose(fmu.get(["x_m", "v_m", "a_m", "tau_m"]), [x, v, a, tau], rtol=1e-10, atol=1e-10)
        fmu.step(H)
        x, v = tl.force_design_master_step(x, v, Fs, Fe, p["M_h"], p["B_h"], p["K_h"], H, solver_step)
    fmu.close()


KNOWN_TV = {
    "M_s": 1.7, "B_s": 4.0, "K_s": 3.0, "M0": 0.6, "M1": 0.25, "omega_M": 5.0, "B0": 15.0, "B1": 4.0,
    "omega_B": 3.0, "K0": 800.0, "K1": 200.0, "omega_K": 7.0,
}  # fmt: skip


@pytest.mark.parametrize("version", VERSIONS)
def test_known_tv_matches_reference(built, version):
    rng = np.random.default_rng(15)
    Lam, KD = 8.0, 30.0
    fmu = FmuDriver(built["known_tv", version], {"Lambda": Lam, "KD": KD, **KNOWN_TV})
    t = 0.0
    for x in _slave_inputs(rng):
        fmu.set(x)
        e, _v, _vd, s, Y = tl.slave_signals(x["x_m"], x["v_m"], x["a_m"], x["x_s"], x["v_s"], Lam)
        theta, dM = tl.smooth_theta(t, KNOWN_TV)
        want = [tl.known_tv_torque(Y, theta, dM, x["v_s"], s, KD), e, s, 0.5 * theta[0] * s * s, *theta]
        got = fmu.get(["tau_s", "e", "s", "V", "theta[1]", "theta[2]", "theta[3]"])
        np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-10)
        fmu.step(H)
        t += H
    fmu.close()


# ---------------------------------------------------------------------------------------------------------------
# closed loops


def master_signal(t: float) -> tuple[float, float, float]:
    """x_m(t) = 0.02 sin(2π t) + 0.01 sin(5 t) and its derivatives (Assumption A1: bounded with derivatives)."""
    w = 2.0 * math.pi
    return (
        0.02 * math.sin(w * t) + 0.01 * math.sin(5.0 * t),
        0.02 * w * math.cos(w * t) + 0.05 * math.cos(5.0 * t),
        -0.02 * w * w * math.sin(w * t) - 0.25 * math.sin(5.0 * t),
    )


def slave_loop(slave_path, ctl_path, env_path, T: float, ctl_start: dict, env_start: dict | None = None, h=1e-3):
    """Gauss–Seidel: slave outputs → environment F_e, master signal → controller τ_s → slave; step all."""
    slave = FmuDriver(slave_path)
    env = FmuDriver(env_path, env_start or {})
    ctl = FmuDriver(ctl_path, ctl_start)
    rec = {k: [] for k in ("t", "e", "dv", "V", "th")}
    n = round(T / h)
    for k in range(n + 1):
        t = k * h
        x_s, v_s, a_s = slave.get(["x_s", "v_s", "a_s"])
        env.set({"x_s": x_s, "v_s": v_s, "a_s": a_s})
        F_e = env.get(["F_e"])[0]
        x_m, v_m, a_m = master_signal(t)
        ctl.set({"x_m": x_m, "v_m": v_m, "a_m": a_m, "x_s": x_s, "v_s": v_s})
        th_names = (
            ["theta[1]", "theta[2]", "theta[3]"]
            if "theta[1]" in ctl.vr
            else ["theta_hat[1]", "theta_hat[2]", "theta_hat[3]"]
        )
        tau_s, e, V, *th = ctl.get(["tau_s", "e", "V", *th_names])
        rec["t"].append(t)
        rec["e"].append(e)
        rec["dv"].append(v_s - v_m)
        rec["V"].append(V)
        rec["th"].append(th)
        if k == n:
            break
        slave.set({"tau_s": tau_s, "F_e": F_e})
        slave.step(h)
        env.step(h)
        ctl.step(h)
    for f in (slave, env, ctl):
        f.close()
    return {key: np.array(val) for key, val in rec.items()}


def test_adaptive_closed_loop_tracks_and_V_decreases(built):
    """θ̂(0) = θ/2: V non-increasing over 50 ms windows (V̇ = −(K_D + B) s², up to the ZOH of τ_s and the
    one-step lag slave ↔ environment), |v_s − v_m| and |e| small after the transient, θ̂ bounded."""
    theta = np.array([2.5, 25.0, 1000.0])  # teleop_slave (2, 5, 0) + environment (0.5, 20, 1000)
    start = {f"theta_hat0[{k + 1}]": 0.5 * theta[k] for k in range(3)}
    res = slave_loop(built["slave"], built["adaptive", 2], built["env_constant"], 4.0, start)
    V = res["V"]
    assert (V[50:] - V[:-50]).max() <= 1e-9 * V[0], (V[50:] - V[:-50]).max() / V[0]
    assert V[-1] < 0.05 * V[0]
    late = res["t"] > 2.0
    early = res["t"] < 0.5
    assert np.abs(res["dv"][late]).max() < 0.01 * np.abs(res["dv"][early]).max()
    assert np.abs(res["dv"][late]).max() < 2e-3 and np.abs(res["e"][late]).max() < 3e-4
    assert np.isfinite(res["th"]).all() and np.abs(res["th"]).max() < 10 * theta.max()


def test_jumping_closed_loop_errors_decay_after_each_jump(built):
    """Jumping environment B_e, K_e = (10, 500) → (20, 1000) → (30, 1500) at t = 1.5, 3 s, switching times known
    to the controller: after each jump the error transient decays (Theorem 3), and V of Eq. (78) is
    non-increasing over 50 ms windows away from the jumps (V is continuous across a jump in continuous time; the
    co-simulation's one-step lag slave ↔ environment at the discontinuity gives a small rise there, measured
    7e-5 V(0) at h = 1 ms and shrinking with h; elsewhere the ZOH of τ_s leaves at most 3e-9 V(0))."""
    t_k = {"t_k[1]": 1.5, "t_k[2]": 3.0}
    start = {"M_hat0": 1.25, **t_k}
    start.update({f"B_hat0[{i + 1}]": 5.0 for i in range(3)})
    start.update({f"K_hat0[{i + 1}]": 200.0 for i in range(3)})
    res = slave_loop(built["slave"], built["jumping", 2], built["env_jumping"], 4.5, start, env_start=t_k)
    t, dv, e, V = res["t"], np.abs(res["dv"]), np.abs(res["e"]), res["V"]
    rise = V[50:] - V[:-50]
    crosses = np.zeros(rise.shape, dtype=bool)
    for tj in t_k.values():
        crosses |= (t[:-50] < tj) & (t[50:] >= tj)
    assert rise[~crosses].max() <= 1e-8 * V[0], rise[~crosses].max() / V[0]  # ZOH: O(h²) within a step
    assert rise[crosses].max() <= 2e-4 * V[0], rise[crosses].max() / V[0]
    for t0 in (0.0, 1.5, 3.0):
        first = (t >= t0) & (t < t0 + 0.3)
        last = (t >= t0 + 1.2) & (t < t0 + 1.5)
        assert dv[last].max() < 0.25 * dv[first].max(), (t0, dv[first].max(), dv[last].max())
        assert dv[last].max() < 1e-2 and e[last].max() < 1e-3, (t0, dv[last].max(), e[last].max())
    assert np.isfinite(res["th"]).all()


def test_known_tv_closed_loop_with_smooth_environment(built):
    """Eq. (84) with teleop_slave + teleop_environment_smooth (Eq. 83, default parameters on both sides):
    V = ½ M(t) s² decays (Eq. 86), |v_s − v_m| and |e| → small (Theorem 4)."""
    res = slave_loop(built["slave"], built["known_tv", 2], built["env_smooth"], 2.0, {})
    t, dv, e, V = res["t"], np.abs(res["dv"]), np.abs(res["e"]), res["V"]
    # co-simulation effects (ZOH of τ_s, one-step lag slave ↔ environment with a varying M_e): measured 1.4e-8 V(0)
    assert (V[50:] - V[:-50]).max() <= 1e-7 * V[0], (V[50:] - V[:-50]).max() / V[0]
    late = t > 1.0
    assert dv[late].max() < 0.01 * dv[t < 0.1].max() and e[late].max() < 1e-4, (dv[late].max(), e[late].max())


def test_force_design_with_operator_gives_F_h_equal_F_e(built):
    """Operator (sine) ↔ master with the force design ↔ adaptive slave ↔ slave ↔ environment.  F_h (the operator
    FMU's output) equals F_e at every communication point to rounding, the master equation (56) holds with that
    F_h and τ_m, and v_s tracks v_m: asymptotic weak transparency (Eq. 65)."""
    op_p = {"M_h": 0.3, "B_h": 10.0, "K_h": 100.0, "amplitude": 5.0, "frequency": 1.0}
    Mm, Bm, Km = 1.0, 2.0, 3.0
    op = FmuDriver(built["operator_sine"], op_p)
    master = FmuDriver(
        built["force_design", 2], {"M_h": 0.3, "B_h": 10.0, "K_h": 100.0, "M_m": Mm, "B_m": Bm, "K_m": Km}
    )
    ctl = FmuDriver(built["adaptive", 2], {})
    slave = FmuDriver(built["slave"])
    env = FmuDriver(built["env_constant"])
    h, n = 1e-3, 3000
    gap, resid, dv, F = [], [], [], []
    for k in range(n + 1):
        x_s, v_s, a_s = slave.get(["x_s", "v_s", "a_s"])
        env.set({"x_s": x_s, "v_s": v_s, "a_s": a_s})
        F_e = env.get(["F_e"])[0]
        master.set({"F_h_star": op.get(["F_h_star"])[0], "F_e": F_e})
        x_m, v_m, a_m, tau_m = master.get(["x_m", "v_m", "a_m", "tau_m"])
        op.set({"x_m": x_m, "v_m": v_m, "a_m": a_m})
        F_h = op.get(["F_h"])[0]
        ctl.set({"x_m": x_m, "v_m": v_m, "a_m": a_m, "x_s": x_s, "v_s": v_s})
        tau_s = ctl.get(["tau_s"])[0]
        gap.append(F_h - F_e)
        resid.append(Mm * a_m + Bm * v_m + Km * x_m - tau_m - F_h)  # Eq. (56)
        dv.append(v_s - v_m)
        F.append(F_e)
        if k == n:
            break
        slave.set({"tau_s": tau_s, "F_e": F_e})
        for f in (op, master, ctl, slave, env):
            f.step(h)
    for f in (op, master, ctl, slave, env):
        f.close()
    gap, resid, dv, F = map(np.abs, map(np.array, (gap, resid, dv, F)))
    assert F.max() > 0.5  # the environment force is not trivial
    assert gap.max() < 1e-12 * (1.0 + F.max()), gap.max()
    assert resid.max() < 1e-11, resid.max()
    assert dv[2000:].max() < 0.05 * dv[:500].max() + 1e-4, (dv[2000:].max(), dv[:500].max())


# ---------------------------------------------------------------------------------------------------------------
# four-channel hybrid matrix (Eq. 68 with the ERRATA sign of Eq. 59)


@pytest.mark.parametrize("omega", [0.3, 2.0, 17.0])
def test_hybrid_matrix_of_transparent_and_force_designs(omega):
    s = 1j * omega
    Mm, Bm, Km, Ms, Bs, Ks = 1.0, 2.0, 3.0, 2.0, 5.0, 7.0
    g = tl.lawrence_transparent_gains(Mm, Bm, Km, Ms, Bs, Ks, 20.0, 100.0, 50.0, 500.0)

    def Z(M, B, K):
        return M * s + B + K / s

    Zm, Zs = Z(Mm, Bm, Km), Z(Ms, Bs, Ks)
    Cm, Cs = g["Kv_m"] + g["Kx_m"] / s, g["Kv_s"] + g["Kx_s"] / s
    C1 = g["C1_a"] * s + g["C1_v"] + g["C1_x"] / s
    C4 = g["C4_a"] * s + g["C4_v"] + g["C4_x"] / s
    H = tl.hybrid_matrix(s, Zm, Zs, Cm, Cs, C1, g["C2"], g["C3"], C4)
    np.testing.assert_allclose(H, [[0.0, -1.0], [1.0, 0.0]], atol=1e-12)
    # the FMU law realises these operators: a harmonic input gives the same torques as the transfer functions
    x_m, x_s = 0.3 + 0.1j, -0.2 + 0.4j
    sig = {
        "x_m": x_m,
        "v_m": s * x_m,
        "a_m": s * s * x_m,
        "x_s": x_s,
        "v_s": s * x_s,
        "a_s": s * s * x_s,
        "F_h": 0.7,
        "F_e": -0.4,
    }
    tau_m, tau_s = tl.four_channel_torques(sig, g)
    assert abs(tau_m - (-Cm * sig["v_m"] - C4 * sig["v_s"] - sig["F_e"])) < 1e-12
    assert abs(tau_s - (-Cs * sig["v_s"] + C1 * sig["v_m"] + sig["F_h"])) < 1e-12
    # force design (72): C_m = −Z_m, C_2 = 1, C_4 = 0 gives H11 = 0, H12 = −1 (Eq. 71) for any C_1, C_3, C_s
    H = tl.hybrid_matrix(s, Zm, Zs, -Zm, Cs, 3.0 + 1.0 / s, 1.0, 0.5, 0.0)
    np.testing.assert_allclose(H[0], [0.0, -1.0], atol=1e-12)
