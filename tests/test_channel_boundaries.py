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
import subprocess
import sys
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


# ---------------------------------------------------------------------------------------------------------------
# the parameter checks at their boundaries (templates/models/channel/channel.c.j2, block check)

UP, DOWN = math.inf, -math.inf
TWO_53 = 2.0**53

#: (variant, parameters, the message logged): each refused at exitInitializationMode, past its boundary by one ulp
#: (or the smallest number) where the boundary is a value
REFUSED = [
    ("delay", {"delay": -5e-324}, "the delay must be >= 0 (delay = -4.9"),
    ("delay", {"delay_amplitude": math.nextafter(4 * H, UP)}, "need delay >= |delay_amplitude| (T(t) >= 0)"),
    ("delay", {"delay_amplitude": -math.nextafter(4 * H, UP)}, "need delay >= |delay_amplitude| (T(t) >= 0)"),
    ("delay", {"delay_frequency": -5e-324}, "delay_frequency must be >= 0"),
    ("delay", {"jitter": -5e-324}, "jitter must be >= 0"),
    ("delay", {"loss": -5e-324}, "need 0 <= loss <= 1"),
    ("delay", {"loss": math.nextafter(1.0, UP)}, "need 0 <= loss <= 1"),
    ("delay", {"seed": -5e-324}, "the seed must be an integer in [0, 2^53]"),
    ("delay", {"seed": math.nextafter(TWO_53, UP)}, "the seed must be an integer in [0, 2^53]"),
    ("delay", {"seed": 0.5}, "the seed must be an integer in [0, 2^53]"),
    ("delay", {"min_step": 0.0}, "min_step must be positive (min_step = 0)"),
    ("delay", {"min_step": -H}, "min_step must be positive"),
    ("delay_strict", {"delay": 0.0}, "this variant has no direct feedthrough and needs delay - |delay_amplitude|"),
    ("delay_strict", {"delay": H * (1 - 2e-9)}, "this variant has no direct feedthrough"),
    (
        "delay_strict",
        {"delay": 4 * H, "delay_amplitude": 3 * H + 1e-12},
        f"(delay - |delay_amplitude| = {4 * H - (3 * H + 1e-12):.15g}, min_step = {H:.15g})",
    ),
]

#: (variant, parameters): on the accepted side of each boundary, the boundary itself where it is a value
ACCEPTED = [
    ("delay", {"delay": 0.0}),
    ("delay", {"delay_amplitude": 4 * H}),
    ("delay", {"delay_amplitude": -4 * H}),
    ("delay", {"delay_frequency": 0.0, "delay_amplitude": 2 * H}),
    ("delay", {"jitter": 0.0}),
    ("delay", {"loss": 0.0}),
    ("delay", {"loss": 1.0}),
    ("delay", {"seed": 0.0}),
    ("delay", {"seed": TWO_53}),
    ("delay", {"min_step": 14 * H}),
    ("delay_strict", {"delay": H}),
    ("delay_strict", {"delay": H * (1 - 1e-10)}),  # within the check's relative tolerance 1e-9
    ("delay_strict", {"delay": H * (1 - 1e-9)}),  # on it, to the bit
    ("delay_strict", {"delay": 4 * H, "delay_amplitude": 3 * H}),
]


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize(("variant", "params", "message"), REFUSED)
def test_a_parameter_past_its_boundary_is_refused_by_name(fmus, capsys, version, variant, params, message):
    ch = _driver(fmus[variant, version], params)
    with pytest.raises(FMICallException):
        ch.exit_initialization()
    ch.close()
    log = capsys.readouterr().out
    assert message in log, log


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize(("variant", "params"), ACCEPTED)
def test_a_parameter_on_the_accepted_side_initialises_and_runs(fmus, version, variant, params):
    """Initialises with the value in force (read back), and runs 20 steps of min_step with the outputs finite."""
    ch = _driver(fmus[variant, version], params)
    ch.exit_initialization()
    assert list(ch.get(list(params))) == list(params.values())
    for k in range(20):
        ch.set({"fwd_in[1]": math.sin(k), "bwd_in[1]": math.cos(k)})
        ch.step(params.get("min_step", H))
        assert np.all(np.isfinite(ch.get(["fwd_out[1]", "bwd_out[1]"])))
    ch.close()


@pytest.mark.parametrize("wave", [False, True])
def test_the_feedthrough_variant_runs_clean_under_ubsan(tmp_path, wave):
    """Zero delay with jitter and loss (every branch of the zero-delay case, both directions) in an FMU built with
    -fsanitize=undefined and run by fmpy in a child process: no undefined behaviour reported (each report aborts
    the run), the outputs finite."""
    sanitize = "gcc -fsanitize=undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
    comp = channel_component(signals=2, capacity=CAP, wave=wave, defaults={"delay": 0.0, "min_step": H})
    path = build_fmu(comp, 3, tmp_path / f"{comp.model_identifier}.fmu", compiler=sanitize)
    script = (
        "import sys, fmpy, numpy as np\n"
        "r = fmpy.simulate_fmu(sys.argv[1], stop_time=0.25, output_interval=2.0**-10, fmi_call_logger=None,\n"
        "    start_values={'delay': 0.0, 'jitter': 2e-9, 'loss': 0.3, 'seed': 3})\n"
        "assert all(np.all(np.isfinite(r[n])) for n in r.dtype.names), 'non-finite output'\n"
        "print(len(r))\n"
    )
    proc = subprocess.run([sys.executable, "-c", script, str(path)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0 and "runtime error" not in proc.stderr, proc.stderr[-2000:]
    assert int(proc.stdout.split()[-1]) == 257


@pytest.mark.parametrize("version", VERSIONS)
def test_the_strict_variant_refuses_a_step_longer_than_the_minimum_delay(fmus, capsys, version):
    """Without declared feedthrough a sample must not arrive within the step that sends it: a communication step
    up to the minimum delay delay - |delay_amplitude| (here 4h - 2h), with a relative tolerance of 1e-9, is taken;
    one ulp more is refused, naming the step and the minimum delay."""
    params = {"delay": 4 * H, "delay_amplitude": 2 * H, "delay_frequency": 3.0}
    bound = (4 * H - 2 * H) * (1.0 + 1e-9)
    for h, taken in ((2 * H, True), (bound, True), (math.nextafter(bound, UP), False), (3 * H, False)):
        ch = _driver(fmus["delay_strict", version], params)
        ch.exit_initialization()
        ch.step(H)
        if taken:
            ch.step(h)
            ch.step(H)
        else:
            capsys.readouterr()
            with pytest.raises(FMICallException):
                ch.step(h)
            log = capsys.readouterr().out
            assert "the communication step exceeds the minimum delay" in log, log
            assert f"(step = {h:.15g}, minimum delay = {2 * H:.15g})" in log, log
        ch.close()
