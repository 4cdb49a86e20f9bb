"""``modelgen bench``: time the generated C model functions in a C loop.

Compiles ``<robot>_dynamics.c`` (D, h = C q̇ + φ by recursive Newton–Euler,
C, φ, Y, forward dynamics D q̈ = u − h by Cholesky, inverse dynamics
u = D q̈ + h) with a small timing harness, calls each function on 1000
precomputed random states, and reports the median over 15 batches of the
time per call in nanoseconds.  ``-O2`` by default (``--cflags`` to change).
"""

from __future__ import annotations

import subprocess
import tempfile
from pathlib import Path

from .derivation import SymbolicModel
from .emit.model_functions import dynamics_files, model_functions
from .evaluation.numeric import numeric
from .fmu.build import BuildError, c_compiler
from .package import environment


def bench_model(model: SymbolicModel, cflags: str = "-O2", compiler: str | None = None) -> dict[str, float]:
    """Median ns per call of D, C, φ, Y, forward and inverse dynamics (``compiler``: default ``CC``, else gcc)."""
    prefix = "bench"
    files = dynamics_files(prefix, model_functions(model, prefix=prefix))
    num = numeric(model)
    Y = model.lumped_Y if model.lumped_Y is not None else model.Y_recursive_compact
    harness = (
        environment()
        .get_template("bench/main.c.j2")
        .render(
            robot=model.robot.name,
            prefix=prefix,
            n=model.n,
            n_theta_std=len(model.theta_std),
            n_regressor=Y.cols,
            n_geo=max(len(model.geometry_symbols), 1),
            theta=[repr(float(x)) for x in num.theta_std()],
            geo=[repr(float(x)) for x in num.geometry()] or ["0.0"],
        )
    )
    with tempfile.TemporaryDirectory(prefix="modelgen-bench-") as tmp:
        d = Path(tmp)
        for name, text in files.items():
            (d / name).write_text(text)
        (d / "main.c").write_text(harness)
        exe = d / "bench"
        cmd = [
            *c_compiler(compiler),
            "-std=c99",
            *cflags.split(),
            "-D_POSIX_C_SOURCE=199309L",
            *sorted(name for name in files if name.endswith(".c")),
            "main.c",
            "-o",
            str(exe),
            "-lm",
        ]
        try:
            proc = subprocess.run(cmd, cwd=d, capture_output=True, text=True)
        except FileNotFoundError:
            raise BuildError(f"C compiler {cmd[0]!r} not found (set CC to the compiler to use)") from None
        if proc.returncode != 0:
            raise BuildError(f"{cmd[0]} failed on the benchmark of {model.robot.name}:\n{proc.stderr.strip()}")
        out = subprocess.run([str(exe)], capture_output=True, text=True, check=False).stdout
    result = {}
    for line in out.splitlines():
        name, value = line.split()
        result[name] = float(value)
    return result
