"""The teleoperator two-port (Eqs. 56–68, 72): the hybrid matrix, the transmitted impedance and Llewellyn's
absolute stability, identified from co-simulations and judged by the linear analysis.

Four architectures on the same bodies (master, Eq. 56: M_m = 1 kg, B_m = 2 N·s/m, K_m = 0; slave, Eq. 57: M_s = 2
kg, B_s = 5 N·s/m, K_s = 0; PD laws C_m = 20 + 100/s, C_s = 50 + 500/s as in scenario f), all channels of the
form C = a s + v + x/s (``teleop_four_channel``, Eqs. 58–59 with the ERRATA sign of 59):

* **position–position**: τ_m = C_m (v_s − v_m), τ_s = C_s (v_m − v_s): C_1 = C_s, C_4 = −C_m, C_2 = C_3 = 0;
* **force–position** (direct force reflection): τ_m = −K_f F_e, τ_s = C_s (v_m − v_s): C_2 = K_f = 1, C_1 = C_s,
  C_m = C_3 = C_4 = 0;
* **Lawrence's transparent four-channel** (``cosim.analysis.lawrence_transparent``): C_1 = Z_s + C_s,
  C_2 = C_3 = 1, C_4 = −(Z_m + C_m), so H = [[0, −1], [1, 0]] and Z_t = Z_e (ERRATA);
* **the force design (72)** (``cosim.analysis.force_design``): C_m = −Z_m, C_2 = 1, C_4 = 0 (H11 = 0, H12 = −1),
  with the slave's PD tracking C_1 = C_s, C_3 = 0.  The paper closes the slave by the adaptive law (69–70),
  whose estimates include the environment (θ = [M_s + M_e, …]): a slave controller that depends on the
  termination has no two-port H, so the linear two-port uses the PD slave.  C_m = −Z_m needs the master's own
  acceleration (an algebraic loop of zero gain margin); ``teleop_master_force_design`` is the exact reduced
  master (its motion M_h ẍ_m + B_h ẋ_m + K_h x_m = F_h* − F_e with the operator's impedance).

At each frequency ω two co-simulations with the same operator (Eq. 60, F_h* = 5 sin ωt) and two passive
environments (Eq. 61: the free slave and a stiff, damped wall) give two independent pairs ([v_e; −F_e], [F_h; v_h])
of phasors (least squares over whole periods in steady state); the 2×2 solve H = [F_h; v_h]·[v_e; −F_e]⁻¹
identifies every entry of Eq. (68) (ERRATA's H22), compared in magnitude and phase with ``hybrid_matrix``; the
wall's run gives Z_t = F_h/v_h, compared with (H11 − H12 Z_e)(H21 − H22 Z_e)⁻¹ and with Z_e (Definition 1).

Llewellyn's absolute stability (``cosim.analysis.stability``): the analysis' verdict on 10⁻²–10⁴ rad/s, η and
Re h11, Re h22 from the identified H at the co-simulated frequencies, and the counter-example the criterion implies:
a free response between a passive operator and a passive spring, which grows for the two-ports that are not
absolutely stable (force–position, the force design) and decays for the others, at the rate of the rightmost pole
of the terminated system (``stability.closed_loop_poles``).  The tolerances are explained in :data:`NOTES`.
"""

from __future__ import annotations

import cmath
import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass

import control as ct
import numpy as np

from ..analysis import (
    force_design,
    hybrid_matrix,
    impedance,
    is_transparent,
    lawrence_transparent,
    transmitted_impedance_response,
)
from ..analysis.stability import (
    closed_loop_poles,
    frequency_response,
    hybrid_parameters_at,
    llewellyn,
    llewellyn_eta,
)
from .check import Check, Context, Group, at_least, at_most, close
from .figures import pyplot, save
from .signals import envelope_rate, fit_fundamental, peaks
from .systems import simulate

TF = ct.TransferFunction

MASTER = {"M_m": 1.0, "B_m": 2.0, "K_m": 0.0}  # Eq. (56)
SLAVE = {"M_s": 2.0, "B_s": 5.0, "K_s": 0.0}  # Eq. (57)
MASTER_PD = (20.0, 100.0)  # C_m = Kv_m + Kx_m/s
SLAVE_PD = (50.0, 500.0)  # C_s = Kv_s + Kx_s/s
K_F = 1.0  # force-reflection gain C_2 of the force–position architecture

#: the operator of the identification runs (Eq. 60) and its force amplitude [N]
OPERATOR = {"M_h": 0.3, "B_h": 30.0, "K_h": 300.0}
AMPLITUDE = 5.0
#: the two environments (Eq. 61, bilateral contact) that terminate the slave port in the two runs of a frequency:
#: the free slave (F_e = 0) gives H11 = F_h/v_e, H21 = v_h/v_e; the stiff, strongly damped wall (F_e large, v_e
#: small) gives H12, H22 nearly as directly: a well-conditioned 2×2 at every frequency
ENVIRONMENTS = {
    "free": {"M0": 0.0, "B0": 0.0, "K0": 0.0},
    "wall": {"M0": 1.0, "B0": 500.0, "K0": 10000.0},
}
#: Z_t is measured with this one
CONTACT = "wall"
#: a passive pair that destabilizes the architectures that are not absolutely stable (Llewellyn's counter-example):
#: a lightly damped grip on an undamped stiff spring
LIGHT_OPERATOR = {"M_h": 0.3, "B_h": 1.0, "K_h": 100.0}
SPRING = {"M0": 0.0, "B0": 0.0, "K0": 1000.0}
KICK = 0.05  # initial master velocity [m/s] of the counter-example runs (no operator force)

H_MAX = 1e-3  # largest macro step [s]
#: each body integrates its input held over the step (a delay h/2: ω h/2 on its velocity); the slave follows the
#: master through the controller, so its velocity lags by both holds (ω h); 2 ω h allows the terminated loop to
#: amplify that by 2
HOLD_FACTOR = 2.0
OMEGA_H = 0.01  # ω h of the identification runs at high frequency: h = min(H_MAX, OMEGA_H/ω)
SETTLE = 1e-3  # the transient decays to this fraction before the fit window: t = ln(1/SETTLE)/|Re p|
FULL_OMEGAS = tuple(np.logspace(0.0, 2.0, 10))  # rad/s: two decades, 10 frequencies
QUICK_OMEGAS = (2.0, 10.0, 50.0)
#: the Llewellyn verdict of the analysis is taken on this grid (rad/s)
VERDICT_OMEGAS = np.logspace(-2.0, 4.0, 1201)

FMUS = {
    "operator": "teleop/fmi2/teleop_operator_sine.fmu",
    "master": "teleop/fmi2/teleop_master_ft.fmu",
    "master_force_design": "teleop/fmi2/teleop_master_force_design.fmu",
    "controller": "teleop/fmi2/teleop_four_channel.fmu",
    "slave": "teleop/fmi2/teleop_slave_ft.fmu",
    "environment": "teleop/fmi2/teleop_environment_constant.fmu",
}

ENTRIES = ((0, 0), (0, 1), (1, 0), (1, 1))
ENTRY_UNITS = {(0, 0): "N·s/m", (0, 1): "", (1, 0): "", (1, 1): "m/(N·s)"}


# ---------------------------------------------------------------------------------------------------------------
# the architectures: FMU parameters and their transfer functions


def body_impedances() -> tuple[TF, TF]:
    """Z_m, Z_s of Eqs. (56), (57) (impedances on velocities)."""
    return impedance(MASTER["M_m"], MASTER["B_m"], MASTER["K_m"]), impedance(SLAVE["M_s"], SLAVE["B_s"], SLAVE["K_s"])


def operator_impedance(operator: dict[str, float]) -> TF:
    """Z_h of Eq. (60)."""
    return impedance(operator["M_h"], operator["B_h"], operator["K_h"])


def environment_impedance(environment: dict[str, float]) -> TF:
    """Z_e of Eq. (61)."""
    return impedance(environment["M0"], environment["B0"], environment["K0"])


def channel_law(a: float, v: float, x: float) -> TF:
    """C = a s + v + x/s: the four-channel FMU's law on (acceleration, velocity, position)."""
    return impedance(a, v, x)


def law_coefficients(C: TF) -> tuple[float, float, float]:
    """(a, v, x) of a channel C = a s + v + x/s (the inverse of :func:`channel_law`)."""
    num = np.atleast_1d(np.squeeze(C.num[0][0])).astype(float)
    den = np.atleast_1d(np.squeeze(C.den[0][0])).astype(float)
    poly, rest = np.polydiv(np.polymul(num, [1.0, 0.0]), den)  # s C(s) = a s² + v s + x
    if len(poly) > 3 or np.max(np.abs(rest), initial=0.0) > 1e-12 * max(np.max(np.abs(num)), 1.0):
        raise ValueError(f"{C} is not of the form a s + v + x/s")
    a, v, x = np.pad(poly, (3 - len(poly), 0))
    return float(a), float(v), float(x)


@dataclass(frozen=True)
class Architecture:
    """One teleoperator: the ``teleop_four_channel`` parameters and, for (72), the reduced master FMU."""

    key: str
    title: str
    gains: dict[str, float]
    force_design: bool = False  # master = teleop_master_force_design (C_m = −Z_m, C_2 = 1, C_4 = 0)

    def channels(self) -> dict[str, TF]:
        """C_m, C_s, C_1 … C_4 of the FMU parameters (for the force design C_m, C_2, C_4 of Eq. 72)."""
        g = self.gains
        out = {
            "Cm": channel_law(0.0, g["Kv_m"], g["Kx_m"]),
            "Cs": channel_law(0.0, g["Kv_s"], g["Kx_s"]),
            "C1": channel_law(g["C1_a"], g["C1_v"], g["C1_x"]),
            "C2": channel_law(0.0, g["C2"], 0.0),
            "C3": channel_law(0.0, g["C3"], 0.0),
            "C4": channel_law(g["C4_a"], g["C4_v"], g["C4_x"]),
        }
        if self.force_design:
            out.update(force_design(body_impedances()[0]))
        return out

    def hybrid(self) -> list[list[TF]]:
        """H of Eq. (68) (``cosim.analysis.hybrid_matrix``)."""
        Zm, Zs = body_impedances()
        c = self.channels()
        return hybrid_matrix(Zm, Zs, c["Cm"], c["Cs"], c["C1"], c["C2"], c["C3"], c["C4"])

    def poles(self, operator: dict[str, float], environment: dict[str, float]) -> np.ndarray:
        """Poles of this teleoperator between the operator and the environment (every co-simulated mode)."""
        Zm, Zs = body_impedances()
        return closed_loop_poles(
            operator_impedance(operator), environment_impedance(environment), Zm, Zs, **self.channels()
        )


def _gains(Cm: TF, Cs: TF, C1: TF, C2: float, C3: float, C4: TF) -> dict[str, float]:
    """The ``teleop_four_channel`` parameters of the channels (every filter off)."""
    _, kv_m, kx_m = law_coefficients(Cm)
    _, kv_s, kx_s = law_coefficients(Cs)
    c1, c4 = law_coefficients(C1), law_coefficients(C4)
    out = {"Kv_m": kv_m, "Kx_m": kx_m, "Kv_s": kv_s, "Kx_s": kx_s, "C2": float(C2), "C3": float(C3)}
    out.update({f"C1_{k}": c for k, c in zip("avx", c1, strict=True)})
    out.update({f"C4_{k}": c for k, c in zip("avx", c4, strict=True)})
    out.update({f"Tf_{c}": 0.0 for c in ("m", "s", "1", "2", "3", "4")})
    return out


def architectures() -> dict[str, Architecture]:
    """The four architectures of this module (its docstring)."""
    Zm, Zs = body_impedances()
    Cm, Cs = channel_law(0.0, *MASTER_PD), channel_law(0.0, *SLAVE_PD)
    zero = channel_law(0.0, 0.0, 0.0)
    C1, C2, C3, C4 = lawrence_transparent(Zm, Zs, Cm, Cs)
    return {
        "position_position": Architecture("position_position", "position–position", _gains(Cm, Cs, Cs, 0.0, 0.0, -Cm)),
        "force_position": Architecture(
            "force_position", "force–position (direct force reflection)", _gains(zero, Cs, Cs, K_F, 0.0, zero)
        ),
        "lawrence": Architecture(
            "lawrence",
            "Lawrence's transparent four-channel",
            _gains(Cm, Cs, C1, float(C2(0.0).real), float(C3(0.0).real), C4),
        ),
        # the four-channel FMU closes the slave only (its tau_m is not used): C_m, C_2, C_4 are the reduced master's
        "force_design": Architecture(
            "force_design", "force design (72)", _gains(zero, Cs, Cs, 0.0, 0.0, zero), force_design=True
        ),
    }


# ---------------------------------------------------------------------------------------------------------------
# the co-simulations


def components(
    arch: Architecture,
    operator: dict[str, float],
    environment: dict[str, float],
    omega: float,
    amplitude: float,
    kick: float,
) -> tuple[dict[str, dict], list[list[str]]]:
    """(components, connections) of one run, as in a system file: the operator (F_h* = amplitude sin ωt), the master
    (initial velocity ``kick``), the controller, the slave and the environment."""
    parts = {
        "operator": {
            "fmu": FMUS["operator"],
            "parameters": {**operator, "amplitude": amplitude, "frequency": omega / (2 * math.pi)},
        },
        "controller": {"fmu": FMUS["controller"], "parameters": dict(arch.gains)},
        "slave": {"fmu": FMUS["slave"], "parameters": dict(SLAVE)},
        "environment": {"fmu": FMUS["environment"], "parameters": {**environment, "x_wall": 0.0}},
    }
    slave_side = [
        ["slave.x_s", "controller.x_s"],
        ["slave.v_s", "controller.v_s"],
        ["slave.a_s", "controller.a_s"],
        ["master.x_m", "controller.x_m"],
        ["master.v_m", "controller.v_m"],
        ["master.a_m", "controller.a_m"],
        ["operator.F_h", "controller.F_h"],
        ["environment.F_e", "controller.F_e"],
        ["controller.tau_s", "slave.tau_s"],
        ["environment.F_e", "slave.F_e"],
        ["slave.x_s", "environment.x_s"],
        ["slave.v_s", "environment.v_s"],
        ["slave.a_s", "environment.a_s"],
        ["master.x_m", "operator.x_m"],
        ["master.v_m", "operator.v_m"],
        ["master.a_m", "operator.a_m"],
    ]
    if arch.force_design:
        parts["master"] = {
            "fmu": FMUS["master_force_design"],
            "parameters": {**MASTER, **operator, "v0": kick},
        }
        master_side = [["operator.F_h_star", "master.F_h_star"], ["environment.F_e", "master.F_e"]]
    else:
        parts["master"] = {"fmu": FMUS["master"], "parameters": {**MASTER, "v0": kick}}
        master_side = [["operator.F_h", "master.F_h"], ["controller.tau_m", "master.tau_m"]]
    return parts, master_side + slave_side


SIGNALS = {"F_h": "operator.F_h", "v_h": "master.v_m", "v_e": "slave.v_s", "F_e": "environment.F_e"}


@dataclass(frozen=True)
class Run:
    """One co-simulation's port phasors at ω (F_h, v_h at the master port; v_e, F_e at the slave port)."""

    omega: float
    step: float
    phasors: dict[str, complex]
    fit: dict[str, float]  # 2 × RMS of what the fit leaves of each signal: a bound of its phasor's bias

    @property
    def hold(self) -> float:
        """ω h: to first order a zero-order hold delays a signal at ω by h/2, a relative error ω h/2."""
        return self.omega * self.step

    def scales(self, Zm: complex, Zs: complex) -> dict[str, float]:
        """The size the hold's error of each phasor is relative to: the phasor itself, and for the forces also the
        force of the body at the port (|Z_m v_h|, |Z_s v_e|: a hold error of the body's dynamics shows in the port
        force also where that force vanishes, e.g. F_h = F_e = 0 of Lawrence's design with the free slave)."""
        p = self.phasors
        return {
            "F_h": abs(p["F_h"]) + abs(Zm * p["v_h"]),
            "v_h": abs(p["v_h"]),
            "v_e": abs(p["v_e"]),
            "F_e": abs(p["F_e"]) + abs(Zs * p["v_e"]),
        }

    def errors(self, Zm: complex, Zs: complex) -> dict[str, float]:
        """Bounds of the phasors' errors: HOLD_FACTOR ω h times their scale (:meth:`scales`) plus the fit's bound."""
        scale = self.scales(Zm, Zs)
        return {k: HOLD_FACTOR * self.hold * scale[k] + self.fit[k] for k in SIGNALS}

    def fit_share(self, Zm: complex, Zs: complex) -> float:
        """The largest fit bound relative to its scale (how far from a sinusoidal steady state the window is)."""
        scale = self.scales(Zm, Zs)
        return max(self.fit[k] / scale[k] for k in SIGNALS if scale[k] > 0.0)


def step_and_window(omega: float, slowest: float) -> tuple[float, float, int]:
    """(macro step, stop time, fit periods) at ω: h = min(H_MAX, OMEGA_H/ω) rounded so that a period is a whole
    number of steps; the fit window (one period, or two when they take under a second) starts after the
    slowest mode (real part ``slowest`` < 0) has decayed to SETTLE."""
    if not slowest < 0.0:
        raise ValueError(f"the terminated teleoperator is not stable (slowest pole real part {slowest:g})")
    period = 2 * math.pi / omega
    h = period / math.ceil(period / min(H_MAX, OMEGA_H / omega))
    periods = 2 if 2 * period <= 1.0 else 1
    settle = math.log(1.0 / SETTLE) / -slowest
    steps = math.ceil((settle + periods * period) / h)
    return h, steps * h, periods


def identification_run(ctx: Context, arch: Architecture, environment: str, omega: float) -> Run:
    """Co-simulate ``arch`` between OPERATOR and ENVIRONMENTS[environment] at ω and fit the port phasors."""
    env = ENVIRONMENTS[environment]
    h, stop, periods = step_and_window(omega, float(arch.poles(OPERATOR, env)[0].real))
    parts, connections = components(arch, OPERATOR, env, omega, AMPLITUDE, 0.0)
    result = simulate(ctx, f"two_port_{arch.key}_{environment}", parts, connections, h, stop, loop_iterations=10)
    t = result.time
    phasors, fit = {}, {}
    for key, name in SIGNALS.items():
        x = np.asarray(result[name], dtype=float)
        phasors[key], residual = fit_fundamental(t, x, omega, periods)
        fit[key] = 2.0 * residual * abs(phasors[key])
    return Run(omega, h, phasors, fit)


# ---------------------------------------------------------------------------------------------------------------
# identification: H = [F_h; v_h] [v_e; −F_e]⁻¹ from two runs, and the first-order propagation of the errors


@dataclass(frozen=True)
class Identified:
    """The hybrid matrix identified at ω, the transmitted impedance, and the bounds of their errors."""

    omega: float
    step: float
    H: np.ndarray  # (2, 2) complex, Eq. (68)
    H_error: np.ndarray  # (2, 2) bounds of |ΔH_ij|
    Zt: complex  # F_h / v_h with the CONTACT environment
    Zt_error: float
    hold: float  # ω h
    fit_share: float  # largest fit bound of the runs' phasors relative to their scale


def identify(runs: dict[str, Run], Zm: complex, Zs: complex) -> Identified:
    """H from the two runs (columns: the environments), and |ΔH_ij| ≤ Σ_k (e_Y,ik + Σ_l |H_il| e_X,lk) |X⁻¹_kj|:
    the first-order propagation of the phasor bounds e (:meth:`Run.errors`) through H = Y X⁻¹, ΔH = (ΔY − H ΔX) X⁻¹
    (each bound taken with the worst sign)."""
    order = list(ENVIRONMENTS)
    X = np.array([[runs[e].phasors["v_e"] for e in order], [-runs[e].phasors["F_e"] for e in order]])
    Y = np.array([[runs[e].phasors["F_h"] for e in order], [runs[e].phasors["v_h"] for e in order]])
    errors = [runs[e].errors(Zm, Zs) for e in order]
    eX = np.array([[err["v_e"] for err in errors], [err["F_e"] for err in errors]])
    eY = np.array([[err["F_h"] for err in errors], [err["v_h"] for err in errors]])
    X_inv = np.linalg.inv(X)
    H = Y @ X_inv
    H_error = (eY + np.abs(H) @ eX) @ np.abs(X_inv)
    contact = runs[CONTACT]
    Zt = contact.phasors["F_h"] / contact.phasors["v_h"]
    e = errors[order.index(CONTACT)]
    Zt_error = (e["F_h"] + abs(Zt) * e["v_h"]) / abs(contact.phasors["v_h"])
    run = runs[order[0]]
    return Identified(
        run.omega, run.step, H, H_error, Zt, Zt_error, run.hold, max(r.fit_share(Zm, Zs) for r in runs.values())
    )


def propagated(f: Callable[[np.ndarray], float], H: np.ndarray, H_error: np.ndarray) -> float:
    """A bound of |f(H + ΔH) − f(H)| for |ΔH_ij| ≤ H_error_ij: the larger of the first-order bound Σ |∇_ij f| H_error_ij
    (the gradient with respect to the real and imaginary part of each entry, by central differences) and the largest
    change at the 4⁴ corners ΔH_ij = H_error_ij e^{jkπ/2} (which sees the curvature where f is stationary, e.g. η = 1
    at Lawrence's H = [[0, −1], [1, 0]], where the first-order term vanishes)."""
    first = 0.0
    for i, j in ENTRIES:
        delta = 1e-6 * max(abs(H[i, j]), H_error[i, j], 1e-12)
        gradient = []
        for d in (delta, 1j * delta):
            up, down = H.copy(), H.copy()
            up[i, j] += d
            down[i, j] -= d
            gradient.append((f(up) - f(down)) / (2 * delta))
        first += math.hypot(*gradient) * H_error[i, j]
    centre = f(H)
    corners = 0.0
    for phases in itertools.product(range(4), repeat=len(ENTRIES)):
        moved = H.copy()
        for (i, j), k in zip(ENTRIES, phases, strict=True):
            moved[i, j] += H_error[i, j] * 1j**k
        corners = max(corners, abs(f(moved) - centre))
    return max(first, corners)


def eta_of(H: np.ndarray) -> float:
    """Llewellyn's η of the paper's H at one frequency (``cosim.analysis.stability``)."""
    return float(llewellyn_eta(hybrid_parameters_at(H)))


def re_h11_of(H: np.ndarray) -> float:
    """Re h11 = Re(H11/H21): the master port's impedance with the slave port force-free."""
    return float(hybrid_parameters_at(H)[0, 0].real)


def re_h22_of(H: np.ndarray) -> float:
    """Re h22 = Re(−H22/H21): the slave port's admittance with the master port at rest."""
    return float(hybrid_parameters_at(H)[1, 1].real)


# ---------------------------------------------------------------------------------------------------------------
# Llewellyn's counter-example: free responses between the passive LIGHT_OPERATOR and SPRING


@dataclass(frozen=True)
class Growth:
    """The free response of the terminated teleoperator: the measured growth rate of its slowest mode."""

    sigma: tuple[float, float, float]  # growth rate [1/s] of the envelope of v_m at h, h/2 and h/4
    step: float  # h
    start: float  # the fit of the envelope starts here [s]
    stop: float
    omega: float  # the dominant pole's frequency [rad/s]
    time: np.ndarray  # the h/4 run
    v_m: np.ndarray

    @property
    def richardson(self) -> tuple[float, float]:
        """2 σ(h/2) − σ(h) and 2 σ(h/4) − σ(h/2): the co-simulation is first order in h, so each removes the O(h)
        term, leaving −b h²/2 and −b h²/8 of a second-order remainder b h²."""
        return 2.0 * self.sigma[1] - self.sigma[0], 2.0 * self.sigma[2] - self.sigma[1]

    @property
    def sigma_extrapolated(self) -> float:
        return self.richardson[1]

    @property
    def tolerance(self) -> float:
        """The remainder of the h/4 extrapolation is a third of the change between the two extrapolations (taken
        whole, 3x), plus the identification of a rate from peaks: 3 (leak + (ω h/4)²) / W over the window W, the
        other modes down by 10⁴ (``delay.Window``'s bound)."""
        first, second = self.richardson
        window = self.stop - self.start
        return abs(first - second) + 3.0 * (1e-4 + (self.omega * self.step / 4) ** 2) / window


def free_response(ctx: Context, arch: Architecture) -> Growth:
    """Kick the master (v_m(0) = KICK, F_h* = 0) between LIGHT_OPERATOR and SPRING at h = H_MAX, H_MAX/2 and
    H_MAX/4; fit the envelope of v_m (``signals.envelope_rate``) once the other modes have decayed by 10⁴ relative
    to the slowest."""
    poles = arch.poles(LIGHT_OPERATOR, SPRING)
    dominant = complex(poles[0])
    if abs(dominant.imag) <= 1e-9 * abs(dominant):
        raise ValueError(f"{arch.key}: the rightmost pole {dominant:g} is real, not an oscillation")
    others = [p for p in poles if min(abs(p - dominant), abs(p - dominant.conjugate())) > 1e-9 * abs(dominant)]
    start = math.log(1e4) / (dominant.real - max(p.real for p in others))
    stop = start + 12 * math.pi / abs(dominant.imag)  # twelve half periods: twelve peaks of |v_m|
    parts, connections = components(arch, LIGHT_OPERATOR, SPRING, 1.0, 0.0, KICK)
    sigmas, result = [], None
    for h in (H_MAX, H_MAX / 2, H_MAX / 4):
        steps = math.ceil(stop / h)
        result = simulate(ctx, f"two_port_{arch.key}_kick", parts, connections, h, steps * h, loop_iterations=10)
        sigmas.append(envelope_rate(result.time, result["master.v_m"], start)[0])
    return Growth(
        (sigmas[0], sigmas[1], sigmas[2]),
        H_MAX,
        start,
        stop,
        abs(dominant.imag),
        np.asarray(result.time),
        np.asarray(result["master.v_m"]),
    )


# ---------------------------------------------------------------------------------------------------------------
# the checks


def _w(omega: float) -> str:
    """ω in rad/s as it appears in a check's name."""
    return f"{omega:.3g}"


def _phase_deg(measured: complex, predicted: complex) -> float:
    """The phase of ``measured`` in degrees, taken within 180° of the phase of ``predicted``."""
    return math.degrees(cmath.phase(predicted) + cmath.phase(measured / predicted))


def _hold_why(idf: Identified) -> str:
    return (
        f"ω h = {idf.hold:.3g} (h = {idf.step * 1e3:.3g} ms): every port phasor within {HOLD_FACTOR:g} ω h of its size "
        f"(the forces: + the port body's force |Z v|) + the fit's bound (≤ {idf.fit_share:.1g} of it), propagated "
        "to first order through the 2×2 solve"
    )


def hybrid_checks(arch: Architecture, idf: Identified, H_pred: np.ndarray, figure: str) -> list[Check]:
    """Each entry of Eq. (68): magnitude and phase against ``hybrid_matrix``; a zero entry by its magnitude against
    its error bound."""
    checks = []
    w, why = _w(idf.omega), _hold_why(idf)
    for i, j in ENTRIES:
        entry, unit = f"H{i + 1}{j + 1}", ENTRY_UNITS[(i, j)]
        base = f"two_port.{arch.key}.{entry}"
        measured, predicted, tol = complex(idf.H[i, j]), complex(H_pred[i, j]), float(idf.H_error[i, j])
        if abs(predicted) <= 1e-9 * np.max(np.abs(H_pred)):
            checks.append(
                at_most(
                    f"{base}@{w}",
                    f"{entry} = 0 (Eq. 68, {arch.title}) at ω = {w} rad/s: the identified |{entry}| is within its "
                    "error bound",
                    abs(measured),
                    0.0,
                    why,
                    unit,
                    figure,
                    tolerance=tol,
                )
            )
            continue
        claim = f"{entry}(jω) of Eq. (68) at ω = {w} rad/s, identified from two terminations, = hybrid_matrix's"
        checks.append(close(f"{base}.magnitude@{w}", claim, abs(measured), abs(predicted), tol, why, unit, figure))
        checks.append(
            close(
                f"{base}.phase@{w}",
                claim,
                _phase_deg(measured, predicted),
                math.degrees(cmath.phase(predicted)),
                math.degrees(math.asin(min(1.0, tol / abs(predicted)))),
                why + "; on the phase: asin(bound/|H|)",
                "deg",
                figure,
            )
        )
    return checks


def impedance_checks(
    arch: Architecture, idf: Identified, Zt_pred: complex, Ze: complex, transparent: bool, figure: str
) -> list[Check]:
    """Z_t = F_h/v_h with the CONTACT environment against (H11 − H12 Z_e)(H21 − H22 Z_e)⁻¹, and against Z_e."""
    w = _w(idf.omega)
    base = f"two_port.{arch.key}.Zt"
    why = _hold_why(idf).replace("through the 2×2 solve", "to F_h/v_h")
    claim = f"Z_t = F_h/v_h at ω = {w} rad/s (environment {CONTACT}) = (H11 − H12 Z_e)(H21 − H22 Z_e)⁻¹"
    checks = [
        close(f"{base}.magnitude@{w}", claim, abs(idf.Zt), abs(Zt_pred), idf.Zt_error, why, "N·s/m", figure),
        close(
            f"{base}.phase@{w}",
            claim,
            _phase_deg(idf.Zt, Zt_pred),
            math.degrees(cmath.phase(Zt_pred)),
            math.degrees(math.asin(min(1.0, idf.Zt_error / abs(Zt_pred)))),
            why + "; on the phase: asin(bound/|Z_t|)",
            "deg",
            figure,
        ),
    ]
    deviation = abs(idf.Zt / Ze - 1.0)
    tol = idf.Zt_error / abs(Ze)
    if transparent:
        checks.append(
            at_most(
                f"two_port.{arch.key}.transparency@{w}",
                f"transparency (Definition 1, Eq. 63): Z_t = Z_e at ω = {w} rad/s, |Z_t/Z_e − 1| = 0",
                deviation,
                0.0,
                "the bound of Z_t divided by |Z_e|",
                "",
                figure,
                tolerance=tol,
            )
        )
    else:
        predicted = abs(Zt_pred / Ze - 1.0)
        checks.append(
            close(
                f"two_port.{arch.key}.transparency@{w}",
                f"not transparent ({arch.title}): |Z_t/Z_e − 1| at ω = {w} rad/s is the analysis' {predicted:.3g}, "
                "not 0",
                deviation,
                predicted,
                tol,
                "the bound of Z_t divided by |Z_e|",
                "",
                figure,
            )
        )
    return checks


def llewellyn_checks(
    arch: Architecture, identified: list[Identified], H_tf: list[list[TF]], figure: str
) -> tuple[list[Check], object]:
    """η at each frequency from the identified H against the analysis, and the verdict: the analysis' (on
    VERDICT_OMEGAS, with the pole condition a) against the identified H at the co-simulated frequencies."""
    verdict = llewellyn(H_tf, VERDICT_OMEGAS)
    checks = []
    bounds = {"eta": [], "re_h11": [], "re_h22": []}
    for idf in identified:
        w = _w(idf.omega)
        predicted = float(llewellyn(H_tf, [idf.omega]).eta[0])
        for key, f in (("eta", eta_of), ("re_h11", re_h11_of), ("re_h22", re_h22_of)):
            bounds[key].append((f(idf.H), propagated(f, idf.H, idf.H_error)))
        measured, tol = bounds["eta"][-1]
        checks.append(
            close(
                f"two_port.{arch.key}.llewellyn.eta@{w}",
                f"Llewellyn's η = (2 Re h11 Re h22 − Re h12h21)/|h12h21| at ω = {w} rad/s from the identified H = the "
                "analysis' (cosim.analysis.stability)",
                measured,
                predicted,
                tol,
                "the bounds of the identified H_ij propagated to η to first order (central differences)",
                "",
                figure,
            )
        )
    w_min, eta_min = verdict.worst
    pole_text = "h11, h22 without poles in Re s > 0" if verdict.poles_passive else "h11 or h22 with an unstable pole"
    stable = verdict.absolutely_stable
    summary = (
        f"analysis on {VERDICT_OMEGAS[0]:g}–{VERDICT_OMEGAS[-1]:g} rad/s: {pole_text}, min Re h11 = "
        f"{verdict.re_h11.min():.3g}, min Re h22 = {verdict.re_h22.min():.3g}, min η = {eta_min:.4g} at {w_min:.3g} "
        f"rad/s: {'absolutely stable' if stable else 'not absolutely stable'}"
    )
    why = "the identified value plus its propagated bound, the least over the co-simulated frequencies"
    upper = min(m + t for m, t in bounds["eta"])
    condition_c = np.all(verdict.eta >= 1.0 - 1e-9)
    relation = at_least if condition_c else at_most
    checks.append(
        relation(
            f"two_port.{arch.key}.llewellyn.verdict",
            f"Llewellyn's criterion (c), η ≥ 1 at every ω: {'holds' if condition_c else 'fails'} ({summary}); the "
            f"identified H {'never falls' if condition_c else 'falls'} below η = 1",
            upper,
            1.0,
            why,
            "",
            figure,
        )
    )
    for key, entry in (("re_h11", "Re h11"), ("re_h22", "Re h22")):
        values = verdict.re_h11 if key == "re_h11" else verdict.re_h22
        holds = bool(np.all(values >= -1e-9 * (1.0 + np.abs(values))))
        measured = min(m + t for m, t in bounds[key])
        unit = "N·s/m" if key == "re_h11" else "m/(N·s)"
        checks.append(
            (at_least if holds else at_most)(
                f"two_port.{arch.key}.llewellyn.{key}",
                f"Llewellyn's criterion (b), {entry} ≥ 0 at every ω: {'holds' if holds else 'fails'} (analysis: min "
                f"{values.min():.3g}); from the identified H",
                measured,
                0.0,
                why,
                unit,
                figure,
            )
        )
    return checks, verdict


def growth_checks(arch: Architecture, growth: Growth, pole: complex, stable: bool, figure: str) -> list[Check]:
    """The free response between the passive LIGHT_OPERATOR and SPRING against the rightmost ``pole`` of the
    analysis: it decays if the two-port is absolutely stable, and for these terminations it grows for the
    architectures that are not."""
    sigma = pole.real
    what = "decays" if sigma < 0 else "grows"
    claim = (
        f"{'absolute stability: ' if stable else 'not absolutely stable, a counter-example: '}between the passive "
        f"operator (M_h, B_h, K_h) = ({LIGHT_OPERATOR['M_h']:g}, {LIGHT_OPERATOR['B_h']:g}, "
        f"{LIGHT_OPERATOR['K_h']:g}) and the passive spring K_e = {SPRING['K0']:g} N/m the teleoperator {what}: "
        f"growth rate of its rightmost pole {pole:.4g} (closed_loop_poles)"
    )
    return [
        close(
            f"two_port.{arch.key}.free_response.growth_rate",
            claim,
            growth.sigma_extrapolated,
            sigma,
            growth.tolerance,
            f"σ of the envelope of v_m at h = {growth.step * 1e3:g} ms, h/2, h/4 ({growth.sigma[0]:.4g}, "
            f"{growth.sigma[1]:.4g}, {growth.sigma[2]:.4g}), Richardson-extrapolated twice (first order in h); "
            "the tolerance is the change between the two extrapolations (3x the O(h²) remainder of the last) plus "
            "the identification from peaks",
            "1/s",
            figure,
        )
    ]


# ---------------------------------------------------------------------------------------------------------------
# the figure


def _frequency_axis(ax: object, w: np.ndarray) -> None:
    """A log ω axis over ``w`` with plain labels at 1, 2, 5 × 10^k."""
    ax.set_xscale("log")
    ax.set_xlim(w[0], w[-1])
    ticks = [m * 10.0**k for k in range(-2, 5) for m in (1, 2, 5) if w[0] <= m * 10.0**k <= w[-1]]
    ax.set_xticks(ticks, [f"{x:g}" for x in ticks])


def _narrow(theory: np.ndarray, values: np.ndarray) -> bool:
    """True if the magnitudes span less than a decade: a linear axis shows them better than a log one."""
    every = np.concatenate([np.abs(theory), np.abs(values)])
    return float(np.min(every)) > 0.1 * float(np.max(every))


def plot_architecture(
    path: object,
    arch: Architecture,
    H_tf: list[list[TF]],
    Ze_tf: TF,
    identified: list[Identified],
    verdict: object,
    growth: Growth,
    pole: complex,
) -> None:
    """Bode overlays of H11 … H22 and Z_t (theory lines, co-simulation markers with their bounds, Z_e dashed),
    Llewellyn's η, and the free response of the counter-example, as one PNG."""
    plt = pyplot()
    from matplotlib.ticker import FuncFormatter, LogLocator

    measured_w = np.array([idf.omega for idf in identified])
    w = np.logspace(math.log10(measured_w.min() / 1.5), math.log10(measured_w.max() * 1.5), 400)
    fig, axes = plt.subplots(3, 4, figsize=(20, 13))
    fig.subplots_adjust(left=0.05, right=0.99, bottom=0.05, top=0.94, wspace=0.28, hspace=0.32)
    # rows 1–2: magnitude and phase of H11 … H22; row 3: |Z_t|, ∠Z_t, Llewellyn's η, the free response
    places = [(axes[0, c], axes[1, c]) for c in range(4)] + [(axes[2, 0], axes[2, 1])]
    columns = [
        (
            f"H{i + 1}{j + 1}",
            ENTRY_UNITS[(i, j)],
            H_tf[i][j],
            [idf.H[i, j] for idf in identified],
            [idf.H_error[i, j] for idf in identified],
        )
        for i, j in ENTRIES
    ]
    Zt_theory = transmitted_impedance_response(H_tf, Ze_tf, w)
    columns.append(("Z_t", "N·s/m", None, [idf.Zt for idf in identified], [idf.Zt_error for idf in identified]))
    for col, (name, unit, tf, values, bounds) in enumerate(columns):
        theory = Zt_theory if tf is None else frequency_response(tf, w)
        at_points = (
            transmitted_impedance_response(H_tf, Ze_tf, measured_w)
            if tf is None
            else frequency_response(tf, measured_w)
        )
        values, bounds = np.array(values), np.array(bounds)
        top, bottom = places[col]
        label_unit = f" [{unit}]" if unit else " [–]"
        zero = np.max(np.abs(theory)) == 0.0 or np.max(np.abs(theory)) <= 1e-9 * max(np.max(np.abs(values)), 1e-300)
        if zero:
            top.loglog(measured_w, np.abs(values), "o", color="C1", label="co-simulation |identified|")
            top.loglog(measured_w, bounds, "k:", label="its error bound")
            top.set_title(f"{name} = 0 in theory")
            bottom.text(0.5, 0.5, f"{name} = 0: no phase", ha="center", va="center", transform=bottom.transAxes)
            bottom.set_xscale("log")
            bottom.set_yticks([])
        else:
            top.loglog(w, np.abs(theory), "-", color="C0", label="theory (hybrid_matrix)" if tf else "theory Z_t")
            top.errorbar(
                measured_w, np.abs(values), yerr=bounds, fmt="o", color="C1", capsize=3, label="co-simulation (± bound)"
            )
            top.set_title(f"|{name}(jω)|")
            bottom.semilogx(w, np.degrees(np.unwrap(np.angle(theory))), "-", color="C0", label="theory")
            reference = np.degrees(np.unwrap(np.angle(at_points)))
            phases = reference + np.degrees(np.angle(values / at_points))
            spread = np.degrees(np.arcsin(np.minimum(1.0, bounds / np.abs(at_points))))
            bottom.errorbar(measured_w, phases, yerr=spread, fmt="o", color="C1", capsize=3, label="co-simulation")
            bottom.set_title(f"∠{name}(jω)")
        if tf is None:
            Ze = frequency_response(Ze_tf, w)
            top.loglog(w, np.abs(Ze), "--", color="C2", label=f"Z_e ({CONTACT})")
            bottom.semilogx(w, np.degrees(np.unwrap(np.angle(Ze))), "--", color="C2", label="Z_e")
        if not zero and _narrow(theory, values):
            top.set_yscale("linear")
        top.set_ylabel(f"|{name}|{label_unit}")
        bottom.set_ylabel(f"∠{name} [deg]")
        bottom.set_xlabel("ω [rad/s]")
        top.set_xlabel("ω [rad/s]")
        top.legend(fontsize=8)
        if not zero:
            bottom.legend(fontsize=8)
        for ax in (top, bottom):
            _frequency_axis(ax, w)
            ax.grid(True, alpha=0.3)
    eta_ax = axes[2, 2]
    grid = VERDICT_OMEGAS[(VERDICT_OMEGAS >= w[0]) & (VERDICT_OMEGAS <= w[-1])]
    eta_ax.semilogx(grid, llewellyn(H_tf, grid).eta, "-", color="C0", label="theory η (stability.llewellyn)")
    etas = [eta_of(idf.H) for idf in identified]
    eta_bounds = [propagated(eta_of, idf.H, idf.H_error) for idf in identified]
    eta_ax.errorbar(measured_w, etas, yerr=eta_bounds, fmt="o", color="C1", capsize=3, label="from the identified H")
    eta_ax.axhline(1.0, color="k", ls=":", label="η = 1: absolute stability's bound")
    eta_ax.set_ylim(0.0, max(2.0, 1.2 * float(np.max(llewellyn(H_tf, grid).eta))) if len(grid) else 2.0)
    eta_ax.set_title(f"Llewellyn: {'absolutely stable' if verdict.absolutely_stable else 'not absolutely stable'}")
    _frequency_axis(eta_ax, w)
    eta_ax.set_xlabel("ω [rad/s]")
    eta_ax.set_ylabel("η [–]")
    eta_ax.legend(fontsize=8)
    eta_ax.grid(True, alpha=0.3)
    kick = axes[2, 3]
    t, v = growth.time, np.abs(growth.v_m)
    kick.semilogy(
        t,
        np.maximum(v, 1e-300),
        "-",
        color="C1",
        lw=0.6,
        alpha=0.6,
        label=f"co-simulation |v_m| (h = {growth.step * 250:g} ms)",
    )
    mask = t >= growth.start
    peak_t, peak_v = peaks(t[mask], v[mask])
    kick.semilogy(peak_t, peak_v, "o", color="C1", ms=4, label="its peaks (the fitted envelope)")
    offset = float(np.mean(np.log(peak_v) - pole.real * peak_t))  # the predicted slope through the measured peaks
    kick.semilogy(
        t[mask],
        np.exp(offset + pole.real * t[mask]),
        "-",
        color="C0",
        label=f"theory envelope e^(σt), σ = Re p = {pole.real:.3g} 1/s",
    )
    kick.axvline(growth.start, color="k", ls=":", label="fit window starts")
    kick.set_ylim(0.01 * float(np.min(peak_v)), 3.0 * float(np.max(v)))
    kick.set_title("free response between passive terminations")
    kick.set_xlabel("t [s]")
    kick.set_ylabel("|v_m| [m/s]")
    kick.legend(fontsize=8)
    kick.grid(True, alpha=0.3)
    for ax in axes.flat:
        ax.minorticks_off()  # (the minor ticks of a dozen log axes cost seconds to draw)
        low, high = ax.get_ylim()
        if ax.get_yscale() == "log" and high < 100.0 * low:  # under two decades: label 1, 2, 5 × 10^k
            ax.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
            ax.yaxis.set_major_formatter(FuncFormatter(lambda y, _: f"{y:g}"))
    fig.suptitle(f"Two-port, {arch.title}: hybrid matrix (Eq. 68), Z_t, Llewellyn's criterion")
    save(fig, path, dpi=90)


# ---------------------------------------------------------------------------------------------------------------
# the groups


def check_architecture(
    ctx: Context, key: str, simulated: Architecture | None = None, omegas: tuple[float, ...] | None = None
) -> list[Check]:
    """Every check of one architecture at ``omegas`` (default: QUICK_OMEGAS with ``ctx.quick``, else FULL_OMEGAS);
    ``simulated`` (default: the architecture itself) is what is co-simulated, so that a test can show the checks
    fail when the FMUs do not implement the predicted design."""
    arch = architectures()[key]
    simulated = simulated or arch
    if omegas is None:
        omegas = QUICK_OMEGAS if ctx.quick else FULL_OMEGAS
    Zm_tf, Zs_tf = body_impedances()
    H_tf = arch.hybrid()
    Ze_tf = environment_impedance(ENVIRONMENTS[CONTACT])
    transparent = is_transparent(H_tf, Ze_tf, omegas)
    path, figure = ctx.figure(f"two_port_{key}.png")
    checks: list[Check] = []
    identified = []
    for omega in omegas:
        runs = {e: identification_run(ctx, simulated, e, omega) for e in ENVIRONMENTS}
        s = 1j * omega
        idf = identify(runs, complex(Zm_tf(s)), complex(Zs_tf(s)))
        identified.append(idf)
        H_pred = np.array([[complex(frequency_response(H_tf[i][j], [omega])[0]) for j in range(2)] for i in range(2)])
        checks += hybrid_checks(arch, idf, H_pred, figure)
        Zt_pred = complex(transmitted_impedance_response(H_tf, Ze_tf, [omega])[0])
        checks += impedance_checks(arch, idf, Zt_pred, complex(Ze_tf(s)), transparent, figure)
    stability, verdict = llewellyn_checks(arch, identified, H_tf, figure)
    checks += stability
    pole = complex(arch.poles(LIGHT_OPERATOR, SPRING)[0])
    growth = free_response(ctx, simulated)
    checks += growth_checks(arch, growth, pole, verdict.absolutely_stable, figure)
    if path is not None:
        plot_architecture(path, arch, H_tf, Ze_tf, identified, verdict, growth, pole)
    return checks


def _runner(key: str) -> Callable[[Context], list[Check]]:
    def run(ctx: Context) -> list[Check]:
        return check_architecture(ctx, key)

    run.__doc__ = f"The two-port checks of the {key} architecture."
    return run


NOTES = f"""Co-simulated: operator (Eq. 60, F_h* = 5 sin ωt; M_h = 0.3 kg, B_h = 30 N·s/m, K_h = 300 N/m) → master (56,
`teleop_master_ft`, or `teleop_master_force_design` for Eq. 72) ↔ `teleop_four_channel` (58–59, ERRATA sign) ↔ slave
(57, `teleop_slave_ft`) → environment (61), the acceleration loops solved at every communication point (Newton,
`loop_iterations`). At each ω two runs, the free slave (Z_e = 0: F_h = H11 v_e, v_h = H21 v_e) and a stiff, strongly
damped wall (Z_e = s + 500 + 10⁴/s: F_e large, v_e small, so H12, H22 follow nearly directly); the fundamental of
F_h, v_h, v_e, F_e is fitted over whole periods after the slowest pole of the terminated system
(`stability.closed_loop_poles`) has decayed to {SETTLE:g}; H = [F_h; v_h][v_e; −F_e]⁻¹. Predictions: `hybrid_matrix`
and `transmitted_impedance_response` of the same gains, Llewellyn's criterion (`cosim.analysis.stability`: the
paper's chain-form H mapped to the hybrid h of [F_h, v_e] = h [v_h, −F_e], h11 = H11/H21, h12 = −det H/H21, h21 =
1/H21, h22 = −H22/H21).

Tolerances. The macro step h = min({H_MAX * 1e3:g} ms, {OMEGA_H:g}/ω) (a whole number of steps per period). Every
body integrates its input held over the step: to first order a delay h/2, a relative error ωh/2 of its response; the
slave follows the master through the controller and accumulates both (ωh). Each fitted phasor is allowed
{HOLD_FACTOR:g} ωh of its size (the terminated loop may amplify the lag) — the forces also of the force of the body
at their port, |Z_m v_h|, |Z_s v_e| (a hold error of the body shows in the port force even where that force is zero)
— plus twice the RMS the fit leaves (the bias a non-sinusoidal remainder can put on a least-squares phasor). These
bounds are propagated to first order through H = Y X⁻¹ (|ΔH| ≤ (e_Y + |H| e_X)|X⁻¹|), to Z_t = F_h/v_h and (by
central differences) to η, Re h11, Re h22; a phase is allowed asin(bound/|value|). Entries that are zero in theory
(H11, H22 of Lawrence; H11 of Eq. 72) are compared by their magnitude with that bound. The bounds are worst cases,
far above the errors measured (see the tables); where the bound of η exceeds |η| itself (high ω for
position–position and force–position) that point says little. The force design's H11 = 0, H12 = −1 are the equation
of the reduced master FMU (`teleop_master_force_design` realises F_h = F_e), so they check that FMU's realisation,
not the design. The free response (Llewellyn's counter-example) is run at h = {H_MAX * 1e3:g} ms, h/2 and h/4; its
growth rate, extrapolated twice (Richardson, first order), is compared with the rightmost pole; the tolerance is the
change between the two extrapolations plus the identification from peaks.

The paper says after Eq. (72) that the force design is stable "because the master, the slave, and their controllers
are passive". C_m = −Z_m is not passive (it cancels the master's inertia and damping): the two-port fails
Llewellyn's condition (c) (η < 1), and the free response between a passive operator and a passive spring grows, as
the poles predict."""

_NEEDS = tuple(FMUS.values())

GROUPS = [
    Group(
        "two_port.lawrence",
        "Lawrence's transparent four-channel two-port (Eqs. 58–68): H, Z_t = Z_e, Llewellyn",
        _runner("lawrence"),
        needs=_NEEDS,
        quick=True,
        notes=NOTES,
    ),
    Group(
        "two_port.force_design",
        "the force design (72) two-port: H11 = 0, H12 = −1, Z_t, Llewellyn",
        _runner("force_design"),
        needs=_NEEDS,
        quick=True,
        notes=NOTES,
    ),
    Group(
        "two_port.position_position",
        "position–position two-port: H, Z_t, Llewellyn",
        _runner("position_position"),
        needs=_NEEDS,
        quick=False,
        notes=NOTES,
    ),
    Group(
        "two_port.force_position",
        "force–position (direct force reflection) two-port: H, Z_t, Llewellyn",
        _runner("force_position"),
        needs=_NEEDS,
        quick=False,
        notes=NOTES,
    ),
]
