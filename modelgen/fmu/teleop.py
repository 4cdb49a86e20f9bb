"""The robot-independent FMUs of the 1-DOF teleoperator, as one set (``modelgen generate-teleop``).

Human operators (:mod:`.operator`), master and slave (:mod:`.bodies`), environments
(:mod:`.environment`), communication channels (:mod:`.channel`) and the teleoperation controllers
(:mod:`.teleop_controllers`); their equations and conventions are in docs/teleoperator-fmus.md.
"""

from __future__ import annotations

from ..spec.force_table import ForceTable
from .bodies import master_component, slave_component
from .channel import channel_component
from .component import Component
from .environment import ENVIRONMENTS, environment_component
from .operator import CSV_PROFILE, PROFILES, human_operator_component
from .teleop_controllers import LAWS, teleop_controller_component

__all__ = [
    "CSV_PROFILE",
    "ENVIRONMENTS",
    "PROFILES",
    "channel_component",
    "environment_component",
    "human_operator_component",
    "master_component",
    "slave_component",
    "teleop_components",
    "teleop_controller_component",
]


def teleop_components(operator_table: ForceTable | None = None) -> list[Component]:
    """Every teleoperator FMU: operators, master, slave, environments, channels, controllers.

    ``operator_table``: the validated table of ``teleop_operator_csv`` (default: the shipped
    push/hold/release table, :func:`~modelgen.package.default_operator_table`).
    """
    comps = [human_operator_component(p) for p in PROFILES]
    comps.append(human_operator_component(CSV_PROFILE, table=operator_table))
    comps += [master_component(), slave_component(), master_component(True), slave_component(True)]
    comps += [environment_component(kind) for kind in ENVIRONMENTS]
    comps.append(environment_component("constant", contact=True))
    for wave in (False, True):
        for strict in (False, True):
            comps.append(channel_component(wave=wave, delay_min_positive=strict))
    comps += [teleop_controller_component(law) for law in LAWS]
    return comps
