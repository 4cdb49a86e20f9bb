"""Time profiles of time-varying parameters (paper Eqs. 3, 8, 12).

A parameter p may vary with time.  The dynamics then carry p(t) through
θ*(t) and the term ∂D(q, t)/∂t = Σ_l θ̇*_l(t) D_l(q) of Eq. (8); a profile
therefore provides both the value p(t) and the rate ṗ(t).

Three kinds are supported:

``steps``
    piecewise constant: ``values[0]`` before ``times[0]``, ``values[k]`` on
    ``[times[k-1], times[k])``.  ṗ = 0 almost everywhere (a jump of a payload
    mass, Eqs. 73–75 in the teleoperation section).
``sine``
    p(t) = offset + amplitude·sin(omega·t + phase)  ("θ0 + A sin ωt").
``piecewise_linear``
    linear interpolation through (times[k], values[k]), constant outside.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

KINDS = ("steps", "sine", "piecewise_linear")


@dataclass(frozen=True)
class TimeProfile:
    """A time profile p(t); see the module docstring for the kinds."""

    kind: str
    times: tuple[float, ...] = ()
    values: tuple[float, ...] = ()
    offset: float = 0.0
    amplitude: float = 0.0
    omega: float = 0.0
    phase: float = 0.0

    def value(self, t: float) -> float:
        """p(t)."""
        if self.kind == "sine":
            return self.offset + self.amplitude * math.sin(self.omega * t + self.phase)
        if self.kind == "steps":
            k = sum(1 for tk in self.times if t >= tk)
            return self.values[k]
        return _interp(t, self.times, self.values)

    def rate(self, t: float) -> float:
        """ṗ(t) (zero between the jumps of a ``steps`` profile)."""
        if self.kind == "sine":
            return self.amplitude * self.omega * math.cos(self.omega * t + self.phase)
        if self.kind == "steps":
            return 0.0
        ts, vs = self.times, self.values
        if t < ts[0] or t >= ts[-1]:
            return 0.0
        for k in range(len(ts) - 1):
            if ts[k] <= t < ts[k + 1]:
                return (vs[k + 1] - vs[k]) / (ts[k + 1] - ts[k])
        return 0.0

    def bounds(self) -> tuple[float, float]:
        """Smallest and largest value the profile takes."""
        if self.kind == "sine":
            a = abs(self.amplitude)
            return self.offset - a, self.offset + a
        return min(self.values), max(self.values)

    def as_dict(self) -> dict[str, object]:
        """Plain mapping, for manifests and JSON output."""
        if self.kind == "sine":
            return {
                "kind": "sine",
                "offset": self.offset,
                "amplitude": self.amplitude,
                "omega": self.omega,
                "phase": self.phase,
            }
        return {"kind": self.kind, "times": list(self.times), "values": list(self.values)}


def _interp(t: float, ts: tuple[float, ...], vs: tuple[float, ...]) -> float:
    if t <= ts[0]:
        return vs[0]
    if t >= ts[-1]:
        return vs[-1]
    for k in range(len(ts) - 1):
        if ts[k] <= t < ts[k + 1]:
            w = (t - ts[k]) / (ts[k + 1] - ts[k])
            return vs[k] + w * (vs[k + 1] - vs[k])
    return vs[-1]
