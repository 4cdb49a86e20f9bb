"""Pick the loader from the file name: ``.yaml``/``.yml`` or ``.urdf``."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path

import sympy as sp

from ..errors import RobotSpecError
from .robot import RobotSpec
from .urdf import load_urdf
from .yaml_robot import load_yaml_robot


def load_robot(
    path: str | Path,
    gravity: tuple[float, float, float] | None = None,
    lock: Mapping[str, float] | None = None,
    tip: str | None = None,
) -> RobotSpec:
    """Load a robot description and validate it.

    ``.yaml``/``.yml`` files follow the schema in README.md; ``.urdf`` files
    are imported as serial chains (:mod:`modelgen.spec.urdf`).  ``gravity``
    overrides the gravity vector (URDF default (0, 0, −9.81)).  ``lock``
    (``{"joint": value}``) and ``tip`` (a link name) select the arm of a larger
    URDF and freeze the rest (their mass merged); see :func:`~modelgen.spec.urdf.load_urdf`.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in (".yaml", ".yml"):
        if lock or tip is not None:
            option = "--lock" if lock else "--tip"
            raise RobotSpecError(str(path), option, "a URDF robot (a YAML robot file is one chain already)", option)
        robot = load_yaml_robot(path)
        if gravity is not None:
            robot = replace(robot, gravity=tuple(sp.nsimplify(g) for g in gravity))
        return robot
    if suffix == ".urdf":
        return load_urdf(path, gravity=gravity, lock=lock, tip=tip)
    raise RobotSpecError(str(path), "<file>", "a .yaml, .yml or .urdf file", path.suffix or "no suffix")
