"""The generic FMI layer (templates/fmu/fmu_core.c under fmi2_functions.c and fmi3_functions.c) against the rules
of FMI 2.0 and FMI 3.0, through fmpy's low-level API with our own callbacks (logger, memory): the exact status
of every call, values unchanged after a rejected call, one logged error per failure (status Error, category
logStatusError, whatever loggingOn says; a status the FMU cannot give is Discard, logged as such), the state
machine (every fmi2Error/fmi3Error, a call in a wrong state or a refused argument, puts the instance in the error
state, from which Reset leads back), the communication clock and its tolerance, the instance name, and
the resource location (FMI 2: the file URI forms and their percent-decoding; FMI 3: a directory path), its
limits and messages.  A C driver under AddressSanitizer covers the boundaries that only a memory checker can see
(one past the variable table, one past the path buffer) and the bytes the layer must not read (an uninitialised
path buffer: the stack is painted before the call).

Two FMUs, each for FMI 2 and 3: ``teleop_environment_constant`` (stateless direct feedthrough F_e = M0 a_s +
B0 v_s + K0 (x_s - x_wall), fixed parameters) and ``teleop_operator_csv`` (reads resources/force_table.csv on
entering initialization mode).  These tests are the mutation tests' contract of fmu_core.c (tools/mutants.py).
"""

from __future__ import annotations

import itertools
import math
import os
import shutil
import subprocess
import urllib.parse
from ctypes import byref, c_double, c_int, c_uint32, c_void_p
from dataclasses import dataclass
from pathlib import Path

import fmpy
import pytest
from fmpy import fmi2, fmi3
from fmpy.fmi1 import FMICallException, printLogMessage
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
from fmpy.logging import addLoggerProxy
from fmpy.model_description import ModelDescription, read_model_description

from modelgen.fmu.build import build_fmu
from modelgen.fmu.channel import channel_component
from modelgen.fmu.environment import environment_component
from modelgen.fmu.teleop import human_operator_component

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")

OK, WARNING, DISCARD, ERROR = 0, 1, 2, 3
VERSIONS = (2, 3)
PATH_MAX = 4096  # FMU_PATH_MAX: the resource location and the resource file path, with the final NUL
TABLE = "force_table.csv"
M0, B0, K0 = 0.5, 20.0, 1000.0  # the environment's start values


@dataclass(frozen=True)
class Built:
    path: Path
    md: ModelDescription
    unzipped: Path

    @property
    def vr(self) -> dict[str, int]:
        return {v.name: v.valueReference for v in self.md.modelVariables}


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> dict[tuple[str, int], Built]:
    out = tmp_path_factory.mktemp("contract")
    (out / "table.csv").write_text("0,0\n1,2\n")
    components = {
        "env": environment_component("constant"),
        "op": human_operator_component("csv", table=out / "table.csv", max_points=8),
    }
    result = {}
    for (kind, comp), version in itertools.product(components.items(), VERSIONS):
        path = build_fmu(comp, version, out / f"fmi{version}" / f"{comp.model_identifier}.fmu")
        unzipped = Path(fmpy.extract(str(path), unzipdir=str(out / f"x{version}_{kind}")))
        result[kind, version] = Built(path, read_model_description(str(path)), unzipped)
    wave = channel_component(signals=1, capacity=16, wave=True, defaults={"delay": 0.002})
    path = build_fmu(wave, 3, out / "fmi3" / f"{wave.model_identifier}.fmu")
    unzipped = Path(fmpy.extract(str(path), unzipdir=str(out / "x3_wave")))
    result["wave", 3] = Built(path, read_model_description(str(path)), unzipped)
    return result


# ---- our host: a logger per instance (by the environment pointer), memory accounting ------------------------


@dataclass(frozen=True)
class Log:
    status: int
    category: str
    message: str
    name: str | None  # FMI 2: the instance name the FMU passes; FMI 3 passes none


_LOGS: dict[int, list[Log]] = {}
_ENVIRONMENTS = itertools.count(0x1000)
_LIVE: set[int] = set()  # blocks handed out by our allocateMemory and not freed yet


def _fmi2_logger(env, name, status, category, message) -> None:
    """fmpy's FMI 2 logger proxy (it formats the variadic message) calls one Python logger for every FMI 2 instance
    of the process, since addLoggerProxy on our callbacks this one: it prints the messages of other instances as
    fmpy's default logger does."""
    if env not in _LOGS:  # someone else's instance (fmpy's default callbacks): print as fmpy does
        printLogMessage(env, name, status, category, message)
        return
    _LOGS[env].append(Log(status, category.decode(), message.decode(errors="replace"), name.decode(errors="replace")))


def _fmi3_logger(env, status, category, message) -> None:
    _LOGS[env].append(Log(status, category.decode(), message.decode(errors="replace"), None))


def _allocate(nobj: int, size: int) -> int | None:
    block = fmpy.calloc(nobj, size)
    if block:
        _LIVE.add(block)
    return block


def _free(block: int | None) -> None:
    if block:
        _LIVE.discard(block)
    fmpy.free(block)


# Module level: the C side keeps these pointers (fmpy's FMI 2 logger proxy is one global, see _fmi2_logger).
FMI2_LOGGER = fmi2.fmi2CallbackLoggerTYPE(_fmi2_logger)
FMI2_ALLOCATE = fmi2.fmi2CallbackAllocateMemoryTYPE(_allocate)
FMI2_FREE = fmi2.fmi2CallbackFreeMemoryTYPE(_free)
FMI3_LOGGER = fmi3.fmi3LogMessageCallback(_fmi3_logger)
DEFAULT = object()


def status_of(function, *args) -> int:
    """The status an FMI function returns (fmpy raises for Error and Fatal)."""
    try:
        return function(*args)
    except FMICallException as e:
        return e.status


def doubles(*values: float):
    return (c_double * len(values))(*values)


def refs(*vrs: int):
    return (c_uint32 * len(vrs))(*vrs)


class Instance:
    """One instance of a built FMU, driven through the raw FMI functions; every call returns the status."""

    def __init__(self, built: Built, name: bytes | None = b"contract", token: object = DEFAULT,
                 location: object = DEFAULT, logging_on: bool = False):  # fmt: skip
        self.built, self.vr = built, built.vr
        self.fmi3 = built.md.fmiVersion == "3.0"
        self.env = next(_ENVIRONMENTS)
        self.log = _LOGS.setdefault(self.env, [])
        cls = FMU3Slave if self.fmi3 else FMU2Slave
        self.fmu = cls(guid=built.md.guid, unzipDirectory=str(built.unzipped),
                       modelIdentifier=built.md.coSimulation.modelIdentifier, instanceName="contract")  # fmt: skip
        token = built.md.guid.encode() if token is DEFAULT else token
        if self.fmi3:
            location = (str(built.unzipped / "resources") + "/").encode() if location is DEFAULT else location
            self.c = self.fmu.fmi3InstantiateCoSimulation(
                name, token, location, False, logging_on, False, False, (fmi3.fmi3ValueReference * 0)(), 0,
                c_void_p(self.env), FMI3_LOGGER, fmi3.fmi3IntermediateUpdateCallback(),
            )  # fmt: skip
        else:
            location = (built.unzipped / "resources").as_uri().encode() if location is DEFAULT else location
            self.callbacks = fmi2.fmi2CallbackFunctions()
            self.callbacks.logger = FMI2_LOGGER
            self.callbacks.allocateMemory = FMI2_ALLOCATE
            self.callbacks.freeMemory = FMI2_FREE
            self.callbacks.componentEnvironment = self.env
            addLoggerProxy(byref(self.callbacks))
            self.c = self.fmu.fmi2Instantiate(
                name, fmi2.fmi2CoSimulation, token, location, byref(self.callbacks), False, logging_on
            )
        self.fmu.component = self.c
        self.t = 0.0

    def __bool__(self) -> bool:
        return bool(self.c)

    def f(self, name: str):
        """The fmpy wrapper of fmi2<name> or fmi3<name>."""
        return getattr(self.fmu, ("fmi3" if self.fmi3 else "fmi2") + name)

    def setup(self, start: float = 0.0) -> int:
        """FMI 2 only: fmi2SetupExperiment."""
        return status_of(self.fmu.fmi2SetupExperiment, self.c, False, 0.0, start, False, 0.0)

    def enter(self, start: float = 0.0) -> int:
        """FMI 2: fmi2SetupExperiment (if it fails, its status), then fmi2EnterInitializationMode; FMI 3:
        fmi3EnterInitializationMode."""
        self.t = start
        if self.fmi3:
            return status_of(self.fmu.fmi3EnterInitializationMode, self.c, False, 0.0, start, False, 0.0)
        status = self.setup(start)
        return status if status > WARNING else status_of(self.fmu.fmi2EnterInitializationMode, self.c)

    def enter_only(self) -> int:
        """fmi2EnterInitializationMode alone (FMI 3: with start time 0)."""
        if self.fmi3:
            return status_of(self.fmu.fmi3EnterInitializationMode, self.c, False, 0.0, 0.0, False, 0.0)
        return status_of(self.fmu.fmi2EnterInitializationMode, self.c)

    def exit(self) -> int:
        return status_of(self.f("ExitInitializationMode"), self.c)

    def start(self, start: float = 0.0, **values: float) -> Instance:
        """Instantiated → initialization mode (values set there) → step mode; every call must succeed."""
        assert self, self.log
        assert self.enter(start) == OK, self.log
        if values:
            assert self.set(values) == OK, self.log
        assert self.exit() == OK, self.log
        return self

    def terminate(self) -> int:
        return status_of(self.f("Terminate"), self.c)

    def reset(self) -> int:
        self.t = 0.0
        return status_of(self.f("Reset"), self.c)

    def free(self) -> None:
        if self.c:
            self.f("FreeInstance")(self.c)
        self.fmu.freeLibrary()

    def get_raw(self, vr, n: int, values) -> int:
        if self.fmi3:
            return status_of(self.fmu.fmi3GetFloat64, self.c, vr, n, values, n)
        return status_of(self.fmu.fmi2GetReal, self.c, vr, n, values)

    def set_raw(self, vr, n: int, values) -> int:
        if self.fmi3:
            return status_of(self.fmu.fmi3SetFloat64, self.c, vr, n, values, n)
        return status_of(self.fmu.fmi2SetReal, self.c, vr, n, values)

    def get(self, *names: str) -> tuple[int, list[float]]:
        values = doubles(*([math.nan] * len(names)))
        return self.get_raw(refs(*(self.vr[k] for k in names)), len(names), values), list(values)

    def value(self, name: str) -> float:
        status, (v,) = self.get(name)
        assert status == OK, self.log
        return v

    def set(self, values: dict[str, float]) -> int:
        return self.set_raw(refs(*(self.vr[k] for k in values)), len(values), doubles(*values.values()))

    def step(self, h: float, t: float | None = None) -> int:
        t = self.t if t is None else t
        if self.fmi3:
            flags = [fmi3.fmi3Boolean() for _ in range(3)]
            last = c_double(math.nan)
            status = status_of(self.fmu.fmi3DoStep, self.c, t, h, False, *map(byref, flags), byref(last))
            self.last_successful_time = last.value
        else:
            status = status_of(self.fmu.fmi2DoStep, self.c, t, h, False)
            value = c_double(math.nan)
            assert status_of(self.fmu.fmi2GetRealStatus, self.c, fmi2.fmi2LastSuccessfulTime, byref(value)) == OK
            self.last_successful_time = value.value
        if status == OK:
            self.t = self.last_successful_time
        return status

    def restart(self, start: float = 0.0, **values: float) -> Instance:
        """Reset (allowed in every state, the error state included), then :meth:`start`."""
        assert self.reset() == OK, self.log
        assert self.errors() == []
        return self.start(start, **values)

    def in_error_state(self) -> None:
        """The instance is in the error state: a step is refused as a call in a wrong state (FMI 2.0, 2.1.3:
        after fmi2Error "the simulation cannot be continued"; FMI 3.0, 2.2.3 likewise), the clock unchanged."""
        t = self.t
        assert self.step(0.1) == ERROR
        self.one_error("DoStep must not be called in state 'error'")
        assert self.t == t and self.value("time") == t

    def errors(self) -> list[Log]:
        """The messages logged since the last call of errors(); each must be an error of category
        logStatusError (the layer logs nothing else, but for Discard)."""
        logged = list(self.log)
        self.log.clear()
        for entry in logged:
            assert (entry.status, entry.category) == (ERROR, "logStatusError"), logged
        return logged

    def one_error(self, *words: str) -> str:
        """Exactly one error was logged since the last check, containing every one of ``words``."""
        logged = self.errors()
        assert len(logged) == 1, logged
        for word in words:
            assert word in logged[0].message, (word, logged[0].message)
        return logged[0].message


def _new(built, kind: str, version: int, **kwargs) -> Instance:
    return Instance(built[kind, version], **kwargs)


# ---- instantiation ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("version", VERSIONS)
def test_instantiation_checks_its_arguments(built, version):
    """FMI 2.0 (fmi2Instantiate): "It is not allowed to provide a null pointer and this string [instanceName] must
    be non-empty"; fmuGUID is the guid of modelDescription.xml, to check that the XML file and the C code are
    compatible.  FMI 3.0: likewise for the instantiationToken.  Failure: a null pointer, and the reason logged
    (an error: whatever loggingOn says)."""
    b = built["env", version]
    for token in (b"{00000000-0000-0000-0000-000000000000}", b.md.guid[:-1].encode(), b"", None):
        inst = Instance(b, token=token)
        assert not inst
        if token is not None:
            inst.one_error("wrong GUID/instantiation token", b.md.guid)
        inst.free()
    for name in (b"", None):
        inst = Instance(b, name=name)
        assert not inst
        inst.free()
    inst = Instance(b)
    assert inst and inst.errors() == []
    inst.free()


def test_fmi2_memory_comes_from_the_host_and_goes_back(built):
    """FMI 2.0: the FMU allocates with the callbacks' allocateMemory and releases with freeMemory;
    fmi2FreeInstance "frees all the allocated memory"; "If a null pointer is provided for c, the function call is
    ignored"."""
    _LIVE.clear()
    inst = Instance(built["env", 2]).start()
    assert len(_LIVE) == 1
    inst.fmu.fmi2FreeInstance(None)  # ignored: no crash
    inst.free()
    assert _LIVE == set()


def test_fmi2_instance_name_in_log_messages(built):
    """FMI 2.0: instanceName "is used to name the instance, for example, in error or information messages"; the
    FMU keeps the first 127 bytes of a longer one (its buffer), and no more."""
    b = built["env", 2]
    for name in ("contract", "n" * 127, "".join(chr(ord("a") + k % 26) for k in range(200))):
        inst = Instance(b, name=name.encode())
        assert inst.step(1e-3) == ERROR  # not in step mode: an error, logged with the name
        assert inst.errors()[0].name == name[:127]
        inst.free()


# ---- logging and the state machine ------------------------------------------------------------------------


@pytest.mark.parametrize("logging_on", [False, True])
@pytest.mark.parametrize("version", VERSIONS)
def test_an_error_is_logged_whatever_logging_on_says(built, version, logging_on):
    """FMI 2.0 (fmi2Error): "Function logger should be called by the FMU with further information before returning
    this status" (FMI 3.0: logMessage); this layer reports errors also with loggingOn = false (debug logging is
    about messages of status OK).  Exactly one message per failure, status Error, category logStatusError."""
    inst = _new(built, "env", version, logging_on=logging_on)
    assert inst.exit() == ERROR
    inst.one_error("must not be called in state 'instantiated'")
    assert status_of(inst.f("SetDebugLogging"), inst.c, not logging_on, 0, None) == OK
    assert inst.terminate() == ERROR
    inst.one_error("Terminate must not be called in state 'error'")
    inst.free()


# (state to reach, the call that is wrong there, words of its message)
WRONG_CALLS = [
    ("instantiated", "get", "GetReal must not be called in state 'instantiated'"),
    ("instantiated", "step", "DoStep must not be called in state 'instantiated'"),
    ("instantiated", "exit", "ExitInitializationMode must not be called in state 'instantiated'"),
    ("instantiated", "terminate", "Terminate must not be called in state 'instantiated'"),
    ("initialization", "enter", "must not be called in state 'initialization mode'"),
    ("initialization", "step", "DoStep must not be called in state 'initialization mode'"),
    ("initialization", "terminate", "Terminate must not be called in state 'initialization mode'"),
    ("step", "enter", "must not be called in state 'step complete'"),
    ("step", "exit", "ExitInitializationMode must not be called in state 'step complete'"),
    ("terminated", "set", "SetReal must not be called in state 'terminated'"),
    ("terminated", "step", "DoStep must not be called in state 'terminated'"),
    ("terminated", "terminate", "Terminate must not be called in state 'terminated'"),
]


def _reach(inst: Instance, state: str) -> None:
    if state in ("initialization", "step", "terminated"):
        assert inst.enter() == OK
    if state in ("step", "terminated"):
        assert inst.set({"x_s": 0.01}) == OK
        assert inst.exit() == OK
        assert inst.step(0.1) == OK
    if state == "terminated":
        assert inst.terminate() == OK


def _call(inst: Instance, call: str) -> int:
    return {
        "get": lambda: inst.get("F_e")[0],
        "set": lambda: inst.set({"x_s": 1.0}),
        "step": lambda: inst.step(0.1),
        "enter": inst.enter_only,
        "exit": inst.exit,
        "terminate": inst.terminate,
    }[call]()


@pytest.mark.parametrize("state,call,words", WRONG_CALLS)
@pytest.mark.parametrize("version", VERSIONS)
def test_a_call_in_a_wrong_state_is_an_error_and_leaves_the_error_state_only_by_reset(
    built, version, state, call, words
):
    """FMI 2.0 state machine: a function called where it is not allowed returns fmi2Error; after fmi2Error only
    fmi2Get..., fmi2Reset and fmi2FreeInstance are allowed.  FMI 3.0: "If a function returns fmi3Error, ...
    fmi3FreeInstance or fmi3Reset must be called" (and the getters may inspect the values)."""
    inst = _new(built, "env", version)
    _reach(inst, state)
    assert inst.errors() == []
    before = inst.value("F_e") if state != "instantiated" else None
    assert _call(inst, call) == ERROR
    inst.one_error(words)
    # the error state: nothing that changes or advances the instance is allowed, the values may be read
    for refused in ("set", "step", "enter", "exit", "terminate"):
        assert _call(inst, refused) == ERROR, refused
        inst.one_error("must not be called in state 'error'")
    if before is not None:
        assert inst.value("F_e") == before
    if not inst.fmi3:
        assert inst.setup() == ERROR
        inst.one_error("must not be called in state 'error'")
    # Reset: back to the instantiated state, with the start values, and a new run works
    assert inst.reset() == OK
    assert inst.errors() == []
    inst.start(x_s=0.25)
    assert inst.value("F_e") == K0 * 0.25
    assert inst.step(0.1) == OK and inst.t == 0.1
    assert inst.terminate() == OK
    inst.free()


@pytest.mark.parametrize("version", VERSIONS)
def test_setup_and_start_time(built, version):
    """FMI 2.0: fmi2SetupExperiment only in the instantiated state; FMI 2.0 and 3.0: the start time is the first
    communication point.  A non-finite start time is refused (an error; the instance is then in the error
    state)."""
    b = built["env", version]
    if version == 2:
        inst = Instance(b)
        assert inst.setup() == OK and inst.enter_only() == OK
        assert inst.setup() == ERROR
        inst.one_error("setup/start time must not be called in state 'initialization mode'")
        inst.free()
    for start in (math.nan, math.inf, -math.inf):
        inst = Instance(b)
        assert inst.enter(start) == ERROR
        inst.one_error("start time is not finite")
        assert inst.enter_only() == ERROR  # the error state
        inst.one_error("must not be called in state 'error'")
        inst.free()
    inst = Instance(b).start(1.0)
    assert inst.value("time") == 1.0
    assert inst.step(0.25) == OK
    assert inst.last_successful_time == 1.25 and inst.value("time") == 1.25
    assert inst.step(0.25) == OK and inst.value("time") == 1.5
    inst.free()


# ---- the communication clock --------------------------------------------------------------------------------


@pytest.mark.parametrize("version", VERSIONS)
def test_the_clock_counts_steps_and_restarts_where_the_step_size_changes(built, version):
    """The FMU time after k steps of h from t0 is t0 + k h (not a sum of k roundings), and the count restarts at
    the FMU time where the step size changes."""
    inst = _new(built, "env", version).start()
    for k in range(1, 11):
        assert inst.step(0.1) == OK
        assert inst.last_successful_time == k * 0.1 == inst.value("time")
    assert inst.t == 1.0  # 0.1 added ten times would be 0.9999999999999999
    for k in range(1, 4):
        assert inst.step(0.3) == OK
        assert inst.t == 1.0 + k * 0.3
    inst.free()


@pytest.mark.parametrize("version", VERSIONS)
def test_a_step_is_refused_unless_positive_finite_and_at_the_fmu_time(built, version):
    """FMI 2.0 and 3.0 (DoStep): the communication step size is positive, and currentCommunicationPoint is the
    time the previous step ended at (this layer accepts a difference up to 1e-9 (1 + |t|), a master's rounding).
    A refused step is fmi2Error/fmi3Error: it changes nothing (the time stays), and the instance is in the error
    state until Reset."""
    inst = _new(built, "env", version).start()
    for h in (0.0, -0.1, -0.0, math.inf, -math.inf, math.nan):
        assert inst.step(h) == ERROR
        inst.one_error("DoStep: communication step", "must be positive and finite")
        assert inst.value("time") == 0.0
        inst.in_error_state()
        inst.restart()
    # at t = 0 the tolerance is 1e-9 exactly, both ways
    for t in (1e-9, -1e-9):
        assert inst.step(0.5, t=t) == OK
        assert inst.t == 0.5 and inst.value("time") == 0.5
        inst.restart()
    for t in (math.nextafter(1e-9, 1.0), -math.nextafter(1e-9, 1.0), 0.1, math.nan, math.inf):
        assert inst.step(0.5, t=t) == ERROR
        inst.one_error("DoStep: current time", "differs from the FMU's time 0")
        inst.in_error_state()
        inst.restart()
    # at t = 1 the tolerance is 2e-9
    for t in (2.0 + 3.1e-9, 2.0 - 3.1e-9, -2.0):
        assert inst.step(1.0) == OK and inst.t == 1.0
        assert inst.step(0.5, t=1.0 + 1.5e-9) == OK and inst.t == 1.5
        assert inst.step(0.5, t=1.5 - 2.4e-9) == OK and inst.t == 2.0
        assert inst.step(0.5, t=t) == ERROR
        inst.one_error("DoStep: current time")
        assert inst.value("time") == 2.0
        inst.in_error_state()
        inst.restart()
    inst.free()


@pytest.mark.parametrize("version", VERSIONS)
def test_a_non_finite_output_fails_the_step(built, version):
    """A step whose outputs are not finite any more is an error (the values are not a valid solution), logged
    with the variable; the instance is then in the error state."""
    inst = _new(built, "env", version).start()
    assert inst.set({"x_s": 1e306}) == OK  # K0 x_s overflows
    assert inst.value("F_e") == math.inf  # a getter reports what there is
    assert inst.step(0.1) == ERROR
    inst.one_error("DoStep: 'F_e' became non-finite at t = 0.10000000000000001")
    assert inst.step(0.1) == ERROR
    inst.one_error("must not be called in state 'error'")
    assert inst.value("time") == 0.0
    inst.free()


def test_a_non_finite_local_fails_the_step(built):
    """The same for a local variable: in the wave channel (b = 1, delay 2 ms) the wave sent u_m = sqrt(2 b) v_m -
    w_m overflows while every output (F_md = b v_m - sqrt(2 b) w_m, the delayed waves) is still finite."""
    inst = Instance(built["wave", 3]).start()
    assert inst.set({"v_m[1]": 1.5e308}) == OK
    status, values = inst.get("u_m[1]", "F_md[1]", "v_sd[1]", "u_s[1]", "w_m[1]")
    assert status == OK and values == [math.inf, 1.5e308, 0.0, 0.0, 0.0], values
    assert inst.step(1e-3) == ERROR
    inst.one_error("DoStep: 'u_m[1]' became non-finite at t = 0.001")
    inst.free()


# ---- getting and setting ------------------------------------------------------------------------------------


@pytest.mark.parametrize("version", VERSIONS)
def test_outputs_follow_the_inputs_and_the_parameters(built, version):
    """Direct feedthrough (modelDescription: F_e depends on x_s, v_s, a_s): a get after a set sees the new inputs;
    fixed parameters are set before initialization ends (FMI 2.0: variability "fixed": "the value is fixed after
    initialization"), in the instantiated state or in initialization mode."""
    inst = _new(built, "env", version)
    assert inst.set({"M0": 2.0}) == OK
    assert inst.enter() == OK
    assert inst.set({"K0": 100.0}) == OK
    assert inst.value("M_e") == 2.0 and inst.value("K_e") == 100.0
    assert inst.set({"x_s": 0.5}) == OK
    assert inst.value("F_e") == 50.0
    assert inst.exit() == OK
    assert inst.set({"x_s": 0.25, "v_s": 0.5, "a_s": 1.0}) == OK  # exact products and sums
    assert inst.value("F_e") == 2.0 * 1.0 + B0 * 0.5 + 100.0 * 0.25
    assert inst.set({"a_s": 0.0}) == OK
    assert inst.value("F_e") == B0 * 0.5 + 100.0 * 0.25
    inst.free()


@pytest.mark.parametrize("version", VERSIONS)
def test_a_rejected_set_changes_nothing(built, version):
    """FMI 2.0 / 3.0: only inputs and (before initialization ends) fixed parameters may be set; outputs,
    the independent variable, and fixed parameters after initialization may not: fmi2Error.  This layer checks
    every value of a call before it applies any: a rejected call (also for a non-finite value, or an unknown value
    reference) changes nothing; the instance is then in the error state (the values may be read)."""
    inst = _new(built, "env", version).start(x_s=0.01)
    n = len(inst.vr)
    unchanged = (OK, [0.01, 0.0, M0, K0, K0 * 0.01, M0, K0])
    for values, words in (
        ({"F_e": 1.0}, "variable 'F_e' (vr 8) cannot be set in state 'step complete'"),
        ({"time": 1.0}, "variable 'time' (vr 0) cannot be set"),
        ({"M0": 1.0}, "variable 'M0' (vr 1) cannot be set in state 'step complete'"),
        ({"x_s": 1.0, "K0": 1.0}, "variable 'K0' (vr 3) cannot be set"),
        ({"x_s": math.nan}, "variable 'x_s' (vr 5) set to a non-finite value"),
        ({"x_s": 1.0, "v_s": math.inf}, "variable 'v_s' (vr 6) set to a non-finite value"),
        ({"x_s": 1.0, "v_s": -math.inf}, "variable 'v_s' (vr 6) set to a non-finite value"),
    ):
        assert inst.set(values) == ERROR, values
        inst.one_error("SetReal: ", words)
        assert inst.get("x_s", "v_s", "M0", "K0", "F_e", "M_e", "K_e") == unchanged
        inst.in_error_state()
        inst.restart(x_s=0.01)
    for vr in (n, n + 1, 1000, 2**31, 2**32 - 1):
        assert inst.set_raw(refs(5, vr), 2, doubles(1.0, 1.0)) == ERROR
        inst.one_error(f"SetReal: unknown value reference {vr}")
        assert inst.get("x_s", "v_s", "M0", "K0", "F_e", "M_e", "K_e") == unchanged
        inst.in_error_state()
        inst.restart(x_s=0.01)
        got = doubles(-1.0, -1.0)
        assert inst.get_raw(refs(8, vr), 2, got) == ERROR
        inst.one_error(f"GetReal: unknown value reference {vr}")
        inst.in_error_state()
        inst.restart(x_s=0.01)
    assert inst.step(0.1) == OK
    inst.free()


@pytest.mark.parametrize("version", VERSIONS)
def test_counts_and_null_arrays(built, version):
    """nvr values are read or written, no more (the arrays may be longer); nvr = 0 is a valid call with nothing
    to do, also with null arrays; null arrays for nvr > 0 are an error (logged), not a crash."""
    inst = _new(built, "env", version).start(x_s=0.01)
    vr = inst.vr
    values = doubles(-1.0, -1.0, -1.0)
    assert inst.get_raw(refs(vr["x_s"], vr["F_e"], 999), 2, values) == OK
    assert list(values) == [0.01, 10.0, -1.0]
    assert inst.set_raw(refs(vr["x_s"], 999), 1, doubles(0.02, 1.0)) == OK
    assert inst.set_raw(refs(vr["x_s"], vr["v_s"]), 1, doubles(0.03, 1.0)) == OK
    assert inst.get("x_s", "v_s") == (OK, [0.03, 0.0])
    for null_vr, null_values in ((True, True), (True, False), (False, True)):
        args = (None if null_vr else refs(vr["x_s"]), None if null_values else doubles(5.0))
        assert inst.get_raw(args[0], 0, args[1]) == OK
        assert inst.set_raw(args[0], 0, args[1]) == OK
        assert inst.errors() == []
        assert inst.get_raw(args[0], 1, args[1]) == ERROR
        inst.one_error("GetReal: NULL array")
        inst.in_error_state()
        inst.restart(x_s=0.03)
        assert inst.set_raw(args[0], 1, args[1]) == ERROR
        inst.one_error("SetReal: NULL array")
        assert inst.get("x_s", "v_s") == (OK, [0.03, 0.0])
        inst.in_error_state()
        inst.restart(x_s=0.03)
    if inst.fmi3:  # FMI 3.0: every variable here is a scalar: nValues must equal nValueReferences
        for call, data in ((inst.fmu.fmi3GetFloat64, doubles(0.0, 0.0)), (inst.fmu.fmi3SetFloat64, doubles(7.0, 7.0))):
            assert status_of(call, inst.c, refs(vr["x_s"]), 1, data, 2) == ERROR
            inst.one_error("nValues (2) must equal nValueReferences (1)")
            assert inst.get("x_s") == (OK, [0.03])
            inst.in_error_state()
            inst.restart(x_s=0.03)
    inst.free()


@pytest.mark.parametrize("version", VERSIONS)
def test_nothing_is_computed_in_the_error_state(built, version):
    """After an error the values are those at the time of the error, for inspection (FMI 2.0 allows the getters in
    the error state, to look at the values for debugging); inputs set before the error are not evaluated any
    more."""
    inst = _new(built, "env", version).start(x_s=0.01)
    assert inst.value("F_e") == 10.0
    assert inst.set({"x_s": 0.02}) == OK  # evaluated at the next get ...
    assert inst.exit() == ERROR  # ... but an error comes first
    inst.one_error("must not be called in state 'step complete'")
    assert inst.get("x_s", "F_e") == (OK, [0.02, 10.0])
    inst.free()


@pytest.mark.parametrize("version", VERSIONS)
def test_types_without_variables_and_unsupported_functions(built, version):
    """This FMU has Float64 (FMI 2: Real) variables only: for another type, no value references is fine and any
    is an error.  Functions of capabilities the FMU does not declare fail with a logged error (and the error
    state).  FMI 2.0 fmi2GetStatus (4.2.3): "fmi2Discard ... if the slave is not able to return the required
    status information": logged at Discard, the state unchanged; a NULL value pointer is an error."""
    inst = _new(built, "env", version).start()
    value = (c_int * 1)(0)
    if inst.fmi3:
        refused = (
            (lambda: status_of(inst.fmu.fmi3GetInt32, inst.c, refs(0), 1, value, 1),
             "fmi3GetInt32: this FMU has no variables of that type"),
            (lambda: status_of(inst.fmu.fmi3GetFMUState, inst.c, byref(c_void_p())),
             "fmi3GetFMUState is not supported by this FMU"),
        )  # fmt: skip
        assert status_of(inst.fmu.fmi3GetInt32, inst.c, None, 0, None, 0) == OK
    else:
        real, kind_status = c_double(-7.0), c_int(-1)
        refused = (
            (lambda: status_of(inst.fmu.fmi2GetInteger, inst.c, refs(0), 1, value),
             "fmi2GetInteger: this FMU has no variables of that type"),
            (lambda: status_of(inst.fmu.fmi2GetFMUstate, inst.c, byref(c_void_p())),
             "fmi2GetFMUstate is not supported by this FMU"),
            (lambda: status_of(inst.fmu.fmi2CancelStep, inst.c), "fmi2CancelStep is not supported by this FMU"),
            (lambda: status_of(inst.fmu.fmi2GetStatus, inst.c, fmi2.fmi2DoStepStatus, None),
             "fmi2GetStatus: value is NULL"),
            (lambda: status_of(inst.fmu.fmi2GetRealStatus, inst.c, fmi2.fmi2LastSuccessfulTime, None),
             "fmi2GetRealStatus: value is NULL"),
        )  # fmt: skip
        assert status_of(inst.fmu.fmi2GetInteger, inst.c, None, 0, None) == OK
        # a status the slave cannot give: Discard, logged as such, and the run goes on
        assert inst.step(0.1) == OK
        for call, kind, out in (
            (inst.fmu.fmi2GetStatus, fmi2.fmi2PendingStatus, kind_status),
            (inst.fmu.fmi2GetRealStatus, fmi2.fmi2DoStepStatus, real),
            (inst.fmu.fmi2GetIntegerStatus, fmi2.fmi2DoStepStatus, c_int(-1)),
        ):
            assert status_of(call, inst.c, kind, byref(out)) == DISCARD
            logged = list(inst.log)
            inst.log.clear()
            assert [(e.status, e.category) for e in logged] == [(DISCARD, "logStatusDiscard")], logged
            assert "does not provide that status" in logged[0].message
        declared = [getattr(c, "name", c) for c in inst.built.md.logCategories]
        assert {"logStatusError", "logStatusDiscard"} <= set(declared), declared
        assert real.value == -7.0 and kind_status.value == -1
        assert inst.step(0.1) == OK
        assert status_of(inst.fmu.fmi2GetRealStatus, inst.c, fmi2.fmi2LastSuccessfulTime, byref(real)) == OK
        assert real.value == 0.2
        assert status_of(inst.fmu.fmi2GetStatus, inst.c, fmi2.fmi2DoStepStatus, byref(kind_status)) == OK
        assert kind_status.value == OK
        inst.restart()
    for call, words in refused:
        assert call() == ERROR
        inst.one_error(words)
        inst.in_error_state()
        if not inst.fmi3:  # fmi2DoStepStatus in the error state: fmi2Error
            kind_status = c_int(-1)
            assert status_of(inst.fmu.fmi2GetStatus, inst.c, fmi2.fmi2DoStepStatus, byref(kind_status)) == OK
            assert kind_status.value == ERROR
        inst.restart()
    inst.free()


# ---- the resource location ----------------------------------------------------------------------------------

# Every hexadecimal digit in both places of a %XX escape: the bytes of a directory name (any byte but '/' and NUL)
HEX_NAME = bytes([0x01, 0x23, 0x45, 0x67, 0x89, 0xAB, 0xCD, 0xEF, 0x10, 0x32, 0x54, 0x76, 0x98, 0xBA, 0xDC, 0xFE])


def _escaped(name: bytes, upper: bool) -> str:
    return "".join(f"%{b:02X}" if upper else f"%{b:02x}" for b in name)


def _table_dir(root: Path, *parts: bytes, content: bytes = b"0,0\n1,2\n") -> bytes:
    """A directory root/parts... (bytes) with a force table; its path as bytes."""
    path = os.fsencode(root) + b"".join(b"/" + p for p in parts)
    os.makedirs(path, exist_ok=True)
    with open(path + b"/" + TABLE.encode(), "wb") as f:
        f.write(content)
    return path


def _initializes(inst: Instance) -> bool:
    status = inst.enter()
    if status == OK:
        assert inst.exit() == OK and inst.step(0.5) == OK
        assert inst.value("F_h_star") == 1.0  # the table 0,0 / 1,2 at t = 0.5
    inst.free()
    return status == OK


def _resource_error(inst: Instance) -> str:
    """Entering initialization fails with one logged error; its message."""
    assert inst.enter() == ERROR
    message = inst.one_error()
    inst.free()
    return message


def test_fmi2_resource_uri_forms_and_percent_decoding(built, tmp_path):
    """FMI 2.0: fmuResourceLocation is a URI (RFC 3986) of the resources directory, file URIs ("file:///dir",
    RFC 8089 also "file://localhost/dir" and "file:/dir", scheme and host case-insensitive); percent-encoded
    bytes are decoded (both cases of hex digits); the path ends at '?' or '#'; a trailing '/' is optional."""
    b = built["op", 2]
    plain = urllib.parse.quote(os.fsdecode(_table_dir(tmp_path, b"plain dir")))
    for uri in (
        f"file://{plain}",
        f"file://{plain}/",
        f"file:{plain}",
        f"file://localhost{plain}",
        f"FILE://LocalHost{plain}/",
        f"fIlE:{plain}",
        f"file://{plain}?query=1",
        f"file://{plain}/#fragment",
        f"file://{plain}".replace("plain%20dir", "%70%6c%61%69%6E%20%64%69%72"),
    ):
        assert _initializes(Instance(b, location=uri.encode())), uri
    root = urllib.parse.quote(os.fsdecode(tmp_path))
    _table_dir(tmp_path, HEX_NAME, HEX_NAME, b"%41")
    uri = f"file://{root}/{_escaped(HEX_NAME, True)}/{_escaped(HEX_NAME, False)}/%2541"
    assert _initializes(Instance(b, location=uri.encode())), uri


HOST = "only file URIs without a host (or with host 'localhost') are supported"


def test_fmi2_resource_uri_errors(built, tmp_path):
    """What is not a file URI of an existing local directory fails initialization with one error saying why and
    showing the location (bytes outside printable ASCII escaped)."""
    b = built["op", 2]
    plain = urllib.parse.quote(os.fsdecode(_table_dir(tmp_path, b"plain")))
    for location, why in (
        (None, "no resource location was given at instantiation"),
        (b"", "no resource location was given at instantiation"),
        (f"http://example.org{plain}".encode(), "it is not a file: URI"),
        (b"file", "it is not a file: URI"),
        (b"fil:/x", "it is not a file: URI"),
        (f"file://server{plain}".encode(), HOST),
        (f"file://localhostx{plain}".encode(), HOST),
        (b"file:relative/dir", "it has no absolute path (expected file:///path or file:/path)"),
        (f"file://{plain}%2".encode(), "it has a '%' not followed by two hexadecimal digits"),
        (f"file://{plain}%2g".encode(), "it has a '%' not followed by two hexadecimal digits"),
        (f"file://{plain}%g2".encode(), "it has a '%' not followed by two hexadecimal digits"),
        (f"file://{plain}%%41".encode(), "it has a '%' not followed by two hexadecimal digits"),
        (f"file://{plain}%00".encode(), "it encodes a NUL byte (%00)"),
    ):
        message = _resource_error(Instance(b, location=location))
        shown = "" if location is None else location.decode()
        assert message == f"cannot locate resource file '{TABLE}': {why} (resource location '{shown}')", message
    message = _resource_error(Instance(b, location=b"http://\x1b[31m/x"))
    assert message.endswith("(resource location 'http://\\x1b[31m/x')"), message
    message = _resource_error(Instance(b, location=f"file://{plain}/nothing/".encode()))
    assert "No such file" in message and f"(file {urllib.parse.unquote(plain)}/nothing/{TABLE})" in message


@pytest.mark.parametrize("version", VERSIONS)
def test_one_separator_between_the_directory_and_the_file(built, version, tmp_path):
    """The resource file is <location>/force_table.csv with a '/' added only where the location does not end in
    one (FMI 3.0: resourcePath "with a trailing file separator"; FMI 2.0: a URI, usually without): the path the
    model logs for a bad table shows it."""
    b = built["op", version]
    directory = os.fsdecode(_table_dir(tmp_path, b"bad", content=b"not a table\n"))
    given = urllib.parse.quote(directory) if version == 2 else directory
    for location in (given, given + "/"):
        location = ("file://" + location) if version == 2 else location
        message = _resource_error(Instance(b, location=location.encode()))
        assert message.endswith(f"(file {directory}/{TABLE})"), message
    if version == 3:  # a '\' is a file name character here, not a separator
        odd = os.fsdecode(_table_dir(tmp_path, b"a\\b"))
        assert _initializes(Instance(b, location=odd.encode()))
        assert _initializes(Instance(b, location=(odd + "/").encode()))
        # a location ending in '\\' names a folder whose name ends in '\\': a '/' is added after it (it was taken for
        # a separator, and <parent>/a\\force_table.csv was read instead)
        trailing = os.fsdecode(_table_dir(tmp_path, b"c\\"))
        assert trailing.endswith("\\")
        assert _initializes(Instance(b, location=trailing.encode()))


@pytest.mark.parametrize("version", VERSIONS)
def test_resource_location_and_path_lengths(built, version, tmp_path):
    """The resource location has at most 4095 bytes and so has the path of the file (FMU_PATH_MAX with the
    NUL): longer is an error that says so, up to the limit the file is looked for."""
    b = built["op", version]

    def location(length: int, end: str = "") -> bytes:
        start = ("file://" if version == 2 else "") + os.fsdecode(tmp_path) + "/"
        return (start + _filler(length - len(start) - len(end)) + end).encode()

    message = _resource_error(Instance(b, location=location(PATH_MAX)))
    assert message == (
        f"cannot locate resource file '{TABLE}': the resource location given at instantiation is too long "
        "(resource location '(too long)')"
    ), message
    prefix = len("file://") if version == 2 else 0
    # the directory has (length - prefix) bytes; + "/" + TABLE must leave room for the NUL
    fits = PATH_MAX - 1 - len(TABLE) - 1 + prefix
    for length, end in ((PATH_MAX - 1, ""), (fits + 1, ""), (fits + 2, "/")):
        message = _resource_error(Instance(b, location=location(length, end)))
        assert message.startswith(f"cannot locate resource file '{TABLE}': its path is too long"), (length, message)
        assert "(resource location '..." in message and message.endswith(f"d{end}')"), message
    for length, end in ((fits, ""), (fits + 1, "/")):
        message = _resource_error(Instance(b, location=location(length, end)))
        assert "expected a readable CSV file, got No such file" in message, (length, message)
        assert message.endswith(f"ddd/{TABLE})"), message


def _filler(length: int) -> str:
    """``length`` bytes of directory names of at most 200 bytes (NAME_MAX is 255), ending in a name."""
    text = (("d" * 199 + "/") * (length // 200 + 1))[:length]
    return text[:-1] + "d" if text.endswith("/") else text


# ---- under AddressSanitizer ---------------------------------------------------------------------------------

DRIVER = r"""
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fmi3Functions.h"

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message) {
    (void)env;
    printf("[%d] %s: %s\n", (int)status, category, message);
}

/* Fill the stack below the caller with `byte`: the callee's uninitialised buffers then hold it. */
static __attribute__((noinline)) void paint(int byte) {
    volatile char area[1 << 16];
    memset((char *)area, byte, sizeof area);
    __asm__ __volatile__("" : : "r"(area) : "memory");
}

/* argv: token, resource path, paint byte, number of value references (0: none of the get), steps */
int main(int argc, char **argv) {
    fmi3Instance c;
    fmi3ValueReference vr[1];
    fmi3Float64 value[1];
    fmi3Boolean flags[3];
    fmi3Float64 last;
    int k, status;
    if (argc != 6) return 2;
    c = fmi3InstantiateCoSimulation("asan", argv[1], argv[2], fmi3False, fmi3False, fmi3False, fmi3False, NULL, 0,
                                    NULL, logger, NULL);
    if (c == NULL) return 3;
    paint(argv[3][0]);
    status = fmi3EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3False, 0.0);
    printf("enter %d\n", status);
    if (status == fmi3OK) printf("exit %d\n", fmi3ExitInitializationMode(c));
    vr[0] = (fmi3ValueReference)atoi(argv[4]);
    printf("get %d\n", fmi3GetFloat64(c, vr, 1, value, 1));
    for (k = 0; k < atoi(argv[5]); k++)
        printf("step %d\n", fmi3DoStep(c, k * 0.5, 0.5, fmi3False, &flags[0], &flags[1], &flags[2], &last));
    fmi3FreeInstance(c);
    return 0;
}
"""


@pytest.fixture(scope="module")
def asan_drivers(built, tmp_path_factory) -> dict[str, Path]:
    """The C driver above linked with the FMI 3 sources of each FMU, under ASan and UBSan."""
    out = tmp_path_factory.mktemp("asan")
    (out / "driver.c").write_text(DRIVER)
    exes = {}
    for kind in ("env", "op"):
        sources = built[kind, 3].unzipped / "sources"
        exe = out / f"{kind}_driver"
        cmd = ["gcc", "-std=c99", "-g", "-O1", "-fsanitize=address,undefined", "-fno-sanitize-recover=undefined",
               "-fno-omit-frame-pointer", "-I", str(sources), *map(str, sorted(sources.glob("*.c"))),
               str(out / "driver.c"), "-o", str(exe), "-lm"]  # fmt: skip
        subprocess.run(cmd, check=True, capture_output=True)
        exes[kind] = exe
    return exes


def _drive(exe: Path, b: Built, location: str | bytes, paint: str = "x", vr: int = 0, steps: int = 0) -> str:
    env = {
        **os.environ,
        "ASAN_OPTIONS": "detect_leaks=1:detect_stack_use_after_return=0:exitcode=23",
        "UBSAN_OPTIONS": "halt_on_error=1",
    }
    args = [str(exe), b.md.guid, os.fsdecode(location), paint, str(vr), str(steps)]
    proc = subprocess.run(args, capture_output=True, text=True, env=env, timeout=60)
    assert proc.returncode == 0 and "Sanitizer" not in proc.stderr, proc.stderr[-3000:]
    return proc.stdout


def test_no_access_beyond_the_tables_and_buffers(built, asan_drivers, tmp_path):
    """The last value reference and one past it, a step (which checks every output), and resource paths at the
    length limit: no read or write outside the variable table or the path buffer."""
    b = built["env", 3]
    n = len(b.vr)
    out = _drive(asan_drivers["env"], b, "/", vr=n - 1, steps=2)
    assert out.splitlines()[-3:] == ["get 0", "step 0", "step 0"], out
    out = _drive(asan_drivers["env"], b, "/", vr=n, steps=0)
    assert f"unknown value reference {n}" in out and out.endswith("get 3\n"), out
    op = built["op", 3]
    for length in (PATH_MAX - 1, PATH_MAX - 2, PATH_MAX - len(TABLE) - 2, PATH_MAX - len(TABLE) - 1):
        location = os.fsdecode(tmp_path) + "/" + _filler(length - len(os.fsdecode(tmp_path)) - 1)
        out = _drive(asan_drivers["op"], op, location)
        assert "enter 3" in out, out
        assert ("its path is too long" in out) == (length > PATH_MAX - len(TABLE) - 2), (length, out)


@pytest.mark.parametrize("paint", ["/", "\\", "x"])
def test_the_separator_rule_reads_only_the_path(built, asan_drivers, tmp_path, paint):
    """Whatever the bytes after the path in its (uninitialised) buffer are, the separator rule is the same: with
    the stack painted '/', '\\' or 'x' before the call, a location without a trailing '/' gets one, one with it
    gets none."""
    op = built["op", 3]
    good = os.fsdecode(_table_dir(tmp_path, b"good"))
    for location in (good, good + "/"):
        out = _drive(asan_drivers["op"], op, location, paint=paint)
        assert "enter 0" in out and "exit 0" in out, (location, out)
    bad = os.fsdecode(_table_dir(tmp_path, b"bad", content=b"not a table\n"))
    for location in (bad, bad + "/"):
        out = _drive(asan_drivers["op"], op, location, paint=paint)
        assert f"(file {bad}/{TABLE})" in out, (location, out)


# ---- the Windows branch of the resource location, compiled here ---------------------------------------------

WINDOWS_DRIVER = r"""
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#if FMI_VERSION == 2
#include "fmi2Functions.h"

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    va_list args;
    (void)env;
    (void)name;
    (void)status;
    printf("%s: ", category);
    va_start(args, message);
    vprintf(message, args);
    va_end(args);
    printf("\n");
}
#else
#include "fmi3Functions.h"

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message) {
    (void)env;
    (void)status;
    printf("%s: %s\n", category, message);
}
#endif

/* argv: token, resource location; prints the log and the status of entering initialization mode */
int main(int argc, char **argv) {
    if (argc != 3) return 2;
#if FMI_VERSION == 2
    {
        fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
        fmi2Component c = fmi2Instantiate("win", fmi2CoSimulation, argv[1], argv[2], &cb, fmi2False, fmi2False);
        if (c == NULL) return 3;
        fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
        printf("enter %d\n", (int)fmi2EnterInitializationMode(c));
        fmi2FreeInstance(c);
    }
#else
    {
        fmi3Instance c = fmi3InstantiateCoSimulation("win", argv[1], argv[2], fmi3False, fmi3False, fmi3False,
                                                     fmi3False, NULL, 0, NULL, logger, NULL);
        if (c == NULL) return 3;
        printf("enter %d\n", (int)fmi3EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3False, 0.0));
        fmi3FreeInstance(c);
    }
#endif
    return 0;
}
"""

#: (FMI version, resource location as a Windows importer passes it, the path of the table the layer makes of it)
WINDOWS_LOCATIONS = [
    (2, "file:///C:/fmu/resources", "C:/fmu/resources/" + TABLE),
    (2, "file:///c:/fmu/resources/", "c:/fmu/resources/" + TABLE),
    (2, "file:///C|/fmu/resources/", "C:/fmu/resources/" + TABLE),  # the legacy form of the drive
    (2, "file:/D:/x%20y", "D:/x y/" + TABLE),
    (2, "file://localhost/E:/res%5C", "E:/res\\" + TABLE),  # an encoded '\' ends the directory
    (2, "file:///fmu/resources", "/fmu/resources/" + TABLE),  # no drive: as on POSIX
    (2, "file:///1:/r", "/1:/r/" + TABLE),  # not a drive letter
    # the drive letters at the ends of both ranges, and the characters just outside them
    *((2, f"file:///{d}:/r", f"{d}:/r/" + TABLE) for d in "AZaz"),
    *((2, f"file:///{d}:/r", f"/{d}:/r/" + TABLE) for d in "@[`{"),
    (3, "C:\\fmu\\resources\\", "C:\\fmu\\resources\\" + TABLE),
    (3, "C:\\fmu\\resources", "C:\\fmu\\resources/" + TABLE),
    (3, "C:/fmu/resources/", "C:/fmu/resources/" + TABLE),
]


@pytest.fixture(scope="module")
def windows_drivers(built, tmp_path_factory) -> dict[int, Path]:
    """The driver above with the operator FMU's sources, fmu_core.c compiled with _WIN32 defined (its only
    platform branch: the drive letter of a file URI and '\\' as a separator); everything else as on Linux."""
    out = tmp_path_factory.mktemp("windows")
    (out / "driver.c").write_text(WINDOWS_DRIVER)
    exes = {}
    for version in VERSIONS:
        sources = built["op", version].unzipped / "sources"
        objects = []
        for source in sorted(sources.glob("*.c")):
            obj = out / f"{version}_{source.stem}.o"
            windows = ["-D_WIN32"] if source.name == "fmu_core.c" else []
            cmd = ["gcc", "-std=c99", "-Wall", "-Wextra", "-Werror", *windows, "-I", str(sources), "-c",
                   str(source), "-o", str(obj)]  # fmt: skip
            subprocess.run(cmd, check=True, capture_output=True)
            objects.append(str(obj))
        exe = out / f"driver{version}"
        cmd = ["gcc", "-std=c99", f"-DFMI_VERSION={version}", "-I", str(sources), str(out / "driver.c"), *objects,
               "-o", str(exe), "-lm"]  # fmt: skip
        subprocess.run(cmd, check=True, capture_output=True)
        exes[version] = exe
    return exes


@pytest.mark.parametrize(("version", "location", "path"), WINDOWS_LOCATIONS)
def test_windows_resource_locations(built, windows_drivers, version, location, path):
    """On Windows (fmu_core.c built with _WIN32) a file URI's drive letter starts the path (file:///C:/dir →
    C:/dir, the legacy C| too) and '\\' ends a directory as '/' does; the table's path is in the error message
    (no such file here)."""
    proc = subprocess.run(
        [str(windows_drivers[version]), built["op", version].md.guid, location],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert f"(file {path})" in proc.stdout and proc.stdout.endswith("enter 3\n"), proc.stdout
