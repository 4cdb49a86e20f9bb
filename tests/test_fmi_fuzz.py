"""FMI call-sequence fuzzing of every generated FMU kind, under ASan and UBSan.

A C driver per FMI version (``tests/fuzz/fmi2_fuzz.c``, ``tests/fuzz/fmi3_fuzz.c``) is compiled together with an
FMU's ``sources/`` (no dynamic loading) with ``-fsanitize=address,undefined``.  For a fixed seed it checks a
table of required statuses (DoStep before initialization, an unknown value reference, a non-tunable parameter
set after initialization, a NULL instance, ... must give an error), then runs random sequences of every function
of the FMI version, in any order whatever the state, with valid, unknown and repeated value references, counts
of 0 or more than there are variables, NaN, ±Inf, 1e308, denormals, -0, hostile step sizes and NULL pointers, on
1-12 instances at once; every call is timed (> 1 s fails) and the logger checks its arguments.  A sanitizer
report, a wrong status, a slow call or a leak makes the driver exit non-zero and print the sequence, its seed
and its calls.  The leak check runs 1,000 instantiate/free cycles per FMU with LeakSanitizer on.

The default suite runs a short fuzz (a few hundred sequences per FMU); ``make test-slow`` runs >= 10,000.
"""

from __future__ import annotations

import functools
import hashlib
import os
import re
import shutil
import subprocess
import tempfile
import time
import xml.etree.ElementTree as ET
import zipfile
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import pytest
from conftest import EXAMPLES

import modelgen
from modelgen.fmu.build import build_fmu
from modelgen.fmu.controllers import LAWS, STRUCTURES, controller_component
from modelgen.fmu.joint_pd import joint_pd_component
from modelgen.fmu.plant import plant_component
from modelgen.fmu.robot_models import RobotModels
from modelgen.fmu.teleop import teleop_components
from modelgen.fmu.trajectory import KINDS, trajectory_component

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")

FUZZ = Path(__file__).resolve().parent / "fuzz"
SANITIZE = ["-g", "-O1", "-fsanitize=address,undefined", "-fno-sanitize-recover=undefined", "-fno-omit-frame-pointer"]
CFLAGS = ["-std=c99", "-Wall", "-Wextra", *SANITIZE]
DRIVER_CFLAGS = [*CFLAGS, "-D_POSIX_C_SOURCE=200809L"]
ENV = {
    "ASAN_OPTIONS": "detect_leaks=1:abort_on_error=0:exitcode=23",
    "UBSAN_OPTIONS": "halt_on_error=1:print_stacktrace=1",
}
SEED = 20240601
SHORT_SEQUENCES = 400
LONG_SEQUENCES = 10_000
LEAK_CYCLES = 1_000
WORKERS = max(1, os.cpu_count() or 1)
_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.MULTILINE)


def components() -> list:
    """One component of every FMU kind: the manipulator FMUs of a robot with motors (plant, voltage-driven plant,
    motor PD, every controller law and structure, every trajectory kind) and every teleoperator FMU."""
    models = RobotModels.derive(modelgen.load_robot(EXAMPLES / "planar2_motors.yaml"))
    comps = [plant_component(models), plant_component(models, voltage=True), joint_pd_component(models)]
    for law in LAWS:
        for structure in STRUCTURES if law == "robust_unmodeled" else ("eq27",):
            comps.append(controller_component(models, law, structure))
    comps += [trajectory_component(kind, models.robot.dof, name="fuzz_trajectory") for kind in KINDS]
    comps += teleop_components()
    return comps


def variable_table(model_description: bytes, version: int) -> str:
    """The driver's variable table (fuzz_common.h) from modelDescription.xml."""
    root = ET.fromstring(model_description)
    lines = [f"token {root.get('guid' if version == 2 else 'instantiationToken')}"]
    model_variables = root.find("ModelVariables")
    assert model_variables is not None
    for v in model_variables:
        if version == 2:
            assert v.tag == "ScalarVariable"
            type_name = next(iter(v)).tag
        else:
            type_name = v.tag
        lines.append(
            f"var {v.get('valueReference')} {type_name} {v.get('causality', 'local')}"
            f" {v.get('variability', 'continuous')}"
        )
    return "\n".join(lines) + "\n"


@dataclass
class Fuzzer:
    """A driver compiled against one FMU's sources."""

    name: str
    version: int
    exe: Path
    table: Path
    resources: str  # FMI 2: file URI, FMI 3: directory path

    def run(self, sequences: int, *extra: str, seed: int = SEED, timeout: float = 600) -> subprocess.CompletedProcess:
        cmd = [str(self.exe), str(self.table), self.resources, str(seed), str(sequences), "--label", self.name]
        return subprocess.run(
            [*cmd, *extra], capture_output=True, text=True, timeout=timeout, env={**os.environ, **ENV}
        )


class Compiler:
    """Compiles with the sanitizers; object files are shared between FMUs when a source and the local headers it
    includes are the same (the generic runtime files, the FMI layer of the same model for FMI 2 and 3)."""

    def __init__(self, root: Path, objects: Path):
        self.root = root
        self.objects = objects
        self.objects.mkdir(parents=True, exist_ok=True)

    def _key(self, src: Path, flags: list[str], include: Path) -> str:
        digest = hashlib.sha256(" ".join(flags).encode())
        seen: set[str] = set()
        stack = [src.name]
        while stack:
            name = stack.pop()
            path = next((d / name for d in (src.parent, include) if (d / name).exists()), None)
            if name in seen or path is None:
                continue
            seen.add(name)
            text = path.read_text()
            digest.update(name.encode() + b"\0" + text.encode() + b"\0")
            stack.extend(_INCLUDE.findall(text))
        return digest.hexdigest()

    def compile(self, sources: list[Path], flags: list[str], include: Path) -> list[Path]:
        """The object files of ``sources``: those not cached yet are compiled by one gcc call (one file, one
        warning or error fails: the sources must compile warning-free with -Wall -Wextra)."""
        outs = [self.objects / f"{self._key(src, flags, include)}.o" for src in sources]
        missing = [(src, out) for src, out in zip(sources, outs, strict=True) if not out.exists()]
        if missing:
            with tempfile.TemporaryDirectory(dir=self.objects) as tmp:
                cmd = ["gcc", *flags, f"-I{include}", "-c", *(str(src) for src, _ in missing)]
                proc = subprocess.run(cmd, cwd=tmp, capture_output=True, text=True)
                assert proc.returncode == 0 and not proc.stderr.strip(), f"{include}: {proc.stderr}"
                for src, out in missing:
                    os.replace(Path(tmp) / f"{src.stem}.o", out)
        return outs

    def fuzzer(self, fmu: Path, version: int) -> Fuzzer:
        name = f"fmi{version}/{fmu.stem}"
        dest = self.root / fmu.stem
        with zipfile.ZipFile(fmu) as zf:
            zf.extractall(dest)
            table = dest / "variables.txt"
            table.write_text(variable_table(zf.read("modelDescription.xml"), version))
        src = dest / "sources"
        objects = self.compile(sorted(src.glob("*.c")), CFLAGS, src)
        # the driver includes only the standard headers: one object per FMI version
        objects += self.compile([FUZZ / f"fmi{version}_fuzz.c"], DRIVER_CFLAGS, src)
        exe = dest / "fuzz"
        proc = subprocess.run(
            ["gcc", *SANITIZE, *map(str, objects), "-o", str(exe), "-lm"], capture_output=True, text=True
        )
        assert proc.returncode == 0, f"{name}: link failed: {proc.stderr}"
        resources = dest / "resources"
        resources.mkdir(exist_ok=True)
        location = resources.as_uri() + "/" if version == 2 else str(resources) + os.sep
        return Fuzzer(name, version, exe, table, location)


@functools.cache
def _components() -> tuple:
    return tuple(components())


def prepare(root: Path, objects: Path, version: int) -> list[Fuzzer]:
    """Build every FMU kind for ``version`` and compile the driver against each (in parallel)."""
    compiler = Compiler(root, objects)

    def one(component) -> Fuzzer:
        fmu = build_fmu(component, version, root / "fmus" / f"fmi{version}" / f"{component.model_identifier}.fmu")
        return compiler.fuzzer(fmu, version)

    with ThreadPoolExecutor(WORKERS) as pool:
        return list(pool.map(one, _components()))


@pytest.fixture(scope="module")
def fuzzers(tmp_path_factory):
    """``fuzzers(version)``: the compiled drivers of every FMU kind, prepared once per version and process.  The
    object files are shared by the pytest-xdist workers of a session (content-addressed, written atomically)."""
    base = tmp_path_factory.getbasetemp()
    objects = (base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base) / "fmi_fuzz_objects"
    root = tmp_path_factory.mktemp("fmi_fuzz")
    prepared: dict[int, list[Fuzzer]] = {}

    def get(version: int) -> list[Fuzzer]:
        if version not in prepared:
            prepared[version] = prepare(root / f"fmi{version}", objects, version)
        return prepared[version]

    return get


def run_all(items: list[Fuzzer], sequences: int, *extra: str) -> list[str]:
    """Run every fuzzer (in parallel); the reports of those that failed."""

    def one(f: Fuzzer) -> str | None:
        try:
            proc = f.run(sequences, *extra)
        except subprocess.TimeoutExpired:
            return f"{f.name}: the driver did not finish (timeout)"
        if proc.returncode != 0:
            tail = (proc.stderr[-6000:] + "\n" + proc.stdout[-1000:]).strip()
            return f"{f.name}: exit status {proc.returncode}\n{tail}"
        return None

    with ThreadPoolExecutor(WORKERS) as pool:
        return [r for r in pool.map(one, items) if r is not None]


@pytest.mark.parametrize("version", [2, 3])
def test_short_fuzz_of_every_fmu_kind(fuzzers, version):
    """The required-status table and a few hundred random call sequences per FMU: no sanitizer report, no wrong
    status, no call over 1 s, nothing left allocated."""
    started = time.monotonic()
    items = fuzzers(version)
    failures = run_all(items, SHORT_SEQUENCES)
    assert not failures, "\n\n".join(failures)
    assert len(items) >= 40
    print(f"FMI {version}: {len(items)} FMUs x {SHORT_SEQUENCES} sequences in {time.monotonic() - started:.1f} s")


@pytest.mark.parametrize("version", [2, 3])
def test_instantiate_free_cycles_leak_nothing(fuzzers, version):
    """1,000 instantiate/free cycles per FMU (some through initialization, steps, reset or terminate, and a refused
    instantiation each): LeakSanitizer finds no leak and the heap does not grow."""
    failures = run_all(fuzzers(version), 0, "--no-checks", "--leak", str(LEAK_CYCLES))
    assert not failures, "\n\n".join(failures)


@pytest.mark.slow
@pytest.mark.parametrize("version", [2, 3])
def test_long_fuzz_of_every_fmu_kind(fuzzers, version):
    """>= 10,000 random call sequences per FMU (other seeds than the short run)."""
    failures = run_all(fuzzers(version), LONG_SEQUENCES, "--first", "1000000")
    assert not failures, "\n\n".join(failures)
