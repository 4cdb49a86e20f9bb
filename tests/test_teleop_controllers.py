"""Teleoperation controller FMUs (Eqs. 58–108): conformance, each FMU against the Python reference of
``modelgen.teleop_laws`` (same random held inputs, same sampling rule, 1e-10), and closed loops with the
plant-side FMUs of ``modelgen.fmu.teleop_bodies``:

- adaptive slave (Eq. 70) + teleop_slave + teleop_environment_constant, x_m(t) a known smooth signal:
  |v_s − v_m| small after the transient, V non-increasing over 50 ms windows (V̇ = −(K_D + B) s²);
- jumping law (Eqs. 76–81) + jumping environment: errors decay after each jump, V (Eq. 78) non-increasing;
- master with the force design (Eq. 72) + operator FMU (+ adaptive slave loop): F_h = F_e to rounding;
- known time-varying parameters (Eq. 84) + smooth environment (Eq. 83): V = ½ M(t) s² decays, errors → small;
- Design II with disturbances (Eq. 90): without disturbance errors → 0 (Theorem 5), with one |s| shrinks ∝ 1/K_D;
- parametrizable variations (Eqs. 97–101): V of Eq. (99) non-increasing, errors → 0 (Theorem 6); the adaptation
  integrals of the FMUs (exact for 100–101, RK4 for the σ-modification 105–108) against SciPy's solve_ivp;
- unparametrizable variations (Eqs. 104–108): σ switches on when ‖θ̂_0‖ ≥ M_1 and keeps the estimates bounded;
- four-channel hybrid matrix (Eq. 68, ERRATA) of Lawrence's transparent design and of the force design;
  the first-order laws C/(1 + T s): Tf = 0 bit-identical to the plain law, the filter against its closed-form
  step response and against scipy.signal / python-control simulations of the ZOH-discretised transfer functions;
- slave PD behind a wave channel: decoder + PD law solved together (both equations hold on the FMU's outputs),
  x_c integrated exactly (against SciPy's solve_ivp of the unsolved pair over long steps).
"""

from __future__ import annotations

import itertools
import math
import shutil
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu
from fmu_driver import FmuDriver
from reference import teleop_laws as tl
from scipy.integrate import solve_ivp

from modelgen.fmu.build import CFLAGS, build_fmu
from modelgen.fmu.teleop import environment_component, human_operator_component, slave_component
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
    for law in ("disturbed_tv", "param_tv", "unparam_tv"):
        d = deps(law)
        assert d["tau_s"] == sorted(["x_m", "v_m", "a_m", "x_s", "v_s"]) and d["e"] == ["x_m", "x_s"], law
        assert d["V"] == sorted(["x_m", "v_m", "x_s", "v_s"]), law
    for law in ("param_tv", "unparam_tv"):
        d = deps(law)
        assert d["theta_hat0[6]"] == d["psi_hat0"] == d["theta_hat[3]"] == [], law
    assert deps("unparam_tv")["sigma_theta"] == deps("unparam_tv")["sigma_psi"] == []
    wd = deps("wave_slave_pd")
    assert wd["tau_s"] == wd["F_s"] == wd["v_sd"] == ["u_s", "v_s"]
    assert wd["x_c"] == [] and wd["x_sd"] == ["x_s"]
    assert "sigma_theta" not in deps("param_tv") and "theta_hat0[7]" not in deps("param_tv")
    with pytest.raises(ValueError, match="law"):
        teleop_controller_component("pd")
    for jumps in (0, 1.5, True):
        with pytest.raises(ValueError, match="jumps"):
            teleop_controller_component("jumping", jumps=jumps)
    names = {v.name for v in teleop_controller_component("jumping", jumps=3).variables}
    assert {"t_k[3]", "B_hat_k[4]", "gamma_k[4]", "K_ref[4]"} <= names and "t_k[4]" not in names


def test_bad_parameters_are_rejected(built):
    cases = (
        ("adaptive", {"Gamma[2]": 0.0}),
        ("jumping", {"t_k[2]": 0.5}),
        ("force_design", {"M_h": 0.0}),
        ("disturbed_tv", {"M1": 3.0}),  # M_s + M0 = 2.5: the nominal M_0(t) would not stay positive
        ("disturbed_tv", {"KD": -1.0}),
        ("param_tv", {"Gamma_theta[4]": 0.0}),
        ("param_tv", {"theta0_ref[2]": 3.0}),  # monitoring M(t) = 2.5 + 3 sin(ω_M t) not positive
        ("unparam_tv", {"sigma_psi0": 0.0}),
        ("unparam_tv", {"M1_bound": -1.0}),
        ("unparam_tv", {"solver_step": 0.0}),
        ("wave_slave_pd", {"b": 0.0}),
        ("wave_slave_pd", {"Kd": -1.0}),
        ("wave_slave_pd", {"Kp": -0.5}),
        ("four_channel", {"Tf_3": -0.01}),
    )
    for law, bad in cases:
        with pytest.raises(FMICallException):
            FmuDriver(built[law, 2], bad)
    for law in ("disturbed_tv", "param_tv", "unparam_tv", "wave_slave_pd", "four_channel"):  # the defaults are valid
        FmuDriver(built[law, 2], {}).close()


@pytest.mark.skipif(shutil.which("clang") is None, reason="needs clang")
def test_sources_compile_with_clang(built, tmp_path):
    """gcc builds every FMU with -Wall -Wextra -Wpedantic -Werror (``build_fmu``); the same for clang."""
    for law in LAWS:
        dest = tmp_path / law
        with zipfile.ZipFile(built[law, 3]) as zf:
            zf.extractall(dest)
        src = dest / "sources"
        c_files = sorted(p.name for p in src.glob("*.c"))
        proc = subprocess.run(
            ["clang", *CFLAGS, "-shared", "-I.", *c_files, "-o", "x.so", "-lm"], cwd=src, capture_output=True, text=True
        )
        assert proc.returncode == 0, f"{law}: {proc.stderr}"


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
        # no filter (Tf = 0, the default): the plain law's arithmetic, to the bit
        np.testing.assert_array_equal(fmu.get(["tau_m", "tau_s"]), tl.four_channel_torques(sig, gains))
        fmu.step(H)
    fmu.close()


FOUR_KEYS = ("Kv_m", "Kx_m", "Kv_s", "Kx_s", "C1_a", "C1_v", "C1_x", "C2", "C3", "C4_a", "C4_v", "C4_x")
SIGNALS = ("x_m", "v_m", "a_m", "x_s", "v_s", "a_s", "F_h", "F_e")


@pytest.mark.parametrize("version", VERSIONS)
def test_four_channel_first_order_laws_match_reference(built, version):
    """Random gains, time constants (two channels unfiltered), held inputs and uneven steps: the FMU equals
    the reference (outputs and exact filter update) bit for bit; the steps take both branches of the update
    (a = 1 − e^{−h/T} below and above ½)."""
    rng = np.random.default_rng(31)
    gains = dict(zip(FOUR_KEYS, rng.uniform(-3.0, 3.0, len(FOUR_KEYS))))
    T = dict(zip(tl.FOUR_CHANNELS, (0.02, 0.0, 0.005, 0.3, 0.0, 1e-4)))  # Tf_4 << h: passes almost at once
    gains.update({f"Tf_{c}": v for c, v in T.items()})
    fmu = FmuDriver(built["four_channel", version], gains)
    y = tl.four_channel_filter_state()
    branches = set()
    for _ in range(N_STEPS):
        sig = dict(zip(SIGNALS, rng.uniform(-2.0, 2.0, 8)))
        fmu.set(sig)
        np.testing.assert_array_equal(fmu.get(["tau_m", "tau_s"]), tl.four_channel_torques(sig, gains, y))
        h = float(rng.uniform(0.2, 2.0) * H)
        fmu.step(h)
        y = tl.four_channel_filter_step(sig, gains, y, h)
        branches |= {-math.expm1(-h / T[c]) <= 0.5 for c in tl.FOUR_CHANNELS if T[c] > 0.0}
        np.testing.assert_array_equal(fmu.get(["tau_m", "tau_s"]), tl.four_channel_torques(sig, gains, y))
    fmu.close()
    assert branches == {True, False}


@pytest.mark.parametrize("version", VERSIONS)
def test_four_channel_filter_is_exact_for_steps_much_longer_than_tf(built, version):
    """h = 1000 Tf: e^{−h/T} underflows next to 1, so the filter passes its input on, exactly — also after a
    huge previous input (y = 1e16, then u = 1: y + a (u − y) with a rounded to 1 cancels to 0; the update takes
    u + (y − u) e^{−h/T} = 1).  The FMU and the reference agree."""
    T, h = 1e-6, 1e-3
    start = dict.fromkeys(FOUR_KEYS, 0.0)
    start.update({"C2": 1.0, "Tf_2": T})
    fmu = FmuDriver(built["four_channel", version], start)
    y = 0.0
    for u in (1e16, 1.0, -3.0, 0.1, 0.0, 7e-300):
        fmu.set({"F_e": u})
        fmu.step(h)
        y = tl.first_order_step(y, u, T, h)
        assert y == u
        assert -fmu.get(["tau_m"])[0] == u  # tau_m = -C_2 F_e, filtered
    fmu.close()
    assert tl.first_order_step(1e16, 1.0, T, h) == 1.0
    assert tl.first_order_step(0.0, 1.0, 0.037, 1e-3) == -math.expm1(-1e-3 / 0.037)  # h << T: the expm1 form


# one unit gain per channel: (gain, input signal, output, sign of the channel in Eqs. 58-59)
UNIT_CHANNELS = {
    "m": ("Kv_m", "v_m", "tau_m", -1.0),
    "s": ("Kx_s", "x_s", "tau_s", -1.0),
    "1": ("C1_a", "a_m", "tau_s", 1.0),
    "2": ("C2", "F_e", "tau_m", -1.0),
    "3": ("C3", "F_h", "tau_s", 1.0),
    "4": ("C4_v", "v_s", "tau_m", -1.0),
}


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("channel", tl.FOUR_CHANNELS)
def test_four_channel_filter_step_response_is_exact(built, channel, version):
    """A unit step through one filtered channel gives sign·(1 − e^{−t/T}) at every communication point, to
    rounding, whatever the (uneven) steps: the held-input exponential is the exact solution; the filter starts
    at rest (0 at t = 0)."""
    gain, signal, out, sign = UNIT_CHANNELS[channel]
    T = 0.037
    start = dict.fromkeys(FOUR_KEYS, 0.0)
    start.update({gain: 1.0, f"Tf_{channel}": T, signal: 1.0})
    fmu = FmuDriver(built["four_channel", version], start)
    rng = np.random.default_rng(5)
    t, got, want = 0.0, [], []
    for _ in range(60):
        got.append(fmu.get([out])[0])
        want.append(-sign * math.expm1(-t / T))
        h = float(rng.choice([1e-4, 1e-3, 7e-3, 0.05]))
        fmu.step(h)
        t += h
    fmu.close()
    assert t > 5 * T and abs(got[-1]) > 0.99
    np.testing.assert_allclose(got, want, rtol=0.0, atol=2e-15)


@pytest.mark.parametrize("version", VERSIONS)
def test_four_channel_filter_against_zoh_simulations(built, version):
    """C_1 = (a s + v + x/s)/(1 + T s) and C_4 likewise, driven through their three signals (acceleration,
    velocity, position) held over each step: the FMU's τ_s and τ_m equal the simulations of the ZOH-discretised
    transfer functions [a, v, x]/(1 + T s) by scipy.signal.lsim (interp=False: held input) and by
    python-control (sample_system 'zoh' + forced_response), to 1e-10."""
    import control as ct
    from scipy import signal

    rng = np.random.default_rng(41)
    h, n = 4e-3, 200
    coef = {"1": (1.7, -0.6, 2.3, 0.021), "4": (-0.8, 1.4, 0.9, 0.0033)}  # a, v, x, T
    start = dict.fromkeys(FOUR_KEYS, 0.0)
    start.update({"C1_a": coef["1"][0], "C1_v": coef["1"][1], "C1_x": coef["1"][2], "Tf_1": coef["1"][3]})
    start.update({"C4_a": coef["4"][0], "C4_v": coef["4"][1], "C4_x": coef["4"][2], "Tf_4": coef["4"][3]})
    fmu = FmuDriver(built["four_channel", version], start)
    U = {"1": rng.uniform(-2.0, 2.0, (3, n)), "4": rng.uniform(-2.0, 2.0, (3, n))}  # rows: a, v, x signals
    tau_m, tau_s = [], []
    for k in range(n):
        fmu.set(dict(zip(("a_m", "v_m", "x_m"), U["1"][:, k])) | dict(zip(("a_s", "v_s", "x_s"), U["4"][:, k])))
        tau_m.append(fmu.get(["tau_m"])[0])
        tau_s.append(fmu.get(["tau_s"])[0])
        fmu.step(h)
    fmu.close()
    t = h * np.arange(n)
    for ch, got, sign in (("1", np.array(tau_s), 1.0), ("4", np.array(tau_m), -1.0)):
        a, v, x, T = coef[ch]
        ss = signal.StateSpace([[-1.0 / T]], [[a / T, v / T, x / T]], [[1.0]], [[0.0, 0.0, 0.0]])
        _, y_scipy, _ = signal.lsim(ss, U[ch].T, t, interp=False)
        # python-control: the three SISO transfer functions k/(1 + T s), each ZOH-sampled, superposed
        y_ct = sum(
            np.ravel(ct.forced_response(ct.sample_system(ct.tf([k], [T, 1.0]), h, method="zoh"), T=t, U=u).outputs)
            for k, u in zip((a, v, x), U[ch])
        )
        np.testing.assert_allclose(sign * got, y_scipy, rtol=0.0, atol=1e-10)
        np.testing.assert_allclose(sign * got, y_ct, rtol=0.0, atol=1e-10)
        assert np.abs(y_scipy).max() > 1.0


def test_four_channel_filter_converges_to_the_continuous_transfer_function(built):
    """Sampled at h with exact samples (ẇ, w, ∫w) of a smooth velocity w (w(0) = 0), the FMU's C_1 approaches
    the continuous (a s + v + x/s)/(1 + T s) acting on w (python-control, fine grid) at first order in h
    (the held samples are the only approximation)."""
    import control as ct

    a, v, x, T = 0.4, 3.0, 25.0, 0.05

    def w(t):
        return np.sin(3.0 * t) + 0.5 * np.sin(11.0 * t)

    def wd(t):
        return 3.0 * np.cos(3.0 * t) + 5.5 * np.cos(11.0 * t)

    def wi(t):
        return (1.0 - np.cos(3.0 * t)) / 3.0 + 0.5 * (1.0 - np.cos(11.0 * t)) / 11.0

    G = ct.tf([a, v, x], [T, 1.0, 0.0])  # (a s + v + x/s)/(1 + T s) = (a s² + v s + x)/(T s² + s)
    tf_fine = np.linspace(0.0, 1.0, 200001)
    y_fine = np.ravel(ct.forced_response(G, T=tf_fine, U=w(tf_fine)).outputs)
    errors = []
    for h in (0.01, 0.005, 0.0025):
        start = dict.fromkeys(FOUR_KEYS, 0.0)
        start.update({"C1_a": a, "C1_v": v, "C1_x": x, "Tf_1": T})
        fmu = FmuDriver(built["four_channel", 2], start)
        n = round(1.0 / h)
        got = []
        for k in range(n + 1):
            tk = k * h
            fmu.set({"a_m": wd(tk), "v_m": w(tk), "x_m": wi(tk)})
            got.append(fmu.get(["tau_s"])[0])
            if k < n:
                fmu.step(h)
        fmu.close()
        ref = np.interp(h * np.arange(n + 1), tf_fine, y_fine)
        errors.append(float(np.abs(np.array(got) - ref).max()))
    # measured: max errors 0.203, 0.100, 0.0496 (of max |C_1 w| = 17.1), orders 1.02, 1.01
    orders = np.log2([errors[0] / errors[1], errors[1] / errors[2]])
    assert errors[-1] < 0.005 * np.abs(y_fine).max(), errors
    assert all(0.9 < o < 1.1 for o in orders), (errors, orders)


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


@pytest.mark.parametrize("version", VERSIONS)
def test_disturbed_tv_matches_reference(built, version):
    rng = np.random.default_rng(16)
    Lam, KD = 8.0, 3.0
    fmu = FmuDriver(built["disturbed_tv", version], {"Lambda": Lam, "KD": KD, **KNOWN_TV})
    t = 0.0
    for x in _slave_inputs(rng):
        fmu.set(x)
        e, _v, _vd, s, Y = tl.slave_signals(x["x_m"], x["v_m"], x["a_m"], x["x_s"], x["v_s"], Lam)
        theta0, dM0 = tl.smooth_theta(t, KNOWN_TV)
        tau = tl.disturbed_tv_torque(Y, theta0, dM0, x["v_s"], s, KD)
        # the robust terms of Eq. (90) written out once more, independently of the reference function
        extra = -KD * s * (float(Y @ Y) + x["v_s"] ** 2)
        assert abs(tau - tl.known_tv_torque(Y, theta0, dM0, x["v_s"], s, KD) - extra) < 1e-12 * (1 + abs(tau))
        got = fmu.get(["tau_s", "e", "s", "V", "theta[1]", "theta[2]", "theta[3]"])
        np.testing.assert_allclose(got, [tau, e, s, 0.5 * theta0[0] * s * s, *theta0], rtol=1e-10, atol=1e-10)
        fmu.step(H)
        t += H
    fmu.close()


def _tv_setup(rng, unparam: bool):
    """Random parameters of the param_tv / unparam_tv laws; σ bounds put ‖θ̂_0(0)‖ just below M_1."""
    p = {
        "Lambda": 8.0,
        "KD": 3.0,
        "omega": rng.uniform(2.0, 9.0, 3),
        "Gt": rng.uniform(0.5, 3.0, 6),
        "Gp": 1.7,
        "th0": rng.uniform(0.5, 2.0, 6),
        "psi": 0.4,
        "ref": rng.uniform(2.0, 3.0, 6),
        "psiref": 0.3,
    }
    p["ref"][1] = 0.5
    start = {"Lambda": p["Lambda"], "KD": p["KD"], "Gamma_psi": p["Gp"], "psi0_init": p["psi"], "psi0_ref": 0.3}
    start.update(zip(("omega_M", "omega_B", "omega_K"), p["omega"]))
    for j in range(6):
        start.update({f"Gamma_theta[{j + 1}]": p["Gt"][j], f"theta0_init[{j + 1}]": p["th0"][j]})
        start[f"theta0_ref[{j + 1}]"] = p["ref"][j]
    if unparam:
        p["bounds"], p["sig0"], p["solver_step"] = (1.02 * float(np.linalg.norm(p["th0"])), 0.45), (2.0, 3.0), 0.004
        start.update({"M1_bound": p["bounds"][0], "M2_bound": p["bounds"][1], "solver_step": p["solver_step"]})
        start.update({"sigma_theta0": p["sig0"][0], "sigma_psi0": p["sig0"][1]})
    return p, start


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("law", ["param_tv", "unparam_tv"])
def test_adaptive_tv_matches_reference(built, law, version):
    """Eqs. (97)/(104) and the adaptation (100–101)/(105–108) against the reference over 40 steps of 10 ms with
    random held inputs; the unparam_tv run passes through all three branches of σ_θ (Eq. 107)."""
    unparam = law == "unparam_tv"
    rng = np.random.default_rng(17)
    p, start = _tv_setup(rng, unparam)
    fmu = FmuDriver(built[law, version], start)
    names = ["tau_s", "e", "s", "V", "psi_hat0", *(f"theta_hat0[{j}]" for j in range(1, 7))]
    names += [f"theta_hat[{k}]" for k in (1, 2, 3)] + (["sigma_theta", "sigma_psi"] if unparam else [])
    th, psi, t = p["th0"], p["psi"], 0.0
    branches = set()
    for x in _slave_inputs(rng):
        fmu.set(x)
        e, v, _vd, s, Y = tl.slave_signals(x["x_m"], x["v_m"], x["a_m"], x["x_s"], x["v_s"], p["Lambda"])
        torque = tl.unparam_tv_torque if unparam else tl.param_tv_torque
        want = [
            torque(t, p["omega"], Y, th, psi, x["v_s"], v, s, p["KD"]),
            e,
            s,
            tl.tv_lyapunov(t, p["omega"][0], s, th, psi, p["ref"], p["psiref"], p["Gt"], p["Gp"]),
            psi,
            *th,
            *tl.tv_estimate(t, p["omega"], th),
        ]
        if unparam:
            st = tl.sigma_switch(float(np.linalg.norm(th)), p["bounds"][0], p["sig0"][0])
            want += [st, tl.sigma_switch(abs(psi), p["bounds"][1], p["sig0"][1])]
            branches.add(0 if st == 0.0 else 2 if st == p["sig0"][0] else 1)
        np.testing.assert_allclose(fmu.get(names), want, rtol=1e-10, atol=1e-10)
        fmu.step(H)
        if unparam:
            args = (p["Gt"], p["Gp"], p["bounds"], p["sig0"], p["solver_step"])
            th, psi = tl.unparam_tv_step(t, H, p["omega"], th, psi, Y, s, x["v_s"], v, *args)
        else:
            th, psi = tl.param_tv_step(t, H, p["omega"], th, psi, Y, s, x["v_s"], v, p["Gt"], p["Gp"])
        t += H
    assert branches == ({0, 1, 2} if unparam else set())
    fmu.close()


def test_tv_regressor_and_torque_closed_forms():
    """Y Y_0(t) θ_0 = Y θ(t) of the smooth environment (Eq. 95) and Z ψ_0 = ½Ṁ(ẋ_s + v) (Eq. 96) at random t;
    Design I (97) with the true θ_0, ψ_0 equals the known-parameter law (84) (check of the parametrization)."""
    rng = np.random.default_rng(18)
    p = dict(KNOWN_TV)
    omega = (p["omega_M"], p["omega_B"], p["omega_K"])
    theta0 = [p["M_s"] + p["M0"], p["M1"], p["B_s"] + p["B0"], p["B1"], p["K_s"] + p["K0"], p["K1"]]
    for t in rng.uniform(0.0, 5.0, 10):
        x = dict(zip(("x_m", "v_m", "a_m", "x_s", "v_s"), rng.uniform(-1.5, 1.5, 5)))
        _e, v, _vd, s, Y = tl.slave_signals(x["x_m"], x["v_m"], x["a_m"], x["x_s"], x["v_s"], 6.0)
        theta, dM = tl.smooth_theta(t, p)
        np.testing.assert_allclose(tl.tv_estimate(t, omega, theta0), theta, rtol=1e-14)
        assert abs(tl.tv_Z(t, p["omega_M"], x["v_s"], v) * p["M1"] - 0.5 * dM * (x["v_s"] + v)) < 1e-13
        tau_97 = tl.param_tv_torque(t, omega, Y, theta0, p["M1"], x["v_s"], v, s, 4.0)
        # (84) is Y θ + Ṁ ẋ_s − K_D s, (97) is Y θ + ½Ṁ(ẋ_s + v) − K_D s: they differ by ½Ṁ(ẋ_s − v) = ½Ṁ s
        assert abs(tau_97 - tl.known_tv_torque(Y, theta, dM, x["v_s"], s, 4.0) + 0.5 * dM * s) < 1e-11


def test_tv_adaptation_integration_against_solve_ivp():
    """The step integrals of the FMUs (reproduced by the reference) against a fine DOP853 solve of the rate
    equations with the inputs held and t advancing, over one long step h = 50 ms.

    - Eqs. (100–101), closed form: agreement to rounding (measured 2e-15, the estimates move by 2);
    - Eqs. (105–108), RK4: fourth order while σ is smooth along the step — max errors for solver_step 10, 5,
      2.5 ms: σ = 0 1.0e-9, 6.5e-11, 4.0e-12; ramp of (107) 1.7e-9, 1.1e-10, 7.0e-12; σ = σ_0 (θ and ψ)
      3.7e-8, 2.3e-9, 1.4e-10 (estimates of size 1–5 moving by ~0.1);
    - σ's derivative jumps at ‖θ̂_0‖ = M_1 (and 2M_1): a step crossing it has a local error of lower order, with a
      scatter depending on where the kink falls in the sub-step (measured 1.4e-5, 1.8e-6, 1.7e-8 for solver_step
      10, 2.5, 0.25 ms); still convergent."""
    rng = np.random.default_rng(21)
    omega, Gt, Gp = np.array([5.0, 3.0, 7.0]), rng.uniform(0.5, 3.0, 6), 1.7
    x = dict(zip(("x_m", "v_m", "a_m", "x_s", "v_s"), rng.uniform(-0.5, 0.5, 5)))
    _e, v, _vd, s, Y = tl.slave_signals(x["x_m"], x["v_m"], x["a_m"], x["x_s"], x["v_s"], 8.0)
    th0, psi0 = rng.uniform(0.5, 2.0, 6), 0.4
    t, h = 0.37, 0.05

    def fine(rates, y0):
        sol = solve_ivp(lambda tau, y: rates(tau, y), (t, t + h), y0, method="DOP853", rtol=1e-13, atol=1e-15,
                        max_step=1e-4, dense_output=True)  # fmt: skip
        assert sol.success
        return sol

    def param_rates(tau, y):
        a, b = tl.param_tv_rates(tau, omega, Y, s, x["v_s"], v, Gt, Gp)
        return [*a, b]

    th, psi = tl.param_tv_step(t, h, omega, th0, psi0, Y, s, x["v_s"], v, Gt, Gp)
    ref = fine(param_rates, [*th0, psi0]).y[:, -1]
    assert np.abs(ref - np.r_[th0, psi0]).max() > 0.1  # the step does move the estimates
    assert np.abs(np.r_[th, psi] - ref).max() < 1e-12
    n0 = float(np.linalg.norm(th0))
    sig0 = (2.0, 3.0)
    # name: (M_1, M_2), ψ̂_0(0), and the range of ‖θ̂_0‖/M_1 and |ψ̂_0|/M_2 along the step (checked on the fine
    # solution): σ_θ in one branch of Eq. (107) (σ_ψ likewise in (108)), or ‖θ̂_0‖ crossing M_1
    cases = {
        "zero": ((10.0 * n0, 10.0), psi0, (0.0, 1.0), (0.0, 1.0)),
        "ramp": ((0.7 * n0, 10.0), psi0, (1.0, 2.0), (0.0, 1.0)),
        "full": ((0.3 * n0, 0.5), 5.0, (2.0, np.inf), (2.0, np.inf)),
        "kink": ((1.03 * n0, 10.0), psi0, (0.9, 1.1), (0.0, 1.0)),
    }
    for name, (bounds, p0, th_range, psi_range) in cases.items():

        def rates(tau, y, bounds=bounds):
            a, b = tl.unparam_tv_rates(tau, omega, y[:6], y[6], Y, s, x["v_s"], v, Gt, Gp, bounds, sig0)
            return [*a, b]

        sol = fine(rates, [*th0, p0])
        y = sol.sol(np.linspace(t, t + h, 2001))
        nth, npsi = np.linalg.norm(y[:6], axis=0) / bounds[0], np.abs(y[6]) / bounds[1]
        assert th_range[0] <= nth.min() and nth.max() < th_range[1], (name, nth.min(), nth.max())
        assert psi_range[0] <= npsi.min() and npsi.max() < psi_range[1], (name, npsi.min(), npsi.max())
        if name == "kink":
            assert nth.min() < 1.0 <= nth.max()
        errors = []
        for solver_step in (0.01, 0.0025, 0.00025) if name == "kink" else (0.01, 0.005, 0.0025):
            a, b = tl.unparam_tv_step(t, h, omega, th0, p0, Y, s, x["v_s"], v, Gt, Gp, bounds, sig0, solver_step)
            errors.append(float(np.abs(np.r_[a, b] - sol.y[:, -1]).max()))
        assert errors[0] > errors[1] > errors[2], (name, errors)
        if name == "kink":  # measured 1.4e-5, 1.8e-6, 1.7e-8
            assert errors[-1] < 1e-7 and errors[0] / errors[2] > 100, (name, errors)
        else:  # 4th order: 16 per halving, measured e.g. 3.7e-8, 2.3e-9, 1.4e-10 ("full")
            assert errors[-1] < 1e-9 and errors[0] / errors[2] > 100, (name, errors)


# b, Kd, Kp: random, a pure damper (Kp = 0: the linear branch φ = 1) and a pure spring (Kd = 0)
WAVE_PD_GAINS = {"random": None, "damper": (30.0, 20.0, 0.0), "spring": (8.0, 0.0, 400.0)}


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("gains", list(WAVE_PD_GAINS))
def test_wave_slave_pd_matches_reference(built, gains, version):
    """teleop_wave_slave_pd against the reference over 40 steps of 10 ms with random held inputs (c h up to ~1:
    the exponential matters); on the FMU's own outputs the decoder v_sd = (r u_s − F_s)/b and the PD law
    F_s = Kd (v_sd − v_s) + Kp x_c both hold (the algebra solved, independently of the reference)."""
    rng = np.random.default_rng(19)
    if WAVE_PD_GAINS[gains] is None:
        b, Kd, Kp = rng.uniform(5.0, 60.0), rng.uniform(5.0, 60.0), rng.uniform(100.0, 3000.0)
    else:
        b, Kd, Kp = WAVE_PD_GAINS[gains]
    x_c = 0.013
    fmu = FmuDriver(built["wave_slave_pd", version], {"b": b, "Kd": Kd, "Kp": Kp, "x_c0": x_c})
    r = math.sqrt(2.0 * b)
    names = ["tau_s", "F_s", "v_sd", "x_c", "x_sd"]
    start = x_c
    for _ in range(N_STEPS):
        u_s, x_s, v_s = rng.uniform(-1.5, 1.5, 3)
        fmu.set({"u_s": u_s, "x_s": x_s, "v_s": v_s})
        F, v_sd = tl.wave_slave_pd_outputs(u_s, v_s, x_c, b, Kd, Kp)
        got = fmu.get(names)
        np.testing.assert_allclose(got, [F, F, v_sd, x_c, x_s + x_c], rtol=1e-10, atol=1e-10)
        assert abs(got[2] - (r * u_s - got[1]) / b) < 1e-12 * (1.0 + abs(got[2]))
        assert abs(got[1] - (Kd * (got[2] - v_s) + Kp * got[3])) < 1e-12 * (1.0 + abs(got[1]) + Kp * abs(got[3]))
        fmu.step(H)
        x_c = tl.wave_slave_pd_step(x_c, u_s, v_s, b, Kd, Kp, H)
    assert abs(x_c - start) > 1e-3  # the state moves
    fmu.close()


def test_wave_slave_pd_integration_against_solve_ivp():
    """Over one step with u_s, v_s held, v_sd moves with x_c: the closed-form exponential of the reference (and
    the FMU) against a fine DOP853 solve of ẋ_c = v_sd − v_s where (F_s, v_sd) is re-solved at every evaluation
    from the two *unsolved* equations (decoder and PD law as a 2×2 linear system).  Long steps, c h from 0.01 to
    50: agreement to 1e-12 of the change (measured ≤ 4e-15), where forward Euler (v_sd held) is off by 0.5 % of
    it at c h = 0.01 and by 49 times it at c h = 50."""
    rng = np.random.default_rng(22)
    b, Kd, Kp = 50.0, 50.0, 500.0  # c = Kp / (b + Kd) = 5 1/s
    r = math.sqrt(2.0 * b)

    def pair(u_s, v_s, x_c):
        # unknowns (F_s, v_sd): F_s + b v_sd = r u_s (decoder), F_s − Kd v_sd = −Kd v_s + Kp x_c (PD)
        return np.linalg.solve([[1.0, b], [1.0, -Kd]], [r * u_s, -Kd * v_s + Kp * x_c])

    worst_euler = 0.0
    for h in (0.002, 0.02, 0.2, 1.0, 10.0):
        u_s, v_s, x0 = rng.uniform(-1.0, 1.0, 3)

        def rate(_t, y, u_s=u_s, v_s=v_s):
            return [pair(u_s, v_s, y[0])[1] - v_s]  # v_sd − v_s, v_sd re-solved at the current x_c

        sol = solve_ivp(rate, (0.0, h), [x0], method="DOP853", rtol=1e-13, atol=1e-15)
        assert sol.success
        exact = tl.wave_slave_pd_step(x0, u_s, v_s, b, Kd, Kp, h)
        change = abs(sol.y[0, -1] - x0)
        assert change > 1e-4
        assert abs(exact - sol.y[0, -1]) < 1e-12 * change, (h, exact - sol.y[0, -1])
        F, v_sd = tl.wave_slave_pd_outputs(u_s, v_s, x0, b, Kd, Kp)
        np.testing.assert_allclose(pair(u_s, v_s, x0), [F, v_sd], rtol=1e-13, atol=1e-13)
        worst_euler = max(worst_euler, abs(x0 + h * (v_sd - v_s) - sol.y[0, -1]) / change)
    assert worst_euler > 1.0  # holding v_sd instead (Euler) would be badly wrong at c h >= 1
    # Kp = 0: no decay, x_c advances by h a exactly
    a, c = tl.wave_slave_pd_rate(0.3, -0.2, b, Kd, 0.0)
    assert c == 0.0 and tl.wave_slave_pd_step(0.1, 0.3, -0.2, b, Kd, 0.0, 0.5) == 0.1 + 0.5 * a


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


def slave_loop(
    slave_path, ctl_path, env_path, T: float, ctl_start: dict, env_start: dict | None = None, h=1e-3, extra=()
):
    """Gauss–Seidel: slave outputs → environment F_e, master signal → controller τ_s → slave; step all.
    ``extra``: further controller outputs to record (as ``rec["extra"]``, one column each)."""
    slave = FmuDriver(slave_path)
    env = FmuDriver(env_path, env_start or {})
    ctl = FmuDriver(ctl_path, ctl_start)
    rec = {k: [] for k in ("t", "e", "dv", "V", "th", "extra")}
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
        rec["extra"].append(ctl.get(list(extra)) if extra else [])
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


# a smooth environment that differs from the controllers' nominal model (defaults M1 = 0.2, ω_M = 2π, B1 = 5,
# ω_B = π, K0 = 1000, K1 = 300, ω_K = 3π): Δ_θ, Δ_M ≠ 0 of Eqs. (88–89) and (102–103)
ENV_DISTURBED = {"M1": 0.3, "omega_M": 3.0, "B1": 8.0, "omega_B": 5.0, "K0": 1100.0, "K1": 400.0, "omega_K": 11.0}


def test_disturbed_tv_closed_loop(built):
    """Eq. (90).  Without disturbance (environment = nominal model) the errors → 0 (Theorem 5, last sentence);
    with the disturbance of ``ENV_DISTURBED`` they stay bounded and the late RMS of v_s − v_m falls with K_D
    (Eqs. 92–94; measured 0.0247, 0.0184, 0.0119, 0.0068 for K_D = 25, 50, 100, 200, close to the 1/(B + K_D)
    of the linear part).  K_D is kept at ≤ 200 here: the effective damping K_D(1 + ‖Y‖² + ẋ_s²) is sampled (ZOH),
    and with the initial s ≈ −0.18 m/s of this loop (‖Y‖² ≈ 12) K_D = 400 makes the sampled loop unstable."""
    rms = []
    for KD in (25.0, 50.0, 100.0, 200.0):
        exact = slave_loop(built["slave"], built["disturbed_tv", 2], built["env_smooth"], 3.0, {"KD": KD})
        t, dv, e = exact["t"], np.abs(exact["dv"]), np.abs(exact["e"])
        # measured late max |v_s − v_m| 2e-5 … 5e-6 (the co-simulation floor), |e| 4e-6 … 7e-7
        assert dv[t > 1.5].max() < 2e-4 * dv[t < 0.1].max() and e[t > 1.5].max() < 1e-5, (KD, dv[t > 1.5].max())
        res = slave_loop(built["slave"], built["disturbed_tv", 2], built["env_smooth"], 3.0, {"KD": KD}, ENV_DISTURBED)
        late = res["t"] > 1.5
        assert np.isfinite(res["dv"]).all() and np.abs(res["dv"][late]).max() < 0.5 * np.abs(res["dv"]).max()
        rms.append(float(np.sqrt(np.mean(res["dv"][late] ** 2))))
        assert rms[-1] > 100 * float(np.sqrt(np.mean(exact["dv"][late] ** 2)))  # the disturbance is felt
    assert all(b < 0.85 * a for a, b in itertools.pairwise(rms)), rms
    assert rms[-1] < 0.35 * rms[0], rms


def test_param_tv_closed_loop_V_decreases_and_errors_vanish(built):
    """Eqs. (97, 100–101) with teleop_slave + teleop_environment_smooth (defaults on both sides, so θ(t) = Y_0 θ_0
    exactly, Eq. 95) and θ̂_0(0) = θ_0/2: V of Eq. (99) non-increasing over 50 ms windows (V̇ = −(B + K_D) s²;
    measured: it never rises), V(4 s) = 0.022 V(0), |v_s − v_m| from 0.18 to 2.2e-3 (Theorem 6)."""
    res = slave_loop(built["slave"], built["param_tv", 2], built["env_smooth"], 4.0, {})
    t, dv, e, V = res["t"], np.abs(res["dv"]), np.abs(res["e"]), res["V"]
    assert (V[50:] - V[:-50]).max() <= 1e-9 * V[0], (V[50:] - V[:-50]).max() / V[0]
    assert V[-1] < 0.05 * V[0], V[-1] / V[0]
    late = t > 3.0
    assert dv[late].max() < 0.02 * dv[t < 0.1].max() and e[late].max() < 5e-4, (dv[late].max(), e[late].max())
    assert np.isfinite(res["th"]).all() and np.abs(res["th"]).max() < 2000.0


def test_unparam_tv_closed_loop_sigma_bounds_the_estimates(built):
    """Eqs. (104–108) on the disturbed environment: without σ (M_1 = 1e9) ‖θ̂_0‖ drifts to 1330; with M_1 = 900
    σ_θ switches on (Eq. 107) and ‖θ̂_0‖ stays below 1.3 M_1 and ends within 5 % of M_1 (measured max 1132,
    end 914), the errors staying bounded (late RMS |v_s − v_m| 6.1e-3 against 5.9e-3 without σ)."""
    names = ["sigma_theta", "sigma_psi", *(f"theta_hat0[{j}]" for j in range(1, 7))]
    runs = {}
    for M1 in (1e9, 900.0):
        res = slave_loop(
            built["slave"],
            built["unparam_tv", 2],
            built["env_smooth"],
            4.0,
            {"M1_bound": M1},
            ENV_DISTURBED,
            extra=names,
        )
        X = res["extra"]
        runs[M1] = (res, X[:, 0], np.linalg.norm(X[:, 2:8], axis=1))
    free, sig_free, norm_free = runs[1e9]
    res, sig, norm = runs[900.0]
    assert sig_free.max() == 0.0 and norm_free.max() > 1300.0
    assert sig.max() > 0.0 and norm.max() < 1.3 * 900.0 and abs(norm[-1] / 900.0 - 1.0) < 0.05, norm.max()
    # σ is the switching function of the recorded estimate (Eq. 107, σ_θ0 = 1e-6 by default)
    np.testing.assert_allclose(sig, [tl.sigma_switch(n, 900.0, 1e-6) for n in norm], rtol=1e-12, atol=1e-20)
    late = res["t"] > 2.0
    for r in (free, res):
        assert np.isfinite(r["dv"]).all() and np.sqrt(np.mean(r["dv"][late] ** 2)) < 0.01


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


@pytest.mark.parametrize("version", (2, 3))
@pytest.mark.parametrize(
    "law,estimate", [("adaptive", "theta_hat0[1]"), ("jumping", "M_hat0"), ("param_tv", "theta0_init[1]")]
)
def test_outputs_in_initialization_mode_follow_the_initial_estimates(built, law, estimate, version):
    """An initial estimate set in initialization mode reaches the outputs at once: tau_s read before
    exitInitializationMode equals tau_s read after it (and differs from the default estimate's)."""
    inputs = {"x_m": 0.01, "v_m": 0.2, "a_m": 1.5, "x_s": -0.02, "v_s": 0.1}
    fmu = FmuDriver(built[law, version], inputs)  # default estimates
    default = fmu.get(["tau_s"])[0]
    fmu.close()
    fmu = FmuDriver(built[law, version], {**inputs, estimate: 7.0}, initialize=False)
    during = fmu.get(["tau_s"])[0]
    fmu.exit_initialization()
    after = fmu.get(["tau_s"])[0]
    fmu.close()
    assert during == after and after != default
