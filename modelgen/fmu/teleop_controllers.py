"""Controller FMUs of the 1-DOF teleoperator (paper: "Adaptive Control of Teleoperation Systems", Eqs. 58–108).

One model template per law (``templates/models/teleop/``), FMI 2.0 and 3.0, with the port names of
the plant-side components (x_m, v_m, a_m, tau_m, F_h / x_s, v_s, a_s, tau_s, F_e).  The laws, their
conventions (Γ multiplying as in Eq. 70), the verified derivations and the sampling rule are in
docs/teleoperator-fmus.md; the Python references the tests compare with are
``tests/reference/teleop_laws.py``.
"""

from __future__ import annotations

import math

from .component import Component, ComponentBuilder
from .operator import count

LAWS = (
    "adaptive",
    "jumping",
    "force_design",
    "four_channel",
    "known_tv",
    "disturbed_tv",
    "param_tv",
    "unparam_tv",
    "wave_slave_pd",
)

# default slave + environment: teleop_slave (M_s = 2, B_s = 5, K_s = 0) + teleop_environment_constant
# (M_e = 0.5, B_e = 20, K_e = 1000)
THETA_DEFAULT = (2.5, 25.0, 1000.0)
MASTER_DEFAULT = (1.0, 2.0, 0.0)
SLAVE_DEFAULT = (2.0, 5.0, 0.0)
OPERATOR_DEFAULT = (0.3, 10.0, 100.0)
PD_DEFAULT = {"Kv_m": 20.0, "Kx_m": 100.0, "Kv_s": 50.0, "Kx_s": 500.0}
# the channels of the four-channel law with their optional first-order filter Tf_<c>, in the order of the C
# state array yf[] (the same order as tests/reference/teleop_laws.FOUR_CHANNELS)
FOUR_CHANNEL_FILTERS = (("m", "C_m"), ("s", "C_s"), ("1", "C_1"), ("2", "C_2"), ("3", "C_3"), ("4", "C_4"))
THETA0_NAMES = ("M_s+M0", "M1", "B_s+B0", "B1", "K_s+K0", "K1")
# θ_0 of the default slave + smooth environment (Eq. 95) and the default adaptation gains Γ_θ (Eq. 100)
THETA0_DEFAULT = (2.5, 0.2, 25.0, 5.0, 1000.0, 300.0)
GAMMA_THETA_DEFAULT = (1.0e3, 1.0e3, 1.0e4, 1.0e4, 1.0e7, 1.0e7)
_ERROR_DEPS = ("x_m", "x_s")
_S_DEPS = ("x_m", "v_m", "x_s", "v_s")


def _builder(model_id: str, title: str, template: str, source: str) -> ComponentBuilder:
    return ComponentBuilder(model_id, f"1-DOF teleoperator: {title}", f"models/teleop/{template}.c.j2", source, title)


def _slave_inputs(b: ComponentBuilder) -> tuple[str, ...]:
    b.input("x_m", "m", "master position")
    b.input("v_m", "m/s", "master velocity")
    b.input("a_m", "m/s2", "master acceleration")
    b.input("x_s", "m", "slave position")
    b.input("v_s", "m/s", "slave velocity")
    return b.inputs


def _tracking_outputs(b: ComponentBuilder, tau_text: str, dep: tuple[str, ...], s_text: str = "s = v_s - v") -> None:
    b.output("tau_s", "N", tau_text, depends_on=dep)
    b.output("e", "m", "position error e = x_s - x_m", depends_on=_ERROR_DEPS)
    b.output("s", "m/s", s_text, depends_on=_S_DEPS)


def _adaptive(law: str, jumps: int) -> Component:
    names = ("M", "B", "K")
    if law == "adaptive":
        title = "adaptive slave control for unknown constant parameters (Eqs. 69-70)"
        b = _builder("teleop_adaptive_slave", title, "adaptive_slave", "teleop_controller_component('adaptive')")
    else:
        jumps = count("jumps", jumps, 1)
        title = f"adaptive slave control for jumping parameters, {jumps} switching times (Eqs. 73-82)"
        source = f"teleop_controller_component('jumping', jumps={jumps})"
        b = _builder("teleop_jumping_slave", title, "jumping_slave", source)
    b.parameter("Lambda", 20.0, "Hz", "Lambda > 0 of v = v_m - Lambda e (Eq. 69)")
    b.parameter("KD", 100.0, "N.s/m", "K_D > 0 (Eq. 69/76)")
    if law == "adaptive":
        b.parameters(
            "Gamma",
            (1.0e3, 1.0e4, 1.0e7),
            "",
            lambda k: f"adaptation gain Gamma_{k + 1} of {names[k]} (rate -Gamma Y^T s, Eq. 70)",
        )
        b.parameters("theta_hat0", [0.5 * v for v in THETA_DEFAULT], "", lambda k: f"initial estimate of {names[k]}")
        b.parameters("theta_ref", THETA_DEFAULT, "", lambda k: f"true {names[k]} (monitoring: V only)")
    else:
        L = jumps + 1
        b.parameters("t_k", [float(k + 1) for k in range(jumps)], "s", lambda k: f"switching time {k + 1} (Eq. 75)")
        b.parameter("gamma_m", 1.0e3, "", "gamma_m > 0 (Eq. 79)")
        b.parameters("gamma_b", [1.0e4] * L, "", lambda i: f"gamma_b{i + 1} > 0 (Eq. 80)")
        b.parameters("gamma_k", [1.0e7] * L, "", lambda i: f"gamma_k{i + 1} > 0 (Eq. 81)")
        b.parameter("M_hat0", 0.5 * THETA_DEFAULT[0], "kg", "initial estimate of M")
        b.parameters("B_hat0", [10.0] * L, "N.s/m", lambda i: f"initial estimate of B_{i + 1}")
        b.parameters("K_hat0", [500.0] * L, "N/m", lambda i: f"initial estimate of K_{i + 1}")
        b.parameter("M_ref", THETA_DEFAULT[0], "kg", "true M (monitoring: V only)")
        # defaults: teleop_slave + teleop_environment_jumping (B_k[i] = 10 i, K_k[i] = 500 i)
        b.parameters("B_ref", [5.0 + 10.0 * (i + 1) for i in range(L)], "N.s/m", lambda i: f"true B_{i + 1} (V only)")
        b.parameters("K_ref", [500.0 * (i + 1) for i in range(L)], "N/m", lambda i: f"true K_{i + 1} (V only)")
    dep = _slave_inputs(b)
    _tracking_outputs(b, "slave control force tau_s = Y theta_hat - K_D s", dep, "s = v_s - v = de/dt + Lambda e")
    for k, n in enumerate(names):  # the adaptive law's estimates are its state; the jumping law shows the active ones
        group = "x" if law == "adaptive" else "y"
        b.output(f"theta_hat[{k + 1}]", "", f"{'active ' if law == 'jumping' else ''}estimate of {n}", group=group)
    if law == "jumping":
        for i in range(jumps + 1):
            b.output(f"B_hat_k[{i + 1}]", "N.s/m", f"estimate of B_{i + 1}", group="x")
        for i in range(jumps + 1):
            b.output(f"K_hat_k[{i + 1}]", "N/m", f"estimate of K_{i + 1}", group="x")
        b.output("active", "1", "index i with f_i(t) = 1 (Eq. 75)")
        b.member("x", "M_hat", comment="estimate of M")
        b.member("x", "carry_M", comment="what rounding took from M_hat (compensated sums, rt_accumulate)")
        b.member("x", "carry_B", jumps + 1, "the same for B_hat_k")
        b.member("x", "carry_K", jumps + 1, "the same for K_hat_k")
    else:
        b.member("x", "carry", 3, "what rounding took from theta_hat (compensated sums, rt_accumulate)")
    v_text = "Lyapunov value " + ("(Eq. 78)" if law == "jumping" else "1/2 (M s^2 + th~' Gamma^-1 th~)")
    b.output("V", "", v_text, depends_on=_S_DEPS)
    context = {"n_jumps": jumps if law == "jumping" else 0}
    stop = float(jumps + 1) if law == "jumping" else 2.0
    return b.build(context, stop_time=stop, runtime=("rt_ode",), precision_generic=True)


def master_force_design_component() -> Component:
    """``teleop_master_force_design``: master (56) + force design (72) + the operator's impedance (60), reduced
    to M_h ẍ_m + B_h ẋ_m + K_h x_m = F_h* − F_e (docs/teleoperator-fmus.md).  Inputs ``F_h_star``, ``F_e``;
    outputs ``x_m``, ``v_m`` (state), ``a_m`` and ``tau_m`` (feedthrough from F_h_star, F_e)."""
    Mm, Bm, Km = MASTER_DEFAULT
    Mh, Bh, Kh = OPERATOR_DEFAULT
    title = "master with the force design (Eq. 72) coupled to the operator (Eq. 60): F_h = F_e exactly"
    b = _builder("teleop_master_force_design", title, "master_force_design", "master_force_design_component()")
    b.parameter("M_m", Mm, "kg", "master mass M_m (the controller's Z_m, Eq. 72)")
    b.parameter("B_m", Bm, "N.s/m", "master damping B_m")
    b.parameter("K_m", Km, "N/m", "master stiffness K_m")
    b.parameter("M_h", Mh, "kg", "operator mass M_h > 0 (Eq. 60; equal to the operator FMU's)")
    b.parameter("B_h", Bh, "N.s/m", "operator damping B_h >= 0 (Eq. 60)")
    b.parameter("K_h", Kh, "N/m", "operator stiffness K_h >= 0 (Eq. 60)")
    b.parameter("x0", 0.0, "m", "initial position x_m(0)")
    b.parameter("v0", 0.0, "m/s", "initial velocity v_m(0)")
    b.parameter("solver_step", 1e-3, "s", "largest RK4 step inside a communication step")
    b.input("F_h_star", "N", "force generated by the operator F_h* (operator FMU output)")
    b.input("F_e", "N", "force of the slave on the environment F_e")
    dep = ("F_h_star", "F_e")
    b.output("x_m", "m", "master position", member="pos")
    b.output("v_m", "m/s", "master velocity", member="vel")
    b.output("a_m", "m/s2", "master acceleration (F_h* - F_e - B_h v_m - K_h x_m) / M_h", depends_on=dep, member="acc")
    b.output("tau_m", "N", "tau_m = M_m a_m + B_m v_m + K_m x_m - F_e (Eq. 72)", depends_on=("F_e", "F_h_star"))
    b.member("x", "x", 2, "position, velocity")
    return b.build(runtime=("rt_ode",))


def _four_channel() -> Component:
    Mm, Bm, Km = MASTER_DEFAULT
    Ms, Bs, Ks = SLAVE_DEFAULT
    g = {**PD_DEFAULT}
    g.update(
        {
            "C1_a": Ms,
            "C1_v": Bs + g["Kv_s"],
            "C1_x": Ks + g["Kx_s"],
            "C2": 1.0,
            "C3": 1.0,
            "C4_a": -Mm,
            "C4_v": -(Bm + g["Kv_m"]),
            "C4_x": -(Km + g["Kx_m"]),
        }
    )
    text = {
        "Kv_m": "C_m velocity gain (C_m = Kv_m + Kx_m/s)",
        "Kx_m": "C_m position gain",
        "Kv_s": "C_s velocity gain (C_s = Kv_s + Kx_s/s)",
        "Kx_s": "C_s position gain",
        "C1_a": "C_1 on a_m (C_1 = C1_a s + C1_v + C1_x/s; transparent: M_s)",
        "C1_v": "C_1 on v_m (transparent: B_s + Kv_s)",
        "C1_x": "C_1 on x_m (transparent: K_s + Kx_s)",
        "C2": "C_2 on F_e (transparent: 1)",
        "C3": "C_3 on F_h (transparent: 1)",
        "C4_a": "C_4 on a_s (C_4 = C4_a s + C4_v + C4_x/s; transparent: -M_m)",
        "C4_v": "C_4 on v_s (transparent: -(B_m + Kv_m))",
        "C4_x": "C_4 on x_s (transparent: -(K_m + Kx_m))",
    }
    title = "four-channel bilateral control (Eqs. 58-59, ERRATA sign of 59), optional first-order laws"
    b = _builder("teleop_four_channel", title, "four_channel", "teleop_controller_component('four_channel')")
    for key, value in g.items():
        b.parameter(key, value, "", text[key])
    for c, name in FOUR_CHANNEL_FILTERS:
        b.parameter(f"Tf_{c}", 0.0, "s", f"time constant >= 0 of the low-pass {name}/(1 + Tf_{c} s); 0: none")
    b.input("x_m", "m", "master position")
    b.input("v_m", "m/s", "master velocity")
    b.input("a_m", "m/s2", "master acceleration")
    b.input("x_s", "m", "slave position")
    b.input("v_s", "m/s", "slave velocity")
    b.input("a_s", "m/s2", "slave acceleration")
    b.input("F_h", "N", "force of the operator on the master")
    b.input("F_e", "N", "force of the slave on the environment")
    b.output(
        "tau_m",
        "N",
        "tau_m = -C_m v_m - C_4 v_s - C_2 F_e (Eq. 58)",
        depends_on=("x_m", "v_m", "x_s", "v_s", "a_s", "F_e"),
    )
    b.output(
        "tau_s",
        "N",
        "tau_s = -C_s v_s + C_1 v_m + C_3 F_h (Eq. 59, ERRATA sign)",
        depends_on=("x_m", "v_m", "a_m", "x_s", "v_s", "F_h"),
    )
    b.member("x", "yf", len(FOUR_CHANNEL_FILTERS), "filter states of C_m, C_s, C_1, C_2, C_3, C_4")
    return b.build(precision_generic=True)


def _wave_slave_pd() -> Component:
    """``teleop_wave_slave_pd``: the wave decoder and the slave PD solved together, x_c integrated exactly."""
    Kd, Kp = PD_DEFAULT["Kv_s"], PD_DEFAULT["Kx_s"]
    title = "slave PD behind a wave-variable channel, decoder and PD law solved together (Niemeyer-Slotine)"
    b = _builder("teleop_wave_slave_pd", title, "wave_slave_pd", "teleop_controller_component('wave_slave_pd')")
    b.parameter("b", Kd, "N.s/m", "wave impedance b > 0, equal to the channel's b (default matched to Kd)")
    b.parameter("Kd", Kd, "N.s/m", "PD damping Kd >= 0 on v_sd - v_s")
    b.parameter("Kp", Kp, "N/m", "PD stiffness Kp >= 0 on x_c")
    b.parameter("x_c0", 0.0, "m", "initial x_c (x_c = x_c0 + integral of v_sd - v_s)")
    b.input("u_s", "", "forward wave received at the slave side (channel output u_s)")
    b.input("x_s", "m", "slave position")
    b.input("v_s", "m/s", "slave velocity")
    dep = ("u_s", "v_s")
    b.output("tau_s", "N", "force on the slave tau_s = F_s = Kd (v_sd - v_s) + Kp x_c", depends_on=dep)
    b.output(
        "F_s",
        "N",
        "the same force, for the channel's F_s input: (Kd r u_s - Kd b v_s + Kp b x_c)/(b + Kd)",
        depends_on=dep,
    )
    b.output("v_sd", "m/s", "decoded velocity command v_sd = (r u_s - F_s)/b", depends_on=dep)
    b.output("x_c", "m", "PD position state x_c = x_c0 + integral of (v_sd - v_s)", group="x")
    b.output("x_sd", "m", "commanded position x_s + x_c", depends_on=("x_s",))
    return b.build(precision_generic=True)


def _nominal_parameters(b: ComponentBuilder, nominal: bool) -> None:
    """M_s, B_s, K_s of teleop_slave and M0, M1, omega_M, … of teleop_environment_smooth (same names, defaults)."""
    Ms, Bs, Ks = SLAVE_DEFAULT
    prefix = "nominal " if nominal else ""
    for name, value, unit, text in (
        ("M_s", Ms, "kg", "slave mass"),
        ("B_s", Bs, "N.s/m", "slave damping"),
        ("K_s", Ks, "N/m", "slave stiffness"),
        ("M0", 0.5, "kg", "environment mass offset"),
        ("M1", 0.2, "kg", "environment mass amplitude"),
        ("omega_M", 2.0 * math.pi, "rad/s", "angular frequency of M_e"),
        ("B0", 20.0, "N.s/m", "offset of B_e"),
        ("B1", 5.0, "N.s/m", "amplitude of B_e"),
        ("omega_B", math.pi, "rad/s", "angular frequency of B_e"),
        ("K0", 1000.0, "N/m", "offset of K_e"),
        ("K1", 300.0, "N/m", "amplitude of K_e"),
        ("omega_K", 3.0 * math.pi, "rad/s", "angular frequency of K_e"),
    ):
        b.parameter(name, value, unit, prefix + text)


def _known_tv(law: str = "known_tv") -> Component:
    disturbed = law == "disturbed_tv"
    if disturbed:
        title = "slave control for time-varying parameters with unknown disturbances (Eq. 90, Design II)"
        b = _builder("teleop_disturbed_tv_slave", title, "known_tv_slave", f"teleop_controller_component({law!r})")
        tau_text = "tau_s = Y theta0(t) + dM0 xd_s - K_D s (1 + |Y|^2 + xd_s^2) (Eq. 90)"
        th_text, v_text = "nominal {}_0(t)", "V = M_0(t) s^2 / 2 (Eq. 86 with the nominal M_0)"
    else:
        title = "slave control for known time-varying parameters (Eq. 84)"
        b = _builder("teleop_known_tv_slave", title, "known_tv_slave", f"teleop_controller_component({law!r})")
        tau_text = "tau_s = Y theta(t) + dM xd_s - K_D s (Eq. 84)"
        th_text, v_text = "current {}(t)", "V = M(t) s^2 / 2 (Eq. 86)"
    b.parameter("Lambda", 20.0, "Hz", "Lambda > 0 of v = v_m - Lambda e")
    b.parameter(
        "KD",
        100.0,
        "N.s/m",
        "K_D > 0, K_D > dM0/2 + rho2/2 + k0 (Eq. 90)" if disturbed else "K_D > 0, K_D > dM/2 - B (Eq. 87)",
    )
    _nominal_parameters(b, nominal=disturbed)
    dep = _slave_inputs(b)
    _tracking_outputs(b, tau_text, dep)
    for k, n in enumerate(("M", "B", "K")):
        b.output(f"theta[{k + 1}]", "", th_text.format(n))
    b.output("V", "", v_text, depends_on=_S_DEPS)
    return b.build({"law": law}, precision_generic=True)


def _adaptive_tv(law: str) -> Component:
    """``param_tv`` (Eqs. 95–101) and ``unparam_tv`` (Eqs. 102–108), see docs/teleoperator-fmus.md."""
    unparam = law == "unparam_tv"
    if unparam:
        title = "adaptive slave control for unparametrizable time-varying parameters (Eqs. 104-108, Design II)"
        b = _builder("teleop_unparam_tv_slave", title, "unparam_tv_slave", f"teleop_controller_component({law!r})")
    else:
        title = "adaptive slave control for parametrizable time-varying parameters (Eqs. 95-101, Design I)"
        b = _builder("teleop_param_tv_slave", title, "param_tv_slave", f"teleop_controller_component({law!r})")
    b.parameter("Lambda", 20.0, "Hz", "Lambda > 0 of v = v_m - Lambda e")
    b.parameter("KD", 100.0, "N.s/m", "K_D > 0 (Eq. 104)" if unparam else "K_D > 0 (Eq. 97)")
    b.parameter("omega_M", 2.0 * math.pi, "rad/s", "known angular frequency of M(t) in Y_0 and Z")
    b.parameter("omega_B", math.pi, "rad/s", "known angular frequency of B(t) in Y_0")
    b.parameter("omega_K", 3.0 * math.pi, "rad/s", "known angular frequency of K(t) in Y_0")
    b.parameters("Gamma_theta", GAMMA_THETA_DEFAULT, "", lambda j: f"adaptation gain of {THETA0_NAMES[j]} (Eq. 100)")
    b.parameter("Gamma_psi", 1.0e3, "", "adaptation gain of psi_0 = M1 (Eq. 101)")
    b.parameters(
        "theta0_init", [0.5 * v for v in THETA0_DEFAULT], "", lambda j: f"initial estimate of {THETA0_NAMES[j]}"
    )
    b.parameter("psi0_init", 0.5 * THETA0_DEFAULT[1], "kg", "initial estimate of psi_0 = M1")
    b.parameters("theta0_ref", THETA0_DEFAULT, "", lambda j: f"true {THETA0_NAMES[j]} (monitoring: V only)")
    b.parameter("psi0_ref", THETA0_DEFAULT[1], "kg", "true psi_0 (monitoring: V only)")
    if unparam:
        b.parameter("M1_bound", 1500.0, "", "M_1 > 0: sigma_theta = 0 while |theta_hat0| < M_1 (Eq. 107)")
        b.parameter("M2_bound", 1.0, "kg", "M_2 > 0: sigma_psi = 0 while |psi_hat0| < M_2 (Eq. 108)")
        b.parameter("sigma_theta0", 1.0e-6, "", "sigma_theta0 > 0 (Eq. 107)")
        b.parameter("sigma_psi0", 1.0e-3, "", "sigma_psi0 > 0 (Eq. 108)")
        b.parameter("solver_step", 1.0e-3, "s", "largest RK4 sub-step of the adaptation ODEs")
    dep = _slave_inputs(b)
    tau_text = "tau_s = Y Y0 theta_hat0 + Z psi_hat0 - K_D s" + (
        " - K_D s |Y|^2 - K_D s Y1^2 (Eq. 104)" if unparam else " (Eq. 97)"
    )
    _tracking_outputs(b, tau_text, dep)
    for j in range(6):
        b.output(f"theta_hat0[{j + 1}]", "", f"estimate of {THETA0_NAMES[j]}", group="x")
    b.output("psi_hat0", "kg", "estimate of psi_0 = M1", group="x")
    b.member("x", "carry", 7, "what rounding took from theta_hat0, psi_hat0 (compensated sums, rt_ode.h)")
    for k, n in enumerate(("M", "B", "K")):
        b.output(f"theta_hat[{k + 1}]", "", f"current estimate of {n}(t) = (Y0 theta_hat0)_{k + 1}")
    if unparam:
        b.output("sigma_theta", "", "switching sigma_theta (Eq. 107)")
        b.output("sigma_psi", "", "switching sigma_psi (Eq. 108)")
    b.output("V", "", "Lyapunov value of Eq. (99)", depends_on=_S_DEPS)
    return b.build(runtime=("rt_adaptive", "rt_ode") if unparam else ("rt_ode",), precision_generic=True)


def teleop_controller_component(law: str, jumps: int = 2) -> Component:
    """The :class:`Component` of teleoperation law ``law`` (one of :data:`LAWS`; docs/teleoperator-fmus.md).

    ``jumps`` (≥ 1) is the number of switching times of ``law="jumping"``.  ``"force_design"`` returns
    :func:`master_force_design_component` (it replaces the master FMU).
    """
    if law not in LAWS:
        raise ValueError(f"law must be one of {', '.join(LAWS)}, got {law!r}")
    if law in ("adaptive", "jumping"):
        return _adaptive(law, jumps)
    if law == "force_design":
        return master_force_design_component()
    if law in ("known_tv", "disturbed_tv"):
        return _known_tv(law)
    if law in ("param_tv", "unparam_tv"):
        return _adaptive_tv(law)
    if law == "wave_slave_pd":
        return _wave_slave_pd()
    return _four_channel()
