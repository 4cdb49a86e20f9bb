"""A straight-line program of intermediate symbols with forward derivatives.

Blanket symbolic simplification does not scale with the number of joints, and
neither does differentiating fully expanded expressions.  The derivation
therefore records every intermediate quantity (an entry of a local rotation,
of a link Jacobian, …) as a named symbol defined by a *small* expression of
earlier symbols, together with its partial derivatives with respect to the
joint coordinates q, obtained by the chain rule from the partials of the
symbols it uses (forward-mode differentiation).  The final D, C, φ and Y are
small expressions of these symbols; substituting back gives closed forms, and
the same program is what the numeric model and the C code evaluate.
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp

ZERO = sp.Integer(0)


class Tape:
    """Ordered intermediate definitions ``symbol = expr`` with ∂/∂q.

    Symbols made by :meth:`define` can be differentiated: their partials are
    computed when first asked for (by :meth:`grad` or :meth:`partial`) and then
    recorded on the tape, so a derivation that never differentiates a quantity
    never pays for it.  Symbols made by :meth:`leaf` cannot (second derivatives
    are never needed).
    """

    def __init__(self, q: Sequence[sp.Symbol], prefix: str = "w"):
        self.q = tuple(q)
        self.n = len(self.q)
        self.prefix = prefix
        self.definitions: list[tuple[sp.Symbol, sp.Expr]] = []
        self.partials: dict[sp.Symbol, tuple[sp.Expr, ...]] = {}
        self._differentiable: dict[sp.Symbol, int] = {}  # symbol → index of its definition
        self._leaves: set[sp.Symbol] = set()
        self._q_index = {s: k for k, s in enumerate(self.q)}
        self._known: dict[sp.Expr, sp.Symbol] = {}

    # -- recording -------------------------------------------------------------
    def _symbol(self) -> sp.Symbol:
        return sp.Symbol(f"{self.prefix}{len(self.definitions)}", real=True)

    @staticmethod
    def _trivial(expr: sp.Expr) -> bool:
        # numbers, single symbols and c·symbol are cheaper inline than recorded
        if expr.is_Atom:
            return True
        if expr.is_Mul and len(expr.args) == 2:
            a, b = expr.args
            return a.is_Number and b.is_Symbol
        return False

    def define(self, expr: sp.Expr) -> sp.Expr:
        """Record ``expr`` as differentiable; return its symbol, or ``expr``
        itself when it is trivial (a number, a symbol, c·symbol).  An
        expression recorded before returns the same symbol."""
        expr = sp.sympify(expr)
        if self._trivial(expr):
            return expr
        known = self._known.get(expr)
        if known is not None and known in self._differentiable:
            return known
        sym = self._symbol()
        self._differentiable[sym] = len(self.definitions)
        self.definitions.append((sym, expr))
        self._known[expr] = sym
        return sym

    def leaf(self, expr: sp.Expr) -> sp.Expr:
        """Record ``expr`` without partials (for derivatives and outputs)."""
        expr = sp.sympify(expr)
        if self._trivial(expr):
            return expr
        known = self._known.get(expr)
        if known is not None:
            return known
        sym = self._symbol()
        self.definitions.append((sym, expr))
        self._leaves.add(sym)
        self._known[expr] = sym
        return sym

    # -- differentiation -------------------------------------------------------
    def _differentiate(self, expr: sp.Expr) -> None:
        """Record the partials of every differentiable symbol ``expr`` depends on (in definition order)."""
        defs = self.definitions
        pending: set[sp.Symbol] = set()
        stack = [s for s in expr.free_symbols if s in self._differentiable and s not in self.partials]
        while stack:
            sym = stack.pop()
            if sym in pending:
                continue
            pending.add(sym)
            body = defs[self._differentiable[sym]][1]
            stack.extend(s for s in body.free_symbols if s in self._differentiable and s not in self.partials)
        for sym in sorted(pending, key=self._differentiable.__getitem__):
            body = defs[self._differentiable[sym]][1]
            self.partials[sym] = tuple(self.leaf(self._chain_rule(body, k)) for k in range(self.n))

    def _chain_rule(self, expr: sp.Expr, k: int) -> sp.Expr:
        result = expr.diff(self.q[k]) if self.q[k] in expr.free_symbols else ZERO
        for sym in expr.free_symbols:
            grads = self.partials.get(sym)
            if grads is None:
                if sym in self._leaves:
                    raise ValueError(f"{sym} has no recorded derivative")
                continue
            if grads[k] != 0:
                result += expr.diff(sym) * grads[k]
        return result

    def partial(self, expr: sp.Expr, k: int) -> sp.Expr:
        """∂expr/∂q_k, by the chain rule through recorded symbols."""
        expr = sp.sympify(expr)
        self._differentiate(expr)
        return self._chain_rule(expr, k)

    def derivatives(self, expr: sp.Expr) -> list[sp.Expr]:
        """[∂expr/∂q_0, …, ∂expr/∂q_{n-1}]."""
        return [self.partial(expr, k) for k in range(self.n)]

    def grad(self, value: sp.Expr) -> tuple[sp.Expr, ...]:
        """Partials of a value returned by :meth:`define` (numbers: zeros)."""
        value = sp.sympify(value)
        if value in self._differentiable:
            self._differentiate(value)
            return self.partials[value]
        if value in self._q_index:
            return tuple(sp.Integer(int(k == self._q_index[value])) for k in range(self.n))
        if value.is_Atom and not (value.free_symbols & set(self.q)):
            return (ZERO,) * self.n
        return tuple(self.derivatives(value))

    # -- evaluation --------------------------------------------------------------
    def substitute(self, exprs: Sequence[sp.Expr]) -> list[sp.Expr]:
        """Replace recorded symbols in ``exprs`` by their full expressions."""
        needed = self.dependencies(exprs)
        full: dict[sp.Symbol, sp.Expr] = {}
        for sym, expr in self.definitions:
            if sym in needed:
                full[sym] = expr.xreplace(full)
        return [sp.sympify(e).xreplace(full) for e in exprs]

    def dependencies(self, exprs: Sequence[sp.Expr]) -> set[sp.Symbol]:
        """Recorded symbols that ``exprs`` need, directly or indirectly."""
        defs = dict(self.definitions)
        needed: set[sp.Symbol] = set()
        stack = [s for e in exprs for s in sp.sympify(e).free_symbols if s in defs]
        while stack:
            sym = stack.pop()
            if sym in needed:
                continue
            needed.add(sym)
            stack.extend(s for s in defs[sym].free_symbols if s in defs and s not in needed)
        return needed

    def program(self, exprs: Sequence[sp.Expr]) -> list[tuple[sp.Symbol, sp.Expr]]:
        """The definitions ``exprs`` need, in evaluation order."""
        needed = self.dependencies(exprs)
        return [(s, e) for s, e in self.definitions if s in needed]
