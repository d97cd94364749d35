"""The state of a robot: the one type every layer passes around.

A state is q, qd, qdd, tau of shape (..., n) (rad or m, per s and s^2; N m or N) and the
wrench gamma_e = [f_e; mu_e] of shape (..., 6) exerted by the end-effector on the
environment, in base axes, moment about p_e (N, N m); design.md, "Conventions". One
state has shape (n,) parts; a batch of N states (N, n) parts, indexed by ``state[k]``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

#: The parts of a state, in order.
PARTS = ("q", "qd", "qdd", "tau", "wrench")


@dataclass(frozen=True, repr=False, eq=False)
class State:
    """q, qd, qdd, tau (..., n) and wrench (..., 6); see the module docstring."""

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray
    wrench: np.ndarray

    def __len__(self) -> int:
        """Number of states in a batch (the leading size of q)."""
        return len(self.q)

    def __getitem__(self, k: int) -> State:
        """State k of a batch."""
        return State(*(getattr(self, p)[k] for p in PARTS))

    def to_dict(self) -> dict[str, Any]:
        """Every part as (nested) lists of Python floats."""
        return {p: np.asarray(getattr(self, p), dtype=float).tolist() for p in PARTS}

    def __repr__(self) -> str:
        fields = ", ".join(f"{p}={_exact(getattr(self, p))}" for p in PARTS)
        return f"State({fields})"

    def _repr_pretty_(self, p: Any, cycle: bool) -> None:  # Hypothesis' printer: one line, exact floats
        p.text(repr(self))


def _exact(x: np.ndarray) -> str:
    """A part as a bracketed list of repr floats (round-trips exactly)."""
    a = np.asarray(x, dtype=float)
    if a.ndim == 0:
        return repr(float(a))
    return "[" + ", ".join(_exact(v) for v in a) + "]"
