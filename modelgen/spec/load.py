"""Pick the loader from the file name: ``.yaml``/``.yml`` or ``.urdf``."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import sympy as sp

from ..errors import RobotSpecError
from .robot import RobotSpec
from .urdf import load_urdf
from .yaml_robot import load_yaml_robot


def load_robot(path: str | Path, gravity: tuple[float, float, float] | None = None) -> RobotSpec:
    """Load a robot description and validate it.

    ``.yaml``/``.yml`` files follow the schema in README.md; ``.urdf`` files
    are imported as serial chains (:mod:`modelgen.spec.urdf`).  ``gravity``
    overrides the gravity vector (URDF default (0, 0, −9.81)).
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in (".yaml", ".yml"):
        robot = load_yaml_robot(path)
        if gravity is not None:
            robot = replace(robot, gravity=tuple(sp.nsimplify(g) for g in gravity))
        return robot
    if suffix == ".urdf":
        return load_urdf(path, gravity=gravity)
    raise RobotSpecError(str(path), "<file>", "a .yaml, .yml or .urdf file", path.suffix or "no suffix")
