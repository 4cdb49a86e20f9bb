"""SymPy → CasADi translation of the derivation's straight-line program.

Each recorded intermediate becomes one CasADi SX node, so the sharing of the
tape is kept and evaluation costs what the program costs.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import casadi as ca
import sympy as sp

from ..derivation.tape import Tape


class SympyToCasadi:
    """Translate SymPy expressions, with a memo over shared sub-expressions."""

    def __init__(self, symbols: Mapping[sp.Symbol, ca.SX]):
        self.env: dict[sp.Basic, ca.SX] = dict(symbols)

    def __call__(self, expr: sp.Basic) -> ca.SX:
        hit = self.env.get(expr)
        if hit is not None:
            return hit
        result = self._convert(expr)
        if not expr.is_Atom:
            self.env[expr] = result
        return result

    def _convert(self, e: sp.Basic) -> ca.SX:
        if e.is_Number:
            return ca.SX(float(e))
        if e is sp.pi:
            return ca.SX(float(sp.pi))
        if e.is_Symbol:
            raise KeyError(f"no CasADi value for symbol {e}")
        if e.is_Add:
            args = [self(a) for a in e.args]
            total = args[0]
            for a in args[1:]:
                total = total + a
            return total
        if e.is_Mul:
            args = [self(a) for a in e.args]
            total = args[0]
            for a in args[1:]:
                total = total * a
            return total
        if e.is_Pow:
            base, expo = e.args
            b = self(base)
            if expo.is_Integer:
                k = int(expo)
                if k == 2:
                    return b * b
                if k == -1:
                    return 1 / b
                return b**k
            if expo == sp.Rational(1, 2):
                return ca.sqrt(b)
            return b ** self(expo)
        func = {sp.sin: ca.sin, sp.cos: ca.cos, sp.tan: ca.tan, sp.exp: ca.exp, sp.Abs: ca.fabs}.get(e.func)
        if func is not None:
            return func(self(e.args[0]))
        raise TypeError(f"cannot translate {e.func.__name__} to CasADi")


def casadi_function(
    name: str,
    tape: Tape,
    inputs: Sequence[tuple[str, Sequence[sp.Symbol]]],
    outputs: Sequence[tuple[str, sp.Matrix]],
) -> ca.Function:
    """CasADi Function evaluating ``outputs`` (matrices over tape symbols)."""
    sx_inputs = []
    env: dict[sp.Symbol, ca.SX] = {}
    for label, syms in inputs:
        x = ca.SX.sym(label, len(syms))
        sx_inputs.append(x)
        for k, s in enumerate(syms):
            env[s] = x[k]
    conv = SympyToCasadi(env)
    exprs = [e for _, M in outputs for e in M]
    for sym, expr in tape.program(exprs):
        conv.env[sym] = conv(expr)
    sx_outputs = []
    for _label, M in outputs:
        out = ca.SX.zeros(M.rows, M.cols)
        for r in range(M.rows):
            for c in range(M.cols):
                if M[r, c] != 0:
                    out[r, c] = conv(M[r, c])
        sx_outputs.append(out)
    return ca.Function(name, sx_inputs, sx_outputs, [lbl for lbl, _ in inputs], [lbl for lbl, _ in outputs])
