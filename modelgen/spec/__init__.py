"""Robot files and what they become: the validated :class:`RobotSpec` every loader produces.

YAML (:mod:`.yaml_robot`) and URDF (:mod:`.urdf`) loaders, their shared validation, the safe
expression parser, time profiles of parameters, and :func:`parametrize` (every numeric inertial field a
named parameter, for the FMUs).  The force tables of the operator FMU are input files too
(:mod:`.force_table`).
"""

from .load import load_robot
from .parametrize import parametrize
from .robot import Actuator, Inertial, Joint, Parameter, RobotSpec

__all__ = ["Actuator", "Inertial", "Joint", "Parameter", "RobotSpec", "load_robot", "parametrize"]
