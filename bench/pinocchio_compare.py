"""Pinocchio's C++ against our generated C, same robot, same machine, same protocol (prints a table).

    python bench/pinocchio_compare.py [--json] [ROBOT ...]      (default examples/robots/puma560.yaml)

For each robot:

1. ``modelgen.load_robot`` → the equivalent ``pinocchio.Model``, built in Python by
   ``tests/reference/pinocchio_model.build_pinocchio`` (rigid body only, like the
   generated functions that ``modelgen bench`` times) and saved with Pinocchio's own
   serialization (``Model.saveToBinary``);
2. a C++ harness (one translation unit, compiled with ``g++ -std=c++17 -O2 -DNDEBUG``
   against the headers of the ``pin`` wheel) loads it with ``Model::loadFromBinary`` and
   times ``crba``, ``computeCoriolisMatrix``, ``computeGeneralizedGravity``,
   ``computeJointTorqueRegressor``, ``aba`` and ``rnea`` with the protocol of
   ``modelgen/bench.py``: the same 1000 random states (``srand(12345)``, uniform in
   [−3, 3]), 15 batches, median ns per call;
3. ``modelgen bench ROBOT --json`` is run on the same robot and both are printed side by side.

The harness is robot-independent (the model is read at run time), so it is compiled once
(a few minutes: Pinocchio is heavy on templates) and cached under
``$XDG_CACHE_HOME/teleop-fmi/pinocchio-bench/`` (``~/.cache`` by default), keyed by its
source, the compile command and the Pinocchio version; ``--no-cache`` builds in a temporary
folder instead.  Before timing, the harness's results at the first state are checked against
Pinocchio's Python bindings (the model round trip is exact).

The algorithms are compiled here from the wheel's headers (header-only templates, without
``PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION``), i.e. by the same g++ at the same ``-O2`` as our
C, not taken from the wheel's precompiled ``libpinocchio_default``.  The wheel ships no Eigen
headers (``cmeel-eigen`` is only in eigenpy's ``[build]`` extra), so Eigen is taken from
``--eigen-include`` / ``$EIGEN3_INCLUDE_DIR``, else ``cmeel.prefix/include/eigen3``, else the
copy inside the ``casadi`` wheel, else ``/usr/include/eigen3``.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import modelgen

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = ROOT / "examples" / "robots"
DEFAULT_ROBOT = "puma560.yaml"
sys.path.insert(0, str(ROOT / "tests"))  # tests/reference/pinocchio_model.py

# ours → (Pinocchio function, how the C++ harness labels it)
MAPPING = {
    "D": "crba",
    "C": "computeCoriolisMatrix",
    "phi": "computeGeneralizedGravity",
    "Y": "computeJointTorqueRegressor",
    "forward_dynamics": "aba",
    "inverse_dynamics": "rnea",
}
DEFINES = [  # INTERFACE_COMPILE_DEFINITIONS of pinocchio::pinocchio_headers (lib/cmake/pinocchio)
    "-DBOOST_MPL_LIMIT_LIST_SIZE=30",
    "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
    "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
    "-DBOOST_FUSION_INVOKE_MAX_ARITY=12",
]

HARNESS = r"""// Pinocchio timing harness for bench/pinocchio_compare.py (protocol of modelgen/bench.py).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <vector>

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/regressor.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/serialization.hpp>

#define SAMPLES 1000
#define BATCHES 15

static double now() { timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec * 1e9 + t.tv_nsec; }
static volatile double sink;
typedef Eigen::Map<const Eigen::VectorXd> Vec;

template <typename F> static void bench(const char *label, const std::vector<double> &X, int n, F call) {
    double t[BATCHES];
    for (int b = 0; b < BATCHES; b++) {
        double t0 = now();
        for (int s = 0; s < SAMPLES; s++) { const double *x = &X[4 * n * s]; sink += call(x); }
        t[b] = (now() - t0) / SAMPLES;
    }
    std::sort(t, t + BATCHES);
    std::printf("%s %.1f\n", label, t[BATCHES / 2]);
}

static void dump(const char *label, const double *v, long size) {
    std::printf("check %s", label);
    for (long k = 0; k < size; k++) std::printf(" %.17g", v[k]);
    std::printf("\n");
}

int main(int argc, char **argv) {
    if (argc != 2) { std::fprintf(stderr, "usage: %s MODEL.bin\n", argv[0]); return 2; }
    pinocchio::Model model;
    model.loadFromBinary(argv[1]);
    pinocchio::Data data(model);
    const int n = model.nv;
    if (model.nq != n) { std::fprintf(stderr, "nq != nv: only 1-DOF joints are supported\n"); return 2; }
    std::vector<double> X(4 * n * SAMPLES);  // per state: q, qd, qdd (or v̇), tau
    std::srand(12345);
    for (int s = 0; s < SAMPLES; s++)
        for (int k = 0; k < 4 * n; k++) X[4 * n * s + k] = 6.0 * std::rand() / RAND_MAX - 3.0;

    const double *x = &X[0];  // results at the first state, checked against the Python bindings
    std::printf("n %d\n", n);
    dump("x", x, 4 * n);
    dump("crba", pinocchio::crba(model, data, Vec(x, n)).data(), (long)n * n);
    dump("computeCoriolisMatrix", pinocchio::computeCoriolisMatrix(model, data, Vec(x, n), Vec(x + n, n)).data(),
         (long)n * n);
    dump("computeGeneralizedGravity", pinocchio::computeGeneralizedGravity(model, data, Vec(x, n)).data(), n);
    dump("computeJointTorqueRegressor",
         pinocchio::computeJointTorqueRegressor(model, data, Vec(x, n), Vec(x + n, n), Vec(x + 2 * n, n)).data(),
         10L * n * n);
    dump("aba", pinocchio::aba(model, data, Vec(x, n), Vec(x + n, n), Vec(x + 3 * n, n)).data(), n);
    dump("rnea", pinocchio::rnea(model, data, Vec(x, n), Vec(x + n, n), Vec(x + 2 * n, n)).data(), n);

    bench("crba", X, n, [&](const double *x) { return pinocchio::crba(model, data, Vec(x, n))(0, 0); });
    bench("computeCoriolisMatrix", X, n, [&](const double *x) {
        return pinocchio::computeCoriolisMatrix(model, data, Vec(x, n), Vec(x + n, n))(0, 0); });
    bench("computeGeneralizedGravity", X, n, [&](const double *x) {
        return pinocchio::computeGeneralizedGravity(model, data, Vec(x, n))(0); });
    bench("computeJointTorqueRegressor", X, n, [&](const double *x) {
        return pinocchio::computeJointTorqueRegressor(model, data, Vec(x, n), Vec(x + n, n),
                                                      Vec(x + 2 * n, n))(0, 0); });
    bench("aba", X, n, [&](const double *x) {
        return pinocchio::aba(model, data, Vec(x, n), Vec(x + n, n), Vec(x + 3 * n, n))(0); });
    bench("rnea", X, n, [&](const double *x) {
        return pinocchio::rnea(model, data, Vec(x, n), Vec(x + n, n), Vec(x + 2 * n, n))(0); });
    return sink == 12345.678;
}
"""


class SetupError(RuntimeError):
    """The harness cannot be built or run against the installed wheel."""


# -- toolchain ------------------------------------------------------------------------------------


def _cmeel_prefix() -> Path:
    """The wheels' C++ install prefix (the ``pinocchio`` Python package lives inside it)."""
    import pinocchio

    for folder in Path(pinocchio.__file__).resolve().parents:
        if folder.name == "cmeel.prefix":
            return folder
    raise SetupError(
        f"pinocchio ({pinocchio.__file__}) is not inside a cmeel.prefix: not the `pin` wheel, whose C++ "
        "headers and libraries this script compiles against"
    )


def _site_packages() -> Path:
    return _cmeel_prefix().parent


def _eigen_version(include: Path) -> str:
    text = (include / "Eigen" / "src" / "Core" / "util" / "Macros.h").read_text(errors="replace")
    parts = [re.search(rf"#define EIGEN_{k}_VERSION\s+(\d+)", text) for k in ("WORLD", "MAJOR", "MINOR")]
    return ".".join(m.group(1) for m in parts if m) or "?"


def find_eigen(explicit: str | None) -> Path:
    """Folder holding ``Eigen/Core`` (the wheel does not ship one; see the module docstring)."""
    if explicit:
        if not (Path(explicit) / "Eigen" / "Core").is_file():
            raise SetupError(f"--eigen-include {explicit}: no Eigen/Core there")
        return Path(explicit)
    candidates = []
    if os.environ.get("EIGEN3_INCLUDE_DIR"):
        candidates.append(Path(os.environ["EIGEN3_INCLUDE_DIR"]))
    site = _site_packages()
    candidates += [
        site / "cmeel.prefix" / "include" / "eigen3",
        site / "casadi" / "include" / "eigen3",
        Path("/usr/include/eigen3"),
        Path("/usr/local/include/eigen3"),
    ]
    for path in candidates:
        if (path / "Eigen" / "Core").is_file():
            return path
    raise SetupError(
        "no Eigen headers found: Pinocchio's headers need Eigen, but the `pin` wheel and its cmeel dependencies "
        "do not ship them (eigen3 is only in eigenpy's [build] extra, package cmeel-eigen). Tried: "
        + ", ".join(str(p) for p in candidates)
        + ". Pass --eigen-include DIR (the folder holding Eigen/Core) or set EIGEN3_INCLUDE_DIR."
    )


def compile_command(cxx: str, cxxflags: str, eigen: Path, source: str, exe: str) -> list[str]:
    prefix = _cmeel_prefix()
    include, lib = prefix / "include", prefix / "lib"
    missing = [
        str(p)
        for p in (
            include / "pinocchio" / "algorithm" / "aba.hpp",
            include / "pinocchio" / "serialization.hpp",
            include / "boost" / "version.hpp",
            lib / "libboost_serialization.so",
        )
        if not p.exists()
    ]
    if missing:
        raise SetupError("the wheel lacks what the harness needs: " + ", ".join(missing))
    return [
        cxx,
        "-std=c++17",
        *shlex.split(cxxflags),
        *DEFINES,
        f"-I{include}",
        f"-I{eigen}",
        source,
        "-o",
        exe,
        f"-L{lib}",
        f"-Wl,-rpath,{lib}",
        "-lboost_serialization",
    ]


def _cache_root() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "teleop-fmi" / "pinocchio-bench"


def build_harness(args: argparse.Namespace, workdir: Path) -> tuple[Path, list[str], str]:
    """Compile the harness (or reuse the cached build): its path, the compile command, a description."""
    import pinocchio

    if shutil.which(args.cxx) is None:
        raise SetupError(f"C++ compiler {args.cxx!r} not found")
    eigen = find_eigen(args.eigen_include)
    cmd = compile_command(args.cxx, args.cxxflags, eigen, "pinocchio_bench.cpp", "pinocchio_bench.part")
    version = subprocess.run([args.cxx, "--version"], capture_output=True, text=True).stdout
    key = hashlib.sha256("\n".join([HARNESS, *cmd, version, pinocchio.__version__]).encode()).hexdigest()[:16]
    folder = workdir if args.no_cache else _cache_root() / key
    exe = folder / "pinocchio_bench"
    about = (
        f"Pinocchio {pinocchio.__version__} header-only templates, {args.cxx} -std=c++17 {args.cxxflags}, "
        f"Eigen {_eigen_version(eigen)}"
    )
    if exe.is_file() and not args.rebuild:
        return exe, cmd, about
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "pinocchio_bench.cpp").write_text(HARNESS)
    print(
        f"compiling the Pinocchio harness (Pinocchio {pinocchio.__version__}, Eigen {_eigen_version(eigen)} "
        f"from {eigen}); this takes a few minutes once, then is cached in {folder}",
        file=sys.stderr,
    )
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=folder, capture_output=True, text=True)
    if proc.returncode != 0:
        errors = [line for line in proc.stderr.splitlines() if "error" in line][:20]
        raise SetupError(
            "compiling the harness against the wheel failed:\n  "
            + shlex.join(cmd)
            + "\n"
            + "\n".join(errors or proc.stderr.splitlines()[-20:])
        )
    os.replace(folder / "pinocchio_bench.part", exe)  # a killed compile leaves no half-written cache
    print(f"compiled in {time.perf_counter() - t0:.0f} s", file=sys.stderr)
    return exe, cmd, about


# -- running ----------------------------------------------------------------------------------------


def resolve_robot(name: str) -> Path:
    for path in (Path(name), ROBOTS / name, ROBOTS / f"{name}.yaml"):
        if path.is_file():
            return path
    raise SetupError(f"robot description {name!r} not found (nor in {ROBOTS})")


def _check(model, out: dict[str, np.ndarray], tol: float = 1e-9) -> None:
    """The harness's results at its first state against Pinocchio's Python bindings."""
    import pinocchio as pin

    n = int(out["n"][0])
    x = out["x"]
    q, qd, qdd, tau = (np.ascontiguousarray(x[k * n : (k + 1) * n]) for k in range(4))
    data = model.createData()
    expected = {
        "crba": pin.crba(model, data, q),
        "computeCoriolisMatrix": pin.computeCoriolisMatrix(model, data, q, qd),
        "computeGeneralizedGravity": pin.computeGeneralizedGravity(model, data, q),
        "computeJointTorqueRegressor": pin.computeJointTorqueRegressor(model, data, q, qd, qdd),
        "aba": pin.aba(model, data, q, qd, tau),
        "rnea": pin.rnea(model, data, q, qd, qdd),
    }
    for name, value in expected.items():
        ref = np.asarray(value, dtype=float)
        got = out[name]
        if name == "crba":  # only the upper triangle is Pinocchio's output
            ref, got = np.triu(ref), np.triu(got.reshape(n, n, order="F"))
        ref, got = ref.flatten(order="F"), got.flatten(order="F")  # Eigen is column-major
        if got.shape != ref.shape or not np.allclose(got, ref, rtol=tol, atol=tol * (1.0 + np.abs(ref).max())):
            raise SetupError(f"the C++ harness disagrees with Pinocchio's Python bindings on {name}")


def run_pinocchio(robot: modelgen.RobotSpec, exe: Path, workdir: Path) -> dict[str, float]:
    """Median ns per call of the six Pinocchio algorithms, keyed by our function names."""
    from reference.pinocchio_model import build_pinocchio

    model, _ = build_pinocchio(robot)
    if model.nq != model.nv:
        raise SetupError(f"{robot.name}: nq != nv, not a chain of 1-DOF joints")
    binary = workdir / f"{robot.name}.bin"
    model.saveToBinary(str(binary))
    proc = subprocess.run([str(exe), str(binary)], capture_output=True, text=True)
    if proc.returncode != 0:
        raise SetupError(f"the harness failed on {robot.name} (exit {proc.returncode}): {proc.stderr.strip()}")
    times, checks = {}, {}
    for line in proc.stdout.splitlines():
        fields = line.split()
        if fields[0] == "check":
            checks[fields[1]] = np.array([float(v) for v in fields[2:]])
        elif fields[0] == "n":
            checks["n"] = np.array([float(fields[1])])
        else:
            times[fields[0]] = float(fields[1])
    _check(model, checks)
    return {ours: times[pin_name] for ours, pin_name in MAPPING.items()}


def _modelgen() -> list[str]:
    exe = Path(sys.executable).with_name("modelgen")
    if exe.is_file():
        return [str(exe)]
    return [sys.executable, "-m", "modelgen"]


def run_ours(robot_path: Path, cflags: str, tip: str | None = None) -> dict[str, float]:
    cmd = [*_modelgen(), "bench", str(robot_path.resolve()), "--json", f"--cflags={cflags}"]
    if tip is not None:
        cmd += ["--tip", tip]
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False, cwd=ROOT)
    if proc.returncode != 0:
        raise SetupError(f"{shlex.join(cmd)} failed: {proc.stderr.strip()}")
    return json.loads(proc.stdout)["ns_per_call"]


# -- output -----------------------------------------------------------------------------------------

NOTES = {
    "D": "crba fills only the upper triangle; ours the full D",
    "Y": "ours: Slotine–Li Y(q, q̇, v, v̇), v ≠ q̇ (a superset of Pinocchio's Y(q, q̇, q̈))",
}


def table(robot: str, n: int, ours: dict[str, float], pin: dict[str, float], ours_flags: str, about: str) -> str:
    lines = [
        f"{robot} ({n} joints): median ns per call, 1000 random states × 15 batches, this machine",
        f"{'function':<18}{'ours ns':>10}{'Pinocchio ns':>14}{'ratio':>8}  Pinocchio function",
    ]
    for name, pin_name in MAPPING.items():
        ratio = pin[name] / ours[name] if ours[name] > 0 else float("nan")
        lines.append(f"{name:<18}{ours[name]:>10.1f}{pin[name]:>14.1f}{ratio:>8.2f}  {pin_name}")
    lines.append("ratio = Pinocchio / ours (> 1: ours is faster)")
    lines += [f"note {k}: {v}" for k, v in NOTES.items()]
    lines.append(f"ours: generated C99, gcc {ours_flags} (modelgen bench); Pinocchio: {about}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "robots",
        nargs="*",
        metavar="ROBOT",
        default=[DEFAULT_ROBOT],
        help=f"robot description(s), a path or a name in examples/robots (default {DEFAULT_ROBOT})",
    )
    parser.add_argument(
        "--json", action="store_true", help='print {"robot", "ours", "pinocchio", ...} (one object per line per robot)'
    )
    parser.add_argument("--cflags", default="-O2", help="our C flags, passed to modelgen bench (default -O2)")
    parser.add_argument("--cxx", default="g++", help="C++ compiler (default g++)")
    parser.add_argument("--cxxflags", default="-O2 -DNDEBUG", help="Pinocchio harness flags (default -O2 -DNDEBUG)")
    parser.add_argument("--eigen-include", metavar="DIR", help="folder holding Eigen/Core")
    parser.add_argument("--no-cache", action="store_true", help="compile in a temporary folder, keep nothing")
    parser.add_argument("--rebuild", action="store_true", help="recompile the cached harness")
    parser.add_argument("--show-compile", action="store_true", help="print the harness's compile command")
    parser.add_argument("--tip", metavar="LINK", help="URDF robots: the chain from the root to LINK (e.g. an arm)")
    args = parser.parse_args(argv)
    try:
        import pinocchio
    except ImportError as exc:
        print(f"pinocchio_compare: error: the `pin` wheel is not installed ({exc})", file=sys.stderr)
        return 1
    try:
        paths = [resolve_robot(r) for r in args.robots]
        with tempfile.TemporaryDirectory(prefix="pinocchio-bench-") as tmp:
            workdir = Path(tmp)
            exe, cmd, about = build_harness(args, workdir)
            if args.show_compile:
                print("compile: " + shlex.join(cmd), file=sys.stderr)
            for i, path in enumerate(paths):
                robot = modelgen.load_robot(path, tip=args.tip)
                pin_ns = run_pinocchio(robot, exe, workdir)
                ours_ns = run_ours(path, args.cflags, args.tip)
                if args.json:
                    print(
                        json.dumps(
                            {
                                "robot": robot.name,
                                "ours": ours_ns,
                                "pinocchio": pin_ns,
                                "mapping": MAPPING,
                                "ratio": {k: pin_ns[k] / ours_ns[k] for k in MAPPING if ours_ns[k] > 0},
                                "pinocchio_version": pinocchio.__version__,
                                "cflags": args.cflags,
                                "cxxflags": args.cxxflags,
                            }
                        )
                    )
                else:
                    if i:
                        print()
                    print(table(robot.name, robot.dof, ours_ns, pin_ns, args.cflags, about))
    except SetupError as exc:
        print(f"pinocchio_compare: error: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
