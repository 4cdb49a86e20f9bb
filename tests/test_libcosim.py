"""Another master runs our systems: libcosim (the Open Simulation Platform's C++ co-simulation library, through
``libcosimpy``) on the ``.ssp`` packages ``cosim export-ssp`` writes of every loop-free shipped scenario.

libcosim applies the packages' inline parameter bindings itself, steps on integer nanoseconds and couples by
Jacobi (every input is the other component's output of the previous communication point).  Its body states must
equal those of our ``algorithm: jacobi`` run to 1e-12 relative.  The scenarios whose coupling is an algebraic loop
(a, b, c, f: ``loop_iterations``) are not run: a master without a loop solver diverges on them, as their
descriptions say.  Scenario (d) with wave variables is compared over its first 2 s only: under Jacobi coupling it
is unstable (README, Interoperability; measured growth ≈ 3.7/s), so after a few seconds any two correct
implementations part by their last bits amplified.
"""

from __future__ import annotations

import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import EXAMPLES, ROOT

import cosim
from cosim.ssp import write_ssp

libcosim = pytest.importorskip("libcosimpy.CosimExecution", reason="libcosimpy is in the test extra")
pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")

SYSTEMS = ROOT / "examples" / "systems"
# scenario → (stop time compared, the body states compared)
LOOP_FREE = {
    "planar2_slotine_li": (5.0, ["plant.q[1]", "plant.q[2]", "plant.qd[1]", "plant.qd[2]", "controller.theta_hat[5]"]),
    "planar2_robust_sigma": (
        5.0,
        ["plant.q[1]", "plant.q[2]", "plant.qd[1]", "plant.qd[2]", "controller.theta_hat[3]"],
    ),
    "teleop_d_force_reflection": (5.0, ["master.x_m", "master.v_m", "slave.x_s", "slave.v_s"]),
    "teleop_d_wave": (2.0, ["master.x_m", "master.v_m", "slave.x_s", "slave.v_s"]),
    "teleop_e_two_link_slave": (
        10.0,
        ["master1.x_m", "master2.v_m", "arm.q[1]", "arm.q[2]", "arm.qd[1]", "arm.qd[2]", "controller.theta_hat[2]"],
    ),
}


def test_the_loop_free_scenarios_are_exactly_those_without_loop_iterations():
    for path in SYSTEMS.glob("*.yaml"):
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))  # read as text: the FMUs need not be built
        assert (path.stem in LOOP_FREE) == (doc.get("loop_iterations", 0) == 0), path


@pytest.fixture(scope="module")
def tree(tmp_path_factory) -> Path:
    """A tree like the repository's: the loop-free scenarios in examples/systems/, their FMI 2 FMUs in generated/."""
    import modelgen
    from modelgen.fmu.build import build_fmu
    from modelgen.fmu.controllers import controller_component
    from modelgen.fmu.plant import plant_component
    from modelgen.fmu.robot_models import RobotModels
    from modelgen.fmu.teleop import teleop_components
    from modelgen.fmu.trajectory import trajectory_component

    root = tmp_path_factory.mktemp("libcosim_tree")
    systems = root / "examples" / "systems"
    systems.mkdir(parents=True)
    for name in LOOP_FREE:
        shutil.copy(SYSTEMS / f"{name}.yaml", systems / f"{name}.yaml")
    teleop = root / "generated" / "teleop" / "fmi2"
    teleop.mkdir(parents=True)
    for comp in teleop_components():
        build_fmu(comp, 2, teleop / f"{comp.model_identifier}.fmu")
    planar = root / "generated" / "planar2" / "fmi2"
    models = RobotModels.derive(modelgen.load_robot(EXAMPLES / "planar2.yaml"))
    for comp in (
        plant_component(models),
        controller_component(models, "slotine_li"),
        controller_component(models, "robust_sigma"),
        trajectory_component("sine", 2, name="planar2_trajectory"),
    ):
        build_fmu(comp, 2, planar / f"{comp.model_identifier}.fmu")
    return root


def _libcosim_run(ssp: Path, step: float, stop: float, names: list[str]) -> np.ndarray:
    """libcosim's values of ``names`` ("instance.variable") after each of its steps, one row per step."""
    from libcosimpy.CosimObserver import CosimObserver

    nanoseconds = round(step * 1e9)
    execution = libcosim.CosimExecution.from_ssp_file(str(ssp), step_size=nanoseconds)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    refs = []
    for name in names:
        instance, variable = name.split(".", 1)
        index = execution.slave_index_from_instance_name(instance)
        ref = next(v.reference for v in execution.slave_variables(index) if v.name.decode() == variable)
        refs.append((index, ref))
    rows = []
    for _ in range(round(stop / step)):
        assert execution.step()
        rows.append([observer.last_real_values(index, [ref])[0] for index, ref in refs])
    return np.array(rows)


@pytest.mark.parametrize("scenario", sorted(LOOP_FREE))
def test_libcosim_runs_our_package_as_our_jacobi_master_does(tree, tmp_path, scenario):
    stop, names = LOOP_FREE[scenario]
    system = cosim.load_system(tree / "examples" / "systems" / f"{scenario}.yaml")
    ssp = write_ssp(system, tmp_path / f"{scenario}.ssp")
    ours = cosim.run(replace(system, algorithm="jacobi", stop_time=stop, record=names))
    theirs = _libcosim_run(ssp, system.step, stop, names)
    assert theirs.shape == (round(stop / system.step), len(names))
    for k, name in enumerate(names):
        mine = np.asarray(ours[name])[1:]  # our row k + 1 is the state after step k, as libcosim's row k
        scale = np.abs(mine).max()
        assert scale > 1e-6, name  # the run does move
        np.testing.assert_allclose(theirs[:, k], mine, rtol=0, atol=1e-12 * scale, err_msg=f"{scenario}: {name}")
