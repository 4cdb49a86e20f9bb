"""The trajectory-generator FMU ``<name>_<kind>`` (paper: "Path Interpolation"; Spong and Vidyasagar, ch. 5).

No inputs; outputs ``q_d[i]``, ``qd_d[i]``, ``qdd_d[i]`` of n joints, exact at every communication point:
``cubic``, ``quintic``, ``lspb`` (point to point), ``via`` (linear segments with parabolic blends) and
``sine``, each with every parameter settable.  The kinds and their checks: docs/trajectories.md.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from .component import Component, ComponentBuilder

KINDS = ("cubic", "quintic", "lspb", "via", "sine")
_C_IDENTIFIER = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
# Relative slack of the inclusive bounds: LSPB |V| <= 2|Δ|/T (bang-bang), via blend gaps >= blend.
SLACK = 1e-12


@dataclass(frozen=True)
class _Param:
    """One parameter block: a scalar, one value per joint, per via point, or per via point and joint."""

    key: str
    shape: str  # "scalar" | "joint" | "via" | "via_joint"
    unit: str
    text: str


_PARAMS: dict[str, tuple[_Param, ...]] = {
    "cubic": (
        _Param("t_start", "scalar", "s", "start time of the motion"),
        _Param("T", "scalar", "s", "duration of the motion"),
        _Param("q0", "joint", "rad", "start position"),
        _Param("q1", "joint", "rad", "end position"),
    ),
    "quintic": (
        _Param("t_start", "scalar", "s", "start time of the motion"),
        _Param("T", "scalar", "s", "duration of the motion"),
        _Param("q0", "joint", "rad", "start position"),
        _Param("q1", "joint", "rad", "end position"),
        _Param("v0", "joint", "rad/s", "start velocity"),
        _Param("v1", "joint", "rad/s", "end velocity"),
        _Param("a0", "joint", "rad/s2", "start acceleration"),
        _Param("a1", "joint", "rad/s2", "end acceleration"),
    ),
    "lspb": (
        _Param("t_start", "scalar", "s", "start time of the motion"),
        _Param("T", "scalar", "s", "duration of the motion"),
        _Param("q0", "joint", "rad", "start position"),
        _Param("q1", "joint", "rad", "end position"),
        _Param("V", "joint", "rad/s", "cruise speed |V| (direction of q1 - q0), |q1-q0|/T < |V| <= 2|q1-q0|/T"),
    ),
    "via": (
        _Param("blend", "scalar", "s", "duration of every parabolic blend"),
        _Param("t_via", "via", "s", "time of the via point"),
        _Param("q_via", "via_joint", "rad", "position"),
    ),
    "sine": (
        _Param("amplitude", "joint", "rad", "amplitude"),
        _Param("omega", "joint", "rad/s", "angular frequency"),
        _Param("phase", "joint", "rad", "phase"),
        _Param("offset", "joint", "rad", "offset"),
    ),
}

_DESCRIPTIONS = {
    "cubic": "cubic point-to-point polynomial, at rest at both ends",
    "quintic": "quintic point-to-point polynomial with boundary velocities and accelerations",
    "lspb": "linear segment with parabolic blends (trapezoidal velocity)",
    "via": "linear segments with parabolic blends through via points",
    "sine": "sinusoid offset + amplitude sin(omega t + phase)",
}


def parameter_keys(kind: str) -> tuple[str, ...]:
    """Keys accepted in ``defaults`` for ``kind``."""
    _check_kind(kind)
    return tuple(p.key for p in _PARAMS[kind])


def _check_kind(kind: str) -> None:
    if kind not in KINDS:
        raise ValueError(f"trajectory kind must be one of {', '.join(KINDS)}, got {kind!r}")


def _finite(key: str, value: object, shape: tuple[int, ...]) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
        if len(shape) == 2 and arr.shape == shape[:1]:
            arr = arr[:, None]  # one position per via point, the same for every joint
        arr = np.broadcast_to(arr, shape) if arr.ndim <= len(shape) else arr
    except (TypeError, ValueError) as exc:
        raise ValueError(f"defaults[{key!r}]: expected a number or an array of shape {shape}, got {value!r}") from exc
    if arr.shape != shape:
        raise ValueError(f"defaults[{key!r}]: expected a number or an array of shape {shape}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"defaults[{key!r}]: values must be finite, got {value!r}")
    return np.array(arr, dtype=float)


def _start_values(kind: str, n: int, K: int, defaults: Mapping[str, object]) -> dict[str, np.ndarray]:
    """Start value of every parameter block (given ones checked, the others filled in)."""
    shapes = {"scalar": (), "joint": (n,), "via": (K,), "via_joint": (K, n)}
    unknown = sorted(set(defaults) - set(parameter_keys(kind)))
    if unknown:
        raise ValueError(f"defaults: unknown parameter(s) {unknown} for kind {kind!r}; known: {parameter_keys(kind)}")
    given = {p.key: _finite(p.key, defaults[p.key], shapes[p.shape]) for p in _PARAMS[kind] if p.key in defaults}
    v: dict[str, np.ndarray] = {}

    def get(key: str, fallback: object, shape: tuple[int, ...]) -> np.ndarray:
        return given[key] if key in given else np.array(np.broadcast_to(np.asarray(fallback, dtype=float), shape))

    if kind in ("cubic", "quintic", "lspb"):
        v["t_start"] = get("t_start", 0.0, ())
        v["T"] = get("T", 2.0, ())
        v["q0"] = get("q0", 0.0, (n,))
        v["q1"] = get("q1", 1.0, (n,))
        if not float(v["T"]) > 0.0:
            raise ValueError(f"defaults['T']: the duration must be positive, got {float(v['T'])}")
    if kind == "quintic":
        for key in ("v0", "v1", "a0", "a1"):
            v[key] = get(key, 0.0, (n,))
    if kind == "lspb":
        T = float(v["T"])
        dist = np.abs(v["q1"] - v["q0"])
        v["V"] = get("V", np.where(dist > 0, 1.5 * dist / T, 1.0), (n,))  # middle of the admissible range
        for i in range(n):
            speed = abs(float(v["V"][i]))
            if dist[i] > 0 and not (dist[i] / T < speed <= 2.0 * dist[i] / T * (1.0 + SLACK)):
                raise ValueError(
                    f"defaults['V'][{i}]: LSPB needs |q1-q0|/T < |V| <= 2|q1-q0|/T, i.e. "
                    f"{dist[i] / T!r} < |V| <= {2.0 * dist[i] / T!r}, got {speed!r}"
                )
    if kind == "via":
        v["blend"] = get("blend", 0.2, ())
        v["t_via"] = get("t_via", np.arange(K, dtype=float), (K,))
        v["q_via"] = get("q_via", (np.arange(K) % 2).astype(float)[:, None], (K, n))
        _check_via(v["t_via"], float(v["blend"]))
    if kind == "sine":
        v["amplitude"] = get("amplitude", 0.5, (n,))
        v["omega"] = get("omega", math.pi, (n,))
        v["phase"] = get("phase", 0.0, (n,))
        v["offset"] = get("offset", 0.0, (n,))
    return v


def _check_via(times: np.ndarray, blend: float) -> None:
    """The conditions model.c checks at initialization (same tolerance)."""
    if not blend > 0.0:
        raise ValueError(f"defaults['blend']: the blend time must be positive, got {blend}")
    if np.any(np.diff(times) <= 0.0):
        raise ValueError(f"defaults['t_via']: via times must be strictly increasing, got {times.tolist()}")
    anchors = times.copy()
    anchors[0] += blend / 2.0
    anchors[-1] -= blend / 2.0
    gaps = np.diff(anchors)
    if np.any(gaps < blend * (1.0 - SLACK)):
        raise ValueError(
            f"defaults: blends of {blend} s overlap (gaps between blend centres {gaps.tolist()}); "
            "shorten 'blend' or spread 't_via'"
        )


def _stop_time(kind: str, v: dict[str, np.ndarray]) -> float:
    if kind in ("cubic", "quintic", "lspb"):
        return float(v["t_start"] + 1.25 * v["T"])
    if kind == "via":
        return float(v["t_via"][-1] + 0.25 * (v["t_via"][-1] - v["t_via"][0]))
    omega = np.abs(v["omega"])
    omega = omega[omega > 0]
    return float(2.0 * math.pi / omega.min()) if omega.size else 2.0  # one period of the slowest joint


def trajectory_component(
    kind: str,
    n: int,
    name: str = "trajectory",
    via_points: int = 3,
    defaults: Mapping[str, object] | None = None,
) -> Component:
    """The trajectory-generator :class:`Component` ``f"{name}_{kind}"`` for ``n`` joints.

    ``defaults`` maps parameter keys (:func:`parameter_keys`: e.g. ``"q0"``,
    ``"T"``, ``"V"``, ``"t_via"``, ``"q_via"``) to start values: a number
    (broadcast over joints / via points) or an array of shape (n,), (K,) or
    (K, n).  Unspecified ones: t_start = 0, T = 2 s, q0 = 0, q1 = 1 rad,
    v0 = v1 = a0 = a1 = 0, V in the middle of its admissible range, via times
    0, 1, …, K − 1 s with points alternating 0 and 1 rad and 0.2 s blends,
    amplitude 0.5 rad, omega = π rad/s, phase = offset = 0.  ``via_points`` (K ≥ 2,
    the end points included) is used by ``kind="via"`` only.
    """
    _check_kind(kind)
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"the number of joints n must be an integer >= 1, got {n!r}")
    if not isinstance(name, str) or not _C_IDENTIFIER.fullmatch(name):
        raise ValueError(f"name must be a C identifier (letters, digits, '_', not starting with a digit), got {name!r}")
    K = 0
    if kind == "via":
        if isinstance(via_points, bool) or not isinstance(via_points, int) or via_points < 2:
            raise ValueError(f"via_points must be an integer >= 2 (the end points included), got {via_points!r}")
        K = via_points
    model_id = f"{name}_{kind}"
    values = _start_values(kind, n, K, dict(defaults or {}))

    source = f"trajectory_component({kind!r}, n={n}" + (f", via_points={K})" if kind == "via" else ")")
    b = ComponentBuilder(
        model_id,
        f"Trajectory generator for {n} joint(s): {_DESCRIPTIONS[kind]} (Path Interpolation)",
        f"models/trajectory/{kind}.c.j2",
        source,
    )
    for p in _PARAMS[kind]:
        flat = values[p.key].reshape(-1)
        for j, x in enumerate(flat):
            if p.shape == "scalar":
                b.parameter(p.key, float(x), p.unit, p.text)
            elif p.shape == "joint":
                b.parameter(f"{p.key}[{j + 1}]", float(x), p.unit, f"{p.text} of joint {j + 1}")
            elif p.shape == "via":
                b.parameter(f"{p.key}[{j + 1}]", float(x), p.unit, f"{p.text} {j + 1}")
            else:  # q_via[k n + i]: joint i at via point k
                k, i = divmod(j, n)
                text = f"{p.text} of joint {i + 1} at via point {k + 1}"
                b.parameter(f"{p.key}_{k + 1}[{i + 1}]", float(x), p.unit, text, member=f"{p.key}[{j}]")
    for label, unit, text in (
        ("q_d", "rad", "desired position"),
        ("qd_d", "rad/s", "desired velocity"),
        ("qdd_d", "rad/s2", "desired acceleration"),
    ):
        for i in range(n):
            b.output(f"{label}[{i + 1}]", unit, f"{text} of joint {i + 1}")
    context = {"kind_description": _DESCRIPTIONS[kind], "n": n, "n_via": K, "slack": repr(SLACK)}
    return b.build(context, outputs_follow_inputs=False, stop_time=_stop_time(kind, values), precision_generic=True)
