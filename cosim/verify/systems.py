"""Systems of the checks, written as in a system file but built in memory (FMUs relative to the FMU folder)."""

from __future__ import annotations

import math

from ..master import Result, run
from ..system import System, parse_system
from .check import Context


def build(
    ctx: Context,
    name: str,
    components: dict[str, dict],
    connections: list[list[str]],
    step: float,
    stop_time: float,
    **options: object,
) -> System:
    """A :class:`System` as ``cosim run`` would read it from YAML; ``components[c]["fmu"]`` is relative to
    ``ctx.fmus`` (e.g. ``teleop/fmi2/teleop_master.fmu``); ``options``: loop_iterations, record, algorithm, …

    A check's stop time is often computed (five periods of a mode): it is rounded to the nearest communication
    point, as a system file must give it (:func:`cosim.system.whole_steps`)."""
    stop_time = max(round(stop_time / step), 1) * step
    doc = {"name": name, "step": step, "stop_time": stop_time, "components": components, "connections": connections}
    doc.update(options)
    return parse_system(doc, f"<check {name}>", ctx.fmus)


def simulate(ctx: Context, *args: object, **kwargs: object) -> Result:
    """:func:`build` then :func:`cosim.run`, without the master's divergence stop: some checks run unstable loops
    on purpose and measure their growth against the predicted rate (a non-finite value still stops the run)."""
    return run(build(ctx, *args, **kwargs), divergence_limit=math.inf)
