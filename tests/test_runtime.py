"""The C runtime (templates/runtime) compiled on its own and checked against independent numbers:
numpy's linear solve, the RK4 polynomial of a linear system, the exact solution's convergence order,
the branches of the switching sigma, Python's force-table parser."""

from __future__ import annotations

import ctypes
import math
import shutil
import subprocess

import numpy as np
import pytest
from conftest import ROOT

from modelgen.spec.force_table import LINE_MAX, MAX_FILE_BYTES, parse_force_table

RUNTIME = ROOT / "templates" / "runtime"
COMPILERS = ("gcc", "clang")  # both always listed: a missing one is a visible skip, not a vanished test
FLAGS = ["-std=c99", "-O2", "-fPIC", "-shared", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-Wconversion"]
DOUBLE_P = ctypes.POINTER(ctypes.c_double)
RHS = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_double, DOUBLE_P, DOUBLE_P)

pytestmark = pytest.mark.skipif(not any(map(shutil.which, COMPILERS)), reason="needs a C compiler")


@pytest.fixture(scope="module", params=COMPILERS)
def rt(request, tmp_path_factory) -> ctypes.CDLL:
    """Every runtime file in one shared library, warning-free (also -Wconversion) with gcc and clang."""
    if shutil.which(request.param) is None:
        pytest.skip(f"needs {request.param} (not on PATH)")
    lib = tmp_path_factory.mktemp(request.param) / "librt.so"
    sources = sorted(str(p) for p in RUNTIME.glob("*.c"))
    proc = subprocess.run([request.param, *FLAGS, *sources, "-o", str(lib), "-lm"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    dll = ctypes.CDLL(str(lib))
    dll.rt_cholesky_solve.argtypes = [DOUBLE_P, DOUBLE_P, ctypes.c_int]
    dll.rt_substeps.argtypes = [ctypes.c_double, ctypes.c_double, ctypes.c_long]
    dll.rt_substeps.restype = ctypes.c_long
    dll.rt_rk4.argtypes = [
        RHS,
        ctypes.c_void_p,
        ctypes.c_double,
        ctypes.c_double,
        ctypes.c_long,
        DOUBLE_P,
        DOUBLE_P,
        ctypes.c_int,
    ]
    dll.rt_rk4.argtypes += [DOUBLE_P]
    dll.rt_norm2.argtypes = [DOUBLE_P, ctypes.c_int]
    dll.rt_norm2.restype = ctypes.c_double
    dll.rt_switching_sigma.argtypes = [ctypes.c_double] * 3
    dll.rt_switching_sigma.restype = ctypes.c_double
    dll.rt_printable.argtypes = [ctypes.c_char_p, ctypes.c_size_t, ctypes.c_char_p, ctypes.c_int]
    dll.rt_printable.restype = ctypes.c_char_p
    dll.rt_table_read.argtypes = [ctypes.c_char_p, DOUBLE_P, DOUBLE_P, ctypes.c_int, ctypes.POINTER(ctypes.c_int)]
    dll.rt_table_read.argtypes += [ctypes.c_char_p]
    return dll


def _ptr(a: np.ndarray):
    return a.ctypes.data_as(DOUBLE_P)


def test_cholesky_solve_equals_numpy(rt):
    rng = np.random.default_rng(1)
    for n in (1, 2, 5, 9):
        G = rng.normal(size=(n, n))
        A = G @ G.T + n * np.eye(n)
        b = rng.normal(size=n)
        work, x = np.ascontiguousarray(A.copy()), b.copy()
        assert rt.rt_cholesky_solve(_ptr(work), _ptr(x), n) == 0
        np.testing.assert_allclose(x, np.linalg.solve(A, b), rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(np.tril(work), np.linalg.cholesky(A), rtol=1e-12, atol=1e-14)  # L in place


def test_cholesky_refuses_indefinite_and_nan(rt):
    for A in (np.array([[1.0, 2.0], [2.0, 1.0]]), np.array([[0.0, 0.0], [0.0, 1.0]]), np.array([[np.nan, 0], [0, 1]])):
        assert rt.rt_cholesky_solve(_ptr(np.ascontiguousarray(A.copy())), _ptr(np.ones(2)), 2) == -1


@pytest.mark.parametrize(
    "step, max_step, expected",
    [
        (0.01, 1e-3, 10),
        (1e-3, 1e-3, 1),
        (1e-3 * (1 + 1e-12), 1e-3, 1),  # within the 1e-9 slack: one step, not two
        (1.5e-3, 1e-3, 2),
        (1e-6, 1e-3, 1),
        (0.0, 1e-3, 1),
        (1e5, 1e-3, 100_000_000),  # exactly the limit
        (1e5 + 1.0, 1e-3, 0),  # one more than the limit
        (1e17, 1e-3, 0),  # far beyond long's range: refused, never converted (no undefined behaviour)
        (math.inf, 1e-3, 0),
        (math.nan, 1e-3, 0),
        (1e-3, 0.0, 0),
        (1e-3, -1.0, 0),
        (1e-3, math.nan, 0),
        (1e-3, 1e-30, 0),
    ],
)
def test_substeps(rt, step, max_step, expected):
    assert rt.rt_substeps(step, max_step, 100_000_000) == expected


def _linear_rhs(A: np.ndarray):
    n = A.shape[0]

    @RHS
    def f(context, t, x, dx):
        for i in range(n):
            dx[i] = sum(A[i, j] * x[j] for j in range(n)) + math.cos(t) * (i == 0)
        return 0

    return f


def test_rk4_step_is_the_fourth_order_taylor_polynomial_of_a_linear_system(rt):
    """One RK4 step of x' = A x is exactly (I + hA + (hA)²/2 + (hA)³/6 + (hA)⁴/24) x (no forcing here)."""
    A = np.array([[0.0, 1.0], [-4.0, -0.4]])

    @RHS
    def f(context, t, x, dx):
        dx[0] = A[0, 0] * x[0] + A[0, 1] * x[1]
        dx[1] = A[1, 0] * x[0] + A[1, 1] * x[1]
        return 0

    for h in (0.1, 0.01):
        x = np.array([1.0, -0.5])
        x0 = x.copy()
        assert rt.rt_rk4(f, None, 0.0, h, 1, _ptr(x), None, 2, _ptr(np.zeros(10))) == 0
        hA = h * A
        P = np.eye(2) + hA + hA @ hA / 2 + hA @ hA @ hA / 6 + hA @ hA @ hA @ hA / 24
        np.testing.assert_allclose(x, P @ x0, rtol=1e-14, atol=1e-15)


def test_rk4_converges_at_fourth_order_with_time_in_the_stages(rt):
    """x' = -x + cos t, x(0) = 1: exact x = (cos t + sin t)/2 + e^{-t}/2; halving h divides the error by 16."""

    @RHS
    def f(context, t, x, dx):
        dx[0] = -x[0] + math.cos(t)
        return 0

    errors = []
    for substeps in (128, 256, 512):
        x = np.array([1.0])
        assert rt.rt_rk4(f, None, 0.5, 2.0, substeps, _ptr(x), None, 1, _ptr(np.zeros(5))) == 0
        t = 2.5
        exact = 0.5 * (math.cos(t) + math.sin(t)) + math.exp(-2.0) * (1.0 - 0.5 * (math.cos(0.5) + math.sin(0.5)))
        errors.append(abs(x[0] - exact))
    ratios = [errors[k] / errors[k + 1] for k in range(2)]
    assert all(15.0 < r < 18.5 for r in ratios), (errors, ratios)


def test_rk4_stops_at_the_first_failing_stage_and_passes_its_status(rt):
    calls = []

    @RHS
    def f(context, t, x, dx):
        calls.append(t)
        dx[0] = 1.0
        return 7 if len(calls) == 6 else 0  # the second stage of the second sub-step

    x = np.array([0.0])
    assert rt.rt_rk4(f, None, 0.0, 1.0, 4, _ptr(x), None, 1, _ptr(np.zeros(5))) == 7
    assert x[0] == pytest.approx(0.25)  # one completed sub-step of x' = 1
    assert calls[-1] == pytest.approx(0.375)


FLOAT_P = ctypes.POINTER(ctypes.c_float)
RHS_SINGLE = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_float, FLOAT_P, FLOAT_P)


@pytest.fixture(scope="module")
def rt_single(tmp_path_factory) -> ctypes.CDLL:
    """rt_ode in single precision (-DRT_SINGLE), warning-free also with -Wdouble-promotion."""
    lib = tmp_path_factory.mktemp("single") / "librt_ode.so"
    flags = [*FLAGS, "-DRT_SINGLE", "-Wdouble-promotion", "-Wfloat-conversion"]
    proc = subprocess.run(
        [next(c for c in COMPILERS if shutil.which(c)), *flags, str(RUNTIME / "rt_ode.c"), "-o", str(lib), "-lm"],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    dll = ctypes.CDLL(str(lib))
    dll.rt_rk4.argtypes = [RHS_SINGLE, ctypes.c_void_p, ctypes.c_float, ctypes.c_float, ctypes.c_long]
    dll.rt_rk4.argtypes += [FLOAT_P, FLOAT_P, ctypes.c_int, FLOAT_P]
    dll.rt_accumulate.argtypes = [FLOAT_P, FLOAT_P, ctypes.c_float]
    return dll


def test_compensated_sums_keep_increments_a_float_rounds_away(rt_single):
    """x' = c, x(0) = 1, c = 1e-4, 10 000 calls of one RK4 step h = 1e-3 (as a controller's estimate,
    one call per sample): exact x = 1 + c t = 1.001.  Each increment c h = 1e-7 is more than half an ulp
    of 1 in single precision (5.96e-8), so a plain float sum rounds every one up to an ulp (1.19e-7):
    x = 1.00119.  With the carry the sum is the float nearest 1.001 (within one ulp)."""

    @RHS_SINGLE
    def f(context, t, x, dx):
        dx[0] = 1e-4
        return 0

    work = np.zeros(5, dtype=np.float32)
    plain = np.ones(1, dtype=np.float32)
    summed = np.ones(1, dtype=np.float32)
    carry = np.zeros(1, dtype=np.float32)
    fp = lambda a: a.ctypes.data_as(FLOAT_P)  # noqa: E731
    for k in range(10_000):
        t = np.float32(k * 1e-3)
        assert rt_single.rt_rk4(f, None, t, 1e-3, 1, fp(plain), None, 1, fp(work)) == 0
        assert rt_single.rt_rk4(f, None, t, 1e-3, 1, fp(summed), fp(carry), 1, fp(work)) == 0
    ulp = float(np.spacing(np.float32(1.0)))
    assert abs(float(plain[0]) - 1.001) > 1e-4  # the rounding bias of the plain sum: ~1.9e-4
    assert abs(float(summed[0]) - 1.001) <= ulp
    # rt_accumulate alone: 1 + 100 000 x 5e-8 = 1.005 (each 5e-8 is below half an ulp: a plain sum stays at 1)
    x = np.ones(1, dtype=np.float32)
    c = np.zeros(1, dtype=np.float32)
    for _ in range(100_000):
        rt_single.rt_accumulate(fp(x), fp(c), 5e-8)
    assert abs(float(x[0]) - 1.005) <= ulp


def test_norm_and_switching_sigma_of_eq19(rt):
    v = np.array([3.0, -4.0, 12.0])
    assert rt.rt_norm2(_ptr(v), 3) == 13.0
    M, s0 = 2.0, 0.5
    for norm, expected in (
        (0.0, 0.0),
        (1.999, 0.0),
        (2.0, 0.0),
        (3.0, 0.25),
        (3.999, s0 * (3.999 / M - 1)),
        (4.0, s0),
        (9.0, s0),
    ):
        assert rt.rt_switching_sigma(norm, M, s0) == pytest.approx(expected, abs=1e-15), norm


def test_printable_escapes_and_keeps_the_tail_of_a_path(rt):
    out = ctypes.create_string_buffer(64)
    assert rt.rt_printable(out, 64, b"a\nb\x1b\xff", 0) == b"a\\x0ab\\x1b\\xff"
    shown = rt.rt_printable(out, 12, b"/very/long/path/table.csv", 1)
    assert len(shown) == 11 and shown.startswith(b"...") and shown.endswith(b"able.csv")
    head = rt.rt_printable(out, 12, b"/very/long/path/table.csv", 0)
    assert len(head) == 11 and head.endswith(b"...") and head.startswith(b"/very/lo")
    assert rt.rt_printable(out, 64, None, 0) == b"(null)"


def test_table_limits_agree_with_the_python_reader():
    header = (RUNTIME / "rt_table.h").read_text()
    assert f"#define RT_TABLE_LINE_MAX {LINE_MAX} " in header
    assert f"#define RT_TABLE_MAX_FILE_BYTES {MAX_FILE_BYTES}LL" in header


@pytest.mark.parametrize(
    "text, error",
    [
        ("time,force\n0,0\n0.5,2.5\n2,-1\r\n", None),
        ("\ufeff0,1\n1,2\n", None),
        ("0,1\n", "<table>: expected at least 2 points"),
        ("0,1\n0,2\n", "line 2, time: expected a time greater than the previous one"),
        ("0,1\n1,nan\n", "line 2, force: expected a finite decimal number"),
        ("0,1,2\n1,2\n", "line 1: expected 2 comma-separated columns"),
        ("0,1\n" + "1," + "2" * (LINE_MAX + 1) + "\n", f"line 2: expected at most {LINE_MAX} characters"),
        ("0,1\n1,2\n2,3\n3,4\n", "line 4: expected at most 3 points"),
    ],
)
def test_table_reader_agrees_with_python(rt, tmp_path, text, error):
    path = tmp_path / "t.csv"
    path.write_bytes(text.encode("utf-8"))
    times, forces = np.zeros(3), np.zeros(3)
    points = ctypes.c_int(0)
    message = ctypes.create_string_buffer(320)
    status = rt.rt_table_read(str(path).encode(), _ptr(times), _ptr(forces), 3, ctypes.byref(points), message)
    if error is None:
        assert status == 0, message.value
        table = parse_force_table(text.encode("utf-8"), "t.csv", 3)
        assert points.value == len(table.times)
        np.testing.assert_array_equal(times[: points.value], table.times)
        np.testing.assert_array_equal(forces[: points.value], table.forces)
    else:
        assert status == 1 and points.value == 0
        assert message.value.decode().startswith(error), message.value
    missing = rt.rt_table_read(
        str(tmp_path / "none.csv").encode(), _ptr(times), _ptr(forces), 3, ctypes.byref(points), message
    )
    assert missing == 1 and message.value.startswith(b"<file>: expected a readable CSV file")
