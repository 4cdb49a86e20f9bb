"""C99 model functions of a derived model: D, h = C q̇ + φ, C, φ, Y, Y_b, forward and inverse dynamics.

Python computes what each function evaluates — the recorded intermediates it needs (the tape *is*
the common-subexpression elimination: it shares every link quantity) and one expression per nonzero
output entry; lumped regressors, which are closed forms, go through :func:`sympy.cse` — and the
templates ``templates/emit/`` write the C.  The output is deterministic (the same robot gives the same
text byte for byte), uses no dynamic memory, fixed array sizes and const inputs.  Forward dynamics
solve D q̈ = u − h with the runtime's Cholesky solve (``rt_linalg``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import sympy as sp

from ..evaluation.base_parameters import BaseParameters, base_parameters
from ..package import environment, read_template_file
from .c_expr import c_expr, literal

if TYPE_CHECKING:
    from ..derivation import SymbolicModel


@dataclass(frozen=True)
class CArgument:
    """A function argument: C name and the symbols stored in it, in order."""

    name: str
    symbols: tuple[sp.Symbol, ...]


@dataclass(frozen=True)
class CFunction:
    """One generated function: its arrays and what it computes (rendered by ``templates/emit``).

    ``kind`` "expressions": ``program`` (``const double`` locals) then ``assignments`` (``out[k] = ...``);
    "forward_dynamics": the fixed composition of D, h and the Cholesky solve in the template.
    """

    name: str
    kind: str
    returns: str  # "void" or "int"
    inputs: tuple[tuple[str, int], ...]  # (array, size)
    outputs: tuple[tuple[str, int], ...]
    program: tuple[tuple[str, str], ...] = ()
    assignments: tuple[tuple[str, int, str], ...] = ()
    unused: tuple[str, ...] = ()
    prefix: str = ""
    n: int = 0


def expression_function(
    name: str,
    model: SymbolicModel,
    inputs: Sequence[CArgument],
    outputs: Sequence[tuple[str, sp.Matrix]],
    use_cse: bool = False,
) -> CFunction:
    """``void name(const double in[], ..., double out[])`` evaluating ``outputs`` (row-major).

    With ``use_cse`` the outputs are closed-form expressions and go through :func:`sympy.cse` instead of the
    tape program.
    """
    names: dict[sp.Symbol, str] = {}
    for arg in inputs:
        for k, s in enumerate(arg.symbols):
            names[s] = f"{arg.name}[{k}]"
    exprs = [e for _, M in outputs for e in M]
    if use_cse:
        program, exprs = sp.cse(exprs, symbols=sp.numbered_symbols("x"), order="canonical")
    else:
        program = model.tape.program(exprs)
    locals_ = tuple((str(sym), c_expr(expr, names)) for sym, expr in program)
    assignments = []
    k = 0
    for label, M in outputs:
        for r in range(M.rows):
            for c in range(M.cols):
                e = exprs[k]
                k += 1
                assignments.append((label, r * M.cols + c, c_expr(sp.sympify(e), names) if e != 0 else literal(0.0)))
    used = "\n".join(text for _, text in locals_) + "\n".join(text for _, _, text in assignments)
    return CFunction(
        name=name,
        kind="expressions",
        returns="void",
        inputs=tuple((a.name, max(len(a.symbols), 1)) for a in inputs),
        outputs=tuple((label, M.rows * M.cols) for label, M in outputs),
        program=locals_,
        assignments=tuple(assignments),
        unused=tuple(a.name for a in inputs if f"{a.name}[" not in used),
    )


def model_functions(
    model: SymbolicModel, prefix: str | None = None, base: BaseParameters | None = None
) -> dict[str, CFunction]:
    """The model functions of ``model``, by short name (D, h, forward_dynamics, inverse_dynamics, C, phi, Y, Yb).

    ``base``: the base parameters of ``model`` when already computed (Y_b takes their columns).

    Signatures (n joints, r = len(θ), g = geometry parameters)::

        void <robot>_D(const double q[n], const double theta_std[10n], const double geo[g], double D[n*n]);
        void <robot>_C(const double q[n], const double qd[n], ..., double C[n*n]);
        void <robot>_phi(const double q[n], ..., double phi[n]);
        void <robot>_h(const double q[n], const double qd[n], ..., double h[n]);   /* C(q, qd) qd + phi, RNEA */
        int  <robot>_forward_dynamics(q, qd, tau, theta_std, geo, qdd);   /* Cholesky; -1 if D not PD */
        void <robot>_inverse_dynamics(q, qd, qdd, theta_std, geo, tau);
        void <robot>_Y(const double q[n], const double qd[n], const double v[n], const double vd[n],
                       const double geo[g], double Y[n*r]);
        void <robot>_Yb(... same ..., double Yb[n*nb]);
    """
    prefix = prefix or model.robot.name
    q = CArgument("q", model.q)
    qd = CArgument("qd", model.qd)
    v = CArgument("v", model.v)
    vd = CArgument("vd", model.vd)
    th = CArgument("theta_std", model.theta_std)
    geo = CArgument("geo", model.geometry_symbols)
    lumped = model.lumped_Y is not None
    Y = model.lumped_Y if lumped else model.Y_recursive_compact
    base = base or base_parameters(model)
    Yb = sp.Matrix.hstack(*[Y[:, c] for c in base.independent])
    h = model.bias_compact
    tau = model.inverse_dynamics_compact
    n = model.n
    nth, ng = len(model.theta_std), max(len(model.geometry_symbols), 1)

    ins = (("q", n), ("qd", n), ("tau", n), ("theta_std", nth), ("geo", ng))
    forward = CFunction(f"{prefix}_forward_dynamics", "forward_dynamics", "int", ins, (("qdd", n),), prefix=prefix, n=n)

    return {
        "D": expression_function(f"{prefix}_D", model, [q, th, geo], [("D", model.D_compact)]),
        "h": expression_function(f"{prefix}_h", model, [q, qd, th, geo], [("h", h)]),
        "forward_dynamics": forward,
        "inverse_dynamics": expression_function(
            f"{prefix}_inverse_dynamics", model, [q, qd, CArgument("qdd", model.vd), th, geo], [("tau", tau)]
        ),
        "C": expression_function(f"{prefix}_C", model, [q, qd, th, geo], [("C", model.C_compact)]),
        "phi": expression_function(f"{prefix}_phi", model, [q, th, geo], [("phi", model.phi_compact)]),
        "Y": expression_function(f"{prefix}_Y", model, [q, qd, v, vd, geo], [("Y", Y)], use_cse=lumped),
        "Yb": expression_function(f"{prefix}_Yb", model, [q, qd, v, vd, geo], [("Yb", Yb)], use_cse=lumped),
    }


def dynamics_files(prefix: str, functions: Mapping[str, CFunction]) -> dict[str, str]:
    """The files of ``<prefix>_dynamics`` holding ``functions``: header, source and the runtime they need.

    ``rt_real.h`` (the floating-point type) comes along; forward dynamics use ``rt_cholesky_solve``:
    ``rt_linalg.h``/``.c`` come along when they are among them.
    """
    env = environment()
    context = {"prefix": prefix, "functions": list(functions.values())}
    files = {
        f"{prefix}_dynamics.h": env.get_template("emit/dynamics.h.j2").render(context),
        f"{prefix}_dynamics.c": env.get_template("emit/dynamics.c.j2").render(context),
    }
    files["rt_real.h"] = read_template_file("runtime/rt_real.h")
    if any(f.kind == "forward_dynamics" for f in functions.values()):
        for suffix in (".h", ".c"):
            files[f"rt_linalg{suffix}"] = read_template_file(f"runtime/rt_linalg{suffix}")
    return files
