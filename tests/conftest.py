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


def build_scenario_a_fmus(out: Path, extra: dict | None = None) -> Path:
    """The FMI 2 FMUs of scenario (a) (examples/systems/teleop_a_adaptive.yaml) built into ``out`` under the file
    names the system gives them, plus ``extra`` ({file stem: component}); returns ``out``."""
    from modelgen.fmu.bodies import slave_component
    from modelgen.fmu.build import build_fmu
    from modelgen.fmu.environment import environment_component
    from modelgen.fmu.operator import human_operator_component
    from modelgen.fmu.teleop_controllers import master_force_design_component, teleop_controller_component

    comps = {
        "teleop_operator_sine": human_operator_component("sine"),
        "teleop_master_force_design": master_force_design_component(),
        "teleop_adaptive_slave": teleop_controller_component("adaptive"),
        "teleop_slave_ft": slave_component(feedthrough=True),
        "teleop_environment_constant": environment_component("constant"),
        **(extra or {}),
    }
    for name, comp in comps.items():
        build_fmu(comp, 2, out / f"{name}.fmu")
    return out


def shipped_teleop_tree(root: Path, *names: str) -> Path:
    """A tree like the repository's under ``root``: the shipped teleoperation systems ``names`` (file names in
    examples/systems/, .yaml or .ssd) copied into examples/systems/, and the FMI 2 FMUs their YAML forms name built
    into generated/teleop/fmi2/ (so the files' relative FMU paths resolve as in the repository); returns the
    systems folder."""
    import shutil

    import yaml

    from modelgen.fmu.build import build_fmu
    from modelgen.fmu.teleop import teleop_components

    systems = root / "examples" / "systems"
    systems.mkdir(parents=True, exist_ok=True)
    fmus = root / "generated" / "teleop" / "fmi2"
    fmus.mkdir(parents=True, exist_ok=True)
    source = ROOT / "examples" / "systems"
    wanted: set[str] = set()
    for name in names:
        shutil.copy(source / name, systems / name)
        doc = yaml.safe_load((source / name).with_suffix(".yaml").read_text(encoding="utf-8"))
        wanted |= {Path(spec["fmu"]).stem for spec in doc["components"].values()}
    for comp in teleop_components():
        if comp.model_identifier in wanted and not (fmus / f"{comp.model_identifier}.fmu").exists():
            build_fmu(comp, 2, fmus / f"{comp.model_identifier}.fmu")
    return systems
