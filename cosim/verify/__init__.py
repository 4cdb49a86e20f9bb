"""Verification: the co-simulations judged by linear theory and the paper's claims (``cosim check``).

Each module holds a family of :class:`~.check.Group` s; a group co-simulates its systems and returns
:class:`~.check.Check` s — predicted (python-control, the modelgen model, closed forms, computed at
run time) against measured, with the tolerance and its reason.  :func:`run_checks` runs the groups,
:func:`~.report.write_check_report` writes them as Markdown with figures.
"""

from __future__ import annotations

import importlib
import pkgutil
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from .check import Check, Context, Group, at_least, at_most, close, relative

#: report order of the modules that hold groups (each defines ``GROUPS``); any other such module follows
ORDER = ("pd_joint", "two_port", "delay", "manipulator_claims", "teleop_claims")


def groups() -> list[Group]:
    """Every group of every module of this package that defines ``GROUPS``, in report order."""
    names = [m.name for m in pkgutil.iter_modules(__path__) if not m.ispkg]
    names.sort(key=lambda n: (ORDER.index(n) if n in ORDER else len(ORDER), n))
    out: list[Group] = []
    for name in names:
        out.extend(getattr(importlib.import_module(f"{__name__}.{name}"), "GROUPS", []))
    return out


class CheckSetupError(ValueError):
    """A check cannot run: an unknown name, or FMUs that were not built (one line, with the command)."""


@dataclass(frozen=True)
class GroupResult:
    group: Group
    checks: list[Check]
    seconds: float
    error: str = ""  # the group raised: its checks could not be computed (counts as a failure)

    @property
    def failed(self) -> int:
        """The failed checks, and 1 for a group that raised."""
        return sum(1 for c in self.checks if not c.passed) + (1 if self.error else 0)

    @property
    def passed(self) -> bool:
        return self.failed == 0


def select(only: Sequence[str] = (), quick: bool = False) -> list[Group]:
    """The groups named in ``only`` (a group name, or a prefix ``name.`` of it), else all (the quick ones with
    ``quick``)."""
    every = groups()
    if only:
        names = {g.name for g in every}
        unknown = [o for o in only if not any(g.name == o or g.name.startswith(o + ".") for g in every)]
        if unknown:
            raise CheckSetupError(f"--only: expected one of {', '.join(sorted(names))}, got {unknown[0]!r}")
        return [g for g in every if any(g.name == o or g.name.startswith(o + ".") for o in only)]
    return [g for g in every if g.quick or not quick]


def missing_fmus(ctx: Context, chosen: Sequence[Group]) -> list[str]:
    """The FMUs the chosen groups need that are not under ``ctx.fmus``."""
    return sorted({n for g in chosen for n in g.needs if not ctx.fmu(n).is_file()})


def run_checks(
    ctx: Context,
    only: Sequence[str] = (),
    progress: Callable[[GroupResult], None] | None = None,
) -> list[GroupResult]:
    """Run the selected groups (``ctx.quick``: the fast subset) and return their results."""
    chosen = select(only, ctx.quick)
    missing = missing_fmus(ctx, chosen)
    if missing:
        raise CheckSetupError(
            f"{ctx.fmus}: FMUs: expected {missing[0]}"
            + (f" and {len(missing) - 1} more" if len(missing) > 1 else "")
            + " (build them: make check-fmus; or modelgen generate-teleop --fmi 2 --out FMUS/teleop and"
            " modelgen generate ROBOT --out FMUS/<robot>)"
        )
    results = []
    for g in chosen:
        start = time.perf_counter()
        try:
            checks = g.run(ctx)
            error = ""
        except Exception as exc:  # a group that breaks is reported as failed; the others still run
            checks, error = [], f"{type(exc).__name__}: {exc}"
        result = GroupResult(g, checks, time.perf_counter() - start, error)
        results.append(result)
        if progress is not None:
            progress(result)
    return results


__all__ = [
    "Check",
    "CheckSetupError",
    "Context",
    "Group",
    "GroupResult",
    "at_least",
    "at_most",
    "close",
    "groups",
    "relative",
    "run_checks",
    "select",
]
