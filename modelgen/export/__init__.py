"""``modelgen export``: a controller's C code as a standalone library for a target, with its test vectors.

The library is the model core the controller FMU is built from (the same ``<id>.c``/``<id>.h``), its
robot's model functions and the runtime it needs, in double or single precision (``rt_real``), with
a Makefile, a CMake project and toolchain file, a README with the API, and a test program that
replays vectors recorded from the FMU in a closed loop (:mod:`.vectors`).  ``make -C DIR test``
builds it and runs it on the target: natively, under qemu-aarch64 or on QEMU's Cortex-M4 board.
"""

from __future__ import annotations

import hashlib
import json
import re
import shutil
import subprocess
import tempfile
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..emit.c_expr import literal
from ..errors import InputError
from ..fmu.build import CORE_RUNTIME, FMI_RUNTIME, runtime_files
from ..fmu.component import Component
from ..fmu.robot_models import RobotModels
from ..output import GENERATOR, MANIFEST, check_output_folder, replace_folder, staging_folder
from ..package import __version__, environment, read_template_file
from ..spec.load import load_robot
from .registry import CONTROLLERS, MANIPULATOR, TRAJECTORIES, component_of, needs_robot
from .targets import PRECISIONS, TARGETS, WARNINGS, Target
from .vectors import ExportFailure, Vectors, record

TOLERANCE = {"double": 1e-12, "single": 1e-4}
_RUNTIME_TEXT = {
    "rt_real.h": "`rt_real` (double, or float with `-DRT_SINGLE`), `RT()` literals, `rt_sin` & co.",
    "rt_fault": "the fault record the functions return",
    "rt_ode": "RK4 with held inputs and its sub-step count",
    "rt_adaptive": "norm and switching sigma (Eq. 19)",
    "rt_linalg": "Cholesky solve",
}


class ExportError(InputError):
    """A bad controller name, target or precision (one line naming the choices)."""


@dataclass(frozen=True)
class Export:
    """What :func:`export_controller` wrote."""

    folder: Path
    name: str  # the library's name (the FMU's model identifier)
    target: Target
    precision: str
    vectors: int


def _choice(field: str, value: str, choices) -> None:
    if value not in choices:
        raise ExportError("modelgen export", field, "one of " + ", ".join(choices), repr(value))


def _member(field: str) -> tuple[str, str]:
    group, member = field.split(".", 1)
    return group, member


def _literal(x: float) -> str:
    return repr(float(x))


def _flags(target: Target, precision: str) -> list[str]:
    flags = [*WARNINGS, "-O2", *target.arch]
    if precision == "single":
        flags += ["-DRT_SINGLE", "-Wdouble-promotion", "-Wfloat-conversion"]
    return [*flags, "-fstack-usage", "-I."]


def _sampling(name: str) -> str:
    if name in TRAJECTORIES:
        return "The outputs are exact functions of time: any dt gives the same samples of q_d, qd_d, qdd_d."
    return (
        "The law's states (estimates, filters, integrators) are integrated over each dt with the inputs "
        "held, exactly or by RK4 with sub-steps of at most `solver_step`, so another dt works as well; the "
        "closed loop, designed in continuous time, keeps its margins only while dt stays well below its time "
        "constants (the recorded dt is a safe choice)."
    )


def _stack(folder: Path, root: str) -> tuple[int | None, str]:
    """Worst stack of ``root`` and everything it calls, from GCC's -fcallgraph-info=su (.ci) files."""
    sizes: dict[str, int] = {}
    edges: dict[str, set[str]] = {}
    node = re.compile(r'node: \{ title: "([^"]+)" label: "[^"]*?\\n[^"]*?\\n(\d+) bytes')
    edge = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')
    for ci in folder.glob("*.ci"):
        text = ci.read_text(errors="replace")
        for m in node.finditer(text):
            sizes[m.group(1)] = max(sizes.get(m.group(1), 0), int(m.group(2)))
        for m in edge.finditer(text):
            edges.setdefault(m.group(1), set()).add(m.group(2))
    if root not in sizes:
        return None, "no call graph"
    external: set[str] = set()
    indirect = False

    def worst(f: str, seen: frozenset[str]) -> int:
        nonlocal indirect
        if f == "__indirect_call":  # a function pointer (the RK4 right-hand side): the deepest candidate
            indirect = True
            return max((worst(g, seen) for g in sizes if g not in seen), default=0)
        if f not in sizes:
            external.add(f)
            return 0
        below = [worst(g, seen | {f}) for g in edges.get(f, ()) if g not in seen]
        return sizes[f] + max(below, default=0)

    total = worst(root, frozenset())
    notes = ["an upper bound: a call through a pointer counted as the deepest function"] if indirect else []
    calls = sorted(external)
    notes.append(f"plus what the C library's {', '.join(calls)} use" if calls else "no C library call")
    return total, "; ".join(notes)


def _measure(files: dict[str, str], name: str, target: Target, precision: str) -> str:
    """Flash, RAM and worst stack of the library on ``target``, or why they were not measured."""
    compiler = shutil.which(target.cc)
    if compiler is None:
        return f"Not measured: `{target.cc}` was not found where this was exported (`make size` tells)."
    with tempfile.TemporaryDirectory(prefix="modelgen-size-") as tmp:
        folder = Path(tmp)
        for rel, text in files.items():
            (folder / rel).parent.mkdir(parents=True, exist_ok=True)
            (folder / rel).write_text(text)
        sources = sorted(p.name for p in folder.glob("*.c"))
        (folder / "probe.c").write_text(f'#include "{name}.h"\nchar instance_probe[sizeof({name}_Instance)];\n')
        flags = [*_flags(target, precision), "-fcallgraph-info=su"]
        proc = subprocess.run([compiler, *flags, "-c", *sources, "probe.c"], cwd=folder, capture_output=True, text=True)
        if proc.returncode != 0:
            raise ExportFailure(f"{target.cc} failed on the exported {name}:\n{proc.stderr.strip()}")
        tool = shutil.which(target.size)
        objects = [s[:-2] + ".o" for s in sources]
        text = data = bss = 0
        if tool:
            out = subprocess.run([tool, *objects], cwd=folder, capture_output=True, text=True, check=True).stdout
            for line in out.splitlines()[1:]:
                t, d, b = (int(x) for x in line.split()[:3])
                text, data, bss = text + t, data + d, bss + b
        nm = shutil.which(target.size.replace("size", "nm"))
        instance = None
        if nm:
            out = subprocess.run([nm, "-S", "probe.o"], cwd=folder, capture_output=True, text=True).stdout
            for line in out.splitlines():
                parts = line.split()
                if parts and parts[-1] == "instance_probe":
                    instance = int(parts[1], 16)
        stack, note = _stack(folder, f"{name}_step")
    version = subprocess.run([compiler, "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    lines = [
        f"Measured with `{version}` and the flags of the Makefile:",
        "",
        "| flash (text + data) | RAM of the library (data + bss) | one `" + name + "_Instance` | worst stack of "
        f"`{name}_step` |",
        "|---|---|---|---|",
        f"| {text + data} B | {data + bss} B | {instance if instance is not None else '?'} B | "
        f"{stack if stack is not None else '?'} B ({note}) |",
    ]
    return "\n".join(lines)


@dataclass(frozen=True)
class Recorded:
    """A controller's component and its test vectors: what every target's export is written from."""

    name: str
    component: Component
    vectors: Vectors


def export_controller(
    name: str,
    robot: str | Path | None = None,
    target: str = "host",
    precision: str = "double",
    out: str | Path | None = None,
    progress: Callable[[str], None] | None = None,
    lock: Mapping[str, float] | None = None,
    tip: str | None = None,
) -> Export:
    """Export controller ``name`` (one of :data:`~.registry.CONTROLLERS`) for ``target`` into ``out``;
    ``lock``/``tip`` select the arm of a URDF robot (:func:`~modelgen.spec.load_robot`)."""
    check_choices(name, target, precision)
    if out is not None:
        check_output_folder(out)  # before the closed loop is co-simulated
    recorded = prepare(name, robot, progress, lock, tip)
    return write_export(recorded, target, precision, out, progress)


def check_choices(name: str, target: str, precision: str) -> None:
    """One ExportError line naming the choices for a bad controller name, target or precision."""
    _choice("CONTROLLER", name, CONTROLLERS)
    _choice("--target", target, tuple(TARGETS))
    _choice("--precision", precision, PRECISIONS)
    spec = TARGETS[target]
    if precision not in spec.precisions:
        raise ExportError("modelgen export", "--precision", f"{' or '.join(spec.precisions)} for {target}", precision)


def prepare(
    name: str,
    robot: str | Path | None = None,
    progress: Callable[[str], None] | None = None,
    lock: Mapping[str, float] | None = None,
    tip: str | None = None,
) -> Recorded:
    """The component of controller ``name`` and its vectors, recorded from its FMU in the closed loop."""
    say = progress or (lambda _msg: None)
    _choice("CONTROLLER", name, CONTROLLERS)
    models = None
    if needs_robot(name):
        if robot is None:
            raise ExportError("modelgen export", "--robot", f"a robot file for {name}", "none")
        say(f"deriving {robot}")
        models = RobotModels.derive(load_robot(robot, lock=lock, tip=tip))
    elif robot is not None:
        raise ExportError("modelgen export", "--robot", f"no robot for {name} (a 1-DOF teleoperation law)", str(robot))
    component = component_of(name, models)
    if not component.precision_generic:
        raise ExportError("modelgen export", "CONTROLLER", "a controller whose core is precision-generic", name)
    say(f"recording the test vectors of {component.model_identifier} in a closed loop")
    return Recorded(name, component, record(name, component, models))


def write_export(
    recorded: Recorded,
    target: str = "host",
    precision: str = "double",
    out: str | Path | None = None,
    progress: Callable[[str], None] | None = None,
) -> Export:
    """Write the export of ``recorded`` for ``target`` in ``precision`` into ``out`` (atomically)."""
    say = progress or (lambda _msg: None)
    check_choices(recorded.name, target, precision)
    spec = TARGETS[target]
    name, component, vectors = recorded.name, recorded.component, recorded.vectors
    lib = component.model_identifier
    default = Path("generated") / "export" / f"{lib}-{target}-{precision}"
    folder = check_output_folder(out if out is not None else default)
    files = _files(name, component, vectors, spec, precision)
    files["README.md"] = (
        environment()
        .get_template("export/README.md.j2")
        .render(**_readme_context(name, component, vectors, spec, precision, files))
    )
    manifest = {
        "generator": f"{GENERATOR} {__version__}",
        "export": {"controller": name, "library": lib, "target": target, "precision": precision},
        "outputs": {rel: hashlib.sha256(text.encode()).hexdigest() for rel, text in sorted(files.items())},
    }
    files[MANIFEST] = json.dumps(manifest, indent=2, sort_keys=True) + "\n"
    tmp = staging_folder(folder)
    try:
        for rel, text in sorted(files.items()):
            (tmp / rel).parent.mkdir(parents=True, exist_ok=True)
            (tmp / rel).write_text(text)
        replace_folder(tmp, folder)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    say(f"done: {folder}")
    return Export(folder, lib, spec, precision, len(vectors.outputs))


def _library_files(component: Component) -> dict[str, str]:
    """The core's sources and the runtime files it needs (not the FMI layer's)."""
    return {**component.sources, **runtime_files({*CORE_RUNTIME, *component.runtime} - set(FMI_RUNTIME))}


def _files(name: str, component: Component, vectors: Vectors, target: Target, precision: str) -> dict[str, str]:
    lib = component.model_identifier
    env = environment()
    files = _library_files(component)
    variables = {v.name: v for v in component.variables}
    parameters = []
    for pname, value in sorted(vectors.parameters.items()):
        v = variables.get(pname)
        if v is None or v.causality != "parameter":
            raise ExportFailure(f"{lib}: the recording loop sets {pname!r}, which is no parameter of the law")
        parameters.append((_member(v.field)[1], _literal(value)))
    inputs = [_member(variables[i].field)[1] for i in vectors.input_names]
    outputs = [(*_member(variables[o].field), k) for k, o in enumerate(vectors.output_names)]
    scale = np.maximum(np.abs(vectors.outputs).max(axis=0), 1e-9)
    context = {
        "name": lib,
        "robot_prefix": lib[: len(lib) - len(name)],
        "loop": vectors.loop,
        "n_vectors": len(vectors.outputs),
        "step": _literal(vectors.step),
        "input_names": vectors.input_names,
        "output_names": vectors.output_names,
        "scale": [literal(s) for s in scale],
        "inputs": [[literal(x) for x in row] for row in vectors.inputs],
        "outputs": [[literal(x) for x in row] for row in vectors.outputs],
    }
    files["test/vectors.h"] = env.get_template("export/vectors.h.j2").render(context)
    first_y = next(member for group, member, _ in outputs if group == "y")
    files[f"test/test_{lib}.c"] = env.get_template("export/test_main.c.j2").render(
        name=lib,
        parameters=parameters,
        inputs=inputs,
        outputs=outputs,
        first_output=first_y,
        timing=target.timing,
        tolerance_double=_literal(TOLERANCE["double"]),
        tolerance_single=_literal(TOLERANCE["single"]),
    )
    sources = sorted(f for f in files if f.endswith(".c") and "/" not in f)
    board = ["board/startup.c"] if target.board else []
    test_program = f"test_{lib}{target.executable}"
    common = {
        "name": lib,
        "robot_prefix": lib[: len(lib) - len(name)],
        "target": target,
        "precision": precision,
        "version": __version__,
        "sources": sources,
        "warnings": WARNINGS,
        "board_sources": board,
    }
    files["Makefile"] = env.get_template("export/Makefile.j2").render(
        **common,
        cflags=" ".join(_flags(target, precision)),
        ldflags=" ".join(target.ldflags),
        test_program=test_program,
        run=target.run.format(exe=test_program),
        run_where=_where(target),
        timing=target.timing,
    )
    files["CMakeLists.txt"] = env.get_template("export/CMakeLists.txt.j2").render(**common)
    files[f"toolchain-{target.name}.cmake"] = env.get_template("export/toolchain.cmake.j2").render(target=target)
    if target.board:
        for f in ("startup.c", "mps2_an386.ld"):
            files[f"board/{f}"] = read_template_file(f"export/board/{f}")
    return files


def _where(target: Target) -> str:
    return {"host": "natively", "aarch64-linux": "under qemu-aarch64", "cortex-m4f": "on QEMU's mps2-an386 board"}[
        target.name
    ]


def _readme_context(
    name: str, component: Component, vectors: Vectors, target: Target, precision: str, files: dict[str, str]
) -> dict:
    lib = component.model_identifier

    def rows(causality: str) -> list[dict]:
        out = []
        for v in component.variables:
            if v.causality != causality:
                continue
            group, member = _member(v.field)
            shown = member if causality in ("parameter", "input") else f"{group}.{member}"
            start = _literal(v.start) if v.start is not None else ""
            out.append({"member": shown, "start": start, "description": v.description, "unit": v.unit})
        return out

    support = []  # (files shown, what): a header and its source on one row
    stems = sorted({f.rsplit(".", 1)[0] for f in files if "/" not in f and f.endswith((".c", ".h"))} - {lib})
    for stem in stems:
        shown = ", ".join(f"`{stem}{ext}`" for ext in (".h", ".c") if f"{stem}{ext}" in files)
        what = _RUNTIME_TEXT.get(f"{stem}.h", _RUNTIME_TEXT.get(stem, "the robot's model functions (D, phi, h, Y)"))
        support.append((shown, what))
    return {
        "name": lib,
        "robot_prefix": lib[: len(lib) - len(name)],
        "title": component.description,
        "version": __version__,
        "target": target,
        "precision": precision,
        "source": component.source,
        "support": support,
        "n_vectors": len(vectors.outputs),
        "loop": vectors.loop,
        "step": _literal(vectors.step),
        "sampling": _sampling(name),
        "parameters": rows("parameter"),
        "inputs": rows("input"),
        "outputs": rows("output"),
        "tolerance": f"{TOLERANCE[precision]:.0e}",
        "run_where": _where(target),
        "cflags": " ".join(_flags(target, precision)),
        "size_text": _measure(files, lib, target, precision),
    }


__all__ = [
    "CONTROLLERS",
    "MANIPULATOR",
    "TARGETS",
    "Export",
    "ExportError",
    "ExportFailure",
    "Recorded",
    "export_controller",
    "prepare",
    "write_export",
]
