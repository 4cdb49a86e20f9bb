"""modelgen: symbolic manipulator dynamics from link parameters.

>>> import modelgen
>>> robot = modelgen.load_robot("examples/robots/planar2.yaml")
>>> model = modelgen.derive(robot)
>>> num = model.numeric()

See README.md for the robot file schema and the full API.
"""

from .errors import RobotSpecError
from .loaders import load_robot
from .spec import Actuator, Inertial, Joint, Parameter, RobotSpec

__all__ = [
    "Actuator",
    "Inertial",
    "Joint",
    "Parameter",
    "RobotSpec",
    "RobotSpecError",
    "derive",
    "load_robot",
]

__version__ = "0.1.0"


def derive(robot: RobotSpec, **options):
    """Derive the symbolic model of ``robot`` (see :func:`modelgen.dynamics.derive`)."""
    from .dynamics import derive as _derive

    return _derive(robot, **options)
