"""Strategies for the bodies of a robot: rotations, physically valid link inertials, rotors.

Inertials are valid by construction (Siciliano 7.2.1): principal moments
I_1 = s_y + s_z, I_2 = s_x + s_z, I_3 = s_x + s_y from second moments s > 0 of the mass
distribution obey the triangle inequality; the tensor about the centre of mass is
R diag(I) R^T with a random rotation R.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument
from hypothesis.strategies import SearchStrategy

from cases.strategies._numbers import _floats, _log_uniform, _offsets
from cases.strategies._validation import (
    _choices,
    _finite,
    _nonnegative,
    _positive,
    _rotation_matrix,
    _strategy,
    _vector,
)
from refmodel.axis_angle import axis_angle_to_matrix
from refmodel.robot import Inertial, Rotor

SHAPES = ("solid", "plate", "rod")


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
