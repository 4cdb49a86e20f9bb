"""modelgen: from a robot's link parameters to symbolic dynamics, C code and FMUs.

>>> import modelgen
>>> robot = modelgen.load_robot("examples/robots/planar2.yaml")
>>> model = modelgen.derive(robot)          # D, C, phi, Y, theta (SymPy)
>>> num = modelgen.numeric(model)           # CasADi-evaluated, numpy in and out
>>> results = modelgen.run_checks(model)    # Eqs. 4, 8, 12 at random states

The stages are subpackages, each importing only those before it: :mod:`.spec` (robot files) →
:mod:`.derivation` → :mod:`.evaluation` → :mod:`.emit` (C code) → :mod:`.fmu` → :mod:`.generate`
and :mod:`.cli`.  See docs/architecture.md.
"""

from .derivation import SymbolicModel, derive
from .errors import InputError, RobotSpecError, TableError
from .evaluation import (
    ModelCheckError,
    base_parameters,
    latex_report,
    numeric,
    run_checks,
    summary_dict,
)
from .package import __version__
from .spec import Actuator, Inertial, Joint, Parameter, RobotSpec, load_robot

__all__ = [
    "Actuator",
    "Inertial",
    "InputError",
    "Joint",
    "ModelCheckError",
    "Parameter",
    "RobotSpec",
    "RobotSpecError",
    "SymbolicModel",
    "TableError",
    "__version__",
    "base_parameters",
    "derive",
    "latex_report",
    "load_robot",
    "numeric",
    "run_checks",
    "summary_dict",
]
