"""Every FMU that integrates internally bounds the work of one doStep: a communication step that needs more than
1e5 RK4 sub-steps of its ``solver_step`` (or of the adaptive law's stable step) is refused with an error status
and a log message, before anything changes, instead of running for minutes (h = 0.1 s at solver_step 1e-9 took
47 s), hanging (h = 1e9 s, or solver_step 1e-13) or overflowing ``(long)ceil(h / solver_step)``.

Each kind is checked in FMI 2 and 3: the refused step leaves the outputs as they were; the largest accepted
step is exactly 1e5 sub-steps (1e5 · solver_step); a NaN or infinite step is refused as well.
"""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest
from conftest import EXAMPLES
from fmpy.fmi1 import FMICallException
from fmu_driver import FmuDriver

import modelgen
from modelgen.fmu.bodies import slave_component
from modelgen.fmu.build import build_fmu
from modelgen.fmu.controllers import controller_component
from modelgen.fmu.plant import plant_component
from modelgen.fmu.robot_models import RobotModels
from modelgen.fmu.teleop_controllers import master_force_design_component, teleop_controller_component

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
LIMIT = 100_000

# kind → (builder, inputs that make it move, an output to watch)
KINDS = {
    "plant": (lambda m: plant_component(m), {"tau[1]": 1.0}, "q[1]"),
    "slotine_li": (lambda m: controller_component(m, "slotine_li"), {"q[1]": 0.3, "qd_d[1]": 1.0}, "theta_hat[1]"),
    "body": (lambda m: slave_component(), {"tau_s": 1.0}, "x_s"),
    "master_force_design": (lambda m: master_force_design_component(), {"F_h_star": 1.0}, "x_m"),
    "unparam_tv_slave": (lambda m: teleop_controller_component("unparam_tv"), {"x_m": 0.01, "v_m": 0.1}, "psi_hat0"),
}


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    out = tmp_path_factory.mktemp("bounds")
    models = RobotModels.derive(modelgen.load_robot(EXAMPLES / "planar2.yaml"))
    return {
        (kind, v): build_fmu(make(models), v, out / f"fmi{v}" / f"{kind}.fmu")
        for kind, (make, _, _) in KINDS.items()
        for v in (2, 3)
    }


def _refused(driver: FmuDriver, h: float) -> bool:
    try:
        driver.step(h)
    except FMICallException:
        return True
    return False


def _fresh(fmus, kind: str, version: int, solver_step: float) -> FmuDriver:
    """An instance one step of 1 ms into a run (the bound must hold mid-run, not only at the start)."""
    _, inputs, _ = KINDS[kind]
    d = FmuDriver(fmus[kind, version], {"solver_step": solver_step})
    d.set(inputs)
    d.step(1e-3)
    return d


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("kind", sorted(KINDS))
def test_one_dostep_is_bounded_to_1e5_substeps(fmus, kind, version, capsys):
    """Each too-large, infinite or NaN step on its own instance: refused, logged, the state unchanged."""
    watched = KINDS[kind][2]
    reference = _fresh(fmus, kind, version, 1e-3)
    before = reference.get([watched])
    reference.close()
    assert before[0] != 0.0  # it moves
    for h in (1e9, 1.01 * LIMIT * 1e-3, 1e17, math.inf, math.nan):
        d = _fresh(fmus, kind, version, 1e-3)
        capsys.readouterr()
        assert _refused(d, h), (kind, h)
        log = capsys.readouterr().out
        if math.isfinite(h):
            assert "more than 1e5 RK4 sub-steps" in log, log
        else:
            assert "must be positive and finite" in log, log
        np.testing.assert_array_equal(d.get([watched]), before)  # the refused step changed nothing
        d.close()


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("kind", ["plant", "body"])
def test_a_tiny_solver_step_is_refused_not_ignored(fmus, kind, version, capsys):
    """solver_step = 1e-13 or 1e-30 makes even a 1 ms step need 1e10 or more sub-steps: refused (1e-30 was
    ignored, 1e-13 hung)."""
    _, inputs, _ = KINDS[kind]
    for solver_step in (1e-13, 1e-30):
        d = FmuDriver(fmus[kind, version], {"solver_step": solver_step})
        d.set(inputs)
        capsys.readouterr()
        assert _refused(d, 1e-3), solver_step
        assert "more than 1e5 RK4 sub-steps" in capsys.readouterr().out
        d.close()


@pytest.mark.parametrize("kind", ["plant", "body"])
def test_the_largest_step_accepted_is_exactly_the_limit(fmus, kind):
    """h = 1e5 · solver_step is accepted (1e5 sub-steps); (1e5 + 1) · solver_step is refused."""
    _, inputs, watched = KINDS[kind]
    solver_step = 2.0**-20  # multiples of it are exact in binary
    for substeps, refused in ((LIMIT + 1, True), (LIMIT, False)):
        d = FmuDriver(fmus[kind, 2], {"solver_step": solver_step})
        d.set(inputs)
        assert _refused(d, substeps * solver_step) is refused, substeps
        if not refused:
            assert np.isfinite(d.get([watched])).all()
        d.close()
