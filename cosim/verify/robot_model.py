"""The robot's model at an operating point, from ``modelgen linearize`` run as a tool.

``cosim`` does not import ``modelgen`` (what passes between them is files): the checks that need the robot's
dynamics — D(q), φ(q), ∂φ/∂q, the motor constants and the CasADi linearisation A, B of the forward dynamics —
run ``python -m modelgen linearize ROBOT --q ... --json`` and read its JSON.  Results are cached per call.
"""

from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Mapping, Sequence
from functools import lru_cache
from pathlib import Path

import numpy as np


class RobotModelError(RuntimeError):
    """``modelgen linearize`` failed (its message is kept)."""


@lru_cache(maxsize=256)
def _linearize(robot: str, q: tuple[float, ...], overrides: tuple[tuple[str, float], ...]) -> str:
    cmd = [sys.executable, "-m", "modelgen", "linearize", robot, "--q", *map(repr, q)]
    for name, value in overrides:
        cmd += ["--set", f"{name}={value!r}"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RobotModelError(f"modelgen linearize {robot}: {proc.stderr.strip() or proc.returncode}")
    return proc.stdout


def operating_point(robot: Path, q: Sequence[float], overrides: Mapping[str, float] | None = None) -> dict:
    """The JSON of ``modelgen linearize`` at rest at ``q`` (arrays as numpy arrays)."""
    key = tuple(sorted((overrides or {}).items()))
    data = json.loads(_linearize(str(robot), tuple(float(x) for x in q), key))
    for name in ("q", "tau", "D", "phi", "dphi_dq", "J", "B_bar", "A", "B", "B_voltage"):
        if data.get(name) is not None:
            data[name] = np.asarray(data[name], dtype=float)
    return data
