"""Reading numbers off co-simulated time series: the fundamental of a periodic steady state, decay and
growth rates of oscillations, integrals."""

from __future__ import annotations

import numpy as np


def whole_periods(t: np.ndarray, omega: float, periods: int) -> np.ndarray:
    """Mask of the samples in the last ``periods`` whole periods 2π/ω of ``t`` (both ends included)."""
    t = np.asarray(t, dtype=float)
    span = periods * 2.0 * np.pi / omega
    if span > t[-1] - t[0] + 1e-12:
        raise ValueError(f"{periods} periods of {2 * np.pi / omega:g} s do not fit in {t[-1] - t[0]:g} s")
    return t >= t[-1] - span - 1e-9


def fit_fundamental(t: np.ndarray, x: np.ndarray, omega: float, periods: int = 4) -> tuple[complex, float]:
    """(X, relative RMS residual): the phasor of x(t) ≈ Re(X e^{jωt}) + c by least squares over the last
    ``periods`` whole periods, and the RMS of what the fit leaves relative to |X| (transients, harmonics).

    With x = a cos ωt + b sin ωt + c, X = a − j b.  Over whole periods of a uniformly sampled signal
    the fit is the discrete Fourier coefficient at ω (harmonics and the mean do not leak into it).
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    mask = whole_periods(t, omega, periods)
    tt, xx = t[mask], x[mask]
    basis = np.column_stack([np.cos(omega * tt), np.sin(omega * tt), np.ones_like(tt)])
    coef, *_ = np.linalg.lstsq(basis, xx, rcond=None)
    rest = xx - basis @ coef
    return complex(coef[0], -coef[1]), float(np.sqrt(np.mean(rest**2)) / max(np.hypot(coef[0], coef[1]), 1e-300))


def fundamental(t: np.ndarray, x: np.ndarray, omega: float, periods: int = 4) -> complex:
    """The phasor X of :func:`fit_fundamental`."""
    return fit_fundamental(t, x, omega, periods)[0]


def residual_of_fit(t: np.ndarray, x: np.ndarray, omega: float, periods: int = 4) -> float:
    """The relative RMS residual of :func:`fit_fundamental`."""
    return fit_fundamental(t, x, omega, periods)[1]


def peaks(t: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(times, values) of the local maxima of |x| (refined by a parabola through three samples)."""
    t = np.asarray(t, dtype=float)
    a = np.abs(np.asarray(x, dtype=float))
    k = np.where((a[1:-1] > a[:-2]) & (a[1:-1] >= a[2:]))[0] + 1
    times, values = [], []
    for i in k:
        y0, y1, y2 = a[i - 1], a[i], a[i + 1]
        den = y0 - 2 * y1 + y2
        d = 0.5 * (y0 - y2) / den if den != 0 else 0.0
        times.append(t[i] + d * (t[1] - t[0]))
        values.append(y1 - 0.25 * (y0 - y2) * d)
    return np.array(times), np.array(values)


def envelope_rate(t: np.ndarray, x: np.ndarray, start: float = 0.0) -> tuple[float, float]:
    """(growth rate σ [1/s], angular frequency ω [rad/s]) of an oscillation x ≈ A e^{σt} cos(ωt + φ) after
    ``start``: σ from a line through log |x| at its peaks, ω from the spacing of the peaks of |x| (half periods)."""
    t = np.asarray(t, dtype=float)
    mask = t >= start
    times, values = peaks(t[mask], np.asarray(x, dtype=float)[mask])
    if len(times) < 4:
        raise ValueError("fewer than four peaks: not an oscillation over the window")
    sigma = float(np.polyfit(times, np.log(values), 1)[0])
    half = float(np.median(np.diff(times)))
    return sigma, float(np.pi / half)


def integral(t: np.ndarray, x: np.ndarray) -> float:
    """∫ x dt by the trapezoidal rule."""
    return float(np.trapezoid(np.asarray(x, dtype=float), np.asarray(t, dtype=float)))


def cumulative_integral(t: np.ndarray, x: np.ndarray) -> np.ndarray:
    """∫_0^t x dt at every sample (trapezoidal rule), starting at 0."""
    t, x = np.asarray(t, dtype=float), np.asarray(x, dtype=float)
    return np.concatenate([[0.0], np.cumsum(0.5 * (x[1:] + x[:-1]) * np.diff(t))])
