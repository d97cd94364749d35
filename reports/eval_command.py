"""``robocheck eval``: one robot, one engine, one state, every asked quantity as JSON.

Quantities and what they need (design.md): fk (4x4), J (6xn), and the dynamic ones
M, C, bias, g, tau (needs qdd), qdd (needs tau), static_torque (needs a wrench), T, U.
The state is a :class:`refmodel.state.State`: q is always given, qd defaults to zeros,
and qdd, tau and the wrench are zeros unless given; the set of parts given on the
command line says which quantities can be evaluated. A quantity the engine cannot
provide is reported as the string "not available".

JSON has no NaN or Infinity: a value the engine returns with non-finite entries is written
with ``null`` in their place, and ``non_finite`` says which quantities and entries
(:func:`finite_json`). qdd needs B(q) to be invertible: on a robot with no mass to invert
(links without inertial data) it is refused before the engine is asked
(:func:`check_invertible`). An engine raising while it evaluates is an
:class:`adapters.registry.EngineFailed` (one line naming the engine, the quantity and the
exception; exit code 1, as the error row ``robocheck run`` makes).
"""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import Any

import numpy as np

from adapters.protocol import QUANTITY_METHODS
from adapters.registry import EngineFailed
from refmodel.errors import RobotFileError
from refmodel.robot import Robot
from refmodel.state import State
from reports.vectors import UsageError, parse_vector

QUANTITIES = QUANTITY_METHODS
DEFAULT_QUANTITIES = ("fk", "J")


#: A number as the command line takes it: decimal, optionally signed, with an exponent
#: (no digit separators, no hexadecimal; ``inf`` and ``nan`` are refused as non-finite).
_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?|[+-]?(inf|infinity|nan)", re.IGNORECASE)


def parse_names(option: str, text: str | None, known: tuple[str, ...] | dict[str, Any] | None,
                what: str = "quantity", unique: bool = True) -> list[str] | None:
    """The comma-separated names of ``option`` (None when not given); an empty list or name, a
    name not in ``known`` (when given) or, with ``unique``, a name given twice is a usage error."""
    if text is None:
        return None
    names = [t.strip() for t in text.split(",")]
    if not any(names):
        raise UsageError(f"{option}: empty list" + (f" (give at least one of: {', '.join(known)})" if known else ""))
    for i, name in enumerate(names):
        if not name:
            raise UsageError(f"{option}[{i}]: empty name in {text!r}")
        if known is not None and name not in known:
            raise UsageError(f"{option}: unknown {what} {name!r} (known: {', '.join(known)})")
        if unique and name in names[:i]:
            raise UsageError(f"{option}: {name!r} given twice")
    return names


def parse_quantities(text: str | None) -> tuple[str, ...]:
    """The names of ``--quantities`` (default fk, J); an empty list, an unknown name or a name
    given twice is a usage error."""
    names = parse_names("--quantities", text, QUANTITIES)
    return DEFAULT_QUANTITIES if names is None else tuple(names)


def _vector(option: str, text: str, length: int) -> np.ndarray:
    """:func:`reports.vectors.parse_vector`, refusing what Python's float() takes but is no
    plain number (``1_0``, ``0x1``)."""
    for i, part in enumerate(p.strip() for p in text.split(",")):
        if part and not _NUMBER.fullmatch(part):
            raise UsageError(f"{option}[{i}]: not a number: {part!r}")
    return parse_vector(option, text, length)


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
        return _vector(f"--{name}", text, length)

    state = State(q=_vector("--q", q, n), qd=part("qd", qd, n), qdd=part("qdd", qdd, n),
                  tau=part("tau", tau, n), wrench=part("wrench", wrench, 6))
    return state, frozenset(given)


def finite_json(value: Any) -> tuple[Any, str | None]:
    """(JSON value, reason): a number or nested lists with ``None`` for each non-finite entry,
    and what was replaced (None when every entry is finite)."""
    arr = np.asarray(value, dtype=float)
    bad = ~np.isfinite(arr)
    if not bad.any():
        return (float(arr) if arr.ndim == 0 else arr.tolist()), None
    kinds = [k for k, mask in (("NaN", np.isnan(arr)), ("+inf", arr == np.inf), ("-inf", arr == -np.inf))
             if mask.any()]
    where = [list(map(int, ix)) for ix in np.argwhere(bad)[:5]] if arr.ndim else []
    more = f" and {int(bad.sum()) - 5} more" if bad.sum() > 5 else ""
    reason = (f"{int(bad.sum())} of {arr.size} entries not finite ({', '.join(kinds)}; JSON has no such numbers): "
              f"written as null" + (f" at {where}{more}" if arr.ndim else ""))
    obj = arr.astype(object)
    obj[bad] = None
    return (None if arr.ndim == 0 else obj.tolist()), reason


def check_invertible(robot: Robot, source: str, q: np.ndarray, rotor_model: str) -> None:
    """Refuse qdd on a robot whose B(q) cannot be inverted (no mass to invert: links without
    inertial data): the test of :data:`reports.crosscheck.SINGULAR_B` (cond(B) >= 1/eps)."""
    from adapters.refmodel_ import RefmodelEngine
    from reports.tolerances import condition_numbers

    B = RefmodelEngine(robot, "full" if rotor_model == "full" else "armature").mass_matrix(q)
    if condition_numbers(np.asarray(B)[None])[0] < 1 / np.finfo(float).eps:
        return
    massless = [link.name for link in robot.links if link.inertial.mass == 0]
    which = f" (links without mass: {', '.join(massless[:5])}{' ...' if len(massless) > 5 else ''})" \
        if massless else ""
    raise RobotFileError(source, "inertial", f"the robot has no mass to invert{which}: B(q) is singular, so "
                         "qdd (forward dynamics) is undefined; give the links inertial data or leave qdd out "
                         "of --quantities")


def check_needs(quantities: tuple[str, ...], given: frozenset[str] | set[str]) -> None:
    """Refuse a quantity needing a state part not given (qdd needs --tau, tau --qdd, ...)."""
    for name in quantities:
        for need in QUANTITIES[name][1]:
            if need not in given:
                raise UsageError(f"--quantities: {name} needs --{need.replace('_', '-')}")


def eval_quantities(engine: Any, state: State, given: frozenset[str] | set[str],
                    quantities: tuple[str, ...], spec: str = "engine") -> dict[str, Any]:
    """Each of ``quantities`` of ``engine`` at ``state``, as JSON values (:func:`finite_json`;
    the replaced entries listed under ``non_finite``); a quantity needing a part not in
    ``given`` is a usage error (exit 2), an engine raising an :class:`EngineFailed` naming
    ``spec``."""
    check_needs(quantities, given)
    out: dict[str, Any] = {}
    non_finite: dict[str, str] = {}
    for name in quantities:
        method, needs = QUANTITIES[name]
        fn: Callable[..., Any] | None = getattr(engine, method, None)
        if fn is None:
            out[name] = "not available"
            continue
        try:
            value = fn(*(getattr(state, need) for need in needs))
        except NotImplementedError:
            out[name] = "not available"
            continue
        except Exception as e:  # the engine's own failure, reported as run's error row is
            first = f"{type(e).__name__}: {e}".splitlines()[0]
            raise EngineFailed(f"engine {spec!r}: {name} ({method}) failed: {first}") from e
        try:
            out[name], reason = finite_json(value)
        except (TypeError, ValueError) as e:
            raise EngineFailed(f"engine {spec!r}: {name} ({method}) returned a {type(value).__name__}, "
                               f"not numbers: {e}") from e
        if reason:
            non_finite[name] = reason
    if non_finite:
        out["non_finite"] = non_finite
    return out
