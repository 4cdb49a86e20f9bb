"""The co-simulation master: fixed-step macro stepping of FMUs with fmpy.

At each communication point t_k:

* ``gauss-seidel`` (default): all outputs are read (those that depend on no
  input, per ModelStructure, are final at t_k); then, in the order of the
  direct-feedthrough dependency graph, each component's inputs are set and
  its direct-feedthrough outputs re-read, so every input at t_k is
  consistent.  Then every component due at t_k steps to t_k + every·h.
* ``jacobi``: all outputs are read first, then all inputs set, then all
  components step (a direct-feedthrough path then lags one macro step).
  At t = 0 the exchange is repeated (once per component) before the first
  step, so the initial inputs are consistent through every feedthrough path,
  as libcosim's initialization iterations make them.

An algebraic loop (a cycle through direct-feedthrough outputs) is refused with
the loop named, or, with ``loop_iterations > 0``, solved at every
communication point (:class:`LoopSolver`: Newton by default, or fixed-point
sweeps) to max |g(u) − u| ≤ ``loop_tolerance``; a loop not solved within
``loop_iterations`` updates stops the run with an error.  Connections must
join an output to an input.  Value references are resolved once; every
get/set is one batched call per FMU and direction.
"""

from __future__ import annotations

import ctypes
import itertools
import shutil
import tempfile
import threading
import time as _time
import zipfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import NoReturn

import fmpy.fmi1 as fmi1
import fmpy.fmi2 as fmi2
import numpy as np
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.fmi3 import FMU3Slave
from fmpy.logging import addLoggerProxy
from fmpy.model_description import ModelDescription, read_model_description

from .files import extract_zip, zip_problem
from .system import ComponentSpec, System, SystemError_, settable, whole_steps


class CosimError(RuntimeError):
    """A co-simulation failed; the message names the component and holds its log."""


class FMUError(CosimError):
    """The system as given cannot run: a component's FMU is unreadable, has no co-simulation interface or no
    binary for this platform, lacks a variable the system names, refuses the system's parameter values at
    initialisation, or the connections and loops are not what the master accepts (bad input: ``cosim`` exits 2)."""


class DivergenceError(CosimError):
    """A run diverged: an output became non-finite or exceeded the divergence limit (variable and time named)."""


@dataclass
class Instance:
    """One instantiated FMU with pre-resolved value references and buffers."""

    spec: ComponentSpec
    fmu: object
    fmi3: bool
    variables: dict[str, object]
    feedthrough: dict[str, set[str]]  # output name -> inputs it depends on directly
    log: list[str] = field(default_factory=list)
    unzip_dir: str = ""
    callbacks: object = None  # the FMI 2 callback struct (kept alive while the FMU lives)
    log_key: int = 0  # its key in _FMI2_LOGS
    pool_key: tuple = ()  # its key in the InstancePool that made it (empty: not pooled)

    def vr(self, name: str) -> int:
        """Value reference of a variable, with a readable error."""
        var = self.variables.get(name)
        if var is None:
            raise FMUError(f"{self.spec.name}: no variable {name!r} in {self.spec.fmu.name}")
        return var.valueReference

    def unit(self, name: str) -> str:
        """Unit of a variable ('' if none)."""
        var = self.variables[name]
        return getattr(var, "unit", None) or (getattr(var.declaredType, "unit", "") if var.declaredType else "") or ""


class Batch:
    """A fixed list of value references and a slice of a shared value buffer, for one get or set call.

    The C entry points are fresh ctypes function objects *without* ``argtypes`` (argument conversion with
    ``argtypes`` costs about 0.3 µs per call); every argument is therefore passed as a ctypes object of the
    exact C type (``c_void_p`` handle, ``c_size_t`` counts, arrays for pointers).
    """

    def __init__(self, inst: Instance, names: list[str], buffer: ctypes.Array | None = None, offset: int = 0):
        self.inst = inst
        self.names = names
        n = len(names)
        self.n = n
        self.offset = offset
        self.refs = (ctypes.c_uint32 * max(n, 1))(*[inst.vr(v) for v in names])
        if buffer is None:
            self.values = (ctypes.c_double * max(n, 1))()
        else:  # a view of buffer[offset : offset + n] (the batch writes/reads the shared buffer in place)
            self.values = (ctypes.c_double * max(n, 1)).from_buffer(buffer, 8 * offset)
        fmu = inst.fmu
        self.handle = ctypes.c_void_p(fmu.component)
        count = ctypes.c_size_t(n)
        if inst.fmi3:
            self._get, self._set = fmu.dll["fmi3GetFloat64"], fmu.dll["fmi3SetFloat64"]
            self._args = (self.handle, self.refs, count, self.values, count)
        else:
            self._get, self._set = fmu.dll["fmi2GetReal"], fmu.dll["fmi2SetReal"]
            self._args = (self.handle, self.refs, count, self.values)

    def get(self) -> None:
        """Read the variables into ``values``."""
        if self.n:
            status = self._get(*self._args)
            if status > 1:
                raise FMICallException("get", status)

    def set(self) -> None:
        """Write ``values`` into the variables."""
        if self.n:
            status = self._set(*self._args)
            if status > 1:
                raise FMICallException("set", status)


def _step_call(inst: Instance, h: float) -> tuple[object, tuple]:
    """The raw doStep entry point and its arguments after the time: ``fn(handle, t, *rest)``."""
    fmu = inst.fmu
    handle = ctypes.c_void_p(fmu.component)
    if inst.fmi3:
        flags = [ctypes.c_bool() for _ in range(3)]
        last = ctypes.c_double()
        rest = (ctypes.c_double(h), ctypes.c_bool(True), *[ctypes.byref(f) for f in flags], ctypes.byref(last))
        return fmu.dll["fmi3DoStep"], (handle, rest)
    return fmu.dll["fmi2DoStep"], (handle, (ctypes.c_double(h), ctypes.c_int(1)))


def _fmi2_dispatch(env: object, name: bytes, status: int, category: bytes, message: bytes) -> None:
    """The one Python logger behind fmpy's C logger proxy.  The proxy keeps the Python function in a single
    global slot, shared by every FMI 2 instance of the process (fmpy's default callbacks included), so a
    per-instance function there would be called after it is freed.  This module-level function (never freed)
    routes a message to the log of the instance whose ``componentEnvironment`` key it carries, and prints any
    other message as fmpy's own default logger does."""
    record = _FMI2_LOGS.get(env or 0)
    if record is not None:
        record(status, message)
    else:
        fmi1.printLogMessage(env, name, status, category, message)


_FMI2_DISPATCH = fmi2CallbackLoggerTYPE(_fmi2_dispatch)
_FMI2_LOGS: dict[int, Callable[[int, object], None]] = {}
_FMI2_KEYS = itertools.count(1)


def direct_feedthrough(md: ModelDescription) -> dict[str, set[str]]:
    """Output name -> the inputs it depends on directly (ModelStructure; an output without a dependency list
    depends on every input)."""
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    feed: dict[str, set[str]] = {}
    for unknown in md.outputs:
        deps = unknown.dependencies
        feed[unknown.variable.name] = set(inputs) if deps is None else {d.name for d in deps if d.causality == "input"}
    return feed


def _instantiate(
    spec: ComponentSpec,
    start: float,
    echo: Callable[[str], None] | None = None,
    unpack: Callable[[ComponentSpec, str], str] | None = None,
) -> Instance:
    where = f"{spec.name} ({spec.fmu})"
    try:
        md = read_model_description(str(spec.fmu))
    except Exception as exc:  # fmpy raises plain exceptions (bad zip, XML, schema): one line, no traceback
        raise FMUError(f"{where}: not a readable FMU: {str(exc).splitlines()[0] if str(exc) else exc!r}") from None
    if md.coSimulation is None:
        raise FMUError(f"{where}: the FMU does not support co-simulation")
    variables = {v.name: v for v in md.modelVariables}
    _check_parameters(spec, variables, where)  # before anything is instantiated or unpacked
    unzip = (unpack or unpack_fmu)(spec, where)
    fmi3 = md.fmiVersion.startswith("3")
    log: list[str] = []
    cls = FMU3Slave if fmi3 else FMU2Slave
    try:
        fmu = cls(
            guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier, instanceName=spec.name
        )
    except Exception as exc:  # no binary for this platform, unloadable library
        shutil.rmtree(unzip, ignore_errors=True)
        raise FMUError(f"{where}: cannot load the FMU's binary: {exc}") from None
    except BaseException:  # KeyboardInterrupt, SystemExit: nothing unpacked is left behind
        shutil.rmtree(unzip, ignore_errors=True)
        raise
    inst = Instance(spec, fmu, fmi3, variables, direct_feedthrough(md), log, unzip)
    labels = ("OK", "Warning", "Discard", "Error", "Fatal", "Pending")

    def record(status: int, message: object) -> None:
        text = message.decode("utf-8", "replace") if isinstance(message, bytes) else str(message)
        line = f"[{labels[status] if 0 <= status < len(labels) else status}] {text}"
        log.append(line)
        del log[:-50]  # keep the last messages only
        if echo is not None:
            echo(f"{spec.name}: {line}")

    try:
        if fmi3:
            fmu.instantiate(
                loggingOn=echo is not None,
                logMessage=lambda _env, status, _category, message: record(status, message),
            )
        else:
            # the FMI 2 logger is variadic: fmpy's C proxy formats the message, then calls the Python function
            # (its one global slot then holds _fmi2_dispatch for good: see there)
            key = next(_FMI2_KEYS)
            _FMI2_LOGS[key] = record
            callbacks = fmi2CallbackFunctions()
            callbacks.logger = _FMI2_DISPATCH
            callbacks.allocateMemory = fmi2.defaultCallbacks.allocateMemory
            callbacks.freeMemory = fmi2.defaultCallbacks.freeMemory
            callbacks.componentEnvironment = key
            addLoggerProxy(ctypes.byref(callbacks))
            inst.callbacks = callbacks  # alive as long as the instance
            inst.log_key = key
            fmu.instantiate(callbacks=callbacks, loggingOn=echo is not None)
        _initialise(inst, start)
    except BaseException as exc:  # FMICallException, fmpy's plain Exception when fmi2Instantiate returns NULL
        _initialisation_failed(inst, exc)
    return inst


def _check_parameters(spec: ComponentSpec, variables: dict, where: str) -> None:
    """Every parameter the spec sets is a parameter or an input of the FMU (an FMUError naming it, if not)."""
    for name in spec.parameters:
        var = variables.get(name)
        if var is None:
            raise FMUError(f"{where}: parameters.{name}: no such variable in the FMU")
        if not settable(var):
            raise FMUError(f"{where}: parameters.{name}: expected a parameter or an input, got a {var.causality}")


def _initialise(inst: Instance, start: float) -> None:
    """From Instantiated to Step Mode (FMI 3) / slaveInitialized (FMI 2): the experiment's start, the spec's
    parameter values set in Initialization Mode, exitInitializationMode."""
    fmu, spec = inst.fmu, inst.spec
    if inst.fmi3:
        fmu.enterInitializationMode(startTime=start)
    else:
        fmu.setupExperiment(startTime=start)
        fmu.enterInitializationMode()
    if spec.parameters:
        b = Batch(inst, list(spec.parameters))
        for k, value in enumerate(spec.parameters.values()):
            b.values[k] = value
        b.set()
    fmu.exitInitializationMode()


def _initialisation_failed(inst: Instance, exc: BaseException) -> NoReturn:
    """The instance freed (its folder removed), and ``exc`` raised again as a one-line CosimError with the
    FMU's last log messages (a KeyboardInterrupt or SystemExit as it is)."""
    detail = "; ".join(inst.log[-5:])
    _discard(inst)
    if not isinstance(exc, Exception):
        raise exc
    spec = inst.spec
    raise FMUError(
        f"{spec.name} ({spec.fmu.name}): initialisation failed: {exc}" + (f" (log: {detail})" if detail else "")
    ) from None


def _discard(inst: Instance, terminate: bool = False) -> None:
    """Free the instance (``terminate``: terminated first) and remove its unpacked folder; never raises."""
    fmu = inst.fmu
    if getattr(fmu, "component", None):
        if terminate:
            try:
                fmu.terminate()
            except Exception:  # not in a state that can terminate (after an error): freed anyway
                pass
        try:
            fmu.freeInstance()
        except Exception:
            pass
    _FMI2_LOGS.pop(inst.log_key, None)
    shutil.rmtree(inst.unzip_dir, ignore_errors=True)


class InstancePool:
    """FMU instances kept alive between runs in one process, for sweeps of many runs of one system.

    After a successful run the master hands each instance back (:meth:`release`): it is terminated and reset
    (``fmi2Reset`` / ``fmi3Reset``: every variable back to its start value, FMI 2.0 §2.1.6, FMI 3.0 §2.3.4)
    and kept, with its unpacked folder, its loaded binary and its parsed model description.  The next run of a
    component with the same FMU file (path, size, modification time) and instance name takes it
    (:meth:`acquire`) and initialises it again with that run's parameter values, which saves the unpacking,
    the library loading and the XML parsing of every instance (about 0.04 s per FMU here).  An instance whose
    run failed, or whose reset failed, is freed rather than kept.  Thread-safe; :meth:`close` frees every kept
    instance.
    """

    def __init__(self) -> None:
        self._idle: dict[tuple, list[Instance]] = {}
        self._lock = threading.Lock()
        self.created = 0  # instances made by this pool
        self.reused = 0  # acquisitions served by a kept instance

    @staticmethod
    def _key(spec: ComponentSpec) -> tuple:
        st = Path(spec.fmu).stat()
        return (str(spec.fmu), st.st_size, st.st_mtime_ns, spec.name)

    def acquire(
        self, spec: ComponentSpec, start: float, unpack: Callable[[ComponentSpec, str], str] | None = None
    ) -> Instance:
        """An initialised instance of ``spec`` at ``start``: a kept one reset earlier, or a new one."""
        try:
            key = self._key(spec)
        except OSError:
            return _instantiate(spec, start, None, unpack)  # its own readable error
        with self._lock:
            idle = self._idle.get(key)
            inst = idle.pop() if idle else None
        if inst is None:
            inst = _instantiate(spec, start, None, unpack)
            inst.pool_key = key
            with self._lock:
                self.created += 1
            return inst
        try:
            _check_parameters(spec, inst.variables, f"{spec.name} ({spec.fmu})")
        except FMUError:
            self.release_unused(key, inst)
            raise
        inst.spec = spec
        inst.log.clear()
        try:
            _initialise(inst, start)
        except BaseException as exc:
            _initialisation_failed(inst, exc)
        with self._lock:
            self.reused += 1
        return inst

    def release_unused(self, key: tuple, inst: Instance) -> None:
        """Give back an instance taken but not initialised (still reset): kept for the next run."""
        with self._lock:
            self._idle.setdefault(key, []).append(inst)

    def release(self, inst: Instance) -> None:
        """Terminate and reset ``inst`` and keep it; freed instead if either call fails."""
        try:
            inst.fmu.terminate()
            inst.fmu.reset()
        except Exception:
            _discard(inst)
            return
        with self._lock:
            self._idle.setdefault(inst.pool_key, []).append(inst)

    def close(self) -> None:
        """Free every kept instance and remove its folder."""
        with self._lock:
            kept = [inst for idle in self._idle.values() for inst in idle]
            self._idle.clear()
        for inst in kept:
            _discard(inst)

    def __len__(self) -> int:
        with self._lock:
            return sum(len(idle) for idle in self._idle.values())

    def __enter__(self) -> InstancePool:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


MAX_FMU_BYTES = 1 << 30  # unpacked size limit of an FMU
MAX_RESULT_BYTES = 1 << 31  # the result table: (macro steps + 1) x outputs read x 8 bytes
DIVERGENCE_LIMIT = 1e12  # |value| / max(1, |value at t = 0|) of an output beyond which a run has diverged
_WATCH_EVERY = 64  # communication points between two divergence checks (the first bad value is still found)


def unpack_fmu(spec: ComponentSpec, where: str) -> str:
    """Unpack the FMU into a fresh temporary folder (``cosim-fmu-*``) after checking its entries
    (:func:`cosim.files.zip_problem`); the folder is removed again on any failure, KeyboardInterrupt included."""
    folder = tempfile.mkdtemp(prefix="cosim-fmu-")
    try:
        with zipfile.ZipFile(spec.fmu) as zf:
            problem = zip_problem(zf, MAX_FMU_BYTES)
            if problem:
                field_, expected, got = problem
                raise FMUError(
                    f"{where}: not a readable FMU: {field_!r}: expected {expected}" + (f", got {got}" if got else "")
                )
            extract_zip(zf, Path(folder))
    except CosimError:
        shutil.rmtree(folder, ignore_errors=True)
        raise
    except (zipfile.BadZipFile, OSError, ValueError, EOFError) as exc:
        shutil.rmtree(folder, ignore_errors=True)
        raise FMUError(f"{where}: not a readable FMU: {str(exc).splitlines()[0] if str(exc) else exc!r}") from None
    except BaseException:
        shutil.rmtree(folder, ignore_errors=True)
        raise
    return folder


@dataclass
class Result:
    """Time series of the recorded outputs."""

    time: np.ndarray
    names: list[str]
    units: list[str]
    values: np.ndarray  # (steps + 1, len(names))
    wall_time: float
    macro_steps: int
    fmu_steps: int
    step_time: float = 0.0  # time spent inside doStep calls (measured with profile=True)
    loop_evaluations: int = 0  # evaluations of algebraic loops (set inputs, get outputs) over the run

    def __getitem__(self, name: str) -> np.ndarray:
        return self.values[:, self.names.index(name)]


def _feedthrough_edges(system: System, insts: dict[str, Instance]) -> dict[str, set[str]]:
    """Component graph: src → dst for every connection whose output depends directly on an input."""
    edges: dict[str, set[str]] = {c: set() for c in system.components}
    for c in system.connections:
        if insts[c.src].feedthrough.get(c.src_var):
            edges[c.src].add(c.dst)
    return edges


def strongly_connected(edges: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of ``edges`` (Tarjan), in topological order (sources first); the members of
    each keep the order of ``edges``."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []
    position = {n: p for p, n in enumerate(edges)}

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for nxt in sorted(edges[node], key=position.__getitem__):
            if nxt not in index:
                visit(nxt)
                low[node] = min(low[node], low[nxt])
            elif nxt in on_stack:
                low[node] = min(low[node], index[nxt])
        if low[node] == index[node]:
            members = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                members.append(member)
                if member == node:
                    break
            found.append(sorted(members, key=position.__getitem__))

    for node in edges:
        if node not in index:
            visit(node)
    return found[::-1]


def order_components(system: System, insts: dict[str, Instance]) -> list[str]:
    """Topological order over direct-feedthrough dependencies.  An algebraic loop is refused with the loop named,
    unless the system iterates loops (``loop_iterations > 0``): then the members of a loop are kept together
    (in file order) and the loop is solved at every communication point."""
    edges = _feedthrough_edges(system, insts)
    groups = strongly_connected(edges)
    for group in groups:
        if len(group) > 1 or group[0] in edges[group[0]]:
            if system.loop_iterations:
                continue
            loop = _a_cycle(edges, set(group))
            raise FMUError("algebraic loop through direct-feedthrough outputs: " + " -> ".join(loop))
    return [n for group in groups for n in group]


def _a_cycle(edges: dict[str, set[str]], members: set[str]) -> list[str]:
    """One cycle inside a strongly connected set, as a closed path a -> b -> ... -> a."""
    first = min(members, key=list(edges).index)
    path, seen = [first], {first}
    node = first
    while True:
        nxt = sorted(edges[node] & members, key=list(edges).index)
        back = [n for n in nxt if n in seen]
        if back:
            return [*path[path.index(back[0]) :], back[0]]
        node = nxt[0]
        path.append(node)
        seen.add(node)


def loop_connections(system: System, insts: dict[str, Instance]) -> list[list]:
    """The connections that close algebraic loops, one list per loop (strongly connected component of the
    feedthrough graph), loops in topological order: a direct-feedthrough output feeding a member of its own
    component."""
    edges = _feedthrough_edges(system, insts)
    loops = []
    for group in strongly_connected(edges):
        members = set(group)
        conns = [
            c
            for c in system.connections
            if c.src in members and c.dst in members and insts[c.src].feedthrough.get(c.src_var)
        ]
        if conns:
            loops.append(conns)
    return loops


class LoopSolver:
    """Solves one algebraic loop at a communication point: the loop inputs u (inputs fed by a direct-feedthrough
    output of the same loop) satisfy u = g(u), where g sets u (with every other input as it is), reads the loop
    components' outputs and maps them to the inputs.  Loops are solved in topological order, each followed by
    an exchange so that the components between two loops pass on consistent values.

    ``newton``: a quasi-Newton method on r(u) = g(u) − u: a forward-difference Jacobian, kept between updates
    and steps and corrected by Broyden's rank-one update after every update, computed anew when an update did
    not halve the residual or the observed rate would not reach the tolerance within the remaining updates — a
    linear loop is solved by one update whatever its gain (the inertial couplings of Eqs. 56/60 and 57/61);
    nonlinear ones (the K_D s‖Y‖² terms of Eqs. 90/104) take a few.  ``fixed-point``: repeated
    sweeps u ← g(u), which converge only if the loop gain is below one.  Either way, a loop not solved to
    ``loop_tolerance`` (max |g(u) − u|) within ``loop_iterations`` updates stops the run.
    """

    def __init__(self, method, conns, insts, gets, sets, into, S, G, tolerance, iterations, cell):
        self.method, self.tolerance, self.iterations, self.cell = method, tolerance, iterations, cell
        self.members = sorted({c.dst for c in conns} | {c.src for c in conns}, key=list(insts).index)
        for n in self.members:
            if insts[n].spec.every != 1:
                raise FMUError(f"{n}: a member of an algebraic loop must step every macro step (every: 1)")
        self.u_index = np.array([sets[c.dst].offset + into[c.dst].index(c) for c in conns], dtype=int)
        self.g_index = np.array([gets[c.src].offset + gets[c.src].names.index(c.src_var) for c in conns], dtype=int)
        self.S, self.G = np.ctypeslib.as_array(S), np.ctypeslib.as_array(G)
        self.labels = [str(c) for c in conns]
        self.inverse: np.ndarray | None = None  # ≈ (∂r/∂u)⁻¹, r(u) = g(u) − u: refreshed, then Broyden-updated
        self.evaluations = 0
        # the set/get calls of one evaluation as straight-line code (integer names and repr() literals only)
        ns: dict[str, object] = {"cell": cell, "FMICallException": FMICallException}
        code = ["def evaluate():"]
        for i, n in enumerate(self.members):
            for kind, batch, fn in (("set", sets[n], sets[n]._set), ("get", gets[n], gets[n]._get)):
                if batch.n:
                    ns[f"F{kind}{i}"], ns[f"A{kind}{i}"] = fn, batch._args
                    code.append(f"    st = F{kind}{i}(*A{kind}{i})")
                    code.append(f"    if st > 1: cell['who'] = {n!r}; raise FMICallException({kind!r}, st)")
        code.append("    return None")
        exec(compile("\n".join(code), "<cosim loop>", "exec"), ns)
        self._evaluate = ns["evaluate"]

    def residual(self, u: np.ndarray) -> np.ndarray:
        """r(u) = g(u) − u: set the loop inputs to u, evaluate the members, map their outputs to the inputs."""
        self.S[self.u_index] = u
        self._evaluate()
        self.evaluations += 1
        return self.G[self.g_index] - u

    def _refresh(self, u: np.ndarray, r: np.ndarray) -> None:
        """Forward-difference Jacobian of r at u (n more evaluations), inverted."""
        n = len(u)
        jac = np.empty((n, n))
        for j in range(n):
            du = 1e-6 * max(1.0, abs(u[j]))
            up = u.copy()
            up[j] += du
            jac[:, j] = (self.residual(up) - r) / du
        try:
            self.inverse = np.linalg.inv(jac)
        except np.linalg.LinAlgError:
            raise CosimError(
                "algebraic loop is singular (I - dg/du not invertible): " + "; ".join(self.labels)
            ) from None

    def solve(self, t: float) -> None:
        u = self.S[self.u_index].copy()
        r = self.residual(u)
        change = float(np.abs(r).max(initial=0.0))
        previous = np.inf
        updates = 0
        while change > self.tolerance:
            if updates == self.iterations:
                raise CosimError(
                    f"algebraic loop not converged at t = {t:g}: max |g(u) - u| = {change:.3g} "
                    f"(> loop_tolerance {self.tolerance:g}) after {updates} {self.method} updates; "
                    "loop: " + "; ".join(self.labels)
                )
            if self.method == "fixed-point":
                u = u + r
                previous, r = change, self.residual(u)
            else:
                # a fresh Jacobian when none is known, when the last update did not at least halve the residual,
                # or when the observed rate would not reach the tolerance within the remaining updates
                rate = change / previous
                left = self.iterations - updates
                if self.inverse is None or rate > 0.5 or change * rate ** max(left - 1, 0) > self.tolerance:
                    self._refresh(u, r)
                step = -self.inverse @ r
                u = u + step
                r_new = self.residual(u)
                # Broyden's ("good") update of the inverse Jacobian: keeps it current as the loop changes in time
                y = r_new - r
                hy = self.inverse @ y
                denominator = float(step @ hy)
                if denominator != 0.0 and np.isfinite(denominator):
                    self.inverse += np.outer(step - hy, step @ self.inverse) / denominator
                previous, r = change, r_new
            change = float(np.abs(r).max(initial=0.0))
            updates += 1
        self.S[self.u_index] = u
        self.cell["who"] = None


def _compile(system, order, insts, gets, sets, into, feeds, every, profile, G, S):
    """Straight-line Python for one communication point: ``exchange(k)`` (get/copy/set in the algorithm's
    order) and ``advance(k, t)`` (doStep of every due component).  No loops, dict look-ups or attribute
    accesses remain at run time; the status of every call is checked and names the component."""
    ns: dict[str, object] = {"G": G, "S": S}
    cell: dict[str, object] = {"who": None, "step_time": 0.0}
    ns["cell"] = cell
    ns["clock"] = _time.perf_counter
    ns["T"] = ctypes.c_double()
    ns["FMICallException"] = FMICallException
    idx = {n: i for i, n in enumerate(order)}

    def fail_code(name: str, what: str) -> list[str]:
        return [f"    if st > 1: cell['who'] = {name!r}; raise FMICallException({what!r}, st)"]

    def get(n: str) -> list[str]:
        g = gets[n]
        if not g.n:
            return []
        i = idx[n]
        ns[f"GET{i}"], ns[f"GA{i}"] = g._get, g._args
        return [f"    st = GET{i}(*GA{i})", *fail_code(n, "get")]

    def put(n: str) -> list[str]:
        s = sets[n]
        if not s.n:
            return []
        i = idx[n]
        ns[f"SET{i}"], ns[f"SA{i}"] = s._set, s._args
        lines = []
        for j, c in enumerate(into[n]):
            src = gets[c.src]
            lines.append(f"    S[{s.offset + j}] = G[{src.offset + src.names.index(c.src_var)}]")
        return [*lines, f"    st = SET{i}(*SA{i})", *fail_code(n, "set")]

    def due(n: str, body: list[str]) -> list[str]:
        if every[n] == 1 or not body:
            return body
        return [f"    if k % {every[n]} == 0:", *["    " + line for line in body]]

    code = ["def exchange(k):"]
    if system.algorithm == "jacobi":
        for n in order:
            code += get(n)
        for n in order:
            code += due(n, put(n))
    else:
        position = {n: p for p, n in enumerate(order)}
        for n in order:
            # a component whose outputs feed through is re-read after its inputs are set; its first read is
            # needed only if a component earlier in the order reads it (its outputs free of feedthrough)
            early = any(position[c.dst] <= position[n] for c in system.connections if c.src == n)
            if not feeds[n] or early or system.loop_iterations:
                code += due(n, get(n))
        for n in order:
            code += due(n, put(n) + (get(n) if feeds[n] else []))
    code.append("    return None")
    code.append("def advance(k, t):")
    code.append("    T.value = t")
    for n in order:
        i = idx[n]
        fn, (handle, rest) = _step_call(insts[n], system.step * every[n])
        ns[f"STEP{i}"], ns[f"H{i}"] = fn, handle
        ns[f"R{i}"] = rest
        call = [f"    st = STEP{i}(H{i}, T, *R{i})"]
        if profile:
            call = ["    c0 = clock()", *call, "    cell['step_time'] += clock() - c0"]
        code += due(n, call + fail_code(n, "fmi3DoStep" if insts[n].fmi3 else "fmi2DoStep"))
    code.append("    return None")
    exec(compile("\n".join(code), f"<cosim {system.name}>", "exec"), ns)
    return ns["exchange"], ns["advance"], cell


def _watch(rows: np.ndarray, lo: int, hi: int, h: float, names: list[str], limit: float) -> None:
    """Raise a :class:`CosimError` for the first value of ``rows[lo:hi]`` (row k: t = k·h) that is not finite or
    exceeds ``limit`` times max(1, its magnitude at t = 0) (a quantity that starts large, a Lyapunov value with a
    tiny Γ, is judged by its growth)."""
    if hi <= lo:
        return
    block = rows[lo:hi]
    with np.errstate(invalid="ignore"):
        bound = limit * np.maximum(1.0, np.nan_to_num(np.abs(rows[0]), nan=0.0, posinf=0.0))
        good = np.abs(block) <= bound
    if good.all():
        return
    r, c = np.argwhere(~good)[0]
    value = block[r, c]
    raise DivergenceError(
        f"{names[c]} diverged: {value:.6g} at t = {(lo + r) * h:g} s (expected a finite value of magnitude at most "
        f"{bound[c]:g}; a smaller step, or a stiffer solver inside the FMU, may help)"
    )


def _growth(rows: np.ndarray, k: int, h: float, names: list[str]) -> str:
    """``"<output> diverging (...), then: "`` for the fastest-growing output, if its max |value| over the last 100
    communication points before ``k`` is at least ten times its max |value| before them; else ``""``."""
    w = min(100, k // 2)
    if w < 1:
        return ""
    with np.errstate(invalid="ignore", divide="ignore"):
        recent = np.abs(rows[k - w : k]).max(axis=0)
        before = np.abs(rows[: k - w]).max(axis=0)
        ratio = np.where(before > 0, recent / np.maximum(before, 1e-300), 0.0)
    ratio = np.nan_to_num(ratio, nan=0.0, posinf=0.0)
    c = int(ratio.argmax())
    if not ratio[c] >= 10:
        return ""
    return (
        f"{names[c]} diverging (max |value| {before[c]:.3g} for t < {(k - w) * h:g} s, {recent[c]:.3g} for "
        f"{(k - w) * h:g} <= t < {k * h:g} s), then: "
    )


def run(
    system: System,
    record: list[str] | None = None,
    progress: Callable[[float], None] | None = None,
    profile: bool = False,
    fmi_log: Callable[[str], None] | None = None,
    divergence_limit: float = DIVERGENCE_LIMIT,
    unpack: Callable[[ComponentSpec, str], str] | None = None,
    pool: InstancePool | None = None,
) -> Result:
    """Run ``system`` from 0 to ``stop_time``; record ``record`` (default: every connected output).

    With ``profile`` the time spent inside the FMUs' doStep is measured
    (``Result.step_time``), so that the master's own overhead can be told apart.  With ``fmi_log`` the FMUs are
    instantiated with logging on and every message they log is passed to it (``"<component>: [<status>] …"``).

    ``unpack(spec, where)`` unpacks a component's FMU into a folder the run may delete when it ends (default
    :func:`unpack_fmu`; :mod:`cosim.sweep` passes one that unpacks each FMU file once per process).  With ``pool`` (an
    :class:`InstancePool`; not with ``fmi_log``) the instances are taken from the pool and, after a successful
    run, reset and handed back to it instead of freed.

    Divergence: an output read (recorded or exchanged) that is NaN, ±inf or beyond ``divergence_limit`` in
    magnitude stops the run with a :class:`CosimError` naming the component, the variable and the time of the
    first such value (checked every few communication points, so at most that many more steps are taken).  A
    run stopped by another error (a loop not converged, an FMU error) names the fastest-growing output if it
    grew tenfold over the last 100 steps.  Whatever the exit path (errors, KeyboardInterrupt), every FMU is
    freed and its unpacked folder removed.
    """
    steps = whole_steps(system.step, system.stop_time, system.source, "stop_time")
    outputs = {f"{c.src}.{c.src_var}" for c in system.connections} | set(record or system.record)
    size = (steps + 1) * (len(outputs) + 1) * 8
    if size > MAX_RESULT_BYTES:
        raise SystemError_(
            system.source,
            "stop_time",
            f"a result table of at most {MAX_RESULT_BYTES} bytes ((stop_time / step + 1) x outputs x 8)",
            f"{size:.3g} bytes",
        )
    insts: dict[str, Instance] = {}
    pooled = pool is not None and fmi_log is None
    done = False
    try:
        for name, spec in system.components.items():
            if pooled:
                insts[name] = pool.acquire(spec, 0.0, unpack)
            else:
                insts[name] = _instantiate(spec, 0.0, fmi_log, unpack)
        for c in system.connections:
            insts[c.src].vr(c.src_var)
            insts[c.dst].vr(c.dst_var)
            # FMI: a connection joins an output to an input (locals and parameters are not signals)
            for inst, var, want in ((insts[c.src], c.src_var, "output"), (insts[c.dst], c.dst_var, "input")):
                got = inst.variables[var].causality
                if got != want:
                    raise FMUError(f"connection {c}: {inst.spec.name}.{var} is a {got}, expected an {want}")
        order = list(system.components) if system.algorithm == "jacobi" else order_components(system, insts)
        into: dict[str, list] = {n: [] for n in insts}
        for c in system.connections:
            into[c.dst].append(c)
        # per component: batched input set, batched output get (connected outputs + recorded ones)
        wanted = record or sorted({f"{c.src}.{c.src_var}" for c in system.connections} | set(system.record))
        out_names: dict[str, list[str]] = {n: [] for n in insts}
        for full in wanted:
            comp, var = full.split(".", 1)
            if comp not in insts:
                raise FMUError(f"record: no component {comp!r}")
            insts[comp].vr(var)
            if var not in out_names[comp]:
                out_names[comp].append(var)
        for c in system.connections:
            if c.src_var not in out_names[c.src]:
                out_names[c.src].append(c.src_var)
        # all outputs read live in one buffer G (so a row of the record is one copy), all inputs set in S
        G = (ctypes.c_double * (sum(len(out_names[n]) for n in insts) + 1))()  # + 1: room for empty batches
        S = (ctypes.c_double * (sum(len(into[n]) for n in insts) + 1))()
        gets: dict[str, Batch] = {}
        sets: dict[str, Batch] = {}
        g_off = s_off = 0
        for n in insts:
            gets[n] = Batch(insts[n], out_names[n], G, g_off)
            sets[n] = Batch(insts[n], [c.dst_var for c in into[n]], S, s_off)
            g_off += len(out_names[n])
            s_off += len(into[n])
        split = [f.split(".", 1) for f in wanted]
        columns = [gets[comp].offset + gets[comp].names.index(var) for comp, var in split]
        units = [insts[f.split(".", 1)[0]].unit(f.split(".", 1)[1]) for f in wanted]
        feeds = {n: any(insts[n].feedthrough.get(v) for v in gets[n].names) for n in insts}
        h = system.step
        times = np.arange(steps + 1) * h
        every = {n: insts[n].spec.every for n in insts}
        fmu_steps = sum((steps + every[n] - 1) // every[n] for n in insts)
        exchange, advance, cell = _compile(system, order, insts, gets, sets, into, feeds, every, profile, G, S)
        solvers = []
        if system.loop_iterations:
            for conns in loop_connections(system, insts):
                solvers.append(
                    LoopSolver(
                        system.loop_solver,
                        conns,
                        insts,
                        gets,
                        sets,
                        into,
                        S,
                        G,
                        system.loop_tolerance,
                        system.loop_iterations,
                        cell,
                    )
                )
        rows = np.empty((steps + 1, len(G)))
        view = np.ctypeslib.as_array(G)
        g_names = [f"{n}.{v}" for n in insts for v in gets[n].names] + ["<none>"]
        watched = 0  # rows[:watched] are known finite and within the limit

        def watch(upto: int) -> None:
            nonlocal watched
            _watch(rows, watched, upto, h, g_names, divergence_limit)
            watched = upto

        clock = _time.perf_counter
        start = clock()
        k = 0
        try:
            for k in range(steps + 1):
                exchange(k)
                if k == 0 and system.algorithm == "jacobi":
                    # consistent initial inputs, as libcosim's initialization iterations find them: repeated
                    # exchanges settle every feedthrough path (at most one per component) before the first step
                    for _ in range(len(insts) - 1):
                        exchange(0)
                for solver in solvers:  # in topological order
                    solver.solve(k * h)
                    exchange(k)  # the consistent loop values to every component downstream
                rows[k] = view
                if k % _WATCH_EVERY == _WATCH_EVERY - 1 or k == steps:
                    watch(k + 1)
                if k == steps:
                    break
                advance(k, k * h)
                if progress is not None and k % max(steps // 100, 1) == 0:
                    progress(k * h / system.stop_time)
        except FMICallException as exc:
            watch(k)  # a diverged value before the failure is the cause to report
            who = cell["who"] or "an FMU"
            log = "; ".join(insts[who].log[-5:]) if who in insts else ""
            raise CosimError(
                _growth(rows, k, h, g_names) + f"{who}: {exc} at t = {k * h:g}" + (f" (log: {log})" if log else "")
            ) from None
        except DivergenceError:
            raise
        except CosimError as exc:  # a loop not converged or singular
            watch(k)
            raise CosimError(f"{_growth(rows, k, h, g_names)}{exc}") from None
        wall = clock() - start
        evaluations = sum(solver.evaluations for solver in solvers)
        values = rows[:, columns]
        result = Result(times, list(wanted), units, values, wall, steps, fmu_steps, cell["step_time"], evaluations)
        done = True
        return result
    finally:
        for inst in insts.values():
            if done and pooled and inst.pool_key:
                pool.release(inst)
            else:
                _discard(inst, terminate=True)
