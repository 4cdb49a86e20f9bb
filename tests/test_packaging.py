"""The wheel and the sdist built from this repository work anywhere: installed into a fresh virtual
environment, the commands run from a temporary folder, away from the checkout (no ``parents[2]``
lookups of templates or data), and building prints no deprecation warning."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tarfile
import venv
import zipfile
from pathlib import Path

import pytest
from conftest import ROOT

pytestmark = pytest.mark.skipif(os.environ.get("TELEOP_FMI_OFFLINE") == "1", reason="needs the package index")


def _run(cmd: list[str], cwd: Path, env: dict | None = None, timeout: float = 900) -> subprocess.CompletedProcess:
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout, env=env)
    assert proc.returncode == 0, f"{' '.join(map(str, cmd))} failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    return proc


@pytest.fixture(scope="module")
def dists(tmp_path_factory) -> dict[str, Path]:
    out = tmp_path_factory.mktemp("dist")
    proc = _run([sys.executable, "-m", "build", "--wheel", "--sdist", "--outdir", str(out), str(ROOT)], ROOT)
    text = (proc.stdout + proc.stderr).lower()
    assert "deprecat" not in text, text
    wheel = next(out.glob("*.whl"))
    sdist = next(out.glob("*.tar.gz"))
    return {"wheel": wheel, "sdist": sdist}


@pytest.fixture(scope="module")
def installed(dists, tmp_path_factory) -> Path:
    """A fresh venv with the wheel (and its dependencies from the index) installed; its bin/ folder."""
    env_dir = tmp_path_factory.mktemp("venv")
    venv.create(env_dir, with_pip=True)
    bindir = env_dir / "bin"
    proc = _run([str(bindir / "python"), "-m", "pip", "install", "--quiet", str(dists["wheel"])], env_dir)
    assert "deprecat" not in (proc.stdout + proc.stderr).lower(), proc.stderr
    return bindir


def test_wheel_carries_packages_templates_and_examples(dists):
    names = set(zipfile.ZipFile(dists["wheel"]).namelist())
    for package in ("modelgen", "cosim"):
        for path in (ROOT / package).rglob("*.py"):
            assert str(path.relative_to(ROOT)) in names, path
    for path in (ROOT / "templates").rglob("*"):
        if path.is_file():
            assert f"modelgen/{path.relative_to(ROOT)}" in names, path
    assert "modelgen/examples/operator/push_release.csv" in names
    assert "modelgen/examples/robots/planar2.yaml" in names
    metadata = next(n for n in names if n.endswith(".dist-info/METADATA"))
    text = zipfile.ZipFile(dists["wheel"]).read(metadata).decode()
    assert "License-Expression: MIT" in text and "Classifier: Programming Language :: C" in text
    assert "fmpy<0.4,>=0.3.20" in text.replace(" ", "") or "fmpy>=0.3.20,<0.4" in text.replace(" ", "")


def test_sdist_carries_the_sources_of_the_wheel(dists):
    with tarfile.open(dists["sdist"]) as tar:
        names = {n.split("/", 1)[1] for n in tar.getnames() if "/" in n}
    for rel in ("pyproject.toml", "LICENSE", "README.md", "templates/fmu/fmu_core.c", "examples/robots/planar2.yaml"):
        assert rel in names, rel


def test_commands_work_from_any_folder(installed, tmp_path):
    work = tmp_path / "elsewhere"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env["PATH"] = f"{installed}{os.pathsep}{env.get('PATH', '')}"

    def run(*args: str) -> subprocess.CompletedProcess:
        return _run([str(installed / args[0]), *args[1:]], work, env)

    # the installed package, not the checkout
    where = run("python", "-c", "import modelgen, cosim; print(modelgen.__file__, cosim.__file__)").stdout
    assert str(ROOT) not in where and "site-packages" in where, where
    assert "teleop-fmi" in run("modelgen", "--version").stdout
    assert "teleop-fmi" in run("cosim", "--version").stdout
    run("modelgen", "examples", ".")
    robot = "examples/robots/planar2.yaml"
    summary = run("modelgen", "derive", robot).stdout
    assert "5 base parameters" in summary
    assert run("modelgen", "check", robot, "--samples", "3").stdout.count("ok  ") >= 5
    run("modelgen", "generate", robot, "--quiet")  # -> generated/planar2/fmi2/, fmi3/
    assert (work / "generated" / "planar2" / "fmi3" / "planar2_plant.fmu").is_file()
    run("modelgen", "generate-teleop", "--fmi", "2", "--quiet")  # -> generated/teleop/fmi2/*.fmu
    bench = run("modelgen", "bench", robot, "--json").stdout
    assert '"forward_dynamics"' in bench
    # the systems of examples/systems refer to ../../generated/...: the layout `modelgen examples` recreates
    scenario = "examples/systems/teleop_a_adaptive.yaml"
    out = run("cosim", "run", scenario, "--stop-time", "1", "--out", "results", "--quiet").stdout
    assert "teleop_a_adaptive" in out and (work / "results" / "teleop_a_adaptive.csv").is_file()
    run("cosim", "plot", "results/teleop_a_adaptive.csv")
    assert (work / "results" / "teleop_a_adaptive.png").stat().st_size > 10_000
    run("cosim", "export-ssp", scenario, "a.ssp")
    packaged = run("cosim", "run", "a.ssp", "--stop-time", "0.2", "--out", "from_ssp", "--quiet").stdout
    assert "teleop_a_adaptive" in packaged
    report = run("cosim", "report", "--only", "planar2_slotine_li", "--out", "report").stdout
    assert (work / "report" / "report.md").is_file(), report
    # an export from the installed package (templates/export and the M4 board files are package data)
    targets = ["host"] + (
        ["cortex-m4f"] if shutil.which("arm-none-eabi-gcc") and shutil.which("qemu-system-arm") else []
    )
    for target in targets:
        run("modelgen", "export", "slotine_li", "--robot", robot, "--target", target, "--quiet")
        precision = "single" if target == "cortex-m4f" else "double"
        made = work / "generated" / "export" / f"planar2_slotine_li-{target}-{precision}"
        test = _run(["make", "-C", str(made), "test"], work, env).stdout
        assert f"PASS planar2_slotine_li ({precision})" in test, test
