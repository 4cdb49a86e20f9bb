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
``loop_tolerance``.  Value references are resolved once; every get/set is one
batched call per FMU and direction.
"""

from __future__ import annotations

import ctypes
import shutil
import time as _time
from collections.abc import Callable
from dataclasses import dataclass, field

import fmpy
import numpy as np
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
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
    """A fixed list of value references with a ctypes buffer, for one get or set call."""

    def __init__(self, inst: Instance, names: list[str]):
        self.inst = inst
        self.names = names
        n = len(names)
        self.n = n
        self.refs = (ctypes.c_uint32 * max(n, 1))(*[inst.vr(v) for v in names])
        self.values = (ctypes.c_double * max(n, 1))()
        fmu = inst.fmu
        handle = fmu.component
        # raw ctypes entry points (fmpy's wrappers add logging work on every call)
        if inst.fmi3:
            self._get, self._set = _raw(fmu, "fmi3GetFloat64", 5), _raw(fmu, "fmi3SetFloat64", 5)
            self._args = (handle, self.refs, n, self.values, n)
        else:
            self._get, self._set = _raw(fmu, "fmi2GetReal", 4), _raw(fmu, "fmi2SetReal", 4)
            self._args = (handle, self.refs, n, self.values)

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


def _raw(fmu: object, name: str, nargs: int) -> object:
    """The FMU's C function ``name`` with argument types set (value-reference/value arrays)."""
    fn = getattr(fmu.dll, name)
    types = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_uint32), ctypes.c_size_t, ctypes.POINTER(ctypes.c_double)]
    fn.argtypes = types if nargs == 4 else [*types, ctypes.c_size_t]
    fn.restype = ctypes.c_int
    return fn


def _stepper(inst: Instance) -> Callable[[float, float], None]:
    """A doStep(t, h) callable on the raw C entry point; raises FMICallException on error."""
    fmu = inst.fmu
    handle = fmu.component
    if inst.fmi3:
        fn = fmu.dll.fmi3DoStep
        flag = ctypes.POINTER(ctypes.c_bool)
        fn.argtypes = [
            ctypes.c_void_p,
            ctypes.c_double,
            ctypes.c_double,
            ctypes.c_bool,
            flag,
            flag,
            flag,
            ctypes.POINTER(ctypes.c_double),
        ]
        flags = [ctypes.c_bool() for _ in range(3)]
        last = ctypes.c_double()
        refs = [ctypes.byref(f) for f in flags] + [ctypes.byref(last)]
        fn.restype = ctypes.c_int

        def step3(t: float, h: float) -> None:
            status = fn(handle, t, h, True, *refs)
            if status > 1:
                raise FMICallException("fmi3DoStep", status)

        return step3
    fn2 = fmu.dll.fmi2DoStep
    fn2.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
    fn2.restype = ctypes.c_int

    def step2(t: float, h: float) -> None:
        status = fn2(handle, t, h, 1)
        if status > 1:
            raise FMICallException("fmi2DoStep", status)

    return step2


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

    def logger(*args: object) -> None:
        message = args[-1]
        log.append(message.decode() if isinstance(message, bytes) else str(message))

    try:
        if fmi3:
            fmu.instantiate(logMessage=None)
            fmu.enterInitializationMode(startTime=start)
        else:
            fmu.instantiate()
            fmu.setupExperiment(startTime=start)
            fmu.enterInitializationMode()
        if spec.parameters:
            b = Batch(inst, list(spec.parameters))
            for k, value in enumerate(spec.parameters.values()):
                b.values[k] = value
            b.set()
        fmu.exitInitializationMode()
    except FMICallException as exc:
        raise CosimError(f"{spec.name} ({spec.fmu.name}): initialisation failed: {exc}") from None
    del logger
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
        gets = {n: Batch(insts[n], out_names[n]) for n in insts}
        sets = {n: Batch(insts[n], [c.dst_var for c in into[n]]) for n in insts}
        source = {n: [(gets[c.src], gets[c.src].names.index(c.src_var)) for c in into[n]] for n in insts}
        columns = [
            (gets[full.split(".", 1)[0]], gets[full.split(".", 1)[0]].names.index(full.split(".", 1)[1]))
            for full in wanted
        ]
        units = [insts[f.split(".", 1)[0]].unit(f.split(".", 1)[1]) for f in wanted]
        feeds = {n: any(insts[n].feedthrough.get(v) for v in gets[n].names) for n in insts}
        steppers = {n: _stepper(insts[n]) for n in insts}
        h = system.step
        steps = round(system.stop_time / h)
        values = np.empty((steps + 1, len(wanted)))
        times = np.arange(steps + 1) * h
        fmu_steps = 0
        step_time = 0.0
        clock = _time.perf_counter
        start = clock()

        def exchange(k: int) -> None:
            if system.algorithm == "jacobi":
                for n in order:
                    gets[n].get()
                for n in order:
                    if k % insts[n].spec.every == 0:
                        s = sets[n]
                        for j, (g, idx) in enumerate(source[n]):
                            s.values[j] = g.values[idx]
                        s.set()
                return
            # outputs that depend on no input are final at t_k: read everything first ...
            for n in order:
                if k % insts[n].spec.every == 0:  # a component not due holds its outputs
                    gets[n].get()
            # ... then set inputs in dependency order, re-reading direct-feedthrough outputs
            for n in order:
                if k % insts[n].spec.every == 0:
                    s = sets[n]
                    for j, (g, idx) in enumerate(source[n]):
                        s.values[j] = g.values[idx]
                    s.set()
                    if feeds[n]:
                        gets[n].get()

        for k in range(steps + 1):
            t = k * h
            current = None
            try:
                exchange(k)
                if system.loop_iterations:
                    for _ in range(system.loop_iterations):
                        before = [list(g.values) for g in gets.values()]
                        exchange(k)
                        change = max(
                            (abs(a - b) for g, old in zip(gets.values(), before) for a, b in zip(g.values, old)),
                            default=0.0,
                        )
                        if change <= system.loop_tolerance:
                            break
                for col, (g, idx) in enumerate(columns):
                    values[k, col] = g.values[idx]
                if k == steps:
                    break
                for n in order:
                    inst = insts[n]
                    every = inst.spec.every
                    if k % every == 0:
                        current = n
                        if profile:
                            t0 = clock()
                            steppers[n](t, h * every)
                            step_time += clock() - t0
                        else:
                            steppers[n](t, h * every)
                        fmu_steps += 1
            except FMICallException as exc:
                who = current or "an FMU"
                log = "; ".join(insts[who].log[-5:]) if who in insts else ""
                raise CosimError(f"{who}: {exc} at t = {t:g}" + (f" (log: {log})" if log else "")) from None
            if progress is not None and k % max(steps // 100, 1) == 0:
                progress(t / system.stop_time)
        wall = clock() - start
        return Result(times, list(wanted), units, values, wall, steps, fmu_steps, step_time)
    finally:
        for inst in insts.values():
            try:
                inst.fmu.terminate()
                inst.fmu.freeInstance()
            except Exception:
                pass
            shutil.rmtree(inst.unzip_dir, ignore_errors=True)
