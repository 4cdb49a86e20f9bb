"""Teleoperators with communication delay: the four-channel two-port with delayed channels, and the sampled-data
model of a co-simulated (linear) teleoperator.

Continuous time (impedances on velocities, as in :mod:`.linear`; ``E = e^{-sT}`` the one-way delay):

* :func:`delayed_hybrid_response`: the hybrid matrix of Eq. (68) (ERRATA) with every channel ``C_1 … C_4`` delayed,
  ``C_i -> C_i E`` (Lawrence's architecture with the channels carried over the network), at ``s = j w``;
* :func:`delayed_transmitted_impedance`, :func:`transparency_error`: ``Z_t`` from it and ``|Z_t - Z_e| / |Z_e|``
  (Definition 1, Eq. 63: zero for the transparent design at ``T = 0``);
* :func:`delayed_four_channel_loop`: the characteristic equation of the four-channel teleoperator between the
  operator (Eq. 60) and the environment (Eq. 61), ``1 + L(s) e^{-2sT} = 0``, for
  :func:`~.linear.delay_margin` and :func:`~.linear.delayed_characteristic_roots`.

Sampled data (the co-simulation itself): a co-simulation master sets every input at the communication points
``t_k = k h`` (Gauss-Seidel: consistent with the outputs at ``t_k``, algebraic loops solved) and each FMU then
integrates over ``[t_k, t_k + h]`` with its inputs held (zero-order hold); a delay channel outputs at ``t_k`` the
sample taken ``N`` steps earlier.  For linear components this is a linear discrete-time system
``z_{k+1} = A z_k + B w_k``, exactly: :class:`SampledBlock` (one FMU), :func:`sampled_body` (Eqs. 56-57 with the
exact ZOH step), :func:`sampled_static` (operator, environment, control laws), :func:`sampled_delay_line` (the
channel), :func:`close_sampled_loop` (the connections), :func:`sampled_roots` (its eigenvalues ``λ`` as
``s = ln(λ) / h``, comparable with the continuous roots) and :func:`sampled_frequency_response` (its steady state
under a sampled sinusoid).  The sampled roots tend to the continuous ones as ``h -> 0`` (first order: the hold).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .linear import TF, _as_tf, _evalfr, _simplify

__all__ = [
    "SampledBlock",
    "SampledLoop",
    "close_sampled_loop",
    "delayed_four_channel_loop",
    "delayed_hybrid_response",
    "delayed_transmitted_impedance",
    "realised_delay_steps",
    "sampled_body",
    "sampled_delay_line",
    "sampled_frequency_response",
    "sampled_root_near",
    "sampled_roots",
    "sampled_static",
    "transparency_error",
]


# ---------------------------------------------------------------------------------------------------------------
# the four-channel teleoperator with delayed channels (continuous time)


def delayed_hybrid_response(
    Zm: TF | float,
    Zs: TF | float,
    Cm: TF | float,
    Cs: TF | float,
    C1: TF | float,
    C2: TF | float,
    C3: TF | float,
    C4: TF | float,
    T: float,
    omega: float,
) -> np.ndarray:
    """``H(j w)`` of ``[F_h, v_m]^T = H [v_s, -F_e]^T`` with the four channels delayed by ``T`` (one way).

    Master side (56), (58): ``Zm v_m = tau_m + F_h``, ``tau_m = -Cm v_m - C4 E v_s - C2 E F_e``; slave side (57),
    (59, ERRATA sign): ``Zs v_s = tau_s - F_e``, ``tau_s = -Cs v_s + C1 E v_m + C3 E F_h``, ``E = e^{-sT}``.  The
    master equation gives ``F_h = (Zm + Cm) v_m + C4 E v_s - C2 E (-F_e)``; into the slave equation::

        (C1 + C3 (Zm + Cm)) E v_m = (Zs + Cs - C3 C4 E^2) v_s - (1 - C3 C2 E^2)(-F_e)

    so with ``D = ((C1 + C3 (Zm + Cm)) E)^-1`` (Eq. 68 with ``C_i -> C_i E``; ``T = 0`` is the ERRATA's H)::

        H21 = D (Zs + Cs - C3 C4 E^2)      H22 = -D (1 - C3 C2 E^2)
        H11 = (Zm + Cm) H21 + C4 E         H12 = (Zm + Cm) H22 - C2 E

    Returned as the complex 2×2 array ``[[H11, H12], [H21, H22]]`` at ``s = j omega`` (rad/s).
    """
    s = 1j * float(omega)
    E = complex(np.exp(-s * float(T)))
    zm, zs, cm, cs, c1, c2, c3, c4 = (_evalfr(G, s) for G in (Zm, Zs, Cm, Cs, C1, C2, C3, C4))
    D = 1.0 / ((c1 + c3 * (zm + cm)) * E)
    h21 = D * (zs + cs - c3 * c4 * E * E)
    h22 = -D * (1.0 - c3 * c2 * E * E)
    return np.array([[(zm + cm) * h21 + c4 * E, (zm + cm) * h22 - c2 * E], [h21, h22]])


def delayed_transmitted_impedance(H: np.ndarray, Ze: TF | float, omega: float) -> complex:
    """``Z_t = (H11 - H12 Ze) / (H21 - H22 Ze)`` at ``s = j omega`` (ERRATA), ``H`` from
    :func:`delayed_hybrid_response` at the same frequency."""
    ze = _evalfr(Ze, 1j * float(omega))
    return complex((H[0, 0] - H[0, 1] * ze) / (H[1, 0] - H[1, 1] * ze))


def transparency_error(Zt: complex, Ze: TF | float, omega: float) -> float:
    """``|Z_t - Z_e| / |Z_e|`` at ``s = j omega``: zero for a transparent teleoperator (Eq. 63)."""
    ze = _evalfr(Ze, 1j * float(omega))
    return float(abs(Zt - ze) / abs(ze))


def delayed_four_channel_loop(
    Zm: TF | float,
    Zs: TF | float,
    Zh: TF | float,
    Ze: TF | float,
    Cm: TF | float,
    Cs: TF | float,
    C1: TF | float,
    C2: TF | float,
    C3: TF | float,
    C4: TF | float,
) -> TF:
    """The loop ``L`` of the four-channel teleoperator with delayed channels: characteristic ``1 + L e^{-2sT} = 0``.

    With the operator ``F_h = F_h* - Zh v_m`` (60) and the environment ``F_e = Ze v_s`` (61) in the equations of
    :func:`delayed_hybrid_response`::

        (Zm + Cm + Zh) v_m + E (C4 + C2 Ze) v_s = F_h*
        -E (C1 - C3 Zh) v_m + (Zs + Cs + Ze) v_s = C3 E F_h*

    whose determinant is ``(Zm + Cm + Zh)(Zs + Cs + Ze) + E^2 (C4 + C2 Ze)(C1 - C3 Zh)``: a negative-feedback loop
    over the round trip ``2T``, ``L = (C4 + C2 Ze)(C1 - C3 Zh) / ((Zm + Cm + Zh)(Zs + Cs + Ze))``, returned with
    common factors cancelled (the factors ``s`` of the impedances ``K/s`` are no roots of the determinant).
    """
    Zm, Zs, Zh, Ze, Cm, Cs, C1, C2, C3, C4 = (_as_tf(x) for x in (Zm, Zs, Zh, Ze, Cm, Cs, C1, C2, C3, C4))
    forward = _simplify(C4 + C2 * Ze) * _simplify(C1 - C3 * Zh)
    local = _simplify(Zm + Cm + Zh) * _simplify(Zs + Cs + Ze)
    return _simplify(forward / local)


# ---------------------------------------------------------------------------------------------------------------
# the sampled-data model of a co-simulation


def realised_delay_steps(T: float, h: float) -> int:
    """Steps ``N`` of the delay a channel realises at the communication step ``h``: the output at ``t_k`` is the
    newest sample ``s_j`` with ``s_j <= t_k - T`` (``channel_delay``: to 1e-9 s), so ``N = ceil(T / h)`` — a delay
    that is a multiple of ``h`` to within ``1e-6 h`` is that multiple."""
    if not (T >= 0 and h > 0):
        raise ValueError(f"expected T >= 0 and h > 0, got T = {T!r}, h = {h!r}")
    return max(math.ceil(T / h - 1e-6), 0)


@dataclass(frozen=True)
class SampledBlock:
    """One component at the communication points: ``z_{k+1} = A z_k + B u_k``, ``y_k = C z_k + D u_k``
    (``u_k`` held over ``[t_k, t_{k+1}]``).  ``inputs`` / ``outputs`` name the entries of ``u`` / ``y``."""

    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray

    def __post_init__(self) -> None:
        n, m, p = self.A.shape[0], len(self.inputs), len(self.outputs)
        if self.A.shape != (n, n) or self.B.shape != (n, m) or self.C.shape != (p, n) or self.D.shape != (p, m):
            raise ValueError(
                f"inconsistent shapes A {self.A.shape}, B {self.B.shape}, C {self.C.shape}, D {self.D.shape}"
            )


def sampled_static(inputs: Sequence[str], outputs: Sequence[str], D: Sequence[Sequence[float]]) -> SampledBlock:
    """A stateless component ``y = D u`` (operator (60), environment (61), the four-channel law (58-59))."""
    D = np.asarray(D, dtype=float).reshape(len(outputs), len(inputs))
    no_state = (np.zeros((0, 0)), np.zeros((0, len(inputs))), np.zeros((len(outputs), 0)))
    return SampledBlock(tuple(inputs), tuple(outputs), *no_state, D)


def sampled_body(
    M: float,
    B: float,
    K: float,
    h: float,
    forces: Mapping[str, float],
    outputs: tuple[str, str, str],
    feedthrough: bool = False,
) -> SampledBlock:
    """A body ``M x'' + B x' + K x = f``, ``f = sum_i c_i u_i`` (``forces``: input name -> c_i; the master of
    Eq. 56 has ``{tau_m: 1, F_h: 1}``, the slave of Eq. 57 ``{tau_s: 1, F_e: -1}``), stepped over ``h`` with ``f``
    held: the exact ZOH step ``[x, v]_{k+1} = Φ [x, v]_k + Γ f_k`` (the FMUs' RK4 sub-steps differ by
    O((h/τ)^5) per step, τ the body's time constants).  ``outputs`` names position, velocity, acceleration.

    The acceleration output: ``feedthrough=False`` (``teleop_master``), that of the end state under the force
    held over the last step, ``a_k = (f_{k-1} - B v_k - K x_k) / M`` (``f_{k-1}`` is a third state);
    ``feedthrough=True`` (``teleop_master_ft``), that of the current state under the current force.
    """
    names = tuple(forces)
    c = np.array([forces[n] for n in names], dtype=float)
    Ac = np.array([[0.0, 1.0], [-K / M, -B / M]])
    augmented = np.zeros((3, 3))
    augmented[:2, :2], augmented[1, 2] = Ac * h, h / M
    step = scipy.linalg.expm(augmented)
    Phi, Gamma = step[:2, :2], step[:2, 2:3]
    acceleration = np.array([-K / M, -B / M])
    if feedthrough:
        C = np.vstack([np.eye(2), acceleration])
        D = np.zeros((3, len(names)))
        D[2] = c / M
        return SampledBlock(names, outputs, Phi, Gamma @ c[None, :], C, D)
    A = np.zeros((3, 3))
    A[:2, :2] = Phi
    Bz = np.vstack([Gamma @ c[None, :], c[None, :]])
    C = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-K / M, -B / M, 1.0 / M]])
    return SampledBlock(names, outputs, A, Bz, C, np.zeros((3, len(names))))


def sampled_delay_line(inputs: Sequence[str], outputs: Sequence[str], steps: int) -> SampledBlock:
    """A channel that outputs at ``t_k`` the inputs of ``t_{k - steps}`` (``outputs[i]`` carries ``inputs[i]``):
    a shift register of ``steps`` samples per signal; ``steps = 0`` is the direct feedthrough ``y = u``."""
    m = len(inputs)
    if len(outputs) != m or steps < 0:
        raise ValueError("a delay line needs as many outputs as inputs and steps >= 0")
    if steps == 0:
        return sampled_static(inputs, outputs, np.eye(m))
    n = m * steps  # signal i occupies z[i*steps : (i+1)*steps], newest first
    A, B, C = np.zeros((n, n)), np.zeros((n, m)), np.zeros((m, n))
    for i in range(m):
        first = i * steps
        B[first, i] = 1.0
        for j in range(1, steps):
            A[first + j, first + j - 1] = 1.0
        C[i, first + steps - 1] = 1.0
    return SampledBlock(tuple(inputs), tuple(outputs), A, B, C, np.zeros((m, m)))


@dataclass(frozen=True)
class SampledLoop:
    """The connected components: ``z_{k+1} = A z_k + B w_k``, ``y_k = C z_k + D w_k``; ``outputs`` are
    ``"component.output"``, ``exogenous`` the unconnected inputs ``"component.input"`` (columns of B, D)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    outputs: tuple[str, ...]
    exogenous: tuple[str, ...]


def close_sampled_loop(blocks: Mapping[str, SampledBlock], connections: Sequence[Sequence[str]]) -> SampledLoop:
    """Connect ``blocks`` (component name -> block) by ``connections`` (``["comp.output", "comp.input"]``, as in a
    system file) at the communication points.

    With the stacked blocks ``z+ = A z + B u``, ``y = C z + D u`` and ``u = P y + G w`` (``w``: the inputs no
    connection feeds), every input is consistent at ``t_k`` (a Gauss-Seidel master with its algebraic loops
    solved): ``y = (I - D P)^{-1} (C z + D G w)``.
    """
    in_names = [f"{c}.{n}" for c, b in blocks.items() for n in b.inputs]
    out_names = [f"{c}.{n}" for c, b in blocks.items() for n in b.outputs]
    A = scipy.linalg.block_diag(*[b.A for b in blocks.values()])
    B = scipy.linalg.block_diag(*[b.B for b in blocks.values()])
    C = scipy.linalg.block_diag(*[b.C for b in blocks.values()])
    D = scipy.linalg.block_diag(*[b.D for b in blocks.values()])
    P = np.zeros((len(in_names), len(out_names)))
    for src, dst in connections:
        if src not in out_names or dst not in in_names:
            raise ValueError(f"connection {src} -> {dst}: expected a block output and a block input")
        P[in_names.index(dst), out_names.index(src)] = 1.0
    fed = P.any(axis=1)
    exogenous = tuple(n for n, f in zip(in_names, fed) if not f)
    G = np.zeros((len(in_names), len(exogenous)))
    for j, name in enumerate(exogenous):
        G[in_names.index(name), j] = 1.0
    solve = np.linalg.inv(np.eye(len(out_names)) - D @ P)  # singular: an algebraic loop without a solution
    Cy, Dy = solve @ C, solve @ D @ G
    return SampledLoop(A + B @ P @ Cy, B @ (P @ Dy + G), Cy, Dy, tuple(out_names), exogenous)


def sampled_roots(loop: SampledLoop, h: float) -> np.ndarray:
    """The eigenvalues ``λ`` of ``loop.A`` as ``s = ln(λ) / h`` (growth rate 1/s, angular frequency rad/s; zero
    eigenvalues — pure shifts of the delay lines — dropped), by decreasing real part (element 0: rightmost)."""
    lam = np.linalg.eigvals(loop.A)
    lam = lam[np.abs(lam) > 1e-12]
    s = np.log(lam.astype(complex)) / h
    return s[np.argsort(-s.real, kind="stable")]


def sampled_frequency_response(
    loop: SampledLoop, h: float, omega: float, exogenous: str, outputs: Sequence[str]
) -> np.ndarray:
    """Phasors of ``outputs`` in the steady state of the sampled loop driven by the sampled sinusoid
    ``w_k = Re(e^{j omega k h})`` at the input ``exogenous``: ``Y = C (e^{j omega h} I - A)^{-1} B + D`` (the
    co-simulated samples are then ``Re(Y e^{j omega t_k})``, what :func:`cosim.verify.signals.fundamental` fits)."""
    j = loop.exogenous.index(exogenous)
    z = np.exp(1j * omega * h)
    state = np.linalg.solve(z * np.eye(loop.A.shape[0]) - loop.A, loop.B[:, j])
    y = loop.C @ state + loop.D[:, j]
    return np.array([y[loop.outputs.index(name)] for name in outputs])


def sampled_root_near(loop: SampledLoop, h: float, s0: complex) -> complex:
    """The root ``s = ln(λ) / h`` of the sampled loop whose ``λ`` is nearest ``e^{s0 h}`` (shift-invert Arnoldi on
    the sparse ``loop.A``): the sampled counterpart of a continuous root ``s0``, for loops whose delay lines make
    the full eigenvalue problem large (``N`` = T/h samples per delayed signal)."""
    from scipy.sparse import csc_matrix
    from scipy.sparse.linalg import eigs

    target = complex(np.exp(s0 * h))
    lam = eigs(csc_matrix(loop.A.astype(complex)), k=1, sigma=target, return_eigenvectors=False)[0]
    return complex(np.log(lam) / h)
