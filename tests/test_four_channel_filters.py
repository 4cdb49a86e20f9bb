"""The filter time constants Tf_m, Tf_s, Tf_1, Tf_2, Tf_3, Tf_4 of the four-channel law (teleop_four_channel,
Eqs. 58–59 with the ERRATA sign of 59), all off their default 0 at once with distinct values, on the gains of
scenario (f) (examples/systems/teleop_f_lawrence.yaml), against the closed-form response written here.

Each channel c is the first-order law C_c/(1 + Tf_c s) (the template's header): Tf_c y_c' = u_c − y_c, y_c(0) = 0,
with u_c the unfiltered channel of the held inputs.  For inputs that step from 0 to A at t = 0 and from A to B at
t_1 this first-order ODE has the textbook solution
    y_c(t) = u_c(A) (1 − e^{−t/Tf_c})                                  for 0 ≤ t ≤ t_1,
    y_c(t) = u_c(B) + (y_c(t_1) − u_c(B)) e^{−(t − t_1)/Tf_c}          for t ≥ t_1,
and the torques are τ_m = −y_m − y_4 − y_2, τ_s = −y_s + y_1 + y_3, with u_m = Kv_m v_m + Kx_m x_m,
u_s = Kv_s v_s + Kx_s x_s, u_1 = C1_a a_m + C1_v v_m + C1_x x_m, u_2 = C2 F_e, u_3 = C3 F_h,
u_4 = C4_a a_s + C4_v v_s + C4_x x_s (C = a s + v + x/s acting on velocities; 1/s v = x).

The FMU is sampled at uneven communication steps (both branches of its exact update: 1 − e^{−h/T} below and
above ½).  Then each time constant alone is put back to 0: the closed form (that channel now passes its input
through) moves by far more than the tolerance, and the FMU follows it again.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from fmpy.model_description import read_model_description
from fmu_driver import FmuDriver

from modelgen.fmu.build import build_fmu
from modelgen.fmu.teleop_controllers import teleop_controller_component

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")

SCENARIO = Path(__file__).resolve().parents[1] / "examples" / "systems" / "teleop_f_lawrence.yaml"
CHANNELS = ("m", "s", "1", "2", "3", "4")
# distinct, off the default 0, none a multiple of another; spanning 0.4 ms (≪ most steps) to 31 ms
TF = {"m": 0.0043, "s": 0.0113, "1": 0.0237, "2": 0.0071, "3": 0.0167, "4": 0.00041}
SIGNALS = ("x_m", "v_m", "a_m", "x_s", "v_s", "a_s", "F_h", "F_e")
A = dict(zip(SIGNALS, (0.021, 0.13, -0.9, 0.017, 0.11, 0.7, 3.1, -2.3)))
B = dict(zip(SIGNALS, (-0.012, -0.07, 1.4, 0.031, -0.05, -0.4, -1.2, 4.4)))
T1 = 0.06  # the second input step (a communication point)
STEPS = (1e-4, 1e-3, 2.5e-3, 7e-3, 4e-4, 3e-3)  # cycled: h/T from 0.003 to 17
T_END = 0.15
# Rounding only (the update is exact for held inputs). Measured max |FMU − closed form|: 7.1e-15 N of torques up
# to 20.7 N (FMI 2 and 3; 8.9e-15 N with one filter off); tolerance 1e-13 N.
ATOL = 1e-13


def scenario_gains() -> dict[str, float]:
    doc = yaml.safe_load(SCENARIO.read_text())
    return {k: float(v) for k, v in doc["components"]["controller"]["parameters"].items()}


def unfiltered(sig: dict, g: dict) -> dict[str, float]:
    """u_c of every channel at the signals ``sig`` (see the module docstring)."""
    return {
        "m": g["Kv_m"] * sig["v_m"] + g["Kx_m"] * sig["x_m"],
        "s": g["Kv_s"] * sig["v_s"] + g["Kx_s"] * sig["x_s"],
        "1": g["C1_a"] * sig["a_m"] + g["C1_v"] * sig["v_m"] + g["C1_x"] * sig["x_m"],
        "2": g["C2"] * sig["F_e"],
        "3": g["C3"] * sig["F_h"],
        "4": g["C4_a"] * sig["a_s"] + g["C4_v"] * sig["v_s"] + g["C4_x"] * sig["x_s"],
    }


def closed_form(t: float, g: dict, tf: dict) -> tuple[float, float]:
    """(τ_m, τ_s) at t of the step 0 → A (t = 0) → B (t = T1); a channel with Tf = 0 is the plain law (its
    current input)."""
    uA, uB = unfiltered(A, g), unfiltered(B, g)
    y = {}
    for c in CHANNELS:
        T = tf[c]
        if T == 0.0:
            y[c] = uA[c] if t < T1 else uB[c]
        elif t <= T1:
            y[c] = uA[c] * (1.0 - math.exp(-t / T))
        else:
            y1 = uA[c] * (1.0 - math.exp(-T1 / T))
            y[c] = uB[c] + (y1 - uB[c]) * math.exp(-(t - T1) / T)
    return -y["m"] - y["4"] - y["2"], -y["s"] + y["1"] + y["3"]


def schedule() -> list[float]:
    """Communication steps cycling through STEPS, cut to land on T1 and T_END."""
    steps, t, k = [], 0.0, 0
    for stop in (T1, T_END):
        while t < stop - 1e-12:
            h = min(STEPS[k % len(STEPS)], stop - t)
            steps.append(h)
            t += h
            k += 1
    return steps


def fmu_run(path, g: dict, tf: dict) -> tuple[np.ndarray, np.ndarray]:
    """Times and (τ_m, τ_s) at every communication point; inputs A up to T1, B from T1 on (set at the point,
    then read, then held over the step)."""
    start = {**g, **{f"Tf_{c}": v for c, v in tf.items()}, **A}
    fmu = FmuDriver(path, start)
    times, out = [], []
    for h in [*schedule(), None]:
        if fmu.t >= T1 - 1e-12:
            fmu.set(B)
        times.append(fmu.t)
        out.append(fmu.get(["tau_m", "tau_s"]))
        if h is not None:
            fmu.step(h)
    fmu.close()
    return np.array(times), np.array(out)


def expected(times, g: dict, tf: dict) -> np.ndarray:
    # the driver's time is a sum of steps: T1 is reached to rounding, snap it
    return np.array([closed_form(T1 if abs(t - T1) < 1e-12 else t, g, tf) for t in times])


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    out = tmp_path_factory.mktemp("four_channel_filters")
    comp = teleop_controller_component("four_channel")
    return {v: build_fmu(comp, v, out / f"fmi{v}" / f"{comp.model_identifier}.fmu") for v in (2, 3)}


def test_the_time_constants_are_parameters_with_default_zero(fmus):
    md = read_model_description(str(fmus[2]))
    starts = {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter"}
    assert {f"Tf_{c}": starts[f"Tf_{c}"] for c in CHANNELS} == {f"Tf_{c}": 0.0 for c in CHANNELS}
    assert all(TF[c] > 0.0 for c in CHANNELS) and len(set(TF.values())) == len(CHANNELS)
    g = scenario_gains()
    assert all(g[f"Tf_{c}"] == 0.0 for c in CHANNELS)  # scenario (f) runs unfiltered; the test sets them
    # both branches of the exact update are taken: a = 1 − e^{−h/T} ≤ ½ and > ½
    a = {-math.expm1(-h / T) <= 0.5 for h in schedule() for T in TF.values()}
    assert a == {True, False}


@pytest.mark.parametrize("version", [2, 3])
def test_all_six_filters_follow_the_first_order_closed_form(fmus, version):
    g = {k: v for k, v in scenario_gains().items() if not k.startswith("Tf_")}
    times, got = fmu_run(fmus[version], g, TF)
    want = expected(times, g, TF)
    assert times[-1] == pytest.approx(T_END) and np.any(np.abs(times - T1) < 1e-12)
    np.testing.assert_allclose(got, want, rtol=0.0, atol=ATOL)
    assert np.abs(want).max() > 10.0  # the torques are not small


@pytest.mark.parametrize("channel", CHANNELS)
def test_each_time_constant_matters(fmus, channel):
    """Tf_c back at 0 alone: the closed form moves by ≫ the tolerance, the FMU follows it; and Tf_c swapped with
    the time constant of another channel of the same torque also moves it (the FMU does not mix them up)."""
    g = {k: v for k, v in scenario_gains().items() if not k.startswith("Tf_")}
    times, _ = fmu_run(fmus[2], g, TF)
    base = expected(times, g, TF)
    off = {**TF, channel: 0.0}
    want = expected(times, g, off)
    # measured: the shift is 4.2 N (Tf_3) to 21.6 N (Tf_1), i.e. > 4e13 ATOL
    assert np.abs(want - base).max() > 1.0
    _, got = fmu_run(fmus[2], g, off)
    np.testing.assert_allclose(got, want, rtol=0.0, atol=ATOL)
    same_output = {"m": "42", "4": "m2", "2": "m4", "s": "13", "1": "s3", "3": "s1"}[channel]
    for other in same_output:
        swapped = {**TF, channel: TF[other], other: TF[channel]}
        assert np.abs(expected(times, g, swapped) - base).max() > 1.0, other  # measured: 2.1 N at least
