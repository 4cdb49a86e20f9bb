"""Safe parsing of the numeric fields of a robot description.

A numeric field may hold a number, the name of a declared parameter, or a
small arithmetic expression of those (``-l1``, ``pi/2``, ``0.5*l2``).  The
text is parsed with :mod:`ast` and only a whitelist of node types is turned
into SymPy objects directly; nothing is ever passed to ``eval`` or
``sympify``, so ``__import__('os')`` and friends are rejected as what they
are: not numbers.
"""

from __future__ import annotations

import ast
import math
import re
from collections.abc import Mapping

import sympy as sp

from ..errors import RobotSpecError

IDENTIFIER = re.compile(r"^[A-Za-z][A-Za-z0-9_]{0,63}$")
#: C99 keywords and <math.h>/<stdlib.h> names a generated identifier must not shadow.
C_RESERVED = frozenset(
    "auto break case char const continue default do double else enum extern float for goto if inline int "
    "long register restrict return short signed sizeof static struct switch typedef union unsigned void "
    "volatile while _Bool _Complex _Imaginary bool true false NULL "
    "sin cos tan asin acos atan atan2 sinh cosh tanh exp log log10 pow sqrt fabs floor ceil fmod hypot "
    "abs div exit free malloc calloc realloc main errno".split()
)
MAX_NUMBER = 1e300
MAX_EXPRESSION_LENGTH = 200

_FUNCTIONS = {"sin": sp.sin, "cos": sp.cos, "sqrt": sp.sqrt}
_CONSTANTS = {"pi": sp.pi}


def is_identifier(name: object) -> bool:
    """True if ``name`` is usable as a parameter name (and a C identifier).

    Letters, digits and ``_``, starting with a letter, at most 64 characters,
    and not a C keyword or a standard-library name (see :data:`C_RESERVED`).
    """
    return isinstance(name, str) and bool(IDENTIFIER.fullmatch(name)) and name not in C_RESERVED


def to_sympy_number(value: float | int) -> sp.Expr:
    """Exact SymPy number for a YAML number (integers stay integers)."""
    if isinstance(value, bool):
        raise TypeError("booleans are not numbers")
    if isinstance(value, int):
        if abs(value) > MAX_NUMBER:
            raise ValueError("number too large")
        return sp.Integer(value)
    if not math.isfinite(value):
        raise ValueError("not finite")
    if float(value).is_integer():
        return sp.Integer(int(value))
    # Keep the decimal the user wrote: 0.4318 -> 2159/5000, exact.
    return sp.Rational(repr(float(value)))


def parse_quantity(
    value: object,
    symbols: Mapping[str, sp.Symbol],
    source: str,
    field: str,
) -> sp.Expr:
    """Turn a YAML scalar into a SymPy expression.

    ``symbols`` maps the declared parameter names to their SymPy symbols.
    Raises :class:`RobotSpecError` naming ``source`` and ``field`` for anything
    that is not a finite number or a whitelisted expression of declared names.
    """
    expected = "a number or an expression of declared parameters"
    if isinstance(value, bool) or value is None:
        raise RobotSpecError(source, field, expected, repr(value))
    if isinstance(value, (int, float)):
        try:
            return to_sympy_number(value)
        except (ValueError, TypeError, OverflowError):
            raise RobotSpecError(source, field, "a finite number", repr(value)) from None
    if not isinstance(value, str):
        raise RobotSpecError(source, field, expected, type(value).__name__)
    text = value.strip()
    if not text or len(text) > MAX_EXPRESSION_LENGTH:
        raise RobotSpecError(source, field, f"an expression of 1..{MAX_EXPRESSION_LENGTH} characters", text[:40])
    try:
        tree = ast.parse(text, mode="eval")
    except (SyntaxError, ValueError, RecursionError, MemoryError):
        raise RobotSpecError(source, field, expected, text) from None
    try:
        return _convert(tree.body, symbols, depth=0)
    except _Reject as exc:
        raise RobotSpecError(source, field, f"{expected} ({exc})", text) from None


class _Reject(Exception):
    pass


_BINOPS = {
    ast.Add: lambda a, b: a + b,
    ast.Sub: lambda a, b: a - b,
    ast.Mult: lambda a, b: a * b,
    ast.Div: lambda a, b: a / b,
}


def _convert(node: ast.AST, symbols: Mapping[str, sp.Symbol], depth: int) -> sp.Expr:
    if depth > 30:
        raise _Reject("expression nested too deeply")
    if isinstance(node, ast.Constant):
        if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
            raise _Reject("only numeric literals are allowed")
        try:
            return to_sympy_number(node.value)
        except (ValueError, OverflowError):
            raise _Reject("number is not finite or too large") from None
    if isinstance(node, ast.Name):
        if node.id in symbols:
            return symbols[node.id]
        if node.id in _CONSTANTS:
            return _CONSTANTS[node.id]
        raise _Reject(f"unknown name {node.id!r}; declare it under 'parameters'")
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        operand = _convert(node.operand, symbols, depth + 1)
        return -operand if isinstance(node.op, ast.USub) else operand
    if isinstance(node, ast.BinOp):
        left = _convert(node.left, symbols, depth + 1)
        right = _convert(node.right, symbols, depth + 1)
        if isinstance(node.op, ast.Pow):
            if not (right.is_Integer and abs(int(right)) <= 8) and right != sp.Rational(1, 2):
                raise _Reject("exponents must be small integers or 1/2")
            if left.is_number and left != 0 and abs(float(right)) * math.log10(max(abs(complex(left)), 1e-300)) > 300:
                raise _Reject("number too large")
            return left**right
        op = _BINOPS.get(type(node.op))
        if op is None:
            raise _Reject("only + - * / ** are allowed")
        if isinstance(node.op, ast.Div) and right == 0:
            raise _Reject("division by zero")
        result = op(left, right)
        if result.is_number and result.is_finite is not False and abs(complex(result)) > MAX_NUMBER:
            raise _Reject("number too large")
        return result
    if isinstance(node, ast.Call):
        if not isinstance(node.func, ast.Name) or node.func.id not in _FUNCTIONS:
            raise _Reject("only sin, cos and sqrt may be called")
        if len(node.args) != 1 or node.keywords:
            raise _Reject(f"{node.func.id} takes one argument")
        return _FUNCTIONS[node.func.id](_convert(node.args[0], symbols, depth + 1))
    raise _Reject(f"{type(node).__name__} is not allowed")
