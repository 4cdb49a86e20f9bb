"""Trajectory-generator FMUs (FMI 2.0 and 3.0): conformance, exact values at the communication points,
continuity, derivative consistency, parameter errors, reproducibility.

The expected values are independent closed forms written here (Spong and Vidyasagar, ch. 5), not the
C code's formulas: the quintic solves its 6×6 boundary-condition system, LSPB uses the textbook blend
time t_b = (q0 − q1 + V T)/V, the via-point path is a superposition of constant-acceleration blends.
"""

from __future__ import annotations

import math
import shutil
from dataclasses import dataclass
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
from fmpy.model_description import ModelDescription, read_model_description
from fmpy.validation import validate_fmu
from reference import trajectories

from modelgen.fmu.build import build_fmu
from modelgen.fmu.trajectory import KINDS, parameter_keys, trajectory_component

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")

H = 0.01  # communication step of the value tests
VERSIONS = (2, 3)

# Test cases: parameters chosen so that no communication point k·H lies near a breakpoint.
CASES: dict[str, dict] = {
    "cubic": {
        "n": 2,
        "start_time": 0.0,
        "t_end": 2.2,
        "params": {"t_start": 0.305, "T": 1.5, "q0": [0.2, -0.5], "q1": [1.1, -1.4]},
    },
    "quintic": {
        "n": 3,
        "start_time": 0.0,
        "t_end": 2.3,
        "params": {
            "t_start": 0.255,
            "T": 1.7,
            "q0": [0.1, -0.3, 0.5],
            "q1": [1.2, 0.4, 0.5],
            "v0": [0.3, -0.2, 0.0],
            "v1": [-0.5, 0.1, 0.4],
            "a0": [1.0, 0.0, -2.0],
            "a1": [0.5, -1.5, 0.0],
        },
    },
    "lspb": {  # one joint up, one down (V given with the sign of q1 - q0), one at rest
        "n": 3,
        "start_time": 0.0,
        "t_end": 2.6,
        "params": {"t_start": 0.205, "T": 2.0, "q0": [0.0, 1.0, 0.3], "q1": [1.5, -0.5, 0.3], "V": [1.0, -1.2, 0.7]},
    },
    "via": {
        "n": 2,
        "via_points": 4,
        "start_time": 0.0,
        "t_end": 3.4,
        "params": {
            "blend": 0.233,
            "t_via": [0.105, 1.005, 2.205, 3.005],
            "q_via": [[0.0, 0.5], [1.0, -0.3], [0.4, 0.8], [1.2, 0.1]],
        },
    },
    "sine": {  # n = 1 and a nonzero start time
        "n": 1,
        "start_time": 0.5,
        "t_end": 3.0,
        "params": {"amplitude": [0.7], "omega": [2.3], "phase": [0.4], "offset": [-0.2]},
    },
}


# ---------------------------------------------------------------------------------------------------------------
# independent closed forms: (q, qd, qdd) at time t, arrays of shape (n,)


def cubic_ref(p, t):
    q0, q1, T = np.array(p["q0"]), np.array(p["q1"]), p["T"]
    s = t - p["t_start"]
    if s < 0:
        return q0, 0 * q0, 0 * q0
    if s > T:
        return q1, 0 * q1, 0 * q1
    tau, d = s / T, q1 - q0
    return q0 + d * (3 * tau**2 - 2 * tau**3), d * (6 * tau - 6 * tau**2) / T, d * (6 - 12 * tau) / T**2


def quintic_ref(p, t):
    q0, q1, T = np.array(p["q0"]), np.array(p["q1"]), p["T"]
    s = t - p["t_start"]
    if s < 0:
        return q0, 0 * q0, 0 * q0
    if s > T:
        return q1, 0 * q1, 0 * q1
    k = np.arange(6)

    def rows(x):
        pos = x ** k.astype(float)
        vel = np.where(k >= 1, k * x ** np.maximum(k - 1, 0).astype(float), 0.0)
        acc = np.where(k >= 2, k * (k - 1) * x ** np.maximum(k - 2, 0).astype(float), 0.0)
        return pos, vel, acc

    M = np.vstack([*rows(0.0), *rows(T)])
    out = np.zeros((3, len(q0)))
    for i in range(len(q0)):
        b = [p["q0"][i], p["v0"][i], p["a0"][i], p["q1"][i], p["v1"][i], p["a1"][i]]
        c = np.linalg.solve(M, b)
        out[:, i] = [r @ c for r in rows(s)]
    return out[0], out[1], out[2]


def lspb_blend_times(p):
    """Textbook blend time t_b = (q0 − q1 + V T)/V per joint (V with the sign of q1 − q0); None at rest."""
    T = p["T"]
    return [None if q0 == q1 else (q0 - q1 + V * T) / V for q0, q1, V in zip(p["q0"], p["q1"], p["V"])]


def lspb_ref(p, t):
    T, s = p["T"], t - p["t_start"]
    out = np.zeros((3, len(p["q0"])))
    for i, tb in enumerate(lspb_blend_times(p)):
        q0, q1, V = p["q0"][i], p["q1"][i], p["V"][i]
        if s < 0 or tb is None:
            out[:, i] = q0, 0, 0
        elif s > T:
            out[:, i] = q1, 0, 0
        else:
            a = V / tb
            if s <= tb:
                out[:, i] = q0 + a / 2 * s**2, a * s, a
            elif s < T - tb:
                out[:, i] = (q1 + q0 - V * T) / 2 + V * s, V, 0
            else:
                out[:, i] = q1 - a * T**2 / 2 + a * T * s - a / 2 * s**2, a * T - a * s, -a
    return out[0], out[1], out[2]


def via_blends(p):
    """(start, end, acceleration per joint) of every blend of the via-point path."""
    tv, P, tb = np.array(p["t_via"]), np.array(p["q_via"], dtype=float), p["blend"]
    centres = tv.copy()
    centres[0] += tb / 2
    centres[-1] -= tb / 2
    V = np.vstack([0 * P[:1], np.diff(P, axis=0) / np.diff(centres)[:, None], 0 * P[:1]])
    return [(c - tb / 2, c + tb / 2, (V[k + 1] - V[k]) / tb) for k, c in enumerate(centres)]


def via_ref(p, t):
    """At rest at the first point; q̈ is the sum of the blends' constant accelerations, integrated twice."""
    P0 = np.array(p["q_via"][0], dtype=float)
    q, qd, qdd = P0.copy(), 0 * P0, 0 * P0
    for start, end, a in via_blends(p):
        if t >= start:
            w = min(t, end) - start  # time spent in the blend so far
            q = q + a * (w**2 / 2 + w * (t - min(t, end)))
            qd = qd + a * w
            if t <= end:
                qdd = qdd + a
    return q, qd, qdd


def sine_ref(p, t):
    A, w, ph, c = (np.array(p[k]) for k in ("amplitude", "omega", "phase", "offset"))
    return c + A * np.sin(w * t + ph), A * w * np.cos(w * t + ph), -A * w**2 * np.sin(w * t + ph)


REFERENCE = {"cubic": cubic_ref, "quintic": quintic_ref, "lspb": lspb_ref, "via": via_ref, "sine": sine_ref}


def breakpoints(kind: str, p: dict) -> list[float]:
    """Times where the profile switches piece (q̈ may jump there)."""
    if kind in ("cubic", "quintic"):
        return [p["t_start"], p["t_start"] + p["T"]]
    if kind == "lspb":
        t0, T = p["t_start"], p["T"]
        out = [t0, t0 + T]
        for tb in lspb_blend_times(p):
            if tb is not None:
                out += [t0 + tb, t0 + T - tb]
        return sorted(out)
    if kind == "via":
        return sorted(x for start, end, _ in via_blends(p) for x in (start, end))
    return []


# ---------------------------------------------------------------------------------------------------------------
# FMUs and a minimal fmpy driver


@dataclass(frozen=True)
class Built:
    path: Path
    md: ModelDescription
    unzipped: str


def _component(kind: str, defaults: dict | None = None):
    case = CASES[kind]
    return trajectory_component(kind, case["n"], via_points=case.get("via_points", 3), defaults=defaults)


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    """Every kind in both versions with the generic default parameters, built and extracted once."""
    out = tmp_path_factory.mktemp("trajectory_fmus")
    built = {}
    for kind in KINDS:
        comp = _component(kind)
        for version in VERSIONS:
            path = build_fmu(comp, version, out / f"fmi{version}" / f"{comp.model_identifier}.fmu")
            unzipped = fmpy.extract(str(path), unzipdir=str(out / f"x{version}_{kind}"))
            built[kind, version] = Built(path, read_model_description(str(path)), unzipped)
    return built


class Trajectory:
    """Instantiate, set parameters in initialization mode, then step to requested times."""

    def __init__(self, built: Built, params: dict | None = None, start_time: float = 0.0, n: int = 1):
        md = built.md
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.fmi3 = md.fmiVersion == "3.0"
        cls = FMU3Slave if self.fmi3 else FMU2Slave
        self.fmu = cls(
            guid=md.guid,
            unzipDirectory=built.unzipped,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName="trajectory",
        )
        self.fmu.instantiate()
        if self.fmi3:
            self.fmu.enterInitializationMode(startTime=start_time)
        else:
            self.fmu.setupExperiment(startTime=start_time)
            self.fmu.enterInitializationMode()
        if params:
            self.set(flatten(params))
        self.t = start_time
        self.n = n

    def set(self, values: dict[str, float]) -> None:
        refs = [self.vr[k] for k in values]
        (self.fmu.setFloat64 if self.fmi3 else self.fmu.setReal)(refs, [float(x) for x in values.values()])

    def outputs(self) -> np.ndarray:
        """(3, n): q_d, qd_d, qdd_d."""
        names = [f"{label}[{i + 1}]" for label in ("q_d", "qd_d", "qdd_d") for i in range(self.n)]
        refs = [self.vr[k] for k in names]
        return np.array((self.fmu.getFloat64 if self.fmi3 else self.fmu.getReal)(refs)).reshape(3, self.n)

    def step(self, h: float) -> None:
        self.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
        self.t += h

    def sample(self, times) -> tuple[np.ndarray, np.ndarray]:
        """Step to each of the increasing ``times``; the times actually reached and the outputs (k, 3, n)."""
        reached, values = [], []
        for target in times:
            self.step(target - self.t)
            reached.append(self.t)
            values.append(self.outputs())
        return np.array(reached), np.array(values)

    def close(self) -> None:
        try:
            self.fmu.terminate()
        except FMICallException:  # refused in Initialization Mode and after an error (FMI 2/3): free anyway
            pass
        self.fmu.freeInstance()


def flatten(params: dict) -> dict[str, float]:
    """Parameter dict of a case → FMU variable names."""
    out = {}
    for key, value in params.items():
        arr = np.asarray(value, dtype=float)
        if key == "q_via":
            for k, row in enumerate(arr):
                out.update({f"q_via_{k + 1}[{i + 1}]": x for i, x in enumerate(row)})
        elif arr.ndim == 0:
            out[key] = float(arr)
        else:
            out.update({f"{key}[{i + 1}]": x for i, x in enumerate(arr)})
    return out


def start(built: Built, kind: str, params: dict | None = None) -> Trajectory:
    case = CASES[kind]
    traj = Trajectory(built, case["params"] if params is None else params, case["start_time"], case["n"])
    traj.fmu.exitInitializationMode()
    return traj


def run(built: Built, kind: str) -> tuple[np.ndarray, np.ndarray]:
    """Outputs at every communication point of a run with step H (the initial point included)."""
    case = CASES[kind]
    traj = start(built, kind)
    times, values = [traj.t], [traj.outputs()]
    for _ in range(round((case["t_end"] - case["start_time"]) / H)):
        traj.step(H)
        times.append(traj.t)
        values.append(traj.outputs())
    traj.close()
    return np.array(times), np.array(values)


def expected(kind: str, times: np.ndarray, params: dict | None = None) -> np.ndarray:
    p = CASES[kind]["params"] if params is None else params
    return np.array([np.array(REFERENCE[kind](p, t)) for t in times])


# ---------------------------------------------------------------------------------------------------------------
# tests


def test_cases_keep_communication_points_away_from_breakpoints():
    for kind, case in CASES.items():
        grid = case["start_time"] + H * np.arange(round((case["t_end"] - case["start_time"]) / H) + 1)
        for b in breakpoints(kind, case["params"]):
            assert np.abs(grid - b).min() > 1e-4, (kind, b)


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("kind", KINDS)
def test_fmpy_validate(fmus, kind, version):
    assert validate_fmu(str(fmus[kind, version].path)) == []


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("kind", KINDS)
def test_model_description(fmus, kind, version):
    md = fmus[kind, version].md
    n = CASES[kind]["n"]
    assert md.coSimulation.modelIdentifier == f"trajectory_{kind}"
    by_causality: dict[str, list] = {}
    for v in md.modelVariables:
        by_causality.setdefault(v.causality, []).append(v)
    assert "input" not in by_causality
    outputs = {v.name: v.unit for v in by_causality["output"]}
    assert outputs == {
        **{f"q_d[{i + 1}]": "rad" for i in range(n)},
        **{f"qd_d[{i + 1}]": "rad/s" for i in range(n)},
        **{f"qdd_d[{i + 1}]": "rad/s2" for i in range(n)},
    }
    params = by_causality["parameter"]
    assert all(v.variability == "fixed" and v.start is not None and v.description for v in params)
    assert {v.name for v in params} == set(flatten(CASES[kind]["params"]))


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("kind", KINDS)
def test_outputs_equal_closed_forms(fmus, kind, version):
    times, values = run(fmus[kind, version], kind)
    np.testing.assert_allclose(values, expected(kind, times), rtol=0, atol=1e-12)


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("kind", ["cubic", "lspb", "via"])
def test_position_and_velocity_continuous_across_breakpoints(fmus, kind, version):
    eps = 1e-7
    bps = breakpoints(kind, CASES[kind]["params"])
    traj = start(fmus[kind, version], kind)
    times, values = traj.sample([x for b in bps for x in (b - eps, b + eps)])
    traj.close()
    before, after = values[0::2], values[1::2]
    gap = (times[1::2] - times[0::2])[:, None]
    speed = np.maximum(np.abs(before[:, 1]), np.abs(after[:, 1]))
    accel = np.maximum(np.abs(before[:, 2]), np.abs(after[:, 2]))
    # |Δq| ≤ 2ε max|q̇| and |Δq̇| ≤ 2ε max|q̈| (up to rounding), while q̈ does jump: the samples straddle the breaks
    assert np.all(np.abs(after[:, 0] - before[:, 0]) <= gap * speed * 1.001 + 1e-13)
    assert np.all(np.abs(after[:, 1] - before[:, 1]) <= gap * accel * 1.001 + 1e-13)
    assert np.all(np.abs(after[:, 2] - before[:, 2]).max(axis=1) > 0.1)


@pytest.mark.parametrize("version", VERSIONS)
def test_quintic_meets_its_boundary_conditions(fmus, version):
    """Inside [t0, t0 + T] next to the ends: (q0, v0, a0) and (q1, v1, a1); held (zero velocity) outside."""
    eps = 1e-8
    p = CASES["quintic"]["params"]
    t0, t1 = p["t_start"], p["t_start"] + p["T"]
    traj = start(fmus["quintic", version], "quintic")
    _, values = traj.sample([t0 - eps, t0 + eps, t1 - eps, t1 + eps])
    traj.close()
    zero = np.zeros(3)
    for got, want in zip(
        values, [(p["q0"], zero, zero), (p["q0"], p["v0"], p["a0"]), (p["q1"], p["v1"], p["a1"]), (p["q1"], zero, zero)]
    ):
        np.testing.assert_allclose(got, np.array(want), rtol=0, atol=1e-6)


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("kind", KINDS)
def test_derivatives_match_finite_differences(fmus, kind, version):
    case = CASES[kind]
    delta = 1e-4
    bps = np.array(breakpoints(kind, case["params"]) or [np.inf])
    centres = [t for t in np.linspace(case["start_time"] + 0.01, case["t_end"], 41) if np.abs(bps - t).min() > 1e-3]
    traj = start(fmus[kind, version], kind)
    times, values = traj.sample([x for t in centres for x in (t - delta, t, t + delta)])
    traj.close()
    lo, mid, hi = values[0::3], values[1::3], values[2::3]
    width = (times[2::3] - times[0::3])[:, None]
    np.testing.assert_allclose((hi[:, 0] - lo[:, 0]) / width, mid[:, 1], rtol=0, atol=1e-6)
    np.testing.assert_allclose((hi[:, 1] - lo[:, 1]) / width, mid[:, 2], rtol=0, atol=1e-6)
    assert np.abs(mid[:, 1]).max() > 0.1  # something moves


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize(
    "kind,bad",
    [
        ("lspb", {"V[1]": 0.5 * 1.5 / 2.0}),  # |V| <= |q1 - q0|/T: the blends cannot reach q1
        ("lspb", {"V[1]": 2.5 * 1.5 / 2.0}),  # |V| > 2|q1 - q0|/T: no room for the blends
        ("lspb", {"V[2]": 0.0}),
        ("lspb", {"T": 0.0}),
        ("cubic", {"T": -1.0}),
        ("quintic", {"T": 0.0}),
        ("via", {"blend": 0.0}),
        ("via", {"blend": 1.5}),  # blends overlap
        ("via", {"t_via[3]": 1.0}),  # not increasing
    ],
)
def test_bad_parameters_fail_initialization(fmus, kind, bad, version):
    traj = Trajectory(fmus[kind, version], CASES[kind]["params"], CASES[kind]["start_time"], CASES[kind]["n"])
    traj.set(bad)
    with pytest.raises(FMICallException) as err:
        traj.fmu.exitInitializationMode()
    assert err.value.status == 3  # fmi2Error / fmi3Error
    with pytest.raises(FMICallException):
        traj.fmu.doStep(currentCommunicationPoint=traj.t, communicationStepSize=H)
    with pytest.raises(FMICallException):  # Terminate is refused after an error (FMI 2 and 3)
        traj.fmu.terminate()
    traj.fmu.freeInstance()


def test_lspb_bang_bang_limit_is_accepted(fmus):
    """|V| = 2|q1 − q0|/T exactly: no linear segment, t_b = T/2."""
    p = {**CASES["lspb"]["params"], "V": [1.5, -1.5, 0.0]}
    traj = start(fmus["lspb", 2], "lspb", p)
    _, values = traj.sample([1.205])  # t_start + T/2
    traj.close()
    np.testing.assert_allclose(values[0][0], [0.75, 0.25, 0.3], atol=1e-12)
    np.testing.assert_allclose(values[0][1], [1.5, -1.5, 0.0], atol=1e-12)


def test_parameters_cannot_change_after_initialization(fmus):
    traj = start(fmus["cubic", 3], "cubic")
    with pytest.raises(FMICallException):
        traj.set({"T": 1.0})
    with pytest.raises(FMICallException):
        traj.set({"q_d[1]": 1.0})
    traj.close()


@pytest.fixture(scope="module")
def default_fmus(tmp_path_factory):
    """Each kind generated twice (FMI 3; via also FMI 2) with the case parameters as start values."""
    out = tmp_path_factory.mktemp("trajectory_defaults")
    built = {}
    for kind in KINDS:
        for version in (2, 3) if kind == "via" else (3,):
            for copy in ("a", "b"):
                comp = _component(kind, defaults=CASES[kind]["params"])
                path = build_fmu(comp, version, out / copy / f"fmi{version}" / f"{comp.model_identifier}.fmu")
                built[kind, version, copy] = path
    return built


def test_generation_is_byte_identical(default_fmus):
    for (kind, version, copy), path in default_fmus.items():
        if copy == "a":
            assert path.read_bytes() == default_fmus[kind, version, "b"].read_bytes(), (kind, version)


@pytest.mark.parametrize("kind", KINDS)
def test_defaults_become_start_values(default_fmus, kind, tmp_path):
    path = default_fmus[kind, 3, "a"]
    md = read_model_description(str(path))
    starts = {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter"}
    assert starts == pytest.approx(flatten(CASES[kind]["params"]), abs=0)
    built = Built(path, md, fmpy.extract(str(path), unzipdir=str(tmp_path / "x")))
    times, values = _run_without_parameters(built, kind)
    np.testing.assert_allclose(values, expected(kind, times), rtol=0, atol=1e-12)


def _run_without_parameters(built: Built, kind: str):
    traj = start(built, kind, params={})
    grid = np.linspace(CASES[kind]["start_time"], CASES[kind]["t_end"], 23)[1:]
    times, values = traj.sample(grid)
    traj.close()
    return times, values


def test_generic_defaults_are_valid(fmus):
    """Without any parameter set: cubic/quintic 0 → 1 rad in 2 s, LSPB in the middle of its speed range."""
    traj = Trajectory(fmus["lspb", 3], None, 0.0, 3)
    traj.fmu.exitInitializationMode()
    times, values = traj.sample([1.0, 2.5])
    traj.close()
    p = {"t_start": 0.0, "T": 2.0, "q0": [0.0] * 3, "q1": [1.0] * 3, "V": [0.75] * 3}
    np.testing.assert_allclose(values, expected("lspb", times, p), atol=1e-12)
    for kind in KINDS:
        md = fmus[kind, 2].md
        assert md.defaultExperiment.stopTime is not None and float(md.defaultExperiment.stepSize) == 1e-3


def test_component_arguments_are_checked():
    with pytest.raises(ValueError, match="kind"):
        trajectory_component("spline", 2)
    for n in (0, -1, 1.5, True):
        with pytest.raises(ValueError, match="joints"):
            trajectory_component("cubic", n)
    for name in ("", "2arm", "my-arm", "arm.x", "a b"):
        with pytest.raises(ValueError, match="C identifier"):
            trajectory_component("cubic", 2, name=name)
    with pytest.raises(ValueError, match="via_points"):
        trajectory_component("via", 2, via_points=1)
    with pytest.raises(ValueError, match="unknown"):
        trajectory_component("cubic", 2, defaults={"V": 1.0})
    with pytest.raises(ValueError, match="shape"):
        trajectory_component("cubic", 2, defaults={"q0": [1.0, 2.0, 3.0]})
    with pytest.raises(ValueError, match="finite"):
        trajectory_component("sine", 1, defaults={"omega": math.inf})
    with pytest.raises(ValueError, match="LSPB"):
        trajectory_component("lspb", 1, defaults={"q1": 1.0, "T": 2.0, "V": 0.4})
    with pytest.raises(ValueError, match="overlap"):
        trajectory_component("via", 1, defaults={"blend": 0.9})
    with pytest.raises(ValueError, match="positive"):
        trajectory_component("quintic", 1, defaults={"T": 0.0})
    comp = trajectory_component("via", 2, name="leader", via_points=5, defaults={"q_via": [0, 1, 2, 3, 4]})
    assert comp.model_identifier == "leader_via"
    assert {v.name: v.start for v in comp.variables}["q_via_4[2]"] == 3.0
    assert set(parameter_keys("quintic")) == {"t_start", "T", "q0", "q1", "v0", "v1", "a0", "a1"}


# ---------------------------------------------------------------------------------------------------------------
# against the Python reference trajectories (tests/reference/trajectories.py)


def _python_reference(kind: str):
    tr = trajectories
    p = CASES[kind]["params"]
    calls = {
        "cubic": lambda t: tr.cubic(p["q0"], p["q1"], p["T"], t, t0=p["t_start"]),
        "quintic": lambda t: tr.quintic(
            p["q0"], p["q1"], p["T"], t, v0=p["v0"], v1=p["v1"], a0=p["a0"], a1=p["a1"], t0=p["t_start"]
        ),
        # the FMU takes |V| as the cruise speed; the module wants the magnitude
        "lspb": lambda t: tr.lspb(p["q0"], p["q1"], p["T"], t, np.abs(p["V"]), t0=p["t_start"]),
        "via": lambda t: tr.via_points(p["t_via"], p["q_via"], t, p["blend"]),
        "sine": lambda t: tr.sinusoid(p["amplitude"], p["omega"], p["phase"], p["offset"], t),
    }

    def evaluate(times):
        return np.array([np.array(calls[kind](t), dtype=float).reshape(3, -1) for t in times])

    return evaluate


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("kind", KINDS)
def test_outputs_equal_python_reference(fmus, kind, version):
    evaluate = _python_reference(kind)
    times, values = run(fmus[kind, version], kind)
    np.testing.assert_allclose(values, evaluate(times), rtol=0, atol=1e-12)
