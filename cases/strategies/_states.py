"""Strategies for the states of a robot: configurations (generic or near-singular), states,
and robots drawn together with a state.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from hypothesis import strategies as st
from hypothesis.strategies import SearchStrategy

from cases.strategies._numbers import _SPECIAL_FIRST, UNLIMITED, _floats, _offsets, _sampled, _special_joint_values
from cases.strategies._robots import CONVENTIONS, JOINT_KINDS, _draw_robot
from cases.strategies._validation import _check_robot, _nonnegative, _strategy, _vector
from refmodel.robot import Inertial, Robot
from refmodel.state import State


def _range(robot: Robot, i: int) -> tuple[float, float]:
    j = robot.joints[i]
    if j.limits is not None:
        return float(j.limits[0]), float(j.limits[1])
    full = UNLIMITED[j.kind]
    return -full, full


@st.composite
def configurations(draw: st.DrawFn, robot: Robot) -> np.ndarray:
    """A generic configuration q (n,) within the joint limits (revolute [-pi, pi] rad and
    prismatic [-1, 1] m where unlimited); shrinks each q_i to 0 (limits always contain 0)."""
    _check_robot(robot)
    return np.array([draw(_floats(*_range(robot, i))) for i in range(robot.n)])


def _special_values(robot: Robot, i: int) -> list[float]:
    lo, hi = _range(robot, i)
    row = robot.dh[i] if robot.dh is not None else None
    return _special_joint_values(robot.joints[i].kind, row.theta if row else 0.0, row.d if row else 0.0, lo, hi)


@st.composite
def near_singular_configurations(draw: st.DrawFn, robot: Robot, perturbation: float = 1e-6) -> np.ndarray:
    """A configuration at (or within ``perturbation`` of) a kinematically special one, on purpose.

    Each revolute joint takes a value that makes its total DH angle theta + q_i a multiple
    of pi/2 (0, pi, +-pi/2); each prismatic joint cancels its offset (d + q_i = 0) or sits
    at 0; a joint may also stay generic. With the twists 0, +-pi/2 that :func:`robots`
    draws often, these are the classical singularities: the stretched or folded elbow
    (theta = 0 or pi: consecutive links collinear), aligned wrist axes (theta_5 = 0 puts
    z_3 and z_5 on one line in a spherical wrist), a wrist centre on the shoulder axis.
    With generic twists they are special configurations but not singular. The optional
    perturbation (uniform in [-perturbation, perturbation]) probes the neighbourhood
    where J is ill-conditioned. Shrinks to the first special value and no perturbation.
    """
    _check_robot(robot)
    _nonnegative("perturbation", perturbation)
    q = []
    for i in range(robot.n):
        lo, hi = _range(robot, i)
        special = tuple(_special_values(robot, i))
        v = draw(_sampled(special)) if bool(special) and draw(_SPECIAL_FIRST) else draw(_floats(lo, hi))
        if perturbation:
            v = min(hi, max(lo, v + draw(_offsets(float(perturbation)))))
        q.append(float(v))
    return np.array(q)


def _draw_array(draw: st.DrawFn, name: str, value: Any, defaults: Sequence[SearchStrategy[float]]) -> np.ndarray:
    """Each entry from its default strategy, or the whole array from ``value`` (array or strategy)."""
    if value is None:
        return np.array([draw(s) for s in defaults], dtype=float)
    return np.asarray(draw(_strategy(name, value, _vector(len(defaults)))), dtype=float)


@st.composite
def states(
    draw: st.DrawFn,
    robot: Robot,
    q: Any = None,
    qd: Any = None,
    qdd: Any = None,
    tau: Any = None,
    wrench: Any = None,
) -> State:
    """A :class:`State` of ``robot``; each part a value or a strategy.

    Defaults: ``q`` generic (:func:`configurations`) or near-singular
    (:func:`near_singular_configurations`), half each; ``qd`` each 0 or in [-3, 3];
    ``qdd`` in [-5, 5]; ``tau`` in [-10, 10]; ``wrench`` f in [-20, 20] N, mu in [-5, 5] N m.
    Everything shrinks to 0 (q to 0 or the first special value).
    """
    _check_robot(robot)
    n = robot.n
    if q is None:
        q_s = near_singular_configurations(robot) if draw(_SPECIAL_FIRST) else configurations(robot)
        q_arr = np.asarray(draw(q_s), dtype=float)
    else:
        q_arr = _draw_array(draw, "q", q, [st.just(0.0)] * n)
    return State(
        q=q_arr,
        qd=_draw_array(draw, "qd", qd, [_offsets(3.0)] * n),
        qdd=_draw_array(draw, "qdd", qdd, [_offsets(5.0)] * n),
        tau=_draw_array(draw, "tau", tau, [_offsets(10.0)] * n),
        wrench=_draw_array(draw, "wrench", wrench, [_offsets(20.0)] * 3 + [_offsets(5.0)] * 3),
    )


@st.composite
def robots_with_states(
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
) -> tuple[Robot, State]:
    """A robot as :func:`robots` (same arguments) together with a :class:`State` of it.

    Each joint's state values (q_i, qd_i, qdd_i, tau_i, with the ranges of :func:`states`;
    q_i special as in :func:`near_singular_configurations` or generic, half each) are drawn
    with the joint itself, so that deleting a joint while shrinking leaves the state of
    the other joints unchanged: counterexamples shrink to fewer joints than with
    ``robots()`` followed by ``states(robot)``. The wrench is drawn last.
    """
    robot, drawn = _draw_robot(draw, True, min_joints, max_joints, conventions, joint_kinds, rotors, friction,
                               base_tool, limits, gravity, link_inertials)
    values = np.array([d[2] for d in drawn], dtype=float)  # (n, 4): q, qd, qdd, tau
    wrench = np.array([draw(s) for s in [_offsets(20.0)] * 3 + [_offsets(5.0)] * 3], dtype=float)
    return robot, State(q=values[:, 0].copy(), qd=values[:, 1].copy(), qdd=values[:, 2].copy(),
                        tau=values[:, 3].copy(), wrench=wrench)
