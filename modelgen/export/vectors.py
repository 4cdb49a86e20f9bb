"""Test vectors of an exported controller: its inputs and outputs recorded from its FMU in a closed loop.

The loop (:mod:`.registry`) is written as a system file and co-simulated by ``cosim run`` — the
co-simulation engine, run as a tool (``modelgen`` and ``cosim`` are independent packages: what passes
between them is files).  Every communication point gives one vector: the inputs the controller FMU
was given and the outputs it returned, with the parameters the loop set.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from ..fmu.build import build_fmu
from ..fmu.component import Component
from ..fmu.robot_models import RobotModels
from ..package import examples
from .registry import MANIPULATOR, TELEOP, TRAJECTORIES, builders

CONTROLLER = "controller"


class ExportFailure(RuntimeError):
    """An export could not be made: the closed loop failed, or the target's compiler rejected the code."""


class VectorError(ExportFailure):
    """The closed loop could not be co-simulated (the message holds cosim's)."""


@dataclass(frozen=True)
class Vectors:
    """``inputs[k, i]`` and ``outputs[k, j]`` at the communication points t_k = k·step (FMU variable order)."""

    step: float
    inputs: np.ndarray
    outputs: np.ndarray
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]
    parameters: dict[str, float]  # FMU parameter name -> value set by the loop (the others: their start)
    loop: str  # what was co-simulated, for the README


def _manipulator_loop(name: str, models: RobotModels, controller: str) -> tuple[dict, str]:
    """Plant, sine trajectory and controller of the robot, as ``examples/systems/planar2_slotine_li.yaml``."""
    robot = models.robot
    n = robot.dof
    amplitude = {f"amplitude[{i + 1}]": 0.5 / (i + 1) for i in range(n)}
    omega = {f"omega[{i + 1}]": float(i + 1) for i in range(n)}
    components = {
        "trajectory": {"fmu": f"{robot.name}_trajectory_sine.fmu", "parameters": {**amplitude, **omega}},
        CONTROLLER: {"fmu": controller},
        "plant": {"fmu": f"{robot.name}_plant.fmu", "parameters": {f"q0[{i + 1}]": 0.2 * (-1) ** i for i in range(n)}},
    }
    connections = []
    for i in range(1, n + 1):
        for signal in ("q_d", "qd_d", "qdd_d"):
            connections.append([f"trajectory.{signal}[{i}]", f"{CONTROLLER}.{signal}[{i}]"])
        connections += [[f"plant.q[{i}]", f"{CONTROLLER}.q[{i}]"], [f"plant.qd[{i}]", f"{CONTROLLER}.qd[{i}]"]]
        connections.append([f"{CONTROLLER}.tau[{i}]", f"plant.tau[{i}]"])
    system = {"name": f"export_{name}", "step": 0.001, "stop_time": 1.0, "components": components}
    system["connections"] = connections
    text = f"the {robot.name} plant tracking q_d,i = 0.5/i sin(i t) from q0,i = ±0.2 rad"
    return system, text


#: Event times of the recordings a quarter step off the sample points: a sample exactly at a switching time
#: falls on either side by the last bit of the time, which a recording should not depend on.
OFFSET = 0.00025


def _trajectory_loop(name: str, controller: str, kind: str) -> tuple[dict, str]:
    timing = {
        "cubic": {"t_start": 0.1 + OFFSET, "T": 1.5},
        "quintic": {"t_start": 0.1 + OFFSET, "T": 1.5},
        "lspb": {"t_start": 0.1 + OFFSET, "T": 1.5},
        "via": {"t_via[1]": 0.1 + OFFSET, "t_via[2]": 0.8 + OFFSET, "t_via[3]": 1.5 + OFFSET},
        "sine": {},
    }[kind]
    components = {CONTROLLER: {"fmu": controller, "parameters": timing}}
    system = {"name": f"export_{name}", "step": 0.001, "stop_time": 2.0, "components": components}
    shown = ", ".join(f"{k} = {v:g}" for k, v in timing.items())
    return system, "the generator alone over 2 s" + (f" ({shown})" if shown else "")


def _teleop_loop(name: str, controller: str) -> tuple[dict, str, str]:
    spec = TELEOP[name]
    doc = yaml.safe_load((examples() / "systems" / f"{spec.scenario}.yaml").read_text(encoding="utf-8"))
    for cname, comp in doc["components"].items():
        comp["fmu"] = controller if cname == spec.component else Path(comp["fmu"]).name
        comp.setdefault("parameters", {})
        comp["parameters"].update(spec.overrides.get(cname, {}))
    doc["name"] = f"export_{name}"
    doc["stop_time"] = 1.0
    text = f"the shipped scenario {spec.scenario} (examples/systems/{spec.scenario}.yaml) over 1 s"
    if spec.overrides:
        text += ", " + "; ".join(f"{c}: {p}" for c, p in spec.overrides.items())
    if spec.swap:
        text += f", with this law in place of its {spec.component}"
    return doc, text, spec.component


def record(name: str, component: Component, models: RobotModels | None) -> Vectors:
    """Co-simulate the loop of controller ``name`` with ``component``'s FMU and return the vectors."""
    fmu_name = f"{component.model_identifier}.fmu"
    if name in MANIPULATOR:
        system, text = _manipulator_loop(name, models, fmu_name)
        who = CONTROLLER
    elif name in TRAJECTORIES:
        system, text = _trajectory_loop(name, fmu_name, name.removeprefix("trajectory_"))
        who = CONTROLLER
    else:
        system, text, who = _teleop_loop(name, fmu_name)
    table = builders(models)
    inputs = [v.name for v in component.variables if v.causality == "input"]
    outputs = [v.name for v in component.variables if v.causality == "output"]
    # the controller's own inputs, read back from its FMU: inside an algebraic loop (the four-channel
    # scenario) the sources' outputs move on by the loop tolerance after the controller was evaluated
    mine = {f"{who}.{v}" for v in inputs + outputs}
    system["record"] = sorted(set(system.get("record", []) or []) | mine)
    with tempfile.TemporaryDirectory(prefix="modelgen-export-") as tmp:
        folder = Path(tmp)
        for comp in system["components"].values():
            target = folder / comp["fmu"]
            if not target.exists():
                made = component if comp["fmu"] == fmu_name else table[Path(comp["fmu"]).stem]()
                build_fmu(made, 2, target)
        path = folder / "system.yaml"
        path.write_text(yaml.safe_dump(system, sort_keys=False))
        cmd = [sys.executable, "-m", "cosim", "run", str(path), "--out", str(folder / "out"), "--quiet"]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            raise VectorError(f"{name}: the closed loop failed: {proc.stderr.strip()}")
        data = np.load(folder / "out" / f"{system['name']}.npz")
        names = [str(n) for n in data["names"]]
        values = np.asarray(data["values"], dtype=float)

    def column(var: str) -> np.ndarray:
        return values[:, names.index(f"{who}.{var}")]

    u = np.column_stack([column(i) for i in inputs]) if inputs else None
    y = np.column_stack([column(o) for o in outputs])
    parameters = {str(k): float(v) for k, v in (system["components"][who].get("parameters") or {}).items()}
    return Vectors(
        step=float(system["step"]),
        inputs=u if u is not None else np.zeros((len(values), 0)),
        outputs=y,
        input_names=tuple(inputs),
        output_names=tuple(outputs),
        parameters=parameters,
        loop=text,
    )
