"""Scenario (b): jumping environment (Eqs. 73–75), adaptive slave with per-interval estimates (76–81)
and force design (72): F_h = F_e, and the tracking error shrinks after each jump (Theorem 3)."""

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
SYSTEM = ROOT / "examples" / "systems" / "teleop_b_jumping.yaml"


def test_errors_shrink_after_each_jump(tmp_path):
    comps = {
        "teleop_operator_sine": human_operator_component("sine"),
        "teleop_master_force_design": master_force_design_component(),
        "teleop_jumping_slave": teleop_controller_component("jumping"),
        "teleop_slave": slave_component(),
        "teleop_environment_jumping": environment_component("jumping"),
    }
    for name, comp in comps.items():
        build_fmu(comp, 2, tmp_path / f"{name}.fmu")
    doc = yaml.safe_load(SYSTEM.read_text())
    for spec in doc["components"].values():
        spec["fmu"] = str(tmp_path / Path(spec["fmu"]).name)
    path = tmp_path / "b.yaml"
    path.write_text(yaml.safe_dump(doc))
    r = cosim.run(cosim.load_system(path))
    t = r.time
    assert np.abs(r["operator.F_h"] - r["environment.F_e"]).max() < 1e-10  # force design: F_h = F_e
    # the controller knows the switching times (Eq. 75) and follows the environment's material
    np.testing.assert_array_equal(r["controller.active"], r["environment.active"])
    assert set(np.unique(r["environment.active"])) == {1.0, 2.0, 3.0}
    dv = np.abs(r["slave.v_s"] - r["master.v_m"])
    # measured max |v_s - v_m|: first 0.5 s / last 0.5 s of each interval = 2.4e-3/1.9e-4, 4.5e-3/2.3e-3,
    # 3.7e-3/4.2e-4 (intervals [0, 3), [3, 6), [6, 9] s)
    for start, end in ((0.0, 3.0), (3.0, 6.0), (6.0, 9.0)):
        first = dv[(t >= start) & (t < start + 0.5)].max()
        last = dv[(t >= end - 0.5) & (t < end)].max() if end < 9.0 else dv[t >= end - 0.5].max()
        assert last < 0.6 * first, (start, first, last)
