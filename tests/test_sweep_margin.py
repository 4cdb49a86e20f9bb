"""The analytic delay margin on sweep heat maps (cosim.sweep.margin_curve) and the growth-rate metric that shows the
boundary in the co-simulations (examples/sweeps/force_reflection_delay.yaml).

* growth_rate of A e^{σt} cos(ωt) is σ (to the stated resolution of a windowed maximum);
* the margin curve T*(K_f) satisfies its definition, checked here without python-control: 1 + L(jω) e^{-2jωT*} = 0
  at a crossover |L(jω)| = 1, with L written from the bodies' impedances M s + B + K/s;
* co-simulated runs of the shipped force-reflection system well inside the margin decay and runs well beyond it
  grow, for two gains.
"""

from __future__ import annotations

import math
import shutil
from dataclasses import replace

import numpy as np
import pytest
import yaml
from conftest import ROOT, shipped_teleop_tree

pytest.importorskip("pyarrow")

import cosim
from cosim import sweep as sw
from cosim import sweep_cli

SYSTEMS = ROOT / "examples" / "systems"
SPEC = ROOT / "examples" / "sweeps" / "force_reflection_delay.yaml"


@pytest.mark.parametrize(("sigma", "omega"), [(-3.0, 25.0), (-0.4, 10.0), (0.0, 18.0), (0.7, 12.0), (4.0, 30.0)])
def test_growth_rate_of_a_damped_oscillation(sigma, omega):
    """σ of A e^{σt} cos(ωt + φ) over 4 s: the maximum of |x| over each of the last two quarters (1 s) sits at a
    peak of |cos| near the window's end (σ > 0) or start (σ < 0); the two peaks lie 1 s apart to within the peak
    spacing π/ω, so |error| ≤ |σ| (π/ω) / (1 s), plus 1e-3 for the peaks' heights between samples (h = 1 ms)."""
    t = np.arange(0, 4.0 + 1e-12, 1e-3)
    x = 0.3 * np.exp(sigma * t) * np.cos(omega * t + 0.4)
    got = sw.growth_rate(t, x)
    assert abs(got - sigma) <= abs(sigma) * math.pi / omega + 1e-3
    if sigma:
        assert np.sign(got) == np.sign(sigma)


def test_growth_rate_of_a_still_signal_is_nan():
    t = np.linspace(0, 1, 101)
    assert math.isnan(sw.growth_rate(t, np.zeros_like(t)))
    assert sw.growth_rate(t, np.ones_like(t)) == 0.0


def test_index_of_maps_values_onto_heat_map_cells():
    axis = np.array([0.002, 0.004, 0.008, 0.016])  # log-spaced: positions linear in log
    got = sw._index_of(np.array([0.002, 0.004 * math.sqrt(2), 0.016, 0.016 * 2**0.4, 0.0005, math.inf]), axis)
    np.testing.assert_allclose(got[:4], [0.0, 1.5, 3.0, 3.4], atol=1e-12)
    assert np.isnan(got[4]) and np.isnan(got[5])  # beyond the outer cell edge; an infinite margin
    lin = np.array([1.0, 2.0, 3.0])
    np.testing.assert_allclose(sw._index_of(np.array([1.5, 0.5, 3.5]), lin), [0.5, -0.5, 2.5], atol=1e-12)


@pytest.fixture(scope="module")
def fr_system(tmp_path_factory) -> cosim.System:
    """The shipped direct force-reflection system (scenario d, part 1), its FMI 2 FMUs built into a temporary tree."""
    if shutil.which("gcc") is None:
        pytest.skip("needs gcc")
    name = "teleop_d_force_reflection.yaml"
    return cosim.load_system(shipped_teleop_tree(tmp_path_factory.mktemp("margin_tree"), name) / name)


def _loop(system: cosim.System, Kf: float, s: complex) -> complex:
    """L(s) = K_f Z_e C_s / ((Z_m + Z_h)(Z_s + C_s + Z_e)) from the system file's own numbers, Z = M s + B + K/s
    (the shipped file sets every parameter the loop uses)."""
    p = {name: spec.parameters for name, spec in system.components.items()}

    def Z(comp: str, M: str, B: str, K: str) -> complex:
        return p[comp][M] * s + p[comp][B] + p[comp][K] / s

    Zm, Zs, Zh = Z("master", "M_m", "B_m", "K_m"), Z("slave", "M_s", "B_s", "K_s"), Z("operator", "M_h", "B_h", "K_h")
    Ze = Z("environment", "M0", "B0", "K0")
    Cs = p["tracker"]["C1_v"] + p["tracker"]["C1_x"] / s
    return Kf * Ze * Cs / ((Zm + Zh) * (Zs + Cs + Ze))


def test_margin_curve_meets_its_definition(fr_system):
    """At each K_f, T* is the smallest one-way delay with a root of 1 + L(s) e^{-2sT} on the imaginary axis: found
    here by scanning |L(jω)| = 1 crossovers with numpy and bisection, none of python-control."""
    design = sw.make_design(["channel.delay=0.002,0.004,0.008", "feedback.C2=log:0.25:4:3"])
    curve = sw.margin_curve(fr_system, design, points=7)
    Kfs, margins = curve["feedback.C2"], curve["channel.delay"]
    np.testing.assert_allclose(Kfs, np.geomspace(0.25, 4, 7))
    w = np.geomspace(1e-2, 1e4, 200001)
    for Kf, T_star in zip(Kfs, margins):
        mag = np.abs(_loop(fr_system, Kf, 1j * w))
        crossings = np.flatnonzero(np.diff(np.sign(mag - 1.0)))
        delays = []
        for k in crossings:
            lo, hi = w[k], w[k + 1]
            for _ in range(80):
                mid = 0.5 * (lo + hi)
                if np.sign(abs(_loop(fr_system, Kf, 1j * mid)) - 1) == np.sign(mag[k] - 1):
                    lo = mid
                else:
                    hi = mid
            wc = 0.5 * (lo + hi)
            lag = (math.pi + np.angle(_loop(fr_system, Kf, 1j * wc))) % (2 * math.pi)  # the phase the delay eats
            delays.append(lag / wc / 2)  # one way: the loop carries the round trip 2T
            if abs(delays[-1] - T_star) < 1e-9:  # the root on the axis at T*: 1 + L e^{-2jωT*} = 0
                assert abs(1 + _loop(fr_system, Kf, 1j * wc) * np.exp(-2j * wc * T_star)) < 1e-8
        expected = min(delays) if delays else math.inf
        if math.isinf(expected):
            assert math.isinf(T_star), Kf
        else:
            assert T_star == pytest.approx(expected, rel=1e-7), Kf
    # the shipped gain K_f = 1: the scenario file's 11.74 ms one-way margin
    one = sw.margin_curve(fr_system, sw.make_design(["channel.delay=0.01,0.02", "feedback.C2=1,1.0001"]), points=2)
    assert one["channel.delay"][0] == pytest.approx(0.01174, abs=1e-5)
    assert math.isinf(
        sw.margin_curve(fr_system, sw.make_design(["channel.delay=0.01", "feedback.C2=0.1,0.2"]))["channel.delay"][0]
    )  # |L| < 1 at every frequency: stable for every delay


def test_margin_needs_a_delay_and_one_other_parameter(fr_system):
    with pytest.raises(ValueError, match="a channel's delay and one other parameter"):
        sw.margin_curve(fr_system, sw.make_design(["feedback.C2=1,2", "master.M_m=1,2"]))
    with pytest.raises(ValueError, match="margin: expected one of force_reflection"):
        sw.margin_curve(fr_system, sw.make_design(["channel.delay=0.01", "feedback.C2=1"]), kind="wave")


#: (K_f, one-way delay) well inside (T < T*/2) and well beyond (T > 1.4 T*) the margin: T*(1) = 11.7 ms,
#: T*(0.5) = 32.7 ms
RUNS = [(1.0, 0.004), (1.0, 0.02), (0.5, 0.012), (0.5, 0.048)]


def test_cosimulated_runs_decay_inside_the_margin_and_grow_beyond_it(fr_system):
    """Four runs of 3 s of the shipped system (a worker's task, no cluster): the sign of the measured growth rate
    of v_m is the side of the analytic margin the run lies on."""
    system = replace(fr_system, stop_time=3.0)
    names = ("feedback.C2", "channel.delay")
    rows = sw.run_batch(system, names, list(enumerate(RUNS)), {"window": 0.75})
    for (Kf, T), row in zip(RUNS, rows):
        margin = sw.margin_curve(system, sw.make_design([f"channel.delay={T}", f"feedback.C2={Kf},{Kf * 1.001}"]))[
            "channel.delay"
        ][0]
        assert row["status"] == "ok", row["error"]
        rate = row["velocity_growth_rate"]
        assert (rate > 0.3) if T > margin else (rate < -0.3), (Kf, T, margin, rate)


def test_shipped_sweep_file_names_the_margin():
    spec = sw.load_spec(SPEC)
    assert spec.margin == "force_reflection" and spec.plot == ("velocity_growth_rate",)
    assert {p.split("=")[0] for p in spec.params} == {"channel.delay", "feedback.C2"}


def test_bad_margin_in_a_sweep_file(tmp_path):
    doc = yaml.safe_load(SPEC.read_text(encoding="utf-8"))
    doc["sweep"]["margin"] = "passivity"
    doc["sweep"]["system"] = str(SYSTEMS / "teleop_d_force_reflection.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(doc), encoding="utf-8")
    with pytest.raises(
        ValueError, match=r"bad\.yaml: sweep\.margin: expected one of force_reflection, got 'passivity'"
    ):
        sw.load_spec(bad)


def test_cli_writes_the_heat_map_with_the_margin(fr_system, tmp_path, capsys):
    """`cosim sweep ... --margin force_reflection --plot velocity_growth_rate` on a 2 x 2 grid: a PNG is written,
    and the table's runs lie on the expected sides of the margin."""
    import argparse

    parser = argparse.ArgumentParser()
    sweep_cli.add_parser(parser.add_subparsers())
    out = tmp_path / "out"
    args = parser.parse_args(
        [
            "sweep",
            str(fr_system.source),
            "--param",
            "channel.delay=0.004,0.02",
            "--param",
            "feedback.C2=1",
            "--stop-time",
            "3",
            "--workers",
            "1",
            "--out",
            str(out),
            "--plot",
            "velocity_growth_rate",
            "--margin",
            "force_reflection",
            "--quiet",
        ]
    )
    assert args.handler(args) == 0, capsys.readouterr().err
    png = out / "velocity_growth_rate.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    table = sw.read_parquet(out / "results.parquet")
    rates = table.sort_values("channel.delay")["velocity_growth_rate"].to_numpy()
    assert rates[0] < 0 < rates[1]
