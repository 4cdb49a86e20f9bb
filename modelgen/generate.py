"""``modelgen generate``: C sources and FMUs of a robot, with a manifest.

Writes into ``DIR`` (default ``generated/<robot>/``)::

    c/<robot>_dynamics.c, c/<robot>_dynamics.h   model functions D, h, C, φ, Y, Y_b, forward and
                                                 inverse dynamics (C99)
    fmi2/<robot>_plant.fmu             the plant (Eqs. 3, 5, 50)
    fmi2/<robot>_<law>.fmu             controllers: pd, pd_gravity, inverse_dynamics, slotine_li, robust_sigma,
                                       robust_unmodeled_eq27|eq41|eq44
    fmi2/<robot>_trajectory_<kind>.fmu trajectory generators: cubic, quintic, lspb, via, sine
                                       (``--fmi both``: fmi2/ and fmi3/; else DIR/*.fmu)
    manifest.json                                   what was generated from what, with SHA-256 hashes

Everything is built in a temporary sibling folder and moved into place at the
end, so a failure leaves ``DIR`` as it was.  Generation is reproducible:
the same robot file gives byte-identical files.
"""

from __future__ import annotations

import hashlib
import json
import shutil
from collections.abc import Callable, Mapping
from pathlib import Path

from .derivation import derive
from .emit.model_functions import dynamics_files
from .evaluation.checks import ModelCheckError, run_checks
from .evaluation.numeric import numeric
from .fmu.build import build_fmu
from .fmu.controllers import LAWS, STRUCTURES, controller_component
from .fmu.joint_pd import joint_pd_component
from .fmu.plant import plant_component
from .fmu.robot_models import RobotModels
from .fmu.teleop import teleop_components
from .fmu.trajectory import KINDS, trajectory_component
from .output import GENERATOR, MANIFEST, check_output_folder, replace_folder, staging_folder
from .package import __version__
from .progress import progress_bar
from .spec.force_table import parse_force_table, read_table_bytes
from .spec.load import load_robot


def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _write_bundle(
    out: Path,
    components: list,
    fmi: str,
    say: Callable[[str], None],
    first_step: int,
    steps: int,
    files: dict[str, bytes] | None = None,
    manifest_head: dict | None = None,
) -> dict:
    """Build ``components`` (and write ``files``) into a temporary sibling of ``out``, add
    manifest.json with SHA-256 hashes, then replace ``out`` — nothing half-written is left behind."""

    versions = [2, 3] if fmi == "both" else [int(fmi)]
    files = dict(files or {})
    tmp = staging_folder(out)
    try:
        for rel, data in files.items():
            (tmp / rel).parent.mkdir(parents=True, exist_ok=True)
            (tmp / rel).write_bytes(data)
        for k, version in enumerate(versions):
            say(f"[{first_step + k}/{steps}] building {len(components)} FMI {version}.0 FMUs")
            for c in components:
                rel = f"fmi{version}/{c.model_identifier}.fmu"  # the same layout whatever ``fmi`` asks for
                build_fmu(c, version, tmp / rel)
                files[rel] = (tmp / rel).read_bytes()
        manifest = {
            "generator": f"{GENERATOR} {__version__}",
            **(manifest_head or {}),
            "fmi": fmi,
            "outputs": {rel: _sha256(data) for rel, data in sorted(files.items())},
        }
        (tmp / MANIFEST).write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n")
        replace_folder(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    say(f"done: {out}")
    return manifest


def generate(
    robot_path: str | Path,
    out_dir: str | Path | None = None,
    fmi: str = "both",
    progress: Callable[[str], None] | None = None,
    gravity: tuple[float, float, float] | None = None,
    lock: Mapping[str, float] | None = None,
    tip: str | None = None,
) -> dict:
    """Generate C code and FMUs for the robot at ``robot_path``; return the manifest.

    ``gravity``, ``lock`` and ``tip`` are those of :func:`~modelgen.spec.load_robot`; the manifest records them
    and the names mapped to C identifiers."""
    say = progress or (lambda _msg: None)
    if fmi not in ("2", "3", "both"):
        raise ValueError("fmi must be '2', '3' or 'both'")
    robot_path = Path(robot_path)
    robot = load_robot(robot_path, gravity=gravity, lock=lock, tip=tip)
    out = check_output_folder(out_dir if out_dir is not None else Path("generated") / robot.name)
    versions = [2, 3] if fmi == "both" else [int(fmi)]
    steps = 2 + len(versions)
    say(f"[1/{steps}] deriving {robot.name} ({robot.dof} joints)")
    with progress_bar(f"deriving {robot.name}", enabled=progress is not None) as tick:
        model = derive(robot, progress=tick)
    num = numeric(model)  # the checks' and the motor PD's default gains
    failed = [c for c in run_checks(model, samples=10, num=num) if not c.passed]
    if failed:
        raise ModelCheckError(f"{robot_path}: check '{failed[0].name}' failed; nothing generated")
    say(f"[2/{steps}] emitting C model functions and components")
    with progress_bar(f"deriving {robot.name}, parametrized", enabled=progress is not None) as tick:
        models = RobotModels.derive(robot, model, progress=tick)
    components = [plant_component(models)]
    if robot.has_actuators:  # driven by armature voltages, and the motor-angle PD of Eq. (47)
        components += [plant_component(models, voltage=True), joint_pd_component(models, num)]
    for law in LAWS:
        for structure in STRUCTURES if law == "robust_unmodeled" else ("eq27",):
            components.append(controller_component(models, law, structure))
    for kind in KINDS:
        components.append(trajectory_component(kind, robot.dof, name=f"{robot.name}_trajectory"))
    files = {f"c/{name}": text.encode() for name, text in dynamics_files(robot.name, models.functions).items()}
    head: dict = {"robot": robot.name, "source": {"path": robot_path.name, "sha256": _sha256(robot_path.read_bytes())}}
    options = {"gravity": list(gravity) if gravity else None, "lock": dict(sorted((lock or {}).items())), "tip": tip}
    if any(options.values()):
        head["load"] = options
    if robot.renamed:
        head["renamed"] = {original: safe for original, safe in robot.renamed}
    return _write_bundle(out, components, fmi, say, 3, steps, files, head)


def generate_teleop(
    out_dir: str | Path = Path("generated") / "teleop",
    fmi: str = "both",
    progress: Callable[[str], None] | None = None,
    operator_table: str | Path | None = None,
) -> dict:
    """Build the teleoperator component FMUs into ``out_dir`` (fmi2/, fmi3/) with a manifest.

    ``operator_table``: CSV file of ``teleop_operator_csv`` (see :func:`teleop_components`); it is read once and
    validated before anything is written.  The manifest's ``operator_table.sha256`` is that of the bytes read
    and validated (the input file as it was then, like ``source.sha256`` of :func:`generate`), not of the
    canonical ``resources/force_table.csv`` shipped in the FMU (covered by the FMU's own hash)."""
    if fmi not in ("2", "3", "both"):
        raise ValueError("fmi must be '2', '3' or 'both'")
    out = check_output_folder(out_dir)
    steps = 2 if fmi == "both" else 1
    head = {}
    table = None
    if operator_table is not None:
        data = read_table_bytes(operator_table)  # read once: what is validated is what is hashed
        table = parse_force_table(data, str(operator_table))
        head = {"operator_table": {"path": Path(operator_table).name, "sha256": _sha256(data)}}
    components = teleop_components(table)
    return _write_bundle(out, components, fmi, progress or (lambda _msg: None), 1, steps, None, head)
