"""The human-operator FMU ``teleop_operator_<profile>`` of the 1-DOF teleoperator (Eq. 60).

F_h = F_h*(t) − (M_h a_m + B_h v_m + K_h x_m): the hand moves with the master, so the operator is
algebraic in the master's state (direct feedthrough from x_m, v_m, a_m).  F_h*(t) is a step, ramp,
sine, chirp or a table given by parameters, or a CSV table shipped in the FMU's resources and read at
initialization (``csv``).  Profiles and conventions: docs/teleoperator-fmus.md.
"""

from __future__ import annotations

import re
from pathlib import Path

from ..package import default_operator_table
from ..spec.force_table import (
    MAX_POINTS_LIMIT,
    ForceTable,
    check_max_points,
    force_table_from_rows,
    parse_force_table,
    read_force_table,
)
from .component import Component, ComponentBuilder

PROFILES = ("step", "ramp", "sine", "chirp", "table")  # profiles given by parameters
CSV_PROFILE = "csv"  # the table shipped as a resource file
TABLE_RESOURCE = "force_table.csv"
DEFAULT_MAX_POINTS = 1024
DEFAULT_TABLE_POINTS = 4
_TEXT = {
    "step": "step F_h* = amplitude for t >= t_start",
    "ramp": "ramp F_h* = slope (t - t_start) for t >= t_start",
    "sine": "sine F_h* = amplitude sin(2 pi frequency (t - t_start)) for t >= t_start",
    "chirp": "linear chirp f0 -> f1 over duration from t_start, then f1",
}


def count(name: str, value: object, minimum: int) -> int:
    """``value`` if it is an integer ≥ ``minimum`` (not a bool), else a ValueError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return value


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
    :class:`~modelgen.spec.force_table.ForceTable` (default :func:`~modelgen.package.default_operator_table`),
    shipped as ``resources/force_table.csv``; ``max_points`` (2 .. 100000) is the capacity of the FMU's
    table, default max(:data:`DEFAULT_MAX_POINTS`, points).  A bad table raises
    :class:`~modelgen.errors.TableError` (one line naming file, line and expectation).
    """
    if profile not in (*PROFILES, CSV_PROFILE):
        raise ValueError(f"operator profile must be one of {', '.join((*PROFILES, CSV_PROFILE))}, got {profile!r}")
    if profile != CSV_PROFILE and (table is not None or max_points is not None):
        raise ValueError(f"table and max_points are for profile='csv' only, got them with {profile!r}")
    K = 0
    if profile == "table":
        K = DEFAULT_TABLE_POINTS if table_points == 0 else count("table_points", table_points, 2)
    elif table_points != 0:
        raise ValueError(f"table_points is for profile='table' only, got {table_points!r} with {profile!r}")
    csv: ForceTable | None = None
    if profile == CSV_PROFILE:
        csv, K, table_name = _csv_table(table, max_points)
        text = (
            f"table resources/{TABLE_RESOURCE} read at initialization (shipped with {len(csv.times)} points, "
            f"at most {K}), linear interpolation"
        )
        source = f"human_operator_component('csv', table={table_name!r}, max_points={K})"
        stop = max(csv.times[-1], 0.0) + 1.0
    elif profile == "table":
        text = f"table of {K} points (t_k, F_k), linear interpolation"
        source = f"human_operator_component('table', table_points={K})"
        stop = float(K - 1) + 1.0
    else:
        text, source, stop = _TEXT[profile], f"human_operator_component({profile!r})", 2.0
    b = ComponentBuilder(
        f"teleop_operator_{profile}",
        f"Human operator of the 1-DOF teleoperator (Eq. 60), algebraic in the master state; F_h*: {text}",
        "models/teleop/operator.c.j2",
        source,
    )
    b.parameter("M_h", 0.3, "kg", "operator (hand/arm) mass M_h >= 0 (Eq. 60); keep M_h < M_m (module doc)")
    b.parameter("B_h", 10.0, "", "operator damping B_h >= 0 in N.s/m (Eq. 60)")
    b.parameter("K_h", 100.0, "", "operator stiffness K_h >= 0 in N/m (Eq. 60)")
    if profile not in ("table", CSV_PROFILE):
        b.parameter("t_start", 0.0, "s", "start of the force profile (F_h* = 0 before)")
    if profile in ("step", "sine", "chirp"):
        b.parameter("amplitude", 1.0, "N", "amplitude of F_h*")
    if profile == "ramp":
        b.parameter("slope", 1.0, "", "slope of F_h* in N/s")
    if profile == "sine":
        b.parameter("frequency", 1.0, "", "frequency of F_h* in Hz")
    if profile == "chirp":
        b.parameter("f0", 0.5, "", "start frequency of the sweep in Hz")
        b.parameter("f1", 5.0, "", "end frequency of the sweep in Hz")
        b.parameter("duration", 2.0, "s", "duration of the linear sweep f0 -> f1 (> 0)")
    if profile == "table":
        b.parameters("t_k", [float(k) for k in range(K)], "s", lambda k: f"time of table point {k + 1}")
        b.parameters("F_k", [float(k % 2) for k in range(K)], "N", lambda k: f"F_h* at table point {k + 1}")
    if profile == CSV_PROFILE:  # filled from resources/ at initialization, not FMU variables
        b.member("p", "t_k", K, "table times (s)")
        b.member("p", "F_k", K, "table forces (N)")
        b.member("p", "n_k", None, "points read")
    b.input("x_m", "m", "master position (= hand position)")
    b.input("v_m", "m/s", "master velocity (= hand velocity)")
    b.input("a_m", "m/s2", "master acceleration (= hand acceleration)")
    b.output(
        "F_h",
        "N",
        "force of the operator on the master, F_h* - (M_h a_m + B_h v_m + K_h x_m)",
        depends_on=("x_m", "v_m", "a_m"),
    )
    b.output("F_h_star", "N", "force generated by the operator F_h*(t)")
    context = {"profile": profile, "profile_text": text, "n_table": K, "table_file": TABLE_RESOURCE}
    component = b.build(
        context,
        runtime=("rt_table",) if csv is not None else (),
        glue_template="fmu/operator_csv_model.c.j2" if csv is not None else "fmu/model.c.j2",
        glue_context=context,
        stop_time=stop,
    )
    if csv is not None:
        component.resources[TABLE_RESOURCE] = csv.csv()
    return component
