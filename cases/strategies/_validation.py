"""Argument validation of the strategies: a value or a strategy, checked at the public entry point.

Each check raises :class:`hypothesis.errors.InvalidArgument` with a message that names the
argument, what was expected and what came.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument
from hypothesis.strategies import SearchStrategy

from refmodel.robot import Robot


def _strategy(name: str, value: Any, check: Any = None) -> SearchStrategy[Any]:
    """``value`` itself if it is a strategy, else ``st.just(value)`` after ``check(name, value)``."""
    if isinstance(value, SearchStrategy):
        return value
    if check is not None:
        check(name, value)
    return st.just(value)


def _positive(name: str, value: Any) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value > 0):
        raise InvalidArgument(f"{name}: expected a finite number > 0 (or a strategy), got {value!r}")


def _nonnegative(name: str, value: Any) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value >= 0):
        raise InvalidArgument(f"{name}: expected a finite number >= 0 (or a strategy), got {value!r}")


def _finite(name: str, value: Any) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InvalidArgument(f"{name}: expected a finite number (or a strategy), got {value!r}")


def _vector(length: int) -> Any:
    def check(name: str, value: Any) -> None:
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise InvalidArgument(f"{name}: expected {length} numbers (or a strategy), got {value!r}") from None
        if arr.shape != (length,) or not np.all(np.isfinite(arr)):
            raise InvalidArgument(f"{name}: expected {length} finite numbers (or a strategy), got {value!r}")
    return check


def _rotation_matrix(name: str, value: Any) -> None:
    try:
        R = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidArgument(f"{name}: expected a 3x3 rotation matrix (or a strategy), got {value!r}") from None
    if R.shape != (3, 3) or not np.all(np.isfinite(R)) or np.abs(R.T @ R - np.eye(3)).max() > 1e-9 \
            or np.linalg.det(R) < 0:
        raise InvalidArgument(f"{name}: expected a 3x3 rotation matrix (orthonormal, det +1), got {value!r}")


def _bool(name: str, value: Any) -> None:
    if not isinstance(value, bool):
        raise InvalidArgument(f"{name}: expected True or False, got {value!r}")


def _choices(name: str, value: Any, allowed: tuple[str, ...]) -> tuple[str, ...]:
    if isinstance(value, str) or not isinstance(value, Sequence) or not value:
        raise InvalidArgument(f"{name}: expected a non-empty tuple drawn from {allowed}, got {value!r}")
    bad = [v for v in value if v not in allowed]
    if bad:
        raise InvalidArgument(f"{name}: unknown value {bad[0]!r} (allowed: {', '.join(allowed)})")
    return tuple(dict.fromkeys(value))


def _check_robot(robot: Any) -> None:
    if not isinstance(robot, Robot):
        raise InvalidArgument(f"robot: expected a refmodel Robot, got {type(robot).__name__}")
