"""Scenario (a) against a stiff wall: the environment stiffness K0 from 1e3 to 1e6 N/m at the 1 ms step.

Measured: K0 = 1e3 and 1e4 N/m run stably (|x_s| ≤ 4.6 mm and 0.48 mm over 1 s: the static deflection
max |F_e| / K0 of a ≈ 5 N contact force); from 1e5 N/m the sampled coupling is unstable: the run grows
(the Lyapunov function V tenfold and more within 0.1 s) until the algebraic loop no longer converges (t = 0.70 s
at 1e5, 0.046 s at 1e6), and the master stops with a CosimError that names the growing output and its times
before the loop failure, instead of running on (or exiting 0 with absurd values)."""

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
