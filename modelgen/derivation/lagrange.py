"""Euler–Lagrange derivation of D, C, φ and the regressor Y (Eqs. 1–12, 50).

The kinetic and potential energies are linear in the ten standard parameters of every link, so
D = Σ_l θ_l D_l(q), C from the Christoffel symbols of the D_l (ERRATA, after Eq. 3), and the
Slotine–Li regressor column by column, Y_l = D_l v̇ + C_l(q, q̇) v + φ_l, with D v̇ + C v + φ = Y θ
exactly (Eq. 8, v ≠ q̇).  The ∂D_l/∂q_k come from the product rule on recorded Jacobian entries
(:mod:`.dual`), never from differentiating expanded expressions.  Details: docs/derivation.md.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import cached_property

import sympy as sp

from ..spec.robot import Inertial, RobotSpec
from .dual import Dual, cross, dot
from .kinematics import LinkKinematics, record_kinematics
from .lumped import lump
from .rnea import rnea, slotine_li_regressor
from .tape import Tape

STANDARD_NAMES = ("m", "mx", "my", "mz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz")


def standard_parameters(inertial: Inertial) -> list[sp.Expr]:
    """The ten standard parameters of a link about its frame origin.

    (m, m c, I_o) with I_o = I_c + m (cᵀc·1 − c cᵀ) (parallel-axis theorem), in
    Pinocchio's order (m, mc_x, mc_y, mc_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz).
    """
    m = inertial.mass
    c = sp.Matrix(inertial.com)
    Io = inertial.tensor() + m * ((c.T * c)[0] * sp.eye(3) - c * c.T)
    Io = Io.applyfunc(sp.expand)
    return [
        m,
        sp.expand(m * c[0]),
        sp.expand(m * c[1]),
        sp.expand(m * c[2]),
        Io[0, 0],
        Io[0, 1],
        Io[1, 1],
        Io[0, 2],
        Io[1, 2],
        Io[2, 2],
    ]


def _link_coefficients(link: LinkKinematics, tape: Tape) -> list[dict[tuple[int, int], Dual]]:
    """D_l entries (j ≤ k) of the ten standard parameters of one link, as duals."""

    def dual(x: sp.Expr) -> Dual:
        return Dual(sp.sympify(x), tape.grad(x))

    cols = len(link.jacobian_v)
    V = [[dual(x) for x in link.jacobian_v[j]] for j in range(cols)]
    W = [[dual(x) for x in link.jacobian_w[j]] for j in range(cols)]
    coeffs: list[dict[tuple[int, int], Dual]] = [{} for _ in STANDARD_NAMES]
    for j in range(cols):
        for k in range(j, cols):
            entries = [dot(V[j], V[k])]
            cr = [a + b for a, b in zip(cross(V[j], W[k]), cross(V[k], W[j]))]
            entries += cr
            wj, wk = W[j], W[k]
            entries += [
                wj[0] * wk[0],
                wj[0] * wk[1] + wj[1] * wk[0],
                wj[1] * wk[1],
                wj[0] * wk[2] + wj[2] * wk[0],
                wj[1] * wk[2] + wj[2] * wk[1],
                wj[2] * wk[2],
            ]
            for p, d in enumerate(entries):
                if not d.is_zero():
                    coeffs[p][(j, k)] = d
    return coeffs


@dataclass
class SymbolicModel:
    """The derived model of a robot.  See README "Python API".

    Attributes whose names the later stages rely on: ``D``, ``C``, ``phi``,
    ``Y``, ``theta``, ``q``, ``qd``, ``v``, ``vd`` (SymPy), plus
    ``theta_nominal``, ``dDdt``, ``J``, ``B_bar``.  Numeric evaluation, checks,
    base parameters and LaTeX are functions of a model (:mod:`modelgen.evaluation`).
    """

    robot: RobotSpec
    q: tuple[sp.Symbol, ...]
    qd: tuple[sp.Symbol, ...]
    v: tuple[sp.Symbol, ...]
    vd: tuple[sp.Symbol, ...]
    tape: Tape
    theta_std: tuple[sp.Symbol, ...]
    theta_std_values: tuple[sp.Expr, ...]
    D_compact: sp.Matrix
    dD_compact: list[sp.Matrix]  # dD_compact[i] = ∂D/∂q_i
    C_compact: sp.Matrix
    phi_compact: sp.Matrix
    Y_std_compact: sp.Matrix
    geometry_symbols: tuple[sp.Symbol, ...]
    links: list[LinkKinematics] = field(default_factory=list, repr=False)
    lumped_theta: tuple[sp.Expr, ...] | None = None
    lumped_Y: sp.Matrix | None = None
    timings: dict[str, float] = field(default_factory=dict)

    # -- sizes -----------------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.q)

    @property
    def name(self) -> str:
        """Robot name."""
        return self.robot.name

    # -- physical substitution ---------------------------------------------------
    @cached_property
    def _theta_map(self) -> dict[sp.Symbol, sp.Expr]:
        return dict(zip(self.theta_std, self.theta_std_values))

    def _physical(self, M: sp.Matrix) -> sp.Matrix:
        full = self.tape.substitute(list(M))
        return sp.Matrix(M.rows, M.cols, [sp.expand(e.xreplace(self._theta_map)) for e in full])

    @cached_property
    def D(self) -> sp.Matrix:
        """Inertia matrix D(q) (or D(q, t) with time-varying parameters), Eq. (2)."""
        return self._physical(self.D_compact)

    @cached_property
    def C(self) -> sp.Matrix:
        """Coriolis/centrifugal matrix C(q, q̇) from the Christoffel symbols (Eq. 3)."""
        return self._physical(self.C_compact)

    @cached_property
    def phi(self) -> sp.Matrix:
        """Gravity vector φ(q) = ∂P/∂q (Eq. 3)."""
        return self._physical(self.phi_compact)

    @cached_property
    def Y(self) -> sp.Matrix:
        """Regressor Y(q, q̇, v, v̇) with D v̇ + C v + φ = Y θ (Eq. 8)."""
        if self.lumped_Y is not None:
            return self.lumped_Y
        full = self.tape.substitute(list(self.Y_std_compact))
        return sp.Matrix(self.n, len(self.theta_std), full)

    @property
    def theta(self) -> sp.Matrix:
        """Parameter vector θ of Y θ: the standard symbols, or the lumped monomials."""
        if self.lumped_theta is not None:
            return sp.Matrix(self.lumped_theta)
        return sp.Matrix(self.theta_std)

    @property
    def theta_definition(self) -> sp.Matrix:
        """θ in terms of the robot's numbers and named parameters."""
        if self.lumped_theta is not None:
            return sp.Matrix(self.lumped_theta)
        return sp.Matrix(self.theta_std_values)

    def theta_nominal(self, t: float = 0.0) -> list[float]:
        """Numeric θ*(t) (Eq. 8) at the parameters' values at time t."""
        values = {k: sp.Float(v) for k, v in self.robot.nominal_values(t).items()}
        return [float(sp.sympify(e).xreplace(values)) for e in self.theta_definition]

    # -- time variation (Eqs. 3, 8, 12) -------------------------------------------
    @cached_property
    def parameter_rates(self) -> dict[sp.Symbol, sp.Symbol]:
        """Symbol ṗ (named ``<p>_dot``) of each time-varying parameter p."""
        return {p.symbol: sp.Symbol(f"{p.name}_dot", real=True) for p in self.robot.time_varying}

    @cached_property
    def theta_std_rates(self) -> tuple[sp.Expr, ...]:
        """θ̇ of the standard parameters, Σ_p ∂θ/∂p · ṗ."""
        rates = self.parameter_rates
        return tuple(
            sp.expand(sum((sp.diff(e, p) * pd for p, pd in rates.items()), sp.Integer(0)))
            for e in self.theta_std_values
        )

    @cached_property
    def dDdt(self) -> sp.Matrix:
        """∂D(q, t)/∂t = Σ_l θ̇_l D_l(q) (Eq. 12 for the two-link arm)."""
        full = self.tape.substitute(list(self.D_compact))
        rate_map = dict(zip(self.theta_std, self.theta_std_rates))
        return sp.Matrix(self.n, self.n, [sp.expand(e.xreplace(rate_map)) for e in full])

    # -- actuators (Eq. 50) ---------------------------------------------------------
    @cached_property
    def J(self) -> sp.Matrix:
        """J = diag(J_mk / r_k²) of Eq. (50) (zero without actuators)."""
        return sp.diag(*[j.actuator.reflected_inertia if j.actuator else 0 for j in self.robot.joints])

    @cached_property
    def B_bar(self) -> sp.Matrix:
        """B̄ = diag((B_mk + K_bk K_mk / R_k) / r_k²) of Eq. (50)."""
        return sp.diag(*[j.actuator.reflected_damping if j.actuator else 0 for j in self.robot.joints])

    @property
    def Y_actuated(self) -> sp.Matrix:
        """[Y, diag(v̇), diag(v)]: regressor of Eq. (50) in Slotine–Li form."""
        return self.Y.row_join(sp.diag(*self.vd)).row_join(sp.diag(*self.v))

    @property
    def theta_actuated(self) -> sp.Matrix:
        """[θ; J_k; B̄_k] matching :attr:`Y_actuated`."""
        return self.theta.col_join(sp.Matrix(self.J.diagonal())).col_join(sp.Matrix(self.B_bar.diagonal()))

    # -- recursive forms (recorded on the same tape) -------------------------------
    @cached_property
    def bias_compact(self) -> sp.Matrix:
        """h = C(q, q̇) q̇ + φ(q) by recursive Newton–Euler (:mod:`modelgen.rnea`), in tape symbols."""
        return sp.Matrix(rnea(self.links, self.tape, self.qd, [sp.Integer(0)] * self.n, self.theta_std))

    @cached_property
    def Y_recursive_compact(self) -> sp.Matrix:
        """The standard-parameter Y by the polarised Newton–Euler recursion (:mod:`modelgen.rnea`).

        Equal to :attr:`Y_std_compact` (the Lagrangian/Christoffel construction) but O(n²)
        instead of O(n³); the generated C uses it.
        """
        return slotine_li_regressor(self.links, self.tape, self.qd, self.v, self.vd, self.theta_std)


def derive(robot: RobotSpec) -> SymbolicModel:
    """Derive the symbolic model of ``robot`` (see the module docstring).

    The property checks (:func:`modelgen.evaluation.checks.run_checks`) are a
    separate step: :func:`modelgen.derive` runs them unless told not to.
    """
    t0 = time.perf_counter()
    n = robot.dof
    q = tuple(sp.Symbol(f"q{i + 1}", real=True) for i in range(n))
    qd = tuple(sp.Symbol(f"qd{i + 1}", real=True) for i in range(n))
    v = tuple(sp.Symbol(f"v{i + 1}", real=True) for i in range(n))
    vd = tuple(sp.Symbol(f"vd{i + 1}", real=True) for i in range(n))
    tape = Tape(q)
    links = record_kinematics(robot, tape)
    t1 = time.perf_counter()

    theta_std: list[sp.Symbol] = []
    theta_values: list[sp.Expr] = []
    Dl: list[dict[tuple[int, int], Dual]] = []
    phil: list[list[sp.Expr]] = []
    for i, (joint, link) in enumerate(zip(robot.joints, links)):
        theta_std += [sp.Symbol(f"{name}_{i + 1}", real=True) for name in STANDARD_NAMES]
        theta_values += standard_parameters(joint.inertial)
        coeffs = _link_coefficients(link, tape)
        for p, entries in enumerate(coeffs):
            recorded = {jk: Dual(tape.leaf(d.value), tuple(tape.leaf(g) for g in d.grad)) for jk, d in entries.items()}
            Dl.append(recorded)
            if p == 0:
                pot = tape.grad(link.height)
            elif p <= 3:
                pot = tape.grad(link.gravity[p - 1])
            else:
                pot = (sp.Integer(0),) * n
            phil.append([-x for x in pot])
    t2 = time.perf_counter()

    def entry(dl: dict[tuple[int, int], Dual], j: int, k: int) -> Dual | None:
        return dl.get((j, k) if j <= k else (k, j))

    def value(dl: dict[tuple[int, int], Dual], j: int, k: int) -> sp.Expr:
        d = entry(dl, j, k)
        return d.value if d is not None else sp.Integer(0)

    def part(dl: dict[tuple[int, int], Dual], j: int, k: int, i: int) -> sp.Expr:
        d = entry(dl, j, k)
        return d.grad[i] if d is not None else sp.Integer(0)

    r = len(theta_std)
    Y_std = sp.zeros(n, r)
    for l_, dl in enumerate(Dl):
        if not dl and all(x == 0 for x in phil[l_]):
            continue
        for k in range(n):
            acc = phil[l_][k]
            for j in range(n):
                acc += value(dl, k, j) * vd[j]
                for i in range(n):
                    gamma = part(dl, k, j, i) + part(dl, k, i, j) - part(dl, i, j, k)
                    if gamma != 0:
                        acc += sp.Rational(1, 2) * gamma * qd[i] * v[j]
            Y_std[k, l_] = tape.leaf(acc)
    t3 = time.perf_counter()

    D = sp.zeros(n, n)
    dD = [sp.zeros(n, n) for _ in range(n)]
    for j in range(n):
        for k in range(j, n):
            D[j, k] = D[k, j] = tape.leaf(sum((th * value(dl, j, k) for th, dl in zip(theta_std, Dl)), sp.Integer(0)))
            for i in range(n):
                dD[i][j, k] = dD[i][k, j] = tape.leaf(
                    sum((th * part(dl, j, k, i) for th, dl in zip(theta_std, Dl)), sp.Integer(0))
                )
    C = sp.zeros(n, n)
    for k in range(n):
        for j in range(n):
            C[k, j] = tape.leaf(
                sum(
                    (sp.Rational(1, 2) * (dD[i][k, j] + dD[j][k, i] - dD[k][i, j]) * qd[i] for i in range(n)),
                    sp.Integer(0),
                )
            )
    phi = sp.Matrix([tape.leaf(sum((th * ph[k] for th, ph in zip(theta_std, phil)), sp.Integer(0))) for k in range(n)])
    t4 = time.perf_counter()
    kin_symbols = set()
    for _, e in tape.definitions:
        kin_symbols |= e.free_symbols
    param_symbols = {p.symbol for p in robot.parameters.values()}
    geometry = tuple(sorted(kin_symbols & param_symbols, key=lambda s: s.name))

    model = SymbolicModel(
        robot=robot,
        q=q,
        qd=qd,
        v=v,
        vd=vd,
        tape=tape,
        theta_std=tuple(theta_std),
        theta_std_values=tuple(theta_values),
        D_compact=D,
        dD_compact=dD,
        C_compact=C,
        phi_compact=phi,
        Y_std_compact=Y_std,
        geometry_symbols=geometry,
        links=links,
    )
    if robot.regressor == "lumped":
        model.lumped_theta, model.lumped_Y = lump(model)
    t5 = time.perf_counter()
    model.timings = {
        "kinematics": t1 - t0,
        "inertia_coefficients": t2 - t1,
        "regressor": t3 - t2,
        "D_C_phi": t4 - t3,
        "lumping": t5 - t4,
        "total": t5 - t0,
    }
    return model
