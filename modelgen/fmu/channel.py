"""The communication-channel FMU of the teleoperator: ``channel_delay`` and ``channel_wave``
(paper: "Teleoperation with Communication Time Delay"; Anderson–Spong scattering,
Niemeyer–Slotine wave variables).

A bidirectional channel with ``signals`` values per direction.  Forward is master → slave,
backward is slave → master.

``wave=False`` (``channel_delay``)
    inputs ``fwd_in[i]`` (master side, e.g. v_m) and ``bwd_in[i]`` (slave side, e.g. F_e);
    outputs ``fwd_out[i]`` (at the slave) and ``bwd_out[i]`` (at the master): the inputs,
    delayed.
``wave=True`` (``channel_wave``)
    the passivity-preserving scattering transform with wave impedance ``b``: master side
    input ``v_m[i]`` (velocity), output ``F_md[i]`` (force of the channel on the master);
    slave side input ``F_s[i]`` (force of the slave controller/sensor), output ``v_sd[i]``
    (velocity command).  Per signal, with r = √(2b)::

        forward wave   u = (b v + F)/r:  sent u_m = (b v_m + F_md)/r, received u_s
        backward wave  w = (b v − F)/r:  sent w_s = (b v_sd − F_s)/r, received w_m
        master side (knows v_m, w_m):    F_md = b v_m − r w_m,      u_m = r v_m − w_m
        slave side  (knows F_s, u_s):    v_sd = (r u_s − F_s)/b,    w_s = u_s − (2/r) F_s
        u_s(t) = u_m(t − T),  w_m(t) = w_s(t − T)

    (w is Niemeyer–Slotine's backward wave v, renamed since v_m is the master velocity.)
    Signs: F_md is positive when it opposes positive v_m, so v_m·F_md is the power into the
    channel at the master; F_s is positive when it opposes positive v_sd, so v_sd·F_s is the
    power out of the channel at the slave.  Then v_m F_md − v_sd F_s = ½(u_m² − w_m² − u_s² + w_s²)
    and the energy put into the channel equals the wave energy in transit,
    ½∫_{t−T}^{t}(u_m² + w_s²) ≥ 0: passive for every constant T.  With zero delay the two
    sides are solved together: u_m = (r v_m + (2/r) F_s)/2, giving F_md = F_s, v_sd = v_m.
    The received waves ``u_s[i]`` (at the slave) and ``w_m[i]`` (at the master) are outputs, so that
    a controller beside the channel can solve the decoder algebra with its own law (no algebraic loop
    through F_s → v_sd); the sent waves ``u_m[i]``, ``w_s[i]`` are locals.  With feedthrough the
    received waves are declared to depend on both inputs (zero delay), without it on none.

Delay model (both directions, both kinds; there is no mode switch: every effect is off at
its default of zero, so "constant", "time-varying", "jitter" and "loss" are parameter
settings of one model):

* a sample is taken at every communication point s_k (the inputs held over the step);
* T(t) = ``delay`` + ``delay_amplitude``·sin(2π ``delay_frequency`` t), t the receiver's time;
* per sample, drawn from a seeded xorshift64* stream (``seed``; one stream per direction):
  lost with probability ``loss``, otherwise an extra delay J_k uniform in [0, ``jitter``];
* sample k has arrived at t when s_k + J_k ≤ t − T(t) (to 1e-9·(1 + |t|) s); the output is the
  arrived sample with the newest time stamp (zero-order hold, hold-last on loss; a sample that
  arrives after a newer one is discarded, so the shown time stamp never decreases), and
  ``initial_value`` before the first one arrives (in wave mode: the received wave).

Hold-last on loss and time-varying delays are *not* passive in wave mode (known results for
wave variables); passivity holds for constant delay without loss.

The delay line is a ring buffer of ``capacity`` samples per direction inside ModelData
(fixed at generation, no allocation while stepping).  When initialization ends,
ceil((delay + |delay_amplitude| + jitter)/``min_step``) + 2 ≤ capacity is checked (a logged
error otherwise); ``min_step`` is the shortest communication step the importer will use
(shorter steps work while the buffer has room; a full buffer is a logged error).

Direct feedthrough.  The delay is a parameter, but the ModelStructure is fixed at generation,
hence two variants: ``delay_min_positive=False`` (identifiers ``channel_delay`` /
``channel_wave``) allows delay 0 and declares fwd_out[i] ← fwd_in[i], bwd_out[i] ← bwd_in[i]
(wave: F_md[i], v_sd[i] ← v_m[i], F_s[i]); ``delay_min_positive=True`` (``*_strict``) declares
no dependency through the delay line (wave: only the local algebra F_md[i] ← v_m[i],
v_sd[i] ← F_s[i]) and insists on delay − |delay_amplitude| ≥ ``min_step`` at initialization
and ≥ the communication step at every step (logged error otherwise), so it breaks algebraic
loops in a co-simulation.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping

from .component import Component, ComponentBuilder

_C_IDENTIFIER = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
MAX_CAPACITY = 1 << 20
MAX_SIGNALS = 64

# key, unit, default, description (b: wave mode only)
_PARAMS: tuple[tuple[str, str, float, str], ...] = (
    ("delay", "s", 0.1, "mean one-way delay T0: T(t) = delay + delay_amplitude sin(2 pi delay_frequency t)"),
    ("delay_amplitude", "s", 0.0, "amplitude of the time-varying part of the delay (|.| <= delay)"),
    ("delay_frequency", "", 0.0, "frequency of the time-varying part of the delay (Hz)"),
    ("jitter", "s", 0.0, "extra delay per sample, uniform in [0, jitter]"),
    ("loss", "1", 0.0, "probability that a sample is lost (the receiver holds the last value)"),
    ("seed", "1", 1.0, "seed of the random streams of jitter and loss (integer in [0, 2^53])"),
    ("initial_value", "", 0.0, "output (wave mode: received wave) before the first sample arrives"),
    ("min_step", "s", 1e-3, "shortest communication step used; sizes the ring-buffer check"),
    ("b", "", 1.0, "wave impedance b > 0 (force per velocity)"),
)


def parameter_keys(wave: bool = False) -> tuple[str, ...]:
    """Keys accepted in ``defaults``."""
    return tuple(k for k, *_ in _PARAMS if wave or k != "b")


def samples_needed(delay: float, delay_amplitude: float, jitter: float, min_step: float) -> int:
    """Ring-buffer samples per direction that model.c requires (checked when initialization ends)."""
    return math.ceil((delay + abs(delay_amplitude) + jitter) / min_step - 1e-9) + 2


def channel_component(
    signals: int = 2,
    capacity: int = 4096,
    wave: bool = False,
    delay_min_positive: bool = False,
    name: str = "channel",
    defaults: Mapping[str, float] | None = None,
) -> Component:
    """The channel :class:`Component` ``f"{name}_{'wave' if wave else 'delay'}"`` (+ ``"_strict"``
    with ``delay_min_positive``) carrying ``signals`` values each way through a ring buffer of
    ``capacity`` samples per direction.  ``defaults`` overrides parameter start values
    (:func:`parameter_keys`); the generic defaults are delay = 0.1 s, no variation, jitter or
    loss, seed 1, initial value 0, min_step = 1 ms, b = 1.
    """
    for label, value, low, high in (("signals", signals, 1, MAX_SIGNALS), ("capacity", capacity, 2, MAX_CAPACITY)):
        if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
            raise ValueError(f"{label} must be an integer in [{low}, {high}], got {value!r}")
    if not isinstance(name, str) or not _C_IDENTIFIER.match(name):
        raise ValueError(f"name must be a C identifier (letters, digits, '_', not starting with a digit), got {name!r}")
    wave, feedthrough = bool(wave), not delay_min_positive
    model_id = f"{name}_{'wave' if wave else 'delay'}" + ("" if feedthrough else "_strict")
    starts = _start_values(wave, delay_min_positive, dict(defaults or {}))
    needed = samples_needed(starts["delay"], starts["delay_amplitude"], starts["jitter"], starts["min_step"])
    if needed > capacity:  # model_initialize runs with the start values on entering initialization
        raise ValueError(
            f"capacity {capacity} is too small for the start values: delay + |delay_amplitude| + jitter at "
            f"min_step = {starts['min_step']} s needs {needed} samples"
        )

    kind = "wave-variable (scattering) channel" if wave else "delay channel"
    S = signals
    b = ComponentBuilder(
        model_id,
        f"Bidirectional {kind} with {S} signal(s) per direction, constant/time-varying delay, jitter and "
        f"packet loss (Teleoperation with Communication Time Delay)",
        "models/channel/channel.c.j2",
        f"channel_component(signals={S}, capacity={capacity}, wave={wave}, delay_min_positive={not feedthrough})",
    )
    for key, unit, _, text in _PARAMS:
        if key in starts:
            b.parameter(key, starts[key], unit, text)
    if wave:
        names = {"in_fwd": "v_m", "in_bwd": "F_s", "out_fwd": "v_sd", "out_bwd": "F_md"}
        texts = {
            "in_fwd": "master velocity",
            "in_bwd": "force of the slave side (positive opposing v_sd)",
            "out_fwd": "velocity command at the slave",
            "out_bwd": "force of the channel on the master (positive opposing v_m)",
        }
    else:
        names = {"in_fwd": "fwd_in", "in_bwd": "bwd_in", "out_fwd": "fwd_out", "out_bwd": "bwd_out"}
        texts = {
            "in_fwd": "forward value sent by the master side",
            "in_bwd": "backward value sent by the slave side",
            "out_fwd": "forward value received at the slave side",
            "out_bwd": "backward value received at the master side",
        }
    for member in ("in_fwd", "in_bwd"):
        for i in range(S):
            b.input(f"{names[member]}[{i + 1}]", "", f"{texts[member]}, signal {i + 1}", member=f"{member}[{i}]")

    def deps(member: str, i: int) -> tuple[str, ...]:
        """Inputs an output depends on directly: through the delay line only in the feedthrough variant; in
        wave mode always on its own side's input (F_md on v_m, v_sd on F_s: the local algebra)."""
        through = names["in_fwd" if member == "out_fwd" else "in_bwd"]  # the input at the other end of the line
        local = names["in_bwd" if member == "out_fwd" else "in_fwd"]  # the input at the output's own side
        sources = ([through] if feedthrough else []) + ([local] if wave else [])
        return tuple(f"{label}[{i + 1}]" for label in sorted(sources))

    for member in ("out_fwd", "out_bwd"):
        for i in range(S):
            b.output(
                f"{names[member]}[{i + 1}]",
                "",
                f"{texts[member]}, signal {i + 1}",
                depends_on=deps(member, i),
                member=f"{member}[{i}]",
            )
    if wave:
        for block, (label, text) in enumerate(
            (
                ("u_m", "forward wave sent by the master side"),
                ("u_s", "forward wave received at the slave side"),
                ("w_s", "backward wave sent by the slave side"),
                ("w_m", "backward wave received at the master side"),
            )
        ):
            for i in range(S):
                name, member, text_i = f"{label}[{i + 1}]", f"wave[{block * S + i}]", f"{text}, signal {i + 1}"
                if label in ("u_s", "w_m"):  # outputs: what a decoder beside the channel needs
                    # through the line only with feedthrough (zero delay solves both sides together)
                    dep = (f"F_s[{i + 1}]", f"v_m[{i + 1}]") if feedthrough else ()
                    b.output(name, "", text_i, depends_on=dep, member=member)
                else:
                    b.local(name, text_i, member=member, group="y")
    b.member("x", "buf_fwd", capacity * (S + 2), "forward ring buffer: records (time stamp, jitter, values)")
    b.member("x", "buf_bwd", capacity * (S + 2), "backward ring buffer")
    b.member("x", "ring", 4, "head and count of the forward and backward buffers")
    b.member("x", "shown", 2 * (S + 2), "per direction: valid, time stamp, values of the sample shown")
    b.member("x", "fate", 4, "per direction: next sample lost (0/1), its jitter")
    b.member("x", "rng", 4, "per direction: xorshift64* state as two exact 32-bit halves")
    context = {"signals": S, "capacity": capacity, "wave": wave, "feedthrough": feedthrough}
    return b.build(context)


def _start_values(wave: bool, delay_min_positive: bool, defaults: dict[str, object]) -> dict[str, float]:
    keys = parameter_keys(wave)
    unknown = sorted(set(defaults) - set(keys))
    if unknown:
        raise ValueError(f"defaults: unknown parameter(s) {unknown}; known: {keys}")
    values: dict[str, float] = {}
    for key, _, fallback, _ in _PARAMS:
        if key not in keys:
            continue
        raw = defaults.get(key, fallback)
        try:
            value = float(raw)  # type: ignore[arg-type]
        except (TypeError, ValueError) as exc:
            raise ValueError(f"defaults[{key!r}]: expected a number, got {raw!r}") from exc
        if value != value or value in (float("inf"), float("-inf")):
            raise ValueError(f"defaults[{key!r}]: must be finite, got {raw!r}")
        values[key] = value
    if values["delay"] < abs(values["delay_amplitude"]):
        raise ValueError("defaults: need delay >= |delay_amplitude| (a non-negative delay)")
    if values["jitter"] < 0 or values["delay_frequency"] < 0 or not 0 <= values["loss"] <= 1:
        raise ValueError("defaults: need jitter >= 0, delay_frequency >= 0 and 0 <= loss <= 1")
    if not (values["seed"] >= 0 and values["seed"].is_integer() and values["seed"] <= 2.0**53):
        raise ValueError(f"defaults['seed']: must be an integer in [0, 2^53], got {values['seed']!r}")
    if values["min_step"] <= 0 or (wave and values["b"] <= 0):
        raise ValueError("defaults: min_step and b must be positive")
    if delay_min_positive and values["delay"] - abs(values["delay_amplitude"]) < values["min_step"]:
        raise ValueError("defaults: delay_min_positive needs delay - |delay_amplitude| >= min_step")
    return values
