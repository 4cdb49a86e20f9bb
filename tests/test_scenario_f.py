"""Scenario (f): Lawrence's transparent four-channel teleoperator (Eqs. 58–59, ERRATA sign of 59, Eq. 68), no
delay, the acceleration loops solved by the master — the claim (transparency, Definition 1).

Each claim is checked against numbers computed independently of the FMUs:

- the shipped gains are Lawrence's for the shipped bodies, and python-control's hybrid matrix of them is
  H = [[0, −1], [1, 0]] (``cosim.analysis``; cross-checked against the direct 2×2 solve of
  ``modelgen.teleop_laws.hybrid_matrix``, also with first-order channels);
- co-simulated: F_h = F_e and v_s = v_m up to the sampling error, which halves with the step; the fitted
  steady-state ratio F_h/v_m at the operator frequency is Z_e(jω);
- with non-transparent gains (C_4 = 0, C_2 = 0) and with force-sensor filters C_2 = C_3 = 1/(1 + T s), the
  fitted F_h/v_m is the transmitted impedance Z_t(jω) = (H11 − H12 Z_e)/(H21 − H22 Z_e) of the analysis, and
  the filtered design loses transparency increasingly with frequency, as predicted;
- the co-simulation converges to the composed equations (SciPy's solve_ivp of the monolithic model, the
  accelerations solved at every evaluation) at first order in the communication step.
"""

from __future__ import annotations

import copy
import shutil
from pathlib import Path

import control as ct
import numpy as np
import pytest
import yaml
from conftest import ROOT
from reference import teleop_laws as tl
from scipy.integrate import solve_ivp

import cosim
from cosim import analysis as an
from modelgen.fmu.build import build_fmu
from modelgen.fmu.teleop import (
    environment_component,
    human_operator_component,
    master_component,
    slave_component,
)
from modelgen.fmu.teleop_controllers import teleop_controller_component

SYSTEM = ROOT / "examples" / "systems" / "teleop_f_lawrence.yaml"
DOC = yaml.safe_load(SYSTEM.read_text())
FILTERED = {"Tf_2": 0.01, "Tf_3": 0.01}  # force-sensor filters on C_2 (F_e) and C_3 (F_h), 10 ms
NO_C4 = {"C4_a": 0.0, "C4_v": 0.0, "C4_x": 0.0}

needs_gcc = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")


@pytest.fixture(scope="module")
def fmus(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("fmus_f")
    comps = [
        human_operator_component("sine"),
        master_component(feedthrough=True),
        slave_component(feedthrough=True),
        environment_component("constant"),
        teleop_controller_component("four_channel"),
    ]
    for comp in comps:
        build_fmu(comp, 2, out / f"{comp.model_identifier}.fmu")
    return out


def _params(doc: dict, comp: str) -> dict:
    return doc["components"][comp]["parameters"]


def _override(doc: dict, params: dict | None) -> dict:
    doc = copy.deepcopy(doc)
    for comp, values in (params or {}).items():
        doc["components"][comp].setdefault("parameters", {}).update(values)
    return doc


def _run(fmus: Path, tmp_path: Path, params: dict | None = None, **top) -> cosim.Result:
    """The shipped system with its FMUs from ``fmus``, parameters and top-level keys overridden."""
    doc = _override(DOC, params)
    for spec in doc["components"].values():
        spec["fmu"] = str(fmus / Path(spec["fmu"]).name)
    doc.update(top)
    path = tmp_path / f"f_{len(list(tmp_path.iterdir()))}.yaml"
    path.write_text(yaml.safe_dump(doc))
    return cosim.run(cosim.load_system(path))


# ---------------------------------------------------------------------------------------------------------------
# the linear analysis (python-control), from the YAML's parameters


def _impedances(doc: dict):
    m, s, e = _params(doc, "master"), _params(doc, "slave"), _params(doc, "environment")
    return (
        an.impedance(m["M_m"], m["B_m"], m["K_m"]),
        an.impedance(s["M_s"], s["B_s"], s["K_s"]),
        an.impedance(e["M0"], e["B0"], e["K0"]),
    )


def _channels(g: dict) -> dict:
    """C_m, C_s, C_1 … C_4 of the controller parameters ``g`` as transfer functions, first-order filters included."""

    def law(a: float, v: float, x: float, c: str) -> ct.TransferFunction:
        T = g.get(f"Tf_{c}", 0.0)
        op = an.impedance(a, v, x) if (a, x) != (0.0, 0.0) else ct.tf([v], [1.0])
        return op * ct.tf([1.0], [T, 1.0]) if T > 0.0 else op

    return {
        "Cm": law(0.0, g["Kv_m"], g["Kx_m"], "m"),
        "Cs": law(0.0, g["Kv_s"], g["Kx_s"], "s"),
        "C1": law(g["C1_a"], g["C1_v"], g["C1_x"], "1"),
        "C2": law(0.0, g["C2"], 0.0, "2"),
        "C3": law(0.0, g["C3"], 0.0, "3"),
        "C4": law(g["C4_a"], g["C4_v"], g["C4_x"], "4"),
    }


def _hybrid(doc: dict):
    Zm, Zs, _Ze = _impedances(doc)
    c = _channels(_params(doc, "controller"))
    return an.hybrid_matrix(Zm, Zs, c["Cm"], c["Cs"], c["C1"], c["C2"], c["C3"], c["C4"])


def _Zt(doc: dict, w: float) -> complex:
    return complex(an.transmitted_impedance_response(_hybrid(doc), _impedances(doc)[2], [w])[0])


def _Ze(doc: dict, w: float) -> complex:
    return complex(_impedances(doc)[2](1j * w))


def _phasor(t: np.ndarray, y: np.ndarray, w: float, t0: float) -> complex:
    """Least-squares fit y ≈ a sin ωt + b cos ωt + c over t ≥ t0; returns the phasor a + jb (y = Im(P e^{jωt}))."""
    m = t >= t0 - 1e-12
    A = np.column_stack([np.sin(w * t[m]), np.cos(w * t[m]), np.ones(int(m.sum()))])
    coef, *_ = np.linalg.lstsq(A, y[m], rcond=None)
    return complex(coef[0], coef[1])


def _measured_impedance(r: cosim.Result, f: float, periods: int = 2) -> complex:
    """F_h / v_m at the operator frequency, fitted over the last ``periods`` periods (the steady state)."""
    t, w = np.asarray(r.time), 2 * np.pi * f
    t0 = t[-1] - periods / f
    return _phasor(t, np.asarray(r["operator.F_h"]), w, t0) / _phasor(t, np.asarray(r["master.v_m"]), w, t0)


# ---------------------------------------------------------------------------------------------------------------
# the monolithic model: Eqs. (56)-(61) with the four-channel law, the accelerations solved at every evaluation


def composed(doc: dict):
    """(rhs(t, z), n): the composed equations, state z = [x_m, v_m, x_s, v_s, filter states…] of size n."""
    op, m, s, e, g = (_params(doc, c) for c in ("operator", "master", "slave", "environment", "controller"))
    T = {c: g.get(f"Tf_{c}", 0.0) for c in tl.FOUR_CHANNELS}
    filt = [c for c in tl.FOUR_CHANNELS if T[c] > 0.0]

    def residual(acc, z, fstar):
        (am, as_), (xm, vm, xs, vs) = acc, z[:4]
        Fh = fstar - op["M_h"] * am - op["B_h"] * vm - op["K_h"] * xm  # Eq. (60)
        Fe = e["M0"] * as_ + e["B0"] * vs + e["K0"] * (xs - e["x_wall"])  # Eq. (61)
        u = {
            "m": g["Kv_m"] * vm + g["Kx_m"] * xm,
            "s": g["Kv_s"] * vs + g["Kx_s"] * xs,
            "1": g["C1_a"] * am + g["C1_v"] * vm + g["C1_x"] * xm,
            "2": g["C2"] * Fe,
            "3": g["C3"] * Fh,
            "4": g["C4_a"] * as_ + g["C4_v"] * vs + g["C4_x"] * xs,
        }
        y = dict(zip(filt, z[4:]))
        c = {k: y.get(k, u[k]) for k in tl.FOUR_CHANNELS}
        tau_m, tau_s = -c["m"] - c["4"] - c["2"], -c["s"] + c["1"] + c["3"]  # Eqs. (58), (59) ERRATA
        r = np.array(
            [
                m["M_m"] * am + m["B_m"] * vm + m["K_m"] * xm - tau_m - Fh,  # Eq. (56)
                s["M_s"] * as_ + s["B_s"] * vs + s["K_s"] * xs - tau_s + Fe,  # Eq. (57)
            ]
        )
        return r, u

    def rhs(t, z):
        fstar = op["amplitude"] * np.sin(2 * np.pi * op["frequency"] * t)
        r0, _ = residual((0.0, 0.0), z, fstar)  # the residual is affine in (a_m, a_s)
        J = np.column_stack([residual((1.0, 0.0), z, fstar)[0] - r0, residual((0.0, 1.0), z, fstar)[0] - r0])
        acc = np.linalg.solve(J, -r0)
        _, u = residual(acc, z, fstar)
        return np.array([z[1], acc[0], z[3], acc[1], *((u[c] - yc) / T[c] for c, yc in zip(filt, z[4:]))])

    return rhs, 4 + len(filt)


def monolithic(doc: dict, times: np.ndarray) -> np.ndarray:
    """[x_m, v_m, x_s, v_s] at ``times`` from solve_ivp of the composed equations (filters as states, at rest)."""
    rhs, n = composed(doc)
    sol = solve_ivp(rhs, (0.0, float(times[-1])), np.zeros(n), method="DOP853", rtol=1e-11, atol=1e-13, t_eval=times)
    assert sol.success
    return sol.y[:4]


# ---------------------------------------------------------------------------------------------------------------
# tests


def test_shipped_gains_are_lawrence_transparent():
    """The YAML's channels are Lawrence's for the YAML's bodies; python-control's H is [[0, −1], [1, 0]]."""
    m, s, g = _params(DOC, "master"), _params(DOC, "slave"), _params(DOC, "controller")
    want = tl.lawrence_transparent_gains(
        m["M_m"], m["B_m"], m["K_m"], s["M_s"], s["B_s"], s["K_s"], g["Kv_m"], g["Kx_m"], g["Kv_s"], g["Kx_s"]
    )
    assert {k: g[k] for k in want} == want
    assert all(g[f"Tf_{c}"] == 0.0 for c in tl.FOUR_CHANNELS)
    # the same channels from cosim.analysis.lawrence_transparent
    Zm, Zs, Ze = _impedances(DOC)
    c = _channels(g)
    C1, C2, C3, C4 = an.lawrence_transparent(Zm, Zs, c["Cm"], c["Cs"])
    freqs = [0.1, 1.0, 2 * np.pi, 30.0, 300.0]
    for mine, theirs in ((c["C1"], C1), (c["C2"], C2), (c["C3"], C3), (c["C4"], C4)):
        for w in freqs:
            assert abs(complex(mine(1j * w)) - complex(theirs(1j * w))) < 1e-9 * (1 + abs(complex(theirs(1j * w))))
    H = _hybrid(DOC)
    for w in freqs:
        Hw = np.array([[complex(h(1j * w)) for h in row] for row in H])
        np.testing.assert_allclose(Hw, [[0.0, -1.0], [1.0, 0.0]], atol=1e-9)
    assert an.is_transparent(H, Ze, freqs)
    # the closed loop (header): the error mode Z_m + C_m + Z_s + C_s = 0 (e = x_m - x_s: 3 s² + 77 s + 600) and
    # the operator on the environment, Z_h + Z_e = 0 (0.8 s² + 30 s + 1100); the composed equations' poles
    rhs, n = composed(DOC)
    A = np.column_stack([rhs(0.0, np.eye(n)[j]) for j in range(n)])  # linear, F*(0) = 0
    op, e = _params(DOC, "operator"), _params(DOC, "environment")
    want = np.concatenate(
        [
            np.roots([m["M_m"] + s["M_s"], m["B_m"] + g["Kv_m"] + s["B_s"] + g["Kv_s"], g["Kx_m"] + g["Kx_s"]]),
            np.roots([op["M_h"] + e["M0"], op["B_h"] + e["B0"], op["K_h"] + e["K0"]]),
        ]
    )
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(A)), np.sort_complex(want), rtol=1e-9)
    np.testing.assert_allclose(
        np.sort_complex(want), [-18.75 - 31.99j, -18.75 + 31.99j, -12.83 - 5.94j, -12.83 + 5.94j], atol=6e-3
    )
    assert not an.is_transparent(_hybrid(_override(DOC, {"controller": NO_C4})), Ze, freqs)
    assert not an.is_transparent(_hybrid(_override(DOC, {"controller": FILTERED})), Ze, freqs)


@pytest.mark.parametrize("w", [0.3, 2 * np.pi, 40.0])
def test_analysis_hybrid_matrix_with_first_order_channels_matches_the_direct_solve(w):
    """python-control's symbolic H (filters as transfer functions) equals the 2×2 solve of Eqs. (56–59) at s = jω
    (modelgen.teleop_laws.hybrid_matrix with first_order_channel), filtered and unfiltered."""
    s = 1j * w
    gains = {**_params(DOC, "controller"), "Tf_m": 0.003, "Tf_1": 0.002, "Tf_2": 0.01, "Tf_3": 0.02, "Tf_4": 0.001}
    for g in (_params(DOC, "controller"), gains):
        doc = _override(DOC, {"controller": g})
        Hct = np.array([[complex(h(s)) for h in row] for row in _hybrid(doc)])
        m, sl = _params(doc, "master"), _params(doc, "slave")
        Zm, Zs = m["M_m"] * s + m["B_m"], sl["M_s"] * s + sl["B_s"]

        def C(a, v, x, c, g=g):
            return tl.first_order_channel(s, a, v, x, g.get(f"Tf_{c}", 0.0))

        Hd = tl.hybrid_matrix(
            s,
            Zm,
            Zs,
            C(0, g["Kv_m"], g["Kx_m"], "m"),
            C(0, g["Kv_s"], g["Kx_s"], "s"),
            C(g["C1_a"], g["C1_v"], g["C1_x"], "1"),
            C(0, g["C2"], 0, "2"),
            C(0, g["C3"], 0, "3"),
            C(g["C4_a"], g["C4_v"], g["C4_x"], "4"),
        )
        np.testing.assert_allclose(Hct, Hd, rtol=1e-9, atol=1e-9)


@needs_gcc
def test_transparency_F_h_equals_F_e_and_v_s_equals_v_m(fmus, tmp_path):
    """The shipped run: F_h = F_e and v_s = v_m up to the sampling error (first order in h), and the fitted
    steady-state F_h/v_m is Z_e(jω) — what the operator feels is the environment."""
    f = _params(DOC, "operator")["frequency"]
    errs = []
    for h in (1e-3, 5e-4):
        r = _run(fmus, tmp_path, step=h)
        dF = float(np.abs(r["operator.F_h"] - r["environment.F_e"]).max())
        dv = float(np.abs(r["slave.v_s"] - r["master.v_m"]).max())
        errs.append((dF, dv))
        if h == 1e-3:
            Fmax, vmax = float(np.abs(r["environment.F_e"]).max()), float(np.abs(r["master.v_m"]).max())
            Z, Ze = _measured_impedance(r, f), _Ze(DOC, 2 * np.pi * f)
    # measured at 1 ms: 2.55e-5 N of max |F_e| 4.55 N; 3.28e-6 m/s of max |v_m| 0.0312 m/s; halved at 0.5 ms
    (dF1, dv1), (dF2, dv2) = errs
    assert Fmax > 4.0 and vmax > 0.025
    assert dF1 < 1e-5 * Fmax and dv1 < 2e-4 * vmax, errs
    assert 1.8 < dF1 / dF2 < 2.2 and 1.8 < dv1 / dv2 < 2.2, errs
    # measured: 19.986 - 156.015j against Z_e = 20 - 156.013j (9.1e-5 relative)
    assert abs(Z / Ze - 1.0) < 5e-4, (Z, Ze)


@needs_gcc
@pytest.mark.parametrize(
    "name,gains,err,loss",
    [
        ("C4 = 0", NO_C4, 1e-3, 0.3),  # measured: 2.2e-4 from Z_t; |Z_t/Z_e - 1| = 0.414
        ("C2 = 0", {"C2": 0.0}, 2e-3, 0.9),  # measured: 6.8e-4; |Z_t/Z_e - 1| = 0.933
    ],
)
def test_non_transparent_gains_transmit_the_predicted_impedance(fmus, tmp_path, name, gains, err, loss):
    """Without C_4 (or C_2) the design is not transparent: the fitted F_h/v_m at 1 Hz is python-control's
    Z_t(jω) ≠ Z_e(jω), and F_h − F_e, v_s − v_m are no longer small."""
    doc = _override(DOC, {"controller": gains})
    f = 1.0
    r = _run(fmus, tmp_path, {"controller": gains, "operator": {"frequency": f}}, stop_time=3.5)
    w = 2 * np.pi * f
    Z, Zt, Ze = _measured_impedance(r, f), _Zt(doc, w), _Ze(doc, w)
    assert abs(Z / Zt - 1.0) < err, (name, Z, Zt)
    assert abs(np.angle(Z / Zt, deg=True)) < 0.05, (name, Z, Zt)
    assert abs(Zt / Ze - 1.0) > loss, (name, Zt, Ze)
    # measured: max |F_h - F_e| 0.61 N / 8.6 N, max |v_s - v_m| 7.5e-3 / 0.098 m/s (transparent: 2.6e-5, 3.3e-6)
    assert np.abs(r["operator.F_h"] - r["environment.F_e"]).max() > 0.1
    assert np.abs(r["slave.v_s"] - r["master.v_m"]).max() > 1e-3


@needs_gcc
def test_force_sensor_filters_lose_transparency_at_high_frequency(fmus, tmp_path):
    """C_2 = C_3 = 1/(1 + 0.01 s): python-control's H (filters included) has H22 = −D(1 − C_3 C_2) ≠ 0, and Z_t
    departs from Z_e as the frequency rises; the co-simulation's fitted F_h/v_m follows Z_t at both
    frequencies, while the unfiltered design still transmits Z_e there."""
    doc = _override(DOC, {"controller": FILTERED})
    H = _hybrid(doc)
    assert abs(complex(H[1][1](2j * np.pi))) > 1e-3  # H22 ≠ 0 (transparent: 0)
    rows = []
    for f in (0.2, 2.0):
        w, stop = 2 * np.pi * f, 1.5 + 2.0 / f
        r = _run(fmus, tmp_path, {"controller": FILTERED, "operator": {"frequency": f}}, stop_time=stop)
        r0 = _run(fmus, tmp_path, {"operator": {"frequency": f}}, stop_time=stop)
        Z, Z0, Zt, Ze = _measured_impedance(r, f), _measured_impedance(r0, f), _Zt(doc, w), _Ze(doc, w)
        rows.append((f, abs(Zt / Ze - 1.0), abs(Z / Ze - 1.0), abs(Z / Zt - 1.0), abs(Z0 / Ze - 1.0)))
    # measured (f, predicted loss, measured loss, |Z/Z_t - 1|, unfiltered |Z/Z_e - 1|):
    #   0.2 Hz: 0.050, 0.052, 2.5e-3, 1.2e-6;   2 Hz: 0.231, 0.239, 1.3e-2, 6.4e-4
    (_, pred1, meas1, fit1, ref1), (_, pred2, meas2, fit2, ref2) = rows
    assert 0.04 < pred1 < 0.06 and 0.2 < pred2 < 0.26, rows  # the analysis: the loss grows with frequency
    assert fit1 < 5e-3 and fit2 < 2.5e-2, rows  # the co-simulation transmits Z_t (O(h) sampling error)
    assert abs(meas1 - pred1) < 0.2 * pred1 and abs(meas2 - pred2) < 0.1 * pred2, rows
    assert ref1 < 1e-4 and ref2 < 2e-3, rows  # without the filters: transparent at both frequencies


@needs_gcc
@pytest.mark.parametrize("variant", ["transparent", "filtered"])
def test_cosimulation_converges_to_the_monolithic_model_at_first_order(fmus, tmp_path, variant):
    """Max difference of x_m, v_m, x_s, v_s over [0, 1] s (on the 1 ms grid, relative to each signal's maximum)
    to solve_ivp of the composed equations: first order in the communication step."""
    params = {"controller": FILTERED} if variant == "filtered" else {}
    doc = _override(DOC, params)
    T = 1.0
    grid = np.linspace(0.0, T, 1001)
    ref = monolithic(doc, grid)
    errors = []
    for h in (1e-3, 5e-4, 2.5e-4):
        r = _run(fmus, tmp_path, params, step=h, stop_time=T)
        t = np.asarray(r.time)
        idx = np.searchsorted(t, grid - 1e-12)
        assert np.allclose(t[idx], grid, atol=1e-12)
        got = np.array([np.asarray(r[n])[idx] for n in ("master.x_m", "master.v_m", "slave.x_s", "slave.v_s")])
        errors.append(float((np.abs(got - ref).max(axis=1) / np.abs(ref).max(axis=1)).max()))
    orders = np.log2([errors[0] / errors[1], errors[1] / errors[2]])
    # measured: transparent 5.7e-3, 2.8e-3, 1.4e-3 (orders 1.02, 1.01); filtered 1.27e-2, 6.3e-3, 3.1e-3
    assert errors[-1] < 5e-3, errors
    assert all(0.85 < o < 1.2 for o in orders), (errors, orders)
