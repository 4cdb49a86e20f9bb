"""What can be exported: every controller of the FMUs, and the closed loop its test vectors come from.

A manipulator controller (:mod:`modelgen.fmu.controllers`) runs with its robot's plant and a sine
trajectory; a trajectory generator runs alone; a teleoperation law runs in the shipped scenario that
uses it (``examples/systems``).  The loop is co-simulated with the FMUs and the controller's inputs
and outputs at every communication point become the test vectors (:mod:`.vectors`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from ..fmu.component import Component
from ..fmu.controllers import LAWS, STRUCTURES, controller_component
from ..fmu.robot_models import RobotModels
from ..fmu.teleop_controllers import teleop_controller_component
from ..fmu.trajectory import KINDS, trajectory_component

#: Manipulator controllers by export name (the FMU's name without the robot).
MANIPULATOR = tuple(
    f"{law}_{structure}" if law == "robust_unmodeled" else law
    for law in LAWS
    for structure in (STRUCTURES if law == "robust_unmodeled" else ("eq27",))
)
TRAJECTORIES = tuple(f"trajectory_{kind}" for kind in KINDS)


@dataclass(frozen=True)
class TeleopLoop:
    """A teleoperation law in a shipped scenario: the scenario, the controller's component name in it, and
    parameter overrides of components (to see e.g. a switching time within the recorded horizon)."""

    law: str
    scenario: str
    component: str
    swap: str | None = None  # the scenario's FMU of that component to replace by this law's
    overrides: dict[str, dict[str, float]] = field(default_factory=dict)


TELEOP = {
    "teleop_adaptive_slave": TeleopLoop("adaptive", "teleop_a_adaptive", "controller"),
    "teleop_jumping_slave": TeleopLoop(
        "jumping",
        "teleop_b_jumping",
        "controller",
        overrides={
            "controller": {"t_k[1]": 0.30025, "t_k[2]": 0.60025},
            "environment": {"t_k[1]": 0.30025, "t_k[2]": 0.60025},
        },
    ),
    "teleop_known_tv_slave": TeleopLoop("known_tv", "teleop_c_disturbed", "controller", swap="known_tv"),
    "teleop_disturbed_tv_slave": TeleopLoop("disturbed_tv", "teleop_c_disturbed", "controller"),
    "teleop_param_tv_slave": TeleopLoop("param_tv", "teleop_c_param", "controller"),
    "teleop_unparam_tv_slave": TeleopLoop("unparam_tv", "teleop_c_unparam", "controller"),
    "teleop_four_channel": TeleopLoop("four_channel", "teleop_f_lawrence", "controller"),
    "teleop_wave_slave_pd": TeleopLoop("wave_slave_pd", "teleop_d_wave", "tracker"),
}
CONTROLLERS = (*MANIPULATOR, *TRAJECTORIES, *TELEOP)


def needs_robot(name: str) -> bool:
    """True for the controllers and trajectory generators of a robot."""
    return name in MANIPULATOR or name in TRAJECTORIES


def component_of(name: str, models: RobotModels | None) -> Component:
    """The controller's component (the same core its FMU is built from)."""
    if name in MANIPULATOR:
        law, _, structure = name.partition("_eq") if name.startswith("robust_unmodeled") else (name, "", "")
        return controller_component(models, law, f"eq{structure}" if structure else "eq27")
    if name in TRAJECTORIES:
        return trajectory_component(
            name.removeprefix("trajectory_"), models.robot.dof, name=f"{models.robot.name}_trajectory"
        )
    return teleop_controller_component(TELEOP[name].law)


def builders(models: RobotModels | None) -> dict[str, Callable[[], Component]]:
    """Every component a recording loop may need, by model identifier (built lazily)."""
    from ..fmu.plant import plant_component
    from ..fmu.teleop import teleop_components

    table: dict[str, Callable[[], Component]] = {}
    if models is not None:
        table[f"{models.robot.name}_plant"] = lambda: plant_component(models)
        for kind in KINDS:
            table[f"{models.robot.name}_trajectory_{kind}"] = lambda kind=kind: trajectory_component(
                kind, models.robot.dof, name=f"{models.robot.name}_trajectory"
            )
    else:
        for component in teleop_components():
            table[component.model_identifier] = lambda component=component: component
    return table
