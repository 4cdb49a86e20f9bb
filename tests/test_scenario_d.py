"""Scenario (d): communication delay T = 0.1 s each way.  Direct force reflection goes unstable (as the
python-control analysis of ``cosim.analysis`` predicts, growth rate and frequency included); the same bodies
and gains coupled through wave variables stay stable, the channel stays passive (the energy put into it is the
wave energy in transit, >= 0) and the position drift is the closed-form F T / b."""

from __future__ import annotations

import copy
import shutil
from pathlib import Path

import control as ct
import numpy as np
import pytest
import yaml
from conftest import ROOT

import cosim
from cosim.analysis import (
    delayed_characteristic_roots,
    direct_force_reflection_loop,
    impedance,
    wave_variable_loop,
)
from modelgen.fmu.build import build_fmu
from modelgen.fmu.channel import channel_component
from modelgen.fmu.teleop import (
    environment_component,
    human_operator_component,
    master_component,
    slave_component,
)
from modelgen.fmu.teleop_controllers import teleop_controller_component

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
SYSTEMS = ROOT / "examples" / "systems"
FORCE_REFLECTION = SYSTEMS / "teleop_d_force_reflection.yaml"
WAVE = SYSTEMS / "teleop_d_wave.yaml"


@pytest.fixture(scope="module")
def fmus(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("fmus_d")
    comps = [
        human_operator_component("step"),
        master_component(),
        slave_component(),
        environment_component("constant"),
        teleop_controller_component("four_channel"),
        teleop_controller_component("wave_slave_pd"),
        channel_component(),
        channel_component(wave=True),
        channel_component(wave=True, delay_min_positive=True),
    ]
    for comp in comps:
        build_fmu(comp, 2, out / f"{comp.model_identifier}.fmu")
    return out


def _doc(path: Path) -> dict:
    return yaml.safe_load(path.read_text())


def _run(fmus: Path, tmp_path: Path, doc: dict, params: dict | None = None, **top) -> cosim.Result:
    """Run a copy of ``doc`` with its FMUs taken from ``fmus``, component parameters and top-level keys
    (step, stop_time, algorithm, ...) overridden."""
    doc = copy.deepcopy(doc)
    for spec in doc["components"].values():
        spec["fmu"] = str(fmus / Path(spec["fmu"]).name)
    for comp, values in (params or {}).items():
        doc["components"][comp].setdefault("parameters", {}).update(values)
    doc.update(top)
    path = tmp_path / f"{doc['name']}_{len(list(tmp_path.iterdir()))}.yaml"
    path.write_text(yaml.safe_dump(doc))
    return cosim.run(cosim.load_system(path))


def _p(doc: dict, comp: str) -> dict:
    return doc["components"][comp]["parameters"]


def _bodies(doc: dict) -> dict:
    """Impedances (on velocities) and the operator force of a scenario-(d) system file."""
    op, m, s, e = (_p(doc, c) for c in ("operator", "master", "slave", "environment"))
    return {
        "Zh": impedance(op["M_h"], op["B_h"], op["K_h"]),
        "Zm": impedance(m["M_m"], m["B_m"], m["K_m"]),
        "Zs": impedance(s["M_s"], s["B_s"], s["K_s"]),
        "Ze": impedance(e["M0"], e["B0"], e["K0"]),
        "F": op["amplitude"],
        "K_h": op["K_h"],
        "K_e": e["K0"],
        "M_h": op["M_h"],
        "M_m": m["M_m"],
        "M_s": s["M_s"],
    }


def _pd(doc: dict) -> tuple[float, float]:
    """(Kd, Kp) of the force-reflection slave controller tau_s = Kd (v_m(t-T) - v_s) + Kp (x_m(t-T) - x_s)."""
    g = _p(doc, "tracker")
    assert (g["C1_v"], g["C1_x"]) == (g["Kv_s"], g["Kx_s"])  # C_1 = C_s: tracking of the delayed master
    return g["Kv_s"], g["Kx_s"]


def _peaks(t: np.ndarray, y: np.ndarray, t0: float, t1: float) -> tuple[float, float]:
    """Growth rate (1/s) and angular frequency (rad/s) of the dominant oscillation of y on [t0, t1]: maxima
    refined by a parabola through three samples, log of their heights fitted by a line, frequency from their
    mean spacing."""
    m = (t >= t0) & (t <= t1)
    tt, yy = t[m], y[m]
    h = tt[1] - tt[0]
    k = np.where((yy[1:-1] > yy[:-2]) & (yy[1:-1] >= yy[2:]) & (yy[1:-1] > 0))[0] + 1
    y0, y1, y2 = yy[k - 1], yy[k], yy[k + 1]
    off = 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2)
    tp, vp = tt[k] + off * h, y1 - 0.25 * (y0 - y2) * off
    assert len(tp) >= 4, "too few oscillation peaks to fit"
    return float(np.polyfit(tp, np.log(vp), 1)[0]), float(2 * np.pi / np.mean(np.diff(tp)))


def _left_sum(t: np.ndarray, p: np.ndarray) -> np.ndarray:
    """∫_0^t p with p held over each communication step (what the ZOH-coupled FMUs see)."""
    return np.concatenate([[0.0], np.cumsum(p[:-1] * np.diff(t))])


def _stored_energy(r: cosim.Result, d: dict, slave_spring: float, x_spring: np.ndarray) -> np.ndarray:
    """Kinetic + potential energy of operator, master, slave, wall and the slave coupling spring."""
    vm, xm, vs, xs = r["master.v_m"], r["master.x_m"], r["slave.v_s"], r["slave.x_s"]
    return (
        0.5 * (d["M_m"] + d["M_h"]) * vm**2
        + 0.5 * d["K_h"] * xm**2
        + 0.5 * d["M_s"] * vs**2
        + 0.5 * d["K_e"] * xs**2
        + 0.5 * slave_spring * x_spring**2
    )


# ---------------------------------------------------------------------------------------------------------------
# the analysis functions used below, against closed forms


def test_delayed_roots_and_wave_loop_closed_forms():
    from scipy.special import lambertw

    # s + K e^{-sT} = 0  <=>  sT e^{sT} = -KT: s = W_0(-KT)/T is the rightmost root (principal branch)
    for K, T in ((2.0, 0.3), (10.0, 0.5), (1.0, 0.1)):
        root = delayed_characteristic_roots(ct.tf([K], [1.0, 0.0]), T)[0]
        assert root == pytest.approx(complex(lambertw(-K * T, 0)) / T, rel=1e-9)
    # two damper terminations B_m, B_s: 1 = Gamma_m Gamma_s e^{-2sT}, s = ln(Gamma_m Gamma_s)/(2T) + j pi k / T
    b, Bm, Bs, T = 3.0, 1.0, 7.0, 0.2
    w = wave_variable_loop(ct.tf([Bm], [1.0]), ct.tf([Bs], [1.0]), b)
    gm, gs = (b - Bm) / (b + Bm), (b - Bs) / (b + Bs)
    assert complex(w["Gamma_m"](1j)) == pytest.approx(gm) and complex(w["Gamma_s"](1j)) == pytest.approx(gs)
    roots = delayed_characteristic_roots(w["loop"], 2 * T)
    assert len(roots) >= 6
    assert np.allclose(roots.real, np.log(abs(gm * gs)) / (2 * T), rtol=1e-9)
    assert np.allclose(np.cos(2 * T * roots.imag), -1.0, atol=1e-9)  # Gamma_m Gamma_s < 0: odd multiples of pi/2T
    # T = 0: Z_master + Z_slave = 0 whatever b (the direct connection)
    Zm, Zs = impedance(1.3, 12.0, 100.0), impedance(2.0, 25.0, 1000.0)
    direct = np.sort_complex(np.roots([3.3, 37.0, 1100.0]))
    for b in (1.0, 50.0):
        r0 = delayed_characteristic_roots(wave_variable_loop(Zm, Zs, b)["loop"], 0.0)
        r0 = np.sort_complex(r0[np.abs(r0) > 1e-9])  # without the removable common factor s
        assert np.allclose(r0, direct, rtol=1e-9)


# ---------------------------------------------------------------------------------------------------------------
# (i) direct force reflection


def _force_reflection_analysis(doc: dict) -> dict:
    d = _bodies(doc)
    Kd, Kp = _pd(doc)
    Kf = _p(doc, "feedback")["C2"]
    return direct_force_reflection_loop(d["Zm"], d["Zs"], d["Zh"], d["Ze"], Kf, impedance(0.0, Kd, Kp))


def test_force_reflection_is_unstable_at_T_as_predicted(fmus, tmp_path):
    doc = _doc(FORCE_REFLECTION)
    T = _p(doc, "channel")["delay"]
    assert T == 0.1
    a = _force_reflection_analysis(doc)
    L = a["loop"]
    assert a["stable"](0.0) and not a["stable"](T)
    assert a["delay_margin"] < 0.2 * T  # one-way margin 11.7 ms: T = 0.1 s is far beyond it
    dominant = delayed_characteristic_roots(L, 2 * T)[0]  # exact root of 1 + L e^{-2sT}: 3.98 + 10.11j

    r = _run(fmus, tmp_path, doc)
    t = r.time
    for name in ("master.x_m", "environment.F_e"):
        sigma, omega = _peaks(t, r[name], 2.0, 5.0)  # measured: 3.988 1/s, 10.108 rad/s (h = 1 ms)
        assert sigma == pytest.approx(dominant.real, rel=0.03)
        assert omega == pytest.approx(dominant.imag, rel=0.03)
    # the delayed loop generates energy: stored energy >> work done by the operator's force
    d = _bodies(doc)
    _, Kp = _pd(doc)
    x_slave_coupling = r["channel.fwd_out[1]"] - r["slave.x_s"]
    H = _stored_energy(r, d, Kp, x_slave_coupling)
    W = _left_sum(t, r["operator.F_h_star"] * r["master.v_m"])
    assert H[-1] > 1e6 * abs(W[-1])

    # the same file with the delay set to 0: stable, settles at the closed-form static balance
    #   F = K_h x_m + K_f F_e,  F_e = K_e x_s = K_p (x_m - x_s)
    r0 = _run(fmus, tmp_path, doc, {"channel": {"delay": 0.0}})
    assert delayed_characteristic_roots(L, 0.0)[0].real < 0
    Kf = _p(doc, "feedback")["C2"]
    Fe = d["F"] / (Kf + d["K_h"] * (1 / d["K_e"] + 1 / Kp))
    late = r0.time >= 4.0
    assert np.abs(r0["environment.F_e"][late] - Fe).max() < 1e-6 * Fe
    assert np.abs(r0["master.x_m"][late] - Fe * (1 / d["K_e"] + 1 / Kp)).max() < 1e-9
    # and the force reflection error at T = 0.1 is many orders of magnitude worse than at T = 0
    assert np.abs(r["environment.F_e"][late] - Fe).max() > 1e6 * np.abs(r0["environment.F_e"][late] - Fe).max()


def test_force_reflection_delay_margin_and_crossover(fmus, tmp_path):
    """Just below / above the predicted delay margin (11.74 ms one-way): decaying / growing oscillation at the
    gain-crossover frequency of L; the growth rate converges to the exact root at first order in the step."""
    doc = _doc(FORCE_REFLECTION)
    a = _force_reflection_analysis(doc)
    margin, L = a["delay_margin"], a["loop"]
    _gm, _pm, _sm, _wpc, wgc, _wms = ct.stability_margins(L, returnall=True)
    (wc,) = np.atleast_1d(wgc)  # one crossover: 25.39 rad/s
    below, above = 0.011, 0.012  # multiples of the 1 ms step around the margin
    assert below < margin < above
    growth = {}
    for T in (below, above):
        r = _run(fmus, tmp_path, doc, {"channel": {"delay": T}})
        sigma, omega = _peaks(r.time, r["environment.F_e"] - r["environment.F_e"][-2000:].mean(), 1.0, 5.0)
        growth[T] = sigma
        assert omega == pytest.approx(wc, rel=0.03)  # measured 25.69 and 25.33 rad/s
    assert growth[below] < 0 < growth[above]  # measured -0.152 and +0.217 1/s
    # first order in h: Richardson 2 sigma(h/2) - sigma(h) against the exact root (0.0956 1/s)
    r = _run(fmus, tmp_path, doc, {"channel": {"delay": above, "min_step": 5e-4}}, step=5e-4)
    half, _ = _peaks(r.time, r["environment.F_e"] - r["environment.F_e"][-4000:].mean(), 1.0, 5.0)
    exact = delayed_characteristic_roots(L, 2 * above)[0].real
    assert abs(half - exact) < abs(growth[above] - exact)
    assert 2 * half - growth[above] == pytest.approx(exact, abs=0.01)


# ---------------------------------------------------------------------------------------------------------------
# (ii) wave variables


def _wave_design(doc: dict, fr_doc: dict) -> dict:
    """b, T and the PD gains of the wave system; checks that its slave controller is the wave-side PD FMU with the
    PD gains of the force-reflection system and the channel's wave impedance.  Also returns the discrete extra
    compliance δ = (1/φ − 1)/Kp of the sampled system, φ = (1 − e^{−ch})/(ch), c = Kp/(b + Kd): the FMU integrates
    x_c exactly with u_s, v_s held, so x_c = φ Σ h (v_sd − v_s) over the sampled v_sd that the channel holds —
    at rest the sampled loop has the compliance 1/Kp + δ instead of 1/Kp (δ ≈ h/(2(b + Kd)) → 0 with h)."""
    Kd, Kp = _pd(fr_doc)
    ch, g = _p(doc, "channel"), _p(doc, "tracker")
    assert Path(doc["components"]["tracker"]["fmu"]).name == "teleop_wave_slave_pd.fmu"
    assert Path(doc["components"]["channel"]["fmu"]).name == "channel_wave_strict.fmu"
    b, T = ch["b"], ch["delay"]
    assert g["b"] == b and (g["Kd"], g["Kp"]) == (Kd, Kp) and g["x_c0"] == 0.0
    h = doc["step"]
    z = Kp / (b + Kd) * h
    phi = -np.expm1(-z) / z
    return {"b": b, "T": T, "Kd": Kd, "Kp": Kp, "r": np.sqrt(2 * b), "h": h, "phi": phi, "delta": (1 / phi - 1) / Kp}


def test_wave_variables_stable_passive_with_closed_form_drift(fmus, tmp_path):
    doc, fr = _doc(WAVE), _doc(FORCE_REFLECTION)
    w = _wave_design(doc, fr)
    d = _bodies(doc)
    assert _bodies(fr).keys() == d.keys() and all(
        _p(doc, c) == _p(fr, c) for c in ("operator", "master", "slave", "environment")
    )  # the same bodies as the force-reflection system
    b, T, Kd, Kp, h = w["b"], w["T"], w["Kd"], w["Kp"], w["h"]
    assert T == 0.1 and "coupler" not in doc["components"]

    # analysis: passive terminations (|Gamma| <= 1), all roots but the neutral s = 0 in Re s < 0
    Zc = ct.tf([Kd], [1.0]) + ct.tf([Kp], [1.0, 0.0])  # the PD Kd + Kp/s on v_sd - v_s
    Z_slave = 1 / (1 / Zc + 1 / (d["Zs"] + d["Ze"]))
    loop = wave_variable_loop(d["Zm"] + d["Zh"], Z_slave, b)
    freqs = np.logspace(-3, 5, 2000)
    for G in (loop["Gamma_m"], loop["Gamma_s"]):
        assert max(abs(complex(G(1j * x))) for x in freqs) <= 1 + 1e-12
    roots = delayed_characteristic_roots(loop["loop"], 2 * T)
    assert abs(roots[0]) < 1e-9  # neutral: the drift mode
    dominant = roots[1]  # -2.285 + 7.602j
    assert dominant.real < -1.0

    r = _run(fmus, tmp_path, doc)
    t = r.time
    assert t[1] - t[0] == h
    vm, xm, xs, vs = r["master.v_m"], r["master.x_m"], r["slave.x_s"], r["slave.v_s"]
    xc, Fs, tau = r["tracker.x_c"], r["tracker.F_s"], r["tracker.tau_s"]
    Fmd, vsd = r["channel.F_md[1]"], r["channel.v_sd[1]"]
    # the decoder and the PD law are solved consistently: the channel's own v_sd (from the F_s fed back) equals the
    # controller's, and F_s is the PD law evaluated with it (measured 0 and 2.7e-15 N)
    assert np.array_equal(tau, Fs)
    assert np.abs(vsd - r["tracker.v_sd"]).max() < 1e-12 * np.abs(vsd).max()
    assert np.abs(Fs - (Kd * (vsd - vs) + Kp * xc)).max() < 1e-9
    # x_c integrated exactly with u_s, v_s held: x_c = φ Σ h (v_sd − v_s) over the sampled values (4e-17 m)
    assert np.abs(xc - w["phi"] * _left_sum(t, vsd - vs)).max() < 1e-12 * np.abs(xc).max()
    assert np.abs(r["tracker.x_sd"] - (xs + xc)).max() == 0.0
    # bounded, and the transient decays like the dominant root (measured -2.279 1/s, 7.570 rad/s)
    assert np.abs(xm).max() < 0.03 and np.abs(r["environment.F_e"]).max() < 1.1 * d["F"]
    sigma, omega = _peaks(t, xm - xm[-1], 0.3, 5.0)
    assert sigma == pytest.approx(dominant.real, rel=0.01) and omega == pytest.approx(dominant.imag, rel=0.01)
    assert np.ptp(xm[t >= 8.0]) < 1e-9
    # passivity of the channel: energy put in (sampled power, held over each step) >= 0 at all times, and it is
    # the wave energy in transit, 1/2 sum over the last T of (u_m^2 + w_s^2) h (second computation)
    E = _left_sum(t, vm * Fmd - vsd * Fs)
    N = round(T / h)
    q = np.concatenate([[0.0], np.cumsum(0.5 * (r["channel.u_m[1]"] ** 2 + r["channel.w_s[1]"] ** 2))]) * h
    transit = q[np.arange(len(t))] - q[np.maximum(np.arange(len(t)) - N, 0)]
    assert E.min() >= -1e-12 and np.abs(E - transit).max() < 1e-12 and E.max() > 1e-2
    # the closed loop is passive: stored energy (bodies, wall, PD spring, channel) <= operator's work
    H = _stored_energy(r, d, Kp, xc) + E
    W = _left_sum(t, r["operator.F_h_star"] * vm)
    assert (W - H).min() > -1e-3 * W.max()  # measured -3.6e-5 J of 0.113 J (discretization, -1.3e-5 at h/2)
    # position drift, closed form: integrating the wave relations from rest, at rest again
    # x_m - x_sd = F T / b, the channel acts as a compliance T/b in series, so the static force is
    # F = F*/(1 + K_h (1/K_e + 1/Kp + T/b)) (T = 0: the direct connection's F*/(1 + K_h (1/K_e + 1/Kp))).
    # Sampled: the channel's invariant is Σ h (v_m - v_sd) = F T/b over the held samples, and x_c = φ Σ h (v_sd -
    # v_s), so the PD spring acts as 1/Kp + δ: F_h = F*/(1 + K_h (1/K_e + 1/Kp + δ + T/b)) exactly (1e-10), and
    # x_m - x_sd = F (T/b + δ); δ = 5.0e-6 m/N at h = 1 ms moves F by -3.3e-4 relative, the drift by +0.22 %
    F = d["F"] / (1 + d["K_h"] * (1 / d["K_e"] + 1 / Kp + T / b))
    Fh = d["F"] / (1 + d["K_h"] * (1 / d["K_e"] + 1 / Kp + w["delta"] + T / b))
    assert w["delta"] == pytest.approx(h / (2 * (b + Kd)), rel=1e-3)
    x_sd = xs + xc
    assert r["environment.F_e"][-1] == pytest.approx(Fh, rel=1e-8)
    assert r["operator.F_h"][-1] == pytest.approx(Fh, rel=1e-8)  # static force transparency
    assert xm[-1] - x_sd[-1] == pytest.approx(Fh * (T / b + w["delta"]), rel=1e-6)  # drift 6.68 mm
    assert Fh == pytest.approx(F, rel=5e-4) and Fh * (T / b + w["delta"]) == pytest.approx(F * T / b, rel=3e-3)
    # what stays in the channel at rest is the energy of that compliance, F^2 T / (2b) (0.0111 J)
    assert E[-1] == pytest.approx(Fh**2 * T / (2 * b), rel=1e-6)


def test_wave_at_zero_delay_is_the_direct_connection(fmus, tmp_path):
    """T = 0 (the channel variant that allows it; the loop F_s -> u_s -> F_s through the channel's zero-delay
    algebra, solved by the master's Newton iteration): the channel is transparent at every communication point,
    v_sd = v_m and F_md = F_s, so the slave controller's law is the PD on the master's velocity
    F_s = Kd (v_m - v_s) + Kp x_c — the direct connection — and the rest state is its static balance."""
    doc, fr = _doc(WAVE), _doc(FORCE_REFLECTION)
    # the shipped file reads the received wave u_s without iterating: valid only for T >= the step, which its
    # strict channel variant enforces
    with pytest.raises(cosim.CosimError, match="initialisation failed"):
        _run(fmus, tmp_path, doc, {"channel": {"delay": 0.0}}, stop_time=0.01)
    w = _wave_design(doc, fr)
    Kd, Kp = w["Kd"], w["Kp"]
    wave = copy.deepcopy(doc)
    wave["components"]["channel"]["fmu"] = "channel_wave.fmu"  # the variant that allows delay 0
    with pytest.raises(cosim.CosimError, match="algebraic loop"):  # u_s now depends on F_s: refused unless iterated
        _run(fmus, tmp_path, wave, {"channel": {"delay": 0.0}}, stop_time=0.01)
    r = _run(
        fmus,
        tmp_path,
        wave,
        {"channel": {"delay": 0.0}},
        stop_time=4.0,
        loop_iterations=20,
        loop_tolerance=1e-13,
    )
    vm, vs, xc, Fs = r["master.v_m"], r["slave.v_s"], r["tracker.x_c"], r["tracker.F_s"]
    vscale, Fscale = np.abs(vm).max(), np.abs(Fs).max()
    assert vscale > 1e-2 and Fscale > 1.0
    assert np.abs(r["channel.v_sd[1]"] - vm).max() < 1e-12 * vscale
    assert np.abs(r["tracker.v_sd"] - vm).max() < 1e-12 * vscale
    assert np.abs(r["channel.F_md[1]"] - Fs).max() < 1e-12 * Fscale
    assert np.abs(Fs - (Kd * (vm - vs) + Kp * xc)).max() < 1e-12 * Fscale
    assert np.abs(xc - w["phi"] * _left_sum(r.time, vm - vs)).max() < 1e-12 * np.abs(xc).max()
    # at rest: F = F*/(1 + K_h (1/K_e + 1/Kp)) with the sampled PD compliance 1/Kp + δ (see _wave_design)
    d = _bodies(doc)
    late = r.time >= 3.0
    F = d["F"] / (1 + d["K_h"] * (1 / d["K_e"] + 1 / Kp))
    Fh = d["F"] / (1 + d["K_h"] * (1 / d["K_e"] + 1 / Kp + w["delta"]))
    assert np.abs(r["environment.F_e"][late] - Fh).max() < 1e-8 * Fh
    assert np.abs(r["operator.F_h"][late] - Fh).max() < 1e-8 * Fh
    assert Fh == pytest.approx(F, rel=1e-3)
