"""Turning parsed answers (:mod:`cases.exercises.parser` trees) into SymPy expressions or
numbers, without ever evaluating Python.

Both walks are over the whitelisted node types only (numbers, names, the functions of
:data:`cases.exercises.parser.FUNCTIONS`, sums, products, rational powers); the tree depth is
bounded by the parser (nesting depth 50, sums and products are n-ary), so plain
recursion is safe.

- :func:`to_sympy` maps names through a table (symbols for variables and parameters,
  expressions for definitions) and builds the SymPy expression; decimal literals become
  exact rationals.
- :func:`numeric_values` computes float64 values with numpy for a batch of samples: names map
  to arrays of shape (N,), the result has shape (N,). Domain errors (sqrt of a negative,
  log of 0) give NaN, reported by the checker as "not a real number".
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from fractions import Fraction
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from cases.exercises.parser import Call, Node, Num, Pow, Prod, Sum, Sym

if TYPE_CHECKING:
    import sympy as sp

_NUMPY = {
    "sin": np.sin, "cos": np.cos, "tan": np.tan, "asin": np.arcsin, "acos": np.arccos, "atan": np.arctan,
    "atan2": np.arctan2, "sqrt": np.sqrt, "exp": np.exp, "log": np.log, "abs": np.abs,
}


def _sympy_functions() -> dict[str, object]:
    import sympy as sp

    return {"sin": sp.sin, "cos": sp.cos, "tan": sp.tan, "asin": sp.asin, "acos": sp.acos, "atan": sp.atan,
            "atan2": sp.atan2, "sqrt": sp.sqrt, "exp": sp.exp, "log": sp.log, "abs": sp.Abs}


def to_sympy(node: Node, names: Mapping[str, sp.Basic]) -> sp.Expr:
    """The SymPy expression of a parsed tree; every name must be in ``names``."""
    import sympy as sp

    funcs = _sympy_functions()

    def walk(x: Node) -> sp.Expr:
        if isinstance(x, Num):
            return sp.Rational(x.value.numerator, x.value.denominator)
        if isinstance(x, Sym):
            return sp.pi if x.name == "pi" else names[x.name]
        if isinstance(x, Call):
            return funcs[x.func](*(walk(a) for a in x.args))  # type: ignore[operator]
        if isinstance(x, Sum):
            return sp.Add(*(walk(t) if s == 1 else -walk(t) for s, t in x.terms))
        if isinstance(x, Prod):
            return sp.Mul(*(walk(f) if e == 1 else 1 / walk(f) for e, f in x.factors))
        if isinstance(x, Pow):
            return walk(x.base) ** sp.Rational(x.exp.numerator, x.exp.denominator)
        raise TypeError(f"not an answer node: {type(x).__name__}")

    return walk(node)


def _as_float(v: Fraction) -> float:
    """float(v), or +-inf beyond the float range (the parser folds 1e30^12 exactly)."""
    try:
        return float(v)
    except OverflowError:
        return math.inf if v > 0 else -math.inf


def numeric_values(node: Node, env: Mapping[str, NDArray], size: int) -> NDArray:
    """Values of a parsed tree for ``size`` samples; ``env`` maps names to arrays (size,)."""

    def walk(x: Node) -> NDArray:
        if isinstance(x, Num):
            return np.full(size, _as_float(x.value))
        if isinstance(x, Sym):
            return np.full(size, np.pi) if x.name == "pi" else np.broadcast_to(env[x.name], (size,))
        if isinstance(x, Call):
            return _NUMPY[x.func](*(walk(a) for a in x.args))
        if isinstance(x, Sum):
            out = np.zeros(size)
            for s, t in x.terms:
                out = out + walk(t) if s == 1 else out - walk(t)
            return out
        if isinstance(x, Prod):
            out = np.ones(size)
            for e, f in x.factors:
                out = out * walk(f) if e == 1 else out / walk(f)
            return out
        if isinstance(x, Pow):
            b = walk(x.base)
            k = x.exp
            return b ** int(k) if k.denominator == 1 else np.power(b, float(k))
        raise TypeError(f"not an answer node: {type(x).__name__}")

    with np.errstate(all="ignore"):
        return np.asarray(walk(node), dtype=float)
