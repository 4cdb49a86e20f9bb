"""The delay channel FMU at its boundaries (both variants, with and without declared feedthrough, FMI 2 and 3):
delays of exactly 1, 2 and many communication steps, a time-varying delay, total loss, the ring buffer filled to
exactly its capacity and one sample more (a run-time error, docs/channel.md), and the initialization check
ceil((delay + |delay_amplitude| + jitter) / min_step) + 2 <= capacity at its edge.

Every expectation is a delayed sample sequence computed here from the inputs (index arithmetic on the time grid),
not from the model's ring buffer.  Steps are powers of two so that every time point is exact.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.model_description import read_model_description
from fmu_driver import FmuDriver

from modelgen.fmu.build import build_fmu
from modelgen.fmu.channel import channel_component

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")

H = 2.0**-10  # communication step (exact in binary)
CAP = 16  # ring-buffer capacity of the FMUs built here
VERSIONS = (2, 3)
VARIANTS = {"delay": False, "delay_strict": True}  # key -> delay_min_positive (no declared feedthrough)
INITIAL = 0.75


class Built:
    def __init__(self, path: Path, out: Path):
        self.path = path
        self.md = read_model_description(str(path))
        self.unzipped = fmpy.extract(str(path), unzipdir=str(out / f"x_{path.parent.name}_{path.stem}"))


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    """One-signal delay channels with a 16-sample buffer, both variants and versions."""
    out = tmp_path_factory.mktemp("channel_boundaries")
    built = {}
    for key, strict in VARIANTS.items():
        comp = channel_component(
            signals=1, capacity=CAP, delay_min_positive=strict, defaults={"delay": 4 * H, "min_step": H}
        )
        for version in VERSIONS:
            built[key, version] = Built(build_fmu(comp, version, out / f"fmi{version}" / f"{key}.fmu"), out)
    return built


def _driver(built: Built, params: dict) -> FmuDriver:
    return FmuDriver(built.path, params, initialize=False, unzipped=built.unzipped, md=built.md, name="channel")


def run(built: Built, params: dict, fwd: np.ndarray, bwd: np.ndarray, h: float = H):
    """Set the inputs x[k] at t_k = k h, read the outputs at t_k, step.  Returns times and outputs (K,) each way."""
    ch = _driver(built, params)
    ch.exit_initialization()
    times, yf, yb = [], [], []
    for k in range(len(fwd)):
        if k:
            ch.step(h)
        ch.set({"fwd_in[1]": fwd[k], "bwd_in[1]": bwd[k]})
        out = ch.get(["fwd_out[1]", "bwd_out[1]"])
        times.append(ch.t)
        yf.append(out[0])
        yb.append(out[1])
    ch.close()
    return np.array(times), np.array(yf), np.array(yb)


def delayed(x: np.ndarray, d: int, initial: float = INITIAL) -> np.ndarray:
    """y[k] = x[k - d] (initial for k < d): a delay of exactly d steps."""
    return np.concatenate([np.full(d, initial), x[: len(x) - d]])


def inputs(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return rng.normal(size=n), rng.normal(size=n)


# ---------------------------------------------------------------------------------------------------------------
# constant delays of whole steps


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("d", [1, 2, 3, CAP - 2])
def test_delay_of_exactly_d_steps(fmus, variant, version, d):
    """delay = d h (d = 1, 2, 3 and CAP − 2, the largest the initialization check accepts at min_step = h):
    the output at t_k is the input of t_{k−d}, initial_value before."""
    n = 6 * CAP + 7
    fwd, bwd = inputs(n, seed=d)
    _, yf, yb = run(fmus[variant, version], {"delay": d * H, "min_step": H, "initial_value": INITIAL}, fwd, bwd)
    np.testing.assert_array_equal(yf, delayed(fwd, d))
    np.testing.assert_array_equal(yb, delayed(bwd, d))


@pytest.mark.parametrize("version", VERSIONS)
def test_zero_delay_is_the_identity_and_strict_refuses_it(fmus, version):
    fwd, bwd = inputs(40, seed=11)
    _, yf, yb = run(fmus["delay", version], {"delay": 0.0, "min_step": H}, fwd, bwd)
    np.testing.assert_array_equal(yf, fwd)
    np.testing.assert_array_equal(yb, bwd)
    ch = _driver(fmus["delay_strict", version], {"delay": 0.0, "min_step": H})
    with pytest.raises(FMICallException) as err:
        ch.exit_initialization()
    assert err.value.status == 3  # fmi2Error / fmi3Error
    ch.close()


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("frac", [0.25, 0.5])
def test_fractional_delay_rounds_up_to_whole_steps(fmus, variant, version, frac):
    """delay = (2 + frac) h: the newest sample taken at or before t_k − delay is that of t_{k−3}."""
    fwd, bwd = inputs(80, seed=12)
    _, yf, yb = run(
        fmus[variant, version], {"delay": (2 + frac) * H, "min_step": H, "initial_value": INITIAL}, fwd, bwd
    )
    np.testing.assert_array_equal(yf, delayed(fwd, 3))
    np.testing.assert_array_equal(yb, delayed(bwd, 3))


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("variant", VARIANTS)
def test_total_loss_holds_the_initial_value(fmus, variant, version):
    fwd, bwd = inputs(60, seed=13)
    _, yf, yb = run(fmus[variant, version], {"delay": H, "min_step": H, "loss": 1.0, "initial_value": -2.0}, fwd, bwd)
    assert np.all(yf == -2.0) and np.all(yb == -2.0)


# ---------------------------------------------------------------------------------------------------------------
# a time-varying delay


def shown_index(times: np.ndarray, delay: np.ndarray, h: float) -> np.ndarray:
    """Index of the sample shown at t_k: the newest j with t_j <= t_k' − T(t_k') at some k' <= k (a sample
    arriving after a newer one is never shown: the index never decreases); −1 while none has arrived."""
    due = np.floor((times - delay) / h + 1e-6)  # newest index due at each t_k' (exact grid: no rounding issue)
    return np.maximum.accumulate(np.where(due >= 0, due, -1)).astype(int)


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("variant", VARIANTS)
def test_time_varying_delay_shows_the_newest_due_sample(fmus, variant, version):
    """T(t) = 6h + 4.5h sin(2π f t) with |dT/dt| up to 1.8 > 1: samples fall due out of order and the output
    holds; outputs against the index arithmetic of :func:`shown_index`."""
    n = 1200
    f = 64.0  # Hz: 16 steps per period
    p = {"delay": 6 * H, "delay_amplitude": 4.5 * H, "delay_frequency": f, "min_step": H, "initial_value": INITIAL}
    if variant == "delay_strict":
        p["delay_amplitude"] = 5 * H  # delay − |amplitude| = h: the strict variant's minimum
    assert 2 * math.pi * f * p["delay_amplitude"] > 1.0  # the delay grows faster than time somewhere
    fwd, bwd = inputs(n, seed=14)
    times, yf, yb = run(fmus[variant, version], p, fwd, bwd)
    np.testing.assert_array_equal(times, H * np.arange(n))
    T = p["delay"] + p["delay_amplitude"] * np.sin(2 * np.pi * f * times)
    j = shown_index(times, T, H)
    assert np.sum(np.diff(j) == 0) > 100 and np.diff(j).max() >= 2  # holds and jumps both happen
    want_f = np.where(j >= 0, fwd[np.maximum(j, 0)], INITIAL)
    want_b = np.where(j >= 0, bwd[np.maximum(j, 0)], INITIAL)
    np.testing.assert_array_equal(yf, want_f)
    np.testing.assert_array_equal(yb, want_b)


# ---------------------------------------------------------------------------------------------------------------
# the ring buffer at its capacity


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("variant", VARIANTS)
def test_buffer_filled_to_exactly_its_capacity_works(fmus, variant, version):
    """Steps shorter than min_step (allowed while the buffer has room): delay = (CAP − 1) h keeps CAP − 1 samples
    waiting after each step, so that the one taken next fills the buffer exactly; every output is right."""
    d = CAP - 1
    p = {"delay": d * H, "min_step": 8 * H, "initial_value": INITIAL}  # the check: ceil(15/8) + 2 = 4 <= 16
    fwd, bwd = inputs(10 * CAP, seed=15)
    _, yf, yb = run(fmus[variant, version], p, fwd, bwd)
    np.testing.assert_array_equal(yf, delayed(fwd, d))
    np.testing.assert_array_equal(yb, delayed(bwd, d))


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("variant", VARIANTS)
def test_one_sample_more_than_the_capacity_is_an_error(fmus, variant, version):
    """delay = CAP h: CAP samples wait (none of them due) when the step from t_CAP takes one more: the documented
    "ring buffer full" error (status Error, the instance unusable), not an overwritten oldest sample.  Every
    output before it is the input delayed by CAP steps."""
    d = CAP
    ch = _driver(fmus[variant, version], {"delay": d * H, "min_step": 8 * H, "initial_value": INITIAL})
    ch.exit_initialization()
    fwd, bwd = inputs(3 * CAP, seed=16)
    yf, yb, failed_at = [], [], None
    for k in range(len(fwd)):
        if k:
            try:
                ch.step(H)
            except FMICallException as err:
                assert err.status == 3
                failed_at = k - 1  # the step from t_{k−1}
                break
        ch.set({"fwd_in[1]": fwd[k], "bwd_in[1]": bwd[k]})
        y = ch.get(["fwd_out[1]", "bwd_out[1]"])
        yf.append(y[0])
        yb.append(y[1])
    assert failed_at == CAP  # samples 0 … CAP−1 wait at t_CAP; sample CAP finds the buffer full
    np.testing.assert_array_equal(yf, delayed(fwd[: len(yf)], d))
    np.testing.assert_array_equal(yb, delayed(bwd[: len(yb)], d))
    with pytest.raises(FMICallException):  # an error is final
        ch.fmu.doStep(currentCommunicationPoint=ch.t, communicationStepSize=H)
    ch.close()


# ---------------------------------------------------------------------------------------------------------------
# the initialization check of the capacity


def needed(delay: float, amplitude: float, jitter: float, min_step: float) -> int:
    """docs/channel.md: ceil((delay + |delay_amplitude| + jitter) / min_step) + 2 samples must fit."""
    return math.ceil((delay + abs(amplitude) + jitter) / min_step - 1e-9) + 2


def _initializes(built: Built, params: dict) -> bool:
    ch = _driver(built, params)
    try:
        ch.exit_initialization()
    except FMICallException as err:
        assert err.status == 3
        ok = False
    else:
        ch.step(H)
        ok = True
    ch.close()
    return ok


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize(
    "case",
    [
        {"delay": (CAP - 2) * H},  # needs exactly CAP: accepted
        {"delay": (CAP - 1) * H},  # CAP + 1: refused
        {"delay": (CAP - 2.5) * H},  # ceil(13.5) + 2 = CAP
        {"delay": (CAP - 1.99) * H},  # ceil(14.01) + 2 = CAP + 1
        {"delay": 6 * H, "delay_amplitude": 3 * H, "jitter": 5 * H},  # 14 + 2 = CAP
        {"delay": 6 * H, "delay_amplitude": -3 * H, "jitter": 5.5 * H},  # |amplitude|; ceil(14.5) + 2 = CAP + 1
        {"delay": 3 * H, "jitter": 11 * H},  # CAP
        {"delay": 3 * H, "jitter": 12 * H},  # CAP + 1
    ],
)
def test_capacity_check_at_its_edge(fmus, variant, version, case):
    p = {"min_step": H, **case}
    want = needed(p["delay"], p.get("delay_amplitude", 0.0), p.get("jitter", 0.0), H) <= CAP
    assert needed(p["delay"], p.get("delay_amplitude", 0.0), p.get("jitter", 0.0), H) in (CAP, CAP + 1)
    assert _initializes(fmus[variant, version], p) == want
