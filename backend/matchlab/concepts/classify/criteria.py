"""Desirability criteria as small expressions over a primitive's columns (thesis Listing 4.3).

The thesis hard-codes ``desirable criteria = goal difference > 0``. Here a criterion is a short
expression such as ``"goal_difference > 0"`` or ``"success == 1 and duration < 40"``, evaluated
element-wise on named columns (one value per primitive). Only comparisons, ``and``/``or``/``not``,
arithmetic, ``abs``, names and numbers are accepted: the text is parsed with :mod:`ast` and walked
here, never handed to ``eval``.
"""

from __future__ import annotations

import ast
import operator
from collections.abc import Mapping

import numpy as np

from matchlab.errors import AnalysisError

_COMPARE = {
    ast.Gt: np.greater,
    ast.GtE: np.greater_equal,
    ast.Lt: np.less,
    ast.LtE: np.less_equal,
    ast.Eq: np.equal,
    ast.NotEq: np.not_equal,
}
_BINARY = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
}
_FUNCTIONS = {"abs": np.abs}


def evaluate_criterion(expression: str, columns: Mapping[str, np.ndarray]) -> np.ndarray:
    """Evaluate ``expression`` on ``columns`` (name -> (n,) values); returns (n,) bool.

    A comparison involving NaN is False, so a primitive with a missing value never matches.
    Raises :class:`AnalysisError` for a syntax error, an unknown name or a construct outside the
    small language described in the module docstring.
    """
    try:
        tree = ast.parse(expression, mode="eval")
    except SyntaxError as exc:
        raise AnalysisError(f"criterion {expression!r} is not a valid expression: {exc.msg}") from None
    lengths = {len(np.atleast_1d(v)) for v in columns.values()}
    if len(lengths) > 1:
        raise AnalysisError(f"criterion columns have different lengths: {sorted(lengths)}")
    n = lengths.pop() if lengths else 0
    value = _Evaluator(expression, columns).visit(tree.body)
    out = np.broadcast_to(np.asarray(value), (n,))
    if out.dtype != bool:
        raise AnalysisError(f"criterion {expression!r} must be a comparison, not a number")
    return np.array(out, dtype=bool)


class _Evaluator:
    def __init__(self, expression: str, columns: Mapping[str, np.ndarray]):
        self.expression = expression
        self.columns = columns

    def fail(self, what: str):
        raise AnalysisError(f"criterion {self.expression!r}: {what}")

    def visit(self, node: ast.AST):
        method = getattr(self, "visit_" + type(node).__name__, None)
        if method is None:
            self.fail(f"{type(node).__name__} is not allowed")
        return method(node)

    def visit_Name(self, node: ast.Name):
        if node.id not in self.columns:
            self.fail(f"unknown column {node.id!r} (known: {', '.join(sorted(self.columns))})")
        return np.asarray(self.columns[node.id], dtype=float)

    def visit_Constant(self, node: ast.Constant):
        if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
            self.fail(f"constant {node.value!r} is not a number")
        return float(node.value)

    def visit_UnaryOp(self, node: ast.UnaryOp):
        operand = self.visit(node.operand)
        if isinstance(node.op, ast.USub):
            return -operand
        if isinstance(node.op, ast.UAdd):
            return operand
        if isinstance(node.op, ast.Not):
            return np.logical_not(self._bool(operand))
        self.fail(f"operator {type(node.op).__name__} is not allowed")

    def visit_BinOp(self, node: ast.BinOp):
        op = _BINARY.get(type(node.op))
        if op is None:
            self.fail(f"operator {type(node.op).__name__} is not allowed")
        with np.errstate(divide="ignore", invalid="ignore"):
            return op(self.visit(node.left), self.visit(node.right))

    def visit_BoolOp(self, node: ast.BoolOp):
        values = [self._bool(self.visit(v)) for v in node.values]
        combine = np.logical_and if isinstance(node.op, ast.And) else np.logical_or
        out = values[0]
        for v in values[1:]:
            out = combine(out, v)
        return out

    def visit_Compare(self, node: ast.Compare):
        left = self.visit(node.left)
        out = None
        for op, comparator in zip(node.ops, node.comparators):
            fn = _COMPARE.get(type(op))
            if fn is None:
                self.fail(f"comparison {type(op).__name__} is not allowed")
            right = self.visit(comparator)
            with np.errstate(invalid="ignore"):
                part = fn(left, right)
            out = part if out is None else np.logical_and(out, part)
            left = right
        return out

    def visit_Call(self, node: ast.Call):
        if not isinstance(node.func, ast.Name) or node.func.id not in _FUNCTIONS or node.keywords:
            self.fail("only abs(...) may be called")
        if len(node.args) != 1:
            self.fail("abs takes one argument")
        return _FUNCTIONS[node.func.id](self.visit(node.args[0]))

    def _bool(self, value):
        value = np.asarray(value)
        if value.dtype != bool:
            self.fail("and/or/not need comparisons on both sides")
        return value
