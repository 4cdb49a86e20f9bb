"""Plant-side FMUs of the 1-DOF teleoperator (Eqs. 56, 57, 60, 61, 73–75, 83): conformance, the master and
slave against the exact solution of the mass–spring–damper, the environment and operator forces against their
closed forms, parameter checks, and a closed loop master + operator against the combined ODE.

Closed loop (Gauss–Seidel, master first).  The operator's F_h depends directly on the master acceleration a_m,
while the master has no feedthrough (a_m at t_k belongs to the input F_h held over the previous step).  The
loop therefore carries a one-step lag in the inertial coupling: per step the acceleration error obeys
e_k = −(M_h/M_m) e_{k−1} + O(h), so the scheme is first order in the communication step h (measured below:
the error halves with h) and is stable only for M_h < M_m (also shown below).
"""

from __future__ import annotations

import math
import shutil
from dataclasses import dataclass
from pathlib import Path

import fmpy
import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
from fmpy.model_description import read_model_description
from fmpy.validation import validate_fmu
from fmu_driver import FmuDriver

from modelgen.fmu.build import build_fmu
from modelgen.fmu.teleop import (
    ENVIRONMENTS,
    PROFILES,
    environment_component,
    human_operator_component,
    master_component,
    slave_component,
)

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")

VERSIONS = (2, 3)
ENV_IDS = [(kind, contact) for kind in ENVIRONMENTS for contact in (False, True)]


def _components():
    comps = {f"operator_{p}": human_operator_component(p) for p in PROFILES}
    comps["master"] = master_component()
    comps["slave"] = slave_component()
    comps["master_ft"] = master_component(feedthrough=True)
    comps["slave_ft"] = slave_component(feedthrough=True)
    for kind, contact in ENV_IDS:
        comps[f"environment_{kind}" + ("_contact" if contact else "")] = environment_component(kind, contact=contact)
    return comps


KEYS = list(_components())


@dataclass
class Built:
    path: Path
    unzipped: str


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    out = tmp_path_factory.mktemp("teleop_bodies")
    built = {}
    for key, comp in _components().items():
        for version in VERSIONS:
            path = build_fmu(comp, version, out / f"fmi{version}" / f"{comp.model_identifier}.fmu")
            built[key, version] = Built(path, fmpy.extract(str(path), unzipdir=str(out / f"x{version}" / key)))
    return built


class Sim(FmuDriver):
    """:class:`FmuDriver` left in initialization mode until :meth:`start`; ``get(*names)``."""

    def __init__(self, built: Built, params: dict[str, float] | None = None, name: str = "inst"):
        super().__init__(built.path, params, initialize=False, unzipped=built.unzipped, name=name)

    def start(self) -> Sim:
        self.exit_initialization()
        return self

    def get(self, *names: str) -> np.ndarray:
        return super().get(list(names))

    def step_to(self, t: float) -> None:
        if t > self.t:
            self.step(t - self.t)


# ---------------------------------------------------------------------------------------------------------------
# conformance and model structure


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("key", KEYS)
def test_fmpy_validate(fmus, key, version):
    assert validate_fmu(str(fmus[key, version].path)) == []


@pytest.mark.parametrize("version", VERSIONS)
def test_model_structure_declares_the_feedthrough(fmus, version):
    def outputs(key):
        md = read_model_description(str(fmus[key, version].path))
        assert md.coSimulation.modelIdentifier == "teleop_" + key
        return {u.variable.name: sorted(d.name for d in (u.dependencies or [])) for u in md.outputs}

    for p in PROFILES:
        assert outputs(f"operator_{p}") == {"F_h": ["a_m", "v_m", "x_m"], "F_h_star": []}
    assert outputs("master") == {"x_m": [], "v_m": [], "a_m": []}
    assert outputs("slave") == {"x_s": [], "v_s": [], "a_s": []}
    assert outputs("master_ft") == {"x_m": [], "v_m": [], "a_m": ["F_h", "tau_m"]}
    assert outputs("slave_ft") == {"x_s": [], "v_s": [], "a_s": ["F_e", "tau_s"]}
    for kind, contact in ENV_IDS:
        out = outputs(f"environment_{kind}" + ("_contact" if contact else ""))
        assert out.pop("F_e") == ["a_s", "v_s", "x_s"]
        assert out.pop("in_contact", ["x_s"]) == ["x_s"]
        assert all(deps == [] for deps in out.values()), out
        assert set(out) == {"M_e", "dM_e", "B_e", "K_e"} | ({"active"} if kind == "jumping" else set())


def test_component_arguments_are_checked():
    with pytest.raises(ValueError, match="profile"):
        human_operator_component("square")
    with pytest.raises(ValueError, match="table_points"):
        human_operator_component("table", table_points=1)
    with pytest.raises(ValueError, match="table_points"):
        human_operator_component("sine", table_points=3)
    with pytest.raises(ValueError, match="kind"):
        environment_component("soft")
    for jumps in (0, 1.5, True):
        with pytest.raises(ValueError, match="jumps"):
            environment_component("jumping", jumps=jumps)
    comp = environment_component("jumping", jumps=4, contact=True)
    assert comp.model_identifier == "teleop_environment_jumping_contact"
    names = {v.name for v in comp.variables}
    assert {"t_k[4]", "B_k[5]", "K_k[5]", "x_wall"} <= names and "t_k[5]" not in names
    comp = human_operator_component("table", table_points=6)
    assert {v.name for v in comp.variables} >= {"t_k[6]", "F_k[6]"}


# ---------------------------------------------------------------------------------------------------------------
# master and slave: exact solution of M x'' + B x' + K x = u (u constant)


def exact_msd(M, B, K, u, x0, v0, t):
    """[x, v] at time t via the matrix exponential of the augmented linear system."""
    A = np.array([[0.0, 1.0, 0.0], [-K / M, -B / M, u / M], [0.0, 0.0, 0.0]])
    return (scipy.linalg.expm(A * t) @ np.array([x0, v0, 1.0]))[:2]


BODY = {
    "master": {"s": "m", "ext": "F_h", "sign": 1.0},
    "slave": {"s": "s", "ext": "F_e", "sign": -1.0},
}


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("side", ["master", "slave"])
def test_body_matches_exact_solution(fmus, side, version):
    b, s = BODY[side], BODY[side]["s"]
    M, B, K, x0, v0, tau, F = 1.3, 0.7, 40.0, 0.1, -0.2, 0.5, 0.3
    u = tau + b["sign"] * F
    sim = Sim(fmus[side, version], {f"M_{s}": M, f"B_{s}": B, f"K_{s}": K, "x0": x0, "v0": v0})
    sim.set({f"tau_{s}": tau, b["ext"]: F})
    sim.start()
    err = 0.0
    # uneven communication steps (sub-stepped at <= solver_step = 1 ms)
    for h in [0.01] * 100 + [0.0037] * 100 + [0.02] * 20:
        sim.step(h)
        x, v, a = sim.get(f"x_{s}", f"v_{s}", f"a_{s}")
        xe, ve = exact_msd(M, B, K, u, x0, v0, sim.t)
        err = max(err, abs(x - xe), abs(v - ve))
        assert a == pytest.approx((u - B * v - K * x) / M, rel=0, abs=1e-12)
    sim.close()
    assert sim.t == pytest.approx(1.77)
    assert err < 1e-9, err


@pytest.mark.parametrize("version", VERSIONS)
def test_master_outputs_follow_inputs_in_initialization_only(fmus, version):
    sim = Sim(fmus["master", version], {"M_m": 2.0, "B_m": 1.0, "K_m": 10.0, "x0": 0.2, "v0": 0.5})
    assert sim.get("x_m", "v_m", "a_m") == pytest.approx([0.2, 0.5, (-0.5 - 2.0) / 2.0], abs=1e-15)
    sim.set({"tau_m": 1.0, "F_h": 3.0})
    assert sim.get("a_m")[0] == pytest.approx((4.0 - 0.5 - 2.0) / 2.0, abs=1e-15)
    sim.start()
    sim.step(1e-3)
    before = sim.get("x_m", "v_m", "a_m")
    sim.set({"F_h": -7.0})  # no feedthrough: the outputs stay those of the last step
    assert np.array_equal(sim.get("x_m", "v_m", "a_m"), before)
    sim.close()


# ---------------------------------------------------------------------------------------------------------------
# environment: F_e = M_e a_s + (dM_e +) B_e v_s + K_e (x_s - x_wall)

ENV_PARAMS = {
    "constant": {"M0": 0.4, "B0": 15.0, "K0": 900.0},
    "jumping": {
        "M0": 0.4,
        "t_k[1]": 0.3,
        "t_k[2]": 0.75,
        "B_k[1]": 5.0,
        "B_k[2]": 40.0,
        "B_k[3]": 15.0,
        "K_k[1]": 200.0,
        "K_k[2]": 1500.0,
        "K_k[3]": 600.0,
    },
    "smooth": {
        "M0": 0.5,
        "M1": 0.2,
        "omega_M": 5.0,
        "B0": 10.0,
        "B1": 4.0,
        "omega_B": 3.0,
        "K0": 800.0,
        "K1": 250.0,
        "omega_K": 7.0,
    },
}
X_WALL = 0.05


def env_expected(kind, contact, p, t, x, v, a):
    """(F_e, M_e, dM_e, B_e, K_e, active) from the paper's formulas."""
    active = 0
    if kind == "constant":
        M, dM, B, K = p["M0"], 0.0, p["B0"], p["K0"]
    elif kind == "jumping":
        times = [p["t_k[1]"], p["t_k[2]"]]
        active = 1 + sum(t >= tk for tk in times)
        M, dM, B, K = p["M0"], 0.0, p[f"B_k[{active}]"], p[f"K_k[{active}]"]
    else:
        M = p["M0"] + p["M1"] * math.sin(p["omega_M"] * t)
        dM = p["M1"] * p["omega_M"] * math.cos(p["omega_M"] * t)
        B = p["B0"] + p["B1"] * math.sin(p["omega_B"] * t)
        K = p["K0"] + p["K1"] * math.sin(p["omega_K"] * t)
    F = M * a + (dM + B) * v + K * (x - X_WALL)  # Eq. (83) split: slave M_s x'' + ... = tau_s - F_e
    if contact and not x > X_WALL:
        F = 0.0
    return F, M, dM, B, K, active


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("kind,contact", ENV_IDS)
def test_environment_force_equals_formula(fmus, kind, contact, version):
    key = f"environment_{kind}" + ("_contact" if contact else "")
    p = ENV_PARAMS[kind]
    sim = Sim(fmus[key, version], {**p, "x_wall": X_WALL}).start()
    rng = np.random.default_rng(7)
    times = sorted({*np.round(rng.uniform(0.0, 1.2, 25), 6).tolist(), 0.3 - 1e-7, 0.3, 0.3 + 1e-7, 0.75 - 1e-7, 0.75})
    names = ["F_e", "M_e", "dM_e", "B_e", "K_e"] + (["active"] if kind == "jumping" else [])
    zero_force, active = set(), set()
    for t in times:
        sim.step_to(t)
        for x in (X_WALL + 0.02 * rng.uniform(-1, 1), X_WALL - 0.01, X_WALL + 0.013):
            v, a = rng.uniform(-1, 1), rng.uniform(-5, 5)
            sim.set({"x_s": x, "v_s": v, "a_s": a})
            got = sim.get(*names)
            want = env_expected(kind, contact, p, sim.t, x, v, a)
            np.testing.assert_allclose(got, want[: len(names)], rtol=1e-14, atol=1e-12)
            if contact:
                assert sim.get("in_contact")[0] == (1.0 if x > X_WALL else 0.0)
            zero_force.add(bool(got[0] == 0.0))
            if kind == "jumping":
                active.add(int(got[5]))
    if contact:
        assert zero_force == {True, False}  # both in and out of contact
    if kind == "jumping":
        assert active == {1, 2, 3}
    sim.close()


@pytest.mark.parametrize("version", VERSIONS)
def test_jumping_environment_switches_at_the_switching_times(fmus, version):
    p = ENV_PARAMS["jumping"]
    sim = Sim(fmus["environment_jumping", version], p).start()
    sim.set({"x_s": 0.01, "v_s": 0.2, "a_s": 0.0})
    values = []
    for t in (0.3 - 1e-9, 0.3, 0.75 - 1e-9, 0.75, 1.0):
        sim.step_to(t)
        values.append(sim.get("B_e", "K_e", "active", "F_e"))
    sim.close()
    values = np.array(values)
    np.testing.assert_array_equal(values[:, 2], [1, 2, 2, 3, 3])
    np.testing.assert_array_equal(values[:, 0], [5.0, 40.0, 40.0, 15.0, 15.0])
    np.testing.assert_array_equal(values[:, 1], [200.0, 1500.0, 1500.0, 600.0, 600.0])
    np.testing.assert_allclose(values[:, 3], values[:, 0] * 0.2 + values[:, 1] * 0.01, rtol=1e-15)


# ---------------------------------------------------------------------------------------------------------------
# operator: F_h = F_h*(t) - (M_h a_m + B_h v_m + K_h x_m)

OP_PARAMS = {
    "step": {"t_start": 0.25, "amplitude": 3.0},
    "ramp": {"t_start": 0.25, "slope": -2.5},
    "sine": {"t_start": 0.25, "amplitude": 1.5, "frequency": 2.0},
    "chirp": {"t_start": 0.25, "amplitude": 1.5, "f0": 0.5, "f1": 4.0, "duration": 1.0},
    "table": {
        "t_k[1]": 0.2,
        "t_k[2]": 0.5,
        "t_k[3]": 1.1,
        "t_k[4]": 1.6,
        "F_k[1]": 0.0,
        "F_k[2]": 2.0,
        "F_k[3]": -1.0,
        "F_k[4]": 0.5,
    },
}
HUMAN = {"M_h": 0.8, "B_h": 6.0, "K_h": 120.0}


def desired_force(profile, p, t):
    """F_h*(t): closed forms; the chirp phase is the integral of its instantaneous frequency."""
    if profile == "table":
        ts = [p[f"t_k[{k}]"] for k in range(1, 5)]
        return float(np.interp(t, ts, [p[f"F_k[{k}]"] for k in range(1, 5)]))
    s = t - p["t_start"]
    if s < 0:
        return 0.0
    if profile == "step":
        return p["amplitude"]
    if profile == "ramp":
        return p["slope"] * s
    if profile == "sine":
        return p["amplitude"] * math.sin(2 * math.pi * p["frequency"] * s)

    def freq(r):
        return p["f0"] + (p["f1"] - p["f0"]) * min(r, p["duration"]) / p["duration"]

    D = p["duration"]  # the sweep [0, D] and the constant tail, integrated piece by piece
    cycles = scipy.integrate.quad(freq, 0.0, min(s, D))[0] + (scipy.integrate.quad(freq, D, s)[0] if s > D else 0.0)
    return p["amplitude"] * math.sin(2 * math.pi * cycles)


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("profile", PROFILES)
def test_operator_force_equals_closed_form(fmus, profile, version):
    p = OP_PARAMS[profile]
    sim = Sim(fmus[f"operator_{profile}", version], {**HUMAN, **p}).start()
    rng = np.random.default_rng(3)
    times = sorted({*np.round(rng.uniform(0.0, 2.0, 40), 6).tolist(), 0.25, 0.2, 0.5, 1.1, 1.6, 1.25, 1.9})
    stars = []
    for t in times:
        sim.step_to(t)
        x, v, a = rng.uniform(-0.1, 0.1), rng.uniform(-1, 1), rng.uniform(-10, 10)
        sim.set({"x_m": x, "v_m": v, "a_m": a})
        F_h, F_star = sim.get("F_h", "F_h_star")
        want = desired_force(profile, p, sim.t)
        assert F_star == pytest.approx(want, rel=0, abs=1e-12), (profile, sim.t)
        assert F_h == pytest.approx(want - (HUMAN["M_h"] * a + HUMAN["B_h"] * v + HUMAN["K_h"] * x), rel=0, abs=1e-12)
        stars.append(F_star)
    sim.close()
    assert np.ptp(stars) > 1.0  # the profile is exercised


# ---------------------------------------------------------------------------------------------------------------
# parameter checks at initialization


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize(
    "key,bad",
    [
        ("master", {"M_m": 0.0}),
        ("slave", {"B_s": -1.0}),
        ("slave", {"solver_step": 0.0}),
        ("operator_step", {"K_h": -1.0}),
        ("operator_chirp", {"duration": 0.0}),
        ("operator_table", {"t_k[3]": 0.5}),
        ("environment_constant", {"K0": -5.0}),
        ("environment_jumping", {"t_k[2]": 1.0, "t_k[1]": 1.0}),
        ("environment_jumping_contact", {"B_k[2]": -1.0}),
        ("environment_smooth", {"M0": 0.1, "M1": 0.2}),
    ],
)
def test_bad_parameters_fail_initialization(fmus, key, bad, version):
    sim = Sim(fmus[key, version])
    sim.set(bad)
    with pytest.raises(FMICallException) as err:
        sim.fmu.exitInitializationMode()
    assert err.value.status == 3
    with pytest.raises(FMICallException):  # Terminate is refused after an error (FMI 2 and 3)
        sim.fmu.terminate()
    sim.fmu.freeInstance()


# ---------------------------------------------------------------------------------------------------------------
# closed loop master + operator (Gauss–Seidel, master first) against the combined ODE

LOOP = {"M_m": 1.0, "B_m": 2.0, "K_m": 0.0, "x0": 0.05, "v0": 0.0}
LOOP_OP = {"M_h": 0.3, "B_h": 5.0, "K_h": 50.0, "amplitude": 2.0, "frequency": 1.0, "t_start": 0.0}
T_LOOP = 2.0


def closed_loop(fmus, version, h, master=None, operator=None):
    """x_m at the communication points of the co-simulation with step h."""
    m = Sim(fmus["master", version], {**LOOP, **(master or {})}, name="master")
    o = Sim(fmus["operator_sine", version], {**LOOP_OP, **(operator or {})}, name="operator")

    def exchange():
        x, v, a = m.get("x_m", "v_m", "a_m")
        o.set({"x_m": x, "v_m": v, "a_m": a})
        m.set({"F_h": o.get("F_h")[0]})
        return x

    for _ in range(60):  # the initial loop through a_m: a contraction with factor M_h / M_m in init mode
        exchange()
    m.start()
    o.start()
    xs = [exchange()]
    for _ in range(round(T_LOOP / h)):
        m.step(h)  # with F_h(t_k) held
        o.step(h)
        xs.append(exchange())  # F_h(t_k+1) from the master state at t_k+1 (and a_m with F_h(t_k): the lag)
    m.close()
    o.close()
    return np.array(xs)


def combined_ode(times):
    M = LOOP["M_m"] + LOOP_OP["M_h"]
    B = LOOP["B_m"] + LOOP_OP["B_h"]
    K = LOOP["K_m"] + LOOP_OP["K_h"]
    A, f = LOOP_OP["amplitude"], LOOP_OP["frequency"]

    def rhs(t, y):
        return [y[1], (A * math.sin(2 * math.pi * f * t) - B * y[1] - K * y[0]) / M]

    sol = scipy.integrate.solve_ivp(
        rhs, (0.0, times[-1]), [LOOP["x0"], LOOP["v0"]], method="DOP853", t_eval=times, rtol=1e-12, atol=1e-14
    )
    return sol.y[0]


@pytest.mark.parametrize("version", VERSIONS)
def test_closed_loop_master_operator_converges_first_order(fmus, version):
    errors = []
    for h in (4e-3, 2e-3, 1e-3):
        xs = closed_loop(fmus, version, h)
        times = h * np.arange(xs.size)
        errors.append(np.abs(xs - combined_ode(times)).max())
    ratios = [errors[0] / errors[1], errors[1] / errors[2]]
    # first order (one-step lag of a_m and the ZOH of F_h): the error halves with the step
    assert all(1.9 < r < 2.1 for r in ratios), (errors, ratios)  # measured 2.004, 2.002
    assert errors[2] < 1e-4, errors  # measured 8.4e-5 m at 1 ms, against a response of ~5 cm
    assert np.abs(combined_ode(np.linspace(0, T_LOOP, 201))).max() > 0.02


def test_closed_loop_is_unstable_for_a_heavier_operator(fmus):
    """The explicit inertial coupling through a_m multiplies the acceleration error by −M_h/M_m per step."""
    assert np.abs(closed_loop(fmus, 3, 1e-3, operator={"M_h": 0.99})).max() < 0.1  # M_m = 1: still stable
    assert np.abs(closed_loop(fmus, 3, 1e-3, operator={"M_h": 1.01})).max() > 1.0  # grows
    with pytest.raises(FMICallException):  # the master rejects the non-finite state it runs into
        closed_loop(fmus, 3, 1e-3, operator={"M_h": 1.5})


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("side", ["master", "slave"])
def test_feedthrough_body_acceleration_follows_the_inputs(fmus, side, version):
    """teleop_*_ft: a = (tau ± F − B v − K x)/M of the current state under the inputs just set, also between
    steps; the state itself is that of the plain body (same RK4)."""
    s, ext, sign = ("m", "F_h", 1.0) if side == "master" else ("s", "F_e", -1.0)
    p = {f"M_{s}": 2.0, f"B_{s}": 1.0, f"K_{s}": 10.0, "x0": 0.2, "v0": 0.5}
    ft, plain = Sim(fmus[f"{side}_ft", version], p), Sim(fmus[side, version], p)
    for sim in (ft, plain):
        sim.set({f"tau_{s}": 1.0, ext: 3.0})
        sim.start()
        sim.step(1e-3)
    x, v, a = ft.get(f"x_{s}", f"v_{s}", f"a_{s}")
    assert np.array_equal(plain.get(f"x_{s}", f"v_{s}", f"a_{s}"), [x, v, a])  # same state, same input so far
    ft.set({ext: -7.0})
    assert ft.get(f"a_{s}")[0] == pytest.approx((1.0 + sign * -7.0 - 1.0 * v - 10.0 * x) / 2.0, rel=1e-14)
    ft.close()
    plain.close()


def test_solved_inertial_loop_converges_for_a_heavy_operator(fmus, tmp_path):
    """Operator (M_h = 3 M_m) on teleop_master_ft with the loop a_m -> F_h -> a_m solved by the co-simulation
    master (Newton): stable and first order to the combined ODE, where the explicit coupling diverges
    (test_closed_loop_is_unstable_for_a_heavier_operator)."""
    import yaml

    import cosim

    heavy = {**LOOP_OP, "M_h": 3.0}
    errors = []
    for h in (2e-3, 1e-3):
        doc = {
            "name": "heavy",
            "step": h,
            "stop_time": T_LOOP,
            "loop_iterations": 10,
            "components": {
                "master": {"fmu": str(fmus["master_ft", 2].path), "parameters": LOOP},
                "operator": {"fmu": str(fmus["operator_sine", 2].path), "parameters": heavy},
            },
            "connections": [
                ["master.x_m", "operator.x_m"],
                ["master.v_m", "operator.v_m"],
                ["master.a_m", "operator.a_m"],
                ["operator.F_h", "master.F_h"],
            ],
        }
        path = tmp_path / f"heavy_{h}.yaml"
        path.write_text(yaml.safe_dump(doc))
        r = cosim.run(cosim.load_system(path))
        M, B, K = LOOP["M_m"] + heavy["M_h"], LOOP["B_m"] + heavy["B_h"], LOOP["K_m"] + heavy["K_h"]
        A, f = heavy["amplitude"], heavy["frequency"]

        def rhs(t, y, A=A, f=f, B=B, K=K, M=M):
            return [y[1], (A * math.sin(2 * math.pi * f * t) - B * y[1] - K * y[0]) / M]

        sol = scipy.integrate.solve_ivp(
            rhs,
            (0.0, T_LOOP),
            [LOOP["x0"], LOOP["v0"]],
            method="DOP853",
            t_eval=r.time,
            rtol=1e-12,
            atol=1e-14,
        )
        errors.append(np.abs(r["master.x_m"] - sol.y[0]).max())
        # at every communication point the hand and the master share the acceleration: F_h is consistent
        Fh = A * np.sin(2 * np.pi * f * r.time) - (heavy["M_h"] * r["master.a_m"] + heavy["B_h"] * r["master.v_m"])
        Fh -= heavy["K_h"] * r["master.x_m"]
        np.testing.assert_allclose(r["operator.F_h"], Fh, atol=1e-9)
    assert errors[1] < 1e-3 and 1.8 < errors[0] / errors[1] < 2.2, errors


@pytest.mark.parametrize("version", VERSIONS)
def test_terminate_follows_the_state_machine(fmus, version):
    """FMI 2 (slaveInitialized) and FMI 3 (Step Mode): Terminate is allowed after initialization only; in
    Initialization Mode and after an error it is refused with fmi2Error/fmi3Error and a log message, and Reset
    brings the instance back."""
    messages = []

    def collect(*args):
        messages.append(args[-1].decode() if isinstance(args[-1], bytes) else str(args[-1]))

    built = fmus["master", version]
    md = read_model_description(str(built.path))
    cls = FMU3Slave if version == 3 else FMU2Slave
    fmu = cls(
        guid=md.guid, unzipDirectory=built.unzipped, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="m"
    )
    if version == 3:
        fmu.instantiate(logMessage=lambda _env, _status, _cat, message: collect(message))
        fmu.enterInitializationMode(startTime=0.0)
    else:
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
    with pytest.raises(FMICallException) as err:
        fmu.terminate()
    assert err.value.status == 3
    with pytest.raises(FMICallException):  # an error puts the instance in the error state: only Reset/Free now
        fmu.exitInitializationMode()
    fmu.reset()
    if version == 3:
        fmu.enterInitializationMode(startTime=0.0)
    else:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    with pytest.raises(FMICallException):
        fmu.exitInitializationMode()  # a call in the wrong state: error state
    with pytest.raises(FMICallException):
        fmu.terminate()
    fmu.reset()
    if version == 3:
        fmu.enterInitializationMode(startTime=0.0)
    else:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    fmu.terminate()
    fmu.freeInstance()
    if version == 3:
        assert any("Terminate must not be called in state" in m for m in messages), messages
