"""The property checks pass on correct models and catch broken ones."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

import pytest
import sympy as sp
from conftest import EXAMPLES

import modelgen
from modelgen.evaluation import ModelCheckError
from modelgen.evaluation.checks import CheckResult, require_passed, run_checks


@pytest.mark.parametrize("name", ["planar2_payload.yaml", "planar2_sine.yaml"])
def test_time_varying_examples_pass_all_checks(name):
    results = run_checks(modelgen.derive(modelgen.load_robot(EXAMPLES / name)))
    names = [c.name for c in results]
    assert any("M - 2C" in n for n in names)
    assert all(c.passed for c in results), results


def test_checks_detect_a_wrong_coriolis_matrix(planar2):
    """Doubling C breaks Eq. (4) and the regressor identity: the checks must say so."""
    broken = dataclasses.replace(planar2, C_compact=2 * planar2.C_compact)
    results = {c.name: c for c in run_checks(broken)}
    assert not results["Ddot - 2C skew (Eq. 4)"].passed
    assert not results["D vd + C v + phi = Y theta (Eq. 8)"].passed
    assert results["D symmetric"].passed


def test_checks_detect_a_wrong_gravity(planar2):
    broken = dataclasses.replace(planar2, phi_compact=sp.zeros(2, 1))
    results = {c.name: c for c in run_checks(broken)}
    assert not results["D vd + C v + phi = Y theta (Eq. 8)"].passed


def test_generate_stops_when_a_check_fails(monkeypatch, tmp_path):
    """A failed check stops ``generate`` before anything is written."""
    import modelgen.generate as generate

    def failing(model, samples=10, seed=0, num=None):
        return [CheckResult("forced", 1.0, 0.0)]

    monkeypatch.setattr(generate, "run_checks", failing)
    with pytest.raises(ModelCheckError, match="forced"):
        generate.generate(EXAMPLES / "planar2.yaml", tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_require_passed_names_the_source_and_the_check():
    require_passed([CheckResult("fine", 0.0, 1.0)], "robot.yaml")
    with pytest.raises(ModelCheckError, match=r"robot.yaml: check 'forced' failed"):
        require_passed([CheckResult("fine", 0.0, 1.0), CheckResult("forced", 1.0, 0.0)], "robot.yaml")


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "modelgen", *args], capture_output=True, text=True, timeout=120)


def test_cli_derive_json_and_latex():
    out = run_cli("derive", str(EXAMPLES / "planar2.yaml"), "--json")
    assert out.returncode == 0, out.stderr
    summary = json.loads(out.stdout)
    assert summary["base_parameter_count"] == 5
    assert summary["theta"][3] == "M2*l1*lc2"
    assert all(c["passed"] for c in summary["checks"])
    tex = run_cli("derive", str(EXAMPLES / "planar2.yaml"), "--latex")
    assert tex.returncode == 0
    assert r"\cos{\left(q_{2} \right)}" in tex.stdout


def test_cli_check_exit_codes(tmp_path):
    ok = run_cli("check", str(EXAMPLES / "rrp3.yaml"), "--samples", "5")
    assert ok.returncode == 0, ok.stderr
    assert ok.stdout.count("ok  ") == 5
    missing = run_cli("check", str(tmp_path / "nope.yaml"))
    assert missing.returncode == 2
    assert "nope.yaml" in missing.stderr and "Traceback" not in missing.stderr
    helptext = run_cli("derive", "--help")
    assert helptext.returncode == 0 and "--latex" in helptext.stdout


def test_summary_reads_as_numbers() -> None:
    """The summary lists every base parameter with decimals (no rationals such as 5929*m_2/250000), and states
    positive definiteness as the smallest eigenvalue of D over the states checked, here recomputed with numpy."""
    import re

    import numpy as np
    from conftest import EXAMPLES

    from modelgen.evaluation.summary import summary_text

    model = modelgen.derive(modelgen.load_robot(EXAMPLES / "arm3.yaml"))
    checks = modelgen.run_checks(model, samples=10)
    text = summary_text(model, checks)
    base = modelgen.base_parameters(model)
    rows = [line for line in text.splitlines() if re.match(r"^\s+\d+\s", line)]
    assert len(rows) == base.count == 15
    assert not any(re.search(r"\d/\d", row) for row in rows), rows
    # 1.67468245269453 printed as 1.67468: six significant digits
    assert "1.67468*Iyz_2" in text and "1.67468245" not in text
    line = next(line for line in text.splitlines() if "positive definite" in line)
    shown = float(re.search(r"smallest eigenvalue of D ([0-9.e+-]+) > 0 over 10 random states", line).group(1))
    rng = np.random.default_rng(0)
    num = modelgen.numeric(model)
    states = [rng.uniform(-np.pi, np.pi, 3) for _ in range(200)]
    assert shown >= min(np.linalg.eigvalsh(num.D(q)).min() for q in states) * (1 - 1e-3)
