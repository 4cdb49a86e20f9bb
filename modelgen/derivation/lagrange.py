"""Euler–Lagrange derivation of D, C, φ and the regressor Y (Eqs. 1–12, 50).

The kinetic and potential energies are linear in the ten standard parameters of every link, so
D = Σ_l θ_l D_l(q), C from the Christoffel symbols of the D_l (ERRATA, after Eq. 3), and the
Slotine–Li regressor column by column, Y_l = D_l v̇ + C_l(q, q̇) v + φ_l, with D v̇ + C v + φ = Y θ
exactly (Eq. 8, v ≠ q̇).  The ∂D_l/∂q_k come from the product rule on recorded Jacobian entries
(:mod:`.dual`), never from differentiating expanded expressions.  Details: docs/derivation.md.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import sympy as sp

from ..spec.robot import RobotSpec
from .christoffel import ChristoffelForms, christoffel_forms
from .coriolis import coriolis_matrix
from .crba import inertia_matrix
from .kinematics import LinkKinematics, record_kinematics
from .lumped import lump
from .reduction import CoordinateMap
from .rnea import rnea, slotine_li_regressor
from .spatial import STANDARD_NAMES, standard_parameters
from .tape import Tape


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
    C_compact: sp.Matrix  # Christoffel C (Eq. 3) by :mod:`.coriolis`, O(n·depth)
    phi_compact: sp.Matrix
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
        full = self.tape.substitute(list(self.Y_recursive_compact))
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
        return sp.diag(*[j.actuator.reflected_inertia if j.actuator else 0 for j in self.robot.coordinates])

    @cached_property
    def B_bar(self) -> sp.Matrix:
        """B̄ = diag((B_mk + K_bk K_mk / R_k) / r_k²) of Eq. (50)."""
        return sp.diag(*[j.actuator.reflected_damping if j.actuator else 0 for j in self.robot.coordinates])

    @property
    def Y_actuated(self) -> sp.Matrix:
        """[Y, diag(v̇), diag(v)]: regressor of Eq. (50) in Slotine–Li form."""
        return self.Y.row_join(sp.diag(*self.vd)).row_join(sp.diag(*self.v))

    @property
    def theta_actuated(self) -> sp.Matrix:
        """[θ; J_k; B̄_k] matching :attr:`Y_actuated`."""
        return self.theta.col_join(sp.Matrix(self.J.diagonal())).col_join(sp.Matrix(self.B_bar.diagonal()))

    # -- the textbook Lagrangian forms (lazy: O(n⁴), for the lumped θ and the tests) -------
    @cached_property
    def christoffel(self) -> ChristoffelForms:
        """∂D/∂q, C and the standard-parameter Y by Christoffel symbols (:mod:`.christoffel`)."""
        return christoffel_forms(self)

    @property
    def dD_compact(self) -> list[sp.Matrix]:
        """∂D/∂q_i (``dD_compact[i]``), by the product rule on the Jacobian entries."""
        return self.christoffel.dD

    @property
    def Y_std_compact(self) -> sp.Matrix:
        """The standard-parameter regressor by the Lagrangian construction (Eq. 8), O(n⁴) terms."""
        return self.christoffel.Y_std

    # -- recursive forms (recorded on the same tape) -------------------------------
    @cached_property
    def bias_compact(self) -> sp.Matrix:
        """h = C(q, q̇) q̇ + φ(q) by recursive Newton–Euler (:mod:`modelgen.rnea`), in tape symbols."""
        G = self.coordinates
        tau = rnea(self.links, self.tape, G.expand(self.qd), [sp.Integer(0)] * G.joints, self.theta_std)
        return sp.Matrix(tau if G.identity else [self.tape.leaf(x) for x in G.vector(tau)])

    @cached_property
    def inverse_dynamics_compact(self) -> sp.Matrix:
        """τ = D(q) q̈ + C(q, q̇) q̇ + φ(q) by recursive Newton–Euler in O(n), with q̈ in the symbols ``vd``."""
        G = self.coordinates
        tau = rnea(self.links, self.tape, G.expand(self.qd), G.expand(self.vd), self.theta_std)
        return sp.Matrix(tau if G.identity else [self.tape.leaf(x) for x in G.vector(tau)])

    @cached_property
    def Y_recursive_compact(self) -> sp.Matrix:
        """The standard-parameter Y by the polarised Newton–Euler recursion (:mod:`modelgen.rnea`).

        Equal to :attr:`Y_std_compact` (the Lagrangian/Christoffel construction) but O(n²)
        instead of O(n³); the generated C uses it.
        """
        G = self.coordinates
        Y = slotine_li_regressor(
            self.links, self.tape, G.expand(self.qd), G.expand(self.v), G.expand(self.vd), self.theta_std
        )
        return Y if G.identity else G.rows(Y).applyfunc(self.tape.leaf)

    @cached_property
    def coordinates(self) -> CoordinateMap:
        """G of the mimic joints (:mod:`.reduction`): the joints each coordinate moves, with their multipliers."""
        return CoordinateMap.of(self.robot)


def derive(robot: RobotSpec, progress: Callable[[int, int], None] | None = None) -> SymbolicModel:
    """Derive the symbolic model of ``robot`` (see the module docstring).

    ``progress(done, total)`` is called as the links are processed (:func:`modelgen.progress.progress_bar`).
    The property checks (:func:`modelgen.evaluation.checks.run_checks`) are a separate step.
    """
    tick = progress or (lambda _done, _total: None)
    t0 = time.perf_counter()
    n = robot.dof
    q = tuple(sp.Symbol(f"q{i + 1}", real=True) for i in range(n))
    qd = tuple(sp.Symbol(f"qd{i + 1}", real=True) for i in range(n))
    v = tuple(sp.Symbol(f"v{i + 1}", real=True) for i in range(n))
    vd = tuple(sp.Symbol(f"vd{i + 1}", real=True) for i in range(n))
    tape = Tape(q)
    links = record_kinematics(robot, tape)
    coords = CoordinateMap.of(robot)
    t1 = time.perf_counter()

    theta_std: list[sp.Symbol] = []
    theta_values: list[sp.Expr] = []
    phi_terms: list[list[sp.Expr]] = [[] for _ in range(n)]
    steps = 2 * len(links) + 1  # kinematics, φ per link, then C per link
    tick(1, steps)
    for i, (joint, link) in enumerate(zip(robot.joints, links)):
        tick(2 + i, steps)
        th = [sp.Symbol(f"{name}_{i + 1}", real=True) for name in STANDARD_NAMES]
        theta_std += th
        theta_values += standard_parameters(joint.inertial)
        # φ = ∂P/∂q with P = −Σ_i (m_i h_i + g_i·(m c)_i) (Eq. 3): the tape's partials of the heights and of
        # the gravity vectors in the link frames, over the coordinates (mimic joints included)
        for t, x in zip(th[:4], [link.height, *link.gravity]):
            for k, d in enumerate(tape.grad(x)):
                if d != 0:
                    phi_terms[k].append(-t * d)
    t2 = time.perf_counter()
    D_sums = inertia_matrix(links, tape, theta_std)  # Eq. (2) by composite rigid bodies
    phi_sums = [sp.Add(*terms) for terms in phi_terms]
    C_full = coriolis_matrix(links, tape, coords.expand(qd), theta_std, lambda i: tick(len(links) + 1 + i, steps))
    if not coords.identity:  # mimic joints: reduce to the independent coordinates (:mod:`.reduction`)
        D_sums = coords.pairs(D_sums)
        C_full = coords.matrix(C_full)
    D = sp.zeros(n, n)
    for (j, k), total in sorted(D_sums.items()):
        D[j, k] = D[k, j] = tape.leaf(total)
    phi = sp.Matrix([tape.leaf(total) for total in phi_sums])
    C = C_full.applyfunc(tape.leaf)
    t3 = time.perf_counter()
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
        C_compact=C,
        phi_compact=phi,
        geometry_symbols=geometry,
        links=links,
    )
    if robot.regressor == "lumped":
        model.lumped_theta, model.lumped_Y = lump(model)
    t4 = time.perf_counter()
    tick(steps, steps)
    model.timings = {
        "kinematics": t1 - t0,
        "inertia_coefficients": t2 - t1,
        "D_C_phi": t3 - t2,
        "lumping": t4 - t3,
        "total": t4 - t0,
    }
    return model
