"""Property checks run on every derivation (``modelgen check``).

At seeded random states:

* D = Dᵀ and D positive definite (Cholesky);
* property (4): xᵀ(M − 2C)x = 0, i.e. M − 2C skew, with M = Σ_k ∂D/∂q_k q̇_k
  obtained by algorithmic differentiation of D(q) (independent of the
  derivation's own ∂D/∂q);
* the regressor identity D v̇ + C v + φ = Y θ with v ≠ q̇ (Eq. 8);
* forward and inverse dynamics are inverse to each other;
* with time-varying parameters: ∂D/∂t against a finite difference of D in t,
  and M − 2C skew with M = dD/dt − ∂D/∂t from finite differences along the
  motion (the M − 2C form of Eq. 4).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .numeric import NumericModel, numeric

if TYPE_CHECKING:
    from ..derivation import SymbolicModel


class ModelCheckError(RuntimeError):
    """A derived model failed one of the property checks (see :func:`require_passed`)."""


@dataclass(frozen=True)
class CheckResult:
    """One check: its name, the worst relative error seen, and the tolerance."""

    name: str
    worst: float
    tolerance: float
    detail: str = ""
    statement: str = ""  # what the summary prints instead of "worst … (tol …)", when that says it better

    @property
    def passed(self) -> bool:
        """True if the worst error is within tolerance."""
        return bool(np.isfinite(self.worst)) and self.worst <= self.tolerance

    def as_dict(self) -> dict[str, object]:
        """Plain mapping (JSON output)."""
        return {
            "name": self.name,
            "passed": self.passed,
            "worst": self.worst,
            "tolerance": self.tolerance,
            "detail": self.detail,
        }


def _rel(err: np.ndarray, ref: np.ndarray) -> float:
    return float(np.abs(err).max() / max(float(np.abs(ref).max()), 1e-12))


def run_checks(
    model: SymbolicModel, samples: int = 20, seed: int = 0, num: NumericModel | None = None
) -> list[CheckResult]:
    """Run the checks of the module docstring; return one result per check."""
    num = num or numeric(model)
    n = model.n
    rng = np.random.default_rng(seed)
    times = [0.0]
    varying = model.robot.time_varying
    if varying:
        horizon = max(
            [max(p.profile.times) if p.profile.times else 2 * np.pi / max(p.profile.omega, 1e-3) for p in varying]
        )
        times = list(rng.uniform(0.0, horizon * 1.1, samples))
        jumps = [tk for p in varying if p.profile.kind != "sine" for tk in p.profile.times]
        # finite differences must not straddle a jump or a kink of a profile
        times = [t + 1e-3 if any(abs(t - tk) < 1e-3 for tk in jumps) else t for t in times]
    sym = skew = ident = inv = 0.0
    ddt = skew_t = 0.0
    min_eig = np.inf
    for s in range(samples):
        t = times[s % len(times)]
        q, qd, v, vd = (rng.uniform(-np.pi, np.pi, n) for _ in range(4))
        D = num.D(q, t)
        sym = max(sym, _rel(D - D.T, D))
        try:
            np.linalg.cholesky(D)
            min_eig = min(min_eig, float(np.linalg.eigvalsh(D).min()))
        except np.linalg.LinAlgError:
            min_eig = -np.inf
        C = num.C(q, qd, t)
        N = num.Ddot(q, qd, t) - 2.0 * C
        skew = max(skew, _rel(N + N.T, np.abs(num.Ddot(q, qd, t)) + np.abs(C)))
        lhs = D @ vd + C @ v + num.phi(q, t)
        ident = max(ident, _rel(lhs - num.Y(q, qd, v, vd) @ num.theta_at(t), lhs))
        qdd = rng.uniform(-3, 3, n)
        tau = num.inverse_dynamics(q, qd, qdd, t)
        inv = max(inv, _rel(num.forward_dynamics(q, qd, tau, t) - qdd, qdd))
        if varying:
            h = 1e-6
            fd = (num.D(q, t + h) - num.D(q, t - h)) / (2 * h)
            ddt = max(ddt, float(np.abs(fd - num.dDdt(q, t)).max() / max(np.abs(D).max(), 1e-12)))
            total = (num.D(q + h * qd, t + h) - num.D(q - h * qd, t - h)) / (2 * h)
            M = total - num.dDdt(q, t)
            Nt = M - 2.0 * C
            skew_t = max(skew_t, float(np.abs(Nt + Nt.T).max() / max(np.abs(M).max() + np.abs(C).max(), 1e-12)))
    results = [
        CheckResult("D symmetric", sym, 1e-12),
        CheckResult(
            "D positive definite",
            0.0 if min_eig > 0 else np.inf,
            0.0,
            f"smallest eigenvalue {min_eig:.3e}",
            f"smallest eigenvalue of D {min_eig:.4g} {'>' if min_eig > 0 else '<='} 0 over {samples} random states",
        ),
        CheckResult("Ddot - 2C skew (Eq. 4)", skew, 1e-10),
        CheckResult("D vd + C v + phi = Y theta (Eq. 8)", ident, 1e-10),
        CheckResult("forward(inverse(qdd)) = qdd", inv, 1e-8),
    ]
    if varying:
        results += [
            CheckResult("dD/dt partial vs finite difference (Eq. 12)", ddt, 1e-6),
            CheckResult("M - 2C skew, M = dD/dt - dD/dt partial (Eq. 4)", skew_t, 1e-6),
        ]
    return results


def require_passed(results: list[CheckResult], source: str) -> None:
    """Raise :class:`ModelCheckError` naming ``source`` and the first failed check, if any failed."""
    failed = [c for c in results if not c.passed]
    if failed:
        worst = failed[0]
        raise ModelCheckError(f"{source}: check '{worst.name}' failed: worst {worst.worst:.3e} > {worst.tolerance:.0e}")
