"""PNG plots of co-simulation results (``cosim plot RESULT [--out PNG]``).

matplotlib is a core dependency: it is the standard for PNG output from Python; only its
non-interactive Agg renderer is used (``FigureCanvasAgg`` on a ``Figure``: no pyplot, no display,
no global backend switch).

Columns are ``component.variable``; a column goes to a panel by its variable part:

=============  ====================================================================
panel          variables
=============  ====================================================================
positions      x_m, x_s, x_d, x_sd, q[i], q_d[i]
velocities     v_m, v_s, v_sd, v_md, qd[i], qd_d[i]
forces         F_h, F_e, F_h_star, … (every ``F_*``)
control        tau, tau_s, tau_m, tau[i], u[i]
tracking       e, s, e[i], s[i], and computed: v_s − v_m; q[i] − q_d[i] when no e is recorded
estimates      every ``*_hat*`` (theta_hat[k], B_hat_k[k], K_hat_k[k], psi_hat…) and theta[k]
Lyapunov       V
=============  ====================================================================

A panel is drawn only if one of its signals exists, one per unit (an axis never mixes m and rad); the
differences x_s − x_m and F_h − F_e get panels of their own; a reference (q_d, x_sd, F_h*, …) is dashed in
the colour of its signal; a true parameter value is dotted in the colour of its estimate (``truths``: recorded
``X_star[k]`` columns under ``X_hat[k]``, and whatever the caller knows, e.g. :func:`cosim.verify.scenarios.
true_parameters`); parameter jumps (``events``) are grey vertical lines in every panel; V is drawn on a log axis
when it decays over three decades.  If no column matches
any panel, a single panel shows every column.  The PNG carries no software/version metadata, so the same data give
the same bytes (with the same matplotlib and fonts).
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..results import atomic_write, column_of, variable

_INDEX = r"(\[\d+\])?"


class Series(Protocol):
    """What a plot needs: a :class:`~.master.Result` or a :class:`~.results.ResultTable`."""

    time: np.ndarray
    names: list[str]
    units: list[str]
    values: np.ndarray


@dataclass(frozen=True)
class Curve:
    """One line of a panel; ``truth_of`` names the estimate whose true value it is (drawn dotted)."""

    label: str
    unit: str
    y: np.ndarray
    truth_of: str | None = None


@dataclass(frozen=True)
class Panel:
    """One axes of the figure: a title and its curves."""

    key: str
    title: str
    curves: tuple[Curve, ...]


# (key, title, pattern on the variable part)
PANEL_RULES: tuple[tuple[str, str, re.Pattern[str]], ...] = (
    ("positions", "positions", re.compile(rf"^(x_m|x_s|x_d|x_sd|q|q_d){_INDEX}$")),
    ("velocities", "velocities", re.compile(rf"^(v_m|v_s|v_sd|v_md|qd|qd_d){_INDEX}$")),
    ("forces", "forces", re.compile(rf"^F_\w*?{_INDEX}$")),
    ("control", "control inputs", re.compile(rf"^(tau|tau_s|tau_m|u){_INDEX}$")),
    ("tracking", "tracking error", re.compile(rf"^(e|s){_INDEX}$")),
    ("estimates", "parameter estimates", re.compile(rf"^(\w*_hat\w*?|theta){_INDEX}$")),
    ("lyapunov", "Lyapunov value V(t)", re.compile(r"^V$")),
)


def _first(series: Series, var: str) -> int | None:
    return column_of(series.names, var)


def _derived_tracking(series: Series) -> list[Curve]:
    """v_s − v_m, and q[i] − q_d[i] when no controller error e is recorded."""
    curves = []
    vs, vm = _first(series, "v_s"), _first(series, "v_m")
    if vs is not None and vm is not None:
        unit = series.units[vs] or series.units[vm]
        curves.append(Curve("v_s − v_m", unit, series.values[:, vs] - series.values[:, vm]))
    has_e = any(re.match(rf"^e{_INDEX}$", variable(n)) for n in series.names)
    if not has_e:
        for k, name in enumerate(series.names):
            m = re.match(rf"^q{_INDEX}$", variable(name))
            if m:
                d = _first(series, f"q_d{m.group(1) or ''}")
                if d is not None:
                    label = f"q{m.group(1) or ''} − q_d{m.group(1) or ''}"
                    curves.append(Curve(label, series.units[k], series.values[:, k] - series.values[:, d]))
    return curves


def _derived_differences(series: Series) -> list[Curve]:
    """x_s − x_m and F_h − F_e: what transparency is about, where the two curves lie on top of each other."""
    curves = []
    for a, b in (("x_s", "x_m"), ("F_h", "F_e")):
        ka, kb = _first(series, a), _first(series, b)
        if ka is not None and kb is not None:
            curves.append(
                Curve(f"{a} − {b}", series.units[ka] or series.units[kb], series.values[:, ka] - series.values[:, kb])
            )
    return curves


_STAR = re.compile(rf"^(\w+)_star{_INDEX}$")


def recorded_truths(series: Series) -> dict[str, np.ndarray]:
    """``comp.X_star[k]`` columns (e.g. the θ* a manipulator controller is given) keyed by ``comp.X_hat[k]``."""
    out = {}
    for k, name in enumerate(series.names):
        comp, _, var = name.rpartition(".")
        m = _STAR.match(var)
        if m:
            hat = f"{comp}.{m.group(1)}_hat{m.group(2) or ''}" if comp else f"{m.group(1)}_hat{m.group(2) or ''}"
            if hat in series.names:
                out[hat] = series.values[:, k]
    return out


def _truth_curves(series: Series, estimates: list[Curve], truths: Mapping[str, np.ndarray | float]) -> list[Curve]:
    n = len(series.time)
    return [
        Curve(f"{c.label} (true)", c.unit, np.broadcast_to(np.asarray(truths[c.label], dtype=float), (n,)), c.label)
        for c in estimates
        if c.label in truths
    ]


def panels(series: Series, truths: Mapping[str, np.ndarray | float] | None = None) -> list[Panel]:
    """The panels for the columns of ``series``, in the order of :data:`PANEL_RULES`, one per unit.

    A panel whose signals carry two units (positions in m and rad, e in m and s in m/s) is split, so that each
    axis has one unit; the transparency differences x_s − x_m and F_h − F_e get their own panels.  ``truths``
    maps an estimate's column to its true value (a number or one per sample), drawn with it; recorded
    ``X_star[k]`` columns are the truths of ``X_hat[k]`` (:func:`recorded_truths`)."""
    truths = {**recorded_truths(series), **(truths or {})}
    out: list[Panel] = []
    for key, title, pattern in PANEL_RULES:
        curves = [
            Curve(name, unit, series.values[:, k])
            for k, (name, unit) in enumerate(zip(series.names, series.units))
            if pattern.match(variable(name))
        ]
        if key == "tracking":
            curves += _derived_tracking(series)
        if key == "estimates":
            curves += _truth_curves(series, curves, truths)
        units = list(dict.fromkeys(c.unit for c in curves))
        for unit in units:
            group = tuple(c for c in curves if c.unit == unit)
            out.append(Panel(key, title if len(units) == 1 else f"{title} [{unit or '-'}]", group))
        if key == "forces":
            for diff in _derived_differences(series):
                out.append(Panel("difference", f"difference {diff.label}", (diff,)))
    if not out and series.names:
        out.append(
            Panel(
                "all",
                "all recorded signals",
                tuple(Curve(n, u, series.values[:, k]) for k, (n, u) in enumerate(zip(series.names, series.units))),
            )
        )
    return out


_REFERENCE = re.compile(r"^(q_d|qd_d|x_d|x_sd|v_sd|v_md|F_h_star)(\[\d+\])?$")
_ACTUAL = {"q_d": "q", "qd_d": "qd", "x_d": "x_s", "x_sd": "x_s", "v_sd": "v_s", "v_md": "v_m", "F_h_star": "F_h"}


def _styles(panel: Panel) -> list[dict[str, object]]:
    """Line styles: a reference (q_d, x_sd, F_h*, …) dashed in the colour of the signal it is the reference of;
    more than ten curves take the 20 colours of tab20."""
    from matplotlib import colormaps

    names = [c.label for c in panel.curves if c.truth_of is None]
    palette = colormaps["tab20" if len(names) > 10 else "tab10"].colors
    colour: dict[str, object] = {}
    styles = []
    for curve in panel.curves:
        name = curve.label
        if curve.truth_of is not None:  # the true value: dotted, in its estimate's colour, under it
            styles.append({"color": colour.get(curve.truth_of, "0.3"), "linestyle": ":", "linewidth": 1.8, "zorder": 1})
            continue
        var = variable(name)
        m = _REFERENCE.match(var)
        actual = None
        if m:
            base = _ACTUAL[m.group(1)] + (m.group(2) or "")
            actual = next((n for n in names if variable(n) == base), None)
        if actual is not None and actual in colour:
            styles.append({"color": colour[actual], "linestyle": "--"})
            continue
        c = palette[len(colour) % len(palette)]
        colour[name] = c
        if actual is not None:
            colour[actual] = c
        styles.append({"color": c, "linestyle": "--" if m else "-"})
    return styles


def _decays_over_decades(y: np.ndarray) -> bool:
    """True for a positive signal whose late values are 1000 times below its early ones (V, |e|)."""
    y = np.abs(np.asarray(y, dtype=float))
    y = y[np.isfinite(y)]
    if y.size < 10 or np.any(y <= 0):
        return False
    head, tail = y[: max(y.size // 10, 1)].max(), y[-max(y.size // 10, 1) :].max()
    return bool(head > 1e3 * tail)


def figure(
    series: Series,
    title: str | None = None,
    truths: Mapping[str, np.ndarray | float] | None = None,
    events: Sequence[float] = (),
) -> Figure:
    """A matplotlib figure (Agg) with one axes per panel, sharing the time axis.

    ``truths``: true values of estimates (:func:`panels`); ``events``: times of parameter jumps, marked in every
    panel."""
    chosen = panels(series, truths)
    if not chosen:
        raise ValueError("no columns to plot")
    fig = Figure(figsize=(11.0, 0.8 + 2.3 * len(chosen)), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)  # the Agg renderer, attached to this figure only (no pyplot, no global backend)
    axes = fig.subplots(len(chosen), 1, sharex=True, squeeze=False)[:, 0]
    t = np.asarray(series.time, dtype=float)
    for ax, panel in zip(axes, chosen):
        for curve, style in zip(panel.curves, _styles(panel)):
            # a truth is named after its estimate ("_" keeps it out of the legend, which gets one entry for all)
            label = curve.label if curve.truth_of is None else f"_true {curve.truth_of}"
            ax.plot(t, curve.y, label=label, **{"linewidth": 1.0, **style})
        if any(c.truth_of is not None for c in panel.curves):
            ax.plot([], [], color="0.3", linestyle=":", linewidth=1.8, label="true value (dotted, estimate's colour)")
        for k, when in enumerate(sorted(events)):
            ax.axvline(when, color="0.45", linestyle="-.", linewidth=0.9, label="parameter jump" if k == 0 else None)
        unit = panel.curves[0].unit
        ax.set_ylabel(f"[{unit}]" if unit else "value")
        ax.set_title(panel.title, fontsize=10, loc="left")
        ax.grid(True, linewidth=0.4, alpha=0.6)
        peaks = [float(np.nanmax(np.abs(c.y))) for c in panel.curves if np.any(np.isfinite(c.y))]
        nonzero = [p for p in peaks if p > 0]
        if panel.key == "estimates" and nonzero and max(nonzero) > 100 * min(nonzero):  # very different magnitudes
            lowest = min(float(np.nanmin(c.y)) for c in panel.curves if np.any(np.isfinite(c.y)))
            if lowest > 0:
                ax.set_yscale("log")
            else:
                ax.set_yscale("symlog", linthresh=min(nonzero))
        elif panel.key == "lyapunov" and all(_decays_over_decades(c.y) for c in panel.curves):
            ax.set_yscale("log")  # V decaying over decades
        entries = sum(1 for c in panel.curves if c.truth_of is None) + 1
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.005, 1.0), ncols=1 + entries // 9)
    axes[-1].set_xlabel("time [s]")
    if title:
        fig.suptitle(title, fontsize=11)
    return fig


def plot_result(
    series: Series,
    out: str | Path,
    title: str | None = None,
    truths: Mapping[str, np.ndarray | float] | None = None,
    events: Sequence[float] = (),
) -> Path:
    """Write the figure of ``series`` (:func:`figure`) as a PNG at ``out`` atomically (temporary file, then rename)."""
    out = Path(out)
    fig = figure(series, title, truths, events)
    atomic_write(out, lambda tmp: fig.savefig(tmp, format="png", metadata={"Software": None}))
    return out
