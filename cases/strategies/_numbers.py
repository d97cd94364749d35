"""Number strategies shared by bodies, robots and states, and the special joint values.

Strategies are built once and cached (building them per draw costs more than drawing).
Each shrinks towards 0 (or 1 for the log-uniform magnitudes).
"""

from __future__ import annotations

import functools
import math
from typing import Any

from hypothesis import strategies as st
from hypothesis.strategies import SearchStrategy

#: Twists and angle offsets that make consecutive axes parallel, perpendicular or
#: intersecting (drawn often; generic angles otherwise). 0 comes first: shrink target.
SPECIAL_ANGLES = (0.0, math.pi / 2, -math.pi / 2, math.pi)
#: Range of joints without limits: revolute [-pi, pi] rad, prismatic [-1, 1] m
#: (as :data:`refmodel.sampling.UNLIMITED`).
UNLIMITED = {"revolute": math.pi, "prismatic": 1.0}

_SPECIAL_FIRST = st.booleans().map(lambda b: not b)  # True first: shrinks to the special value


@functools.cache
def _floats(lo: float, hi: float) -> SearchStrategy[float]:
    return st.floats(lo, hi, allow_subnormal=False)


@functools.cache
def _sampled(values: tuple[Any, ...]) -> SearchStrategy[Any]:
    return st.sampled_from(values)


@functools.cache
def _angles() -> SearchStrategy[float]:
    """An angle in rad: a special value (0, +-pi/2, pi) or a generic one in [-pi, pi]; shrinks to 0."""
    return st.one_of(st.sampled_from(SPECIAL_ANGLES), _floats(-math.pi, math.pi))


def _signed(t: tuple[float, float]) -> float:
    return t[0] * t[1]


@functools.cache
def _lengths(largest: float = 1.0, smallest: float = 0.01) -> SearchStrategy[float]:
    """0, or a signed length of magnitude in [smallest, largest] m (no denormal-sized offsets); shrinks to 0."""
    return st.one_of(st.just(0.0), st.tuples(st.sampled_from((1.0, -1.0)), _floats(smallest, largest)).map(_signed))


@functools.cache
def _offsets(largest: float) -> SearchStrategy[float]:
    """0 or any value in [-largest, largest] (tiny ones included); shrinks to 0."""
    return st.one_of(st.just(0.0), _floats(-largest, largest))


def _exp10(u: float) -> float:
    return float(10.0**u)


@functools.cache
def _log_uniform(lo_exp: float, hi_exp: float) -> SearchStrategy[float]:
    """10**u with u uniform in [lo_exp, hi_exp]; shrinks to 10**0 = 1 when 0 is in range."""
    return _floats(lo_exp, hi_exp).map(_exp10)


def _special_joint_values(kind: str, theta0: float, d0: float, lo: float, hi: float) -> list[float]:
    """Joint values that make the *total* DH angle theta0 + q of a revolute joint a multiple of
    pi/2 (0 first), or the total offset d0 + q of a prismatic joint zero (or q = 0); within [lo, hi]."""
    if kind == "revolute":
        out = []
        for k in (0, 2, 1, -1):  # total angle 0, pi, pi/2, -pi/2
            q = math.remainder(k * math.pi / 2 - theta0, 2 * math.pi)
            for cand in (q, q + 2 * math.pi, q - 2 * math.pi):
                if lo <= cand <= hi:
                    out.append(cand)
                    break
        return out
    return list(dict.fromkeys(v for v in (0.0, -d0) if lo <= v <= hi))
