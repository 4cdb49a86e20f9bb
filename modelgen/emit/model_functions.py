"""C99 code for the model functions, from the derivation's straight-line program.

Each function evaluates the recorded intermediates it needs as ``const
double`` locals (that program *is* the common-subexpression elimination: the
tape shares every link quantity), followed by one assignment per nonzero
output entry.  Lumped regressors, which are closed forms, go through
:func:`sympy.cse`.  Output is deterministic: the same robot gives the same
text byte for byte.  No dynamic memory, fixed array sizes, const inputs.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import sympy as sp

from ..evaluation.base_parameters import base_parameters

if TYPE_CHECKING:
    from ..derivation import SymbolicModel


_FUNCTIONS = {sp.sin: "sin", sp.cos: "cos", sp.tan: "tan", sp.exp: "exp", sp.Abs: "fabs"}


def c_number(x: sp.Number) -> str:
    """A SymPy number as a C double literal (parenthesised when negative)."""
    if x.is_Integer:
        text = f"{float(int(x))!r}"
    elif x.is_Rational:
        text = f"{float(x.p)!r}/{float(x.q)!r}"
        return f"({text})"
    else:
        text = repr(float(x))
    return f"({text})" if text.startswith("-") else text


def c_expr(e: sp.Basic, names: dict[sp.Symbol, str]) -> str:
    """C99 text of ``e``; symbols are printed through ``names`` (default: their name).

    A small, fast printer for the operations the derivation produces (sums,
    products, integer and half powers, sin/cos).  Operand order is SymPy's
    canonical order, so the text is deterministic.
    """
    if e.is_Number:
        return c_number(e)
    if e.is_Symbol:
        return names.get(e, e.name)
    if e is sp.pi:
        return "3.141592653589793"
    if e.is_Add:
        out = []
        for k, term in enumerate(e.args):
            coeff, rest = term.as_coeff_Mul()
            if coeff.is_negative:
                body = c_expr(-term, names)
                out.append(f" - {body}" if k else f"-{body}")
            else:
                body = c_expr(term, names)
                out.append(f" + {body}" if k else body)
        return "".join(out)
    if e.is_Mul:
        coeff, rest = e.as_coeff_Mul()
        num: list[str] = []
        den: list[str] = []
        for f in sp.Mul.make_args(rest):
            if f.is_Pow and f.args[1].is_Number and f.args[1].is_negative:
                den.append(_factor(f.args[0] ** -f.args[1], names))
            else:
                num.append(_factor(f, names))
        text = "*".join(num) if num else "1.0"
        if den:
            text += "/" + ("(" + "*".join(den) + ")" if len(den) > 1 else den[0])
            text = f"({text})"
        if coeff == 1:
            return text
        if coeff == -1:
            return f"-{text}"
        return f"{c_number(coeff)}*{text}"
    if e.is_Pow:
        base, expo = e.args
        b = _factor(base, names)
        if expo.is_Integer and 1 < int(expo) <= 4:
            return "*".join([b] * int(expo))
        if expo.is_Integer and int(expo) < 0:
            return f"1.0/({c_expr(base**-expo, names)})"
        if expo == sp.Rational(1, 2):
            return f"sqrt({c_expr(base, names)})"
        if expo == sp.Rational(-1, 2):
            return f"1.0/sqrt({c_expr(base, names)})"
        return f"pow({c_expr(base, names)}, {c_expr(expo, names)})"
    name = _FUNCTIONS.get(e.func)
    if name is not None:
        return f"{name}({c_expr(e.args[0], names)})"
    raise TypeError(f"cannot print {e.func.__name__} as C")


def _factor(e: sp.Basic, names: dict[sp.Symbol, str]) -> str:
    """``e`` printed as an operand of a product or quotient (parenthesised unless atomic)."""
    text = c_expr(e, names)
    if e.is_Symbol or e.is_Function or (e.is_Number and not text.startswith("-")):
        return text
    if e.is_Number:
        return text if text.startswith("(") else f"({text})"
    return f"({text})"


@dataclass(frozen=True)
class CArgument:
    """A function argument: C name and the symbols stored in it, in order."""

    name: str
    symbols: tuple[sp.Symbol, ...]


def c_function(
    name: str,
    model: SymbolicModel,
    inputs: Sequence[CArgument],
    outputs: Sequence[tuple[str, sp.Matrix]],
    use_cse: bool = False,
) -> str:
    """Source text of ``void name(const double in[], ..., double out[])``.

    Outputs are stored row-major.  With ``use_cse`` the outputs are closed-form
    expressions and go through :func:`sympy.cse` instead of the tape program.
    """
    names: dict[sp.Symbol, str] = {}
    for arg in inputs:
        for k, s in enumerate(arg.symbols):
            names[s] = f"{arg.name}[{k}]"
    exprs = [e for _, M in outputs for e in M]
    lines: list[str] = []
    if use_cse:
        replacements, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("x"), order="canonical")
        program = replacements
        exprs = reduced
    else:
        program = model.tape.program(exprs)
    for sym, expr in program:
        lines.append(f"    const double {sym} = {c_expr(expr, names)};")
    k = 0
    for label, M in outputs:
        for r in range(M.rows):
            for c in range(M.cols):
                e = exprs[k]
                k += 1
                value = c_expr(sp.sympify(e), names) if e != 0 else "0.0"
                lines.append(f"    {label}[{r * M.cols + c}] = {value};")
    used = "\n".join(lines)
    params = [f"const double {a.name}[{max(len(a.symbols), 1)}]" for a in inputs]
    params += [f"double {label}[{M.rows * M.cols}]" for label, M in outputs]
    unused = [f"    (void){a.name};" for a in inputs if f"{a.name}[" not in used]
    body = "\n".join(unused + lines)
    return f"void {name}({', '.join(params)})\n{{\n{body}\n}}\n"


FORWARD_DYNAMICS = """int @P@_forward_dynamics(const double q[@N@], const double qd[@N@], const double tau[@N@],
                     const double theta_std[@NTH@], const double geo[@NG@], double qdd[@N@])
{
    /* D qdd = tau - h by Cholesky, D = L L^T (no matrix inverse); returns -1 if D is not positive definite */
    double A[@N@ * @N@], h[@N@];
    int i, j, k;
    @P@_D(q, theta_std, geo, A);
    @P@_h(q, qd, theta_std, geo, h);
    for (i = 0; i < @N@; i++) qdd[i] = tau[i] - h[i];
    for (j = 0; j < @N@; j++) {
        double s = A[j * @N@ + j];
        for (k = 0; k < j; k++) s -= A[j * @N@ + k] * A[j * @N@ + k];
        if (!(s > 0.0)) return -1;
        A[j * @N@ + j] = sqrt(s);
        for (i = j + 1; i < @N@; i++) {
            double r = A[i * @N@ + j];
            for (k = 0; k < j; k++) r -= A[i * @N@ + k] * A[j * @N@ + k];
            A[i * @N@ + j] = r / A[j * @N@ + j];
        }
    }
    for (i = 0; i < @N@; i++) {
        double r = qdd[i];
        for (k = 0; k < i; k++) r -= A[i * @N@ + k] * qdd[k];
        qdd[i] = r / A[i * @N@ + i];
    }
    for (i = @N@ - 1; i >= 0; i--) {
        double r = qdd[i];
        for (k = i + 1; k < @N@; k++) r -= A[k * @N@ + i] * qdd[k];
        qdd[i] = r / A[i * @N@ + i];
    }
    return 0;
}
"""

INVERSE_DYNAMICS = """void @P@_inverse_dynamics(const double q[@N@], const double qd[@N@], const double qdd[@N@],
                          const double theta_std[@NTH@], const double geo[@NG@], double tau[@N@])
{
    /* tau = D qdd + h, h = C qd + phi by recursive Newton-Euler */
    double D[@N@ * @N@];
    int i, j;
    @P@_D(q, theta_std, geo, D);
    @P@_h(q, qd, theta_std, geo, tau);
    for (i = 0; i < @N@; i++)
        for (j = 0; j < @N@; j++) tau[i] += D[i * @N@ + j] * qdd[j];
}
"""


def prototype(function_source: str) -> str:
    """The declaration of a generated C function (its signature, possibly on several lines, plus ';')."""
    return function_source.split("\n{", 1)[0] + ";"


def model_functions(model: SymbolicModel, prefix: str | None = None) -> dict[str, str]:
    """C source of D, C, phi and Y (full and base) for ``model``.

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
    base = base_parameters(model)
    Yb = sp.Matrix.hstack(*[Y[:, c] for c in base.independent])
    h = model.bias_compact
    n = model.n
    return {
        "D": c_function(f"{prefix}_D", model, [q, th, geo], [("D", model.D_compact)]),
        "h": c_function(f"{prefix}_h", model, [q, qd, th, geo], [("h", h)]),
        "forward_dynamics": FORWARD_DYNAMICS.replace("@P@", prefix)
        .replace("@N@", str(n))
        .replace("@NTH@", str(len(model.theta_std)))
        .replace("@NG@", str(max(len(model.geometry_symbols), 1))),
        "inverse_dynamics": INVERSE_DYNAMICS.replace("@P@", prefix)
        .replace("@N@", str(n))
        .replace("@NTH@", str(len(model.theta_std)))
        .replace("@NG@", str(max(len(model.geometry_symbols), 1))),
        "C": c_function(f"{prefix}_C", model, [q, qd, th, geo], [("C", model.C_compact)]),
        "phi": c_function(f"{prefix}_phi", model, [q, th, geo], [("phi", model.phi_compact)]),
        "Y": c_function(f"{prefix}_Y", model, [q, qd, v, vd, geo], [("Y", Y)], use_cse=lumped),
        "Yb": c_function(f"{prefix}_Yb", model, [q, qd, v, vd, geo], [("Yb", Yb)], use_cse=lumped),
    }
