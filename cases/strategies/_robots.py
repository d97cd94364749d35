"""Strategies for robots: DH rows, base and tool poses, gravities, and whole robots.

A robot is drawn as a convention, then a list of joints (one span per joint: its DH row,
the data of the link it moves and, for :func:`cases.strategies.robots_with_states`, its
state values), then base, tool and gravity; the shrinker deletes whole joints.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Sequence
from typing import Any, cast

import numpy as np
from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument
from hypothesis.strategies import SearchStrategy

from cases.strategies._bodies import inertials, rotors
from cases.strategies._numbers import (
    _SPECIAL_FIRST,
    UNLIMITED,
    _angles,
    _floats,
    _lengths,
    _offsets,
    _sampled,
    _special_joint_values,
)
from cases.strategies._validation import _bool, _choices, _finite, _strategy, _vector
from refmodel.robot import DHRow, Inertial, LinkSpec, Robot, robot_from_dh

STANDARD_GRAVITY = (0.0, 0.0, -9.81)
CONVENTIONS = ("dh", "mdh")
JOINT_KINDS = ("revolute", "prismatic")


@st.composite
def dh_rows(
    draw: st.DrawFn,
    joint_kinds: Sequence[str] = JOINT_KINDS,
    a: float | SearchStrategy[float] | None = None,
    alpha: float | SearchStrategy[float] | None = None,
    d: float | SearchStrategy[float] | None = None,
    theta: float | SearchStrategy[float] | None = None,
) -> DHRow:
    """One DH (or MDH) row: joint kind from ``joint_kinds``; lengths ``a``, ``d`` 0 or
    +-[0.01, 1] m; angles ``alpha``, ``theta`` a special value (0, +-pi/2, pi: parallel or
    intersecting axes) or generic in [-pi, pi]. Shrinks to the first kind and all zeros."""
    kinds = _choices("joint_kinds", joint_kinds, JOINT_KINDS)
    return DHRow(
        joint=draw(_sampled(kinds)),
        a=float(draw(_lengths() if a is None else _strategy("a", a, _finite))),
        alpha=float(draw(_angles() if alpha is None else _strategy("alpha", alpha, _finite))),
        d=float(draw(_lengths() if d is None else _strategy("d", d, _finite))),
        theta=float(draw(_angles() if theta is None else _strategy("theta", theta, _finite))),
    )


@st.composite
def poses(draw: st.DrawFn) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """A base or tool transform as (xyz, rpy): xyz each 0 or in [-0.5, 0.5] m, rpy angles; shrinks to zeros."""
    xyz = tuple(float(draw(_offsets(0.5))) for _ in range(3))
    rpy = tuple(float(draw(_angles())) for _ in range(3))
    return xyz, rpy  # type: ignore[return-value]


@st.composite
def _limits(draw: st.DrawFn, kind: str) -> tuple[float, float]:
    """Joint limits containing 0: [-a, b] with a, b in (0.1, full range]."""
    full = UNLIMITED[kind]
    lo = -draw(_floats(0.1 * full, full))
    hi = draw(_floats(0.1 * full, full))
    return float(lo), float(hi)


def gravities() -> SearchStrategy[tuple[float, float, float]]:
    """g0 in base axes: (0, 0, -9.81), or 9.81 m/s^2 in a random direction; shrinks to the former."""
    def direction(v: tuple[float, float, float]) -> tuple[float, float, float]:
        a = np.array(v)
        n = float(np.linalg.norm(a))
        a = np.array([0.0, 0.0, -1.0]) if n < 1e-3 else a / n
        return tuple(float(x) for x in 9.81 * a)  # type: ignore[return-value]
    generic = st.tuples(*(_floats(-1.0, 1.0) for _ in range(3))).map(direction)
    return st.one_of(st.just(STANDARD_GRAVITY), generic)


@st.composite
def _joint_list(draw: st.DrawFn, joint_s: SearchStrategy[Any], min_joints: int, max_joints: int) -> list[Any]:
    """min_joints..max_joints joints: the count first, then one span per joint (row, link data
    and, for robots_with_states, state values together). When the shrinker lowers the count
    it deletes whole joints and keeps the rightmost ones (Hypothesis' size-dependency
    deletion), so a failing example loses any joint it does not need, first or last."""
    n = draw(st.integers(min_joints, max_joints))
    return [draw(joint_s) for _ in range(n)]


def _draw_robot(draw: st.DrawFn, with_state: bool, min_joints: Any, max_joints: Any, conventions: Any,
                joint_kinds: Any, rotors: Any, friction: Any, base_tool: Any, limits: Any, gravity: Any,
                link_inertials: Any) -> tuple[Robot, list[tuple[Any, ...]]]:
    """Validate the arguments of :func:`robots`, then draw the convention, the joints (with their
    state values if ``with_state``), base, tool and gravity; return the robot and the joints drawn."""
    for name, value in (("min_joints", min_joints), ("max_joints", max_joints)):
        if isinstance(value, bool) or not isinstance(value, int):
            raise InvalidArgument(f"{name}: expected an integer, got {value!r}")
    if min_joints < 1:
        raise InvalidArgument(f"min_joints: a robot needs at least one joint, got min_joints={min_joints}")
    if max_joints < min_joints:
        raise InvalidArgument(f"max_joints: must be >= min_joints={min_joints}, got max_joints={max_joints}")
    convs = _choices("conventions", conventions, CONVENTIONS)
    kinds = _choices("joint_kinds", joint_kinds, JOINT_KINDS)
    for name, flag in (("rotors", rotors), ("base_tool", base_tool), ("limits", limits)):
        _bool(name, flag)
    if friction not in (True, False, "viscous"):
        raise InvalidArgument(f"friction: expected True, False or 'viscous', got {friction!r}")
    if link_inertials is not None and not isinstance(link_inertials, SearchStrategy):
        raise InvalidArgument(f"link_inertials: expected a strategy of Inertial, got {link_inertials!r}")
    g_strategy = _GRAVITIES if gravity is None else _strategy("gravity", gravity, _vector(3))

    convention = draw(_sampled(convs))
    joint_s = _joints(kinds, rotors, friction, limits, link_inertials, with_state)
    drawn = draw(_joint_list(joint_s, min_joints, max_joints))
    rows = [d[0] for d in drawn]
    specs = [dataclasses.replace(d[1], name=f"link{i + 1}") for i, d in enumerate(drawn)]
    base = draw(_MAYBE_POSE) if base_tool else None
    tool = draw(_MAYBE_POSE) if base_tool else None
    g0 = cast(tuple[float, float, float], tuple(float(x) for x in draw(g_strategy)))
    kinds_tag = "".join("R" if r.joint == "revolute" else "P" for r in rows)
    robot = robot_from_dh(
        f"hypothesis_{kinds_tag}_{convention}", rows, specs, convention=convention,  # type: ignore[arg-type]
        gravity=g0, base=base, tool=tool, source="cases.strategies.robots (Hypothesis)",
    )
    return robot, drawn


@st.composite
def robots(
    draw: st.DrawFn,
    min_joints: int = 1,
    max_joints: int = 8,
    conventions: Sequence[str] = CONVENTIONS,
    joint_kinds: Sequence[str] = JOINT_KINDS,
    rotors: bool = True,
    friction: bool | str = True,
    base_tool: bool = True,
    limits: bool = True,
    gravity: Sequence[float] | SearchStrategy[Any] | None = None,
    link_inertials: SearchStrategy[Inertial] | None = None,
) -> Robot:
    """A random serial robot (refmodel :class:`~refmodel.robot.Robot` from a DH/MDH table).

    - ``min_joints``..``max_joints`` joints (1 <= min <= max), each of a kind in
      ``joint_kinds``, in one of ``conventions`` ("dh" standard, "mdh" Craig);
    - DH rows by :func:`dh_rows` (special twists 0, +-pi/2, pi make axes parallel or
      intersecting); optional base and tool transforms (``base_tool``);
    - inertial data by ``link_inertials`` (default :func:`inertials`);
    - optional ``rotors`` (about half the joints, :func:`rotors`), ``friction`` (viscous
      F_v in [0, 2], Coulomb F_s in [0, 1], each 0 half the time; ``"viscous"``: no
      Coulomb friction) and joint ``limits``;
    - ``gravity``: g0 in base axes (m/s^2), a vector or a strategy (default :func:`gravities`).

    Shrinks towards ``min_joints`` revolute joints of the first convention, zero DH
    parameters, no base/tool, unit masses, aligned principal axes, no rotors, friction
    or limits, and g0 = (0, 0, -9.81). The joints are drawn as one list (row and link data
    of a joint together), so that the shrinker deletes whole joints.
    """
    robot, _ = _draw_robot(draw, False, min_joints, max_joints, conventions, joint_kinds, rotors, friction,
                           base_tool, limits, gravity, link_inertials)
    return robot


@st.composite
def _joint(
    draw: st.DrawFn, kinds: tuple[str, ...], rotors: bool, friction: bool | str, limits: bool,
    link_inertials: SearchStrategy[Inertial] | None, with_state: bool,
) -> tuple[Any, ...]:
    """One joint of :func:`robots`: its DH row, the data of the link it moves, and (with_state)
    its state values (q_i, qd_i, qdd_i, tau_i)."""
    row = draw(_default_rows(kinds))
    inertial = draw(_DEFAULT_INERTIALS if link_inertials is None else link_inertials)
    if not isinstance(inertial, Inertial):
        raise InvalidArgument(f"link_inertials: drew {inertial!r}, not a refmodel Inertial")
    rotor = draw(_MAYBE_ROTOR) if rotors else None
    fv = float(draw(_VISCOUS)) if friction else 0.0
    fs = float(draw(_COULOMB)) if friction is True else 0.0
    lim = draw(_maybe_limits(row.joint)) if limits else None
    spec = LinkSpec("link", inertial, limits=lim, viscous_friction=fv, coulomb_friction=fs, rotor=rotor)
    if not with_state:
        return row, spec
    lo, hi = lim if lim is not None else (-UNLIMITED[row.joint], UNLIMITED[row.joint])
    special = tuple(_special_joint_values(row.joint, row.theta, row.d, lo, hi))
    if bool(special) and draw(_SPECIAL_FIRST):
        q = min(hi, max(lo, draw(_sampled(special)) + draw(_offsets(1e-6))))
    else:
        q = draw(_floats(lo, hi))
    return row, spec, (q, draw(_offsets(3.0)), draw(_offsets(5.0)), draw(_offsets(10.0)))


@functools.cache
def _joints(kinds: tuple[str, ...], rotors: bool, friction: bool | str, limits: bool,
            link_inertials: SearchStrategy[Inertial] | None, with_state: bool) -> SearchStrategy[tuple[Any, ...]]:
    return _joint(kinds, rotors, friction, limits, link_inertials, with_state)


@functools.cache
def _default_rows(kinds: tuple[str, ...]) -> SearchStrategy[DHRow]:
    return dh_rows(joint_kinds=kinds)


@functools.cache
def _maybe_limits(kind: str) -> SearchStrategy[tuple[float, float] | None]:
    return st.one_of(st.none(), _limits(kind))


_DEFAULT_INERTIALS = inertials()
_MAYBE_ROTOR = st.one_of(st.none(), rotors())
_VISCOUS = st.one_of(st.just(0.0), st.floats(0.0, 2.0))
_COULOMB = st.one_of(st.just(0.0), st.floats(0.0, 1.0))
_MAYBE_POSE = st.one_of(st.none(), poses())
_GRAVITIES = gravities()
