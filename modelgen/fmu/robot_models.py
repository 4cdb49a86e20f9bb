"""The derived models a robot's FMUs are built from: the robot as given and parametrized.

The plant and controller FMUs expose every inertial and actuator number as a parameter, so they are
built from ``derive(parametrize(robot))``; a robot with ``regressor: lumped`` keeps its own θ in the
controllers' Y, from ``derive(robot)``, which also gives the C model functions of ``c/``.  Each is
derived once (:meth:`RobotModels.derive`) and handed to every component builder.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

from ..derivation import SymbolicModel, derive
from ..emit.model_functions import model_functions
from ..spec.parametrize import parametrize
from ..spec.robot import RobotSpec


@dataclass(frozen=True)
class RobotModels:
    """``model`` = derive(robot), ``parametrized`` = derive(parametrize(robot)) and their C model functions."""

    model: SymbolicModel
    parametrized: SymbolicModel

    @classmethod
    def derive(
        cls, robot: RobotSpec, model: SymbolicModel | None = None, progress: Callable[[int, int], None] | None = None
    ) -> RobotModels:
        """Derive both models of ``robot`` (``model``: derive(robot) if already at hand; ``progress``: of the
        parametrized derivation, see :func:`~modelgen.derivation.derive`)."""
        return cls(model or derive(robot), derive(parametrize(robot), progress=progress))

    @property
    def robot(self) -> RobotSpec:
        """The robot as given."""
        return self.model.robot

    @cached_property
    def functions(self) -> dict[str, str]:
        """C model functions of :attr:`model` (:func:`~modelgen.emit.model_functions.model_functions`)."""
        return model_functions(self.model)

    @cached_property
    def parametrized_functions(self) -> dict[str, str]:
        """C model functions of :attr:`parametrized`."""
        return model_functions(self.parametrized)
