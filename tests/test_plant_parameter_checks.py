"""The plant FMU's parameter checks at their boundaries (templates/models/manipulator/plant.c.j2, block check):
each refused value fails exitInitializationMode with the logged message naming the parameter, each value on the
accepted side of the boundary initialises.

    solver_step > 0;  h1_time_constant >= 0;  h3_time_constant >= 0;  0 <= h3_gain <= 1;  every mass > 0;
    voltage plant: every armature resistance R > 0 and gear ratio r > 0.
"""

from __future__ import annotations

import shutil

import pytest
from conftest import EXAMPLES
from fmpy.fmi1 import FMICallException
from fmu_driver import FmuDriver

import modelgen
from modelgen.fmu.build import build_fmu
from modelgen.fmu.plant import plant_component
from modelgen.fmu.robot_models import RobotModels

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    out = tmp_path_factory.mktemp("plant_checks")
    torque = RobotModels.derive(modelgen.load_robot(EXAMPLES / "planar2.yaml"))
    motors = RobotModels.derive(modelgen.load_robot(EXAMPLES / "planar2_motors.yaml"))
    return {
        "torque": build_fmu(plant_component(torque), 2, out / "torque.fmu"),
        "voltage": build_fmu(plant_component(motors, voltage=True), 2, out / "voltage.fmu"),
    }


#: (FMU, parameter, refused value, the message logged)
REFUSED = [
    ("torque", "solver_step", 0.0, "solver_step must be positive (solver_step = 0)"),
    ("torque", "solver_step", -1e-3, "solver_step must be positive"),
    ("torque", "h1_time_constant", -1e-9, "h1_time_constant must be >= 0"),
    ("torque", "h3_time_constant", -1e-9, "h3_time_constant must be >= 0"),
    ("torque", "h3_gain", -1e-9, "need 0 <= h3_gain <= 1"),
    ("torque", "h3_gain", 1.0 + 1e-9, "need 0 <= h3_gain <= 1"),
    ("torque", "M2", 0.0, "the mass must be positive (M2 = 0)"),
    ("voltage", "shoulder_R", 0.0, "the armature resistance R must be positive (R[1] = 0)"),
    ("voltage", "elbow_R", 0.0, "the armature resistance R must be positive (R[2] = 0)"),
    ("voltage", "shoulder_r", 0.0, "the gear ratio r must be positive (r[1] = 0)"),
    ("voltage", "elbow_r", -0.02, "the gear ratio r must be positive (r[2] = -0.02)"),
]

#: (FMU, parameter, accepted value on the boundary or just inside it)
ACCEPTED = [
    ("torque", "solver_step", 1e-6),
    ("torque", "h1_time_constant", 0.0),
    ("torque", "h3_time_constant", 0.0),
    ("torque", "h3_gain", 0.0),
    ("torque", "h3_gain", 1.0),
    ("torque", "M2", 1e-9),
    ("voltage", "elbow_R", 1e-9),
    ("voltage", "shoulder_r", 1e-9),
]


@pytest.mark.parametrize(("fmu", "name", "value", "message"), REFUSED)
def test_a_value_past_the_boundary_is_refused_by_name(fmus, capsys, fmu, name, value, message):
    with pytest.raises(FMICallException):
        FmuDriver(fmus[fmu], {name: value})
    log = capsys.readouterr().out
    assert message in log, log


@pytest.mark.parametrize(("fmu", "name", "value"), ACCEPTED)
def test_a_value_on_the_accepted_side_initialises(fmus, fmu, name, value):
    """Initialises, the value in force (read back); a tiny resistance makes the motors' back-emf damping K_b K_m / R
    stiff beyond what the default solver_step integrates, so nothing is stepped here."""
    plant = FmuDriver(fmus[fmu], {name: value})
    try:
        assert plant.get([name])[0] == value
    finally:
        plant.close()
