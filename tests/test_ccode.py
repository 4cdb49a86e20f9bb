"""Generated C99 model functions: warning-free, equal to the numeric model, deterministic."""

from __future__ import annotations

import ctypes
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
from conftest import EXAMPLES, ROOT

import modelgen
from modelgen.emit.model_functions import dynamics_files, model_functions

WARNINGS = ["-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-O1", "-fPIC", "-shared"]
ROBOTS = ["planar2.yaml", "rrp3.yaml", "puma560.yaml"]


#: both compilers are always collected; a missing one is a visible skip (with its reason), not a vanished test
COMPILERS = ("gcc", "clang")


def require(cc: str) -> None:
    if shutil.which(cc) is None:
        pytest.skip(f"needs {cc} (not on PATH)")


def build(model, tmp_path, cc: str) -> ctypes.CDLL:
    """All the model functions of ``model`` (and the runtime they need) as a shared library."""
    src = tmp_path / f"src_{cc}"
    src.mkdir()
    for name, text in dynamics_files(model.name, model_functions(model)).items():
        (src / name).write_text(text)
    lib = tmp_path / f"lib{model.name}_{cc}.so"
    c_files = sorted(str(p) for p in src.glob("*.c"))
    subprocess.run([cc, *WARNINGS, *c_files, "-o", str(lib), "-lm"], check=True, capture_output=True, text=True)
    return ctypes.CDLL(str(lib))


def call(lib, name: str, args: list[np.ndarray], out_size: int) -> np.ndarray:
    out = np.zeros(out_size)
    arrays = [np.ascontiguousarray(a, dtype=float) if len(a) else np.zeros(1) for a in args] + [out]
    getattr(lib, name)(*[a.ctypes.data_as(ctypes.POINTER(ctypes.c_double)) for a in arrays])
    return out


@pytest.mark.parametrize("cc", COMPILERS)
@pytest.mark.parametrize("robot_file", ROBOTS)
def test_c_functions_match_numeric_model(robot_file, cc, tmp_path):
    require(cc)
    model = modelgen.derive(modelgen.load_robot(EXAMPLES / robot_file))
    num = modelgen.numeric(model)
    n = model.n
    theta_std = num.theta_std()
    geo = np.array(num.geometry(), dtype=float)
    rng = np.random.default_rng(11)
    lib = build(model, tmp_path, cc)
    for _ in range(5):
        q, qd, v, vd = (rng.uniform(-2, 2, n) for _ in range(4))
        name = model.name
        np.testing.assert_allclose(
            call(lib, f"{name}_D", [q, theta_std, geo], n * n).reshape(n, n), num.D(q), rtol=1e-12, atol=1e-14
        )
        np.testing.assert_allclose(
            call(lib, f"{name}_C", [q, qd, theta_std, geo], n * n).reshape(n, n),
            num.C(q, qd),
            rtol=1e-12,
            atol=1e-13,
        )
        np.testing.assert_allclose(call(lib, f"{name}_phi", [q, theta_std, geo], n), num.phi(q), rtol=1e-12, atol=1e-13)
        Y = num.Y(q, qd, v, vd)
        r = Y.shape[1]
        Yc = call(lib, f"{name}_Y", [q, qd, v, vd, geo], n * r).reshape(n, r)
        np.testing.assert_allclose(Yc, Y, rtol=1e-12, atol=1e-12)
        h = call(lib, f"{name}_h", [q, qd, theta_std, geo], n)
        np.testing.assert_allclose(h, num.C(q, qd) @ qd + num.phi(q), rtol=1e-11, atol=1e-12)
        tau = rng.uniform(-3, 3, n)
        qdd = np.zeros(n)
        ptr = ctypes.POINTER(ctypes.c_double)
        args = [np.ascontiguousarray(a, dtype=float) for a in (q, qd, tau, theta_std, geo if len(geo) else [0.0])]
        status = getattr(lib, f"{name}_forward_dynamics")(
            *[a.ctypes.data_as(ptr) for a in args], qdd.ctypes.data_as(ptr)
        )
        assert status == 0
        np.testing.assert_allclose(qdd, num.forward_dynamics(q, qd, tau), rtol=1e-10, atol=1e-10)
        back = call(lib, f"{name}_inverse_dynamics", [q, qd, qdd, theta_std, geo], n)
        np.testing.assert_allclose(back, tau, rtol=1e-10, atol=1e-10)
        base = modelgen.base_parameters(model, num=num)
        nb = base.count
        Ybc = call(lib, f"{name}_Yb", [q, qd, v, vd, geo], n * nb).reshape(n, nb)
        np.testing.assert_allclose(Ybc @ base.values(num.theta), Y @ num.theta, rtol=1e-10, atol=1e-10)


SCRIPT = (
    "import sys, modelgen; from modelgen.emit.model_functions import dynamics_files, model_functions; "
    "m = modelgen.derive(modelgen.load_robot(sys.argv[1])); "
    "sys.stdout.write(''.join(dynamics_files(m.name, model_functions(m)).values()))"
)


@pytest.mark.parametrize("robot_file", ["planar2.yaml", "arm3.yaml"])
def test_c_code_is_byte_identical_across_runs(robot_file):
    outputs = []
    for seed in ("0", "12345"):
        env = dict(os.environ, PYTHONHASHSEED=seed)
        out = subprocess.run(
            [sys.executable, "-c", SCRIPT, str(EXAMPLES / robot_file)], env=env, capture_output=True, check=True
        )
        outputs.append(out.stdout)
    assert outputs[0] == outputs[1]
    assert len(outputs[0]) > 500


def test_c_expression_printer_precedence(tmp_path):
    """Quotients, powers and signs print with the right precedence: compiled C equals SymPy."""
    import sympy as sp

    from modelgen.emit.c_expr import c_expr

    require("gcc")
    x, y, z = sp.symbols("x y z", real=True)
    exprs = [
        x / y**2,
        x * y / (z**2 * x + 1),
        -x / (y * z),
        2 * x**3 / y,
        (x + y) ** 2 / (z - 1),
        -3 * x / y,
        x**-2,
        sp.sqrt(x + y) / z,
        -(x**2),
        x - 2 * y / z**3,
        sp.Rational(3, 7) * x / (y + z),
        x / y / z,
        (x / y) ** 3,
        1 / (x * sp.cos(y) ** 2),
        sp.sin(x) ** 2 / sp.sqrt(z),
    ]
    values = {x: 1.3, y: -0.7, z: 2.1}
    body = "\n".join(f'    printf("%.17g\\n", (double)({c_expr(e, {})}));' for e in exprs)
    src = tmp_path / "p.c"
    src.write_text(
        f'#include <stdio.h>\n#include "rt_real.h"\nint main(void) {{\n    const rt_real x = RT(1.3), y = RT(-0.7), '
        f"z = RT(2.1);\n{body}\n    return 0;\n}}\n"
    )
    exe = tmp_path / "p"
    runtime = f"-I{ROOT / 'templates' / 'runtime'}"
    subprocess.run(["gcc", *WARNINGS[:5], runtime, str(src), "-o", str(exe), "-lm"], check=True, capture_output=True)
    # the same text in single precision: every literal is a float one (nothing promoted to double)
    single = ["gcc", *WARNINGS[:5], "-Wdouble-promotion", "-Wfloat-conversion", "-DRT_SINGLE", runtime]
    proc = subprocess.run([*single, str(src), "-o", str(exe) + "_f", "-lm"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    got = [float(line) for line in subprocess.run([str(exe)], capture_output=True, text=True).stdout.split()]
    expected = [float(e.xreplace(values)) for e in exprs]
    np.testing.assert_allclose(got, expected, rtol=1e-14)
