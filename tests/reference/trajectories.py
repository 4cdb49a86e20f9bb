"""Joint-space path interpolation (the paper's "Path Interpolation", Fig. 4;
Spong and Vidyasagar, ch. 5).

Every generator returns ``(q_d, qd_d, qdd_d)`` — desired position, velocity
and acceleration — as 1-D numpy arrays with one entry per joint, at a single
time ``t`` (a float). Boundary data are vectorised over joints: pass arrays
(or scalars, which give one joint). Point-to-point profiles run on
[t0, t0 + T] (t0 = 0 by default) and hold the end point outside it: before t0
they return (q0, 0, 0), after t0 + T they return (q1, 0, 0).

At the breakpoints of the piecewise profiles (LSPB, via points) the position
and velocity are continuous and the acceleration jumps; there the value of
the blend (parabolic) piece is returned.
"""

from __future__ import annotations

import numpy as np

ArrayLike = np.ndarray | float | list[float] | tuple[float, ...]
Triple = tuple[np.ndarray, np.ndarray, np.ndarray]

__all__ = ["cubic", "lspb", "quintic", "sinusoid", "via_points"]


def _vec(x: ArrayLike) -> np.ndarray:
    return np.atleast_1d(np.asarray(x, dtype=float)).reshape(-1)


def _check_T(T: float) -> None:
    if not (np.isfinite(T) and T > 0):
        raise ValueError(f"duration T must be a finite number > 0, got {T}")


def _local_time(q0: np.ndarray, q1: np.ndarray, t: float, t0: float, T: float) -> tuple[float, Triple | None]:
    """τ = t − t0 clipped to [0, T], and the held end point outside [t0, t0 + T].

    The end is tested as ``t > t0 + T`` (not τ > T) so that t = t0 + T evaluates
    the profile at τ = T even when t − t0 rounds to slightly more than T.
    """
    zero = np.zeros_like(q0)
    if t < t0:
        return 0.0, (q0.copy(), zero, zero.copy())
    if t > t0 + T:
        return T, (q1.copy(), zero, zero.copy())
    return min(t - t0, T), None


def _poly(coeffs: list[np.ndarray], tau: float) -> Triple:
    """Value, first and second derivative of Σ a_k τ^k (coefficients per joint)."""
    q = np.zeros_like(coeffs[0])
    qd = np.zeros_like(coeffs[0])
    qdd = np.zeros_like(coeffs[0])
    for k, a in enumerate(coeffs):
        q = q + a * tau**k
        if k >= 1:
            qd = qd + k * a * tau ** (k - 1)
        if k >= 2:
            qdd = qdd + k * (k - 1) * a * tau ** (k - 2)
    return q, qd, qdd


def cubic(
    q0: ArrayLike, q1: ArrayLike, T: float, t: float, v0: ArrayLike = 0.0, v1: ArrayLike = 0.0, t0: float = 0.0
) -> Triple:
    """Cubic point-to-point polynomial from (q0, v0) at t0 to (q1, v1) at t0 + T.

    q(τ) = a0 + a1 τ + a2 τ² + a3 τ³, τ = t − t0, with
    a0 = q0, a1 = v0, a2 = (3Δ − (2 v0 + v1) T)/T², a3 = (−2Δ + (v0 + v1) T)/T³,
    Δ = q1 − q0. The acceleration jumps at the ends unless it is zero there.
    """
    _check_T(T)
    q0, q1 = np.broadcast_arrays(_vec(q0), _vec(q1))
    v0, v1 = np.broadcast_to(_vec(v0), q0.shape), np.broadcast_to(_vec(v1), q0.shape)
    tau, held = _local_time(q0, q1, t, t0, T)
    if held is not None:
        return held
    d = q1 - q0
    coeffs = [q0, v0, (3.0 * d - (2.0 * v0 + v1) * T) / T**2, (-2.0 * d + (v0 + v1) * T) / T**3]
    return _poly(coeffs, tau)


def quintic(
    q0: ArrayLike,
    q1: ArrayLike,
    T: float,
    t: float,
    v0: ArrayLike = 0.0,
    v1: ArrayLike = 0.0,
    a0: ArrayLike = 0.0,
    a1: ArrayLike = 0.0,
    t0: float = 0.0,
) -> Triple:
    """Quintic point-to-point polynomial with position, velocity and acceleration
    boundary conditions (q0, v0, a0) at t0 and (q1, v1, a1) at t0 + T:

    q(τ) = Σ_{k=0..5} c_k τ^k, τ = t − t0, Δ = q1 − q0,
    c0 = q0, c1 = v0, c2 = a0/2,
    c3 = (20Δ − (8 v1 + 12 v0) T − (3 a0 − a1) T²)/(2T³),
    c4 = (−30Δ + (14 v1 + 16 v0) T + (3 a0 − 2 a1) T²)/(2T⁴),
    c5 = (12Δ − 6 (v1 + v0) T + (a1 − a0) T²)/(2T⁵).
    """
    _check_T(T)
    q0, q1 = np.broadcast_arrays(_vec(q0), _vec(q1))
    v0, v1, a0, a1 = (np.broadcast_to(_vec(x), q0.shape) for x in (v0, v1, a0, a1))
    tau, held = _local_time(q0, q1, t, t0, T)
    if held is not None:
        return held
    d = q1 - q0
    coeffs = [
        q0,
        v0,
        0.5 * a0,
        (20.0 * d - (8.0 * v1 + 12.0 * v0) * T - (3.0 * a0 - a1) * T**2) / (2.0 * T**3),
        (-30.0 * d + (14.0 * v1 + 16.0 * v0) * T + (3.0 * a0 - 2.0 * a1) * T**2) / (2.0 * T**4),
        (12.0 * d - 6.0 * (v1 + v0) * T + (a1 - a0) * T**2) / (2.0 * T**5),
    ]
    return _poly(coeffs, tau)


def lspb(q0: ArrayLike, q1: ArrayLike, T: float, t: float, V: ArrayLike, t0: float = 0.0) -> Triple:
    """Linear segment with parabolic blends (trapezoidal velocity), at rest at both ends.

    ``V`` > 0 is the cruise speed per joint (a magnitude; the direction is that of
    Δ = q1 − q0). It must satisfy |Δ|/T < V ≤ 2|Δ|/T (V = 2|Δ|/T is the
    bang-bang limit with no linear segment); joints with Δ = 0 stay at rest and
    ignore V. Blend time t_b = (V T − |Δ|)/V, acceleration α = V/t_b, τ = t − t0:

    q = q0 + σ α τ²/2                    for 0 ≤ τ ≤ t_b,
    q = (q0 + q1 − σ V T)/2 + σ V τ      for t_b < τ < T − t_b,
    q = q1 − σ α (T − τ)²/2              for T − t_b ≤ τ ≤ T,    σ = sign(Δ).
    """
    _check_T(T)
    q0, q1 = np.broadcast_arrays(_vec(q0), _vec(q1))
    V = np.broadcast_to(_vec(V), q0.shape).astype(float)
    d = q1 - q0
    sgn = np.sign(d)
    dist = np.abs(d)
    moving = dist > 0
    if np.any(~np.isfinite(V[moving])) or np.any(V[moving] <= dist[moving] / T):
        raise ValueError(f"LSPB speed V must exceed |q1 - q0|/T = {dist / T}, got {V}")
    if np.any(V[moving] > 2.0 * dist[moving] / T * (1.0 + 1e-12)):
        raise ValueError(f"LSPB speed V must be at most 2|q1 - q0|/T = {2.0 * dist / T}, got {V}")
    tau, held = _local_time(q0, q1, t, t0, T)
    if held is not None:
        return held
    Vs = np.where(moving, V, 1.0)  # placeholder speed for joints at rest (their σ = 0)
    tb = np.minimum((Vs * T - dist) / Vs, 0.5 * T)
    tb = np.where(moving, tb, 0.5 * T)
    alpha = np.where(moving, Vs / tb, 0.0)
    Vm = np.where(moving, Vs, 0.0)
    q = np.empty_like(q0)
    qd = np.empty_like(q0)
    qdd = np.empty_like(q0)
    first = tau <= tb
    last = tau >= T - tb
    mid = ~(first | last)
    q[first] = q0[first] + sgn[first] * alpha[first] * tau**2 / 2.0
    qd[first] = sgn[first] * alpha[first] * tau
    qdd[first] = sgn[first] * alpha[first]
    q[mid] = (q0[mid] + q1[mid] - sgn[mid] * Vm[mid] * T) / 2.0 + sgn[mid] * Vm[mid] * tau
    qd[mid] = sgn[mid] * Vm[mid]
    qdd[mid] = 0.0
    lt = last & ~first
    r = T - tau
    q[lt] = q1[lt] - sgn[lt] * alpha[lt] * r**2 / 2.0
    qd[lt] = sgn[lt] * alpha[lt] * r
    qdd[lt] = -sgn[lt] * alpha[lt]
    return q, qd, qdd


def via_points(times: ArrayLike, points: ArrayLike, t: float, blend_time: ArrayLike) -> Triple:
    """Linear segments with parabolic blends through via points (Fig. 4).

    ``times`` (N+1,) strictly increasing, ``points`` (N+1, n) (or (N+1,) for one
    joint), ``blend_time`` > 0, a scalar or one value t_b,j per point.

    Construction (Craig's scheme with a prescribed blend time): the path starts at
    rest at points[0] at times[0] and ends at rest at points[N] at times[N]. The
    straight segments join the anchors (τ_j, p_j) with τ_0 = t_0 + t_b,0/2,
    τ_N = t_N − t_b,N/2 and τ_j = t_j for the interior via points, at velocities
    V_j = (p_{j+1} − p_j)/(τ_{j+1} − τ_j) (V_{−1} = V_N = 0: at rest before and
    after). Each corner is replaced by a constant-acceleration blend on
    [τ_j − t_b,j/2, τ_j + t_b,j/2] with acceleration (V_j − V_{j−1})/t_b,j, which
    matches position and velocity of both segments at its ends. The end blends
    therefore occupy [t_0, t_0 + t_b,0] and [t_N − t_b,N, t_N]; interior via
    points are passed at a distance |V_j − V_{j−1}| t_b,j/8 (not through), as
    usual for blended paths. The blends must not overlap:
    τ_{j+1} − τ_j ≥ (t_b,j + t_b,j+1)/2.
    """
    tk = _vec(times)
    P = np.asarray(points, dtype=float)
    if P.ndim == 1:
        P = P.reshape(-1, 1)
    if P.ndim != 2 or P.shape[0] != tk.size or tk.size < 2:
        raise ValueError(f"points must have shape ({tk.size}, n) with at least 2 points, got {np.shape(points)}")
    if np.any(np.diff(tk) <= 0):
        raise ValueError(f"times must be strictly increasing, got {tk}")
    tb = np.broadcast_to(_vec(blend_time), tk.shape).astype(float)
    if np.any(~np.isfinite(tb)) or np.any(tb <= 0):
        raise ValueError(f"blend_time must be > 0, got {blend_time}")
    anchors = tk.copy()
    anchors[0] = tk[0] + tb[0] / 2.0
    anchors[-1] = tk[-1] - tb[-1] / 2.0
    gaps = np.diff(anchors)
    need = (tb[:-1] + tb[1:]) / 2.0
    if np.any(gaps < need * (1.0 - 1e-12)):
        raise ValueError(f"blends overlap: anchor gaps {gaps} must be >= {need}; shorten blend_time")
    n = P.shape[1]
    zero = np.zeros((1, n))
    V = np.vstack([zero, np.diff(P, axis=0) / gaps[:, None], zero])  # V[j] = velocity *before* anchor j
    if t <= tk[0]:
        return P[0].copy(), np.zeros(n), np.zeros(n)
    if t >= tk[-1]:
        return P[-1].copy(), np.zeros(n), np.zeros(n)
    for j in range(tk.size):
        start, end = anchors[j] - tb[j] / 2.0, anchors[j] + tb[j] / 2.0
        if start <= t <= end:
            v_in, v_out = V[j], V[j + 1]
            a = (v_out - v_in) / tb[j]
            dt = t - start
            q = P[j] + v_in * (t - anchors[j]) + 0.5 * a * dt**2
            return q, v_in + a * dt, a
    j = int(np.searchsorted(anchors, t, side="right")) - 1  # anchors[j] < t < anchors[j + 1]
    v = V[j + 1]
    return P[j] + v * (t - anchors[j]), v.copy(), np.zeros(n)


def sinusoid(amplitude: ArrayLike, omega: ArrayLike, phase: ArrayLike, offset: ArrayLike, t: float) -> Triple:
    """q_d = offset + A sin(ω t + φ), q̇_d = A ω cos(ω t + φ), q̈_d = −A ω² sin(ω t + φ), per joint."""
    A, w, ph, c = np.broadcast_arrays(_vec(amplitude), _vec(omega), _vec(phase), _vec(offset))
    arg = w * t + ph
    return c + A * np.sin(arg), A * w * np.cos(arg), -A * w**2 * np.sin(arg)
