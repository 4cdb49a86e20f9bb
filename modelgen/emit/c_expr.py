"""C99 text of a SymPy expression: the small, fast printer of everything the code generator emits.

Numbers are printed as ``RT(x)`` literals of the cores' floating-point type and functions as
``rt_sin``, ``rt_sqrt``, … (``rt_real``, see ``templates/runtime/rt_real.h``), so the same text
compiles in double and in single precision.

Sums, products, integer and half powers, sin/cos/tan/exp/abs and numbers, printed in SymPy's
canonical operand order (so the text is deterministic) with the parentheses C's precedence needs.
"""

from __future__ import annotations

import sympy as sp

_FUNCTIONS = {sp.sin: "rt_sin", sp.cos: "rt_cos", sp.tan: "rt_tan", sp.exp: "rt_exp", sp.Abs: "rt_fabs"}


def literal(x: float) -> str:
    """``RT(x)``: a literal of the cores' type (``rt_real.h``: x, or xf with RT_SINGLE); always with a point."""
    return f"RT({float(x)!r})"


def c_number(x: sp.Number) -> str:
    """A SymPy number as a C literal of the cores' type (parenthesised when negative or a quotient)."""
    if x.is_Integer:
        text = literal(int(x))
    elif x.is_Rational:
        return f"({literal(x.p)}/{literal(x.q)})"
    else:
        text = literal(x)
    return f"({text})" if x.is_negative else text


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
        return literal(float(sp.pi))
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
        text = "*".join(num) if num else literal(1.0)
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
            return f"{literal(1.0)}/({c_expr(base**-expo, names)})"
        if expo == sp.Rational(1, 2):
            return f"rt_sqrt({c_expr(base, names)})"
        if expo == sp.Rational(-1, 2):
            return f"{literal(1.0)}/rt_sqrt({c_expr(base, names)})"
        return f"rt_pow({c_expr(base, names)}, {c_expr(expo, names)})"
    name = _FUNCTIONS.get(e.func)
    if name is not None:
        return f"{name}({c_expr(e.args[0], names)})"
    raise TypeError(f"cannot print {e.func.__name__} as C")


def _factor(e: sp.Basic, names: dict[sp.Symbol, str]) -> str:
    """``e`` printed as an operand of a product or quotient (parenthesised unless atomic)."""
    text = c_expr(e, names)
    if e.is_Symbol or e.is_Function or e.is_Number:  # numbers: RT(x), or parenthesised by c_number
        return text
    return f"({text})"
