"""Every generated FMU's sources/ build on their own, warning-free, with gcc and clang (C99, -Werror)."""

from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from conftest import EXAMPLES

import modelgen
from modelgen.fmu.build import CFLAGS, build_fmu
from modelgen.fmu.controllers import controller_component
from modelgen.fmu.plant import plant_component
from modelgen.fmu.robot_models import RobotModels
from modelgen.fmu.trajectory import trajectory_component

#: both compilers are always collected: a missing one is a visible skip with its reason, not a vanished test
COMPILERS = ("gcc", "clang")
AVAILABLE = [c for c in COMPILERS if shutil.which(c)]


def require(compiler: str) -> None:
    if shutil.which(compiler) is None:
        pytest.skip(f"needs {compiler} (not on PATH)")


@pytest.fixture(scope="module")
def fmu_files(tmp_path_factory):
    out = tmp_path_factory.mktemp("src")
    robot = modelgen.load_robot(EXAMPLES / "rrp3.yaml")  # prismatic joint, numeric inertials, standard θ
    models = RobotModels.derive(robot)
    comps = [
        plant_component(models),
        controller_component(models, "robust_unmodeled", "eq41"),
        controller_component(models, "inverse_dynamics"),
        trajectory_component("via", 3),
    ]
    return [build_fmu(c, v, out / f"fmi{v}" / f"{c.model_identifier}.fmu") for c in comps for v in (2, 3)]


@pytest.mark.parametrize("compiler", COMPILERS)
def test_sources_compile_standalone(fmu_files, compiler, tmp_path):
    require(compiler)
    for k, fmu in enumerate(fmu_files):
        dest = tmp_path / f"{k}"
        with zipfile.ZipFile(fmu) as zf:
            zf.extractall(dest)
        src = dest / "sources"
        c_files = sorted(p.name for p in src.glob("*.c"))
        cmd = [compiler, *CFLAGS, "-shared", "-I.", *c_files, "-o", "x.so", "-lm"]
        proc = subprocess.run(cmd, cwd=src, capture_output=True, text=True)
        assert proc.returncode == 0, f"{fmu.name}: {proc.stderr}"


def test_fmpy_compile_rebuilds_fmi2_and_fmi3_from_sources_alone(tmp_path):
    """`fmpy compile` (CMake, the <SourceFiles> of FMI 2 and the buildDescription.xml of FMI 3) rebuilds an
    FMU whose binaries were removed, warning-free; the rebuilt FMU simulates like the original."""
    if shutil.which("cmake") is None or not AVAILABLE:
        pytest.skip("needs cmake and a C compiler")
    import fmpy

    from modelgen.fmu.operator import human_operator_component

    robot = modelgen.load_robot(EXAMPLES / "planar2.yaml")
    cases = [
        (plant_component(RobotModels.derive(robot)), 2, {"tau[1]": 1.0}, ["q[1]", "qd[2]"]),
        (human_operator_component("csv"), 3, {"x_m": 0.01}, ["F_h", "F_h_star"]),
    ]
    for component, version, inputs, outputs in cases:
        original = build_fmu(component, version, tmp_path / f"{component.model_identifier}{version}.fmu")
        stripped = tmp_path / f"stripped{version}.fmu"
        with zipfile.ZipFile(original) as zin, zipfile.ZipFile(stripped, "w", zipfile.ZIP_DEFLATED) as zout:
            for item in zin.infolist():
                if not item.filename.startswith("binaries/"):
                    zout.writestr(item, zin.read(item.filename))
        proc = subprocess.run(
            [sys.executable, "-m", "fmpy.cli", "compile", "--warning-as-error", str(stripped)],
            capture_output=True,
            text=True,
        )
        assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
        assert any(n.startswith("binaries/") for n in zipfile.ZipFile(stripped).namelist())
        runs = []
        for fmu in (original, stripped):
            signals = np.array(
                [(0.0, *inputs.values()), (1.0, *inputs.values())],
                dtype=[("time", float)] + [(k, float) for k in inputs],
            )
            result = fmpy.simulate_fmu(str(fmu), stop_time=0.5, output_interval=0.01, input=signals, output=outputs)
            runs.append(np.column_stack([result[name] for name in outputs]))
        np.testing.assert_allclose(runs[1], runs[0], rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("compiler", COMPILERS)
def test_the_compiler_comes_from_CC(compiler, tmp_path, monkeypatch):
    """FMUs are compiled by $CC (default gcc)."""
    from modelgen.fmu.bodies import master_component

    require(compiler)
    monkeypatch.setenv("CC", compiler)
    fmu = build_fmu(master_component(), 2, tmp_path / compiler / "m.fmu")
    binary = zipfile.ZipFile(fmu).read("binaries/linux64/teleop_master.so")
    assert (b"clang version" in binary) == (compiler == "clang"), compiler


def test_a_missing_compiler_is_one_clear_build_error(tmp_path, monkeypatch):
    from modelgen.fmu.bodies import master_component
    from modelgen.fmu.build import BuildError

    monkeypatch.setenv("CC", "no-such-cc")
    with pytest.raises(BuildError, match="C compiler 'no-such-cc' not found"):
        build_fmu(master_component(), 2, tmp_path / "none.fmu")
    assert not (tmp_path / "none.fmu").exists()
