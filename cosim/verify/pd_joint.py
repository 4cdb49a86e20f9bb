"""Independent-joint PD control of a DC-motor-driven robot (Eqs. 45–50), co-simulated and judged by linear theory.

The robot's FMU ``<robot>_plant_voltage`` (armature voltages in, motor angles out; Eq. 50 with
u_k = K_mk/(r_k R_k) V_ak) is closed by ``<robot>_pd_motor`` (Eq. 47, V_a = K_p (θ_d − θ_m) − K_d θ̇_m).  The
robot starts at rest in the equilibrium of one set point and the set point steps by Δθ at t = 0.  The
predictions come from the robot's model (``modelgen linearize``: D(q), φ(q), ∂φ/∂q, the motor constants and the
CasADi Jacobians A, B_V of the forward dynamics):

* **Eq. (49)**, each joint alone: J_eff,k = J_mk + r_k² d_kk(q), B_eff,k = B_mk + K_bk K_mk/R_k, K̄_k = K_mk/R_k,
  Ω_k(s) = J_eff s² + (B_eff + K̄ K_d) s + K̄ K_p (Eq. 48) and
  e_k(s) = (J_eff s² + (B_eff + K̄ K_d) s)/Ω_k · Δθ_k/s + r_k/Ω_k · Δd̄_k/s, the disturbance d̄_k of Eq. (46) (at
  rest: gravity φ_k) stepping by Δd̄ = φ_k(q_end) − φ_k(q_start); python-control's response of the transfer
  functions, and the same loop sampled with the macro step (zero-order hold: c2d).
* **The steady-state error** e_ss,k = + r_k d̄_k/(K̄_k K_pk) (ERRATA's sign, e = θ_d − θ_m) with d̄_k = φ_k(q_ss) at
  the equilibrium q_ss itself, which solves K̄ K_p (θ_d − q/r) = r φ(q) (Newton on the model; exact, no
  linearisation error).
* **The coupled linear model**: A, B_V of the generated forward dynamics at q_ss (CasADi AD), the PD closed
  around it and sampled with the macro step: x̃_{k+1} = (Φ − Γ K) x̃_k.  It predicts the co-simulation to
  second order in the step Δθ (the sampled linear loop is exact for the sampled-data system; RK4 inside a step
  errs by O((ω h)⁵)); what it adds to Eq. (49) is the coupling that Eq. (49) neglects (off-diagonal D, ∂φ/∂q).
* **Large gear reduction**: the coupling enters relative to J_eff like r² d_kj / (J_m + r² d_kk), so the
  deviation of the co-simulation from (sampled) Eq. (49) shrinks as r does — swept over r with the gains
  retuned to the same bandwidth.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import control as ct
import numpy as np

from .check import Check, Context, Group, at_least, at_most, close, relative
from .figures import pyplot, save
from .robot_model import operating_point
from .systems import simulate

H = 1e-3  # macro step [s]
BANDWIDTH = 20.0  # ω_n of the tuned loops [rad/s]: both roots of Eq. (48) at −ω_n (ω_n h = 0.02)


@dataclass(frozen=True)
class Joint:
    """The SISO motor loop of Eq. (45) of one joint, with its PD gains (Eq. 47)."""

    J_eff: float
    B_eff: float
    K_bar: float
    r: float
    Kp: float
    Kd: float

    def omega(self) -> ct.TransferFunction:
        """Ω(s) of Eq. (48)."""
        return ct.tf([self.J_eff, self.B_eff + self.K_bar * self.Kd, self.K_bar * self.Kp], [1.0])


def joints(op: dict, Kp: np.ndarray | None = None, Kd: np.ndarray | None = None) -> list[Joint]:
    """The joints' loops at the operating point ``op`` (``modelgen linearize``); without gains: tuned so that both
    roots of Ω are at −BANDWIDTH (K_p = J_eff ω²/K̄, K_d = (2 J_eff ω − B_eff)/K̄)."""
    out = []
    for k, m in enumerate(op["motors"]):
        J_eff = m["Jm"] + m["r"] ** 2 * op["D"][k, k]
        B_eff = m["Bm"] + m["Kb"] * m["Km"] / m["R"]
        K_bar = m["Km"] / m["R"]
        kp = J_eff * BANDWIDTH**2 / K_bar if Kp is None else float(Kp[k])
        kd = max(0.0, 2 * J_eff * BANDWIDTH - B_eff) / K_bar if Kd is None else float(Kd[k])
        out.append(Joint(J_eff, B_eff, K_bar, m["r"], kp, kd))
    return out


def equilibrium(robot: Path, theta_d: np.ndarray, loops: list[Joint], overrides: dict) -> tuple[np.ndarray, dict]:
    """(q_ss, the operating point there): K̄ K_p (θ_d − q/r) = r φ(q) solved by Newton on the model (∂φ/∂q by AD)."""
    r = np.array([j.r for j in loops])
    gain = np.array([j.K_bar * j.Kp for j in loops])
    q = r * theta_d
    for _ in range(20):
        op = operating_point(robot, q, overrides)
        residual = gain * (theta_d - q / r) - r * op["phi"]
        jac = -np.diag(gain / r) - np.diag(r) @ op["dphi_dq"]
        step = np.linalg.solve(jac, -residual)
        q = q + step
        if np.max(np.abs(step)) < 1e-14:  # op was evaluated 1e-14 away: φ there differs by ~1e-13 relative
            return q, op
    raise RuntimeError(f"{robot.name}: no equilibrium of the PD loop found near r theta_d = {r * theta_d}")


def eq49_continuous(j: Joint, dtheta: float, ddbar: float, t: np.ndarray) -> np.ndarray:
    """ẽ(t) of Eq. (49) for a step Δθ of the set point and a step Δd̄ of the disturbance (python-control)."""
    s = ct.tf("s")
    omega = j.omega()
    reference = (j.J_eff * s**2 + (j.B_eff + j.K_bar * j.Kd) * s) / omega
    disturbance = j.r / omega
    return (dtheta * ct.step_response(reference, t).outputs + ddbar * ct.step_response(disturbance, t).outputs).reshape(
        -1
    )


def eq49_sampled(j: Joint, dtheta: float, ddbar: float, steps: int, h: float = H) -> np.ndarray:
    """ẽ_k of the same SISO loop with V held over each macro step (the plant of Eq. 45 discretised by c2d, ZOH)."""
    plant = ct.ss(
        [[0.0, 1.0], [0.0, -j.B_eff / j.J_eff]], [[0.0, 0.0], [j.K_bar / j.J_eff, -j.r / j.J_eff]], np.eye(2), 0
    )
    d = ct.c2d(plant, h, "zoh")
    Phi, Gamma = np.asarray(d.A), np.asarray(d.B)
    x = np.zeros(2)  # θ̃, θ̃' from the initial equilibrium
    e = np.empty(steps + 1)
    for k in range(steps + 1):
        e[k] = dtheta - x[0]
        V = j.Kp * (dtheta - x[0]) - j.Kd * x[1]  # the increment over the initial equilibrium's voltage
        x = Phi @ x + Gamma @ np.array([V, ddbar])
    return e


def coupled_sampled(op_end: dict, loops: list[Joint], x0: np.ndarray, steps: int, h: float = H) -> np.ndarray:
    """q̃_k (steps + 1, n) of the coupled linear loop at q_ss: A, B_V from CasADi, the PD of Eq. (47) on θ = q/r,
    sampled with the macro step (ZOH), from the deviation x̃_0 = [q_start − q_ss; 0]."""
    n = len(loops)
    r = np.array([j.r for j in loops])
    d = ct.c2d(ct.ss(op_end["A"], op_end["B_voltage"], np.eye(2 * n), 0), h, "zoh")
    K = np.hstack([np.diag([j.Kp for j in loops] / r), np.diag([j.Kd for j in loops] / r)])
    closed = np.asarray(d.A) - np.asarray(d.B) @ K
    x = np.asarray(x0, dtype=float)
    out = np.empty((steps + 1, n))
    for k in range(steps + 1):
        out[k] = x[:n]
        x = closed @ x
    return out


def settling_steps(op_end: dict, loops: list[Joint], h: float = H, decay: float = 1e-10) -> int:
    """Macro steps until the slowest mode of the coupled sampled loop has decayed by ``decay`` (at most 20 s)."""
    n = len(loops)
    r = np.array([j.r for j in loops])
    d = ct.c2d(ct.ss(op_end["A"], op_end["B_voltage"], np.eye(2 * n), 0), h, "zoh")
    K = np.hstack([np.diag([j.Kp for j in loops] / r), np.diag([j.Kd for j in loops] / r)])
    rho = max(abs(np.linalg.eigvals(np.asarray(d.A) - np.asarray(d.B) @ K)))
    if not rho < 1.0:
        raise RuntimeError(f"the sampled PD loop is unstable (spectral radius {rho:.6f})")
    return int(min(np.ceil(np.log(decay) / np.log(rho)) * 1.5, 20.0 / h))


@dataclass
class StepRun:
    """One set-point step: its predictions and the co-simulated errors."""

    name: str
    loops: list[Joint]
    theta_start: np.ndarray
    theta_end: np.ndarray
    q_start: np.ndarray
    q_end: np.ndarray
    op_start: dict
    op_end: dict
    t: np.ndarray
    e: np.ndarray  # co-simulated e = θ_d − θ_m, (steps + 1, n)

    @property
    def dtheta(self) -> np.ndarray:
        return self.theta_end - self.theta_start

    @property
    def e_start(self) -> np.ndarray:
        """The error of the initial equilibrium, r d̄/(K̄ K_p) there."""
        return self.theta_start - self.q_start / np.array([j.r for j in self.loops])

    def eq49(self, sampled: bool) -> np.ndarray:
        """e_k(t) by Eq. (49) per joint (continuous, or sampled with the macro step)."""
        ddbar = self.op_end["phi"] - self.op_start["phi"]
        cols = []
        for k, j in enumerate(self.loops):
            if sampled:
                de = eq49_sampled(j, self.dtheta[k], ddbar[k], len(self.t) - 1)
            else:
                de = eq49_continuous(j, self.dtheta[k], ddbar[k], self.t)
            cols.append(self.e_start[k] + de)
        return np.column_stack(cols)

    def coupled(self) -> np.ndarray:
        """e_k(t) of the coupled sampled linear model."""
        n = len(self.loops)
        x0 = np.concatenate([self.q_start - self.q_end, np.zeros(n)])
        qt = coupled_sampled(self.op_end, self.loops, x0, len(self.t) - 1)
        return self.theta_end - (self.q_end + qt) / np.array([j.r for j in self.loops])


def step_run(
    ctx: Context, robot: str, q_start_ref: np.ndarray, dq: np.ndarray, overrides: dict | None = None, tag: str = ""
) -> StepRun:
    """Co-simulate the step of the set point from r θ_start = ``q_start_ref`` by ``dq`` (joint space) and compute
    the equilibria at both ends.  Gains tuned at the start (BANDWIDTH); ``overrides``: plant parameters (e.g. the
    gear ratios ``<joint>_r``), the model evaluated with the same values."""
    overrides = dict(overrides or {})
    path = ctx.robots / f"{robot}.yaml"
    op0 = operating_point(path, q_start_ref, overrides)
    loops = joints(op0)
    r = np.array([j.r for j in loops])
    theta_start, theta_end = q_start_ref / r, (q_start_ref + dq) / r
    q_start, op_start = equilibrium(path, theta_start, loops, overrides)
    q_end, op_end = equilibrium(path, theta_end, loops, overrides)
    steps = settling_steps(op_end, loops)
    n = len(loops)
    plant = {f"q0[{k + 1}]": float(q_start[k]) for k in range(n)} | overrides
    ctl = {}
    for k, j in enumerate(loops):
        ctl |= {f"Kp[{k + 1}]": j.Kp, f"Kd[{k + 1}]": j.Kd, f"theta_d[{k + 1}]": float(theta_end[k])}
    connections = []
    for k in range(1, n + 1):
        connections += [
            [f"plant.theta_m[{k}]", f"controller.theta_m[{k}]"],
            [f"plant.thetad_m[{k}]", f"controller.thetad_m[{k}]"],
            [f"controller.V_a[{k}]", f"plant.V_a[{k}]"],
        ]
    components = {
        "plant": {"fmu": f"{robot}/fmi2/{robot}_plant_voltage.fmu", "parameters": plant},
        "controller": {"fmu": f"{robot}/fmi2/{robot}_pd_motor.fmu", "parameters": ctl},
    }
    record = [f"controller.e[{k}]" for k in range(1, n + 1)]
    result = simulate(ctx, f"pd_joint_{robot}{tag}", components, connections, H, steps * H, record=record)
    e = np.column_stack([result[name] for name in record])
    return StepRun(f"{robot}{tag}", loops, theta_start, theta_end, q_start, q_end, op_start, op_end, result.time, e)


def _peak(x: np.ndarray) -> float:
    return float(np.max(np.abs(x)))


def _steady_state_checks(run: StepRun) -> list[Check]:
    predicted = [j.r * run.op_end["phi"][k] / (j.K_bar * j.Kp) for k, j in enumerate(run.loops)]
    scale = max(abs(p) for p in predicted)  # a joint without gravity load has e_ss = 0: judged on the others' scale
    return [
        close(
            f"pd_joint.{run.name}.steady_state[{k + 1}]",
            "e_ss = + r d̄/(K̄ K_p), d̄ = φ(q_ss) (Eq. 49, ERRATA sign)",
            run.e[-1, k],
            p,
            1e-6 * max(abs(p), scale),
            "1e-6 relative: the sampled loop's equilibrium is the continuous one, and the run lasts until its "
            "slowest mode decayed by 1e-10",
            "rad",
        )
        for k, p in enumerate(predicted)
    ]


def _transient_scale(e: np.ndarray) -> float:
    """The largest transient of any joint (max |e − e_final|): the scale the joints' deviations are judged on."""
    return max(_peak(e[:, k] - e[-1, k]) for k in range(e.shape[1]))


def _eq49_checks(run: StepRun, figure: str = "") -> list[Check]:
    """Eq. (49) against the co-simulation, with the bound the neglected coupling and the macro step give."""
    out = []
    cont, samp, coup = run.eq49(False), run.eq49(True), run.coupled()
    dq = np.max(np.abs(run.q_end - run.q_start))
    scale = _transient_scale(cont)
    for k in range(len(run.loops)):
        measured = _peak(run.e[:, k] - cont[:, k]) / scale
        coupling = _peak(coup[:, k] - samp[:, k]) / scale  # what the coupled linear model adds to sampled Eq. (49)
        sampling = _peak(samp[:, k] - cont[:, k]) / scale  # zero-order hold against the continuous loop
        bound = coupling + sampling + dq
        out.append(
            at_most(
                f"pd_joint.{run.name}.eq49[{k + 1}]",
                "the joint error follows Eq. (49), coupling treated as a disturbance",
                measured,
                bound,
                f"neglected coupling {coupling:.2g} + macro step {sampling:.2g} (both from the linear models) + "
                f"linearisation O(|Δq|) = {dq:.2g}; relative to the largest joint transient",
                figure=figure,
            )
        )
    return out


def _coupled_check(run: StepRun) -> tuple[float, float]:
    """(max |e_cosim − e_coupled| over the transient, the transient's size), all joints."""
    coup = run.coupled()
    return _peak(run.e - coup), _peak(coup - coup[-1])


def _figure(ctx: Context, run: StepRun, name: str) -> str:
    path, ref = ctx.figure(name)
    if path is None:
        return ""
    plt = pyplot()

    cont, coup = run.eq49(False), run.coupled()
    n = len(run.loops)
    fig, axes = plt.subplots(n, 1, figsize=(8, 2.2 * n + 0.8), sharex=True, squeeze=False)
    T = min(run.t[-1], 8.0 / BANDWIDTH * 2)
    mask = run.t <= T
    every = max(1, int(mask.sum() // 60))
    for k, ax in enumerate(axes[:, 0]):
        ax.plot(run.t[mask], cont[mask, k], "-", color="C0", label="Eq. (49), each joint alone")
        ax.plot(run.t[mask], coup[mask, k], "--", color="C2", label="coupled linear model (CasADi A, B), sampled")
        ax.plot(run.t[mask][::every], run.e[mask, k][::every], "o", ms=3, color="C3", label="co-simulation")
        ax.set_ylabel(f"e{k + 1} = θd − θm [rad]")
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=8, loc="best")
    axes[-1, 0].set_xlabel("t [s]")
    fig.suptitle(f"{run.name}: set-point step, motor-angle PD (Eq. 47)", fontsize=10)
    fig.tight_layout()
    save(fig, path)
    return ref


def _steps(ctx: Context, robot: str, q_ref: list[float], dq: list[float]) -> list[Check]:
    run = step_run(ctx, robot, np.array(q_ref), np.array(dq))
    figure = _figure(ctx, run, f"pd_joint_{robot}.png")
    checks = _steady_state_checks(run) + _eq49_checks(run, figure)
    # the coupled linear model: second order in the step (halve it: the deviation falls by 4)
    half = step_run(ctx, robot, np.array(q_ref), np.array(dq) / 2, tag="_half")
    dev, size = _coupled_check(run)
    dev_half, _ = _coupled_check(half)
    checks.append(
        close(
            f"pd_joint.{robot}.coupled_second_order",
            "the coupled linearisation (CasADi) predicts the step to second order in its size: halving it divides "
            "the deviation by 4",
            dev / max(dev_half, 1e-300),
            4.0,
            1.0,
            "Richardson: the ratio is 4 + O(Δ); the sampled linear loop is exact for the sampled-data system",
        )
    )
    checks.append(
        at_most(
            f"pd_joint.{robot}.coupled_deviation",
            "co-simulation against the coupled sampled linear model, relative to the transient",
            dev / max(size, 1e-300),
            float(np.max(np.abs(dq))),
            "a linearisation errs by O(|Δq|) relative to the response it linearises",
        )
    )
    # the off-diagonal coupling that Eq. (49) neglects: the response of each joint to the others' steps, where
    # the linear model predicts one of at least 1 % of the largest transient (a smaller one is second order)
    coup = run.coupled()
    scale = _transient_scale(coup)
    for k in range(len(run.loops)):
        if dq[k] == 0.0 and _peak(coup[:, k] - coup[-1, k]) >= 0.01 * scale:
            measured = _peak(run.e[:, k] - run.e[-1, k])
            checks.append(
                relative(
                    f"pd_joint.{robot}.cross_coupling[{k + 1}]",
                    "a joint whose set point does not move still moves: the coupling Eq. (49) neglects",
                    measured,
                    _peak(coup[:, k] - coup[-1, k]),
                    2 * float(np.max(np.abs(dq))),
                    "the coupled linear model predicts it to O(|Δq|) relative (2 |Δq|)",
                    "rad",
                )
            )
    return checks


def _gear_sweep(ctx: Context, robot: str, factors: list[float]) -> list[Check]:
    """The deviation from the sampled Eq. (49) against the gear ratio (all joints' r scaled by a factor)."""
    base = operating_point(ctx.robots / f"{robot}.yaml", [0.3, 0.4])
    names = [f"{m['joint']}_r" for m in base["motors"]]
    r0 = np.array([m["r"] for m in base["motors"]])
    rs, measured, predicted = [], [], []
    for i, f in enumerate(factors):
        overrides = {name: float(r * f) for name, r in zip(names, r0)}
        run = step_run(ctx, robot, np.array([0.3, 0.4]), np.array([0.02, 0.0]), overrides, tag=f"_gear{i + 1}")
        samp, coup = run.eq49(True), run.coupled()
        scale = _peak(samp[:, 0] - samp[-1, 0])
        rs.append(float(r0[0] * f))
        measured.append(_peak(run.e[:, 0] - samp[:, 0]) / scale)
        predicted.append(_peak(coup[:, 0] - samp[:, 0]) / scale)
    slope_measured = float(np.polyfit(np.log(rs), np.log(measured), 1)[0])
    slope_predicted = float(np.polyfit(np.log(rs), np.log(predicted), 1)[0])
    figure = _sweep_figure(ctx, robot, rs, measured, predicted)
    checks = [
        at_least(
            f"pd_joint.{robot}.gear_trend",
            "Eq. (49) is adequate for large gear reduction: its deviation shrinks with r (log-log slope > 0)",
            slope_measured,
            0.0,
            "the sign of the trend",
            figure=figure,
        ),
        close(
            f"pd_joint.{robot}.gear_slope",
            "the deviation's log-log slope against r, co-simulated vs the coupled linear model",
            slope_measured,
            slope_predicted,
            0.2,
            "the linear model's deviation differs from the co-simulation's by O(|Δq|) = 2 % per point",
        ),
    ]
    for r, m, p in zip(rs, measured, predicted):
        checks.append(
            relative(
                f"pd_joint.{robot}.gear_deviation@r={r:.4g}",
                "deviation from the sampled Eq. (49), co-simulated vs the coupled linear model",
                m,
                p,
                0.1,
                "O(|Δq|) relative (Δq = 0.02 rad) on a difference of two responses: 10 %",
            )
        )
    return checks


def _sweep_figure(ctx: Context, robot: str, rs: list[float], measured: list[float], predicted: list[float]) -> str:
    path, ref = ctx.figure(f"pd_joint_{robot}_gear.png")
    if path is None:
        return ""
    import matplotlib.ticker

    plt = pyplot()

    fig, ax = plt.subplots(figsize=(6, 4))
    ax.loglog(rs, predicted, "-", label="coupled linear model (CasADi), sampled")
    ax.loglog(rs, measured, "o", label="co-simulation")
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set_xlabel("gear ratio r (q = r θm)")
    ax.set_ylabel("max |e − e(49)| / transient")
    ax.set_title(f"{robot}: joint 1, deviation from Eq. (49) sampled", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, path)
    return ref


def _quick(ctx: Context) -> list[Check]:
    run = step_run(ctx, "planar2_motors", np.array([0.3, 0.4]), np.array([0.02, -0.01]))
    return _steady_state_checks(run) + _eq49_checks(run, _figure(ctx, run, "pd_joint_planar2_motors_quick.png"))


def _planar2(ctx: Context) -> list[Check]:
    return _steps(ctx, "planar2_motors", [0.3, 0.4], [0.02, 0.0]) + _gear_sweep(
        ctx, "planar2_motors", [4, 2, 1, 0.5, 0.25]
    )


def _puma(ctx: Context) -> list[Check]:
    return _steps(ctx, "puma560_motors", [0.0, -0.5, 0.5, 0.0, 0.3, 0.0], [0.0, 0.03, -0.03, 0.0, 0.0, 0.0])


_NOTES = (
    "The robot starts at rest in the equilibrium of one set point (q_ss solves K̄ K_p (θ_d − q/r) = r φ(q) on the "
    "model) and the set point steps at t = 0; macro step h = 1 ms, gains tuned to put both roots of Eq. (48) at "
    f"−{BANDWIDTH:g} rad/s (ω_n h = {BANDWIDTH * H:g}).  Predictions: Eq. (49) per joint (python-control), the same "
    "loop sampled with the macro step, and the coupled linear model (CasADi A, B_V of the generated forward "
    "dynamics at q_ss, sampled).  The Eq. (49) bound adds what the two linear models attribute to the coupling and "
    "to the hold, and O(|Δq|) for the linearisation."
)

GROUPS = [
    Group(
        "pd_joint.quick",
        "independent-joint PD (Eqs. 45–49), two-link arm with motors: one step",
        _quick,
        needs=(
            "planar2_motors/fmi2/planar2_motors_plant_voltage.fmu",
            "planar2_motors/fmi2/planar2_motors_pd_motor.fmu",
        ),
        quick=True,
        notes=_NOTES,
    ),
    Group(
        "pd_joint.planar2_motors",
        "independent-joint PD (Eqs. 45–49), two-link arm with motors: step, second order, gear sweep",
        _planar2,
        needs=(
            "planar2_motors/fmi2/planar2_motors_plant_voltage.fmu",
            "planar2_motors/fmi2/planar2_motors_pd_motor.fmu",
        ),
        quick=False,
        notes=_NOTES,
    ),
    Group(
        "pd_joint.puma560_motors",
        "independent-joint PD (Eqs. 45–49), geared PUMA 560",
        _puma,
        needs=(
            "puma560_motors/fmi2/puma560_motors_plant_voltage.fmu",
            "puma560_motors/fmi2/puma560_motors_pd_motor.fmu",
        ),
        quick=False,
        notes=_NOTES,
    ),
]
