"""The communication-channel FMUs of the teleoperator: ``channel_delay[_strict]`` and ``channel_wave[_strict]``.

A bidirectional channel with ``signals`` values per direction through a ring buffer of ``capacity``
samples: constant or time-varying delay, seeded jitter and packet loss (hold-last), optionally the
Niemeyer–Slotine wave-variable transform; the ``_strict`` variants declare no feedthrough through the
delay line and so break algebraic loops.  The model, its passivity and its variants: docs/channel.md.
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
