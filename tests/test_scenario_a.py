"""Scenario (a): 1-DOF teleoperation, no delay, unknown constant environment, adaptive slave (Eq. 70)
and force design (Eq. 72) — the claim (asymptotic weak transparency, Definition 3).

The monolithic cross-check of the issue is not done yet: a first SciPy model of the composed equations
differed from the co-simulation by 2 % in v_s at 0.2 s and 0.1 % at 1 s, and the difference did not
vanish as the macro step shrank, so one of the two models differs (open, see README)."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import ROOT

import cosim
from modelgen.fmu.build import build_fmu
from modelgen.fmu.teleop_bodies import environment_component, human_operator_component, slave_component
from modelgen.fmu.teleop_controllers import master_force_design_component, teleop_controller_component

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
SYSTEM = ROOT / "examples" / "systems" / "teleop_a_adaptive.yaml"


@pytest.fixture(scope="module")
def system_file(tmp_path_factory):
    """The shipped system file, pointed at freshly built FMUs."""
    out = tmp_path_factory.mktemp("teleop_a")
    comps = {
        "teleop_operator_sine": human_operator_component("sine"),
        "teleop_master_force_design": master_force_design_component(),
        "teleop_adaptive_slave": teleop_controller_component("adaptive"),
        "teleop_slave": slave_component(),
        "teleop_environment_constant": environment_component("constant"),
    }
    for name, comp in comps.items():
        build_fmu(comp, 2, out / f"{name}.fmu")
    doc = yaml.safe_load(SYSTEM.read_text())
    for spec in doc["components"].values():
        spec["fmu"] = str(out / Path(spec["fmu"]).name)
    path = out / "teleop_a.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path, doc


def test_asymptotic_weak_transparency(system_file):
    """F_h = F_e exactly (force design) and |v_s − v_m| decays (adaptive slave), V decreasing."""
    path, _ = system_file
    r = cosim.run(cosim.load_system(path))
    t = r.time
    dF = np.abs(r["operator.F_h"] - r["environment.F_e"])
    dv = np.abs(r["slave.v_s"] - r["master.v_m"])
    V = r["controller.V"]
    assert dF.max() < 1e-10  # measured 3.6e-14
    vmax = np.abs(r["master.v_m"]).max()
    assert dv[t >= 5.0].max() < 0.05 * dv[t < 0.5].max()  # measured 2.3e-4 vs 2.2e-2
    assert dv[t >= 5.0].max() < 0.02 * vmax
    assert V[t >= 5.0].max() < 0.5 * V[0]
