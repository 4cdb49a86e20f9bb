"""The via points q_via_k[i] of the via-point trajectory FMU (trajectory_via; linear segments with parabolic
blends), every one off its default with a distinct value (and t_via, blend off theirs), against the textbook
closed form written here: Craig, Introduction to Robotics, §7.3 "linear function with parabolic blends" through
via points, with a prescribed blend duration t_b at every point (Spong and Vidyasagar, ch. 5, likewise).

Craig's formulas (points θ_1 … θ_K at times t_1 … t_K, t_djk = t_k − t_j; blend durations all t_b):
  interior segments   θ̇_jk = (θ_k − θ_j)/t_djk,
  first segment       θ̇_12 = (θ_2 − θ_1)/(t_d12 − t_b/2),      last   θ̇_(K−1)K = (θ_K − θ_(K−1))/(t_d(K−1)K − t_b/2),
  blend accelerations θ̈_k = (θ̇_kl − θ̇_jk)/t_b (θ̇ = 0 before the first and after the last point),
  linear durations    t_12 = t_d12 − t_b − t_b/2,  t_jk = t_djk − t_b (interior),  t_(K−1)K = t_d(K−1)K − t_b − t_b/2,
so the path is the sequence blend 1, linear 12, blend 2, …, blend K of those durations starting at t_1 (at rest at
θ_1 before t_1, at rest at θ_K after t_K); each piece has constant acceleration (θ̈_k in a blend, 0 on a linear
piece) and is integrated from the end of the previous one.  Textbook facts checked on the FMU as well: the path
ends at θ_K at t_K at rest, and passes an interior point θ_k at its via time at θ_k + θ̈_k t_b²/8.
"""

from __future__ import annotations

import shutil

import numpy as np
import pytest
from fmpy.model_description import read_model_description
from fmu_driver import FmuDriver

from modelgen.fmu.build import build_fmu
from modelgen.fmu.trajectory import trajectory_component

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")

N_JOINTS, N_VIA = 2, 5
BLEND = 0.31
T_VIA = np.array([0.13, 0.91, 1.77, 2.42, 3.35])
# rows: via points; columns: joints. Every value distinct and off the default (via point k: (k − 1) mod 2).
Q_VIA = np.array([[0.3, -0.45], [1.4, -0.1], [-0.6, 1.1], [0.55, 1.7], [0.25, -0.8]])
# The closed form is exact: only rounding. Measured max |FMU − closed form| over the 51 samples: q 2.2e-15 rad,
# q̇ 4.4e-15 rad/s, q̈ 3.6e-15 rad/s² (FMI 2 and 3); with one point at its default at worst 2.5e-15, 4.9e-15,
# 7.1e-15; tolerance 1e-13.
ATOL = 1e-13


def craig_pieces(t_via: np.ndarray, theta: np.ndarray, tb: float) -> list[tuple[float, float, float]]:
    """(start, duration, acceleration) of every piece of one joint's path, in order (see the docstring)."""
    K = len(t_via)
    td = np.diff(t_via)
    vel = np.empty(K - 1)  # θ̇ of the linear segment from point j to j + 1
    for j in range(K - 1):
        span = td[j] - (tb / 2 if j == 0 else 0.0) - (tb / 2 if j == K - 2 else 0.0)
        vel[j] = (theta[j + 1] - theta[j]) / span
    before = np.concatenate([[0.0], vel])  # velocity entering blend k
    after = np.concatenate([vel, [0.0]])  # velocity leaving blend k
    acc = (after - before) / tb
    pieces, t = [], t_via[0]
    for k in range(K):
        pieces.append((t, tb, acc[k]))
        t += tb
        if k < K - 1:
            linear = td[k] - tb - (tb / 2 if k == 0 else 0.0) - (tb / 2 if k == K - 2 else 0.0)
            assert linear >= 0.0, "blends overlap"
            pieces.append((t, linear, 0.0))
            t += linear
    assert abs(t - t_via[-1]) < 1e-12
    return pieces


def craig(t: float, t_via: np.ndarray, q_via: np.ndarray, tb: float) -> np.ndarray:
    """(3, n): q, q̇, q̈ at t of every joint."""
    out = np.zeros((3, q_via.shape[1]))
    for i in range(q_via.shape[1]):
        q, v, a = q_via[0, i], 0.0, 0.0
        for start, duration, acc in craig_pieces(t_via, q_via[:, i], tb):
            if t <= start:
                break
            tau = min(t, start + duration) - start
            q, v = q + v * tau + 0.5 * acc * tau**2, v + acc * tau
            a = acc if t < start + duration else 0.0
        out[:, i] = q, v, a
    return out


def sample_times() -> list[float]:
    """Before the start, inside every piece (near both ends and in the middle), at the interior via times (blend
    centres), and after the end."""
    times = [0.0, 0.07]
    for start, duration, _ in craig_pieces(T_VIA, Q_VIA[:, 0], BLEND):
        times += [start + f * duration for f in (0.03, 0.31, 0.5, 0.77, 0.98)]
    times += [*T_VIA[1:-1], T_VIA[-1] + 0.05, T_VIA[-1] + 0.6]
    return sorted(set(times))


def start_values(q_via: np.ndarray) -> dict[str, float]:
    values = {"blend": BLEND, **{f"t_via[{k + 1}]": x for k, x in enumerate(T_VIA)}}
    values.update({f"q_via_{k + 1}[{i + 1}]": q_via[k, i] for k in range(N_VIA) for i in range(N_JOINTS)})
    return values


def fmu_run(path, q_via: np.ndarray, times) -> tuple[np.ndarray, np.ndarray]:
    """Step to each time; the times reached and the outputs (k, 3, n)."""
    fmu = FmuDriver(path, start_values(q_via), name="trajectory")
    names = [f"{label}[{i + 1}]" for label in ("q_d", "qd_d", "qdd_d") for i in range(N_JOINTS)]
    reached, out = [], []
    for t in times:
        if t > fmu.t:
            fmu.step(t - fmu.t)
        reached.append(fmu.t)
        out.append(fmu.get(names).reshape(3, N_JOINTS))
    fmu.close()
    return np.array(reached), np.array(out)


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    out = tmp_path_factory.mktemp("via_points")
    comp = trajectory_component("via", N_JOINTS, via_points=N_VIA)
    return {v: build_fmu(comp, v, out / f"fmi{v}" / f"{comp.model_identifier}.fmu") for v in (2, 3)}


def test_the_via_points_are_parameters_set_off_their_defaults(fmus):
    md = read_model_description(str(fmus[2]))
    starts = {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter"}
    values = start_values(Q_VIA)
    assert set(values) == set(starts)
    for name, value in values.items():
        assert abs(value - starts[name]) > 0.05, name
    assert all(starts[f"q_via_{k + 1}[{i + 1}]"] == k % 2 for k in range(N_VIA) for i in range(N_JOINTS))
    assert len(set(Q_VIA.ravel())) == Q_VIA.size


@pytest.mark.parametrize("version", [2, 3])
def test_outputs_are_the_linear_segments_with_parabolic_blends(fmus, version):
    times = sample_times()
    reached, got = fmu_run(fmus[version], Q_VIA, times)
    want = np.array([craig(t, T_VIA, Q_VIA, BLEND) for t in reached])
    np.testing.assert_allclose(got, want, rtol=0.0, atol=ATOL)
    # samples inside blends (q̈ ≠ 0) and on linear pieces (q̈ = 0, q̇ ≠ 0) of both joints
    assert np.sum(np.abs(want[:, 2]) > 0.1) > 20 and np.sum((want[:, 2] == 0) & (np.abs(want[:, 1]) > 0.1)) > 20


@pytest.mark.parametrize("version", [2, 3])
def test_textbook_facts_on_the_fmu(fmus, version):
    """At rest at θ_1 up to t_1 and at θ_K from t_K on; interior points passed at θ_k + θ̈_k t_b²/8 with
    θ̈_k = (θ̇_out − θ̇_in)/t_b from the segment velocities of Craig's formulas."""
    times = [T_VIA[0], *T_VIA[1:-1], T_VIA[-1], T_VIA[-1] + 1.0]
    reached, got = fmu_run(fmus[version], Q_VIA, times)
    assert np.all(np.abs(reached - np.array(times)) < 1e-14)
    np.testing.assert_allclose(got[0], [Q_VIA[0], [0, 0], [0, 0]], rtol=0.0, atol=ATOL)
    np.testing.assert_allclose(got[-2], [Q_VIA[-1], [0, 0], [0, 0]], rtol=0.0, atol=ATOL)
    np.testing.assert_allclose(got[-1], [Q_VIA[-1], [0, 0], [0, 0]], rtol=0.0, atol=ATOL)
    td = np.diff(T_VIA)
    spans = td - BLEND / 2 * (np.arange(N_VIA - 1) == 0) - BLEND / 2 * (np.arange(N_VIA - 1) == N_VIA - 2)
    vel = np.diff(Q_VIA, axis=0) / spans[:, None]
    for k in range(1, N_VIA - 1):
        acc = (vel[k] - vel[k - 1]) / BLEND
        np.testing.assert_allclose(got[k][0], Q_VIA[k] + acc * BLEND**2 / 8, rtol=0.0, atol=ATOL)
        np.testing.assert_allclose(got[k][2], acc, rtol=0.0, atol=ATOL)
        assert np.abs(acc * BLEND**2 / 8).min() > 1e-3  # the offset is visible


@pytest.mark.parametrize("joint", range(N_JOINTS))
@pytest.mark.parametrize("k", range(N_VIA))
def test_each_via_point_matters(fmus, k, joint):
    """q_via_k[i] back at its default alone: the closed form moves by ≫ the tolerance and the FMU follows it."""
    q_off = Q_VIA.copy()
    q_off[k, joint] = k % 2  # the default: via points alternate 0, 1
    times = sample_times()
    reached, got = fmu_run(fmus[2], q_off, times)
    want = np.array([craig(t, T_VIA, q_off, BLEND) for t in reached])
    base = np.array([craig(t, T_VIA, Q_VIA, BLEND) for t in reached])
    # measured: the smallest shift of q over the samples (of all ten) is 0.25 rad (q_via_5[1]: 0.25 → 0)
    assert np.abs(want[:, 0] - base[:, 0]).max() > 0.1
    np.testing.assert_allclose(got, want, rtol=0.0, atol=ATOL)
