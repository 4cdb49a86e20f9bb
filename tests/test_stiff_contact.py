"""Scenario (a) against a stiff wall: the environment stiffness K0 from 1e3 to 1e6 N/m at the 1 ms step.

Measured: K0 = 1e3 and 1e4 N/m run stably (|x_s| ≤ 4.6 mm and 0.48 mm over 1 s: the static deflection
max |F_e| / K0 of a ≈ 5 N contact force); from 1e5 N/m the sampled coupling is unstable: the run grows
(the Lyapunov function V tenfold and more within 0.1 s) until the algebraic loop no longer converges (t = 0.70 s
at 1e5, 0.046 s at 1e6), and the master stops with a CosimError that names the growing output and its times
before the loop failure, instead of running on (or exiting 0 with absurd values); `cosim run` and the sweeps add the
stable step of the slave-environment contact (cosim.analysis.contact), 0.5 ms at 1e5 and 50 µs at 1e6, and the
runs at half that step are stable (the static deflection F_e / K0 of the 4.8 N contact: 48 µm, 4.8 µm).

The stable step itself is checked against the closed form of a massless wall on an undamped slave (Jury's test of
the 2 x 2 sampled map): h* = min(2 B_e / K_e, 2 M_s / B_e)."""

from __future__ import annotations

import re
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import ROOT, build_scenario_a_fmus

import cosim
from cosim.analysis.contact import contact_radius, contact_steps, stable_contact_step

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
SYSTEM = ROOT / "examples" / "systems" / "teleop_a_adaptive.yaml"
STABLE = (1e3, 1e4)
DIVERGING = (1e5, 1e6)


@pytest.fixture(scope="module")
def system(tmp_path_factory) -> cosim.System:
    """The shipped scenario (a), its FMUs freshly built, 1 s long."""
    out = tmp_path_factory.mktemp("stiff")
    build_scenario_a_fmus(out)
    doc = yaml.safe_load(SYSTEM.read_text(encoding="utf-8"))
    for spec in doc["components"].values():
        spec["fmu"] = str(out / Path(spec["fmu"]).name)
    doc["stop_time"] = 1.0
    path = out / "teleop_a.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return cosim.load_system(path)


def with_stiffness(system: cosim.System, k0: float) -> cosim.System:
    comps = dict(system.components)
    comps["environment"] = replace(comps["environment"], parameters={**comps["environment"].parameters, "K0": k0})
    return replace(system, components=comps)


@pytest.mark.parametrize("k0", STABLE)
def test_moderate_stiffness_runs_stably(system, k0):
    """Bounded: the slave presses into the wall (x_wall = 0) by about the static deflection F_e / K0."""
    r = cosim.run(with_stiffness(system, k0))
    assert np.isfinite(r.values).all() and r.time[-1] == pytest.approx(1.0)
    x_s, f_e = np.abs(r["slave.x_s"]), np.abs(r["environment.F_e"])
    assert x_s.max() < 1e-2  # millimetres (measured 4.5 mm at 1e3, 0.48 mm at 1e4)
    assert f_e.max() < 10.0  # the operator's 5 N, not more (measured 4.5 and 4.8 N)
    assert x_s.max() < 1.5 * f_e.max() / k0  # deflection set by the stiffness (spring + damper + mass)


@pytest.mark.parametrize("k0", DIVERGING)
def test_stiff_contact_stops_with_the_diverging_output_named(system, k0):
    with pytest.raises(cosim.CosimError) as info:
        cosim.run(with_stiffness(system, k0))
    message = str(info.value)
    assert "\n" not in message
    m = re.match(
        r"(?P<var>\w+\.\w+(\[\d+\])?) diverging \(max \|value\| (?P<a>\S+) for t < (?P<t0>\S+) s, (?P<b>\S+) for "
        r"(?P=t0) <= t < (?P<t1>\S+) s\), then: algebraic loop not converged at t = (?P<t>\S+):",
        message,
    )
    assert m, message
    assert m["var"].split(".")[0] in system.components
    assert float(m["b"]) >= 10 * float(m["a"])  # the growth rule: tenfold over the last 100 steps at least
    assert float(m["t1"]) == float(m["t"]) < 1.0  # stopped before the stop time, at the loop failure


@pytest.mark.parametrize(
    ("M_s", "K_e", "B_e"),
    [(2.0, 1e5, 20.0), (2.0, 1e6, 20.0), (0.5, 3e4, 7.0), (2.0, 1e3, 1e3)],  # the last: 2 M_s / B_e binds
)
def test_stable_step_of_a_massless_wall_is_the_closed_form(M_s, K_e, B_e):
    """Slave M_s x'' = tau - F_e (no own damping or spring), F_e = K_e x + B_e v held over h: the map
    [[1 - a/2, h (1 - b/2)], [-a/h, 1 - b]] (a = K_e h^2 / M_s, b = B_e h / M_s) has det 1 - b + a/2 and trace
    2 - a/2 - b; Jury: det < 1 iff h < 2 B_e / K_e, 1 + trace + det > 0 iff h < 2 M_s / B_e."""
    expected = min(2 * B_e / K_e, 2 * M_s / B_e)
    for feedthrough in (True, False):
        got = stable_contact_step(M_s, 0.0, 0.0, K_e, B_e, 0.0, feedthrough)
        assert got == pytest.approx(expected, rel=2e-6)
        h = 0.9 * expected
        a, b = K_e * h * h / M_s, B_e * h / M_s
        A = np.array([[1 - a / 2, h * (1 - b / 2)], [-a / h, 1 - b]])
        assert contact_radius(M_s, 0.0, 0.0, K_e, B_e, 0.0, h, feedthrough) == pytest.approx(
            max(abs(np.linalg.eigvals(A))), rel=1e-9
        )


#: K0 -> the stable step of scenario (a)'s contact (M_s = 2 kg, B_s = 5, M_e = 0.5 kg, B_e = 20 N.s/m)
NAMED = {1e5: 5.0e-4, 1e6: 5.0e-5}


@pytest.mark.parametrize("k0", DIVERGING)
def test_the_diverging_runs_name_the_stable_step(system, k0, tmp_path):
    """`cosim run` on the diverging contact: exit 1, one line, the contact pair, its stiffness and the step it
    needs."""
    import subprocess
    import sys

    (pair,) = contact_steps(with_stiffness(system, k0))
    assert not pair.stable and pair.stable_step == pytest.approx(NAMED[k0], rel=1e-3)
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "cosim",
            "run",
            str(system.source),
            "--set",
            f"environment.K0={k0}",
            "--out",
            str(tmp_path / "out"),
            "--quiet",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 1 and out.stderr.count("\n") == 1, out.stderr
    assert f"the slave-environment contact (K_e = {k0:g} N/m" in out.stderr
    assert f"it needs a step below {NAMED[k0]:.3g} s" in out.stderr, out.stderr


@pytest.mark.parametrize("k0", DIVERGING)
def test_half_the_named_step_runs_stably(system, k0):
    """At half the named step the stiff contact is stable: the slave rests at the static deflection F_e / K0."""
    (pair,) = contact_steps(with_stiffness(system, k0))
    h = pair.stable_step / 2
    stop = 0.6 if k0 < 1e6 else 0.15
    r = cosim.run(replace(with_stiffness(system, k0), step=h, stop_time=round(stop / h) * h))
    x_s, f_e = np.abs(r["slave.x_s"]), np.abs(r["environment.F_e"])
    assert np.isfinite(r.values).all() and f_e.max() < 10.0
    n = len(x_s)
    assert x_s[n // 2 :].max() == pytest.approx(f_e[n // 2 :].max() / k0, rel=0.1)  # 48 um at 1e5, 4.8 um at 1e6
    a_s = np.abs(r["slave.a_s"])
    assert a_s[3 * n // 4 :].max() <= 2 * a_s[n // 2 : 3 * n // 4].max() + 1e-3  # not growing


def test_shipped_contacts_are_stable_at_their_steps(check_fmus, tmp_path):
    """Every shipped teleoperation scenario's contact is stable at its step with a margin (a step 10x smaller than
    the stable one); the FMUs the files name are those of ``make check-fmus`` (``generated/`` linked to them)."""
    (tmp_path / "examples" / "systems").mkdir(parents=True)
    (tmp_path / "generated").symlink_to(check_fmus, target_is_directory=True)
    pairs = 0
    for path in sorted((ROOT / "examples" / "systems").glob("teleop_*.yaml")):
        copy = tmp_path / "examples" / "systems" / path.name
        shutil.copy(path, copy)
        for pair in contact_steps(cosim.load_system(copy)):
            pairs += 1
            assert pair.stable and pair.stable_step > 10 * pair.step, (path.name, pair)
    assert pairs >= 8  # (a), (b), (c) x 3, (d) x 2, (f)
