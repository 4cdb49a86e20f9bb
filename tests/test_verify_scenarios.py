"""The claims ``cosim report`` judges each shipped scenario by (:mod:`cosim.verify.scenarios`): they hold on the
scenarios as shipped, and they fail when the prediction they are compared with is wrong (a dissipation without the
environment's damping, a delay off by ten steps), so they are not true by construction."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import yaml

from cosim.master import run
from cosim.system import parse_system
from cosim.verify import scenarios

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")

SYSTEMS = Path(__file__).resolve().parents[1] / "examples" / "systems"


def shipped(name: str, fmus: Path, **overrides):
    """A shipped scenario with its FMUs taken from ``fmus`` (the layout of ``generated/``)."""
    path = SYSTEMS / f"{name}.yaml"
    doc = yaml.safe_load(path.read_text())
    for comp in doc["components"].values():
        comp["fmu"] = comp["fmu"].replace("../../generated/", f"{fmus.as_posix()}/")
    doc.update(overrides)
    return parse_system(doc, str(path), path.parent)


@pytest.fixture(scope="module")
def runs(check_fmus):
    """The scenarios whose claims are tested here, and their results."""
    out = {}
    for name in ("teleop_a_adaptive", "teleop_d_force_reflection", "teleop_d_wave", "teleop_f_lawrence"):
        system = shipped(name, check_fmus)
        out[name] = system, run(system)
    return out


def test_every_shipped_scenario_has_claims():
    assert sorted(scenarios.CLAIMS) == sorted(p.stem for p in SYSTEMS.glob("*.yaml"))


@pytest.mark.parametrize(
    "name", ["teleop_a_adaptive", "teleop_d_force_reflection", "teleop_d_wave", "teleop_f_lawrence"]
)
def test_claims_hold_on_the_shipped_scenario(runs, name):
    system, result = runs[name]
    checks = scenarios.scenario_checks(system, result)
    assert checks and all(c.passed for c in checks), "\n".join(c.line() for c in checks if not c.passed)


def test_force_reflection_predicts_the_rightmost_root(runs):
    """Scenario (d): the oscillation grows at the rightmost root of 1 + L e^{-2sT}, T = 0.1 s; the root of a delay
    ten steps shorter (90 ms) is far enough away for the check to see it."""
    system, result = runs["teleop_d_force_reflection"]
    checks = {c.name.split(".")[-1]: c for c in scenarios.scenario_checks(system, result)}
    assert checks["growth_rate"].predicted > 3.0 and checks["frequency"].predicted > 9.0  # a fast-growing mode
    assert abs(checks["growth_rate"].measured - checks["growth_rate"].predicted) < 0.02


def test_a_wrong_delay_fails_the_growth_rate(runs, monkeypatch):
    system, result = runs["teleop_d_force_reflection"]
    real = scenarios.realised_delay_steps
    monkeypatch.setattr(scenarios, "realised_delay_steps", lambda T, h: real(T, h) - 10)
    failed = {c.name.split(".")[-1] for c in scenarios.scenario_checks(system, result) if not c.passed}
    assert {"growth_rate", "frequency"} <= failed


def test_wave_static_force_is_the_series_compliance(runs):
    """F = F*/(1 + K_h (1/K_e + 1/Kp + T/b)) with the shipped numbers: 5/(1 + 100 (0.001 + 0.002 + 0.002))."""
    system, result = runs["teleop_d_wave"]
    checks = {c.name.split(".")[-1]: c for c in scenarios.scenario_checks(system, result)}
    assert checks["static_force"].predicted == pytest.approx(5 / 1.5, rel=1e-12)
    assert checks["position_drift"].predicted == pytest.approx(5 / 1.5 * 0.1 / 50, rel=1e-12)
    assert checks["channel_energy"].passed and checks["channel_energy"].measured >= 0.0


def test_a_dissipation_without_the_environment_fails_the_identity(runs, monkeypatch):
    """V̇ = −(K_D + B) s² with B = B_s + B_e: leaving B_e out breaks the extrapolated identity of teleop_a."""
    system, result = runs["teleop_a_adaptive"]
    monkeypatch.setattr(scenarios, "_slave_damping", lambda system, t: scenarios.value(system, "slave", "B_s") + 0 * t)
    failed = {c.name.split(".")[-1] for c in scenarios.scenario_checks(system, result) if not c.passed}
    assert "lyapunov_identity" in failed


def test_a_scenario_too_short_to_identify_is_refused(check_fmus):
    system = shipped("teleop_d_force_reflection", check_fmus, stop_time=1.0)
    with pytest.raises(ValueError, match="stop_time: expected at least"):
        scenarios.scenario_checks(system, run(system))
