"""``modelgen bench``: time the generated C model functions in a C loop.

Compiles ``<robot>_dynamics.c`` (D, h = C q̇ + φ by recursive Newton–Euler,
C, φ, Y, forward dynamics D q̈ = u − h by Cholesky, inverse dynamics
u = D q̈ + h) with a small timing harness, calls each function on 1000
precomputed random states, and reports the median over 15 batches of the
time per call in nanoseconds.  ``-O2`` by default (``--cflags`` to change).
"""

from __future__ import annotations

import json
import subprocess
import tempfile
from pathlib import Path

from .derivation import SymbolicModel
from .emit.model_functions import model_functions, prototype
from .evaluation.numeric import numeric

HARNESS = r"""
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "dyn.h"
#define N @N@
#define NTH @NTH@
#define NR @NR@
#define NG @NGA@
#define SAMPLES 1000
#define BATCHES 15
static double now(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec * 1e9 + t.tv_nsec; }
static double X[SAMPLES][4 * N];
static const double THETA[NTH] = { @THETA@ };
static const double GEO[NG] = { @GEO@ };
static volatile double sink;
static int cmp(const void *a, const void *b) {
    double d = *(const double *)a - *(const double *)b;
    return (d > 0) - (d < 0);
}
#define BENCH(label, call) do { \
    double t[BATCHES]; int b, s; \
    for (b = 0; b < BATCHES; b++) { double t0 = now(); \
        for (s = 0; s < SAMPLES; s++) { const double *x = X[s]; call; sink += out[0]; } \
        t[b] = (now() - t0) / SAMPLES; } \
    qsort(t, BATCHES, sizeof t[0], cmp); printf("%s %.1f\n", label, t[BATCHES / 2]); } while (0)
int main(void) {
    static double out[N * (NR > N ? NR : N) + N * N];
    int s, k;
    srand(12345);
    for (s = 0; s < SAMPLES; s++) for (k = 0; k < 4 * N; k++) X[s][k] = 6.0 * rand() / RAND_MAX - 3.0;
    BENCH("D", @P@_D(x, THETA, GEO, out));
    BENCH("C", @P@_C(x, x + N, THETA, GEO, out));
    BENCH("phi", @P@_phi(x, THETA, GEO, out));
    BENCH("Y", @P@_Y(x, x + N, x + N, x + 2 * N, GEO, out));
    BENCH("forward_dynamics", @P@_forward_dynamics(x, x + N, x + 3 * N, THETA, GEO, out));
    BENCH("inverse_dynamics", @P@_inverse_dynamics(x, x + N, x + 2 * N, THETA, GEO, out));
    return sink == 12345.678;
}
"""


def bench_model(model: SymbolicModel, cflags: str = "-O2", compiler: str = "gcc") -> dict[str, float]:
    """Median ns per call of D, C, φ, Y, forward and inverse dynamics."""
    prefix = "bench"
    functions = model_functions(model, prefix=prefix)
    num = numeric(model)
    header = "\n".join(prototype(text) for text in functions.values())
    code = "#include <math.h>\n" + "\n".join(functions.values())
    Y = model.lumped_Y if model.lumped_Y is not None else model.Y_std_compact
    geo = num._geo(0.0) or [0.0]
    harness = (
        HARNESS.replace("@P@", prefix)
        .replace("@N@", str(model.n))
        .replace("@NTH@", str(len(model.theta_std)))
        .replace("@NR@", str(Y.cols))
        .replace("@NGA@", str(max(len(model.geometry_symbols), 1)))
        .replace("@THETA@", ", ".join(repr(float(x)) for x in num.theta_std()))
        .replace("@GEO@", ", ".join(repr(float(x)) for x in geo))
    )
    with tempfile.TemporaryDirectory(prefix="modelgen-bench-") as tmp:
        d = Path(tmp)
        (d / "dyn.h").write_text(header + "\n")
        (d / "dyn.c").write_text(code)
        (d / "main.c").write_text(harness)
        exe = d / "bench"
        cmd = [
            compiler,
            "-std=c99",
            *cflags.split(),
            "-D_POSIX_C_SOURCE=199309L",
            "dyn.c",
            "main.c",
            "-o",
            str(exe),
            "-lm",
        ]
        subprocess.run(cmd, cwd=d, check=True, capture_output=True, text=True)
        out = subprocess.run([str(exe)], capture_output=True, text=True, check=False).stdout
    result = {}
    for line in out.splitlines():
        name, value = line.split()
        result[name] = float(value)
    return result


def bench_json(model: SymbolicModel, cflags: str = "-O2") -> str:
    """The ``--json`` output: {"robot": …, "ns_per_call": {…}}."""
    return json.dumps({"robot": model.robot.name, "ns_per_call": bench_model(model, cflags)})
