"""Hypothesis strategies for random serial robots and their states (public API).

Every strategy builds valid data *by construction* (no filtering) and returns refmodel
objects: :func:`robots` gives a :class:`refmodel.robot.Robot` built from a random standard
or modified DH table (so it can be written back as a TOML robot file with
:func:`refmodel.robot_toml.save_robot_toml`), :func:`states` a :class:`State`
(q, qd, qdd, tau, wrench) for a given robot, :func:`robots_with_states` both at once
(each joint's state drawn with the joint, which shrinks to fewer joints). Building
blocks: :func:`rotations`, :func:`inertials`, :func:`rotors`, :func:`dh_rows`,
:func:`poses`, :func:`gravities`, :func:`configurations`,
:func:`near_singular_configurations`.

Arguments accept a value or a strategy (``mass=2.0`` or ``mass=st.floats(1, 3)``) and are
validated: a bad argument raises :class:`hypothesis.errors.InvalidArgument` naming it.

What examples shrink towards (the simplest robot that still fails):

- few joints (``min_joints``), the first convention and joint kind listed;
- DH parameters 0 (zero lengths, offsets and twists), no base or tool transform,
  gravity (0, 0, -9.81);
- unit masses (1 kg), unit radius of gyration, isotropic "solid" tensors in aligned
  principal axes (identity rotation), centre of mass at the link-frame origin;
- no rotors, no friction, no joint limits;
- states: q = 0 (or the nearest special angle), qd = qdd = tau = 0, zero wrench.

Physical validity (design.md, "Link inertial data"; Siciliano 7.2.1): principal moments
are built from second moments s_x, s_y, s_z > 0 of the mass distribution,
I_1 = s_y + s_z, I_2 = s_x + s_z, I_3 = s_x + s_y, which obey the triangle inequality
for any s > 0; thin rods (two s tiny) and flat plates (one s tiny) sit within a relative
``limit_slack`` (default 1e-6) of it, e.g. a plate with I_3 = (I_1 + I_2)(1 - 1e-6). The
tensor about the centre of mass is R diag(I) R^T with a random rotation R. Masses span
four orders of magnitude (10**u kg, u in [-2, 2]). Every engine accepts these robots:
mass > 0 on every link and a triangle-inequality slack far above MuJoCo's (strict, the
adapter allows 1e-9).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Sequence
from typing import Any, cast

import numpy as np
from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument
from hypothesis.strategies import SearchStrategy

from refmodel.axis_angle import axis_angle_to_matrix
from refmodel.robot import DHRow, Inertial, LinkSpec, Robot, Rotor, robot_from_dh
from refmodel.state import State

#: Twists and angle offsets that make consecutive axes parallel, perpendicular or
#: intersecting (drawn often; generic angles otherwise). 0 comes first: shrink target.
SPECIAL_ANGLES = (0.0, math.pi / 2, -math.pi / 2, math.pi)
#: Range of joints without limits: revolute [-pi, pi] rad, prismatic [-1, 1] m
#: (as :data:`refmodel.sampling.UNLIMITED`).
UNLIMITED = {"revolute": math.pi, "prismatic": 1.0}
STANDARD_GRAVITY = (0.0, 0.0, -9.81)
CONVENTIONS = ("dh", "mdh")
JOINT_KINDS = ("revolute", "prismatic")
SHAPES = ("solid", "plate", "rod")


# ----------------------------------------------------------------------------- argument handling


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


# ----------------------------------------------------------------------------- numbers


# Strategies are built once and cached (building them per draw costs more than drawing).


@functools.cache
def _floats(lo: float, hi: float) -> SearchStrategy[float]:
    return st.floats(lo, hi, allow_subnormal=False)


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


# ----------------------------------------------------------------------------- rotations and inertia


def _cube_rotations() -> list[np.ndarray]:
    """The 24 rotations that map coordinate axes onto coordinate axes (signed permutations, det +1)."""
    out = []
    for perm in ((0, 1, 2), (0, 2, 1), (1, 0, 2), (1, 2, 0), (2, 0, 1), (2, 1, 0)):
        for signs in np.ndindex(2, 2, 2):
            R = np.zeros((3, 3))
            for row, (col, s) in enumerate(zip(perm, signs)):
                R[row, col] = -1.0 if s else 1.0
            if np.linalg.det(R) > 0:
                out.append(R)
    return out


_CUBE = _cube_rotations()
_CUBE_INDEX = st.integers(0, len(_CUBE) - 1)
_ROTATION_KINDS = st.sampled_from(("identity", "aligned", "generic"))
_SHAPES = st.sampled_from(SHAPES)
_THIN_AXIS = st.sampled_from((2, 1, 0))
_SIGN = st.sampled_from((1.0, -1.0))
_FRACTION = st.floats(0.0, 0.99)
_SPECIAL_FIRST = st.booleans().map(lambda b: not b)  # True first: shrinks to the special value


@st.composite
def rotations(draw: st.DrawFn) -> np.ndarray:
    """A rotation matrix (3, 3): the identity, one of the 24 axis-aligned rotations, or a generic one.

    Generic rotations are by an angle in [0, pi] about a random unit axis. Shrinks to the
    identity (then to small angles about z).
    """
    kind = draw(_ROTATION_KINDS)
    if kind == "identity":
        return np.eye(3)
    if kind == "aligned":
        return _CUBE[draw(_CUBE_INDEX)].copy()
    theta = draw(_floats(0.0, math.pi))
    axis = np.array([draw(_floats(-1.0, 1.0)) for _ in range(3)])
    norm = float(np.linalg.norm(axis))
    axis = np.array([0.0, 0.0, 1.0]) if norm < 1e-3 else axis / norm
    R = axis_angle_to_matrix(theta, axis)
    U, _, Vt = np.linalg.svd(R)  # re-orthonormalise to rounding
    return U @ Vt


@st.composite
def inertials(
    draw: st.DrawFn,
    mass: float | SearchStrategy[float] | None = None,
    com: Sequence[float] | SearchStrategy[Any] | None = None,
    radius: float | SearchStrategy[float] | None = None,
    rotation: np.ndarray | SearchStrategy[np.ndarray] | None = None,
    shape: str | SearchStrategy[str] | None = None,
    limit_slack: float = 1e-6,
) -> Inertial:
    """Physically valid inertial data of one link (mass, centre of mass, tensor about it).

    - ``mass`` (kg): default 10**u, u in [-2, 2] (0.01 kg to 100 kg); shrinks to 1 kg.
    - ``com`` (3,) in the link frame (m): default each coordinate 0 or in [-0.5, 0.5]; shrinks to 0.
    - ``radius`` (m): radius of gyration r, second moments s_i = m r^2 u_i with u_i in (0, 1];
      default 10**u, u in [-2, 0]; shrinks to 1 m.
    - ``shape``: "solid" (u_i in [0.01, 1], shrinks to u = 1: isotropic), "plate" (one u_i =
      ``limit_slack``: I_3 = (I_1 + I_2)(1 - slack) up to a factor <= 1) or "rod" (two u_i
      = ``limit_slack``: a moment ~slack times the others); default any, shrinks to "solid".
    - ``rotation``: principal axes R (tensor R diag(I) R^T); default :func:`rotations`,
      shrinks to the identity (principal axes aligned with the link frame).
    """
    if isinstance(limit_slack, bool) or not isinstance(limit_slack, (int, float)) or not 0 < limit_slack < 0.01:
        raise InvalidArgument(f"limit_slack: expected a number in (0, 0.01), got {limit_slack!r}")
    m = draw(_log_uniform(-2.0, 2.0) if mass is None else _strategy("mass", mass, _positive))
    r = draw(_log_uniform(-2.0, 0.0) if radius is None else _strategy("radius", radius, _positive))
    kind = draw(_SHAPES if shape is None else _strategy(
        "shape", shape, lambda n, v: _choices(n, (v,), SHAPES)))
    if kind not in SHAPES:
        raise InvalidArgument(f"shape: expected one of {SHAPES}, got {kind!r}")
    u = [1.0 - draw(_FRACTION) for _ in range(3)]
    if kind != "solid":
        thin = draw(_THIN_AXIS)  # the thin axis (plate normal / second rod axis)
        u[thin] = float(limit_slack)
        if kind == "rod":
            u[(thin + 1) % 3] = float(limit_slack)
    s = m * r * r * np.array(u)
    moments = np.array([s[1] + s[2], s[0] + s[2], s[0] + s[1]])
    R = draw(rotations() if rotation is None else _strategy("rotation", rotation, _rotation_matrix))
    R = np.asarray(R, dtype=float)
    I = R @ np.diag(moments) @ R.T
    if com is None:
        c = np.array([draw(_offsets(0.5)) for _ in range(3)])
    else:
        c = np.asarray(draw(_strategy("com", com, _vector(3))), dtype=float)
    return Inertial(float(m), c, 0.5 * (I + I.T))


@st.composite
def rotors(
    draw: st.DrawFn,
    inertia: float | SearchStrategy[float] | None = None,
    gear_ratio: float | SearchStrategy[float] | None = None,
    mass: float | SearchStrategy[float] | None = None,
) -> Rotor:
    """A motor (Siciliano 7.1.2): ``inertia`` I_m (kg m^2, default 10**u, u in [-6, -3]),
    ``gear_ratio`` k_r (default +-[1, 100]), ``mass`` m_m (kg, default 0 or [0, 2]).
    Shrinks to I_m = 1e-3, k_r = 1, m_m = 0."""
    I_m = draw(_log_uniform(-6.0, -3.0) if inertia is None else _strategy("inertia", inertia, _positive))
    if gear_ratio is None:
        k = draw(_SIGN) * draw(_floats(1.0, 100.0))
    else:
        k = draw(_strategy("gear_ratio", gear_ratio, _finite))
    m = abs(draw(_offsets(2.0))) if mass is None else draw(_strategy("mass", mass, _nonnegative))
    return Rotor(inertia=float(I_m), gear_ratio=float(k), mass=float(m))


_rotor_strategy = rotors  # the name ``rotors`` is shadowed by the flag argument of robots()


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


def _robot_arguments(min_joints: Any, max_joints: Any, conventions: Any, joint_kinds: Any, rotors: Any,
                     friction: Any, base_tool: Any, limits: Any, gravity: Any, link_inertials: Any,
                     ) -> tuple[tuple[str, ...], tuple[str, ...], SearchStrategy[Any]]:
    """Validate the arguments of :func:`robots`; return conventions, joint kinds and the gravity strategy."""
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
    return convs, kinds, _GRAVITIES if gravity is None else _strategy("gravity", gravity, _vector(3))


@st.composite
def _joint_list(draw: st.DrawFn, joint_s: SearchStrategy[Any], min_joints: int, max_joints: int) -> list[Any]:
    """min_joints..max_joints joints: the count first, then one span per joint (row, link data
    and, for robots_with_states, state values together). When the shrinker lowers the count
    it deletes whole joints and keeps the rightmost ones (Hypothesis' size-dependency
    deletion), so a failing example loses any joint it does not need, first or last."""
    n = draw(st.integers(min_joints, max_joints))
    return [draw(joint_s) for _ in range(n)]


def _draw_joints(draw: st.DrawFn, joint_s: SearchStrategy[Any], min_joints: int, max_joints: int) -> list[Any]:
    return draw(_joint_list(joint_s, min_joints, max_joints))


def _assemble(draw: st.DrawFn, convention: str, drawn: list[Any], base_tool: bool,
              g_strategy: SearchStrategy[Any]) -> Robot:
    rows = [d[0] for d in drawn]
    specs = [dataclasses.replace(d[1], name=f"link{i + 1}") for i, d in enumerate(drawn)]
    base = draw(_MAYBE_POSE) if base_tool else None
    tool = draw(_MAYBE_POSE) if base_tool else None
    g0 = cast(tuple[float, float, float], tuple(float(x) for x in draw(g_strategy)))
    kinds_tag = "".join("R" if r.joint == "revolute" else "P" for r in rows)
    return robot_from_dh(
        f"hypothesis_{kinds_tag}_{convention}", rows, specs, convention=convention,  # type: ignore[arg-type]
        gravity=g0, base=base, tool=tool, source="cases.strategies.robots (Hypothesis)",
    )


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
    convs, kinds, g_strategy = _robot_arguments(min_joints, max_joints, conventions, joint_kinds, rotors, friction,
                                                base_tool, limits, gravity, link_inertials)
    convention = draw(_sampled(convs))
    joint_s = _joints(kinds, rotors, friction, limits, link_inertials, False)
    drawn = _draw_joints(draw, joint_s, min_joints, max_joints)
    return _assemble(draw, convention, drawn, base_tool, g_strategy)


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
    convs, kinds, g_strategy = _robot_arguments(min_joints, max_joints, conventions, joint_kinds, rotors, friction,
                                                base_tool, limits, gravity, link_inertials)
    convention = draw(_sampled(convs))
    joint_s = _joints(kinds, rotors, friction, limits, link_inertials, True)
    drawn = _draw_joints(draw, joint_s, min_joints, max_joints)
    robot = _assemble(draw, convention, drawn, base_tool, g_strategy)
    values = np.array([d[2] for d in drawn], dtype=float)  # (n, 4): q, qd, qdd, tau
    wrench = np.array([draw(s) for s in [_offsets(20.0)] * 3 + [_offsets(5.0)] * 3], dtype=float)
    return robot, State(q=values[:, 0].copy(), qd=values[:, 1].copy(), qdd=values[:, 2].copy(),
                        tau=values[:, 3].copy(), wrench=wrench)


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
def _sampled(values: tuple[Any, ...]) -> SearchStrategy[Any]:
    return st.sampled_from(values)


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


# ----------------------------------------------------------------------------- configurations and states


def _range(robot: Robot, i: int) -> tuple[float, float]:
    j = robot.joints[i]
    if j.limits is not None:
        return float(j.limits[0]), float(j.limits[1])
    full = UNLIMITED[j.kind]
    return -full, full


def _check_robot(robot: Any) -> None:
    if not isinstance(robot, Robot):
        raise InvalidArgument(f"robot: expected a refmodel Robot, got {type(robot).__name__}")


@st.composite
def configurations(draw: st.DrawFn, robot: Robot) -> np.ndarray:
    """A generic configuration q (n,) within the joint limits (revolute [-pi, pi] rad and
    prismatic [-1, 1] m where unlimited); shrinks each q_i to 0 (limits always contain 0)."""
    _check_robot(robot)
    return np.array([draw(_floats(*_range(robot, i))) for i in range(robot.n)])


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
