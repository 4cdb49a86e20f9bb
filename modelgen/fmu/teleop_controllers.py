"""Controller FMUs of the 1-DOF teleoperator (paper: "Adaptive Control of Teleoperation Systems", Eqs. 58–108).

One template (``templates/fmu/teleop_controller.c.j2``), FMI 2.0 and 3.0, same style as the plant-side
components of :mod:`.teleop_bodies` (port names x_m, v_m, a_m, tau_m, F_h / x_s, v_s, a_s, tau_s, F_e).
Python references: :mod:`modelgen.teleop_laws`.  Laws (:func:`teleop_controller_component`):

``adaptive`` → ``teleop_adaptive_slave`` (Eqs. 69–70)
    inputs x_m, v_m, a_m, x_s, v_s; e = x_s − x_m, v = v_m − Λe, v̇ = a_m − Λ(v_s − v_m), s = v_s − v,
    Y = [v̇, v, x_s]; τ_s = Y θ̂ − K_D s, θ̂̇ = −Γ Yᵀ s with Γ = diag(``Gamma[1..3]``).  **Convention**: the
    paper's Eq. (70), Γ multiplies (not Γ⁻¹ as in the manipulator FMUs), V = ½(M s² + θ̃ᵀΓ⁻¹θ̃) with the
    monitoring-only parameters ``theta_ref[1..3]`` = true (M, B, K) of slave + environment (Eq. 62).
    Outputs tau_s, e, s, theta_hat[1..3], V.

``jumping`` → ``teleop_jumping_slave`` (Eqs. 73–82), ``jumps`` switching times t_k[1..jumps] (known, Eq. 75),
    l = jumps + 1 intervals [t_k[i−1], t_k[i]) (right-continuous, as the jumping environment):
    τ_s = Y θ̂(t) − K_D s, θ̂(t) = [M̂, Σ B̂_i f_i(t), Σ K̂_i f_i(t)], adaptive laws (79–81) with ``gamma_m``,
    ``gamma_b[i]``, ``gamma_k[i]``.  Outputs tau_s, e, s, theta_hat[1..3] (the active estimates), B_hat_k[i],
    K_hat_k[i] (all), active (i with f_i = 1) and V of Eq. (78) from ``M_ref``, ``B_ref[i]``, ``K_ref[i]``.

``force_design`` → ``teleop_master_force_design`` (Eqs. 71–72), see :func:`master_force_design_component`.
    Replaces master FMU + force controller (the algebraic loop is removed analytically, not lagged).

``four_channel`` → ``teleop_four_channel`` (Eqs. 58–59, ERRATA sign of 59)
    τ_m = −C_m v_m − C_4 v_s − C_2 F_e, τ_s = −C_s v_s + C_1 v_m + C_3 F_h with C_m = Kv_m + Kx_m/s,
    C_s = Kv_s + Kx_s/s (PD on the velocity-integrated positions, x(0) as reference), C_1 = C1_a s + C1_v
    + C1_x/s applied to the master signals (a_m, v_m, x_m), C_4 = C4_a s + C4_v + C4_x/s applied to the slave
    signals, C_2, C_3 static.  The defaults are Lawrence's transparent choice C_1 = Z_s + C_s, C_2 = C_3 = 1,
    C_4 = −(Z_m + C_m) for the default master (M_m = 1, B_m = 2, K_m = 0) and slave (M_s = 2, B_s = 5,
    K_s = 0) of :mod:`.teleop_bodies` (:func:`modelgen.teleop_laws.lawrence_transparent_gains`).
    **First-order laws**: every channel c ∈ {m, s, 1, 2, 3, 4} has an optional low-pass with the time constant
    ``Tf_<c>`` ≥ 0 (``Tf_m``, ``Tf_s``, ``Tf_1`` … ``Tf_4``; not ``tau_*``, the names of the torque outputs):
    C_c(s) = (a s + v + x/s)/(1 + Tf_c s), e.g. C_2 = C2/(1 + Tf_2 s) for a filtered force sensor.  Tf_c = 0
    (default) is the plain law, the same arithmetic as without filters (bit-identical outputs).  With Tf_c > 0
    the channel has a state y_c, at rest at initialization (y_c = 0: the transfer function's zero initial
    condition), Tf_c ẏ_c = u_c − y_c with u_c = a·(acceleration) + v·(velocity) + x·(position) of the held
    inputs (ZOH); the step integrates it exactly, y_c ← y_c + (1 − e^{−h/Tf_c})(u_c − y_c) (``expm1``), for
    any h.  At a communication point the channel contributes y_c: its torque no longer depends directly on
    that channel's inputs (e.g. τ_m on F_e with Tf_2 > 0).  The ModelStructure is fixed at generation and
    keeps declaring every dependency of the unfiltered law — conservative: an importer may see an algebraic
    loop that is none (the master's Newton solver then meets a zero partial derivative, which does no harm:
    scenario f's filtered variant), never miss one.

``known_tv`` → ``teleop_known_tv_slave`` (Eqs. 83–87, Design I for known time-varying parameters)
    τ_s = Y θ(t) + Ṁ(t) ẋ_s − K_D s with θ(t) = [M(t), B(t), K(t)] of teleop_slave (``M_s``, ``B_s``, ``K_s``)
    + teleop_environment_smooth (``M0``, ``M1``, ``omega_M``, ``B0``, … with the same names and defaults):
    M(t) = M_s + M0 + M1 sin(omega_M t), …, Ṁ = M1 omega_M cos(omega_M t) (t: FMU time).  Stateless.  Outputs
    tau_s, e, s, theta[1..3] (the current θ(t)), V = ½ M(t) s² (Eq. 86; V̇ = −(B − ½Ṁ + K_D) s², Eq. 87).

``disturbed_tv`` → ``teleop_disturbed_tv_slave`` (Eqs. 88–94, Design II for time-varying parameters with
    unknown disturbances).  The parameters of ``known_tv`` (same names and defaults) are now the controller's
    *nominal* model θ_0(t), M_0(t) (Eqs. 88–89); the true slave + environment may differ by bounded Δ_θ, Δ_M.
    τ_s = Y θ_0(t) + Ṁ_0(t) ẋ_s − K_D s − K_D s ‖Y‖² − K_D s ẋ_s² (Eq. 90), ‖Y‖ the Euclidean norm of
    Y = [v̇, v, x_s].  The disturbance of M is read as one of Ṁ = Ṁ_0 + Δ_M (the only way M enters Eq. 90; then
    Young's inequality gives the bound under Eq. 90 with K_D > ½Ṁ_0 + ½ρ2 + k0).  Stateless.  Outputs tau_s, e, s,
    theta[1..3] (the nominal θ_0(t)) and V = ½ M_0(t) s²: Eq. (86) with the *nominal* mass (the controller does
    not know M; M and M_0 differ by a bounded amount, so V and ½ M s² bound each other up to constants).

``param_tv`` → ``teleop_param_tv_slave`` (Eqs. 95–101, Design I for parametrizable variations).
    θ(t) = Y_0(t) θ_0 (95) with the known Y_0(t) = blockdiag([1, sin ω_M t], [1, sin ω_B t], [1, sin ω_K t]) (3×6)
    of the smooth environment, unknown constant θ_0 = [M_s+M0, M1, B_s+B0, B1, K_s+K0, K1]; ½Ṁ(ẋ_s + v) = Z ψ_0 (96)
    with Z = ½ ω_M cos(ω_M t)(ẋ_s + v), ψ_0 = M1.  Frequencies ``omega_M``, ``omega_B``, ``omega_K`` are known
    parameters.  τ_s = Y Y_0 θ̂_0 + Z ψ̂_0 − K_D s (97), θ̂̇_0 = −Γ_θ Y_0ᵀ Yᵀ s (100), ψ̂̇_0 = −Γ_ψ Z s (101),
    Γ_θ = diag(``Gamma_theta[1..6]``), Γ_ψ = ``Gamma_psi`` (multiplying, as in Eq. 100; V uses Γ⁻¹).  Initial
    estimates ``theta0_init[1..6]``, ``psi0_init``.  Verified derivation (see
    :func:`modelgen.teleop_laws.param_tv_torque`): V of Eq. (99) has V̇ = −(B + K_D) s² — the paper's Eq. (98)
    misses the factor Y_0 and its V̇ = −K_D s² drops the (helpful) B.  Outputs tau_s, e, s, theta_hat0[1..6],
    psi_hat0, theta_hat[1..3] = Y_0(t) θ̂_0 (current estimate of [M, B, K](t)) and V of Eq. (99) from the
    monitoring-only ``theta0_ref[1..6]``, ``psi0_ref`` (M(t) = θ_0,1 + θ_0,2 sin ω_M t of the reference).

``unparam_tv`` → ``teleop_unparam_tv_slave`` (Eqs. 102–112, Design II for unparametrizable variations).
    As ``param_tv`` plus τ_s −= K_D s ‖Y‖² + K_D s Y_1², Y_1 = ẋ_s + v (Eq. 104 with the paper's remark on Y_1),
    and the σ-modification θ̂̇_0 = −Γ_θ Y_0ᵀYᵀ s − Γ_θ σ_θ θ̂_0 (105), ψ̂̇_0 = −Γ_ψ Z s − Γ_ψ σ_ψ ψ̂_0 (106) with the
    switching σ of Eqs. (107–108) as in ERRATA (Eq. 19): σ = 0 below the bound, σ0(‖·‖/M − 1) up to twice it, σ0
    beyond; parameters ``M1_bound`` (on the Euclidean ‖θ̂_0‖ of all six entries), ``M2_bound`` (on |ψ̂_0|),
    ``sigma_theta0``, ``sigma_psi0``, ``solver_step``.  Extra outputs sigma_theta, sigma_psi.

``wave_slave_pd`` → ``teleop_wave_slave_pd`` (slave side of the wave-variable channel, Niemeyer–Slotine PD)
    Inputs ``u_s`` (the forward wave received from ``channel_wave[_strict]``, its output ``u_s[i]``), ``x_s``,
    ``v_s``; parameters ``b`` (the wave impedance, **must equal the channel's** — the channel's generic default
    is 1, this FMU's 50 = ``Kd``, so set both), ``Kd``, ``Kp`` (≥ 0), ``x_c0``.  The channel's decoder
    v_sd = (r u_s − F_s)/b (r = √(2b)) and the PD law F_s = Kd (v_sd − v_s) + Kp x_c, x_c = ∫(v_sd − v_s) dt
    (x_c(0) = ``x_c0``) are one linear algebraic loop, solved here in closed form:
    F_s = (Kd r u_s − Kd b v_s + Kp b x_c)/(b + Kd), v_sd = (r u_s − F_s)/b.  Outputs ``tau_s`` = ``F_s`` (the
    same value twice: the force on the slave and the channel's slave-side input ``F_s[i]``; positive F_s pushes
    the slave and opposes v_sd in the channel), ``v_sd`` (equal to the channel's own v_sd[i] once F_s is fed
    back: a check of the algebra), ``x_c`` and ``x_sd`` = x_s + x_c (the commanded position, x_c0 = 0 and
    x_s(0) = 0: the integral of v_sd).  Feedthrough: tau_s, F_s, v_sd ← u_s, v_s; x_sd ← x_s; x_c ← none.
    With the strict channel (u_s depends on no input) the loop F_s → channel → u_s is broken by the delay line.
    Integration: with v_sd substituted, ẋ_c = v_sd − v_s = a − c x_c, a = (r u_s − b v_s)/(b + Kd),
    c = Kp/(b + Kd) ≥ 0 — v_sd itself moves inside the step through x_c, only u_s and v_s are held — so the
    step is the exact exponential x_c(t + h) = x_c + h φ(c h)(a − c x_c), φ(z) = (1 − e^{−z})/z (``expm1``,
    φ(0) = 1), for every h (no stability limit).  Consequence for the sampled signals: x_c(t_n) − x_c0 =
    φ(c h) Σ_k h (v_sd(t_k) − v_s(t_k)) exactly.  The channel holds the sampled v_sd(t_k) over the step, so in
    the coupled sampled loop the PD spring acts as the compliance 1/Kp + δ, δ = (1/φ − 1)/Kp ≈ h/(2(b + Kd)):
    a first-order sampling effect on the static balance (scenario d: −3.3e-4 on the force at h = 1 ms), which
    the scenario test predicts exactly.  (Holding v_sd instead, i.e. forward Euler on x_c, would keep the
    channel's discrete drift invariant exact, but it is not the solution under the held u_s, v_s.)

Sampling rule (all laws): the outputs depend directly on the inputs (direct feedthrough, declared in the
ModelStructure; a filtered four-channel channel contributes its state instead, see above) and are recomputed
whenever inputs are set; over a communication step the inputs are held
(ZOH).  For ``adaptive`` and ``jumping`` the adaptation rates are then constant in time except for the indicator
functions f_i(t), and the FMU integrates them exactly: θ̂ += h θ̂̇, and B̂_i, K̂_i advance by the rate times the
time spent in interval i (a switching time inside a step splits it).  The indicator in τ_s is f_i at the current
time.  For ``param_tv`` the rates (100–101) vary inside the step only through sin(ω τ), cos(ω_M τ): integrated
exactly too (∫ sin ωτ dτ = (2/ω) sin(ω(t + h/2)) sin(ωh/2), no cancellation).  For ``unparam_tv`` σ depends on
the estimate, so (105–106) are integrated by classical RK4 with the time advancing, n = ceil(h / dt_max) equal
sub-steps, dt_max = min(solver_step, ½ / max(Γ_θ,j σ_θ0, Γ_ψ σ_ψ0)) (the leakage stays well inside RK4's
stability region); fourth order while σ is smooth along the step, lower order at a step where ‖θ̂_0‖ crosses
M_1 or 2M_1 (σ's derivative jumps there; measured in the tests against SciPy).  The Python references
(:mod:`modelgen.teleop_laws`) do the same arithmetic.

Sampled high-gain damping.  The Design II terms K_D s (‖Y‖² + ẋ_s²) (Eq. 90) and K_D s (‖Y‖² + Y_1²) (104) are
nonlinear damping held over a step: the sampled loop needs roughly h K_D (1 + ‖Y‖² + …)/M < 2, which large
initial errors (‖Y‖² grows with v̇ = a_m − Λ(v_s − v_m)) or a large K_D violate; the scenarios start from rest.

Algebraic loop of the force design.  With (72), τ_m = M_m a_m + B_m v_m + K_m x_m − F_e needs the master
acceleration that τ_m itself produces; substituting it into Eq. (56) gives 0·ẍ_m = F_h − F_e: the master's own
dynamics cancel and the constraint F_h = F_e (Eq. 71) remains.  The master's motion is then fixed by the
operator, Eq. (60), M_h ẍ_m + B_h ẋ_m + K_h x_m = F_h* − F_h = F_h* − F_e.  ``teleop_master_force_design``
integrates exactly this reduced ODE (RK4, the same sub-stepping as the master FMU) from the operator's own
force ``F_h_star`` (an output of the operator FMU that depends on time only) and ``F_e``, and outputs x_m,
v_m, the acceleration a_m of the current state under the current inputs (feedthrough) and τ_m of Eq. (72)
computed from that same a_m.  Fed back to the operator FMU (same M_h, B_h, K_h), the operator's
F_h = F_h* − (M_h a_m + B_h v_m + K_h x_m) equals F_e up to rounding at every communication point, and Eq. (56)
holds with that F_h and τ_m — no lagged acceleration, no iteration.  The price: the component needs the
operator's impedance (M_h > 0, B_h, K_h as parameters), which the physical coupled system supplies by itself.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .component import Component
from .teleop_bodies import _component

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
# state array yf[] (the same order as modelgen.teleop_laws.FOUR_CHANNELS)
FOUR_CHANNEL_FILTERS = (("m", "C_m"), ("s", "C_s"), ("1", "C_1"), ("2", "C_2"), ("3", "C_3"), ("4", "C_4"))


@dataclass(frozen=True)
class _V:
    name: str
    field: str
    start: float = 0.0
    unit: str = ""
    text: str = ""
    depends_on: tuple[str, ...] = ()


def _build(model_id, description, source, params, inputs, outputs, context, locals_=(), stop_time=2.0) -> Component:
    return _component(
        model_id,
        description,
        source,
        params,
        inputs,
        outputs,
        context,
        stop_time=stop_time,
        locals_=list(locals_),
        template="teleop_controller.c.j2",
    )


def _slave_inputs() -> list[_V]:
    return [
        _V("x_m", "x_m", unit="m", text="master position"),
        _V("v_m", "v_m", unit="m/s", text="master velocity"),
        _V("a_m", "a_m", unit="m/s2", text="master acceleration"),
        _V("x_s", "x_s", unit="m", text="slave position"),
        _V("v_s", "v_s", unit="m/s", text="slave velocity"),
    ]


def _adaptive(law: str, jumps: int) -> Component:
    inputs = _slave_inputs()
    dep = tuple(u.name for u in inputs)
    params = [
        _V("Lambda", "Lambda", 20.0, "Hz", "Lambda > 0 of v = v_m - Lambda e (Eq. 69)"),
        _V("KD", "KD", 100.0, "N.s/m", "K_D > 0 (Eq. 69/76)"),
    ]
    names = ("M", "B", "K")
    if law == "adaptive":
        params += [
            _V(
                f"Gamma[{k + 1}]",
                f"Gamma[{k}]",
                g,
                "",
                f"adaptation gain Gamma_{k + 1} of {names[k]} (rate -Gamma Y^T s, Eq. 70)",
            )
            for k, g in enumerate((1.0e3, 1.0e4, 1.0e7))
        ]
        params += [
            _V(f"theta_hat0[{k + 1}]", f"theta_hat0[{k}]", 0.5 * THETA_DEFAULT[k], "", f"initial estimate of {n}")
            for k, n in enumerate(names)
        ]
        params += [
            _V(f"theta_ref[{k + 1}]", f"theta_ref[{k}]", THETA_DEFAULT[k], "", f"true {n} (monitoring: V only)")
            for k, n in enumerate(names)
        ]
        extra_out: list[_V] = []
        locals_: list[_V] = []
        title = "adaptive slave control for unknown constant parameters (Eqs. 69-70)"
        model_id = "teleop_adaptive_slave"
        source = "teleop_controller_component('adaptive')"
        stop = 2.0
    else:
        if isinstance(jumps, bool) or not isinstance(jumps, int) or jumps < 1:
            raise ValueError(f"jumps must be an integer >= 1, got {jumps!r}")
        L = jumps + 1
        params += [
            _V(f"t_k[{k + 1}]", f"t_k[{k}]", float(k + 1), "s", f"switching time {k + 1} (Eq. 75)")
            for k in range(jumps)
        ]
        params.append(_V("gamma_m", "gamma_m", 1.0e3, "", "gamma_m > 0 (Eq. 79)"))
        params += [
            _V(f"gamma_b[{i + 1}]", f"gamma_b[{i}]", 1.0e4, "", f"gamma_b{i + 1} > 0 (Eq. 80)") for i in range(L)
        ]
        params += [
            _V(f"gamma_k[{i + 1}]", f"gamma_k[{i}]", 1.0e7, "", f"gamma_k{i + 1} > 0 (Eq. 81)") for i in range(L)
        ]
        params.append(_V("M_hat0", "M_hat0", 0.5 * THETA_DEFAULT[0], "kg", "initial estimate of M"))
        params += [
            _V(f"B_hat0[{i + 1}]", f"B_hat0[{i}]", 10.0, "N.s/m", f"initial estimate of B_{i + 1}") for i in range(L)
        ]
        params += [
            _V(f"K_hat0[{i + 1}]", f"K_hat0[{i}]", 500.0, "N/m", f"initial estimate of K_{i + 1}") for i in range(L)
        ]
        params.append(_V("M_ref", "M_ref", THETA_DEFAULT[0], "kg", "true M (monitoring: V only)"))
        # defaults: teleop_slave + teleop_environment_jumping (B_k[i] = 10 i, K_k[i] = 500 i)
        params += [
            _V(f"B_ref[{i + 1}]", f"B_ref[{i}]", 5.0 + 10.0 * (i + 1), "N.s/m", f"true B_{i + 1} (V only)")
            for i in range(L)
        ]
        params += [
            _V(f"K_ref[{i + 1}]", f"K_ref[{i}]", 500.0 * (i + 1), "N/m", f"true K_{i + 1} (V only)") for i in range(L)
        ]
        extra_out = [
            _V(f"B_hat_k[{i + 1}]", f"B_hat_k[{i}]", unit="N.s/m", text=f"estimate of B_{i + 1}") for i in range(L)
        ]
        extra_out += [
            _V(f"K_hat_k[{i + 1}]", f"K_hat_k[{i}]", unit="N/m", text=f"estimate of K_{i + 1}") for i in range(L)
        ]
        extra_out.append(_V("active", "active", unit="1", text="index i with f_i(t) = 1 (Eq. 75)"))
        locals_ = [_V("M_hat", "M_hat")]
        title = f"adaptive slave control for jumping parameters, {jumps} switching times (Eqs. 73-82)"
        model_id = "teleop_jumping_slave"
        source = f"teleop_controller_component('jumping', jumps={jumps})"
        stop = float(jumps + 1)
    outputs = [
        _V("tau_s", "tau_s", unit="N", text="slave control force tau_s = Y theta_hat - K_D s", depends_on=dep),
        _V("e", "e", unit="m", text="position error e = x_s - x_m", depends_on=("x_m", "x_s")),
        _V("s", "s", unit="m/s", text="s = v_s - v = de/dt + Lambda e", depends_on=("x_m", "v_m", "x_s", "v_s")),
    ]
    outputs += [
        _V(f"theta_hat[{k + 1}]", f"theta_hat[{k}]", text=f"{'active ' if law == 'jumping' else ''}estimate of {n}")
        for k, n in enumerate(names)
    ]
    outputs += extra_out
    outputs.append(
        _V(
            "V",
            "V",
            text="Lyapunov value " + ("(Eq. 78)" if law == "jumping" else "1/2 (M s^2 + th~' Gamma^-1 th~)"),
            depends_on=("x_m", "v_m", "x_s", "v_s"),
        )
    )
    return _build(
        model_id,
        f"1-DOF teleoperator: {title}",
        source,
        params,
        inputs,
        outputs,
        {"law": law, "title": title, "n_jumps": jumps if law == "jumping" else 0},
        locals_=locals_,
        stop_time=stop,
    )


def master_force_design_component() -> Component:
    """``teleop_master_force_design``: master (56) + force design (72) + the operator's impedance (60), reduced
    to M_h ẍ_m + B_h ẋ_m + K_h x_m = F_h* − F_e (module doc).  Inputs ``F_h_star``, ``F_e``; outputs ``x_m``,
    ``v_m`` (state), ``a_m`` and ``tau_m`` (feedthrough from F_h_star, F_e)."""
    Mm, Bm, Km = MASTER_DEFAULT
    Mh, Bh, Kh = OPERATOR_DEFAULT
    params = [
        _V("M_m", "M_m", Mm, "kg", "master mass M_m (the controller's Z_m, Eq. 72)"),
        _V("B_m", "B_m", Bm, "N.s/m", "master damping B_m"),
        _V("K_m", "K_m", Km, "N/m", "master stiffness K_m"),
        _V("M_h", "M_h", Mh, "kg", "operator mass M_h > 0 (Eq. 60; equal to the operator FMU's)"),
        _V("B_h", "B_h", Bh, "N.s/m", "operator damping B_h >= 0 (Eq. 60)"),
        _V("K_h", "K_h", Kh, "N/m", "operator stiffness K_h >= 0 (Eq. 60)"),
        _V("x0", "x0", 0.0, "m", "initial position x_m(0)"),
        _V("v0", "v0", 0.0, "m/s", "initial velocity v_m(0)"),
        _V("solver_step", "solver_step", 1e-3, "s", "largest RK4 step inside a communication step"),
    ]
    inputs = [
        _V("F_h_star", "F_h_star", unit="N", text="force generated by the operator F_h* (operator FMU output)"),
        _V("F_e", "F_e", unit="N", text="force of the slave on the environment F_e"),
    ]
    dep = ("F_h_star", "F_e")
    outputs = [
        _V("x_m", "pos", unit="m", text="master position"),
        _V("v_m", "vel", unit="m/s", text="master velocity"),
        _V(
            "a_m", "acc", unit="m/s2", text="master acceleration (F_h* - F_e - B_h v_m - K_h x_m) / M_h", depends_on=dep
        ),
        _V(
            "tau_m",
            "tau_m",
            unit="N",
            text="tau_m = M_m a_m + B_m v_m + K_m x_m - F_e (Eq. 72)",
            depends_on=("F_e", "F_h_star"),
        ),
    ]
    title = "master with the force design (Eq. 72) coupled to the operator (Eq. 60): F_h = F_e exactly"
    return _build(
        "teleop_master_force_design",
        f"1-DOF teleoperator: {title}",
        "master_force_design_component()",
        params,
        inputs,
        outputs,
        {"law": "force_design", "title": title, "n_jumps": 0},
        locals_=[_V("x", "x[1]")],
    )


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
    params = [_V(k, k, v, "", text[k]) for k, v in g.items()]
    params += [
        _V(f"Tf_{c}", f"Tf_{c}", 0.0, "s", f"time constant >= 0 of the low-pass {name}/(1 + Tf_{c} s); 0: none")
        for c, name in FOUR_CHANNEL_FILTERS
    ]
    inputs = [
        _V("x_m", "x_m", unit="m", text="master position"),
        _V("v_m", "v_m", unit="m/s", text="master velocity"),
        _V("a_m", "a_m", unit="m/s2", text="master acceleration"),
        _V("x_s", "x_s", unit="m", text="slave position"),
        _V("v_s", "v_s", unit="m/s", text="slave velocity"),
        _V("a_s", "a_s", unit="m/s2", text="slave acceleration"),
        _V("F_h", "F_h", unit="N", text="force of the operator on the master"),
        _V("F_e", "F_e", unit="N", text="force of the slave on the environment"),
    ]
    outputs = [
        _V(
            "tau_m",
            "tau_m",
            unit="N",
            text="tau_m = -C_m v_m - C_4 v_s - C_2 F_e (Eq. 58)",
            depends_on=("x_m", "v_m", "x_s", "v_s", "a_s", "F_e"),
        ),
        _V(
            "tau_s",
            "tau_s",
            unit="N",
            text="tau_s = -C_s v_s + C_1 v_m + C_3 F_h (Eq. 59, ERRATA sign)",
            depends_on=("x_m", "v_m", "a_m", "x_s", "v_s", "F_h"),
        ),
    ]
    title = "four-channel bilateral control (Eqs. 58-59, ERRATA sign of 59), optional first-order laws"
    return _build(
        "teleop_four_channel",
        f"1-DOF teleoperator: {title}",
        "teleop_controller_component('four_channel')",
        params,
        inputs,
        outputs,
        {"law": "four_channel", "title": title, "n_jumps": 0},
        locals_=[_V("yf", f"yf[{len(FOUR_CHANNEL_FILTERS) - 1}]")],
    )


def _wave_slave_pd() -> Component:
    """``teleop_wave_slave_pd``: the wave decoder and the slave PD solved together, x_c integrated exactly
    (module doc)."""
    Kd, Kp = PD_DEFAULT["Kv_s"], PD_DEFAULT["Kx_s"]
    params = [
        _V("b", "b", Kd, "N.s/m", "wave impedance b > 0, equal to the channel's b (default matched to Kd)"),
        _V("Kd", "Kd", Kd, "N.s/m", "PD damping Kd >= 0 on v_sd - v_s"),
        _V("Kp", "Kp", Kp, "N/m", "PD stiffness Kp >= 0 on x_c"),
        _V("x_c0", "x_c0", 0.0, "m", "initial x_c (x_c = x_c0 + integral of v_sd - v_s)"),
    ]
    inputs = [
        _V("u_s", "u_s", unit="", text="forward wave received at the slave side (channel output u_s)"),
        _V("x_s", "x_s", unit="m", text="slave position"),
        _V("v_s", "v_s", unit="m/s", text="slave velocity"),
    ]
    dep = ("u_s", "v_s")
    outputs = [
        _V(
            "tau_s",
            "tau_s",
            unit="N",
            text="force on the slave tau_s = F_s = Kd (v_sd - v_s) + Kp x_c",
            depends_on=dep,
        ),
        _V(
            "F_s",
            "F_s",
            unit="N",
            text="the same force, for the channel's F_s input: (Kd r u_s - Kd b v_s + Kp b x_c)/(b + Kd)",
            depends_on=dep,
        ),
        _V("v_sd", "v_sd", unit="m/s", text="decoded velocity command v_sd = (r u_s - F_s)/b", depends_on=dep),
        _V("x_c", "x_c", unit="m", text="PD position state x_c = x_c0 + integral of (v_sd - v_s)"),
        _V("x_sd", "x_sd", unit="m", text="commanded position x_s + x_c", depends_on=("x_s",)),
    ]
    title = "slave PD behind a wave-variable channel, decoder and PD law solved together (Niemeyer-Slotine)"
    return _build(
        "teleop_wave_slave_pd",
        f"1-DOF teleoperator: {title}",
        "teleop_controller_component('wave_slave_pd')",
        params,
        inputs,
        outputs,
        {"law": "wave_slave_pd", "title": title, "n_jumps": 0},
    )


def _nominal_params() -> list[_V]:
    """M_s, B_s, K_s of teleop_slave and M0, M1, omega_M, … of teleop_environment_smooth (same names, defaults)."""
    Ms, Bs, Ks = SLAVE_DEFAULT
    return [
        _V("M_s", "M_s", Ms, "kg", "slave mass"),
        _V("B_s", "B_s", Bs, "N.s/m", "slave damping"),
        _V("K_s", "K_s", Ks, "N/m", "slave stiffness"),
        _V("M0", "M0", 0.5, "kg", "environment mass offset"),
        _V("M1", "M1", 0.2, "kg", "environment mass amplitude"),
        _V("omega_M", "omega_M", 2.0 * math.pi, "rad/s", "angular frequency of M_e"),
        _V("B0", "B0", 20.0, "N.s/m", "offset of B_e"),
        _V("B1", "B1", 5.0, "N.s/m", "amplitude of B_e"),
        _V("omega_B", "omega_B", math.pi, "rad/s", "angular frequency of B_e"),
        _V("K0", "K0", 1000.0, "N/m", "offset of K_e"),
        _V("K1", "K1", 300.0, "N/m", "amplitude of K_e"),
        _V("omega_K", "omega_K", 3.0 * math.pi, "rad/s", "angular frequency of K_e"),
    ]


def _known_tv(law: str = "known_tv") -> Component:
    inputs = _slave_inputs()
    dep = tuple(u.name for u in inputs)
    disturbed = law == "disturbed_tv"
    params = [
        _V("Lambda", "Lambda", 20.0, "Hz", "Lambda > 0 of v = v_m - Lambda e"),
        _V(
            "KD",
            "KD",
            100.0,
            "N.s/m",
            "K_D > 0, K_D > dM0/2 + rho2/2 + k0 (Eq. 90)" if disturbed else "K_D > 0, K_D > dM/2 - B (Eq. 87)",
        ),
        *_nominal_params(),
    ]
    if disturbed:
        params = [
            p if p.name in ("Lambda", "KD") else _V(p.name, p.field, p.start, p.unit, "nominal " + p.text)
            for p in params
        ]
    names = ("M", "B", "K")
    if disturbed:
        tau_text = "tau_s = Y theta0(t) + dM0 xd_s - K_D s (1 + |Y|^2 + xd_s^2) (Eq. 90)"
        th_text, v_text = "nominal {}_0(t)", "V = M_0(t) s^2 / 2 (Eq. 86 with the nominal M_0)"
        title = "slave control for time-varying parameters with unknown disturbances (Eq. 90, Design II)"
        model_id = "teleop_disturbed_tv_slave"
    else:
        tau_text = "tau_s = Y theta(t) + dM xd_s - K_D s (Eq. 84)"
        th_text, v_text = "current {}(t)", "V = M(t) s^2 / 2 (Eq. 86)"
        title = "slave control for known time-varying parameters (Eq. 84)"
        model_id = "teleop_known_tv_slave"
    outputs = [
        _V("tau_s", "tau_s", unit="N", text=tau_text, depends_on=dep),
        _V("e", "e", unit="m", text="position error e = x_s - x_m", depends_on=("x_m", "x_s")),
        _V("s", "s", unit="m/s", text="s = v_s - v", depends_on=("x_m", "v_m", "x_s", "v_s")),
    ]
    outputs += [_V(f"theta[{k + 1}]", f"theta[{k}]", text=th_text.format(n)) for k, n in enumerate(names)]
    outputs.append(_V("V", "V", text=v_text, depends_on=("x_m", "v_m", "x_s", "v_s")))
    return _build(
        model_id,
        f"1-DOF teleoperator: {title}",
        f"teleop_controller_component({law!r})",
        params,
        inputs,
        outputs,
        {"law": law, "title": title, "n_jumps": 0},
    )


THETA0_NAMES = ("M_s+M0", "M1", "B_s+B0", "B1", "K_s+K0", "K1")
# θ_0 of the default slave + smooth environment (Eq. 95) and the default adaptation gains Γ_θ (Eq. 100)
THETA0_DEFAULT = (2.5, 0.2, 25.0, 5.0, 1000.0, 300.0)
GAMMA_THETA_DEFAULT = (1.0e3, 1.0e3, 1.0e4, 1.0e4, 1.0e7, 1.0e7)


def _adaptive_tv(law: str) -> Component:
    """``param_tv`` (Eqs. 95–101) and ``unparam_tv`` (Eqs. 102–108), see the module doc."""
    inputs = _slave_inputs()
    dep = tuple(u.name for u in inputs)
    unparam = law == "unparam_tv"
    params = [
        _V("Lambda", "Lambda", 20.0, "Hz", "Lambda > 0 of v = v_m - Lambda e"),
        _V("KD", "KD", 100.0, "N.s/m", "K_D > 0 (Eq. 104)" if unparam else "K_D > 0 (Eq. 97)"),
        _V("omega_M", "omega_M", 2.0 * math.pi, "rad/s", "known angular frequency of M(t) in Y_0 and Z"),
        _V("omega_B", "omega_B", math.pi, "rad/s", "known angular frequency of B(t) in Y_0"),
        _V("omega_K", "omega_K", 3.0 * math.pi, "rad/s", "known angular frequency of K(t) in Y_0"),
    ]
    params += [
        _V(f"Gamma_theta[{j + 1}]", f"Gamma_theta[{j}]", g, "", f"adaptation gain of {THETA0_NAMES[j]} (Eq. 100)")
        for j, g in enumerate(GAMMA_THETA_DEFAULT)
    ]
    params.append(_V("Gamma_psi", "Gamma_psi", 1.0e3, "", "adaptation gain of psi_0 = M1 (Eq. 101)"))
    params += [
        _V(f"theta0_init[{j + 1}]", f"theta0_init[{j}]", 0.5 * v, "", f"initial estimate of {THETA0_NAMES[j]}")
        for j, v in enumerate(THETA0_DEFAULT)
    ]
    params.append(_V("psi0_init", "psi0_init", 0.5 * THETA0_DEFAULT[1], "kg", "initial estimate of psi_0 = M1"))
    params += [
        _V(f"theta0_ref[{j + 1}]", f"theta0_ref[{j}]", v, "", f"true {THETA0_NAMES[j]} (monitoring: V only)")
        for j, v in enumerate(THETA0_DEFAULT)
    ]
    params.append(_V("psi0_ref", "psi0_ref", THETA0_DEFAULT[1], "kg", "true psi_0 (monitoring: V only)"))
    if unparam:
        params += [
            _V("M1_bound", "M1_bound", 1500.0, "", "M_1 > 0: sigma_theta = 0 while |theta_hat0| < M_1 (Eq. 107)"),
            _V("M2_bound", "M2_bound", 1.0, "kg", "M_2 > 0: sigma_psi = 0 while |psi_hat0| < M_2 (Eq. 108)"),
            _V("sigma_theta0", "sigma_theta0", 1.0e-6, "", "sigma_theta0 > 0 (Eq. 107)"),
            _V("sigma_psi0", "sigma_psi0", 1.0e-3, "", "sigma_psi0 > 0 (Eq. 108)"),
            _V("solver_step", "solver_step", 1.0e-3, "s", "largest RK4 sub-step of the adaptation ODEs"),
        ]
    tau_text = "tau_s = Y Y0 theta_hat0 + Z psi_hat0 - K_D s" + (
        " - K_D s |Y|^2 - K_D s Y1^2 (Eq. 104)" if unparam else " (Eq. 97)"
    )
    outputs = [
        _V("tau_s", "tau_s", unit="N", text=tau_text, depends_on=dep),
        _V("e", "e", unit="m", text="position error e = x_s - x_m", depends_on=("x_m", "x_s")),
        _V("s", "s", unit="m/s", text="s = v_s - v", depends_on=("x_m", "v_m", "x_s", "v_s")),
    ]
    outputs += [_V(f"theta_hat0[{j + 1}]", f"theta_hat0[{j}]", text=f"estimate of {THETA0_NAMES[j]}") for j in range(6)]
    outputs.append(_V("psi_hat0", "psi_hat0", unit="kg", text="estimate of psi_0 = M1"))
    outputs += [
        _V(f"theta_hat[{k + 1}]", f"theta_hat[{k}]", text=f"current estimate of {n}(t) = (Y0 theta_hat0)_{k + 1}")
        for k, n in enumerate(("M", "B", "K"))
    ]
    if unparam:
        outputs += [
            _V("sigma_theta", "sigma_theta", text="switching sigma_theta (Eq. 107)"),
            _V("sigma_psi", "sigma_psi", text="switching sigma_psi (Eq. 108)"),
        ]
    outputs.append(_V("V", "V", text="Lyapunov value of Eq. (99)", depends_on=("x_m", "v_m", "x_s", "v_s")))
    if unparam:
        title = "adaptive slave control for unparametrizable time-varying parameters (Eqs. 104-108, Design II)"
        model_id = "teleop_unparam_tv_slave"
    else:
        title = "adaptive slave control for parametrizable time-varying parameters (Eqs. 95-101, Design I)"
        model_id = "teleop_param_tv_slave"
    return _build(
        model_id,
        f"1-DOF teleoperator: {title}",
        f"teleop_controller_component({law!r})",
        params,
        inputs,
        outputs,
        {"law": law, "title": title, "n_jumps": 0},
    )


def teleop_controller_component(law: str, jumps: int = 2) -> Component:
    """The :class:`Component` of teleoperation law ``law`` (one of :data:`LAWS`; module doc).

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
