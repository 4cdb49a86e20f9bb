"""Communication delay (the paper's "Teleoperation with Communication Time Delay"): the delay margin of direct force
reflection, the passivity of wave variables, and the transparency of Lawrence's four-channel design against the
delay.

The bodies are those of scenarios (d) and (f) (``examples/systems/teleop_d_*.yaml``, ``teleop_f_lawrence.yaml``):
operator (60) M_h = 0.3 kg, B_h = 10 N.s/m, K_h = 100 N/m; master (56) 1 kg, 2 N.s/m; slave (57) 2 kg, 5 N.s/m.

* ``delay.margin``: position forward, force back (``tau_s = Kd (v_m(t-T) - v_s) + Kp (x_m(t-T) - x_s)``,
  ``tau_m = -K_f F_e(t-T)``) on a stiff wall: the delay margin T* of python-control
  (:func:`~cosim.analysis.delay_margin`), a decaying oscillation at 0.8 T* and a growing one at 1.2 T*, their rate and
  frequency against the rightmost root of ``1 + L e^{-2sT} = 0`` at the delay the channel realises (whole steps).
* ``delay.wave``: the same bodies and gains through the wave-variable channel (Niemeyer-Slotine, b = Kd): stable
  and passive for every delay tested up to 1 s; the same delays through the plain channel, for contrast.
* ``delay.four_channel``: Lawrence's transparent design (Eqs. 58-59, ERRATA) with its four channels delayed
  (two controller instances, one at each side, and two delay channels): ``|Z_t - Z_e| / |Z_e|`` against T, and
  its instability beyond the delay margin of :func:`~cosim.analysis.delayed_teleop.delayed_four_channel_loop`.

Predictions: the continuous-time analyses (:mod:`cosim.analysis.linear`, :mod:`cosim.analysis.delayed_teleop`), and
the sampled-data model of the same co-simulation (:func:`~cosim.analysis.delayed_teleop.close_sampled_loop`: the
zero-order hold of every FMU input, the Gauss-Seidel master, the delay quantized to N steps), built from the very
components and connections that are co-simulated.  The sampled model says how far the macro step moves a root.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import control as ct
import numpy as np

from ..analysis.delayed_teleop import (
    SampledBlock,
    SampledLoop,
    close_sampled_loop,
    delayed_four_channel_loop,
    delayed_hybrid_response,
    delayed_transmitted_impedance,
    realised_delay_steps,
    sampled_body,
    sampled_delay_line,
    sampled_frequency_response,
    sampled_root_near,
    sampled_static,
    transparency_error,
)
from ..analysis.linear import (
    TF,
    delay_margin,
    delayed_characteristic_roots,
    direct_force_reflection_loop,
    impedance,
    lawrence_transparent,
    wave_variable_loop,
)
from ..master import Result
from . import signals
from .check import Check, Context, Group, at_least, at_most, close
from .figures import pyplot, save
from .systems import simulate

H = 1e-3  # macro step (s) of scenarios (d) and (f)
T_PUSH = 0.01  # the operator's force starts at 10 ms (every output is 0 before)
OPERATOR = {"M_h": 0.3, "B_h": 10.0, "K_h": 100.0}
MASTER = {"M_m": 1.0, "B_m": 2.0, "K_m": 0.0}
SLAVE = {"M_s": 2.0, "B_s": 5.0, "K_s": 0.0}
WALL = {"M0": 0.0, "B0": 20.0, "K0": 1000.0, "x_wall": 0.0}  # scenario (d): stiff wall, bilateral contact
CONTACT = {"M0": 0.5, "B0": 20.0, "K0": 1000.0, "x_wall": 0.0}  # scenario (f)
PUSH = {"amplitude": 5.0, "t_start": T_PUSH}  # step F_h* = 5 N
KD, KP, KF = 50.0, 500.0, 1.0  # slave PD on the delayed master (C_s = C_1 = Kd + Kp/s), force reflection gain
B_WAVE = KD  # wave impedance matched to the slave PD's damping (scenario d, part 2)
LOCAL_PD = {"Kv_m": 20.0, "Kx_m": 100.0, "Kv_s": 50.0, "Kx_s": 500.0}  # C_m, C_s of scenario (f)
GAINS = ("Kv_m", "Kx_m", "Kv_s", "Kx_s", "C1_a", "C1_v", "C1_x", "C2", "C3", "C4_a", "C4_v", "C4_x")
WAVE_DELAYS = (0.01, 0.1, 0.3, 1.0)  # s, one way
FOUR_CHANNEL_DELAYS = (0.0, 0.002, 0.005, 0.01, 0.02, 0.05)  # s, one way
FOUR_CHANNEL_FREQUENCIES = (1.0, 3.0)  # Hz, of the operator's force
FOUR_CHANNEL_UNSTABLE = 1.35  # the unstable run's delay, in delay margins of the transparent design (whole steps up)
#: above this share of the next mode left in the identification window, only the sign of the rate is read
LEAK_LIMIT = 1e-2

Components = dict[str, dict]
Connections = list[list[str]]
Builder = Callable[[float, float], tuple[Components, Connections]]


# ---------------------------------------------------------------------------------------------------------------
# the systems, written as system files are


def _law(**gains: float) -> dict[str, float]:
    """Parameters of ``teleop_four_channel``: the given gains, every other one zero, no filters."""
    return {g: float(gains.get(g, 0.0)) for g in GAINS}


def _bodies(operator: str, operator_parameters: dict, feedthrough: bool, environment: dict) -> Components:
    ft = "_ft" if feedthrough else ""
    return {
        "operator": {"fmu": f"teleop/fmi2/{operator}.fmu", "parameters": {**operator_parameters, **OPERATOR}},
        "master": {"fmu": f"teleop/fmi2/teleop_master{ft}.fmu", "parameters": dict(MASTER)},
        "slave": {"fmu": f"teleop/fmi2/teleop_slave{ft}.fmu", "parameters": dict(SLAVE)},
        "environment": {"fmu": "teleop/fmi2/teleop_environment_constant.fmu", "parameters": dict(environment)},
    }


BODY_CONNECTIONS = [
    ["master.x_m", "operator.x_m"],
    ["master.v_m", "operator.v_m"],
    ["master.a_m", "operator.a_m"],
    ["operator.F_h", "master.F_h"],
    ["slave.x_s", "environment.x_s"],
    ["slave.v_s", "environment.v_s"],
    ["slave.a_s", "environment.a_s"],
    ["environment.F_e", "slave.F_e"],
]


def force_reflection_system(T: float, h: float) -> tuple[Components, Connections]:
    """Scenario (d), part 1 (``teleop_d_force_reflection.yaml``) with one-way delay T: forward x_m, v_m, backward
    F_e through ``channel_delay``; tau_m = -K_f F_e(t - T), tau_s = Kd (v_m(t-T) - v_s) + Kp (x_m(t-T) - x_s)."""
    components = _bodies("teleop_operator_step", PUSH, False, WALL)
    components |= {
        "feedback": {"fmu": "teleop/fmi2/teleop_four_channel.fmu", "parameters": _law(C2=KF)},
        "channel": {"fmu": "teleop/fmi2/channel_delay.fmu", "parameters": {"delay": T, "min_step": h}},
        "tracker": {
            "fmu": "teleop/fmi2/teleop_four_channel.fmu",
            "parameters": _law(Kv_s=KD, Kx_s=KP, C1_v=KD, C1_x=KP),
        },
    }
    connections = [
        *BODY_CONNECTIONS,
        ["feedback.tau_m", "master.tau_m"],
        ["channel.bwd_out[1]", "feedback.F_e"],
        ["master.x_m", "channel.fwd_in[1]"],
        ["master.v_m", "channel.fwd_in[2]"],
        ["environment.F_e", "channel.bwd_in[1]"],
        ["channel.fwd_out[1]", "tracker.x_m"],
        ["channel.fwd_out[2]", "tracker.v_m"],
        ["slave.x_s", "tracker.x_s"],
        ["slave.v_s", "tracker.v_s"],
        ["tracker.tau_s", "slave.tau_s"],
    ]
    return components, connections


def wave_system(T: float, h: float) -> tuple[Components, Connections]:
    """Scenario (d), part 2 (``teleop_d_wave.yaml``) with one-way delay T: the same bodies and gains through
    ``channel_wave_strict`` (b = Kd) with the wave-side slave PD ``teleop_wave_slave_pd``; tau_m = -F_md."""
    components = _bodies("teleop_operator_step", PUSH, False, WALL)
    components |= {
        "feedback": {"fmu": "teleop/fmi2/teleop_four_channel.fmu", "parameters": _law(C2=1.0)},
        "channel": {
            "fmu": "teleop/fmi2/channel_wave_strict.fmu",
            "parameters": {"delay": T, "b": B_WAVE, "min_step": h},
        },
        "tracker": {
            "fmu": "teleop/fmi2/teleop_wave_slave_pd.fmu",
            "parameters": {"b": B_WAVE, "Kd": KD, "Kp": KP, "x_c0": 0.0},
        },
    }
    connections = [
        *BODY_CONNECTIONS,
        ["feedback.tau_m", "master.tau_m"],
        ["channel.F_md[1]", "feedback.F_e"],
        ["master.v_m", "channel.v_m[1]"],
        ["channel.u_s[1]", "tracker.u_s"],
        ["slave.x_s", "tracker.x_s"],
        ["slave.v_s", "tracker.v_s"],
        ["tracker.F_s", "channel.F_s[1]"],
        ["tracker.tau_s", "slave.tau_s"],
    ]
    return components, connections


def _channel_coefficients(G: TF | float) -> tuple[float, float, float]:
    """(a, v, x) of a channel ``G = a s + v + x/s`` (acting on a velocity: acceleration, velocity, position)."""
    G = G if isinstance(G, ct.TransferFunction) else ct.tf([float(G)], [1.0])
    num, den = (np.atleast_1d(np.squeeze(p)) for p in (G.num[0][0], G.den[0][0]))
    quotient, remainder = np.polydiv(np.polymul(num, [1.0, 0.0]), den)
    if quotient.size > 3 or np.any(np.abs(remainder) > 1e-12 * np.max(np.abs(quotient))):
        raise ValueError(f"not of the form a s + v + x/s: {G}")
    a, v, x = np.pad(quotient, (3 - quotient.size, 0))
    return float(a), float(v), float(x)


def _impedances() -> dict[str, TF]:
    """Z_h, Z_m, Z_s (Eqs. 56-57, 60) and the local PDs C_m, C_s of scenario (f), on velocities."""
    return {
        "Zh": impedance(OPERATOR["M_h"], OPERATOR["B_h"], OPERATOR["K_h"]),
        "Zm": impedance(MASTER["M_m"], MASTER["B_m"], MASTER["K_m"]),
        "Zs": impedance(SLAVE["M_s"], SLAVE["B_s"], SLAVE["K_s"]),
        "Cm": impedance(0.0, LOCAL_PD["Kv_m"], LOCAL_PD["Kx_m"]),
        "Cs": impedance(0.0, LOCAL_PD["Kv_s"], LOCAL_PD["Kx_s"]),
    }


def _environment(env: dict) -> TF:
    return impedance(env["M0"], env["B0"], env["K0"])


def lawrence_gains() -> dict[str, float]:
    """The four-channel parameters of Lawrence's transparent design for these bodies
    (:func:`~cosim.analysis.lawrence_transparent`: C_1 = Z_s + C_s, C_2 = C_3 = 1, C_4 = -(Z_m + C_m))."""
    z = _impedances()
    C1, C2, C3, C4 = lawrence_transparent(z["Zm"], z["Zs"], z["Cm"], z["Cs"])
    (a1, v1, x1), (a4, v4, x4) = _channel_coefficients(C1), _channel_coefficients(C4)
    c2, c3 = (_channel_coefficients(C)[1] for C in (C2, C3))
    return _law(**LOCAL_PD, C1_a=a1, C1_v=v1, C1_x=x1, C2=c2, C3=c3, C4_a=a4, C4_v=v4, C4_x=x4)


def four_channel_system(operator: str, operator_parameters: dict) -> Builder:
    """Lawrence's four-channel teleoperator (scenario f) with one-way delay T in every channel: a master-side
    ``teleop_four_channel`` (local x_m, v_m, a_m, F_h; delayed x_s, v_s, a_s, F_e; provides tau_m) and a slave-side
    one (the other way round; provides tau_s), the signals carried by two ``channel_delay`` instances (``motion``:
    x, v; ``force``: a, F).  The ``_strict`` channels for T > 0 (no direct feedthrough: the only algebraic loops left
    are operator <-> master and slave <-> environment through the accelerations), the plain ones at T = 0 (one
    loop through everything, as scenario f's single controller)."""

    def build(T: float, h: float) -> tuple[Components, Connections]:
        channel = "teleop/fmi2/channel_delay_strict.fmu" if T > 0 else "teleop/fmi2/channel_delay.fmu"
        gains = lawrence_gains()
        components = _bodies(operator, operator_parameters, True, CONTACT)
        components |= {
            "law_master": {"fmu": "teleop/fmi2/teleop_four_channel.fmu", "parameters": dict(gains)},
            "law_slave": {"fmu": "teleop/fmi2/teleop_four_channel.fmu", "parameters": dict(gains)},
            "motion": {"fmu": channel, "parameters": {"delay": T, "min_step": h}},
            "force": {"fmu": channel, "parameters": {"delay": T, "min_step": h}},
        }
        local_master = [("master.x_m", "x_m"), ("master.v_m", "v_m"), ("master.a_m", "a_m"), ("operator.F_h", "F_h")]
        local_slave = [("slave.x_s", "x_s"), ("slave.v_s", "v_s"), ("slave.a_s", "a_s"), ("environment.F_e", "F_e")]
        lines = [("motion", 1), ("motion", 2), ("force", 1), ("force", 2)]  # x, v, a, F in that order
        connections = [*BODY_CONNECTIONS, ["law_master.tau_m", "master.tau_m"], ["law_slave.tau_s", "slave.tau_s"]]
        for (src, port), (line, i) in zip(local_master, lines):
            connections += [[src, f"law_master.{port}"], [src, f"{line}.fwd_in[{i}]"]]
            connections += [[f"{line}.fwd_out[{i}]", f"law_slave.{port}"]]
        for (src, port), (line, i) in zip(local_slave, lines):
            connections += [[src, f"law_slave.{port}"], [src, f"{line}.bwd_in[{i}]"]]
            connections += [[f"{line}.bwd_out[{i}]", f"law_master.{port}"]]
        return components, connections

    return build


def _run(ctx: Context, name: str, system: tuple[Components, Connections], h: float, stop: float, **options) -> Result:
    components, connections = system
    return simulate(ctx, name, components, connections, h, stop, **options)


# ---------------------------------------------------------------------------------------------------------------
# the sampled-data model of a system (the FMUs these checks use, as linear blocks)


def _four_channel_block(p: dict) -> SampledBlock:
    """``teleop_four_channel`` without filters: tau_m = -C_m v_m - C_4 v_s - C_2 F_e, tau_s = -C_s v_s + C_1 v_m
    + C_3 F_h (Eqs. 58-59) on the held inputs."""
    if any(p.get(f"Tf_{c}", 0.0) for c in ("m", "s", "1", "2", "3", "4")):
        raise ValueError("the sampled model covers the unfiltered four-channel law only")
    inputs = ("x_m", "v_m", "a_m", "x_s", "v_s", "a_s", "F_h", "F_e")
    tau_m = [-p["Kx_m"], -p["Kv_m"], 0.0, -p["C4_x"], -p["C4_v"], -p["C4_a"], 0.0, -p["C2"]]
    tau_s = [p["C1_x"], p["C1_v"], p["C1_a"], -p["Kx_s"], -p["Kv_s"], 0.0, p["C3"], 0.0]
    return sampled_static(inputs, ("tau_m", "tau_s"), [tau_m, tau_s])


def _block(fmu: str, p: dict, h: float) -> SampledBlock:
    """The sampled block of one component (``fmu``: its file name) with parameters ``p``."""
    kind = Path(fmu).stem
    if kind.startswith("teleop_operator_"):  # Eq. (60): F_h = F_h* - (M_h a_m + B_h v_m + K_h x_m)
        return sampled_static(("x_m", "v_m", "a_m", "F_h_star"), ("F_h",), [[-p["K_h"], -p["B_h"], -p["M_h"], 1.0]])
    if kind in ("teleop_master", "teleop_master_ft"):  # Eq. (56)
        forces = {"tau_m": 1.0, "F_h": 1.0}
        return sampled_body(p["M_m"], p["B_m"], p["K_m"], h, forces, ("x_m", "v_m", "a_m"), kind.endswith("_ft"))
    if kind in ("teleop_slave", "teleop_slave_ft"):  # Eq. (57)
        forces = {"tau_s": 1.0, "F_e": -1.0}
        return sampled_body(p["M_s"], p["B_s"], p["K_s"], h, forces, ("x_s", "v_s", "a_s"), kind.endswith("_ft"))
    if kind == "teleop_environment_constant":  # Eq. (61), bilateral contact
        if p["x_wall"] != 0.0:
            raise ValueError("the sampled model takes the wall at x = 0")
        return sampled_static(("x_s", "v_s", "a_s"), ("F_e",), [[p["K0"], p["B0"], p["M0"]]])
    if kind == "teleop_four_channel":
        return _four_channel_block(p)
    if kind in ("channel_delay", "channel_delay_strict"):
        if any(p.get(k, 0.0) for k in ("delay_amplitude", "jitter", "loss")):
            raise ValueError("the sampled model covers a constant delay without loss")
        inputs = ("fwd_in[1]", "fwd_in[2]", "bwd_in[1]", "bwd_in[2]")
        outputs = ("fwd_out[1]", "fwd_out[2]", "bwd_out[1]", "bwd_out[2]")
        return sampled_delay_line(inputs, outputs, realised_delay_steps(p["delay"], h))
    raise ValueError(f"no sampled model of {fmu}")


def sampled_model(system: tuple[Components, Connections], h: float) -> SampledLoop:
    """The sampled-data model of ``system`` at the macro step ``h`` (Gauss-Seidel, inputs held)."""
    components, connections = system
    blocks = {name: _block(c["fmu"], c.get("parameters", {}), h) for name, c in components.items()}
    return close_sampled_loop(blocks, connections)


# ---------------------------------------------------------------------------------------------------------------
# growing and decaying oscillations against the roots


def dominant_modes(roots: np.ndarray) -> np.ndarray:
    """One root per mode (Im s >= 0; the neutral root s = 0 of a drift dropped), by decreasing real part."""
    modes = roots[(roots.imag >= -1e-9) & (np.abs(roots) > 1e-9)]
    return modes[np.argsort(-modes.real, kind="stable")]


@dataclass(frozen=True)
class Window:
    """Where the dominant mode is identified in a co-simulated signal, and how well it can be.

    The next mode (its rate ``gap`` below the dominant one) has decayed relative to the dominant one by
    ``leak = e^{-gap settle}`` when the window opens ``settle`` after the push (if the push excited both alike):
    ``settle = 10/gap``, at most 20 s.  ``envelope_rate`` fits over ``[start, stop]``, ``W = stop - start`` = the
    longest of 3/|sigma| (three e-folds), three periods and 2 settle (several beats of two close modes), at most
    40 s.  A decaying mode is read only until it is down by e^-20 (2e-9, far above rounding): settle, then W, are
    shortened to fit.  Relative errors of the peaks: ``delta = (omega h)^2`` (a parabola through three samples
    places a peak of a sampled sinusoid far better than that) plus ``leak``; so the rate (slope of log-peaks,
    least squares over W) errs by at most ``3 delta / W`` and the frequency (spacing of the peaks) by
    ``omega delta``.
    """

    start: float
    stop: float
    rate_tolerance: float
    frequency_tolerance: float
    leak: float


def identification_window(modes: np.ndarray, h: float) -> Window:
    """The identification window of the dominant mode ``modes[0]`` (see :class:`Window`)."""
    s1 = modes[0]
    sigma, omega = abs(float(s1.real)), float(s1.imag)
    if not omega > 0:
        raise ValueError(f"the dominant root {s1:.4g} is real: no oscillation to identify")
    gap = float(s1.real - modes[1].real) if len(modes) > 1 else np.inf
    shortest = max(3.0 / max(sigma, 1e-3), 6.0 * np.pi / omega)
    budget = 20.0 / sigma if s1.real < 0 else np.inf  # time until a decaying mode is down by e^-20
    settle = max(min(10.0 / gap, 20.0, budget - shortest), 0.0)
    span = min(max(shortest, 2.0 * settle), 40.0, budget - settle)
    leak = math.exp(-gap * settle)
    delta = (omega * h) ** 2 + leak
    start = T_PUSH + settle
    return Window(start, start + span, 3.0 * delta / span, omega * delta, leak)


@dataclass(frozen=True)
class Oscillation:
    """A co-simulated oscillation of ``master.v_m`` and its predictions at the delay the channel realises."""

    T: float  # the delay set (s, one way)
    h: float
    steps: int  # the delay realised: steps * h
    measured: complex  # sigma + j omega identified in the co-simulation
    continuous: complex  # rightmost root of 1 + L e^{-2 s steps h}
    sampled: complex  # the sampled-data model's counterpart of it
    window: Window
    time: np.ndarray
    v_m: np.ndarray


def oscillation(
    ctx: Context, name: str, build: Builder, loop: TF, T: float, h: float, **options: object
) -> Oscillation:
    """Co-simulate ``build(T, h)`` (``options``: of the system, e.g. loop_iterations) and identify the dominant
    oscillation of the master velocity (0 at rest)."""
    steps = realised_delay_steps(T, h)
    modes = dominant_modes(delayed_characteristic_roots(loop, 2 * steps * h))
    window = identification_window(modes, h)
    system = build(T, h)
    sampled = sampled_root_near(sampled_model(system, h), h, modes[0])
    r = _run(ctx, name, system, h, window.stop, **options)
    sigma, omega = signals.envelope_rate(r.time, r["master.v_m"], window.start)
    return Oscillation(T, h, steps, complex(sigma, omega), complex(modes[0]), sampled, window, r.time, r["master.v_m"])


def oscillation_checks(prefix: str, what: str, o: Oscillation) -> list[Check]:
    """Rate and frequency against the continuous root (tolerance: the macro step's shift of the root, from the
    sampled model, plus identification), against the sampled model (identification only), and the verdict."""
    w, unit_h = o.window, f"h = {o.h * 1e3:g} ms"
    realised = f"T = {o.T * 1e3:.4g} ms realised as {o.steps} steps = {o.steps * o.h * 1e3:.4g} ms"
    shift = o.sampled - o.continuous
    ident = f"identification over [{w.start:.3g}, {w.stop:.3g}] s: peaks to (omega h)^2, next mode down by {w.leak:.1e}"
    hold = (
        f"the macro step ({unit_h}: zero-order holds, Gauss-Seidel) moves the root by "
        f"{shift.real:+.3g} {shift.imag:+.3g}j 1/s"
    )
    grows = o.continuous.real > 0
    verdict = at_least if grows else at_most
    sign = verdict(
        f"{prefix}.verdict",
        f"{what}: {'grows' if grows else 'decays'} (rightmost root at {o.continuous.real:+.3g} 1/s)",
        o.measured.real,
        0.0,
        "the sign of the rate is the verdict",
        "1/s",
    )
    if w.leak > LEAK_LIMIT:  # two modes of nearly the same rate beat in the window: a rate or frequency says little
        return [sign]
    return [
        close(
            f"{prefix}.rate",
            f"{what}: growth rate = Re of the rightmost root of 1 + L e^{{-2sT}} ({realised})",
            o.measured.real,
            o.continuous.real,
            abs(shift.real) + w.rate_tolerance,
            f"{hold} (sampled-data model, first order in h); {ident}",
            "1/s",
        ),
        close(
            f"{prefix}.frequency",
            f"{what}: frequency = Im of that root",
            o.measured.imag,
            o.continuous.imag,
            abs(shift.imag) + w.frequency_tolerance,
            f"{hold}; {ident}",
            "rad/s",
        ),
        close(
            f"{prefix}.rate_sampled",
            f"{what}: growth rate = that of the sampled-data model of this co-simulation ({unit_h}, {o.steps} steps)",
            o.measured.real,
            o.sampled.real,
            w.rate_tolerance,
            ident,
            "1/s",
        ),
        close(
            f"{prefix}.frequency_sampled",
            f"{what}: frequency = that of the sampled-data model",
            o.measured.imag,
            o.sampled.imag,
            w.frequency_tolerance,
            ident,
            "rad/s",
        ),
        sign,
    ]


def root_on_axis_checks(prefix: str, what: str, loop: TF, margin: float) -> list[Check]:
    """python-control's delay margin (phase margin / crossover, :func:`~cosim.analysis.delay_margin`) puts the
    rightmost root of the quasi-polynomial (Newton, :func:`~cosim.analysis.delayed_characteristic_roots`) on the
    imaginary axis at the crossover frequency: two independent computations of the same margin."""
    root = dominant_modes(delayed_characteristic_roots(loop, 2 * margin))[0]
    _gm, _pm, _sm, _wpc, wgc, _wms = ct.stability_margins(loop, returnall=True)
    wgc = np.atleast_1d(np.asarray(wgc, dtype=float))
    crossover = float(wgc[np.argmin(np.abs(wgc - root.imag))])
    why = (
        "Newton on the exact quasi-polynomial converges to 1e-14 relative; python-control's crossover comes from "
        "polynomial roots (about 1e-10 relative): 1e-7 of the crossover leaves room for their conditioning"
    )
    return [
        close(
            f"{prefix}.margin_root_rate",
            f"{what}: at the one-way delay margin T* = {margin * 1e3:.4g} ms the rightmost root is on the axis",
            root.real,
            0.0,
            1e-7 * crossover,
            why,
            "1/s",
        ),
        close(
            f"{prefix}.margin_root_frequency",
            f"{what}: ... at the gain crossover of L",
            root.imag,
            crossover,
            1e-7 * crossover,
            why,
            "rad/s",
        ),
    ]


# ---------------------------------------------------------------------------------------------------------------
# figures


def _envelope_figure(path: Path, cases: list[tuple[str, Oscillation]]) -> None:
    """The master velocity (markers) and the envelopes ±A e^{σt} of the continuous and sampled roots (lines)."""
    plt = pyplot()
    fig, axes = plt.subplots(len(cases), 1, figsize=(8, 3.2 * len(cases)), squeeze=False)
    for ax, (label, o) in zip(axes[:, 0], cases):
        keep = o.time <= o.window.stop
        every = max(int(2 * np.pi / o.continuous.imag / (16 * o.h)), 1)  # 16 markers a period
        marks = np.flatnonzero(keep)[::every]
        ax.plot(o.time[marks], o.v_m[marks], ".", ms=3, color="0.3", label=f"co-simulation v_m (every {every} steps)")
        times, values = signals.peaks(o.time[keep], o.v_m[keep])
        first = np.argmax(times >= o.window.start)
        t = np.linspace(0.0, o.window.stop, 400)
        for s, style, name in ((o.continuous, "-", "continuous root"), (o.sampled, "--", "sampled-data root")):
            amplitude = values[first] * np.exp(-s.real * times[first])
            envelope = amplitude * np.exp(s.real * t)
            color = "C0" if style == "-" else "C1"
            ax.plot(t, envelope, style, color=color, label=f"±A e^(σt), {name}: σ = {s.real:.3f} 1/s")
            ax.plot(t, -envelope, style, color=color)
        ax.axvline(o.window.start, color="0.6", lw=0.8, ls=":", label="identification window")
        ax.set_title(
            f"direct force reflection, T = {label} (realised {o.steps * o.h * 1e3:.3g} ms, h = {o.h * 1e3:g} ms)"
        )
        ax.set_xlabel("time t [s]")
        ax.set_ylabel("master velocity v_m [m/s]")
        top = 1.3 * np.abs(o.v_m[keep]).max()
        ax.set_ylim(-top, top)
        ax.legend(loc="lower left" if o.continuous.real > 0 else "upper right", fontsize=7)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    save(fig, path)


def _energy_figure(path: Path, runs: list[tuple[float, np.ndarray, np.ndarray, np.ndarray]]) -> None:
    """Channel energy E(t) of the wave runs (markers) and the wave energy in transit (lines), after the push."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8, 4.6))
    for k, (T, t, E, transit) in enumerate(runs):
        after = np.flatnonzero(t > T_PUSH)
        marks = np.unique(np.geomspace(after[0], after[-1], 120).astype(int))  # evenly spaced on the log axis
        ax.plot(t[marks], E[marks], "o", ms=3, mfc="none", color=f"C{k}", label=f"E(t) co-simulated, T = {T:g} s")
        ax.plot(t[after], transit[after], "-", lw=1.0, color=f"C{k}", label=f"wave energy in transit, T = {T:g} s")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xscale("log")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("energy in the channel E [J]")
    ax.set_title("wave-variable channel: E(t) = ∫ (v_m F_md − v_sd F_s) dt ≥ 0")
    ax.legend(fontsize=7, ncol=2, loc="upper left")
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    save(fig, path)


def _transparency_figure(path: Path, theory: dict, measured: dict, margin: float) -> None:
    """|Z_t − Z_e| / |Z_e| against the delay: continuous theory (lines), co-simulation (markers)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8, 4.2))
    for k, f in enumerate(theory):
        T, e = theory[f]
        ax.plot(np.asarray(T) * 1e3, e, "-", color=f"C{k}", label=f"theory (delayed Eq. 68), {f:g} Hz")
        Tm, em = zip(*measured[f]) if measured.get(f) else ((), ())
        ax.plot(
            np.asarray(Tm) * 1e3, em, "o", ms=6, mfc="none", mew=1.5, color=f"C{k}", label=f"co-simulation, {f:g} Hz"
        )
    ax.axvline(margin * 1e3, color="0.3", ls="--", lw=1.0, label=f"delay margin T* = {margin * 1e3:.0f} ms")
    ax.set_xlabel("one-way delay T [ms]")
    ax.set_ylabel("transparency error |Z_t − Z_e| / |Z_e| [-]")
    ax.set_title("Lawrence's transparent four-channel design with delayed channels")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    save(fig, path)


def _with_figure(checks: list[Check], figure: str) -> list[Check]:
    return [dataclasses.replace(c, figure=figure) for c in checks]


# ---------------------------------------------------------------------------------------------------------------
# delay.margin


def force_reflection_loop() -> TF:
    """L(s) of direct force reflection for these bodies (:func:`~cosim.analysis.direct_force_reflection_loop`)."""
    z = _impedances()
    return direct_force_reflection_loop(z["Zm"], z["Zs"], z["Zh"], _environment(WALL), KF, impedance(0.0, KD, KP))[
        "loop"
    ]


def run_margin(ctx: Context) -> list[Check]:
    """Direct force reflection at 0.8 T* and 1.2 T* (full: also the whole steps either side of T*, and h/2)."""
    loop = force_reflection_loop()
    margin = delay_margin(loop) / 2.0  # one way
    checks = root_on_axis_checks("delay.margin", "direct force reflection", loop, margin)
    cases = [("0.8T*", 0.8 * margin, H), ("1.2T*", 1.2 * margin, H)]
    if not ctx.quick:
        below, above = math.floor(margin / H) * H, math.ceil(margin / H) * H
        cases += [(f"{below * 1e3:.0f}ms", below, H), (f"{above * 1e3:.0f}ms", above, H)]
        cases += [("0.8T*,h/2", 0.8 * margin, H / 2), ("1.2T*,h/2", 1.2 * margin, H / 2)]
    path, figure = ctx.figure("delay_margin_envelopes.png")
    plotted, shifts = [], {}
    for label, T, h in cases:
        o = oscillation(ctx, "delay_margin", force_reflection_system, loop, T, h)
        shifts[label] = o.sampled - o.continuous
        found = oscillation_checks(f"delay.margin.T={label}", f"direct force reflection, T = {label}", o)
        if label in ("0.8T*", "1.2T*"):
            plotted.append((label, o))
            found = _with_figure(found, figure) if path else found
        checks += found
    for label in ("0.8T*", "1.2T*"):
        if f"{label},h/2" in shifts:  # the tolerance against the continuous root is the hold's shift: first order
            checks.append(
                close(
                    f"delay.margin.T={label}.hold_shift_order",
                    "the sampled-data model's root moves from the continuous one by O(h): |shift(h/2)| / |shift(h)|",
                    abs(shifts[f"{label},h/2"]) / abs(shifts[label]),
                    0.5,
                    0.1,
                    "1/2 + O(h) for a first-order shift (h = 1 ms and 0.5 ms; the delay rounds to whole steps at each)",
                )
            )
    if path:
        _envelope_figure(path, plotted)
    return checks


# ---------------------------------------------------------------------------------------------------------------
# delay.wave


def wave_loop() -> dict[str, object]:
    """The wave-variable loop (:func:`~cosim.analysis.wave_variable_loop`): master + operator on one port, the slave
    PD Z_c = Kd + Kp/s in series with slave + wall on the other."""
    z = _impedances()
    Zc = impedance(0.0, KD, KP)
    return wave_variable_loop(z["Zm"] + z["Zh"], 1 / (1 / Zc + 1 / (z["Zs"] + _environment(WALL))), B_WAVE)


def channel_energy(r: Result, T: float) -> tuple[np.ndarray, np.ndarray]:
    """(E, energy in transit) at every communication point of a wave run with one-way delay T.

    Power convention (``channel_wave``): F_md is the force of the channel on the master, positive when it opposes
    positive v_m, so v_m F_md is the power into the channel at the master port; F_s is the force of the slave side,
    positive when it opposes positive v_sd, so v_sd F_s is the power out at the slave port.  The FMUs hold their
    inputs over each step, so E(t_k) = sum_{j<k} h (v_m F_md - v_sd F_s)(t_j) is the exact integral.  The energy in
    transit is sum over the samples of the last T of h (u_m^2 + w_s^2) / 2 (the waves on their way)."""
    t, h = r.time, r.time[1] - r.time[0]
    power = r["master.v_m"] * r["channel.F_md[1]"] - r["channel.v_sd[1]"] * r["tracker.F_s"]
    E = np.concatenate([[0.0], np.cumsum(power[:-1] * h)])
    waves = np.concatenate([[0.0], np.cumsum(0.5 * (r["channel.u_m[1]"] ** 2 + r["channel.w_s[1]"] ** 2) * h)])
    k = np.arange(len(t))
    steps = realised_delay_steps(T, h)
    return E, waves[k] - waves[np.maximum(k - steps, 0)]


def passivity_check(name: str, what: str, E: np.ndarray) -> Check:
    """The channel is passive: the energy put into it, E (:func:`channel_energy`), is >= 0 at every communication
    point."""
    return at_least(
        name,
        f"{what}: passive channel, E(t) = ∫ (v_m F_md − v_sd F_s) dt ≥ 0 at every communication point "
        "(power in at the master port minus power out at the slave port)",
        float(E.min()),
        0.0,
        "rounding of the running sum (1e-12 of max |E|)",
        "J",
        tolerance=1e-12 * float(np.abs(E).max()),
    )


def hold_tolerance(s: complex, h: float) -> float:
    """A zero-order hold of a signal at the mode's frequency errs like omega h (relative): the root by |s| omega h."""
    return abs(s) * abs(s.imag) * h


def run_wave(ctx: Context) -> list[Check]:
    """The wave-variable channel at every delay of WAVE_DELAYS (quick: 0.1 s), and the plain channel at each."""
    wave = wave_loop()
    grid = 1j * np.logspace(-3, 5, 2000)  # rad/s
    gamma = max(float(np.abs(G(grid)).max()) for G in (wave["Gamma_m"], wave["Gamma_s"]))
    checks = [
        at_most(
            "delay.wave.scattering_passive",
            "passive terminations reflect no more than they receive: max |Gamma_m|, |Gamma_s| on j omega <= 1 "
            "(so 1 - Gamma_m Gamma_s e^{-2sT} has no root in Re s > 0 for any T)",
            gamma,
            1.0,
            "rounding of the evaluation (1e-12)",
            tolerance=1e-12,
        )
    ]
    fr_loop = force_reflection_loop()
    path, figure = ctx.figure("delay_wave_energy.png")
    energies = []
    for T in (0.1,) if ctx.quick else WAVE_DELAYS:
        prefix = f"delay.wave.T={T:g}s"
        steps = realised_delay_steps(T, H)
        modes = dominant_modes(delayed_characteristic_roots(wave["loop"], 2 * steps * H))
        s1, window = modes[0], identification_window(modes, H)
        record = ["channel.v_sd[1]", "channel.u_m[1]", "channel.w_s[1]"]
        r = _run(ctx, "delay_wave", wave_system(T, H), H, window.stop, record=record)
        sigma, omega = signals.envelope_rate(r.time, r["master.v_m"], window.start)
        E, transit = channel_energy(r, T)
        energies.append((T, r.time, E, transit))
        hold = hold_tolerance(s1, H)
        why = (
            f"zero-order hold at h = {H * 1e3:g} ms: |s| omega h = {hold:.2g}; identification over "
            f"[{window.start:.3g}, {window.stop:.3g}] s (peaks to (omega h)^2, next mode down by {window.leak:.1e})"
        )
        what = f"wave variables, T = {T:g} s"
        found = [
            close(
                f"{prefix}.rate",
                f"{what}: decay rate = Re of the rightmost non-zero root of 1 - Gamma_m Gamma_s e^{{-2sT}}",
                sigma,
                s1.real,
                hold + window.rate_tolerance,
                why,
                "1/s",
            ),
            close(
                f"{prefix}.frequency",
                f"{what}: frequency = Im of that root",
                omega,
                s1.imag,
                hold + window.frequency_tolerance,
                why,
                "rad/s",
            ),
            at_most(f"{prefix}.stable", f"{what}: stable (the oscillation decays)", sigma, 0.0, "the sign", "1/s"),
            passivity_check(f"{prefix}.energy_min", what, E),
            close(
                f"{prefix}.energy_in_transit",
                f"{what}: E(t) equals the wave energy in transit, ½ ∫_{{t−T}}^t (u_m² + w_s²) dt (max difference)",
                float(np.abs(E - transit).max()),
                0.0,
                1e-10 * float(np.abs(E).max()),
                "an identity of the sampled channel (u_s, w_m are u_m, w_s of N steps before): rounding only",
                "J",
            ),
        ]
        checks += _with_figure(found, figure) if path else found
        o = oscillation(ctx, "delay_wave_plain", force_reflection_system, fr_loop, T, H)
        checks += oscillation_checks(f"{prefix}.plain_channel", f"the same T = {T:g} s through channel_delay", o)
    if path:
        _energy_figure(path, energies)
    return checks


# ---------------------------------------------------------------------------------------------------------------
# delay.four_channel


def four_channel_loop() -> TF:
    """L of Lawrence's design with delayed channels between operator and environment (scenario f)."""
    z = _impedances()
    C = lawrence_transparent(z["Zm"], z["Zs"], z["Cm"], z["Cs"])
    return delayed_four_channel_loop(z["Zm"], z["Zs"], z["Zh"], _environment(CONTACT), z["Cm"], z["Cs"], *C)


def four_channel_transparency(T: float, omega: float) -> float:
    """|Z_t − Z_e| / |Z_e| of the delayed transparent design at s = j omega (continuous theory)."""
    z = _impedances()
    C = lawrence_transparent(z["Zm"], z["Zs"], z["Cm"], z["Cs"])
    H_T = delayed_hybrid_response(z["Zm"], z["Zs"], z["Cm"], z["Cs"], *C, T, omega)
    Ze = _environment(CONTACT)
    return transparency_error(delayed_transmitted_impedance(H_T, Ze, omega), Ze, omega)


def _steady_stop(loop: TF, T: float, frequency: float, periods: int) -> float:
    """Run length: the slowest transient (rightmost root) down by e^-8, then ``periods`` periods to fit over."""
    sigma = dominant_modes(delayed_characteristic_roots(loop, 2 * T))[0].real
    return math.ceil((8.0 / abs(sigma) + periods / frequency) / H) * H


def run_four_channel(ctx: Context) -> list[Check]:
    """Transparency against the delay at FOUR_CHANNEL_FREQUENCIES (quick: T = 0, 10 ms at 1 Hz), and the growth
    beyond the delay margin."""
    loop = four_channel_loop()
    margin = delay_margin(loop) / 2.0
    checks = root_on_axis_checks("delay.four_channel", "Lawrence's design, delayed channels", loop, margin)
    Ze = _environment(CONTACT)
    delays = (0.0, 0.01) if ctx.quick else FOUR_CHANNEL_DELAYS
    frequencies = FOUR_CHANNEL_FREQUENCIES[:1] if ctx.quick else FOUR_CHANNEL_FREQUENCIES
    path, figure = ctx.figure("delay_four_channel_transparency.png")
    measured: dict[float, list[tuple[float, float]]] = {f: [] for f in frequencies}
    periods = 2
    for f in frequencies:
        omega = 2 * np.pi * f
        build = four_channel_system("teleop_operator_sine", {"amplitude": 5.0, "frequency": f, "t_start": 0.0})
        for T in delays:
            system = build(T, H)
            r = _run(ctx, "delay_four_channel", system, H, _steady_stop(loop, T, f, periods), loop_iterations=10)
            F_h, v_m = (signals.fundamental(r.time, r[n], omega, periods) for n in ("operator.F_h", "master.v_m"))
            residue = sum(signals.residual_of_fit(r.time, r[n], omega, periods) for n in ("operator.F_h", "master.v_m"))
            error = transparency_error(F_h / v_m, Ze, omega)
            measured[f].append((T, error))
            theory = four_channel_transparency(T, omega)
            y = sampled_frequency_response(
                sampled_model(system, H), H, omega, "operator.F_h_star", ["operator.F_h", "master.v_m"]
            )
            sampled = transparency_error(complex(y[0] / y[1]), Ze, omega)
            ratio = abs(F_h / v_m) / abs(complex(Ze(1j * omega)))
            prefix = f"delay.four_channel.T={T * 1e3:g}ms"
            what = f"transparent design with T = {T * 1e3:g} ms, F_h/v_m fitted at {f:g} Hz"
            found = [
                close(
                    f"{prefix}.transparency@{f:g}Hz",
                    f"{what}: |Z_t − Z_e|/|Z_e| as Eq. (68) with delayed channels predicts (Definition 1, Eq. 63)",
                    error,
                    theory,
                    omega * H * ratio,
                    f"zero-order holds at h = {H * 1e3:g} ms err like omega h = {omega * H:.2g} relative on Z_t "
                    "(scaled by |Z_t|/|Z_e|)",
                ),
                close(
                    f"{prefix}.transparency_sampled@{f:g}Hz",
                    f"{what}: |Z_t − Z_e|/|Z_e| as the sampled-data model of this co-simulation predicts",
                    error,
                    sampled,
                    2.0 * residue * ratio + 1e-9,
                    "what is left of the transient in the fitted window (RMS residual of the fits, relative), rounding",
                ),
            ]
            checks += _with_figure(found, figure) if path else found
    unstable = math.ceil(FOUR_CHANNEL_UNSTABLE * margin / H) * H
    o = oscillation(
        ctx,
        "delay_four_channel_unstable",
        four_channel_system("teleop_operator_step", PUSH),
        loop,
        unstable,
        H,
        loop_iterations=10,
    )
    checks += oscillation_checks(
        f"delay.four_channel.T={unstable * 1e3:.0f}ms",
        f"transparent design beyond its delay margin T* = {margin * 1e3:.4g} ms",
        o,
    )
    if path:
        grid = np.linspace(0.0, margin, 200)
        theory = {f: (grid, [four_channel_transparency(T, 2 * np.pi * f) for T in grid]) for f in frequencies}
        _transparency_figure(path, theory, measured, margin)
    return checks


NOTES_MARGIN = (
    "Scenario (d), part 1, with its channel delay set to 0.8 T* and 1.2 T* (full: also the whole steps either side "
    "of T*, and h/2).  The channel realises the delay in whole steps (N = ceil(T/h)); the continuous prediction is "
    "the rightmost root of 1 + L e^{-2sN h} (exact, Newton).  The sampled-data model of the same components (each "
    "FMU's inputs held over the step, the Gauss-Seidel master, the delay line of N samples) predicts the "
    "co-simulation itself; its root differs from the continuous one by O(h), and that difference is the tolerance "
    "of the comparison with the continuous root.  The rate and frequency are read off master.v_m (0 at rest) by "
    "signals.envelope_rate after the next mode has died out."
)
NOTES_WAVE = (
    "Scenario (d), part 2, at one-way delays of 0.01, 0.1, 0.3 and 1 s (quick: 0.1 s): the wave channel (b = Kd) "
    "stays stable, its decay rate is the rightmost non-zero root of 1 - Gamma_m Gamma_s e^{-2sT} (the root s = 0 is "
    "the position drift), and the energy E(t) put into it (power v_m F_md in at the master port, v_sd F_s out at the "
    "slave port, summed over the held samples) is >= 0 at every communication point and equals the wave energy in "
    "transit.  Each delay is also run through the plain channel (direct force reflection): unstable once T exceeds "
    "its delay margin T* (delay.margin), decaying below it.  Where two modes of nearly the same rate beat in the "
    f"identification window (more than {LEAK_LIMIT:g} of the next one left), only the sign of the rate is checked."
)
NOTES_FOUR_CHANNEL = (
    "Scenario (f) with its four channels delayed: a master-side teleop_four_channel (local master signals, delayed "
    "slave signals, provides tau_m) and a slave-side one (the other way round, provides tau_s), the signals x, v "
    "and a, F in two channel_delay instances.  Theory: Eq. (68) with C_i -> C_i e^{-sT} (T = 0: the ERRATA's "
    "H = [[0, -1], [1, 0]], Z_t = Z_e); measured: F_h / v_m fitted over the last two periods of a sine force "
    "once the slowest transient is down by e^-8.  Beyond the delay margin of the characteristic equation "
    "(Z_m + C_m + Z_h)(Z_s + C_s + Z_e) + e^{-2sT} (C_4 + C_2 Z_e)(C_1 - C_3 Z_h) = 0 the design grows (step force)."
)

_PLANT = (
    "teleop/fmi2/teleop_operator_step.fmu",
    "teleop/fmi2/teleop_master.fmu",
    "teleop/fmi2/teleop_slave.fmu",
    "teleop/fmi2/teleop_environment_constant.fmu",
    "teleop/fmi2/teleop_four_channel.fmu",
    "teleop/fmi2/channel_delay.fmu",
)

GROUPS = [
    Group("delay.margin", "direct force reflection around its delay margin", run_margin, _PLANT, True, NOTES_MARGIN),
    Group(
        "delay.wave",
        "wave variables: stable and passive for every delay",
        run_wave,
        (*_PLANT, "teleop/fmi2/channel_wave_strict.fmu", "teleop/fmi2/teleop_wave_slave_pd.fmu"),
        True,
        NOTES_WAVE,
    ),
    Group(
        "delay.four_channel",
        "Lawrence's transparent design with delayed channels",
        run_four_channel,
        (
            "teleop/fmi2/teleop_operator_sine.fmu",
            "teleop/fmi2/teleop_operator_step.fmu",
            "teleop/fmi2/teleop_master_ft.fmu",
            "teleop/fmi2/teleop_slave_ft.fmu",
            "teleop/fmi2/teleop_environment_constant.fmu",
            "teleop/fmi2/teleop_four_channel.fmu",
            "teleop/fmi2/channel_delay.fmu",
            "teleop/fmi2/channel_delay_strict.fmu",
        ),
        False,
        NOTES_FOUR_CHANNEL,
    ),
]
