"""Transparency metrics of the paper's Definitions 2–5 on co-simulation results.

With F_h, F_e the operator and environment forces and v_m, v_s the master and
slave velocities:

* force error F_h − F_e and velocity error v_s − v_m (Definition 2: both zero
  means weak transparency, Eq. 64);
* asymptotic weak transparency (Definition 3, Eq. 65): the velocity error's
  trend — its largest magnitude over the last window against the first;
* the windowed mean square of Eq. (67): (1/(t2 − t1)) ∫_{t1}^{t2} (v_s − v_m)² dt
  (trapezoidal rule) over consecutive windows, whose bound γ1/(t2 − t1) + γ2
  defines approximate weak transparency in the mean (Definition 5);
* the Lyapunov value where a controller exports one (``V``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def windowed_mean_square(t: np.ndarray, x: np.ndarray, window: float) -> tuple[np.ndarray, np.ndarray]:
    """(window start times, (1/Δ)∫ x² dt over each window of length ``window``) — Eq. (67)."""
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if window <= 0 or t.size < 2:
        raise ValueError("need a positive window and at least two samples")
    starts = np.arange(t[0], t[-1] - window + 1e-12, window)
    values = []
    for a in starts:
        mask = (t >= a - 1e-12) & (t <= a + window + 1e-12)
        values.append(np.trapezoid(x[mask] ** 2, t[mask]) / window)
    return starts, np.array(values)


@dataclass(frozen=True)
class Transparency:
    """Summary of Definitions 2–5 for one run."""

    max_force_error: float
    max_velocity_error_first: float
    max_velocity_error_last: float
    mean_square_velocity_error: np.ndarray  # per window, Eq. (67)
    window_starts: np.ndarray

    @property
    def velocity_error_ratio(self) -> float:
        """last-window / first-window largest |v_s − v_m| (→ 0 under Definition 3)."""
        return self.max_velocity_error_last / max(self.max_velocity_error_first, 1e-300)


def transparency(
    t: np.ndarray, F_h: np.ndarray, F_e: np.ndarray, v_m: np.ndarray, v_s: np.ndarray, window: float = 1.0
) -> Transparency:
    """The metrics of the module docstring from time series."""
    t = np.asarray(t, dtype=float)
    dF = np.abs(np.asarray(F_h) - np.asarray(F_e))
    dv = np.asarray(v_s, dtype=float) - np.asarray(v_m, dtype=float)
    first = np.abs(dv[t < t[0] + window]).max()
    last = np.abs(dv[t > t[-1] - window]).max()
    starts, ms = windowed_mean_square(t, dv, window)
    return Transparency(float(dF.max()), float(first), float(last), ms, starts)
