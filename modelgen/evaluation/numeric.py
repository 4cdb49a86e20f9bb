"""Numeric model: numpy in, numpy out, evaluated by CasADi.

``num = numeric(model)`` binds the nominal parameter values (or overrides)
and offers D(q), C(q, q̇), φ(q), Y(q, q̇, v, v̇), θ, ∂D/∂t, and forward and
inverse dynamics of Eq. (3) — with DC-motor actuators, of Eq. (50):

    [D(q, t) + J] q̈ + ∂D/∂t q̇ + C(q, q̇, t) q̇ + B̄ q̇ + φ(q, t) = u.

Time-varying parameters are evaluated at the time ``t`` passed to each call
(default 0).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import casadi as ca
import numpy as np
import sympy as sp

from .casadi_bridge import casadi_function

if TYPE_CHECKING:
    from ..derivation import SymbolicModel

ArrayLike = np.ndarray | list[float] | tuple[float, ...]


class NumericModel:
    """Numeric callables of a :class:`~modelgen.derivation.SymbolicModel` (see :func:`numeric`)."""

    def __init__(self, model: SymbolicModel, overrides: dict[str, float] | None = None):
        self.model = model
        self.n = model.n
        robot = model.robot
        overrides = dict(overrides or {})
        unknown = set(overrides) - set(robot.parameters)
        if unknown:
            raise KeyError(f"unknown parameter(s) {sorted(unknown)}; known: {sorted(robot.parameters)}")
        self._params = list(robot.parameters.values())
        self._fixed = {p.symbol: float(overrides[p.name]) for p in self._params if p.name in overrides}
        psyms = [p.symbol for p in self._params]
        rates = model.parameter_rates
        rsyms = [rates[s] for s in psyms if s in rates]
        self._rate_order = [p for p in self._params if p.symbol in rates]
        th = sp.Matrix(model.theta_std_values)
        thd = sp.Matrix(model.theta_std_rates)
        self._theta_std = sp.lambdify([psyms], list(th), "math")
        self._theta_std_rate = sp.lambdify([psyms, rsyms], list(thd), "math")
        theta_def = list(model.theta_definition)
        self._theta = sp.lambdify([psyms], theta_def, "math")
        geo = list(model.geometry_symbols)
        self._geo_index = [psyms.index(s) for s in geo]
        tape = model.tape
        q, qd, v, vd = model.q, model.qd, model.v, model.vd
        ts = model.theta_std
        self._f_D = casadi_function("D", tape, [("q", q), ("theta", ts), ("geo", geo)], [("D", model.D_compact)])
        self._f_C = casadi_function(
            "C", tape, [("q", q), ("qd", qd), ("theta", ts), ("geo", geo)], [("C", model.C_compact)]
        )
        self._f_phi = casadi_function(
            "phi", tape, [("q", q), ("theta", ts), ("geo", geo)], [("phi", model.phi_compact)]
        )
        Y = model.lumped_Y if model.lumped_Y is not None else model.Y_recursive_compact
        self._f_Y = casadi_function("Y", tape, [("q", q), ("qd", qd), ("v", v), ("vd", vd), ("geo", geo)], [("Y", Y)])
        cq, cqd = ca.SX.sym("q", self.n), ca.SX.sym("qd", self.n)
        cth, cthd = ca.SX.sym("theta", len(ts)), ca.SX.sym("theta_rate", len(ts))
        cgeo = ca.SX.sym("geo", len(geo))
        Dsx = self._f_D(cq, cth, cgeo)
        hsx = (self._f_C(cq, cqd, cth, cgeo) + self._f_D(cq, cthd, cgeo)) @ cqd + self._f_phi(cq, cth, cgeo)
        self._f_dyn = ca.Function("dyn", [cq, cqd, cth, cthd, cgeo], [Dsx, hsx])
        # Ḋ along q̇ at frozen t by algorithmic differentiation of D(q): the M of
        # Eq. (4), computed independently of the derivation's own ∂D/∂q.
        Mdot = ca.reshape(ca.jtimes(ca.vec(Dsx), cq, cqd), self.n, self.n)
        self._f_Ddot = ca.Function("Ddot", [cq, cqd, cth, cgeo], [Mdot])
        self._static = not self._rate_order
        self._theta_std_cache = np.array(self._theta_std(self.parameter_values(0.0)), dtype=float)
        self._geo_cache = self.geometry(0.0)
        values = self._values(0.0)
        self._J = np.array([float(sp.sympify(x).xreplace(values)) for x in model.J.diagonal()], dtype=float)
        self._B = np.array([float(sp.sympify(x).xreplace(values)) for x in model.B_bar.diagonal()], dtype=float)

    # -- parameters ----------------------------------------------------------------
    def _values(self, t: float) -> dict[sp.Symbol, sp.Float]:
        return {p.symbol: sp.Float(self._fixed.get(p.symbol, p.value(t))) for p in self._params}

    def parameter_values(self, t: float = 0.0) -> list[float]:
        """Values of the named parameters at time t (declaration order)."""
        return [self._fixed.get(p.symbol, p.value(t)) for p in self._params]

    def _rates(self, t: float) -> list[float]:
        return [0.0 if p.symbol in self._fixed else p.rate(t) for p in self._rate_order]

    def geometry(self, t: float = 0.0) -> list[float]:
        """Values of the geometry parameters (the ``geo`` array of the C model functions); constant in time."""
        if getattr(self, "_geo_cache", None) is not None:
            return self._geo_cache
        values = self.parameter_values(t)
        return [values[i] for i in self._geo_index]

    def theta_std(self, t: float = 0.0) -> np.ndarray:
        """Standard parameters (10 per link) at time t."""
        if self._static:
            return self._theta_std_cache
        return np.array(self._theta_std(self.parameter_values(t)), dtype=float)

    def theta_at(self, t: float) -> np.ndarray:
        """θ*(t) of Eq. (8)."""
        return np.array(self._theta(self.parameter_values(t)), dtype=float)

    @property
    def theta(self) -> np.ndarray:
        """Nominal θ (at t = 0)."""
        return self.theta_at(0.0)

    @property
    def J(self) -> np.ndarray:
        """Diagonal of J (Eq. 50); zeros without actuators."""
        return self._J.copy()

    @property
    def B_bar(self) -> np.ndarray:
        """Diagonal of B̄ (Eq. 50); zeros without actuators."""
        return self._B.copy()

    # -- model functions --------------------------------------------------------------
    def D(self, q: ArrayLike, t: float = 0.0) -> np.ndarray:
        """Inertia matrix D(q, t)."""
        return np.array(self._f_D(_vec(q, self.n), self.theta_std(t), self.geometry(t)))

    def dDdt(self, q: ArrayLike, t: float = 0.0) -> np.ndarray:
        """∂D(q, t)/∂t = D(q; θ̇(t)), D being linear in θ."""
        rates = np.array(self._theta_std_rate(self.parameter_values(t), self._rates(t)), dtype=float)
        return np.array(self._f_D(_vec(q, self.n), rates, self.geometry(t)))

    def Ddot(self, q: ArrayLike, qd: ArrayLike, t: float = 0.0) -> np.ndarray:
        """M = dD/dt − ∂D/∂t = Σ_k ∂D/∂q_k q̇_k (Eq. 4), by CasADi AD of D(q)."""
        return np.array(self._f_Ddot(_vec(q, self.n), _vec(qd, self.n), self.theta_std(t), self.geometry(t)))

    def C(self, q: ArrayLike, qd: ArrayLike, t: float = 0.0) -> np.ndarray:
        """Christoffel-form C(q, q̇, t)."""
        return np.array(self._f_C(_vec(q, self.n), _vec(qd, self.n), self.theta_std(t), self.geometry(t)))

    def phi(self, q: ArrayLike, t: float = 0.0) -> np.ndarray:
        """Gravity vector φ(q, t)."""
        return np.array(self._f_phi(_vec(q, self.n), self.theta_std(t), self.geometry(t))).reshape(-1)

    def Y(self, q: ArrayLike, qd: ArrayLike, v: ArrayLike, vd: ArrayLike) -> np.ndarray:
        """Regressor Y(q, q̇, v, v̇): D v̇ + C v + φ = Y θ."""
        n = self.n
        return np.array(self._f_Y(_vec(q, n), _vec(qd, n), _vec(v, n), _vec(vd, n), self.geometry(0.0)))

    def Y_actuated(self, q: ArrayLike, qd: ArrayLike, v: ArrayLike, vd: ArrayLike) -> np.ndarray:
        """[Y, diag(v̇), diag(v)] for the actuated model (Eq. 50)."""
        return np.hstack([self.Y(q, qd, v, vd), np.diag(_vec(vd, self.n)), np.diag(_vec(v, self.n))])

    @property
    def theta_actuated(self) -> np.ndarray:
        """[θ; J_k; B̄_k]."""
        return np.concatenate([self.theta, self._J, self._B])

    def _rate_vector(self, t: float) -> np.ndarray:
        if self._static:
            return np.zeros(len(self._theta_std_cache))
        return np.array(self._theta_std_rate(self.parameter_values(t), self._rates(t)), dtype=float)

    def mass_and_bias(self, q: ArrayLike, qd: ArrayLike, t: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """(D + J, h) with h = (∂D/∂t + C + B̄) q̇ + φ (Eq. 3 / Eq. 50)."""
        qd = _vec(qd, self.n)
        M, h = self._f_dyn(_vec(q, self.n), qd, self.theta_std(t), self._rate_vector(t), self.geometry(t))
        M = np.array(M)
        M[np.diag_indices(self.n)] += self._J
        return M, np.array(h).reshape(-1) + self._B * qd

    def forward_dynamics(self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike, t: float = 0.0) -> np.ndarray:
        """q̈ solving [D + J] q̈ = u − h (Cholesky; no matrix inverse)."""
        M, h = self.mass_and_bias(q, qd, t)
        L = np.linalg.cholesky(M)
        y = np.linalg.solve(L, _vec(tau, self.n) - h)
        return np.linalg.solve(L.T, y)

    def inverse_dynamics(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, t: float = 0.0) -> np.ndarray:
        """u = [D + J] q̈ + h."""
        M, h = self.mass_and_bias(q, qd, t)
        return M @ _vec(qdd, self.n) + h


def numeric(model: SymbolicModel, **overrides: float) -> NumericModel:
    """Numeric model of ``model`` at the nominal parameter values; keyword arguments override them by name."""
    return NumericModel(model, overrides)


def _vec(x: ArrayLike, n: int) -> np.ndarray:
    a = np.asarray(x, dtype=float).reshape(-1)
    if a.shape != (n,):
        raise ValueError(f"expected a vector of {n} values, got shape {np.shape(x)}")
    return a
