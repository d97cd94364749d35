"""``robocheck eval``: one robot, one engine, one state, every asked quantity as JSON.

Quantities and what they need (design.md): fk (4x4), J (6xn), and the dynamic ones
M, C, bias, g, tau (needs qdd), qdd (needs tau), static_torque (needs a wrench), T, U.
The state is a :class:`refmodel.state.State`: q is always given, qd defaults to zeros,
and qdd, tau and the wrench are zeros unless given; the set of parts given on the
command line says which quantities can be evaluated. A quantity the engine cannot
provide is reported as the string "not available".
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from adapters.protocol import QUANTITY_METHODS
from refmodel.state import State
from reports.vectors import UsageError, parse_vector

QUANTITIES = QUANTITY_METHODS
DEFAULT_QUANTITIES = ("fk", "J")


def parse_quantities(text: str | None) -> tuple[str, ...]:
    """The names of ``--quantities`` (default fk, J); an unknown name is a usage error."""
    if not text:
        return DEFAULT_QUANTITIES
    names = tuple(t.strip() for t in text.split(",") if t.strip())
    for name in names:
        if name not in QUANTITIES:
            raise UsageError(f"--quantities: unknown quantity {name!r} (known: {', '.join(QUANTITIES)})")
    return names


def parse_state(n: int, q: str, qd: str | None = None, qdd: str | None = None, tau: str | None = None,
                wrench: str | None = None) -> tuple[State, frozenset[str]]:
    """The state given by the option texts of a robot with ``n`` joints, and the names of its
    parts that were given (q and qd always: qd defaults to zeros). A part not given (None or
    empty) is zeros."""
    given = {"q", "qd"}

    def part(name: str, text: str | None, length: int) -> np.ndarray:
        if not text:
            return np.zeros(length)
        given.add(name)
        return parse_vector(f"--{name}", text, length)

    state = State(q=parse_vector("--q", q, n), qd=part("qd", qd, n), qdd=part("qdd", qdd, n),
                  tau=part("tau", tau, n), wrench=part("wrench", wrench, 6))
    return state, frozenset(given)


def _jsonable(value: Any) -> Any:
    arr = np.asarray(value, dtype=float)
    return float(arr) if arr.ndim == 0 else arr.tolist()


def eval_quantities(engine: Any, state: State, given: frozenset[str] | set[str],
                    quantities: tuple[str, ...]) -> dict[str, Any]:
    """Each of ``quantities`` of ``engine`` at ``state``, as JSON values; a quantity needing a
    part not in ``given`` is a usage error (exit 2)."""
    out: dict[str, Any] = {}
    for name in quantities:
        method, needs = QUANTITIES[name]
        for need in needs:
            if need not in given:
                raise UsageError(f"--quantities: {name} needs --{need.replace('_', '-')}")
        fn: Callable[..., Any] = getattr(engine, method)
        try:
            out[name] = _jsonable(fn(*(getattr(state, need) for need in needs)))
        except NotImplementedError:
            out[name] = "not available"
    return out
