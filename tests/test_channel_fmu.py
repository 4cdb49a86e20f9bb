"""Communication-channel FMUs (FMI 2.0 and 3.0): conformance, ModelStructure, constant / time-varying delay,
jitter and loss against an independent Python model (same PRNG), reproducibility, buffer capacity errors,
wave-variable transparency and passivity.
"""

from __future__ import annotations

import math
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.model_description import ModelDescription, read_model_description
from fmpy.validation import validate_fmu
from fmu_driver import FmuDriver

from modelgen.fmu.build import build_fmu, render
from modelgen.fmu.channel import channel_component, parameter_keys

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")

H = 1e-3  # communication step
S = 2  # signals per direction
VERSIONS = (2, 3)
VARIANTS = {  # key -> (wave, delay_min_positive)
    "delay": (False, False),
    "delay_strict": (False, True),
    "wave": (True, False),
    "wave_strict": (True, True),
}


@dataclass(frozen=True)
class Built:
    path: Path
    md: ModelDescription
    unzipped: str


def _build(comp, version: int, out: Path) -> Built:
    path = build_fmu(comp, version, out / f"fmi{version}" / f"{comp.model_identifier}.fmu")
    unzipped = fmpy.extract(str(path), unzipdir=str(out / f"x{version}_{comp.model_identifier}"))
    return Built(path, read_model_description(str(path)), unzipped)


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    out = tmp_path_factory.mktemp("channel_fmus")
    built = {}
    for key, (wave, strict) in VARIANTS.items():
        comp = channel_component(signals=S, wave=wave, delay_min_positive=strict)
        for version in VERSIONS:
            built[key, version] = _build(comp, version, out)
    return built


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """A 16-sample buffer (FMI 3) for the run-time overflow check."""
    return _build(
        channel_component(signals=1, capacity=16, defaults={"delay": 0.01}), 3, tmp_path_factory.mktemp("channel_small")
    )


class Channel(FmuDriver):
    """:class:`FmuDriver` in initialization mode with the parameters set; :meth:`exit` separately so that its
    failure can be tested."""

    def __init__(self, built: Built, params: dict[str, float] | None = None):
        super().__init__(built.path, params, initialize=False, unzipped=built.unzipped, md=built.md, name="channel")

    def exit(self) -> Channel:
        self.exit_initialization()
        return self

    def step(self, h: float = H) -> None:
        super().step(h)


def names(label: str) -> list[str]:
    return [f"{label}[{i + 1}]" for i in range(S)]


def run_delay(built: Built, params: dict, fwd: np.ndarray, bwd: np.ndarray, h: float = H):
    """Set inputs fwd[k], bwd[k] at t_k, read outputs at t_k, step; returns times, fwd_out, bwd_out (K, S)."""
    ch = Channel(built, params).exit()
    times, yf, yb = [], [], []
    for k in range(len(fwd)):
        if k:
            ch.step(h)
        ch.set({**dict(zip(names("fwd_in"), fwd[k])), **dict(zip(names("bwd_in"), bwd[k]))})
        out = ch.get(names("fwd_out") + names("bwd_out"))
        times.append(ch.t)
        yf.append(out[:S])
        yb.append(out[S:])
    ch.close()
    return np.array(times), np.array(yf), np.array(yb)


# ---------------------------------------------------------------------------------------------------------------
# an independent Python model of the delay line (the PRNG of model.c: splitmix64 seeding, xorshift64*)

M64 = (1 << 64) - 1


def splitmix64(x: int) -> int:
    x = (x + 0x9E3779B97F4A7C15) & M64
    x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & M64
    x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & M64
    return x ^ (x >> 31)


class Stream:
    def __init__(self, seed: int, backward: bool):
        self.s = splitmix64(seed ^ 0xD1B54A32D192ED03 if backward else seed) or 0x9E3779B97F4A7C15

    def uniform(self) -> float:
        s = self.s
        s ^= s >> 12
        s ^= (s << 25) & M64
        s ^= s >> 27
        self.s = s
        return (((s * 0x2545F4914F6CDD1D) & M64) >> 11) / 2.0**53


def shown_indices(times: np.ndarray, p: dict, backward: bool = False) -> list[int]:
    """At each times[k], the index j <= k of the sample shown: the newest that has arrived (not lost, stamp +
    jitter <= t - T(t) + 1e-9 (1 + |t|)) at some t_k' <= t_k; -1 while there is none."""
    stream = Stream(int(p.get("seed", 1)), backward)
    fates = []
    for _ in times:
        u_loss, u_jitter = stream.uniform(), stream.uniform()
        fates.append((u_loss < p.get("loss", 0.0), p.get("jitter", 0.0) * u_jitter))
    shown, newest = [], -1
    for k, t in enumerate(times):
        T = p["delay"] + p.get("delay_amplitude", 0.0) * math.sin(2 * math.pi * p.get("delay_frequency", 0.0) * t)
        threshold = t - T + 1e-9 * (1 + abs(t))
        for j in range(newest + 1, k + 1):
            if not fates[j][0] and times[j] + fates[j][1] <= threshold:
                newest = j
        shown.append(newest)
    return shown


def reference(times: np.ndarray, x: np.ndarray, p: dict, backward: bool = False) -> np.ndarray:
    """Received values at times[k]: x of the sample shown (:func:`shown_indices`), the initial value before."""
    initial = np.full(x.shape[1], p.get("initial_value", 0.0))
    return np.array([x[j] if j >= 0 else initial for j in shown_indices(times, p, backward)])


def random_inputs(n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return rng.normal(size=(n, S)), rng.normal(size=(n, S))


# ---------------------------------------------------------------------------------------------------------------
# conformance and structure


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("variant", VARIANTS)
def test_fmpy_validate(fmus, variant, version):
    assert validate_fmu(str(fmus[variant, version].path)) == []


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("variant", VARIANTS)
def test_model_structure(fmus, variant, version):
    md = fmus[variant, version].md
    assert md.coSimulation.modelIdentifier == f"channel_{variant}"
    wave, strict = VARIANTS[variant]
    deps = {u.variable.name: sorted(d.name for d in u.dependencies) for u in md.outputs}
    params = {v.name for v in md.modelVariables if v.causality == "parameter"}
    assert params == set(parameter_keys(wave))
    for i in range(1, S + 1):
        if not wave:
            want_f, want_b = ([] if strict else [f"fwd_in[{i}]"]), ([] if strict else [f"bwd_in[{i}]"])
            assert deps == {**deps, f"fwd_out[{i}]": want_f, f"bwd_out[{i}]": want_b}
        else:
            both = sorted([f"v_m[{i}]", f"F_s[{i}]"])
            assert deps[f"F_md[{i}]"] == ([f"v_m[{i}]"] if strict else both)
            assert deps[f"v_sd[{i}]"] == ([f"F_s[{i}]"] if strict else both)
            # the received waves: through the line only (zero delay: both inputs)
            assert deps[f"u_s[{i}]"] == ([] if strict else both)
            assert deps[f"w_m[{i}]"] == ([] if strict else both)
    assert len(deps) == (4 if wave else 2) * S


def test_sources_compile_with_clang(tmp_path):
    if shutil.which("clang") is None:
        pytest.skip("needs clang")
    for wave, strict in VARIANTS.values():
        files = render(
            channel_component(signals=3, capacity=8, wave=wave, delay_min_positive=strict, defaults={"delay": 0.005}), 3
        ).files
        src = tmp_path / f"{wave}_{strict}"
        src.mkdir()
        for name, text in files.items():
            if name.startswith("sources/"):
                (src / name.split("/", 1)[1]).write_text(text)
        cmd = ["clang", "-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-fsyntax-only", "-I."]
        proc = subprocess.run([*cmd, "model.c"], cwd=src, capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr


def test_generation_is_byte_identical(tmp_path):
    def comp():
        return channel_component(wave=True, capacity=64, defaults={"delay": 0.05})

    a = build_fmu(comp(), 3, tmp_path / "a" / "c.fmu").read_bytes()
    b = build_fmu(comp(), 3, tmp_path / "b" / "c.fmu").read_bytes()
    assert a == b


# ---------------------------------------------------------------------------------------------------------------
# delay line


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("variant", ["delay", "delay_strict"])
def test_constant_delay_shifts_by_whole_steps(fmus, variant, version):
    D = 7
    fwd, bwd = random_inputs(300)
    p = {"delay": D * H, "initial_value": 0.25}
    _, yf, yb = run_delay(fmus[variant, version], p, fwd, bwd)
    assert np.all(yf[:D] == 0.25) and np.all(yb[:D] == 0.25)
    assert np.array_equal(yf[D:], fwd[:-D]) and np.array_equal(yb[D:], bwd[:-D])


@pytest.mark.parametrize("version", VERSIONS)
def test_fractional_delay_is_a_zero_order_hold(fmus, version):
    """T = 4.4 steps: at t_k the newest sample taken at or before t_k - T is s_{k-5}."""
    fwd, bwd = random_inputs(200, seed=1)
    _, yf, yb = run_delay(fmus["delay", version], {"delay": 4.4 * H}, fwd, bwd)
    assert np.all(yf[:5] == 0.0)
    assert np.array_equal(yf[5:], fwd[:-5]) and np.array_equal(yb[5:], bwd[:-5])


def test_fractional_delay_with_a_coarse_step_holds_between_samples(fmus):
    """Step 10 ms, T = 25 ms: output at t_k is the sample of t_{k-3}."""
    fwd, bwd = random_inputs(60, seed=2)
    _, yf, _ = run_delay(fmus["delay", 3], {"delay": 0.025}, fwd, bwd, h=0.01)
    assert np.array_equal(yf[3:], fwd[:-3])


@pytest.mark.parametrize("version", VERSIONS)
def test_zero_delay_passes_inputs_through(fmus, version):
    fwd, bwd = random_inputs(50, seed=3)
    _, yf, yb = run_delay(fmus["delay", version], {"delay": 0.0}, fwd, bwd)
    assert np.array_equal(yf, fwd) and np.array_equal(yb, bwd)


@pytest.mark.parametrize("version", VERSIONS)
def test_time_varying_delay_shows_samples_in_arrival_order(fmus, version):
    """T(t) = 50 ms + 30 ms sin(2π 10 t): |dT/dt| up to 1.9 > 1, so T(t) alone would reorder samples."""
    p = {"delay": 0.05, "delay_amplitude": 0.03, "delay_frequency": 10.0, "initial_value": -1.0}
    n = 1500
    stamps = H * np.arange(n)
    fwd = np.repeat(stamps[:, None], S, axis=1)  # send the time stamp: the output is the stamp shown
    times, yf, yb = run_delay(fmus["delay", version], p, fwd, -fwd)
    np.testing.assert_allclose(times, stamps, rtol=0, atol=1e-12)
    got = yf[:, 0]
    shown = got[got >= 0]
    assert np.all(np.diff(shown) >= 0), "a sample older than the one shown appeared"
    assert len(np.unique(shown)) < len(shown) - 100  # holds happen (the delay grows faster than time)
    T = p["delay"] + p["delay_amplitude"] * np.sin(2 * np.pi * p["delay_frequency"] * times)
    assert np.all(got <= np.maximum.accumulate(times - T) + 1e-9)  # never before it was due at some t' <= t
    np.testing.assert_array_equal(yf, reference(times, fwd, p))
    np.testing.assert_array_equal(yb, reference(times, -fwd, p, backward=True))


@pytest.mark.parametrize("version", VERSIONS)
def test_jitter_and_loss_match_the_python_model(fmus, version):
    p = {"delay": 0.01, "jitter": 0.008, "loss": 0.2, "seed": 12345, "delay_amplitude": 0.004, "delay_frequency": 3}
    fwd, bwd = random_inputs(800, seed=4)
    times, yf, yb = run_delay(fmus["delay", version], p, fwd, bwd)
    np.testing.assert_array_equal(yf, reference(times, fwd, p))
    np.testing.assert_array_equal(yb, reference(times, bwd, p, backward=True))


@pytest.mark.parametrize("version", VERSIONS)
def test_zero_delay_with_jitter_and_loss_matches_the_python_model(fmus, version):
    """The variant with feedthrough at delay 0: a sample is passed through at once unless it is lost or jittered
    past the tolerance 1e-9 (1 + |t|); then a later step shows it.  Both directions, each with its own stream of
    loss flags and jitters (Python model: reference()).  A jitter of up to 2e-9 puts about half the samples past
    the tolerance."""
    p = {"delay": 0.0, "jitter": 2e-9, "loss": 0.3, "seed": 31}
    fwd, bwd = random_inputs(600, seed=8)
    times, yf, yb = run_delay(fmus["delay", version], p, fwd, bwd)
    ref_f, ref_b = reference(times, fwd, p), reference(times, bwd, p, backward=True)
    np.testing.assert_array_equal(yf, ref_f)
    np.testing.assert_array_equal(yb, ref_b)
    # the cases all occur: passed through at once, shown later, never shown (lost or overtaken)
    for y, x in ((yf, fwd), (yb, bwd)):
        at_once = np.all(y == x, axis=1).mean()
        assert 0.05 < at_once < 0.75, at_once


def _uniforms(seed: int, backward: bool, n: int) -> list[float]:
    stream = Stream(seed, backward)
    return [stream.uniform() for _ in range(n)]


def _jitters_around(target: float, u: float) -> tuple[float, float]:
    """(J, J'): J * u == target exactly in binary64 (the product the channel computes), and the next jitter
    above J whose product exceeds target."""
    j = target / u
    for _ in range(200):
        if j * u == target:
            break
        j = math.nextafter(j, math.inf if j * u < target else 0.0)
    else:
        raise AssertionError(f"no jitter gives {target!r} for u = {u!r}")
    later = j
    while later * u <= target:
        later = math.nextafter(later, math.inf)
    return j, later


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("variant", ["delay", "delay_strict"])
def test_a_sample_is_lost_when_its_uniform_is_below_the_loss_probability(fmus, variant, version):
    """Loss is u < p with u uniform on [0, 1) (so P(lost) = p exactly): with p equal to the very uniform sample 0
    draws, sample 0 is kept; with p one ulp above it, it is lost.  Delay of one step: sample 0 is due at t = h."""
    seed = 4242
    u_fwd, u_bwd = _uniforms(seed, False, 1)[0], _uniforms(seed, True, 1)[0]
    stamps = 1.0 + H * np.arange(6)
    fwd = np.repeat(stamps[:, None], S, axis=1)
    for direction, u in (("fwd", u_fwd), ("bwd", u_bwd)):
        for loss, lost in ((u, False), (math.nextafter(u, 1.0), True)):
            p = {"delay": H, "loss": loss, "seed": seed, "initial_value": -1.0}
            times, yf, yb = run_delay(fmus[variant, version], p, fwd, fwd)
            y = yf if direction == "fwd" else yb
            assert y[1, 0] == (-1.0 if lost else 1.0), (direction, loss, y[:, 0])
            np.testing.assert_array_equal(y, reference(times, fwd, p, backward=direction == "bwd"))


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("variant", ["delay", "delay_strict"])
def test_a_sample_arriving_exactly_at_the_tolerance_is_delivered(fmus, variant, version):
    """A sample is due at t when stamp + jitter <= t - T(t) + 1e-9 (1 + |t|), the bound included.  The jitter of
    sample 0 is chosen so that its arrival is that bound at t = 2h to the last bit (one step delay): it is shown at
    t = 2h; with the jitter one representable step larger, not yet (it is shown at 3h)."""
    seed = 77
    stamps = 1.0 + H * np.arange(8)
    fwd = np.repeat(stamps[:, None], S, axis=1)
    t2 = 2 * H
    bound = (t2 - H) + 1e-9 * (1.0 + t2)  # the channel's threshold at t = 2h, in its order of operations
    for direction in ("fwd", "bwd"):
        u_jitter = _uniforms(seed, direction == "bwd", 2)[1]  # sample 0: (u_loss, u_jitter)
        exact, later = _jitters_around(bound, u_jitter)
        for jitter, shown_at_2h in ((exact, True), (later, False)):
            p = {"delay": H, "jitter": jitter, "seed": seed, "initial_value": -1.0}
            times, yf, yb = run_delay(fmus[variant, version], p, fwd, fwd)
            assert times[2] == t2
            y = yf if direction == "fwd" else yb
            assert y[1, 0] == -1.0 and (y[2, 0] == 1.0) == shown_at_2h, (direction, jitter, y[:, 0])
            np.testing.assert_array_equal(y, reference(times, fwd, p, backward=direction == "bwd"))


@pytest.mark.parametrize("version", VERSIONS)
def test_a_sample_jittered_exactly_to_the_tolerance_passes_through_at_once(fmus, version):
    """With feedthrough at delay 0, the sample taken at t is shown at t if t + jitter <= t + 1e-9 (1 + |t|), the
    bound included: sample 0's jitter is set so that its arrival is exactly 1e-9 (t = 0); then it is shown at
    t = 0, and with the jitter one representable step larger it is not (the initial value is)."""
    seed = 5
    fwd = np.repeat((1.0 + H * np.arange(4))[:, None], S, axis=1)
    for direction in ("fwd", "bwd"):
        u_jitter = _uniforms(seed, direction == "bwd", 2)[1]
        exact, later = _jitters_around(1e-9, u_jitter)
        for jitter, at_once in ((exact, True), (later, False)):
            p = {"delay": 0.0, "jitter": jitter, "seed": seed, "initial_value": -1.0}
            times, yf, yb = run_delay(fmus["delay", version], p, fwd, fwd)
            y = yf if direction == "fwd" else yb
            assert y[0, 0] == (1.0 if at_once else -1.0), (direction, jitter, y[:, 0])
            np.testing.assert_array_equal(y, reference(times, fwd, p, backward=direction == "bwd"))


def test_same_seed_same_outputs_different_seed_different(fmus):
    p = {"delay": 0.005, "jitter": 0.01, "loss": 0.1, "seed": 7}
    fwd, bwd = random_inputs(500, seed=5)
    a = run_delay(fmus["delay", 3], p, fwd, bwd)
    b = run_delay(fmus["delay", 3], p, fwd, bwd)
    c = run_delay(fmus["delay", 3], {**p, "seed": 8}, fwd, bwd)
    assert np.array_equal(a[1], b[1]) and np.array_equal(a[2], b[2])
    assert not np.array_equal(a[1], c[1]) and not np.array_equal(a[2], c[2])
    d = run_delay(fmus["delay", 2], p, fwd, bwd)  # FMI 2 and FMI 3 share the model
    assert np.array_equal(a[1], d[1])


@pytest.mark.parametrize("p_loss", [0.1, 0.35])
def test_loss_probability_gives_the_hold_fraction(fmus, p_loss):
    """Constant delay of 3 steps, a fresh value every step: the output holds exactly when a sample is lost."""
    n = 8000
    fwd, bwd = random_inputs(n, seed=6)
    _, yf, yb = run_delay(fmus["delay_strict", 3], {"delay": 3 * H, "loss": p_loss, "seed": 99}, fwd, bwd)
    for y in (yf, yb):
        held = np.all(y[4:] == y[3:-1], axis=1)
        m = held.size
        assert abs(held.mean() - p_loss) < 4.5 * math.sqrt(p_loss * (1 - p_loss) / m)  # binomial, ~4.5 sigma
    assert not np.array_equal(yf[4:] == yf[3:-1], yb[4:] == yb[3:-1])  # independent streams


# ---------------------------------------------------------------------------------------------------------------
# errors


def _fails_initialization(built: Built, params: dict) -> None:
    ch = Channel(built, params)
    with pytest.raises(FMICallException) as err:
        ch.fmu.exitInitializationMode()
    assert err.value.status == 3
    with pytest.raises(FMICallException):
        ch.step()
    with pytest.raises(FMICallException):  # Terminate is refused after an error (FMI 2 and 3)
        ch.fmu.terminate()
    ch.fmu.freeInstance()


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("variant", VARIANTS)
def test_capacity_too_small_fails_initialization(fmus, variant, version):
    """4096 samples per direction: 5 s at 1 ms steps needs 5002, as do 0.2 s at 40 µs."""
    _fails_initialization(fmus[variant, version], {"delay": 5.0})
    _fails_initialization(fmus[variant, version], {"delay": 0.1, "jitter": 0.1, "min_step": 4e-5})
    Channel(fmus[variant, version], {"delay": 4.0}).exit().close()  # 4002 fit


@pytest.mark.parametrize(
    "bad",
    [
        {"delay": -0.1},
        {"delay": 0.01, "delay_amplitude": 0.02},
        {"jitter": -1e-3},
        {"loss": 1.5},
        {"seed": 1.5},
        {"seed": -1.0},
        {"min_step": 0.0},
        {"delay_frequency": -1.0},
    ],
)
def test_bad_parameters_fail_initialization(fmus, bad):
    _fails_initialization(fmus["delay", 3], bad)


def test_wave_impedance_must_be_positive(fmus):
    _fails_initialization(fmus["wave", 2], {"b": 0.0})


@pytest.mark.parametrize("variant", ["delay_strict", "wave_strict"])
def test_strict_variant_insists_on_a_delay_of_at_least_one_step(fmus, variant):
    _fails_initialization(fmus[variant, 3], {"delay": 0.0})
    _fails_initialization(fmus[variant, 3], {"delay": 0.02, "delay_amplitude": 0.0195})
    ch = Channel(fmus[variant, 3], {"delay": 0.002}).exit()
    ch.step(0.002)  # = the delay: fine
    with pytest.raises(FMICallException):
        ch.step(0.003)
    ch.close()


def test_buffer_overflow_during_a_step_is_an_error(small):
    """Capacity 16, delay 10 ms: fine at min_step = 1 ms, a full buffer with 0.1 ms steps."""
    ch = Channel(small, {"delay": 0.01}).exit()
    for _ in range(30):
        ch.step(1e-3)
    with pytest.raises(FMICallException):
        for _ in range(30):
            ch.step(1e-4)
    ch.fmu.freeInstance()


def test_component_arguments_are_checked():
    for bad in (0, -1, 1.5, True, 65):
        with pytest.raises(ValueError, match="signals"):
            channel_component(signals=bad)
    for bad in (1, 2.0, 1 << 21):
        with pytest.raises(ValueError, match="capacity"):
            channel_component(capacity=bad)
    with pytest.raises(ValueError, match="C identifier"):
        channel_component(name="my-channel")
    with pytest.raises(ValueError, match="unknown"):
        channel_component(defaults={"b": 2.0})  # b is wave-only
    with pytest.raises(ValueError, match="min_step"):
        channel_component(delay_min_positive=True, defaults={"delay": 0.0})
    with pytest.raises(ValueError, match="seed"):
        channel_component(defaults={"seed": 0.5})
    with pytest.raises(ValueError, match="capacity"):
        channel_component(capacity=100)  # the default delay of 0.1 s at 1 ms needs 102 samples
    comp = channel_component(signals=1, wave=True, name="link", defaults={"delay": 0.2, "b": 3.0})
    assert comp.model_identifier == "link_wave"
    starts = {v.name: v.start for v in comp.variables if v.causality == "parameter"}
    assert starts["delay"] == 0.2 and starts["b"] == 3.0


# ---------------------------------------------------------------------------------------------------------------
# wave variables


def run_wave(built: Built, params: dict, v_m: np.ndarray, F_s: np.ndarray):
    ch = Channel(built, params).exit()
    F_md, v_sd = [], []
    for k in range(len(v_m)):
        if k:
            ch.step()
        ch.set({**dict(zip(names("v_m"), v_m[k])), **dict(zip(names("F_s"), F_s[k]))})
        out = ch.get(names("F_md") + names("v_sd"))
        F_md.append(out[:S])
        v_sd.append(out[S:])
    ch.close()
    return np.array(F_md), np.array(v_sd)


@pytest.mark.parametrize("version", VERSIONS)
def test_wave_transform_is_transparent_without_delay(fmus, version):
    v_m, F_s = random_inputs(200, seed=7)
    F_md, v_sd = run_wave(fmus["wave", version], {"delay": 0.0, "b": 2.5}, v_m, F_s)
    np.testing.assert_allclose(F_md, F_s, rtol=0, atol=1e-12)
    np.testing.assert_allclose(v_sd, v_m, rtol=0, atol=1e-12)


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("variant", ["wave", "wave_strict"])
def test_wave_channel_is_passive_with_delay(fmus, variant, version):
    """Power in: P = F_md v_m − F_s v_sd.  Its running sum equals the wave energy in transit (≥ 0)."""
    b, D, n = 1.7, 40, 1200
    rng = np.random.default_rng(8)
    v_m = np.cumsum(rng.normal(scale=0.2, size=(n, S)), axis=0)  # random walks, and white noise on top
    F_s = np.cumsum(rng.normal(scale=0.5, size=(n, S)), axis=0) + rng.normal(size=(n, S))
    F_md, v_sd = run_wave(fmus[variant, version], {"delay": D * H, "b": b}, v_m, F_s)
    r = math.sqrt(2 * b)
    u_m = (b * v_m + F_md) / r  # the waves sent, recomputed from the ports
    w_s = (b * v_sd - F_s) / r
    u_s = (b * v_sd + F_s) / r  # the waves received
    w_m = (b * v_m - F_md) / r
    np.testing.assert_allclose(u_s[D:], u_m[:-D], atol=1e-12)  # the wave travels with delay T
    np.testing.assert_allclose(w_m[D:], w_s[:-D], atol=1e-12)
    np.testing.assert_allclose(u_s[:D], 0.0, atol=1e-12)
    energy_in = H * np.cumsum(np.sum(F_md * v_m - F_s * v_sd, axis=1))
    waves = np.sum(u_m**2 + w_s**2, axis=1)
    cums = np.concatenate([[0.0], np.cumsum(waves)])
    in_transit = 0.5 * H * (cums[1:] - cums[np.maximum(np.arange(1, n + 1) - D, 0)])  # the last D samples
    assert np.all(energy_in >= -1e-9)
    np.testing.assert_allclose(energy_in, in_transit, rtol=1e-9, atol=1e-9)
    assert energy_in.max() > 1.0  # energy did flow
    # without the transform (F_md(t) = F_s(t - T), v_sd(t) = v_m(t - T)) the same inputs generate energy
    naive = H * np.cumsum(np.sum(F_s[:-D] * v_m[D:] - F_s[D:] * v_m[:-D], axis=1))
    assert naive.min() < -1.0


@pytest.mark.parametrize("version", VERSIONS)
def test_wave_channel_with_jitter_and_loss_carries_each_wave_to_the_other_side(fmus, version):
    """Niemeyer–Slotine waves, recomputed from the ports: u = (b v + F)/sqrt(2b) from the master side (v_m, F_md),
    u_s, w_s from the slave side (v_sd, F_s) likewise.  The wave the slave receives at t_k is the wave the master
    sent with the sample shown there (the Python model's index: passed at once, later, or held), and backwards
    the same; before the first sample, zero.  At delay 0 with jitter and loss a sample may pass at once one way
    and not the other: all four cases of the zero-delay loop occur."""
    b = 1.3
    p = {"delay": 0.0, "jitter": 2e-9, "loss": 0.3, "seed": 11, "b": b}
    n = 600
    v_m, F_s = random_inputs(n, seed=9)
    F_md, v_sd = run_wave(fmus["wave", version], p, v_m, F_s)
    times = H * np.arange(n)
    r = math.sqrt(2 * b)
    u_m, w_m = (b * v_m + F_md) / r, (b * v_m - F_md) / r
    u_s, w_s = (b * v_sd + F_s) / r, (b * v_sd - F_s) / r
    j_fwd, j_bwd = shown_indices(times, p), shown_indices(times, p, backward=True)
    zero = np.zeros(S)
    np.testing.assert_allclose(u_s, [u_m[j] if j >= 0 else zero for j in j_fwd], rtol=0, atol=1e-12)
    np.testing.assert_allclose(w_m, [w_s[j] if j >= 0 else zero for j in j_bwd], rtol=0, atol=1e-12)
    at_once_fwd, at_once_bwd = np.array(j_fwd) == np.arange(n), np.array(j_bwd) == np.arange(n)
    for case in (at_once_fwd & at_once_bwd, at_once_fwd & ~at_once_bwd, ~at_once_fwd & at_once_bwd):
        assert case.sum() > 50, case.sum()
    assert (~at_once_fwd & ~at_once_bwd).sum() > 50


@pytest.mark.parametrize("version", VERSIONS)
def test_wave_locals_expose_the_waves(fmus, version):
    """The locals u_m, u_s, w_s, w_m of every signal are the waves of the ports (u = (b v + F)/sqrt(2b),
    w = (b v - F)/sqrt(2b)); at delay 0 the sent and received waves are equal, with a delay of 2 steps each is
    the other side's of 2 steps before."""
    b = 2.0
    r = math.sqrt(2 * b)
    for delay, lag in ((0.0, 0), (2 * H, 2)):
        ch = Channel(fmus["wave", version], {"delay": delay, "b": b}).exit()
        v_m, F_s = random_inputs(6, seed=12)
        sent_u, sent_w = [], []
        for k in range(6):
            if k:
                ch.step()
            ch.set({**dict(zip(names("v_m"), v_m[k])), **dict(zip(names("F_s"), F_s[k]))})
            F_md, v_sd = np.array(ch.get(names("F_md"))), np.array(ch.get(names("v_sd")))
            u_m, u_s, w_s, w_m = (np.array(ch.get(names(w))) for w in ("u_m", "u_s", "w_s", "w_m"))
            np.testing.assert_allclose(u_m, (b * v_m[k] + F_md) / r, rtol=0, atol=1e-13)
            np.testing.assert_allclose(w_m, (b * v_m[k] - F_md) / r, rtol=0, atol=1e-13)
            np.testing.assert_allclose(u_s, (b * v_sd + F_s[k]) / r, rtol=0, atol=1e-13)
            np.testing.assert_allclose(w_s, (b * v_sd - F_s[k]) / r, rtol=0, atol=1e-13)
            sent_u.append(u_m)
            sent_w.append(w_s)
            if k >= lag:
                np.testing.assert_allclose(u_s, sent_u[k - lag], rtol=0, atol=1e-13)
                np.testing.assert_allclose(w_m, sent_w[k - lag], rtol=0, atol=1e-13)
            else:
                assert np.all(u_s == 0.0) and np.all(w_m == 0.0)
        ch.close()
