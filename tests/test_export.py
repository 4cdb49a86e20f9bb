"""`modelgen export`: every controller on every target replays the vectors recorded from its FMU.

Each controller's vectors are recorded once (its FMU in a closed loop, co-simulated by cosim), then the
export for every target is built and its test program run there (`make -C DIR test`: natively, under
qemu-aarch64, on QEMU's Cortex-M4 board).  In double precision the outputs must equal the FMU's to the
bit; in single precision within the test program's tolerance (1e-4 of each output's largest magnitude;
the measured worst is printed by bench/export.py).
"""

from __future__ import annotations

import filecmp
import re
import shutil
import subprocess
import sys

import pytest
from conftest import EXAMPLES

from modelgen.export import CONTROLLERS, prepare, write_export
from modelgen.export.registry import needs_robot

ROBOT = EXAMPLES / "planar2.yaml"
TOOLS = {
    "host": ("gcc", "make"),
    "aarch64-linux": ("aarch64-linux-gnu-gcc", "qemu-aarch64"),
    "cortex-m4f": ("arm-none-eabi-gcc", "qemu-system-arm"),
}
CASES = [("host", "double"), ("host", "single"), ("aarch64-linux", "double"), ("aarch64-linux", "single")]
CASES.append(("cortex-m4f", "single"))
LINE = re.compile(r"^(PASS|FAIL) (\S+) \((double|single)\): (\d+) vectors, worst deviation (\S+)", re.M)


def _have(target: str) -> bool:
    return all(shutil.which(t) for t in TOOLS[target])


@pytest.fixture(scope="module")
def recorded():
    cache = {}

    def get(name: str):
        if name not in cache:
            cache[name] = prepare(name, ROBOT if needs_robot(name) else None)
        return cache[name]

    return get


def _run(folder, *extra) -> subprocess.CompletedProcess:
    return subprocess.run(["make", "-C", str(folder), *extra, "test"], capture_output=True, text=True, timeout=600)


@pytest.mark.parametrize("name", CONTROLLERS)
def test_every_target_replays_the_fmu_vectors(name, recorded, tmp_path):
    done = 0
    for target, precision in CASES:
        if not _have(target):
            continue
        made = write_export(recorded(name), target, precision, tmp_path / f"{target}-{precision}")
        proc = _run(made.folder)
        match = LINE.search(proc.stdout)
        ok = proc.returncode == 0 and match and match.group(1) == "PASS"
        assert ok, (target, precision, proc.stdout, proc.stderr)
        assert int(match.group(4)) == made.vectors > 500
        worst = float(match.group(5))
        if precision == "double":
            assert worst == 0.0, (target, worst)  # bit-identical to the FMU, also under emulation
        else:
            assert worst <= 1e-4, (target, worst)
        done += 1
    assert done >= 2, "no target toolchain found"


def test_a_wrong_vector_fails_the_test_program(recorded, tmp_path):
    made = write_export(recorded("slotine_li"), "host", "double", tmp_path / "host")
    vectors = made.folder / "test" / "vectors.h"
    text = vectors.read_text()
    head, body = text.split("static const rt_real EXPECTED", 1)
    first = re.search(r"RT\(([^)]+)\)", body)
    tampered = body[: first.start()] + f"RT({float(first.group(1)) + 1.0!r})" + body[first.end() :]
    vectors.write_text(head + "static const rt_real EXPECTED" + tampered)
    proc = _run(made.folder)
    assert proc.returncode != 0 and "FAIL planar2_slotine_li (double)" in proc.stdout, proc.stdout


@pytest.mark.skipif(shutil.which("clang") is None, reason="needs clang")
def test_host_builds_with_clang_too(recorded, tmp_path):
    made = write_export(recorded("teleop_unparam_tv_slave"), "host", "single", tmp_path / "clang")
    proc = _run(made.folder, "CC=clang")
    assert proc.returncode == 0 and "PASS teleop_unparam_tv_slave (single)" in proc.stdout, proc.stdout + proc.stderr


@pytest.mark.skipif(not _have("cortex-m4f"), reason="needs arm-none-eabi-gcc")
def test_single_precision_library_has_no_double_instruction(recorded, tmp_path):
    """On the Cortex-M4F (single-precision FPU) a double operation would be a software routine (__aeabi_d*)
    or a .f64 instruction: neither appears in the library's objects."""
    for name in ("robust_sigma", "teleop_param_tv_slave", "trajectory_quintic"):
        made = write_export(recorded(name), "cortex-m4f", "single", tmp_path / name)
        subprocess.run(["make", "-C", str(made.folder), f"lib{made.name}.a"], check=True, capture_output=True)
        dump = subprocess.run(
            ["arm-none-eabi-objdump", "-d", f"lib{made.name}.a"], cwd=made.folder, capture_output=True, text=True
        ).stdout
        assert "vadd.f32" in dump or "vmul.f32" in dump or "vfma.f32" in dump, name  # it does use the FPU
        assert "__aeabi_d" not in dump and ".f64" not in dump, name


def test_exports_are_deterministic_and_cmake_builds_them(recorded, tmp_path):
    rec = recorded("teleop_four_channel")
    a = write_export(rec, "host", "double", tmp_path / "a").folder
    b = write_export(rec, "host", "double", tmp_path / "b").folder
    files = sorted(p.relative_to(a) for p in a.rglob("*") if p.is_file())
    assert files == sorted(p.relative_to(b) for p in b.rglob("*") if p.is_file())
    assert all(filecmp.cmp(a / f, b / f, shallow=False) for f in files)
    cmake = shutil.which("cmake")
    if cmake is None:
        pytest.skip("needs cmake")
    build = tmp_path / "build"
    config = [cmake, "-S", str(a), "-B", str(build), f"-DCMAKE_TOOLCHAIN_FILE={a / 'toolchain-host.cmake'}"]
    subprocess.run(config, check=True, capture_output=True)
    subprocess.run([cmake, "--build", str(build)], check=True, capture_output=True)
    proc = subprocess.run([str(build / "test_teleop_four_channel")], capture_output=True, text=True)
    assert proc.returncode == 0 and proc.stdout.startswith("PASS teleop_four_channel (double)"), proc.stdout


def test_the_exported_library_is_standalone(recorded, tmp_path):
    """Only the test program has a main; the library includes nothing but math.h (and stddef/stdint)."""
    made = write_export(recorded("robust_unmodeled_eq41"), "cortex-m4f", "single", tmp_path / "m4").folder
    mains = [p.name for p in made.rglob("*.c") if re.search(r"\bint main\(", p.read_text())]
    assert mains == ["test_planar2_robust_unmodeled_eq41.c"]
    for source in list(made.glob("*.c")) + list(made.glob("*.h")):
        for header in re.findall(r'#include [<"]([^>"]+)[>"]', source.read_text()):
            assert header in ("math.h", "stddef.h", "stdint.h") or (made / header).is_file(), (source.name, header)
    readme = (made / "README.md").read_text()
    assert "worst stack of `planar2_robust_unmodeled_eq41_step`" in readme and "flash (text + data)" in readme


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "modelgen", "export", *args], capture_output=True, text=True)


@pytest.mark.parametrize(
    "args, field",
    [
        (["nosuch", "--robot", str(ROBOT)], "CONTROLLER: expected one of pd, pd_gravity"),
        (["slotine_li", "--robot", str(ROBOT), "--target", "riscv"], "--target: expected one of host, aarch64-linux"),
        (["slotine_li", "--robot", str(ROBOT), "--precision", "half"], "--precision: expected one of double, single"),
        (["slotine_li", "--robot", str(ROBOT), "--target", "cortex-m4f", "--precision", "double"], "expected single"),
        (["slotine_li"], "--robot: expected a robot file for slotine_li"),
        (["teleop_adaptive_slave", "--robot", str(ROBOT)], "--robot: expected no robot"),
    ],
)
def test_bad_names_targets_precisions_are_one_line_errors(args, field, tmp_path):
    out = tmp_path / "out"
    proc = _cli(*args, "--out", str(out))
    assert proc.returncode == 2 and field in proc.stderr and proc.stderr.count("\n") == 1, proc.stderr
    assert not out.exists() and not list(tmp_path.iterdir())
