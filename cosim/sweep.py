"""Design sweeps: one system co-simulated over many parameter values, on ``dask.distributed``.

VALUES (one parameter's values in a full grid)
    ``1,2,5``            a list (one number is a list of one);
    ``0.01:0.1:10``      ``start:step:stop``: start, start + step, ... up to stop, stop included when it lies on
                         the grid (exact decimal arithmetic: ``0:0.1:0.3`` is 0, 0.1, 0.2, 0.3, not
                         0.30000000000000004; ``0.01:0.1:10`` is 0.01, 0.11, ..., 9.91);
    ``lin:a:b:n``        n evenly spaced values from a to b (both included);
    ``log:a:b:n``        n log-spaced values from a to b (a, b > 0, both included).
RANGE (one parameter's range in a random or Latin-hypercube sample)
    ``lo:hi`` (uniform) or ``log:lo:hi`` (log-uniform, lo > 0).
PARAMETER  ``COMP.NAME`` (a parameter or input of the FMU of component COMP); ``A.x+B.y`` sets several to the same
    value (the wave impedance of a channel and of its decoder, the gain of both joints).

:func:`grid`, :func:`random_design` and :func:`lhs_design` make a :class:`Design` (a table of runs, each with its
run index); :func:`sweep` runs it on a ``LocalCluster`` (default) or on the scheduler at an address, in batches of
runs per task, and returns one table (a pandas DataFrame) with the run index, the parameters, the metrics
(:func:`run_metrics`), the status (``ok``, ``diverged``, ``failed``) and the error text.  With ``out`` the table is
written to ``out/results.parquet`` (and ``results.csv`` on request); finished batches are written as they come
(``out/parts/``), so an interrupted sweep started again with the same ``out`` runs only what is missing.  The same
design (same seed) gives the same ``results.parquet`` byte for byte.  :func:`plot_sweep` draws a metric against one
parameter or as a heat map over two, the diverged runs marked.

FMU paths must be readable by every worker (one machine, or a shared file system for a real cluster); the workers
must be able to import this package (started from the same environment).
"""

from __future__ import annotations

import atexit
import itertools
import json
import math
import os
import shutil
import sys
import tempfile
import threading
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from decimal import Decimal, InvalidOperation
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .results import column_of, variable
from .system import System, settable, targets, with_parameters

if TYPE_CHECKING:
    import pandas as pd

MAX_RUNS = 1_000_000  # runs of one design (and values of one VALUES text)
DEFAULT_BOUND = 1e6  # |value| of a recorded signal beyond which a run counts as diverged
STATUSES = ("ok", "diverged", "failed")
_ERROR_CHARS = 500  # error text kept per run

# metric name -> what it is (the order of the result table's metric columns)
METRICS: dict[str, str] = {
    "max_force_error": "max |F_h - F_e| (Definition 2)",
    "max_position_error": "max |x_s - x_m|",
    "final_force_error": "|F_h - F_e| at the stop time",
    "final_position_error": "|x_s - x_m| at the stop time (the position drift of a wave channel, F T / b at rest)",
    "max_velocity_error": "max |v_s - v_m| (Definition 2)",
    "velocity_error_first": "max |v_s - v_m| over the first window (Definition 3)",
    "velocity_error_last": "max |v_s - v_m| over the last window (Definition 3)",
    "velocity_error_ratio": "last / first window max |v_s - v_m| (-> 0: asymptotic weak transparency, Definition 3)",
    "ms_velocity_error_max": "largest windowed mean square of v_s - v_m, Eq. (67) (Definitions 4-5)",
    "ms_velocity_error_last": "windowed mean square of v_s - v_m over the last window, Eq. (67)",
    "velocity_growth_rate": "ln(max |v_m| over the last quarter / max over the third) / (a quarter of the run), "
    "in 1/s: the growth (> 0: an unstable loop) or decay of the master's motion",
    "max_tracking_error": "max |e_i| over the joints and the whole run",
    "max_tracking_error_last": "max |e_i| over the joints and the last 10 % of the run",
    "final_V": "the Lyapunov value V at the stop time",
    "max_abs_value": "max |value| of every recorded signal (what the stability verdict bounds)",
}
_TELEOP = tuple(m for m in METRICS if "velocity" in m or "force" in m or "position" in m)
#: the analytic stability boundaries a heat map can draw (sweep files' ``margin``; :func:`margin_curve`)
MARGINS = {"force_reflection": "the one-way delay margin T* of direct force reflection (python-control)"}
_POSITION = ("max_position_error", "final_position_error")


# ---------------------------------------------------------------------------------------------- VALUES and RANGE


def _number(text: str, whole: str, expected: str) -> Decimal:
    """A finite decimal number from ``text`` (part of ``whole``), or a one-line ValueError."""
    try:
        value = Decimal(text.strip())
    except InvalidOperation:
        raise ValueError(f"{whole!r}: expected {expected}; {text.strip()!r} is not a number") from None
    if not value.is_finite():
        raise ValueError(f"{whole!r}: expected {expected}; {text.strip()!r} is not finite")
    return value


def _count_of(text: str, whole: str, expected: str) -> int:
    value = _number(text, whole, expected)
    if value != value.to_integral_value() or not 1 <= value <= MAX_RUNS:
        raise ValueError(
            f"{whole!r}: expected {expected}; the count {text.strip()!r} is not a whole number 1..{MAX_RUNS}"
        )
    return int(value)


def _float(value: Decimal, whole: str) -> float:
    number = float(value)
    if not math.isfinite(number):
        raise ValueError(f"{whole!r}: {value} is beyond the range of a float")
    return number


_VALUES_SYNTAX = "VALUES as 1,2,5 or start:step:stop or lin:a:b:n or log:a:b:n"


def parse_values(text: str) -> list[float]:
    """The values of a VALUES text (see the module docstring); a ValueError (one line) for anything else."""
    if not isinstance(text, str) or not text.strip():
        raise ValueError(f"{text!r}: expected {_VALUES_SYNTAX}")
    whole = text.strip()
    head, _, rest = whole.partition(":")
    kind = head.strip().lower()
    if kind in ("lin", "log"):
        parts = rest.split(":")
        syntax = f"{kind}:a:b:n"
        if len(parts) != 3:
            raise ValueError(f"{whole!r}: expected {syntax} (three fields after '{kind}:')")
        a, b = (_number(p, whole, syntax) for p in parts[:2])
        n = _count_of(parts[2], whole, syntax)
        if n == 1 and a != b:
            raise ValueError(f"{whole!r}: expected {syntax} with n >= 2 (or a = b for one value)")
        if kind == "log":
            if not (a > 0 and b > 0):
                raise ValueError(f"{whole!r}: expected {syntax} with a > 0 and b > 0")
            la, lb = math.log10(_float(a, whole)), math.log10(_float(b, whole))
            values = [10.0 ** (la + (lb - la) * k / (n - 1)) for k in range(1, n - 1)]
        else:
            values = [_float(a + (b - a) * k / (n - 1), whole) for k in range(1, n - 1)]
        return [_float(a, whole), *values] + ([_float(b, whole)] if n > 1 else [])
    if ":" in whole:
        parts = whole.split(":")
        syntax = "start:step:stop"
        if len(parts) != 3:
            raise ValueError(f"{whole!r}: expected {syntax} (or lin:a:b:n, log:a:b:n, a list 1,2,5)")
        start, step, stop = (_number(p, whole, syntax) for p in parts)
        if step == 0 or (stop - start) * step < 0:
            raise ValueError(f"{whole!r}: expected {syntax} with a step that is not 0 and leads from start to stop")
        n = int((stop - start) / step) + 1  # exact: Decimal division, truncated (the stop if it lies on the grid)
        if n > MAX_RUNS:
            raise ValueError(f"{whole!r}: expected {syntax} of at most {MAX_RUNS} values, got {n}")
        return [_float(start + k * step, whole) for k in range(n)]
    values = [_float(_number(p, whole, _VALUES_SYNTAX), whole) for p in whole.split(",")]
    if len(values) > MAX_RUNS:
        raise ValueError(f"{whole!r}: expected at most {MAX_RUNS} values")
    return values


def parse_range(text: str) -> tuple[float, float, bool]:
    """``(lo, hi, log)`` of a RANGE text ``lo:hi`` or ``log:lo:hi``; a ValueError (one line) for anything else."""
    syntax = "a RANGE lo:hi or log:lo:hi (lo < hi)"
    if not isinstance(text, str) or not text.strip():
        raise ValueError(f"{text!r}: expected {syntax}")
    whole = text.strip()
    parts = whole.split(":")
    log = parts[0].strip().lower() == "log"
    if log:
        parts = parts[1:]
    if len(parts) != 2:
        raise ValueError(f"{whole!r}: expected {syntax}")
    lo, hi = (_float(_number(p, whole, syntax), whole) for p in parts)
    if not lo < hi:
        raise ValueError(f"{whole!r}: expected {syntax}")
    if log and lo <= 0:
        raise ValueError(f"{whole!r}: expected log:lo:hi with lo > 0")
    return lo, hi, log


def parse_param(text: str) -> tuple[str, str]:
    """``COMP.NAME=VALUES`` (or ``A.x+B.y=VALUES``) split into the name and the values text (not yet parsed)."""
    key, sep, values = text.partition("=") if isinstance(text, str) else ("", "", "")
    key = key.strip()
    if not sep or not key or not values.strip():
        raise ValueError(f"{text!r}: expected COMP.NAME=VALUES")
    for name in targets(key):
        comp, dot, var = name.partition(".")
        if not dot or not comp or not var:
            raise ValueError(f"{text!r}: expected COMP.NAME=VALUES, and {name!r} is not COMP.NAME")
    return key, values.strip()


# -------------------------------------------------------------------------------------------------------- designs


@dataclass(frozen=True)
class Design:
    """A table of runs: ``values[k]`` are the parameter values of run k (run index k), in the order of ``names``."""

    names: tuple[str, ...]
    values: np.ndarray  # (runs, parameters), float64
    kind: str = "grid"  # grid, random or lhs
    seed: int | None = None

    def __len__(self) -> int:
        return int(self.values.shape[0])

    def table(self) -> pd.DataFrame:
        """The design as a DataFrame: the column ``run``, then one column per parameter."""
        import pandas as pd

        frame = pd.DataFrame({"run": np.arange(len(self), dtype=np.int64)})
        for j, name in enumerate(self.names):
            frame[name] = self.values[:, j].astype(np.float64)
        return frame


def _check_names(names: Sequence[str]) -> tuple[str, ...]:
    if not names:
        raise ValueError("a design needs at least one parameter")
    seen: set[str] = set()
    for name in names:
        for target in targets(name):
            if target in seen:
                raise ValueError(f"{target!r}: a parameter set twice in one design")
            seen.add(target)
    return tuple(names)


def grid(params: Mapping[str, Sequence[float] | str]) -> Design:
    """The full grid over ``{name: values}`` (values a list or a VALUES text), in the order given: the last
    parameter varies fastest (run 0 takes every first value)."""
    names = _check_names(list(params))
    axes = [parse_values(v) if isinstance(v, str) else [float(x) for x in v] for v in params.values()]
    size = math.prod(len(a) for a in axes)
    if size > MAX_RUNS or not size:
        raise ValueError(f"a grid of 1..{MAX_RUNS} runs, got {size}")
    values = np.array(list(itertools.product(*axes)), dtype=np.float64).reshape(size, len(names))
    return Design(names, values, "grid")


def _ranges(params: Mapping[str, tuple[float, float, bool] | str]) -> list[tuple[float, float, bool]]:
    return [parse_range(v) if isinstance(v, str) else (float(v[0]), float(v[1]), bool(v[2])) for v in params.values()]


def _check_samples(samples: int) -> int:
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or not 1 <= samples <= MAX_RUNS:
        raise ValueError(f"samples: expected a whole number from 1 to {MAX_RUNS}, got {samples!r}")
    return int(samples)


def _scale(u: np.ndarray, ranges: list[tuple[float, float, bool]]) -> np.ndarray:
    """Unit-cube samples ``u`` mapped onto the ranges (log ranges: uniform in log10)."""
    out = np.empty_like(u)
    for j, (lo, hi, log) in enumerate(ranges):
        if log:
            out[:, j] = 10.0 ** (math.log10(lo) + u[:, j] * (math.log10(hi) - math.log10(lo)))
        else:
            out[:, j] = lo + u[:, j] * (hi - lo)
    return out


def random_design(params: Mapping[str, tuple[float, float, bool] | str], samples: int, seed: int = 0) -> Design:
    """``samples`` independent uniform (or log-uniform) samples over the RANGEs ``{name: 'lo:hi' | 'log:lo:hi'}``,
    the same for the same seed (``numpy.random.default_rng(seed)``)."""
    names = _check_names(list(params))
    ranges = _ranges(params)
    n = _check_samples(samples)
    u = np.random.default_rng(seed).random((n, len(names)))
    return Design(names, _scale(u, ranges), "random", seed)


def lhs_design(params: Mapping[str, tuple[float, float, bool] | str], samples: int, seed: int = 0) -> Design:
    """A Latin-hypercube sample: each parameter's range cut into ``samples`` strata of equal width (in log10 for a
    log range), each stratum holding exactly one sample, at a uniform random point inside it; the strata of the
    parameters are paired by independent random permutations.  The same for the same seed."""
    names = _check_names(list(params))
    ranges = _ranges(params)
    n = _check_samples(samples)
    rng = np.random.default_rng(seed)
    u = np.empty((n, len(names)))
    for j in range(len(names)):
        u[:, j] = (rng.permutation(n) + rng.random(n)) / n
    return Design(names, _scale(u, ranges), "lhs", seed)


def make_design(params: Sequence[str], kind: str = "grid", samples: int | None = None, seed: int = 0) -> Design:
    """A design from ``COMP.NAME=VALUES`` texts (grid) or ``COMP.NAME=RANGE`` texts (random, lhs)."""
    pairs = [parse_param(p) for p in params]
    if len({k for k, _ in pairs}) != len(pairs):
        raise ValueError("each parameter once per design")
    mapping = dict(pairs)
    if kind == "grid":
        if samples is not None:
            raise ValueError("--samples: expected --design random or lhs (a grid takes every value)")
        return grid(mapping)
    if kind not in ("random", "lhs"):
        raise ValueError(f"design {kind!r}: expected grid, random or lhs")
    if samples is None:
        raise ValueError(f"design {kind}: expected a number of samples")
    return (random_design if kind == "random" else lhs_design)(mapping, samples, seed)


# ----------------------------------------------------------------------------------------------------- one run


def check_parameters(system: System, names: Sequence[str]) -> None:
    """Raise a one-line ValueError unless every design parameter is a parameter or input of its component's FMU."""
    from fmpy import read_model_description

    variables: dict[str, dict] = {}
    for key in names:
        for target in targets(key):
            comp, dot, var = target.partition(".")
            if not dot or comp not in system.components:
                known = ", ".join(system.components)
                raise ValueError(f"{system.source}: --param {target}: expected COMP.NAME with COMP one of {known}")
            if comp not in variables:
                md = read_model_description(str(system.components[comp].fmu))
                variables[comp] = {v.name: v for v in md.modelVariables}
            v = variables[comp].get(var)
            if v is None or not settable(v):
                raise ValueError(
                    f"{system.source}: --param {target}: expected a parameter or input of the FMU of {comp}"
                )


def signals(system: System) -> list[str]:
    """The signals a run of ``system`` records (every connected output and ``record``), as :func:`cosim.run`."""
    return sorted({f"{c.src}.{c.src_var}" for c in system.connections} | set(system.record))


def _joint_errors(names: Sequence[str]) -> list[tuple[int, int | None]]:
    """(column of e[i], None) for every recorded e / e[i]; else (column of q[i], column of q_d[i])."""
    import re

    found = [(k, None) for k, n in enumerate(names) if re.fullmatch(r"e(\[\d+\])?", variable(n))]
    if found:
        return found
    pairs: list[tuple[int, int | None]] = []
    for k, n in enumerate(names):
        m = re.fullmatch(r"q(\[\d+\])?", variable(n))
        d = column_of(list(names), f"q_d{m.group(1) or ''}") if m else None
        if d is not None:
            pairs.append((k, d))
    return pairs


def metric_names(system: System) -> list[str]:
    """The metrics :func:`run_metrics` computes for ``system`` (by its recorded signals), in table order."""
    names = signals(system)
    have = {variable(n) for n in names}
    out = []
    if {"F_h", "F_e", "v_m", "v_s"} <= have:
        out += [m for m in _TELEOP if m not in _POSITION or {"x_m", "x_s"} <= have]
    if _joint_errors(names):
        out += ["max_tracking_error", "max_tracking_error_last"]
    if "V" in have:
        out.append("final_V")
    out.append("max_abs_value")
    return out


def default_window(stop_time: float) -> float:
    """The window of Definitions 3-5 (Eq. 67) when none is given: 1 s, or a quarter of a shorter run."""
    return min(1.0, stop_time / 4)


def run_metrics(time: np.ndarray, names: Sequence[str], values: np.ndarray, window: float) -> dict[str, float]:
    """The metrics (:data:`METRICS`) that apply to a run's recorded signals: the transparency metrics of
    :func:`cosim.analysis.metrics.transparency` where F_h, F_e, v_m, v_s are recorded, the tracking errors where
    e[i] (or q[i] and q_d[i]) are, V at the end, the largest |value|."""
    from .analysis.metrics import transparency

    names = list(names)
    out: dict[str, float] = {}

    def col(var: str) -> np.ndarray | None:
        k = column_of(names, var)
        return None if k is None else values[:, k]

    F_h, F_e, v_m, v_s = col("F_h"), col("F_e"), col("v_m"), col("v_s")
    if F_h is not None and F_e is not None and v_m is not None and v_s is not None:
        tr = transparency(time, F_h, F_e, v_m, v_s, window=window)
        out["max_force_error"] = tr.max_force_error
        x_m, x_s = col("x_m"), col("x_s")
        if x_m is not None and x_s is not None:
            out["max_position_error"] = float(np.abs(x_s - x_m).max())
            out["final_position_error"] = float(abs(x_s[-1] - x_m[-1]))
        out["final_force_error"] = float(abs(F_h[-1] - F_e[-1]))
        out["max_velocity_error"] = float(np.abs(v_s - v_m).max())
        out["velocity_error_first"] = tr.max_velocity_error_first
        out["velocity_error_last"] = tr.max_velocity_error_last
        out["velocity_error_ratio"] = tr.velocity_error_ratio
        ms = tr.mean_square_velocity_error
        out["ms_velocity_error_max"] = float(ms.max()) if ms.size else math.nan
        out["ms_velocity_error_last"] = float(ms[-1]) if ms.size else math.nan
        out["velocity_growth_rate"] = growth_rate(time, v_m)
    pairs = _joint_errors(names)
    if pairs:
        errors = np.column_stack([values[:, a] - (0.0 if b is None else values[:, b]) for a, b in pairs])
        last = time >= time[0] + 0.9 * (time[-1] - time[0])
        out["max_tracking_error"] = float(np.abs(errors).max())
        out["max_tracking_error_last"] = float(np.abs(errors[last]).max())
    V = col("V")
    if V is not None:
        out["final_V"] = float(V[-1])
    out["max_abs_value"] = float(np.abs(values).max()) if values.size else 0.0
    return out


def growth_rate(time: np.ndarray, x: np.ndarray) -> float:
    """ln(max |x| over the last quarter of the run / max |x| over the third quarter) / (the quarter's length), in
    1/s: for x ≈ A e^{σt} cos(ωt + φ) with several periods per quarter, σ to within (ln of the peak's position in
    its window) / quarter; > 0 for a growing motion (an unstable loop), < 0 for a decaying one.  NaN when x is 0
    over the third quarter (nothing moves)."""
    t = np.asarray(time, dtype=float)
    a = np.abs(np.asarray(x, dtype=float))
    t0, t1 = float(t[0]), float(t[-1])
    quarter = (t1 - t0) / 4
    third = a[(t >= t0 + 2 * quarter) & (t < t0 + 3 * quarter)]
    last = a[t >= t0 + 3 * quarter]
    if quarter <= 0 or not third.size or not last.size or third.max() == 0.0:
        return math.nan
    with np.errstate(divide="ignore"):
        return float(np.log(last.max() / third.max()) / quarter)


def _one_line(text: str) -> str:
    line = " ".join(str(text).split())
    return line if len(line) <= _ERROR_CHARS else line[: _ERROR_CHARS - 3] + "..."


def _verdict(values: np.ndarray, names: Sequence[str], time: np.ndarray, bound: float) -> str:
    """'' if every recorded value is finite and within ``bound``; else the first offending value, named."""
    with np.errstate(invalid="ignore"):
        bad = ~(np.abs(values) <= bound)
    if not bad.any():
        return ""
    r, c = np.argwhere(bad)[0]
    return f"{names[c]} diverged: {values[r, c]:.6g} at t = {time[r]:g} s (bound {bound:g})"


def _with_advice(exc: Exception, system: System, names: Sequence[str], values: Sequence[float]) -> str:
    """A divergence's message, with the stable step of an unstable stiff contact (cosim.analysis.contact)."""
    from .analysis.contact import contact_advice

    advice = contact_advice(with_parameters(system, names, values))
    return f"{exc}; {advice}" if advice else str(exc)


def run_one(system: System, names: Sequence[str], values: Sequence[float], settings: Mapping[str, Any]) -> dict:
    """One run of the design: the parameters applied, the system run, its metrics and verdict, as a row (a dict
    of ``status``, ``error`` and the metrics).  Never raises for a failing run: it becomes a row."""
    from .master import CosimError, DivergenceError, run

    bound = float(settings.get("bound", DEFAULT_BOUND))
    row: dict[str, Any] = {"status": "ok", "error": ""}
    try:
        unpack = unpack_once if settings.get("reuse_extraction", True) else None
        pool = instance_pool() if settings.get("reuse_instances", True) else None
        result = run(with_parameters(system, names, values), divergence_limit=bound, unpack=unpack, pool=pool)
    except DivergenceError as exc:
        return {"status": "diverged", "error": _one_line(_with_advice(exc, system, names, values))}
    except CosimError as exc:
        if "diverg" in str(exc):
            return {"status": "diverged", "error": _one_line(_with_advice(exc, system, names, values))}
        return {"status": "failed", "error": _one_line(exc)}
    except Exception as exc:  # a bad value for an FMU, anything else: recorded, the sweep goes on
        return {"status": "failed", "error": _one_line(f"{type(exc).__name__}: {exc}")}
    window = settings.get("window") or default_window(system.stop_time)
    try:
        row.update(run_metrics(result.time, result.names, result.values, window))
    except Exception as exc:
        row.update(status="failed", error=_one_line(f"metrics: {type(exc).__name__}: {exc}"))
    problem = _verdict(result.values, result.names, result.time, bound)
    if problem:
        row.update(status="diverged", error=_one_line(problem))
    return row


# ------------------------------------- per worker process: FMUs unpacked once, instances kept and reset between runs

_POOL: list[Any] = []  # the process's InstancePool, made on first use


def instance_pool() -> Any:
    """This process's :class:`cosim.master.InstancePool` (instances reset and reused between the runs of a
    worker; freed when the process exits)."""
    from .master import InstancePool

    with _LOCK:
        if not _POOL:
            pool = InstancePool()
            _POOL.append(pool)
            atexit.register(pool.close)
        return _POOL[0]


_UNPACKED: dict[tuple[str, int, int], str] = {}  # (FMU path, size, mtime) -> its folder, unpacked once per process
_CACHE_ROOT: list[str] = []
_LOCK = threading.RLock()


def _cache_root() -> str:
    if not _CACHE_ROOT:
        root = tempfile.mkdtemp(prefix=f"cosim-sweep-{os.getpid()}-")
        _CACHE_ROOT.append(root)
        atexit.register(shutil.rmtree, root, True)
    return _CACHE_ROOT[0]


def _link_tree(src: str, dst: str) -> None:
    """``src`` reproduced under ``dst``: files hard-linked (a copy where links fail), the binaries copied (a shared
    library reached through a second link to the same file would be loaded once, its state shared by both
    instances)."""
    for root, dirs, files in os.walk(src):
        rel = os.path.relpath(root, src)
        here = os.path.join(dst, rel) if rel != "." else dst
        for d in dirs:
            os.makedirs(os.path.join(here, d), exist_ok=True)
        binary = rel.split(os.sep)[0] == "binaries"
        for f in files:
            a, b = os.path.join(root, f), os.path.join(here, f)
            if binary:
                shutil.copy2(a, b)
                continue
            try:
                os.link(a, b)
            except OSError:
                shutil.copy2(a, b)


def unpack_once(spec: Any, where: str) -> str:
    """The ``unpack`` of :func:`cosim.run` for sweeps: the master's checked unpacking
    (:func:`cosim.master.unpack_fmu`) done once per FMU file and process; every later instance gets a fresh
    folder of links to it (the master removes that folder after the run, as it removes its own)."""
    from .master import unpack_fmu

    try:
        st = os.stat(spec.fmu)
    except OSError:
        return unpack_fmu(spec, where)
    key = (str(spec.fmu), st.st_size, st.st_mtime_ns)
    with _LOCK:
        source = _UNPACKED.get(key)
        if source is None or not os.path.isdir(source):
            folder = unpack_fmu(spec, where)  # the master's checks (entries, sizes) and unpacking
            source = tempfile.mkdtemp(prefix="fmu-", dir=_cache_root())
            shutil.copytree(folder, source, dirs_exist_ok=True)
            _UNPACKED[key] = source
            return folder
    folder = tempfile.mkdtemp(prefix="cosim-fmu-")
    try:
        _link_tree(source, folder)
    except BaseException:
        shutil.rmtree(folder, ignore_errors=True)
        raise
    return folder


def run_batch(
    system: System, names: Sequence[str], runs: Sequence[tuple[int, Sequence[float]]], settings: Mapping
) -> list[dict]:
    """The task of a worker: several runs ``(run index, values)`` of the design, one row (dict) each."""
    rows = []
    for index, values in runs:
        row = run_one(system, names, values, settings)
        row["run"] = int(index)
        rows.append(row)
    return rows


# ------------------------------------------------------------------------------------------------------- tables


def columns(design: Design, metrics: Sequence[str]) -> list[str]:
    """The result table's columns, in order: run, the parameters, the metrics, status, error."""
    return ["run", *design.names, *metrics, "status", "error"]


def _frame(design: Design, metrics: Sequence[str], rows: Sequence[Mapping]) -> pd.DataFrame:
    """Rows (dicts from :func:`run_batch`) as a table with the fixed columns and dtypes, sorted by run."""
    import pandas as pd

    rows = sorted(rows, key=lambda r: int(r["run"]))
    index = np.array([int(r["run"]) for r in rows], dtype=np.int64)
    data: dict[str, Any] = {"run": index}
    for j, name in enumerate(design.names):
        data[name] = design.values[index, j].astype(np.float64) if len(index) else np.zeros(0)
    for m in metrics:
        data[m] = np.array([float(r.get(m, math.nan)) for r in rows], dtype=np.float64)
    data["status"] = pd.array([str(r["status"]) for r in rows], dtype="string")
    data["error"] = pd.array([str(r.get("error", "")) for r in rows], dtype="string")
    return pd.DataFrame(data, columns=columns(design, metrics))


def write_parquet(frame: pd.DataFrame, path: Path) -> Path:
    """``frame`` as Parquet, deterministically: no index, no pandas metadata, fixed writer options (the same table
    gives the same bytes with the same pyarrow), written atomically."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from .files import atomic_write

    table = pa.Table.from_pandas(frame, preserve_index=False).replace_schema_metadata(None)

    def write(tmp: str) -> None:
        pq.write_table(
            table,
            tmp,
            compression="zstd",
            compression_level=3,
            use_dictionary=False,
            write_statistics=True,
            version="2.6",
            store_schema=False,
        )

    atomic_write(Path(path), write)
    return Path(path)


def read_parquet(path: str | Path) -> pd.DataFrame:
    """A table written by :func:`write_parquet` (status and error as pandas strings)."""
    import pyarrow.parquet as pq

    frame = pq.read_table(path).to_pandas()
    for name in ("status", "error"):
        if name in frame:
            frame[name] = frame[name].astype("string")
    return frame


def _config(system: System, design: Design, metrics: Sequence[str], settings: Mapping) -> dict:
    """What makes two sweeps the same (a resumed sweep must match the one it continues)."""
    return {
        "system": system.name,
        "step": system.step,
        "stop_time": system.stop_time,
        "parameters": {c.name: dict(sorted(c.parameters.items())) for c in system.components.values()},
        "fmus": {c.name: c.fmu.name for c in system.components.values()},
        "design": {"names": list(design.names), "kind": design.kind, "seed": design.seed, "runs": len(design)},
        "metrics": list(metrics),
        "bound": settings["bound"],
        "window": settings["window"],
    }


# -------------------------------------------------------------------------------------------------------- sweep


#: seconds of work a task should hold at least (scheduling a task costs a few ms: a batch of short runs amortises
#: it), and the estimated wall time per FMU macro step used to guess a run's length (measured: about 2 us)
TASK_SECONDS, SECONDS_PER_FMU_STEP = 0.5, 2e-6


def default_batch(runs: int, workers: int, run_seconds: float | None = None) -> int:
    """Runs per task: about four tasks per worker (load balance), at most 16 runs (resume granularity); with an
    estimate ``run_seconds`` of one run, no more runs than make :data:`TASK_SECONDS` (runs of a second or more go
    one per task, so the last tasks leave a worker idle for one run at most)."""
    size = max(1, min(16, math.ceil(runs / (4 * max(workers, 1)))))
    if run_seconds is not None and run_seconds > 0:
        size = max(1, min(size, math.ceil(TASK_SECONDS / run_seconds)))
    return size


def estimated_run_seconds(system: System) -> float:
    """A rough wall time of one run: macro steps x FMU steps per macro step x :data:`SECONDS_PER_FMU_STEP`."""
    steps = system.stop_time / system.step
    return steps * sum(1.0 / c.every for c in system.components.values()) * SECONDS_PER_FMU_STEP


def _prepare_out(out: Path, design: Design, config: dict) -> dict[int, dict]:
    """Create ``out`` (or check that it holds this sweep); the rows already written in ``out/parts``."""
    out.mkdir(parents=True, exist_ok=True)
    cfg_path = out / "sweep.json"
    text = json.dumps(config, indent=1, sort_keys=True) + "\n"
    design_path = out / "design.parquet"
    if cfg_path.exists():
        if cfg_path.read_text(encoding="utf-8") != text:
            raise ValueError(f"{out}: holds another sweep (sweep.json differs): expected a new or empty --out")
        if design_path.exists() and not read_parquet(design_path).equals(design.table()):
            raise ValueError(f"{out}: holds another design (design.parquet differs): expected a new or empty --out")
    else:
        from .files import atomic_write

        atomic_write(cfg_path, lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))
    write_parquet(design.table(), design_path)
    done: dict[int, dict] = {}
    parts = out / "parts"
    if parts.is_dir():
        for part in sorted(parts.glob("part-*.parquet")):
            frame = read_parquet(part)
            for record in frame.to_dict("records"):
                index = int(record["run"])
                if 0 <= index < len(design):
                    done[index] = record
    return done


def sweep(
    system: System | str | Path,
    design: Design,
    metrics: Sequence[str] | None = None,
    scheduler: str | None = None,
    workers: int = 2,
    batch: int | None = None,
    out: str | Path | None = None,
    csv: bool = False,
    progress: bool | None = None,
    bound: float = DEFAULT_BOUND,
    window: float | None = None,
    reuse_extraction: bool = True,
    reuse_instances: bool = True,
    timeout: float = 30.0,
) -> pd.DataFrame:
    """Run every run of ``design`` on ``system`` and return the result table (run, parameters, metrics, status,
    error; sorted by run).

    ``scheduler`` None: a ``LocalCluster`` of ``workers`` processes with one thread each, closed at the end; an
    address (``tcp://host:port``): that cluster's scheduler (``timeout`` seconds to connect).  ``batch`` runs per
    task (default :func:`default_batch`).  ``metrics``: the metric columns (default every metric that applies,
    :func:`metric_names`).  A run is ``diverged`` if a recorded value is non-finite or beyond ``bound``, ``failed``
    if it raised; its error text is kept.  ``window``: the window of Definitions 3-5 (default
    :func:`default_window`).  With ``out``: ``out/results.parquet`` (``results.csv`` with ``csv``), and per
    finished batch ``out/parts/part-*.parquet``, from which a sweep started again with the same ``out`` resumes.
    ``progress``: a tqdm bar on stderr (None: only on a terminal).  ``reuse_extraction``: each worker unpacks each
    FMU file once (:func:`unpack_once`); ``reuse_instances``: each worker keeps its FMU instances between runs and
    resets them (:func:`instance_pool`); both change no result (tested), only the time per run."""
    from .load import load_system

    if not isinstance(system, System):
        system = load_system(system)
    if not isinstance(design, Design) or not len(design):
        raise ValueError("design: expected a Design with at least one run")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers: expected a whole number >= 1, got {workers!r}")
    if not (isinstance(bound, (int, float)) and bound > 0):
        raise ValueError(f"bound: expected a positive number, got {bound!r}")
    check_parameters(system, design.names)
    available = metric_names(system)
    if metrics is None:
        metrics = available
    else:
        unknown = [m for m in metrics if m not in available]
        if unknown:
            raise ValueError(f"--metric {unknown[0]}: expected one of {', '.join(available)} (for {system.name})")
        metrics = [m for m in available if m in metrics]  # the table's order
    settings = {
        "bound": float(bound),
        "window": float(window) if window else default_window(system.stop_time),
        "reuse_extraction": reuse_extraction,
        "reuse_instances": reuse_instances,
    }
    out_dir = Path(out) if out is not None else None
    done: dict[int, dict] = {}
    if out_dir is not None:
        done = _prepare_out(out_dir, design, _config(system, design, metrics, settings))
    todo = [k for k in range(len(design)) if k not in done]
    rows = list(done.values())
    if todo:
        size = batch or default_batch(len(todo), workers, estimated_run_seconds(system))
        if isinstance(size, bool) or not isinstance(size, int) or size < 1:
            raise ValueError(f"batch: expected a whole number >= 1, got {batch!r}")
        batches = [todo[i : i + size] for i in range(0, len(todo), size)]
        rows += _run_batches(system, design, batches, settings, scheduler, workers, out_dir, progress, timeout)
    frame = _frame(design, metrics, rows)
    if out_dir is not None:
        write_parquet(frame, out_dir / "results.parquet")
        if csv:
            from .files import atomic_write

            atomic_write(out_dir / "results.csv", lambda tmp: frame.to_csv(tmp, index=False, lineterminator="\n"))
    return frame


def _client(scheduler: str | None, workers: int, timeout: float) -> tuple[Any, list[Any]]:
    """(client, what to close after the sweep): a LocalCluster of ``workers`` single-threaded processes, or the
    scheduler at ``scheduler`` — through this process's default Client when that is connected to it (a second
    Client in one process received its results late: the last ones 4 s after the tasks ended); that one is the
    caller's and stays open."""
    import logging

    from dask.distributed import Client, LocalCluster

    if scheduler is None:
        import dask

        # the workers' statistical profiler samples every thread's stack each 10 ms, taking the GIL from the
        # Python-heavy runs (measured: 13 % -> 8 % overhead per run on one worker): off in the sweep's own cluster
        # (on a cluster of your own: DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED=False for the workers)
        with dask.config.set({"distributed.worker.profile.enabled": False}):
            cluster = LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
                silence_logs=logging.ERROR,
            )
        try:
            client = Client(cluster)
            return client, [client, cluster]
        except BaseException:
            cluster.close()
            raise
    try:  # a Client of this process already connected to that scheduler (a notebook's): use it
        from dask.distributed import default_client

        existing = default_client()
        if existing.status == "running" and existing.scheduler.address == scheduler:
            return existing, []
    except (ValueError, AttributeError):  # no default client
        pass
    client = Client(scheduler, timeout=timeout)
    return client, [client]


def _run_batches(
    system: System,
    design: Design,
    batches: list[list[int]],
    settings: Mapping,
    scheduler: str | None,
    workers: int,
    out: Path | None,
    progress: bool | None,
    timeout: float,
) -> list[dict]:
    """Submit the batches, collect their rows as they finish (and write each as a part file)."""
    from dask.distributed import wait
    from tqdm import tqdm

    client, owned = _client(scheduler, workers, timeout)
    rows: list[dict] = []
    try:
        shared = client.scatter(system, broadcast=True)
        names = list(design.names)

        def submit(runs: list[int]) -> Any:
            pairs = [(k, [float(x) for x in design.values[k]]) for k in runs]
            fut = client.submit(run_batch, shared, names, pairs, dict(settings), pure=False)
            pending[fut.key] = runs
            return fut

        pending: dict[str, list[int]] = {}
        active = {submit(b) for b in batches}
        total = sum(len(b) for b in batches)
        with tqdm(
            total=total,
            desc=f"sweep {system.name}",
            unit="run",
            disable=None if progress is None else not progress,
            file=sys.stderr,
            leave=False,
        ) as bar:
            while active:
                done, active = wait(active, return_when="FIRST_COMPLETED")
                for fut in sorted(done, key=lambda f: min(pending[f.key])):
                    runs = pending.pop(fut.key)
                    try:
                        got = fut.result()
                    except Exception as exc:  # the task was lost (a worker died, e.g. an FMU crashed the process)
                        if len(runs) > 1:  # again, one run per task: only the culprit fails
                            for k in runs:
                                active.add(submit([k]))
                            continue
                        error = _one_line(f"{type(exc).__name__}: {exc}")
                        got = [{"run": runs[0], "status": "failed", "error": error}]
                    rows += got
                    if out is not None:
                        metrics = metric_names(system)
                        part = out / "parts" / f"part-{min(runs):08d}-{max(runs):08d}.parquet"
                        write_parquet(_frame(design, metrics, got), part)
                    bar.update(len(got))
    finally:
        for thing in owned:  # the client first, then the cluster
            thing.close()
    return rows


# -------------------------------------------------------------------------------------------------- sweep files

SPEC_KEYS = (
    "system",
    "params",
    "design",
    "samples",
    "seed",
    "metrics",
    "stop_time",
    "workers",
    "batch",
    "bound",
    "window",
    "plot",
    "margin",
    "csv",
    "description",
)


@dataclass(frozen=True)
class SweepSpec:
    """A sweep file (``examples/sweeps/*.yaml``): a mapping under the key ``sweep`` with the system (a path relative
    to the file), the parameters ``{COMP.NAME: VALUES or RANGE}`` and the options of ``cosim sweep``."""

    system: Path
    params: tuple[str, ...]  # COMP.NAME=VALUES texts
    design: str = "grid"
    samples: int | None = None
    seed: int = 0
    metrics: tuple[str, ...] | None = None
    stop_time: float | None = None
    workers: int | None = None
    batch: int | None = None
    bound: float | None = None
    window: float | None = None
    plot: tuple[str, ...] = ()
    margin: str | None = None  # an analytic boundary drawn on the heat maps (:data:`MARGINS`)
    csv: bool = False
    description: str = ""


def is_spec(path: str | Path) -> bool:
    """True if ``path`` is a YAML file whose top-level mapping has the key ``sweep`` (a sweep file, not a system)."""
    path = Path(path)
    if path.suffix.lower() not in (".yaml", ".yml") or not path.is_file():
        return False
    from .system import load_yaml, read_text

    try:
        doc = load_yaml(read_text(path), str(path))
    except ValueError:
        return False
    return isinstance(doc, dict) and "sweep" in doc


def _margin(path: Path, kind: str | None) -> str | None:
    if kind is not None and kind not in MARGINS:
        raise ValueError(f"{path}: sweep.margin: expected one of {', '.join(MARGINS)}, got {kind!r}")
    return kind


def load_spec(path: str | Path) -> SweepSpec:
    """Read a sweep file; a one-line ValueError (file, field, expectation) for a bad one."""
    from .system import load_yaml, read_text

    path = Path(path)
    doc = load_yaml(read_text(path, what="sweep file"), str(path))
    body = doc.get("sweep") if isinstance(doc, dict) else None
    if not isinstance(body, dict) or set(doc) != {"sweep"}:
        raise ValueError(f"{path}: <root>: expected a mapping with the one key 'sweep'")
    for key in body:
        if key not in SPEC_KEYS:
            raise ValueError(f"{path}: sweep.{key}: expected one of {', '.join(SPEC_KEYS)}")

    def typed(key: str, kinds: tuple[type, ...], what: str, default: Any = None) -> Any:
        value = body.get(key, default)
        if value is not None and (isinstance(value, bool) is not (bool in kinds) or not isinstance(value, kinds)):
            raise ValueError(f"{path}: sweep.{key}: expected {what}, got {value!r}")
        return value

    system = typed("system", (str,), "a path to a system file (relative to the sweep file)")
    if not system:
        raise ValueError(f"{path}: sweep.system: expected a path to a system file")
    params = body.get("params")
    if not isinstance(params, dict) or not params:
        raise ValueError(f"{path}: sweep.params: expected a mapping COMP.NAME: VALUES (or RANGE)")
    texts = []
    for key, value in params.items():
        if isinstance(value, bool) or not isinstance(value, (str, int, float, list)):
            raise ValueError(f"{path}: sweep.params.{key}: expected VALUES text, a number or a list of numbers")
        if isinstance(value, list):
            value = ",".join(str(v) for v in value)
        texts.append(f"{key}={value}")
    metrics = body.get("metrics")
    if metrics is not None and (not isinstance(metrics, list) or not all(isinstance(m, str) for m in metrics)):
        raise ValueError(f"{path}: sweep.metrics: expected a list of metric names")
    plot = body.get("plot", [])
    plot = [plot] if isinstance(plot, str) else plot
    if not isinstance(plot, list) or not all(isinstance(m, str) for m in plot):
        raise ValueError(f"{path}: sweep.plot: expected a metric name or a list of them")
    return SweepSpec(
        system=(path.parent / system).resolve(),
        params=tuple(texts),
        design=typed("design", (str,), "grid, random or lhs", "grid"),
        samples=typed("samples", (int,), "a whole number"),
        seed=typed("seed", (int,), "a whole number", 0),
        metrics=tuple(metrics) if metrics is not None else None,
        stop_time=typed("stop_time", (int, float), "a number (s)"),
        workers=typed("workers", (int,), "a whole number"),
        batch=typed("batch", (int,), "a whole number"),
        bound=typed("bound", (int, float), "a number"),
        window=typed("window", (int, float), "a number (s)"),
        plot=tuple(plot),
        margin=_margin(path, typed("margin", (str,), f"one of {', '.join(MARGINS)}")),
        csv=bool(typed("csv", (bool,), "true or false", False)),
        description=str(body.get("description", "") or ""),
    )


# -------------------------------------------------------------------------------------------------------- plots


def margin_curve(system: System, design: Design, kind: str = "force_reflection", points: int = 200) -> dict:
    """An analytic stability boundary to draw on a heat map over a channel's ``delay`` and one other parameter:
    ``{delay parameter: T*(v), other parameter: v}`` for ``points`` values v over the design's range of the
    other one (log-spaced if its values are), T* the one-way delay margin of :data:`MARGINS` ``[kind]``
    (:func:`cosim.verify.scenarios.force_reflection_margin_curve`: python-control's phase margin over crossover
    of L(s) e^{-2sT}, from the system's parameters).  T* is inf where the loop is stable for every delay."""
    from .verify.scenarios import force_reflection_margin_curve

    if kind not in MARGINS:
        raise ValueError(f"margin: expected one of {', '.join(MARGINS)}, got {kind!r}")
    delay = [n for n in design.names if all(t.endswith(".delay") for t in targets(n))]
    if len(design.names) != 2 or len(delay) != 1:
        raise ValueError(
            f"margin: expected a design over a channel's delay and one other parameter, got {', '.join(design.names)}"
        )
    other = next(n for n in design.names if n != delay[0])
    v = np.unique(design.values[:, list(design.names).index(other)])
    if log_spaced(v) or (v.size == 2 and (v > 0).all() and v.max() > 10 * v.min()):
        dense = np.geomspace(v.min(), v.max(), points)
    else:
        dense = np.linspace(v.min(), v.max(), points)
    return {delay[0]: force_reflection_margin_curve(system, other, dense), other: dense}


def _index_of(values: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """Positions of ``values`` on a heat map axis whose cells 0, 1, ... hold the sorted ``axis`` values: piecewise
    linear between cell centres (in log where the axis is log-spaced), extended by the end spacing, NaN beyond the
    axis's outer cell edges."""
    u = np.asarray(axis, dtype=float)
    x = np.asarray(values, dtype=float)
    if log_spaced(u):
        u = np.log(u)
        with np.errstate(divide="ignore", invalid="ignore"):
            x = np.where(x > 0, np.log(np.where(x > 0, x, 1.0)), -np.inf)
    if u.size == 1:
        return np.where(x == u[0], 0.0, np.nan)
    pos = np.interp(x, u, np.arange(u.size, dtype=float))
    pos = np.where(x < u[0], (x - u[0]) / (u[1] - u[0]), pos)
    pos = np.where(x > u[-1], u.size - 1 + (x - u[-1]) / (u[-1] - u[-2]), pos)
    return np.where(np.isfinite(x) & (pos >= -0.5) & (pos <= u.size - 0.5), pos, np.nan)


def log_spaced(values: Sequence[float]) -> bool:
    """True for positive values that are log-spaced: three or more distinct values evenly spaced in log but not in
    linear scale, or more than three unevenly spaced ones (samples) spanning over two decades."""
    v = np.unique(np.asarray(values, dtype=float))
    if v.size < 3 or not (v > 0).all():
        return False
    lv = np.log(v)
    even_log = bool(np.allclose(np.diff(lv), lv[1] - lv[0], rtol=1e-6, atol=0))
    even_lin = bool(np.allclose(np.diff(v), v[1] - v[0], rtol=1e-6, atol=0))
    if even_log or even_lin:
        return even_log and not even_lin
    return v.size > 3 and v.max() / v.min() > 100


def plot_sweep(
    table: pd.DataFrame,
    metric: str,
    out: str | Path,
    params: Sequence[str] | None = None,
    title: str | None = None,
    boundary: Mapping[str, np.ndarray] | None = None,
    boundary_label: str = "analytic stability boundary",
    subject: str = "",
) -> Path:
    """A PNG of ``metric`` against the design parameters: a curve over one parameter (log x if its values are
    log-spaced), a heat map over two (a grid; a scatter for samples), the diverged runs marked with a red x (the
    stability boundary), the failed ones with a grey x.  ``params``: which (default the parameter columns, at most
    two).  ``boundary``: a curve ``{parameter: values}`` over the plotted parameters (:func:`margin_curve`),
    drawn dashed with ``boundary_label``; over one parameter, a vertical line at each of its values.  ``subject``
    (the system's name) heads the default title.  A metric
    with both signs (a growth rate) gets a diverging colour map centred on 0."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.colors import LogNorm, TwoSlopeNorm
    from matplotlib.figure import Figure

    from .files import atomic_write

    if metric not in table.columns:
        raise ValueError(f"--plot {metric}: expected one of the table's metrics")
    fixed = {"run", "status", "error", *METRICS}
    chosen = list(params) if params else [c for c in table.columns if c not in fixed]
    if not 1 <= len(chosen) <= 2:
        raise ValueError(f"plot: expected one or two parameters, got {len(chosen)} ({', '.join(chosen)}): choose")
    status = table["status"].astype(str).to_numpy()
    y = table[metric].to_numpy(dtype=float)
    ok = status == "ok"
    fig = Figure(figsize=(7.0, 5.0), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    counts = f"{int(ok.sum())} ok, {int((status == 'diverged').sum())} diverged"
    ax.set_title(title or (f"{subject}: " if subject else "") + f"{metric} ({counts})")
    if len(chosen) == 1:
        x = table[chosen[0]].to_numpy(dtype=float)
        order = np.argsort(x, kind="stable")
        xs, ys, oks = x[order], y[order], ok[order]
        ax.plot(xs[oks], ys[oks], "o-", color="C0", label=metric)
        for name, colour, label in (("diverged", "red", "diverged"), ("failed", "grey", "failed")):
            sel = status[order] == name
            if sel.any():
                ax.plot(
                    xs[sel],
                    np.zeros(sel.sum()),
                    "x",
                    color=colour,
                    markersize=10,
                    mew=2,
                    label=label,
                    transform=ax.get_xaxis_transform(),
                    clip_on=False,
                )
        if boundary is not None and chosen[0] in boundary:
            for k, at in enumerate(np.asarray(boundary[chosen[0]], dtype=float)):
                if np.isfinite(at):
                    ax.axvline(at, color="k", linestyle="--", linewidth=1.2, label=boundary_label if not k else None)
        if log_spaced(x):
            ax.set_xscale("log")
        finite = ys[oks & np.isfinite(ys)]
        if finite.size and (finite > 0).all() and finite.max() / finite.min() > 1e3:
            ax.set_yscale("log")
        ax.set_xlabel(chosen[0])
        ax.set_ylabel(metric)
        ax.legend(loc="best")
        ax.grid(True, alpha=0.3)
    else:
        xa, ya = (table[c].to_numpy(dtype=float) for c in chosen)
        ux, uy = np.unique(xa), np.unique(ya)
        finite = y[ok & np.isfinite(y)]
        cmap = "viridis"
        norm = (
            LogNorm(finite.min(), finite.max())
            if finite.size and (finite > 0).all() and finite.max() > 100 * finite.min()
            else None
        )
        if finite.size and finite.min() < 0 < finite.max():  # a signed metric (a growth rate): 0 is white
            norm, cmap = TwoSlopeNorm(0.0, finite.min(), finite.max()), "RdBu_r"
        curve = None
        if boundary is not None and set(chosen) <= set(boundary):
            curve = [np.asarray(boundary[c], dtype=float) for c in chosen]
        if ux.size * uy.size == len(table) and len(table) == len({(a, b) for a, b in zip(xa, ya)}):  # a full grid
            grid_ = np.full((uy.size, ux.size), np.nan)
            ix, iy = np.searchsorted(ux, xa), np.searchsorted(uy, ya)
            grid_[iy, ix] = np.where(ok, y, np.nan)
            mesh = ax.pcolormesh(
                np.arange(ux.size + 1) - 0.5,
                np.arange(uy.size + 1) - 0.5,
                grid_,
                norm=norm,
                cmap=cmap,
                shading="flat",
            )
            ax.set_xticks(range(ux.size), [f"{v:.3g}" for v in ux])
            ax.set_yticks(range(uy.size), [f"{v:.3g}" for v in uy])
            px, py = ix.astype(float), iy.astype(float)
            text = "k" if cmap == "RdBu_r" else "white"
            for k in np.flatnonzero(ok & np.isfinite(y)):
                ax.text(px[k], py[k], f"{y[k]:.3g}", ha="center", va="center", fontsize=7, color=text)
            if curve is not None:
                curve = [_index_of(curve[0], ux), _index_of(curve[1], uy)]
            ax.set_xlim(-0.5, ux.size - 0.5)
            ax.set_ylim(-0.5, uy.size - 0.5)
        else:
            mesh = ax.scatter(xa[ok], ya[ok], c=y[ok], norm=norm, cmap=cmap, s=30)
            px, py = xa, ya
            if log_spaced(xa):
                ax.set_xscale("log")
            if log_spaced(ya):
                ax.set_yscale("log")
        for name, colour in (("diverged", "red"), ("failed", "grey")):
            sel = status == name
            if sel.any():
                ax.plot(px[sel], py[sel], "x", color=colour, markersize=12, mew=2.5, label=name, linestyle="none")
        if curve is not None:
            ax.plot(curve[0], curve[1], "--", color="k", linewidth=2.0, label=boundary_label)
        if (~ok).any() or curve is not None:  # below the axes: the map's cells stay readable
            ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=3, fontsize=8, frameon=False)
        fig.colorbar(mesh, ax=ax, label=metric)
        ax.set_xlabel(chosen[0])
        ax.set_ylabel(chosen[1])
    out = Path(out)
    atomic_write(out, lambda tmp: fig.savefig(tmp, format="png", metadata={"Software": None}))
    return out
