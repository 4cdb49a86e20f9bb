"""Plant-side FMUs of the 1-DOF teleoperator (paper: "Adaptive Control of Teleoperation Systems", Eqs. 56–83).

Four robot-independent components, each its own co-simulation FMU (FMI 2.0 and 3.0 from
``templates/fmu/teleop_bodies.c.j2``):

``teleop_operator_<profile>`` (:func:`human_operator_component`)
    the human operator, Eq. (60) M_h ẍ_m + B_h ẋ_m + K_h x_m = F_h* − F_h, with the hand moving with the
    master.  Inputs ``x_m``, ``v_m``, ``a_m`` (the master's state and acceleration); outputs the force on the
    master F_h = F_h*(t) − (M_h a_m + B_h v_m + K_h x_m) and the operator's own force ``F_h_star`` = F_h*(t).
    The operator is *algebraic in the master state*: F_h depends directly on x_m, v_m, a_m (direct
    feedthrough, declared in the ModelStructure); F_h_star depends on time only.  Profiles of F_h*(t),
    zero before ``t_start``:

    - ``step``:  ``amplitude`` for t ≥ t_start;
    - ``ramp``:  ``slope`` (t − t_start);
    - ``sine``:  ``amplitude`` sin(2π ``frequency`` (t − t_start)) (frequency in Hz);
    - ``chirp``: ``amplitude`` sin(2π φ(s)), s = t − t_start, linear sweep from ``f0`` to ``f1`` (Hz) over
      ``duration``: φ = f0 s + (f1 − f0) s²/(2 duration); after the sweep it continues at f1 (phase continuous);
    - ``table``: linear interpolation of the points (``t_k[k]``, ``F_k[k]``), k = 1..K (K = ``table_points``,
      fixed at generation; times strictly increasing, checked), held at the first value before t_k[1] and at the
      last one after t_k[K].  The table is given by parameters (no resource file).

    ``teleop_operator_csv`` (profile ``"csv"``, ``table=`` a CSV file or rows, ``max_points=``): the same
    interpolation of a table shipped in the FMU as ``resources/force_table.csv`` (no parameters for it).  The
    table is validated at generation (:mod:`modelgen.force_table`: two columns time [s], force [N], optional
    header, strictly increasing finite times, finite forces, 2 ≤ points ≤ max_points) and shipped in canonical
    form; the FMU reads it from its resource location when initialization mode is entered, into a fixed-capacity
    array (``max_points``, fixed at generation; default max(:data:`DEFAULT_MAX_POINTS`, points)), checks it by
    the same rules and fails the initialization with a logged error otherwise (also when the file is missing).
    The default table is :func:`~modelgen.package.default_operator_table` (push, hold, release).

``teleop_master`` / ``teleop_slave`` (:func:`master_component`, :func:`slave_component`)
    Eq. (56) M_m ẍ_m + B_m ẋ_m + K_m x_m = τ_m + F_h and Eq. (57) M_s ẍ_s + B_s ẋ_s + K_s x_s = τ_s − F_e.
    Inputs ``tau_m``, ``F_h`` (``tau_s``, ``F_e``), held over a communication step (ZOH); outputs position,
    velocity and acceleration at the end of the step.  RK4 with ceil(step / ``solver_step``) equal sub-steps,
    as the robot plant.  The acceleration output is that of the end state *with the input held over the last
    step*: no output depends directly on an input (no feedthrough), which breaks the algebraic loops
    operator ↔ master (through a_m) and slave ↔ environment (through a_s).

``teleop_environment_<kind>[_contact]`` (:func:`environment_component`)
    Eq. (61) F_e = M_e ẍ_s + B_e ẋ_s + K_e (x_s − x_wall) (``x_wall`` = 0 gives the paper's form) from the inputs
    ``x_s``, ``v_s``, ``a_s`` (direct feedthrough, declared); outputs ``F_e`` and the current ``M_e``, ``B_e``,
    ``K_e``, ``dM_e`` = Ṁ_e for monitoring.  Kinds:

    - ``constant``: M_e = ``M0``, B_e = ``B0``, K_e = ``K0``;
    - ``jumping``: M_e = ``M0``; B_e, K_e piecewise constant (Eqs. 73–75): value ``B_k[i]``, ``K_k[i]`` on
      [t_k[i−1], t_k[i]) with switching times ``t_k[1..jumps]`` (strictly increasing), i = 1..jumps + 1; at a
      switching time the new value holds (right-continuous).  Output ``active`` = i, the index with f_i(t) = 1;
    - ``smooth``: M_e = M0 + M1 sin(omega_M t), B_e = B0 + B1 sin(omega_B t), K_e = K0 + K1 sin(omega_K t)
      (t: FMU time) and F_e additionally carries Ṁ_e ẋ_s, so that slave + environment give Eq. (83)
      (M_s + M_e) ẍ + Ṁ_e ẋ + (B_s + B_e) ẋ + (K_s + K_e) x = τ_s.

    ``contact=True``: a unilateral wall at ``x_wall``: the force acts only while x_s > x_wall (penetration), it
    is zero otherwise; output ``in_contact`` (1 or 0).  The environment is passive: M_e, B_e, K_e ≥ 0 at all
    times (checked at initialization, e.g. M0 ≥ |M1|).

``teleop_master_ft`` / ``teleop_slave_ft`` (``feedthrough=True``)
    The same bodies with the acceleration output of the *current* state under the *current* inputs, declared
    as depending directly on ``tau`` and the external force.  The inertial couplings operator ↔ master (a_m →
    F_h → a_m) and slave ↔ environment (a_s → F_e → a_s) then are algebraic loops in the ModelStructure,
    which the co-simulation master solves at every communication point (``loop_iterations`` with the Newton
    solver: the coupling itself is linear, one Newton update whatever the mass ratio; nonlinear controller
    terms in the loop take a few), instead of the explicit coupling
    described next.

Co-simulation note (the loops through the accelerations).  With the master (slave) free of feedthrough, a
Gauss–Seidel loop master → operator computes F_h(t_k) from a_m(t_k), which was computed with F_h(t_{k−1}):
the inertial coupling is explicit, a fixed-point iteration per step with factor −M_h/M_m.  The coupled
scheme is therefore first order in the communication step and is stable only for M_h < M_m (likewise
M_e < M_s for slave ↔ environment); heavier operators/environments need an iterating master algorithm or the
inertia moved into the body.  In initialization mode the master's outputs follow the inputs just set, so an
importer can iterate the initial loop to consistency.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

from ..package import default_operator_table, environment
from ..spec.force_table import (
    LINE_MAX,
    MAX_FILE_BYTES,
    MAX_POINTS_LIMIT,
    ForceTable,
    check_max_points,
    force_table_from_rows,
    parse_force_table,
    read_force_table,
)
from .component import Component, Field, Variable, fields_from

PROFILES = ("step", "ramp", "sine", "chirp", "table")  # profiles given by parameters
CSV_PROFILE = "csv"  # the table shipped as a resource file
TABLE_RESOURCE = "force_table.csv"
DEFAULT_MAX_POINTS = 1024
ENVIRONMENTS = ("constant", "jumping", "smooth")
DEFAULT_TABLE_POINTS = 4
DEFAULT_SOLVER_STEP = 1e-3


@dataclass(frozen=True)
class _Var:
    name: str  # FMU name
    field: str  # C lvalue in ModelData (scalar "M" or element "t_k[0]")
    start: float | None = None
    unit: str = ""
    text: str = ""
    depends_on: tuple[str, ...] = ()


def _fields(groups: list[list[_Var]]) -> list[Field]:
    """ModelData fields of the variables' C lvalues (see :func:`.component.fields_from`)."""
    return fields_from(v.field for group in groups for v in group)


def _component(
    model_id: str,
    description: str,
    source: str,
    params: list[_Var],
    inputs: list[_Var],
    outputs: list[_Var],
    context: dict,
    stop_time: float = 2.0,
    locals_: list[_Var] | None = None,
    template: str = "teleop_bodies.c.j2",
) -> Component:
    """A component of scalar Float64 variables rendered from ``template`` (shared by the teleoperator modules)."""
    variables = [Variable("time", "time", "independent", "continuous", description="simulation time", unit="s")]
    for p in params:
        variables.append(
            Variable(
                p.name, p.field, "parameter", "fixed", start=p.start, initial="exact", unit=p.unit, description=p.text
            )
        )
    for u in inputs:
        variables.append(Variable(u.name, u.field, "input", "continuous", start=0.0, unit=u.unit, description=u.text))
    for y in outputs:
        variables.append(
            Variable(y.name, y.field, "output", "continuous", unit=y.unit, description=y.text, depends_on=y.depends_on)
        )
    internal = locals_ or []
    model_c = (
        environment()
        .get_template(f"fmu/{template}")
        .render(
            model_identifier=model_id,
            source=source,
            starts=[{"name": p.name, "field": p.field, "value": repr(float(p.start))} for p in params],
            **context,
        )
    )
    return Component(
        model_identifier=model_id,
        description=description,
        variables=variables,
        fields=_fields([params, inputs, outputs, internal]),
        model_source=model_c,
        source=source,
        stop_time=stop_time,
        step_size=1e-3,
    )


def _count(name: str, value: object, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return value


# ---------------------------------------------------------------------------------------------------------------
# human operator (Eq. 60)


def _safe_name(path: str) -> str:
    """The file name only, reduced to safe characters: it ends up in C comments (and so in the GUID)."""
    return "<rows>" if path == "<rows>" else re.sub(r"[^A-Za-z0-9_.-]", "_", Path(path).name)


def _csv_table(table: object, max_points: int | None) -> tuple[ForceTable, int, str]:
    """The validated table, its capacity and its name for the generated comments (file name, not path)."""
    limit = MAX_POINTS_LIMIT if max_points is None else check_max_points(max_points)
    if table is None:
        default = default_operator_table()
        table = parse_force_table(default.read_bytes(), default.name, limit)
    if isinstance(table, ForceTable):
        if not len(table.times) <= limit:
            raise ValueError(f"the table has {len(table.times)} points, more than max_points={limit}")
        parsed, name = table, _safe_name(table.source)
    elif isinstance(table, str | Path):
        parsed, name = read_force_table(table, limit), _safe_name(str(table))
    else:
        parsed, name = force_table_from_rows(table, limit), "<rows>"  # type: ignore[arg-type]
    capacity = max(DEFAULT_MAX_POINTS, len(parsed.times)) if max_points is None else limit
    return parsed, capacity, name


def human_operator_component(
    profile: str = "step", table_points: int = 0, table: object = None, max_points: int | None = None
) -> Component:
    """The operator FMU ``teleop_operator_<profile>``: F_h = F_h*(t) − (M_h a_m + B_h v_m + K_h x_m) (Eq. 60).

    ``table_points`` (K ≥ 2) is the number of (t_k, F_k) points of ``profile="table"``; 0 means
    :data:`DEFAULT_TABLE_POINTS`.  Other profiles take no table (``table_points`` must be 0).

    ``profile="csv"``: ``table`` is a CSV file (str or Path), rows ``[(t, F), ...]`` or a
    :class:`~modelgen.force_table.ForceTable` (default :func:`~modelgen.package.default_operator_table`), shipped as
    ``resources/force_table.csv``; ``max_points`` (2 .. 100000) is the capacity of the FMU's table, default
    max(:data:`DEFAULT_MAX_POINTS`, points).  A bad table raises :class:`~modelgen.errors.TableError` (one line
    naming file, line and expectation).
    """
    if profile not in (*PROFILES, CSV_PROFILE):
        raise ValueError(f"operator profile must be one of {', '.join((*PROFILES, CSV_PROFILE))}, got {profile!r}")
    if profile != CSV_PROFILE and (table is not None or max_points is not None):
        raise ValueError(f"table and max_points are for profile='csv' only, got them with {profile!r}")
    K = 0
    if profile == "table":
        K = DEFAULT_TABLE_POINTS if table_points == 0 else _count("table_points", table_points, 2)
    elif table_points != 0:
        raise ValueError(f"table_points is for profile='table' only, got {table_points!r} with {profile!r}")
    csv: ForceTable | None = None
    locals_: list[_Var] = []
    if profile == CSV_PROFILE:
        csv, K, table_name = _csv_table(table, max_points)
        locals_ = [_Var("", f"t_k[{K - 1}]"), _Var("", f"F_k[{K - 1}]"), _Var("", "n_k")]
    params = [
        _Var("M_h", "M_h", 0.3, "kg", "operator (hand/arm) mass M_h >= 0 (Eq. 60); keep M_h < M_m (module doc)"),
        _Var("B_h", "B_h", 10.0, "", "operator damping B_h >= 0 in N.s/m (Eq. 60)"),
        _Var("K_h", "K_h", 100.0, "", "operator stiffness K_h >= 0 in N/m (Eq. 60)"),
    ]
    if profile not in ("table", CSV_PROFILE):
        params.append(_Var("t_start", "t_start", 0.0, "s", "start of the force profile (F_h* = 0 before)"))
    if profile in ("step", "sine", "chirp"):
        params.append(_Var("amplitude", "amplitude", 1.0, "N", "amplitude of F_h*"))
    if profile == "ramp":
        params.append(_Var("slope", "slope", 1.0, "", "slope of F_h* in N/s"))
    if profile == "sine":
        params.append(_Var("frequency", "frequency", 1.0, "", "frequency of F_h* in Hz"))
    if profile == "chirp":
        params += [
            _Var("f0", "f0", 0.5, "", "start frequency of the sweep in Hz"),
            _Var("f1", "f1", 5.0, "", "end frequency of the sweep in Hz"),
            _Var("duration", "duration", 2.0, "s", "duration of the linear sweep f0 -> f1 (> 0)"),
        ]
    if profile == "table":
        params += [_Var(f"t_k[{k + 1}]", f"t_k[{k}]", float(k), "s", f"time of table point {k + 1}") for k in range(K)]
        params += [
            _Var(f"F_k[{k + 1}]", f"F_k[{k}]", float(k % 2), "N", f"F_h* at table point {k + 1}") for k in range(K)
        ]
    inputs = [
        _Var("x_m", "x_m", unit="m", text="master position (= hand position)"),
        _Var("v_m", "v_m", unit="m/s", text="master velocity (= hand velocity)"),
        _Var("a_m", "a_m", unit="m/s2", text="master acceleration (= hand acceleration)"),
    ]
    outputs = [
        _Var(
            "F_h",
            "F_h",
            unit="N",
            text="force of the operator on the master, F_h* - (M_h a_m + B_h v_m + K_h x_m)",
            depends_on=("x_m", "v_m", "a_m"),
        ),
        _Var("F_h_star", "F_h_star", unit="N", text="force generated by the operator F_h*(t)"),
    ]
    text = {
        "step": "step F_h* = amplitude for t >= t_start",
        "ramp": "ramp F_h* = slope (t - t_start) for t >= t_start",
        "sine": "sine F_h* = amplitude sin(2 pi frequency (t - t_start)) for t >= t_start",
        "chirp": "linear chirp f0 -> f1 over duration from t_start, then f1",
        "table": f"table of {K} points (t_k, F_k), linear interpolation",
        CSV_PROFILE: f"table resources/{TABLE_RESOURCE} read at initialization (shipped with "
        f"{len(csv.times) if csv else 0} points, at most {K}), linear interpolation",
    }[profile]
    if profile == "table":
        source = f"human_operator_component('table', table_points={K})"
    elif profile == CSV_PROFILE:
        source = f"human_operator_component('csv', table={table_name!r}, max_points={K})"
    else:
        source = f"human_operator_component({profile!r})"
    stop = {"table": float(K - 1) + 1.0, CSV_PROFILE: max(csv.times[-1], 0.0) + 1.0 if csv else 0.0}.get(profile, 2.0)
    component = _component(
        f"teleop_operator_{profile}",
        f"Human operator of the 1-DOF teleoperator (Eq. 60), algebraic in the master state; F_h*: {text}",
        source,
        params,
        inputs,
        outputs,
        {
            "body": "operator",
            "profile": profile,
            "profile_text": text,
            "n_table": K,
            "table_file": TABLE_RESOURCE,
            "line_max": LINE_MAX,
            "max_file_bytes": MAX_FILE_BYTES,
        },
        stop_time=stop,
        locals_=locals_,
    )
    if csv is not None:
        component.resources[TABLE_RESOURCE] = csv.csv()
    return component


# ---------------------------------------------------------------------------------------------------------------
# master and slave (Eqs. 56, 57)


def _body(side: str, feedthrough: bool = False) -> Component:
    m = side == "master"
    if not isinstance(feedthrough, bool):
        raise ValueError(f"feedthrough must be True or False, got {feedthrough!r}")
    s = "m" if m else "s"
    tau, ext = f"tau_{s}", "F_h" if m else "F_e"
    params = [
        _Var(f"M_{s}", "M", 1.0 if m else 2.0, "kg", f"{side} mass M_{s} > 0"),
        _Var(f"B_{s}", "B", 2.0 if m else 5.0, "", f"{side} damping B_{s} >= 0 in N.s/m"),
        _Var(f"K_{s}", "K", 0.0, "", f"{side} stiffness K_{s} >= 0 in N/m"),
        _Var("x0", "x0", 0.0, "m", f"initial position x_{s}(0)"),
        _Var("v0", "v0", 0.0, "m/s", f"initial velocity v_{s}(0)"),
        _Var("solver_step", "solver_step", DEFAULT_SOLVER_STEP, "s", "largest RK4 step inside a communication step"),
    ]
    inputs = [
        _Var(tau, "tau", unit="N", text=f"control force tau_{s}"),
        _Var(
            ext,
            "force",
            unit="N",
            text="force of the operator on the master F_h" if m else "force of the slave on the environment F_e",
        ),
    ]
    outputs = [
        _Var(f"x_{s}", "pos", unit="m", text=f"{side} position x_{s}"),
        _Var(f"v_{s}", "vel", unit="m/s", text=f"{side} velocity v_{s}"),
        _Var(
            f"a_{s}",
            "acc",
            unit="m/s2",
            text=(
                f"{side} acceleration of the current state under the current inputs (direct feedthrough)"
                if feedthrough
                else f"{side} acceleration of the end state with the input held over the last step"
            ),
            depends_on=(tau, ext) if feedthrough else (),
        ),
    ]
    equation = (
        "M_m x_m'' + B_m x_m' + K_m x_m = tau_m + F_h   (Eq. 56)"
        if m
        else "M_s x_s'' + B_s x_s' + K_s x_s = tau_s - F_e   (Eq. 57)"
    )
    suffix = "_ft" if feedthrough else ""
    return _component(
        f"teleop_{side}{suffix}",
        f"{side.capitalize()} robot of the 1-DOF teleoperator: {equation}"
        + (" (acceleration output with direct feedthrough)" if feedthrough else ""),
        f"{side}_component(feedthrough={feedthrough})",
        params,
        inputs,
        outputs,
        {
            "body": side,
            "equation": equation,
            "sign": "+" if m else "-",
            "tau": tau,
            "ext": ext,
            "feedthrough": feedthrough,
        },
        locals_=[_Var("x", "x[1]")],
    )


def master_component(feedthrough: bool = False) -> Component:
    """The master FMU ``teleop_master`` (Eq. 56): inputs ``tau_m``, ``F_h``; outputs ``x_m``, ``v_m``, ``a_m``.
    ``feedthrough=True``: ``teleop_master_ft``, whose a_m follows the inputs (module doc)."""
    return _body("master", feedthrough)


def slave_component(feedthrough: bool = False) -> Component:
    """The slave FMU ``teleop_slave`` (Eq. 57): inputs ``tau_s``, ``F_e``; outputs ``x_s``, ``v_s``, ``a_s``.
    ``feedthrough=True``: ``teleop_slave_ft``, whose a_s follows the inputs (module doc)."""
    return _body("slave", feedthrough)


# ---------------------------------------------------------------------------------------------------------------
# environment (Eqs. 61, 73-75, 83)


def environment_component(kind: str = "constant", jumps: int = 2, contact: bool = False) -> Component:
    """The environment FMU ``teleop_environment_<kind>`` (``_contact`` appended with ``contact=True``).

    ``jumps`` (≥ 1) is the number of switching times of ``kind="jumping"`` (jumps + 1 parameter values).
    """
    if kind not in ENVIRONMENTS:
        raise ValueError(f"environment kind must be one of {', '.join(ENVIRONMENTS)}, got {kind!r}")
    if not isinstance(contact, bool):
        raise ValueError(f"contact must be True or False, got {contact!r}")
    J = _count("jumps", jumps, 1) if kind == "jumping" else 0
    params = [_Var("M0", "M0", 0.5, "kg", "environment mass" + (" M_e" if kind != "smooth" else " offset M0"))]
    if kind == "constant":
        params += [
            _Var("B0", "B0", 20.0, "", "environment damping B_e >= 0 in N.s/m"),
            _Var("K0", "K0", 1000.0, "", "environment stiffness K_e >= 0 in N/m"),
        ]
    elif kind == "jumping":
        params += [_Var(f"t_k[{k + 1}]", f"t_k[{k}]", float(k + 1), "s", f"switching time {k + 1}") for k in range(J)]
        params += [
            _Var(f"B_k[{i + 1}]", f"B_k[{i}]", 10.0 * (i + 1), "", f"damping B_{i + 1} >= 0 in N.s/m (Eq. 73)")
            for i in range(J + 1)
        ]
        params += [
            _Var(f"K_k[{i + 1}]", f"K_k[{i}]", 500.0 * (i + 1), "", f"stiffness K_{i + 1} >= 0 in N/m (Eq. 74)")
            for i in range(J + 1)
        ]
    else:
        params += [
            _Var("M1", "M1", 0.2, "kg", "amplitude M1 of M_e (|M1| <= M0)"),
            _Var("omega_M", "omega_M", 2.0 * math.pi, "rad/s", "angular frequency of M_e"),
            _Var("B0", "B0", 20.0, "", "offset of B_e in N.s/m"),
            _Var("B1", "B1", 5.0, "", "amplitude of B_e in N.s/m (|B1| <= B0)"),
            _Var("omega_B", "omega_B", math.pi, "rad/s", "angular frequency of B_e"),
            _Var("K0", "K0", 1000.0, "", "offset of K_e in N/m"),
            _Var("K1", "K1", 300.0, "", "amplitude of K_e in N/m (|K1| <= K0)"),
            _Var("omega_K", "omega_K", 3.0 * math.pi, "rad/s", "angular frequency of K_e"),
        ]
    params.append(_Var("x_wall", "x_wall", 0.0, "m", "rest position of the environment (wall)"))
    inputs = [
        _Var("x_s", "x_s", unit="m", text="slave position"),
        _Var("v_s", "v_s", unit="m/s", text="slave velocity"),
        _Var("a_s", "a_s", unit="m/s2", text="slave acceleration"),
    ]
    dep = ("x_s", "v_s", "a_s")
    force_text = "M_e a_s + " + ("(dM_e + B_e) v_s" if kind == "smooth" else "B_e v_s") + " + K_e (x_s - x_wall)"
    outputs = [
        _Var(
            "F_e",
            "F_e",
            unit="N",
            text=f"force on the environment {force_text}" + (", zero out of contact" if contact else ""),
            depends_on=dep,
        ),
        _Var("M_e", "M_e", unit="kg", text="current environment mass"),
        _Var("dM_e", "dM_e", unit="", text="current rate of the environment mass in kg/s"),
        _Var("B_e", "B_e", unit="", text="current environment damping in N.s/m"),
        _Var("K_e", "K_e", unit="", text="current environment stiffness in N/m"),
    ]
    if kind == "jumping":
        outputs.append(_Var("active", "active", unit="1", text="index i of the active parameter set (f_i(t) = 1)"))
    if contact:
        outputs.append(
            _Var("in_contact", "in_contact", unit="1", text="1 while x_s > x_wall, else 0", depends_on=("x_s",))
        )
    text = {
        "constant": "constant M_e, B_e, K_e",
        "jumping": f"jumping B_e, K_e ({J} switching times, Eqs. 73-75)",
        "smooth": "smoothly time-varying M_e, B_e, K_e (Eq. 83)",
    }[kind]
    model_id = f"teleop_environment_{kind}" + ("_contact" if contact else "")
    args = [repr(kind)] + ([f"jumps={J}"] if kind == "jumping" else []) + (["contact=True"] if contact else [])
    return _component(
        model_id,
        f"Slave environment of the 1-DOF teleoperator (Eq. 61): {text}" + (", unilateral wall" if contact else ""),
        f"environment_component({', '.join(args)})",
        params,
        inputs,
        outputs,
        {
            "body": "environment",
            "kind": kind,
            "kind_text": text,
            "contact": contact,
            "n_jumps": J,
            "force_text": force_text,
        },
        stop_time=float(J + 1) if kind == "jumping" else 2.0,
    )
