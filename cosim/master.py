"""The co-simulation master: fixed-step macro stepping of FMUs with fmpy.

At each communication point t_k:

* ``gauss-seidel`` (default): all outputs are read (those that depend on no
  input, per ModelStructure, are final at t_k); then, in the order of the
  direct-feedthrough dependency graph, each component's inputs are set and
  its direct-feedthrough outputs re-read, so every input at t_k is
  consistent.  Then every component due at t_k steps to t_k + every·h.
* ``jacobi``: all outputs are read first, then all inputs set, then all
  components step (a direct-feedthrough path then lags one macro step).

An algebraic loop (a cycle through direct-feedthrough outputs) is refused with
the loop named, or, with ``loop_iterations > 0``, iterated at each
communication point until the loop's signals change by less than
``loop_tolerance`` (a loop that has not converged after ``loop_iterations``
sweeps stops the run with an error).  Connections must join an output to an
input.  Value references are resolved once; every get/set is one
batched call per FMU and direction.
"""

from __future__ import annotations

import ctypes
import shutil
import time as _time
from collections.abc import Callable
from dataclasses import dataclass, field

import fmpy
import fmpy.fmi2 as fmi2
import numpy as np
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.fmi3 import FMU3Slave
from fmpy.logging import addLoggerProxy
from fmpy.model_description import read_model_description

from .system import ComponentSpec, System


class CosimError(RuntimeError):
    """A co-simulation failed; the message names the component and holds its log."""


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

    def vr(self, name: str) -> int:
        """Value reference of a variable, with a readable error."""
        var = self.variables.get(name)
        if var is None:
            raise CosimError(f"{self.spec.name}: no variable {name!r} in {self.spec.fmu.name}")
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


def _instantiate(spec: ComponentSpec, start: float) -> Instance:
    md = read_model_description(str(spec.fmu))
    unzip = fmpy.extract(str(spec.fmu))
    fmi3 = md.fmiVersion.startswith("3")
    log: list[str] = []
    cls = FMU3Slave if fmi3 else FMU2Slave
    fmu = cls(
        guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier, instanceName=spec.name
    )
    variables = {v.name: v for v in md.modelVariables}
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    feed: dict[str, set[str]] = {}
    for unknown in md.outputs:
        deps = unknown.dependencies
        feed[unknown.variable.name] = set(inputs) if deps is None else {d.name for d in deps if d.causality == "input"}
    inst = Instance(spec, fmu, fmi3, variables, feed, log, unzip)
    labels = ("OK", "Warning", "Discard", "Error", "Fatal", "Pending")

    def record(status: int, message: object) -> None:
        text = message.decode("utf-8", "replace") if isinstance(message, bytes) else str(message)
        log.append(f"[{labels[status] if 0 <= status < len(labels) else status}] {text}")
        del log[:-50]  # keep the last messages only

    try:
        if fmi3:
            fmu.instantiate(logMessage=lambda _env, status, _category, message: record(status, message))
            fmu.enterInitializationMode(startTime=start)
        else:
            # the FMI 2 logger is variadic: fmpy's C proxy formats the message, then calls the Python function
            callbacks = fmi2CallbackFunctions()
            callbacks.logger = fmi2CallbackLoggerTYPE(
                lambda _env, _name, status, _category, message: record(status, message)
            )
            callbacks.allocateMemory = fmi2.defaultCallbacks.allocateMemory
            callbacks.freeMemory = fmi2.defaultCallbacks.freeMemory
            addLoggerProxy(ctypes.byref(callbacks))
            inst.callbacks = callbacks  # alive as long as the instance
            fmu.instantiate(callbacks=callbacks)
            fmu.setupExperiment(startTime=start)
            fmu.enterInitializationMode()
        if spec.parameters:
            b = Batch(inst, list(spec.parameters))
            for k, value in enumerate(spec.parameters.values()):
                b.values[k] = value
            b.set()
        fmu.exitInitializationMode()
    except FMICallException as exc:
        detail = "; ".join(log[-5:])
        raise CosimError(
            f"{spec.name} ({spec.fmu.name}): initialisation failed: {exc}" + (f" (log: {detail})" if detail else "")
        ) from None
    return inst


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

    def __getitem__(self, name: str) -> np.ndarray:
        return self.values[:, self.names.index(name)]


def order_components(system: System, insts: dict[str, Instance]) -> list[str]:
    """Topological order over direct-feedthrough dependencies; raise on an algebraic loop."""
    edges: dict[str, set[str]] = {c: set() for c in system.components}
    for c in system.connections:
        if insts[c.src].feedthrough.get(c.src_var):
            edges[c.src].add(c.dst)
    order: list[str] = []
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> None:
        if state.get(node) == 2:
            return
        if state.get(node) == 1:
            loop = [*stack[stack.index(node) :], node]
            raise CosimError("algebraic loop through direct-feedthrough outputs: " + " -> ".join(loop))
        state[node] = 1
        stack.append(node)
        for nxt in sorted(edges[node]):
            visit(nxt)
        stack.pop()
        state[node] = 2
        order.append(node)

    for node in system.components:
        visit(node)
    return order[::-1]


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


def run(
    system: System,
    record: list[str] | None = None,
    progress: Callable[[float], None] | None = None,
    profile: bool = False,
) -> Result:
    """Run ``system`` from 0 to ``stop_time``; record ``record`` (default: every connected output).

    With ``profile`` the time spent inside the FMUs' doStep is measured
    (``Result.step_time``), so that the master's own overhead can be told apart.
    """
    insts: dict[str, Instance] = {}
    try:
        for name, spec in system.components.items():
            insts[name] = _instantiate(spec, 0.0)
        for c in system.connections:
            insts[c.src].vr(c.src_var)
            insts[c.dst].vr(c.dst_var)
            # FMI: a connection joins an output to an input (locals and parameters are not signals)
            for inst, var, want in ((insts[c.src], c.src_var, "output"), (insts[c.dst], c.dst_var, "input")):
                got = inst.variables[var].causality
                if got != want:
                    raise CosimError(f"connection {c}: {inst.spec.name}.{var} is a {got}, expected an {want}")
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
                raise CosimError(f"record: no component {comp!r}")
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
        steps = round(system.stop_time / h)
        times = np.arange(steps + 1) * h
        every = {n: insts[n].spec.every for n in insts}
        fmu_steps = sum((steps + every[n] - 1) // every[n] for n in insts)
        exchange, advance, cell = _compile(system, order, insts, gets, sets, into, feeds, every, profile, G, S)
        rows = np.empty((steps + 1, len(G)))
        view = np.ctypeslib.as_array(G)
        clock = _time.perf_counter
        start = clock()
        k = 0
        try:
            for k in range(steps + 1):
                exchange(k)
                if system.loop_iterations:
                    for _ in range(system.loop_iterations):
                        before = view.copy()
                        exchange(k)
                        change = float(np.abs(view - before).max(initial=0.0))
                        if change <= system.loop_tolerance:
                            break
                    else:
                        raise CosimError(
                            f"algebraic loop not converged at t = {k * h:g}: the outputs still changed by {change:.3g} "
                            f"(> loop_tolerance {system.loop_tolerance:g}) after {system.loop_iterations} iterations"
                        )
                rows[k] = view
                if k == steps:
                    break
                advance(k, k * h)
                if progress is not None and k % max(steps // 100, 1) == 0:
                    progress(k * h / system.stop_time)
        except FMICallException as exc:
            who = cell["who"] or "an FMU"
            log = "; ".join(insts[who].log[-5:]) if who in insts else ""
            raise CosimError(f"{who}: {exc} at t = {k * h:g}" + (f" (log: {log})" if log else "")) from None
        wall = clock() - start
        return Result(times, list(wanted), units, rows[:, columns], wall, steps, fmu_steps, cell["step_time"])
    finally:
        for inst in insts.values():
            try:
                inst.fmu.terminate()
                inst.fmu.freeInstance()
            except Exception:
                pass
            shutil.rmtree(inst.unzip_dir, ignore_errors=True)
