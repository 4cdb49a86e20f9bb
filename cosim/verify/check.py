"""A check: one claim of the paper or of linear theory, predicted against measured on a co-simulation.

Every check carries the number the theory predicts (computed when the check runs — with
python-control, the modelgen model or a closed form; never copied from prose), the number the
co-simulation gave, the tolerance and why that tolerance (macro step, hold order, identification
window).  ``cosim check`` prints one line per check and exits 1 if any fails.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

RELATIONS = ("close", "at_most", "at_least")


@dataclass(frozen=True)
class Check:
    """``measured`` against ``predicted``.

    ``relation``: ``close`` passes when |measured − predicted| ≤ tolerance; ``at_most`` when
    measured ≤ predicted + tolerance (a bound); ``at_least`` when measured ≥ predicted − tolerance.
    A measured or predicted value that is not finite fails.
    """

    name: str  # group.case.quantity, e.g. "two_port.lawrence.H12@3.16"
    claim: str  # what is claimed, with the paper's equation numbers
    measured: float
    predicted: float
    tolerance: float
    relation: str = "close"
    unit: str = ""
    why: str = ""  # why this tolerance
    figure: str = ""  # a PNG (relative to the check output folder) that shows it

    def __post_init__(self) -> None:
        if self.relation not in RELATIONS:
            raise ValueError(f"relation must be one of {', '.join(RELATIONS)}, got {self.relation!r}")
        if not self.tolerance >= 0:
            raise ValueError(f"{self.name}: the tolerance must be >= 0, got {self.tolerance!r}")

    @property
    def passed(self) -> bool:
        m, p, tol = float(self.measured), float(self.predicted), float(self.tolerance)
        if not (math.isfinite(m) and math.isfinite(p)):
            return False
        if self.relation == "close":
            return abs(m - p) <= tol
        if self.relation == "at_most":
            return m <= p + tol
        return m >= p - tol

    @property
    def sign(self) -> str:
        return {"close": "≈", "at_most": "≤", "at_least": "≥"}[self.relation]

    def line(self) -> str:
        """``PASS name: measured 1.23 ≈ predicted 1.25 ± 0.05 unit``."""
        unit = f" {self.unit}" if self.unit else ""
        tol = (
            f" ± {self.tolerance:.3g}"
            if self.relation == "close"
            else (f" + {self.tolerance:.3g}" if self.tolerance else "")
        )
        verdict = "PASS" if self.passed else "FAIL"
        return (
            f"{verdict} {self.name}: measured {self.measured:.6g} {self.sign} predicted {self.predicted:.6g}{tol}{unit}"
        )


def close(
    name: str,
    claim: str,
    measured: float,
    predicted: float,
    tolerance: float,
    why: str,
    unit: str = "",
    figure: str = "",
) -> Check:
    """|measured − predicted| ≤ tolerance."""
    return Check(name, claim, float(measured), float(predicted), float(tolerance), "close", unit, why, figure)


def relative(
    name: str, claim: str, measured: float, predicted: float, rtol: float, why: str, unit: str = "", figure: str = ""
) -> Check:
    """|measured − predicted| ≤ rtol · |predicted|."""
    return close(name, claim, measured, predicted, rtol * abs(float(predicted)), why, unit, figure)


def at_most(
    name: str,
    claim: str,
    measured: float,
    bound: float,
    why: str,
    unit: str = "",
    figure: str = "",
    tolerance: float = 0.0,
) -> Check:
    """measured ≤ bound (+ tolerance)."""
    return Check(name, claim, float(measured), float(bound), float(tolerance), "at_most", unit, why, figure)


def at_least(
    name: str,
    claim: str,
    measured: float,
    bound: float,
    why: str,
    unit: str = "",
    figure: str = "",
    tolerance: float = 0.0,
) -> Check:
    """measured ≥ bound (− tolerance)."""
    return Check(name, claim, float(measured), float(bound), float(tolerance), "at_least", unit, why, figure)


@dataclass(frozen=True)
class Context:
    """Where a group finds its FMUs and writes its figures, and how thorough it is.

    ``fmus``: the folder ``make generate`` / ``make teleop-fmus`` write (``generated/``: the
    teleoperator FMUs under ``teleop/fmi2/``, a robot's under ``<robot>/``); ``out``: the folder of the
    report and its figures (``None``: no figures); ``quick``: the fast subset (fewer frequencies,
    shorter runs) that ``make test`` runs; ``robots``: the folder of the robot files, which the checks
    that need the robot's model hand to ``modelgen linearize``.
    """

    fmus: Path
    out: Path | None = None
    quick: bool = False
    robots: Path = Path("examples/robots")  # the robot files (for ``modelgen linearize``)

    def fmu(self, relative: str) -> Path:
        """The FMU ``relative`` to ``fmus`` (e.g. ``teleop/fmi2/teleop_master.fmu``)."""
        return self.fmus / relative

    def figure(self, name: str) -> tuple[Path | None, str]:
        """(path to write the PNG ``name`` to, or None without an output folder; its name for the report)."""
        if self.out is None:
            return None, ""
        (self.out / "figures").mkdir(parents=True, exist_ok=True)
        return self.out / "figures" / name, f"figures/{name}"


@dataclass(frozen=True)
class Group:
    """A family of checks: ``run(context)`` co-simulates and returns its checks.

    ``needs``: the FMUs (relative to ``Context.fmus``) it runs, so that a missing one is named
    with the command that builds it before anything runs.  ``quick``: the group is part of the fast
    subset (``cosim check --quick``, ``make test``).
    """

    name: str
    title: str
    run: Callable[[Context], list[Check]]
    needs: tuple[str, ...] = ()
    quick: bool = True
    notes: str = ""  # for the report: what is co-simulated, how the tolerances follow
