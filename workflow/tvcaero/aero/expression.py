"""User-written model expressions (config ``fit.models``): parsed, whitelisted, compiled.

A config file is data, so an expression is never executed as Python: :func:`parse` reads it
with :mod:`ast` (which only parses) and accepts numbers, the variables ``alpha`` [deg] and
``mach``, parameters (any other name), ``+ - * / **``, unary ``-``/``+``, the constant ``pi``
and one-argument calls of :data:`FUNCTIONS`; anything else (attributes, subscripts, lambdas,
comparisons, keywords, strings) is refused with the reason. The fit uses lmfit's
``ExpressionModel`` (asteval, which also runs no arbitrary Python) on the same text; the
evaluator (:class:`tvcaero.model.evaluator.AeroModel`) uses :meth:`Expression.bind`, a tree of
closures over ``math`` (floats, at the scalar path's speed) or NumPy (arrays) functions.
"""

from __future__ import annotations

import ast
import math
import operator
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

#: The functions an expression may call: (for floats, for arrays). Names as in NumPy and
#: asteval, so that the fit (asteval) and the evaluator read them alike.
FUNCTIONS: dict[str, tuple[Callable, Callable]] = {
    "sqrt": (math.sqrt, np.sqrt),
    "abs": (abs, np.abs),
    "exp": (math.exp, np.exp),
    "log": (math.log, np.log),
    "sin": (math.sin, np.sin),
    "cos": (math.cos, np.cos),
    "tan": (math.tan, np.tan),
    "arctan": (math.atan, np.arctan),
}
CONSTANTS = {"pi": math.pi}
VARIABLES = ("alpha", "mach")
_OPERATORS = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
}
_REFUSED = {
    ast.Attribute: "attribute access (a.b)",
    ast.Subscript: "indexing (a[b])",
    ast.Compare: "comparisons",
    ast.BoolOp: "and/or",
    ast.IfExp: "if/else",
    ast.Lambda: "lambda",
    ast.Tuple: "tuples",
    ast.List: "lists",
}


@dataclass(frozen=True)
class Expression:
    """A checked expression: its text, its parameters (names other than alpha, mach,
    functions and pi, in order of first appearance) and its syntax tree."""

    text: str
    parameters: tuple[str, ...]
    tree: ast.expr

    def bind(self, values: dict[str, float], scalar: bool) -> Callable:
        """The expression as ``f(alpha, mach)`` with the parameters fixed at `values`: with
        ``math`` functions for floats (`scalar`) or NumPy's for arrays."""
        return _compile(self.tree, values, 0 if scalar else 1)

    def __call__(self, alpha, mach, **values):
        """The value at α [deg] and Mach with parameters `values`, each a float or an array
        (broadcast together: the bootstrap refits pass a column of parameter sets)."""
        scalar = all(isinstance(x, float | int) for x in (alpha, mach, *values.values()))
        return self.bind(values, scalar)(alpha, mach)


def parse(text: str) -> Expression:
    """The :class:`Expression` of `text`; ValueError saying what is not allowed."""
    if not isinstance(text, str) or not text.strip():
        raise ValueError("an expression must be a non-empty string")
    try:
        tree = ast.parse(text.strip(), mode="eval").body
    except SyntaxError as e:
        raise ValueError(f"not a valid expression ({e.msg})") from None
    parameters: list[str] = []
    _check(tree, parameters)
    if not parameters:
        raise ValueError("the expression has no parameter to fit (a name other than alpha, mach)")
    if "alpha" not in _names(tree):
        raise ValueError("the expression does not use alpha")
    return Expression(text.strip(), tuple(parameters), tree)


def _names(tree: ast.expr) -> set[str]:
    return {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)}


def _check(node: ast.expr, parameters: list[str]) -> None:
    """Refuse every construct but numbers, names, the four operators, ** and calls of
    :data:`FUNCTIONS`; collect the parameter names."""
    if isinstance(node, ast.Constant):
        if type(node.value) not in (int, float):
            raise ValueError(f"{node.value!r} is not a number")
    elif isinstance(node, ast.Name):
        if node.id in FUNCTIONS:
            raise ValueError(f"{node.id} is a function: call it, {node.id}(...)")
        if node.id not in VARIABLES and node.id not in CONSTANTS and node.id not in parameters:
            parameters.append(node.id)
    elif isinstance(node, ast.BinOp):
        if type(node.op) not in _OPERATORS and not isinstance(node.op, ast.Pow):
            raise ValueError(f"the operator {type(node.op).__name__} is not allowed (+ - * / **)")
        _check(node.left, parameters)
        _check(node.right, parameters)
    elif isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
        _check(node.operand, parameters)
    elif isinstance(node, ast.Call):
        name = node.func.id if isinstance(node.func, ast.Name) else None
        if name not in FUNCTIONS or node.keywords or len(node.args) != 1:
            raise ValueError(
                f"only one-argument calls of {', '.join(FUNCTIONS)} are allowed"
                + (f"; not {name}" if name and name not in FUNCTIONS else "")
            )
        _check(node.args[0], parameters)
    else:
        what = _REFUSED.get(type(node), type(node).__name__)
        raise ValueError(f"{what} is not allowed in a model expression")


def _compile(node: ast.expr, values: dict[str, float], kind: int) -> Callable:
    """``f(alpha, mach)`` for a checked `node`; `kind` 0: math functions, 1: NumPy's."""
    if isinstance(node, ast.Constant):
        number = float(node.value)
        return lambda a, m: number
    if isinstance(node, ast.Name):
        if node.id == "alpha":
            return lambda a, m: a
        if node.id == "mach":
            return lambda a, m: m
        value = CONSTANTS[node.id] if node.id in CONSTANTS else values[node.id]
        number = float(value) if kind == 0 else np.asarray(value, float)
        return lambda a, m: number
    if isinstance(node, ast.UnaryOp):
        inner = _compile(node.operand, values, kind)
        return (lambda a, m: -inner(a, m)) if isinstance(node.op, ast.USub) else inner
    if isinstance(node, ast.Call):
        function = FUNCTIONS[node.func.id][kind]
        argument = _compile(node.args[0], values, kind)
        return lambda a, m: function(argument(a, m))
    left, right = _compile(node.left, values, kind), _compile(node.right, values, kind)
    if isinstance(node.op, ast.Pow):
        power = math.pow if kind == 0 else np.power  # math.pow: no complex from (-x)**0.5
        return lambda a, m: power(left(a, m), right(a, m))
    op = _OPERATORS[type(node.op)]
    return lambda a, m: op(left(a, m), right(a, m))


def asteval_clashes(expression: Expression) -> list[str]:
    """The parameters of `expression` that asteval (the fit's evaluator) predefines (``e``,
    ``inf``, ``sinh``, …): it would read them as its own symbols, not as parameters."""
    from asteval import make_symbol_table

    symbols = make_symbol_table()
    return [p for p in expression.parameters if p in symbols]
