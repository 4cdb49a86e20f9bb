"""Shared fixtures: example paths and derived models (derived once per session)."""

from __future__ import annotations

from pathlib import Path

import pytest

import modelgen

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples" / "robots"


@pytest.fixture(scope="session")
def planar2():
    """The paper's two-link arm, derived."""
    return modelgen.derive(modelgen.load_robot(EXAMPLES / "planar2.yaml"))


@pytest.fixture(scope="session")
def check_fmus(tmp_path_factory) -> Path:
    """The FMU folder of ``cosim check`` as ``make check-fmus`` lays it out, built once per session (FMI 2):
    ``teleop/fmi2/<id>.fmu`` (every teleoperator FMU) and ``<robot>/fmi2/<id>.fmu`` for the robots the checks use."""
    from modelgen.generate import generate, generate_teleop

    root = tmp_path_factory.mktemp("check_fmus")
    generate_teleop(root / "teleop", fmi="2")
    for robot in CHECK_ROBOTS:
        generate(EXAMPLES / f"{robot}.yaml", root / robot, fmi="2")
    return root


#: the robots whose FMUs ``cosim check`` co-simulates (``make check-fmus`` builds the same)
CHECK_ROBOTS = ("planar2", "planar2_motors", "planar2_sine", "rotor1")
