"""What an FMU is made of, independent of the FMI version, and the one way to declare it.

A model is a *core* in plain C (``templates/models``): four structs (parameters ``p``, state
``x``, inputs ``u``, outputs ``y``) and the functions ``defaults``, ``check``, ``init``,
``outputs``, ``update`` (docs/c-runtime.md).  The FMU wraps the core: ``ModelData`` holds one of
each struct, every FMU variable is a member of one of them, and the generic glue
(``templates/fmu/model.c.j2``) calls the core from the FMI layer.

:class:`ComponentBuilder` declares a variable once — name, causality, variability, start, unit,
description — and derives from it both the FMU variable (value reference = position) and the C
struct member it lives in; the start values become the core's ``defaults`` function, so no number
is written twice.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field

from ..emit.c_expr import literal
from ..errors import RobotSpecError
from ..package import environment

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_.]*(\[[0-9]+\])?$")
_MEMBER = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)(?:\[([0-9]+)\])?$")
CAUSALITIES = {
    "parameter": "CAUS_PARAMETER",
    "input": "CAUS_INPUT",
    "output": "CAUS_OUTPUT",
    "local": "CAUS_LOCAL",
    "independent": "CAUS_INDEPENDENT",
}
VARIABILITIES = {
    "constant": "VAR_CONSTANT",
    "fixed": "VAR_FIXED",
    "tunable": "VAR_TUNABLE",
    "discrete": "VAR_DISCRETE",
    "continuous": "VAR_CONTINUOUS",
}
#: The C structs of a model core, by the name of their member in ModelData.
GROUPS = {"p": "Params", "x": "State", "u": "Inputs", "y": "Outputs"}

#: SI base-unit exponents of the units our variables use (FMI <BaseUnit>).
UNITS: dict[str, tuple[tuple[str, int], ...]] = {
    "s": (("s", 1),),
    "rad": (("rad", 1),),
    "rad/s": (("rad", 1), ("s", -1)),
    "rad/s2": (("rad", 1), ("s", -2)),
    "m": (("m", 1),),
    "m/s": (("m", 1), ("s", -1)),
    "m/s2": (("m", 1), ("s", -2)),
    "kg": (("kg", 1),),
    "kg.m2": (("kg", 1), ("m", 2)),
    "kg.m": (("kg", 1), ("m", 1)),
    "N": (("kg", 1), ("m", 1), ("s", -2)),
    "N.m": (("kg", 1), ("m", 2), ("s", -2)),
    "N.m.s": (("kg", 1), ("m", 2), ("s", -1)),
    "N.m/A": (("kg", 1), ("m", 2), ("s", -2), ("A", -1)),
    "V.s/rad": (("kg", 1), ("m", 2), ("s", -2), ("A", -1), ("rad", -1)),
    "Ohm": (("kg", 1), ("m", 2), ("s", -3), ("A", -2)),
    "V": (("kg", 1), ("m", 2), ("s", -3), ("A", -1)),
    "A": (("A", 1),),
    "V/rad": (("kg", 1), ("m", 2), ("s", -3), ("A", -1), ("rad", -1)),
    "N.s/m": (("kg", 1), ("s", -1)),
    "N/m": (("kg", 1), ("s", -2)),
    "N/s": (("kg", 1), ("m", 1), ("s", -3)),
    "kg/s": (("kg", 1), ("s", -1)),
    "Hz": (("s", -1),),
    "1": (),
}


@dataclass(frozen=True)
class Variable:
    """One Float64 FMU variable stored in ``ModelData.<field>`` (e.g. ``time``, ``p.KD[0]``)."""

    name: str
    field: str
    causality: str
    variability: str
    start: float | None = None
    initial: str | None = None
    unit: str = ""
    description: str = ""
    depends_on: tuple[str, ...] = ()  # inputs an output depends on directly (ModelStructure)

    def __post_init__(self) -> None:
        if not _NAME.fullmatch(self.name):
            raise ValueError(f"FMU variable name {self.name!r} is not a valid structured name")
        if self.causality not in CAUSALITIES or self.variability not in VARIABILITIES:
            raise ValueError(f"{self.name}: bad causality/variability {self.causality}/{self.variability}")
        if self.start is not None and not math.isfinite(self.start):
            raise ValueError(f"{self.name}: start value must be finite")
        if self.unit and self.unit not in UNITS:
            raise ValueError(f"{self.name}: unit {self.unit!r} has no base-unit definition")


@dataclass(frozen=True)
class Member:
    """A ``double`` (``size`` None) or ``double[size]`` member of the core struct ``group``."""

    group: str
    name: str
    size: int | None = None
    comment: str = ""


@dataclass
class Component:
    """An FMU before rendering: its variables, the core's C source and how the glue drives it.

    ``sources`` are the per-model files of ``sources/`` (the core ``<id>.h``/``<id>.c``, robot
    model functions); ``runtime`` names the runtime files (``templates/runtime/<name>.c``/``.h``)
    the core needs besides those every FMU has.  ``outputs_follow_inputs``: outputs are recomputed
    when inputs change (direct feedthrough); ``update_reads_outputs``: the core's update uses the
    outputs at the start of the step (refreshed first when inputs changed since).
    """

    model_identifier: str
    description: str
    variables: list[Variable]
    members: list[Member]
    sources: dict[str, str]
    runtime: tuple[str, ...] = ()
    outputs_follow_inputs: bool = True
    update_reads_outputs: bool = False
    glue_template: str = "fmu/model.c.j2"
    glue_context: dict = field(default_factory=dict)
    resources: dict[str, bytes] = field(default_factory=dict)  # name (under resources/) -> file content
    source: str = ""
    stop_time: float = 2.0
    step_size: float = 1e-3
    precision_generic: bool = False  # the core compiles in double and in single precision (exportable)

    @property
    def core(self) -> str:
        """The C prefix of the core's types and functions (the model identifier)."""
        return self.model_identifier


def _split(member: str) -> tuple[str, int | None]:
    m = _MEMBER.fullmatch(member)
    if not m:
        raise ValueError(f"{member!r} is not a C member name (identifier, optionally [index])")
    return m.group(1), None if m.group(2) is None else int(m.group(2))


class ComponentBuilder:
    """Declare a component's variables and core members once; :meth:`build` renders its core.

    A variable named ``KD[2]`` lives in member ``KD[1]`` of its group unless ``member`` says
    otherwise (``"par[4]"``, ``"M"``); arrays are sized by their largest index.  Parameters go to
    ``p``, inputs to ``u``, outputs to ``y`` (or to ``x`` with ``group="x"`` for a state shown as an
    output), locals to ``x``.  :meth:`member` adds a struct member that is no FMU variable.
    """

    def __init__(self, model_identifier: str, description: str, template: str, source: str = "", title: str = ""):
        self.model_identifier = model_identifier
        self.description = description
        self.template = template
        self.source = source
        self.title = title or description
        self.variables: list[Variable] = [
            Variable("time", "time", "independent", "continuous", description="simulation time", unit="s")
        ]
        self._members: dict[tuple[str, str], Member] = {}
        self._sizes: dict[tuple[str, str], int | None] = {}
        self._hidden_starts: dict[str, list[float]] = {}

    # -- members ---------------------------------------------------------------------------------
    def _place(self, group: str, name: str, member: str | None) -> str:
        base, index = _split(member or _default_member(name))
        key = (group, base)
        if key in self._sizes and (self._sizes[key] is None) != (index is None):
            raise ValueError(f"{self.model_identifier}: member {group}.{base} used as scalar and as array")
        if index is None:
            self._sizes.setdefault(key, None)
            return f"{group}.{base}"
        self._sizes[key] = max(self._sizes.get(key) or 0, index + 1)
        return f"{group}.{base}[{index}]"

    def member(
        self, group: str, name: str, size: int | None = None, comment: str = "", starts: Sequence[float] = ()
    ) -> None:
        """A member of struct ``group`` that is no FMU variable (internal state, a table, …).

        ``starts``: default values of a parameter member's elements that no FMU variable sets (0 otherwise).
        """
        if group not in GROUPS:
            raise ValueError(f"group must be one of {', '.join(GROUPS)}, got {group!r}")
        if starts:
            self._hidden_starts[name] = [float(v) for v in starts]
        key = (group, name)
        if size is not None:
            self._sizes[key] = max(self._sizes.get(key) or 0, size)
        else:
            self._sizes.setdefault(key, None)
        self._members[key] = Member(group, name, size, comment)

    # -- variables ---------------------------------------------------------------------------------
    def _declare(self, variable: Variable) -> None:
        """Add ``variable``; a second variable of the same name (a robot parameter named like one the FMU declares
        itself: ``solver_step``, ``m``, ``V`` …) is a one-line error naming the robot file, not an invalid FMU."""
        clash = next((v for v in self.variables if v.name == variable.name), None)
        if clash is not None:
            raise RobotSpecError(
                self.source or self.model_identifier,
                f"{self.model_identifier}.{variable.name}",
                "a parameter name the generated FMU does not use itself (rename the robot's parameter)",
                f"two variables {variable.name!r}: {clash.description!r} and {variable.description!r}",
            )
        self.variables.append(variable)

    def parameter(
        self, name: str, start: float, unit: str = "", description: str = "", member: str | None = None
    ) -> None:
        """A fixed parameter (settable before initialization ends), start value ``start``."""
        field_ = self._place("p", name, member)
        self._declare(Variable(name, field_, "parameter", "fixed", float(start), "exact", unit, description or name))

    def parameters(
        self,
        name: str,
        starts: Sequence[float],
        unit: str = "",
        description: str | Callable[[int], str] = "",
        member: str | None = None,
    ) -> None:
        """Parameters ``name[1]`` … ``name[k]`` in member ``name`` (or ``member``), one per start value."""
        base = member or name
        for k, start in enumerate(starts):
            text = description(k) if callable(description) else description
            self.parameter(f"{name}[{k + 1}]", start, unit, text, f"{base}[{k}]")

    def input(self, name: str, unit: str = "", description: str = "", member: str | None = None) -> None:
        """A continuous input, start 0."""
        field_ = self._place("u", name, member)
        self._declare(Variable(name, field_, "input", "continuous", 0.0, None, unit, description))

    def output(
        self,
        name: str,
        unit: str = "",
        description: str = "",
        depends_on: Iterable[str] = (),
        member: str | None = None,
        group: str = "y",
    ) -> None:
        """A continuous output depending directly on the inputs ``depends_on`` (ModelStructure)."""
        field_ = self._place(group, name, member)
        self._declare(Variable(name, field_, "output", "continuous", None, None, unit, description, tuple(depends_on)))

    def local(self, name: str, description: str = "", member: str | None = None, group: str = "x") -> None:
        """A local variable (shown, not connectable), in the state struct unless ``group`` says otherwise."""
        field_ = self._place(group, name, member)
        self._declare(Variable(name, field_, "local", "continuous", None, None, "", description))

    @property
    def inputs(self) -> tuple[str, ...]:
        """Names of the inputs declared so far."""
        return tuple(v.name for v in self.variables if v.causality == "input")

    # -- rendering ---------------------------------------------------------------------------------
    def members(self) -> list[Member]:
        """Every struct member, per group in first-use order."""
        out = []
        for group in GROUPS:
            for (g, name), size in self._sizes.items():
                if g == group:
                    comment = self._members[(g, name)].comment if (g, name) in self._members else ""
                    out.append(Member(g, name, size, comment))
        return out

    def defaults(self) -> list[str]:
        """C statements of ``<core>_defaults``: every parameter member at its start value (others 0)."""
        starts = {v.field[2:]: v for v in self.variables if v.causality == "parameter"}
        lines = []
        for m in self.members():
            if m.group != "p":
                continue
            if m.size is None:
                v = starts.get(m.name)
                value = literal(v.start if v else 0.0)
                lines.append(f"p->{m.name} = {value};" + (f" /* {v.name} */" if v else ""))
                continue
            given = [starts.get(f"{m.name}[{k}]") for k in range(m.size)]
            hidden = self._hidden_starts.get(m.name, [])
            if not any(given) and not hidden:
                lines.append(f"for (int k = 0; k < {m.size}; k++) p->{m.name}[k] = RT(0.0);")
                continue
            for k, v in enumerate(given):
                value = literal(v.start if v else hidden[k] if k < len(hidden) else 0.0)
                lines.append(f"p->{m.name}[{k}] = {value};" + (f" /* {v.name} */" if v else ""))
        return lines

    def build(
        self,
        context: Mapping[str, object] | None = None,
        *,
        runtime: Iterable[str] = (),
        extra_sources: Mapping[str, str] | None = None,
        outputs_follow_inputs: bool = True,
        update_reads_outputs: bool = False,
        glue_template: str = "fmu/model.c.j2",
        glue_context: Mapping[str, object] | None = None,
        stop_time: float = 2.0,
        step_size: float = 1e-3,
        precision_generic: bool = False,
    ) -> Component:
        """Render the core (``self.template`` extending ``models/core.c.j2``) and its header.

        ``precision_generic``: the core is written in ``rt_real`` (double, or float with ``RT_SINGLE``) and can
        be exported (``modelgen export``); otherwise it is double only.
        """
        core = self.model_identifier
        members = self.members()
        ctx = {
            "core": core,
            "title": self.title,
            "source": self.source,
            "defaults": self.defaults(),
            "groups": {g: [m for m in members if m.group == g] for g in GROUPS},
            "group_types": GROUPS,
            "real": "rt_real" if precision_generic else "double",
            **(context or {}),
        }
        env = environment()
        sources = {
            f"{core}.h": env.get_template("models/core.h.j2").render(ctx),
            f"{core}.c": env.get_template(self.template).render(ctx),
            **(extra_sources or {}),
        }
        return Component(
            model_identifier=core,
            description=self.description,
            variables=list(self.variables),
            members=members,
            sources=sources,
            runtime=tuple(runtime),
            outputs_follow_inputs=outputs_follow_inputs,
            update_reads_outputs=update_reads_outputs,
            glue_template=glue_template,
            glue_context=dict(glue_context or {}),
            source=self.source,
            stop_time=stop_time,
            step_size=step_size,
            precision_generic=precision_generic,
        )


def _default_member(name: str) -> str:
    """``KD[2]`` → ``KD[1]`` (FMU indices start at 1, C at 0); ``M_m`` → ``M_m``."""
    base, index = _split(name)
    return base if index is None else f"{base}[{index - 1}]"
