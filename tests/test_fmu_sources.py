"""Every generated FMU's sources/ build on their own, warning-free, with gcc and clang (C99, -Werror)."""

from __future__ import annotations

import shutil
import subprocess
import zipfile

import pytest
from conftest import EXAMPLES

import modelgen
from modelgen.fmu.build import CFLAGS, build_fmu
from modelgen.fmu.controllers import controller_component
from modelgen.fmu.plant import plant_component
from modelgen.fmu.robot_models import RobotModels
from modelgen.fmu.trajectory import trajectory_component

COMPILERS = [c for c in ("gcc", "clang") if shutil.which(c)]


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


@pytest.mark.parametrize("compiler", COMPILERS or ["none"])
def test_sources_compile_standalone(fmu_files, compiler, tmp_path):
    if compiler == "none":
        pytest.skip("no C compiler")
    for k, fmu in enumerate(fmu_files):
        dest = tmp_path / f"{k}"
        with zipfile.ZipFile(fmu) as zf:
            zf.extractall(dest)
        src = dest / "sources"
        c_files = sorted(p.name for p in src.glob("*.c"))
        cmd = [compiler, *CFLAGS, "-shared", "-I.", *c_files, "-o", "x.so", "-lm"]
        proc = subprocess.run(cmd, cwd=src, capture_output=True, text=True)
        assert proc.returncode == 0, f"{fmu.name}: {proc.stderr}"
