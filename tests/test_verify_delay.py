"""``cosim check``'s communication-delay groups (:mod:`cosim.verify.delay`) and the delay analyses they use
(:mod:`cosim.analysis.delayed_teleop`), against numbers computed independently: closed forms, the shipped system
files, the linear equations solved directly, and the co-simulation step by step."""

from __future__ import annotations

import dataclasses
import shutil

import numpy as np
import pytest
import yaml
from conftest import ROOT
from scipy.optimize import brentq

from cosim.analysis import delay_margin, hybrid_matrix, impedance, lawrence_transparent
from cosim.analysis.delayed_teleop import (
    SampledBlock,
    close_sampled_loop,
    delayed_four_channel_loop,
    delayed_hybrid_response,
    delayed_transmitted_impedance,
    realised_delay_steps,
    sampled_body,
    sampled_delay_line,
    sampled_frequency_response,
    sampled_root_near,
    sampled_roots,
    transparency_error,
)
from cosim.verify import delay
from cosim.verify.check import Context

needs_gcc = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc (the FMUs are compiled)")
SYSTEMS = ROOT / "examples" / "systems"


def _parameters(name: str) -> dict[str, dict]:
    doc = yaml.safe_load((SYSTEMS / name).read_text())
    return {c: spec.get("parameters", {}) for c, spec in doc["components"].items()}


# ---------------------------------------------------------------------------------------------------------------
# the groups, quick variants, against the check FMUs


@needs_gcc
def test_quick_variants_pass_and_draw_their_figures(check_fmus, tmp_path):
    ctx = Context(fmus=check_fmus, out=tmp_path, quick=True)
    names = []
    for group in delay.GROUPS:
        checks = group.run(ctx)
        failed = [c.line() for c in checks if not c.passed]
        assert not failed, failed
        names += [c.name for c in checks]
    for expected in (
        "delay.margin.T=0.8T*.verdict",
        "delay.margin.T=1.2T*.verdict",
        "delay.margin.T=1.2T*.rate",
        "delay.wave.T=0.1s.energy_min",
        "delay.wave.T=0.1s.plain_channel.verdict",
        "delay.four_channel.T=10ms.transparency@1Hz",
        "delay.four_channel.T=150ms.verdict",
    ):
        assert expected in names
    for figure in ("delay_margin_envelopes.png", "delay_wave_energy.png", "delay_four_channel_transparency.png"):
        assert (tmp_path / "figures" / figure).stat().st_size > 10_000
    assert {g.name: g.quick for g in delay.GROUPS} == {
        "delay.margin": True,
        "delay.wave": True,
        "delay.four_channel": False,
    }


# ---------------------------------------------------------------------------------------------------------------
# a violated condition must fail its check


@needs_gcc
def test_the_plain_channel_is_not_passive(check_fmus):
    """The energy put into the plain delay channel (same port convention as the wave channel: force on the master
    F_md = F_e(t - T) opposing v_m, velocity command v_sd = v_m(t - T), slave-side force F_s = F_e) goes negative:
    the passivity check built for the wave channel must fail on it."""
    ctx = Context(fmus=check_fmus)
    h, T = delay.H, 0.1
    components, connections = delay.force_reflection_system(T, h)
    r = delay.simulate(ctx, "plain", components, connections, h, 2.0)
    power = r["master.v_m"] * r["channel.bwd_out[1]"] - r["channel.fwd_out[2]"] * r["environment.F_e"]
    E = np.concatenate([[0.0], np.cumsum(power[:-1] * h)])
    assert E.min() < -1.0  # it generates energy (the wave channel at this delay holds at most 0.026 J)
    check = delay.passivity_check("plain.energy_min", "plain channel", E)
    assert not check.passed and check.measured == E.min()


@needs_gcc
def test_an_unquantized_delay_fails_the_sampled_prediction(check_fmus):
    """At 0.8 T* = 9.39 ms the channel realises 10 steps; the sampled model with 9 steps (the delay rounded the
    other way) predicts another rate, and its check fails, while the realised one passes."""
    ctx = Context(fmus=check_fmus)
    loop = delay.force_reflection_loop()
    T = 0.8 * delay_margin(loop) / 2
    o = delay.oscillation(ctx, "q", delay.force_reflection_system, loop, T, delay.H)
    assert o.steps == 10
    right = {c.name: c for c in delay.oscillation_checks("x", "x", o)}
    assert right["x.rate_sampled"].passed and right["x.frequency_sampled"].passed
    components, connections = delay.force_reflection_system(9 * delay.H, delay.H)
    wrong_model = delay.sampled_model((components, connections), delay.H)
    wrong = dataclasses.replace(o, sampled=sampled_root_near(wrong_model, delay.H, o.continuous))
    assert abs(wrong.sampled.real - o.sampled.real) > 0.1
    checks = {c.name: c for c in delay.oscillation_checks("x", "x", wrong)}
    assert not checks["x.rate_sampled"].passed


# ---------------------------------------------------------------------------------------------------------------
# the sampled-data model against the co-simulation, sample by sample


@needs_gcc
def test_sampled_model_reproduces_the_cosimulation_step_by_step(check_fmus):
    """Direct force reflection at 10 ms, step push: the sampled-data model driven by the same F_h*(t_k) gives the
    co-simulated master velocity at every communication point (the FMUs' RK4 against the exact ZOH step)."""
    ctx = Context(fmus=check_fmus)
    h, stop = delay.H, 1.0
    system = delay.force_reflection_system(0.01, h)
    r = delay.simulate(ctx, "steps", *system, h, stop, record=["operator.F_h_star"])
    model = delay.sampled_model(system, h)
    w = np.zeros((len(r.time), len(model.exogenous)))
    w[:, model.exogenous.index("operator.F_h_star")] = r["operator.F_h_star"]
    assert r["operator.F_h_star"].max() == 5.0
    z = np.zeros(model.A.shape[0])
    v_m = model.outputs.index("master.v_m")
    predicted = []
    for k in range(len(r.time)):
        predicted.append((model.C @ z + model.D @ w[k])[v_m])
        z = model.A @ z + model.B @ w[k]
    scale = np.abs(r["master.v_m"]).max()
    assert scale > 0.05
    assert np.abs(np.array(predicted) - r["master.v_m"]).max() < 1e-9 * scale


# ---------------------------------------------------------------------------------------------------------------
# the analyses, against closed forms


def test_delay_margin_from_the_crossover_by_root_finding():
    """T* from |L(j w_c)| = 1 (brentq) and the phase margin, not python-control's stability_margins."""
    loop = delay.force_reflection_loop()
    wc = brentq(lambda w: abs(complex(loop(1j * w))) - 1.0, 1.0, 100.0, xtol=1e-14)
    round_trip = (np.pi + np.angle(complex(loop(1j * wc)))) / wc
    assert delay_margin(loop) == pytest.approx(round_trip, rel=1e-9)
    assert round_trip / 2 == pytest.approx(0.01174, abs=1e-5)  # scenario (d)'s comment: 11.74 ms one-way


def test_realised_delay_steps():
    margin = delay_margin(delay.force_reflection_loop()) / 2
    assert realised_delay_steps(0.8 * margin, 1e-3) == 10  # 9.39 ms
    assert realised_delay_steps(1.2 * margin, 1e-3) == 15  # 14.09 ms
    assert [realised_delay_steps(T, 1e-3) for T in (0.0, 0.01, 0.011, 0.1, 1.0)] == [0, 10, 11, 100, 1000]
    assert realised_delay_steps(0.0095, 5e-4) == 19
    with pytest.raises(ValueError):
        realised_delay_steps(0.01, 0.0)


def test_sampled_body_is_the_exact_zoh_step():
    h, M = 0.01, 2.0
    b = sampled_body(M, 0.0, 0.0, h, {"f": 1.0}, ("x", "v", "a"))  # a free mass: x'' = f / M
    assert np.allclose(b.A[:2, :2], [[1.0, h], [0.0, 1.0]], atol=1e-15)
    assert np.allclose(b.B[:2, 0], [h**2 / (2 * M), h / M], atol=1e-15)
    # a_k is the acceleration under the force held over the last step: f_{k-1} / M
    z1 = b.A @ np.zeros(3) + b.B @ [3.0]
    assert (b.C @ z1)[2] == pytest.approx(3.0 / M)
    ft = sampled_body(M, 0.0, 0.0, h, {"f": 1.0}, ("x", "v", "a"), feedthrough=True)
    assert ft.D[2, 0] == pytest.approx(1 / M) and ft.A.shape == (2, 2)
    # a spring-damper: the ZOH step against the eigen-decomposition
    Bv, K = 3.0, 40.0
    b = sampled_body(M, Bv, K, h, {"f": 1.0}, ("x", "v", "a"))
    Ac = np.array([[0.0, 1.0], [-K / M, -Bv / M]])
    lam, V = np.linalg.eig(Ac)
    Phi = (V @ np.diag(np.exp(lam * h)) @ np.linalg.inv(V)).real
    Gamma = (V @ np.diag((np.exp(lam * h) - 1) / lam) @ np.linalg.inv(V)).real @ [0.0, 1.0 / M]
    assert np.allclose(b.A[:2, :2], Phi, atol=1e-14) and np.allclose(b.B[:2, 0], Gamma, atol=1e-14)


def test_closed_loop_with_a_delay_line_has_the_roots_of_its_difference_equation():
    """x_{k+1} = x_k - g y_k, y_k = x_{k-N}: z^N (z - 1) + g = 0."""
    g, N, h = 0.05, 7, 1e-3
    integrator = SampledBlock(("u",), ("x",), np.eye(1), -g * np.eye(1), np.eye(1), np.zeros((1, 1)))
    loop = close_sampled_loop(
        {"sum": integrator, "line": sampled_delay_line(("in",), ("out",), N)},
        [["sum.x", "line.in"], ["line.out", "sum.u"]],
    )
    expected = np.log(np.roots([1.0, -1.0, *([0.0] * (N - 1)), g]).astype(complex)) / h
    got = sampled_roots(loop, h)
    assert len(got) == N + 1
    assert np.allclose(np.sort_complex(got), np.sort_complex(expected), rtol=1e-9)
    assert loop.exogenous == ()


def test_delay_line_of_zero_steps_is_the_identity():
    line = sampled_delay_line(("a", "b"), ("c", "d"), 0)
    assert line.A.shape == (0, 0) and np.array_equal(line.D, np.eye(2))


def _four_channel_setup():
    Zh, Zm, Zs = impedance(0.3, 10.0, 100.0), impedance(1.0, 2.0, 0.0), impedance(2.0, 5.0, 0.0)
    Ze, Cm, Cs = impedance(0.5, 20.0, 1000.0), impedance(0.0, 20.0, 100.0), impedance(0.0, 50.0, 500.0)
    return Zh, Zm, Zs, Ze, Cm, Cs


def _solve_closed_loop(s: complex, T: float, Z: dict, C: tuple) -> tuple[complex, complex, complex]:
    """(determinant, v_m, F_h) of Eqs. (56)-(61) with delayed channels, solved as a 2x2 linear system for F_h* = 1:
    rows master (56, 58) and slave (57, 59); unknowns v_m, v_s."""
    E = np.exp(-s * T)
    z = {k: complex(G(s)) for k, G in Z.items()}
    c1, c2, c3, c4 = (complex(G(s)) if hasattr(G, "num") else complex(G) for G in C)
    # Zm v_m = -Cm v_m - C4 E v_s - C2 E Ze v_s + (1 - Zh v_m)
    # Zs v_s = -Cs v_s + C1 E v_m + C3 E (1 - Zh v_m) - Ze v_s
    A = np.array(
        [
            [z["Zm"] + z["Cm"] + z["Zh"], E * (c4 + c2 * z["Ze"])],
            [-E * (c1 - c3 * z["Zh"]), z["Zs"] + z["Cs"] + z["Ze"]],
        ]
    )
    v_m, _v_s = np.linalg.solve(A, [1.0, c3 * E])
    return complex(np.linalg.det(A)), complex(v_m), complex(1.0 - z["Zh"] * v_m)


@pytest.mark.parametrize("T", [0.0, 0.004, 0.03])
def test_delayed_hybrid_matrix_and_loop_against_the_solved_equations(T):
    Zh, Zm, Zs, Ze, Cm, Cs = _four_channel_setup()
    Z = {"Zh": Zh, "Zm": Zm, "Zs": Zs, "Ze": Ze, "Cm": Cm, "Cs": Cs}
    designs = [lawrence_transparent(Zm, Zs, Cm, Cs), (impedance(0.0, 30.0, 200.0), 0.7, 0.4, impedance(0.1, 3.0, 0.0))]
    for C in designs:
        L = delayed_four_channel_loop(Zm, Zs, Zh, Ze, Cm, Cs, *C)
        for w in (0.7, 6.28, 40.0):
            s = 1j * w
            det, v_m, F_h = _solve_closed_loop(s, T, Z, C)
            local = complex((Zm + Cm + Zh)(s)) * complex((Zs + Cs + Ze)(s))
            assert local * (1 + complex(L(s)) * np.exp(-2 * s * T)) == pytest.approx(det, rel=1e-9)
            Zt = delayed_transmitted_impedance(delayed_hybrid_response(Zm, Zs, Cm, Cs, *C, T, w), Ze, w)
            assert Zt == pytest.approx(F_h / v_m, rel=1e-9)  # the operator feels Z_t
    # T = 0: Eq. (68) of cosim.analysis (ERRATA), and Lawrence's H = [[0, -1], [1, 0]]
    C = designs[1]
    H0 = hybrid_matrix(Zm, Zs, Cm, Cs, *C)
    got = delayed_hybrid_response(Zm, Zs, Cm, Cs, *C, 0.0, 3.0)
    assert np.allclose(got, [[complex(h(3j)) for h in row] for row in H0], rtol=1e-10)
    lawrence = delayed_hybrid_response(Zm, Zs, Cm, Cs, *designs[0], 0.0, 3.0)
    assert np.allclose(lawrence, [[0.0, -1.0], [1.0, 0.0]], atol=1e-12)


def test_transparency_is_lost_with_delay_and_restored_where_the_round_trip_is_a_whole_turn():
    """With e^{-2j w T} = 1 (w T = pi) the delayed channels act as C_i -> -C_i on a sign-symmetric design:
    H = [[0, 1], [-1, 0]] and Z_t = Z_e again; in between, |Z_t - Z_e| grows with T."""
    _Zh, Zm, Zs, Ze, Cm, Cs = _four_channel_setup()
    C = lawrence_transparent(Zm, Zs, Cm, Cs)
    w = 2 * np.pi
    T = np.pi / w
    H = delayed_hybrid_response(Zm, Zs, Cm, Cs, *C, T, w)
    assert np.allclose(H, [[0.0, 1.0], [-1.0, 0.0]], atol=1e-12)
    assert transparency_error(delayed_transmitted_impedance(H, Ze, w), Ze, w) < 1e-12
    errors = [delay.four_channel_transparency(T, w) for T in (0.0, 0.002, 0.005, 0.01, 0.02, 0.05)]
    assert errors[0] < 1e-12 and all(np.diff(errors) > 0)


def test_sampled_frequency_response_of_a_first_order_lag():
    """y_{k+1} = a y_k + (1 - a) u_k: Y/U = (1 - a) / (e^{j w h} - a)."""
    a, h, w = 0.9, 0.01, 3.0
    lag = SampledBlock(("u",), ("y",), a * np.eye(1), (1 - a) * np.eye(1), np.eye(1), np.zeros((1, 1)))
    loop = close_sampled_loop({"lag": lag}, [])
    (y,) = sampled_frequency_response(loop, h, w, "lag.u", ["lag.y"])
    assert y == pytest.approx((1 - a) / (np.exp(1j * w * h) - a), rel=1e-12)


# ---------------------------------------------------------------------------------------------------------------
# the systems are the shipped scenarios'


def test_constants_are_those_of_the_shipped_scenarios():
    d = _parameters("teleop_d_force_reflection.yaml")
    components, _ = delay.force_reflection_system(d["channel"]["delay"], 1e-3)
    for name in ("operator", "master", "slave", "environment", "feedback", "tracker"):
        assert components[name]["parameters"] == pytest.approx(d[name]), name
    wave = _parameters("teleop_d_wave.yaml")
    components, _ = delay.wave_system(wave["channel"]["delay"], 1e-3)
    for name in ("operator", "master", "slave", "environment", "tracker"):
        assert components[name]["parameters"] == pytest.approx(wave[name]), name
    assert components["channel"]["parameters"]["b"] == wave["channel"]["b"]
    f = _parameters("teleop_f_lawrence.yaml")
    gains = {k: v for k, v in f["controller"].items() if not k.startswith("Tf_")}
    assert delay.lawrence_gains() == pytest.approx(gains)
    components, _ = delay.four_channel_system("teleop_operator_sine", {})(0.01, 1e-3)
    for name in ("master", "slave", "environment"):
        assert components[name]["parameters"] == pytest.approx(f[name]), name
    operator = {k: v for k, v in f["operator"].items() if k in ("M_h", "B_h", "K_h")}
    assert {k: components["operator"]["parameters"][k] for k in operator} == operator
