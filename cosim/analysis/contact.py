"""The stable macro step of a stiff contact: a slave body (Eq. 57) against an environment (Eq. 61) whose force the
master holds over each communication step.

A co-simulation couples the slave ``M_s x'' + B_s x' + K_s x = tau_s - F_e`` and the environment
``F_e = M_e a_s + B_e v_s + K_e x_s`` at the communication points: F_e is computed at t_k (with a_s solved
consistently, for a feedthrough slave) and held over [t_k, t_k + h], while the slave integrates its own dynamics
exactly over the step.  That sampled-data loop (:func:`cosim.analysis.delayed_teleop.sampled_body`, exact ZOH)
has the state map ``A(h)``; the contact is stable at step h iff the spectral radius ρ(A(h)) < 1.  For a massless
environment on a slave without its own damping and spring the map is the 2 × 2 matrix
``[[1 − a/2, h(1 − b/2)], [−a/h, 1 − b]]``, a = K_e h²/M_s, b = B_e h/M_s, stable iff
``h < min(2 B_e / K_e, 2 M_s / B_e)`` (Jury's test): a stiff wall needs a step below 2 B_e / K_e.

:func:`contact_steps` finds every slave–environment pair of a system (a connection ``environment.F_e ->
slave.F_e`` between a ``teleop_slave*`` and a ``teleop_environment*`` FMU), evaluates ρ at the system's step and
the largest stable step by bisection, for the worst case of a time-varying environment (the largest stiffness,
smallest damping and both extreme masses of its profile).  The pair is only part of the loop: the controller
and the master side may make the whole loop unstable at a smaller step, never stable at a larger one (the
contact mode is a mode of the whole loop when the controller's gains are small at the contact frequency), so the
step named is an upper bound.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..system import System, parameter_value
from .delayed_teleop import close_sampled_loop, sampled_body, sampled_static

_CONNECTIONS = (
    ("slave.x_s", "environment.x_s"),
    ("slave.v_s", "environment.v_s"),
    ("slave.a_s", "environment.a_s"),
    ("environment.F_e", "slave.F_e"),
)


def contact_radius(
    M_s: float, B_s: float, K_s: float, K_e: float, B_e: float, M_e: float, h: float, feedthrough: bool = True
) -> float:
    """ρ(A(h)) of the sampled slave–environment loop (module docstring); < 1: stable at step ``h``."""
    blocks = {
        "slave": sampled_body(M_s, B_s, K_s, h, {"tau_s": 1.0, "F_e": -1.0}, ("x_s", "v_s", "a_s"), feedthrough),
        "environment": sampled_static(("x_s", "v_s", "a_s"), ("F_e",), [[K_e, B_e, M_e]]),
    }
    loop = close_sampled_loop(blocks, _CONNECTIONS)
    return float(np.max(np.abs(np.linalg.eigvals(loop.A))))


def stable_contact_step(
    M_s: float, B_s: float, K_s: float, K_e: float, B_e: float, M_e: float, feedthrough: bool = True
) -> float:
    """The largest step h with ρ(A(h)) < 1 (relative accuracy 1e-6; ``inf`` if stable up to 1 s), searched down
    from 1 s: halved until stable, then bisected."""
    hi = 1.0
    if contact_radius(M_s, B_s, K_s, K_e, B_e, M_e, hi, feedthrough) < 1.0:
        return float("inf")
    lo = hi / 2
    while contact_radius(M_s, B_s, K_s, K_e, B_e, M_e, lo, feedthrough) >= 1.0:
        hi, lo = lo, lo / 2
        if lo < 1e-12:
            return 0.0
    while hi - lo > 1e-6 * lo:
        mid = 0.5 * (lo + hi)
        if contact_radius(M_s, B_s, K_s, K_e, B_e, M_e, mid, feedthrough) < 1.0:
            lo = mid
        else:
            hi = mid
    return lo


@dataclass(frozen=True)
class ContactStep:
    """One slave–environment pair of a system and its stable step (module docstring)."""

    slave: str
    environment: str
    stiffness: float  # K_e, N/m (the worst case of a time-varying environment)
    damping: float  # B_e, N.s/m
    mass: float  # M_e, kg
    slave_mass: float  # M_s, kg
    step: float  # the system's macro step h, s
    radius: float  # ρ(A(h))
    stable_step: float  # the largest stable step, s

    @property
    def stable(self) -> bool:
        return self.radius < 1.0

    def describe(self) -> str:
        """One sentence for an error message."""
        verdict = "unstable" if not self.stable else "stable"
        return (
            f"the {self.slave}-{self.environment} contact (K_e = {self.stiffness:g} N/m, B_e = {self.damping:g} "
            f"N.s/m, M_e = {self.mass:g} kg on M_s = {self.slave_mass:g} kg) is {verdict} at the step "
            f"{self.step:g} s (spectral radius {self.radius:.6g} of the held contact force): it needs a step "
            f"below {self.stable_step:.3g} s (cosim.analysis.contact; the whole loop may need a smaller one)"
        )


def _environment_cases(system: System, name: str) -> list[tuple[float, float, float]]:
    """(K_e, B_e, M_e) cases covering an environment FMU's profile: constant, smooth (Eq. 62: the extremes of
    K0 ± K1, B0 ± B1, M0 ± M1) or jumping (each piece)."""
    kind = Path(system.components[name].fmu).stem
    v = lambda k: parameter_value(system, name, k)  # noqa: E731
    if kind.startswith("teleop_environment_constant"):
        return [(v("K0"), v("B0"), v("M0"))]
    if kind == "teleop_environment_smooth":
        K = v("K0") + abs(v("K1"))
        B = v("B0") - abs(v("B1"))
        return [(K, B, v("M0") + abs(v("M1"))), (K, B, v("M0") - abs(v("M1")))]
    if kind == "teleop_environment_jumping":
        out, k = [], 1
        while True:
            try:
                out.append((v(f"K_k[{k}]"), v(f"B_k[{k}]"), v("M0")))
            except KeyError:
                return out
            k += 1
    return []


def contact_steps(system: System) -> list[ContactStep]:
    """Every slave–environment pair of ``system`` with ρ at its step and the largest stable step (the worst case
    over a time-varying environment's profile)."""
    out = []
    for c in system.connections:
        if c.src_var != "F_e" or c.dst_var != "F_e":
            continue
        slave, env = system.components.get(c.dst), system.components.get(c.src)
        if slave is None or env is None:
            continue
        skind, ekind = Path(slave.fmu).stem, Path(env.fmu).stem
        if not (skind.startswith("teleop_slave") and ekind.startswith("teleop_environment")):
            continue
        try:
            M_s, B_s, K_s = (parameter_value(system, c.dst, k) for k in ("M_s", "B_s", "K_s"))
            cases = _environment_cases(system, c.src)
        except (KeyError, OSError, ValueError, TypeError):
            continue
        ft = skind.endswith("_ft")
        worst = None
        for K, B, M in cases:
            step = stable_contact_step(M_s, B_s, K_s, K, B, M, ft)
            if worst is None or step < worst[0]:
                worst = (step, K, B, M)
        if worst is None:
            continue
        step, K, B, M = worst
        radius = contact_radius(M_s, B_s, K_s, K, B, M, system.step, ft)
        out.append(ContactStep(c.dst, c.src, K, B, M, M_s, system.step, radius, step))
    return out


def contact_advice(system: System) -> str:
    """The sentences of :meth:`ContactStep.describe` for the pairs unstable at the system's step ('' if none)."""
    try:
        return "; ".join(p.describe() for p in contact_steps(system) if not p.stable)
    except Exception:  # advice only: never hides the error it is added to
        return ""
