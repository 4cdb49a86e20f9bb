"""Render, compile and pack a :class:`~.component.Component` as an FMU.

The generic layer (``templates/fmu``: fmu_core, fmi2_functions, fmi3_functions)
is the same for every FMU; only config.h, variables.c, model.c, the model
description and the resource files (``resources/``, e.g. a force table) come
from the component.  Output is reproducible: the GUID/instantiation token is
a hash of the content (resources included), zip entries are sorted with fixed
timestamps and permissions, and files are written to a temporary path and
renamed into place.
"""

from __future__ import annotations

import hashlib
import importlib.resources
import os
import re
import shlex
import shutil
import subprocess
import tempfile
import zipfile
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from ..package import __version__, environment, read_template_file
from .component import CAUSALITIES, UNITS, VARIABILITIES, Component

#: The generic FMI layer (templates/fmu, verbatim) and the official headers of the standard (FMPy's c-code/).
GENERIC = {
    2: ("fmu_core.h", "fmu_core.c", "fmi2_functions.c"),
    3: ("fmu_core.h", "fmu_core.c", "fmi3_functions.c"),
}
STANDARD_HEADERS = {
    2: ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"),
    3: ("fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h"),
}
#: Runtime files (templates/runtime/<name>.c and .h) every model core needs (its faults, its real type), and those
#: only the FMI layer needs (text for its messages); an FMU carries both, an exported core the first.
CORE_RUNTIME = ("rt_fault", "rt_real")
FMI_RUNTIME = ("rt_text",)
RUNTIME_ALWAYS = CORE_RUNTIME + FMI_RUNTIME
HEADER_ONLY = ("rt_real",)


def runtime_files(names: Iterable[str]) -> dict[str, str]:
    """``{"<name>.h": text, "<name>.c": text}`` of the runtime files ``names`` (in name order; no .c for a
    header-only one)."""
    files = {}
    for name in sorted(set(names)):
        files[f"{name}.h"] = read_template_file(f"runtime/{name}.h")
        if name not in HEADER_ONLY:
            files[f"{name}.c"] = read_template_file(f"runtime/{name}.c")
    return files


PLATFORM = {2: "linux64", 3: "x86_64-linux"}
CFLAGS = ["-std=c99", "-O2", "-fPIC", "-fvisibility=hidden", "-Wall", "-Wextra", "-Wpedantic", "-Werror"]
ZIP_DATE = (1980, 1, 1, 0, 0, 0)
_RESOURCE_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.-]*(/[A-Za-z0-9_][A-Za-z0-9_.-]*)*$")


class BuildError(RuntimeError):
    """The C compiler rejected the generated sources (message holds its output)."""


def _number(x: float) -> str:
    return repr(float(x))


@dataclass(frozen=True)
class Rendered:
    """All text files of one FMU (path inside the zip → content), and its resource files (bytes)."""

    files: dict[str, str]
    token: str
    resources: dict[str, bytes] = field(default_factory=dict)  # "resources/<name>" -> content


def render(component: Component, fmi_version: int) -> Rendered:
    """Render the sources and the model description of ``component``."""
    for name in component.resources:
        if not _RESOURCE_NAME.fullmatch(name) or ".." in name.split("/"):
            raise ValueError(f"{component.model_identifier}: resource name {name!r} is not a plain relative path")
    env = environment()
    index = {v.name: k for k, v in enumerate(component.variables)}
    variables = []
    for k, v in enumerate(component.variables):
        variables.append(
            {
                "vr": k,
                "name": v.name,
                "field": v.field,
                "causality": v.causality,
                "variability": v.variability,
                "initial": v.initial,
                "start": v.start,
                "start_text": _number(v.start) if v.start is not None else "",
                "unit": v.unit,
                "description": v.description,
                "c_causality": CAUSALITIES[v.causality],
                "c_variability": VARIABILITIES[v.variability],
                "dependency_indices": " ".join(str(index[d] + 1) for d in v.depends_on),
                "dependency_vrs": " ".join(str(index[d]) for d in v.depends_on),
            }
        )
    outputs = [v for v in variables if v["causality"] == "output"]
    initial_unknowns = [v for v in outputs if v["initial"] in (None, "approx", "calculated")]
    used_units = sorted({v.unit for v in component.variables if v.unit})
    units = [{"name": u, "base": UNITS[u]} for u in used_units]
    glue = env.get_template(component.glue_template).render(
        model_identifier=component.model_identifier,
        core=component.core,
        outputs_follow_inputs=component.outputs_follow_inputs,
        update_reads_outputs=component.update_reads_outputs,
        **component.glue_context,
    )
    per_model = {"model.c": glue, **component.sources}
    # The token hashes everything that defines the FMU except the token itself.
    digest = hashlib.sha256()
    for name in sorted(per_model):
        digest.update(name.encode() + b"\0" + per_model[name].encode() + b"\0")
    for v in variables:
        digest.update(repr(sorted(v.items())).encode())
    for name in sorted(component.resources):
        digest.update(b"resources/" + name.encode() + b"\0" + component.resources[name] + b"\0")
    digest.update(component.model_identifier.encode())
    h = digest.hexdigest()
    token = f"{{{h[0:8]}-{h[8:12]}-{h[12:16]}-{h[16:20]}-{h[20:32]}}}"
    context = {
        "model_identifier": component.model_identifier,
        "token": token,
        "description": component.description,
        "source": component.source,
        "version": __version__,
        "core": component.core,
        "variables": variables,
        "outputs": outputs,
        "initial_unknowns": initial_unknowns,
        "units": units,
        "stop_time": _number(component.stop_time),
        "step_size": _number(component.step_size),
    }
    files = {f"sources/{name}": text for name, text in per_model.items()}
    files["sources/config.h"] = env.get_template("fmu/config.h.j2").render(context)
    files["sources/variables.c"] = env.get_template("fmu/variables.c.j2").render(context)
    for name in GENERIC[fmi_version]:
        files[f"sources/{name}"] = read_template_file(f"fmu/{name}")
    for name, text in runtime_files({*RUNTIME_ALWAYS, *component.runtime}).items():
        files[f"sources/{name}"] = text
    for name in STANDARD_HEADERS[fmi_version]:
        files[f"sources/{name}"] = standard_header(name)
    context["c_files"] = sorted(n.split("/", 1)[1] for n in files if n.startswith("sources/") and n.endswith(".c"))
    files["modelDescription.xml"] = env.get_template(f"fmu/fmi{fmi_version}_model_description.xml.j2").render(context)
    if fmi_version == 3:
        files["sources/buildDescription.xml"] = env.get_template("fmu/fmi3_build_description.xml.j2").render(context)
    resources = {f"resources/{name}": data for name, data in component.resources.items()}
    return Rendered(files, token, resources)


def standard_header(name: str) -> str:
    """An official FMI 2.0 / 3.0 header, as FMPy ships it (``fmpy/c-code``)."""
    return (importlib.resources.files("fmpy") / "c-code" / name).read_text(encoding="utf-8")


_OBJECTS: dict[str, bytes] = {}  # compiled object files by content hash, for this process
_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.MULTILINE)


def c_compiler(compiler: str | None = None) -> list[str]:
    """The C compiler command: ``compiler``, else the ``CC`` environment variable, else ``gcc``
    (``CC`` may carry arguments, e.g. ``"ccache clang"``)."""
    command = shlex.split(compiler or os.environ.get("CC") or "gcc")
    if not command:
        raise BuildError("the C compiler command (CC) is empty")
    return command


def _object_key(name: str, sources: dict[str, str], compiler: str) -> str:
    """Hash of a .c file, the local headers it includes (transitively) and the flags."""
    digest = hashlib.sha256(" ".join([compiler, *CFLAGS]).encode())
    seen: set[str] = set()
    stack = [name]
    while stack:
        current = stack.pop()
        if current in seen or current not in sources:
            continue
        seen.add(current)
        digest.update(current.encode() + b"\0" + sources[current].encode() + b"\0")
        stack.extend(_INCLUDE.findall(sources[current]))
    return digest.hexdigest()


def compile_sources(files: dict[str, str], model_identifier: str, compiler: str | None = None) -> bytes:
    """Compile the ``sources/`` of an FMU into a shared library; return its bytes.

    Each .c file is compiled separately; object files whose source and headers
    are unchanged are reused within the process (the robot's model functions
    are shared by all its FMUs), then everything is linked.
    """
    command = c_compiler(compiler)
    found = shutil.which(command[0])
    if found is None:
        raise BuildError(f"C compiler {command[0]!r} not found (set CC to the compiler to use)")
    cc = [found, *command[1:]]
    compiler = " ".join(command)
    sources = {name.split("/", 1)[1]: text for name, text in files.items() if name.startswith("sources/")}
    with tempfile.TemporaryDirectory(prefix="modelgen-build-") as tmp:
        src = Path(tmp) / "sources"
        src.mkdir()
        for name, text in sources.items():
            (src / name).write_text(text)
        objects = []
        for name in sorted(n for n in sources if n.endswith(".c")):
            key = _object_key(name, sources, compiler)
            obj = src / (name[:-2] + ".o")
            if key not in _OBJECTS:
                cmd = [*cc, *CFLAGS, "-c", f"-ffile-prefix-map={tmp}=.", "-I.", name, "-o", obj.name]
                proc = subprocess.run(cmd, cwd=src, capture_output=True, text=True)
                if proc.returncode != 0:
                    raise BuildError(f"{compiler} failed on {model_identifier}/{name}:\n{proc.stderr.strip()}")
                _OBJECTS[key] = obj.read_bytes()
            else:
                obj.write_bytes(_OBJECTS[key])
            objects.append(obj.name)
        out = f"{model_identifier}.so"
        cmd = [*cc, "-shared", "-fPIC", *objects, "-o", out, "-lm"]
        proc = subprocess.run(cmd, cwd=src, capture_output=True, text=True)
        if proc.returncode != 0:
            raise BuildError(f"{compiler} could not link {model_identifier}:\n{proc.stderr.strip()}")
        return (src / out).read_bytes()


def write_zip(entries: dict[str, bytes], path: Path) -> None:
    """Deterministic zip: sorted entries, fixed dates and permissions, atomic rename."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    os.close(fd)
    try:
        with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_DEFLATED) as zf:
            for name in sorted(entries):
                info = zipfile.ZipInfo(name, date_time=ZIP_DATE)
                info.compress_type = zipfile.ZIP_DEFLATED
                info.external_attr = (0o755 if name.endswith(".so") else 0o644) << 16
                info.create_system = 3
                zf.writestr(info, entries[name])
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def build_fmu(component: Component, fmi_version: int, path: Path, compiler: str | None = None) -> Path:
    """Render, compile and pack ``component`` as an FMI ``fmi_version`` FMU at ``path``."""
    if fmi_version not in (2, 3):
        raise ValueError("fmi_version must be 2 or 3")
    rendered = render(component, fmi_version)
    binary = compile_sources(rendered.files, component.model_identifier, compiler)
    entries = {name: text.encode() for name, text in rendered.files.items()}
    entries.update(rendered.resources)
    entries[f"binaries/{PLATFORM[fmi_version]}/{component.model_identifier}.so"] = binary
    write_zip(entries, Path(path))
    return Path(path)
