"""``robocheck eval``: one robot, one engine, one state, every asked quantity as JSON.

Quantities and what they need (design.md): fk (4x4), J (6xn), and the dynamic ones
M, C, bias, g, tau (needs qdd), qdd (needs tau), static_torque (needs a wrench), T, U.
A quantity the engine cannot provide is reported as the string "not available".
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from adapters.protocol import QUANTITY_METHODS
from reports.vectors import UsageError

QUANTITIES = QUANTITY_METHODS
DEFAULT_QUANTITIES = ("fk", "J")


@dataclass(frozen=True)
class State:
    """One state of the robot; optional parts are None when not given."""

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray | None = None
    tau: np.ndarray | None = None
    wrench: np.ndarray | None = None


def parse_quantities(text: str | None) -> tuple[str, ...]:
    if not text:
        return DEFAULT_QUANTITIES
    names = tuple(t.strip() for t in text.split(",") if t.strip())
    for name in names:
        if name not in QUANTITIES:
            raise UsageError(f"--quantities: unknown quantity {name!r} (known: {', '.join(QUANTITIES)})")
    return names


def _jsonable(value: Any) -> Any:
    arr = np.asarray(value, dtype=float)
    return float(arr) if arr.ndim == 0 else arr.tolist()


def evaluate(engine: Any, state: State, quantities: tuple[str, ...]) -> dict[str, Any]:
    """Evaluate ``quantities`` on ``engine``; missing inputs are a usage error (exit 2)."""
    out: dict[str, Any] = {}
    for name in quantities:
        method, needs = QUANTITIES[name]
        args = []
        for need in needs:
            value = getattr(state, need)
            if value is None:
                raise UsageError(f"--quantities: {name} needs --{need.replace('_', '-')}")
            args.append(value)
        fn: Callable[..., Any] = getattr(engine, method)
        try:
            out[name] = _jsonable(fn(*args))
        except NotImplementedError:
            out[name] = "not available"
    return out
