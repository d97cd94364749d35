"""Physical validity of robot data: inertial data (design.md, "Link inertial data") and the
physical range of every number a robot file gives.

A rigid body has mass m > 0 and an inertia tensor about its centre of mass that is
symmetric positive definite with principal moments obeying the triangle inequality
I_1 + I_2 >= I_3 (for every permutation), since I_1 = int (y^2 + z^2) dm etc.

Physical ranges (docs/input-limits.md, "Robot files"). Each is far wider than any robot
and narrow enough that nothing computed from a robot in range overflows or loses all its
digits (1e300-sized links overflow M, 5e-324 kg gives infinite accelerations):

- mass of a link (or a part of one): 0 (a massless link; kinematics-only robots) or from
  :data:`MASS_MIN` = 1e-9 kg (a microgram) to :data:`MASS_MAX` = 1e6 kg (a thousand tonnes);
- lengths (DH a and d, offsets, placements, centres of mass, prismatic limits):
  |x| <= :data:`LENGTH_MAX` = 1e3 m;
- angles (DH theta and alpha, rpy, Euler angles, revolute limits): |x| <= :data:`ANGLE_MAX`
  = 1e3 rad (160 turns; beyond, sin and cos of the angle lose digits). A joint without
  limits is written without them (TOML: no ``limits``; URDF: ``continuous``; MJCF:
  ``limited="false"``): huge limits (+-1e308) are refused, not read as "unlimited";
- inertia: every tensor component |I_ij| <= :data:`INERTIA_MAX` = MASS_MAX LENGTH_MAX^2,
  and the largest principal moment of a body of mass m is m r^2 with a radius of gyration
  r from :data:`GYRATION_MIN` = 1e-9 m to :data:`GYRATION_MAX` = LENGTH_MAX (a part merged
  into a body may be a point mass, r = 0);
- gear ratio of a rotor: 1e-3 <= |k_r| <= 1e5 (0 is no gear; a negative ratio is a rotor
  turning the other way, which is physical); rotor inertia 0..INERTIA_MAX, rotor mass
  0..MASS_MAX;
- friction coefficients (viscous, Coulomb): 0 <= x <= :data:`FRICTION_MAX` = 1e6;
- gravity: |g0_i| <= :data:`GRAVITY_MAX` = 1e3 m/s^2 (100 g).

Errors are :class:`refmodel.errors.RobotFileError` (:class:`PhysicallyInvalidRobot` for
inertial data) ``FILE: FIELD: 1e+300 m is outside the physical range of a length (|x| <= 1000 m)``.
"""

from __future__ import annotations

import math

import numpy as np

from refmodel.errors import PhysicallyInvalidRobot, RobotFileError
from refmodel.robot import Inertial

#: Relative slack on symmetry and the triangle inequality: a thin rod or flat plate is
#: exactly on the limit and rounding of the file's decimals must not reject it.
REL_TOL = 1e-9

MASS_MIN = 1e-9  # kg
MASS_MAX = 1e6  # kg
LENGTH_MAX = 1e3  # m
ANGLE_MAX = 1e3  # rad
GYRATION_MIN = 1e-9  # m
GYRATION_MAX = LENGTH_MAX  # m
INERTIA_MAX = MASS_MAX * LENGTH_MAX**2  # kg m^2
GEAR_RATIO_MIN = 1e-3
GEAR_RATIO_MAX = 1e5
FRICTION_MAX = 1e6  # N m s/rad, N m (or N s/m, N)
GRAVITY_MAX = 1e3  # m/s^2

#: Symmetric ranges |x| <= limit: kind -> (what it is, with its article; unit; limit).
MAGNITUDES: dict[str, tuple[str, str, float]] = {
    "length": ("a length", "m", LENGTH_MAX),
    "angle": ("an angle", "rad", ANGLE_MAX),
    "gravity": ("a gravity component", "m/s^2", GRAVITY_MAX),
    "inertia": ("an inertia component", "kg m^2", INERTIA_MAX),
    "mass": ("a mass", "kg", MASS_MAX),
}

#: The massless hint of a file author: what makes a zero mass acceptable.
TOML_MASSLESS_HINT = "a kinematics-only robot: set kinematics_only = true in the file"


def check_finite_field(file: str, field: str, value: object) -> None:
    """Raise :class:`RobotFileError` when ``value`` holds NaN or infinity."""
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise RobotFileError(file, field, f"non-finite value {np.asarray(value).tolist()}")


def _first_outside(value: object, limit: float) -> float | None:
    """The first element of ``value`` whose magnitude exceeds ``limit`` (NaN counts), or None."""
    values = [value] if isinstance(value, (int, float)) else np.asarray(value, dtype=float).ravel().tolist()
    for x in values:
        if not abs(x) <= limit:
            return float(x)
    return None


def check_magnitude(file: str, field: str, value: object, kind: str, *, unit: str | None = None,
                    scale: float = 1.0) -> None:
    """Raise :class:`RobotFileError` when an element of ``value`` (a number or a vector) is
    outside the physical range of ``kind`` (a key of :data:`MAGNITUDES`), |x| <= limit.

    ``unit`` and ``scale`` say the value in the file's own unit (e.g. "deg" and 180/pi for an
    MJCF angle in degrees: the limit is ``scale`` times the one in SI units)."""
    what, si_unit, limit = MAGNITUDES[kind]
    limit *= scale
    x = _first_outside(value, limit)
    if x is not None:
        u = unit or si_unit
        raise RobotFileError(file, field, f"{x!r} {u} is outside the physical range of {what} "
                                          f"(|x| <= {limit:g} {u})")


def check_mass(file: str, field: str, m: float, what: str = "a link mass", *, zero_ok: bool = True,
               massless_hint: str = "") -> None:
    """``m`` (kg) is 0 (when ``zero_ok``) or in [MASS_MIN, MASS_MAX]; else
    :class:`PhysicallyInvalidRobot` saying the range (and ``massless_hint`` for a zero)."""
    if m == 0 and zero_ok:
        return
    if m == 0:
        hint = f" ({massless_hint})" if massless_hint else ""
        raise PhysicallyInvalidRobot(file, field, f"mass must be > 0 on a moving link, got {m!r}{hint}")
    if not MASS_MIN <= m <= MASS_MAX:
        zero = "; 0 for a massless link" if zero_ok else ""
        raise PhysicallyInvalidRobot(file, field, f"{m!r} kg is outside the physical range of {what} "
                                                  f"({MASS_MIN:g} kg to {MASS_MAX:g} kg{zero})")


def check_nonnegative(file: str, field: str, value: float, what: str, unit: str, high: float) -> None:
    """``value`` in [0, high] (friction coefficients, rotor inertia and mass); ``what`` with its article."""
    if not 0 <= value <= high:
        raise RobotFileError(file, field, f"{value!r} {unit} is outside the physical range of {what} "
                                          f"(0 to {high:g} {unit})")


def check_friction(file: str, field: str, value: float, *, coulomb: bool = False) -> None:
    """A viscous (N m s/rad or N s/m) or Coulomb (N m or N) friction coefficient in [0, FRICTION_MAX]."""
    unit = "N m (N)" if coulomb else "N m s/rad (N s/m)"
    check_nonnegative(file, field, value, "a Coulomb friction" if coulomb else "a viscous friction", unit,
                      FRICTION_MAX)


def check_gear_ratio(file: str, field: str, k: float) -> None:
    """A rotor's gear ratio: GEAR_RATIO_MIN <= |k| <= GEAR_RATIO_MAX (negative: the rotor
    turns the other way)."""
    if not GEAR_RATIO_MIN <= abs(k) <= GEAR_RATIO_MAX:
        raise RobotFileError(file, field, f"{k!r} is outside the physical range of a gear ratio "
                                          f"({GEAR_RATIO_MIN:g} <= |k_r| <= {GEAR_RATIO_MAX:g}; 0 is no gear)")


def check_limit_value(file: str, field: str, kind: str, value: float, *, unit: str | None = None,
                      scale: float = 1.0) -> None:
    """One joint limit within the physical range of a length (prismatic) or an angle
    (revolute); ``unit``/``scale`` as in :func:`check_magnitude`. The message says how a
    joint without limits is written (huge limits do not mean "unlimited")."""
    try:
        check_magnitude(file, field, value, "length" if kind == "prismatic" else "angle", unit=unit, scale=scale)
    except RobotFileError as e:
        raise RobotFileError(file, field, f"{e.problem}; a joint without limits is written without them "
                                          "(URDF: type=\"continuous\"; MJCF: limited=\"false\"; TOML: no "
                                          "limits)") from None


def check_limits(file: str, field: str, kind: str, lo: float, hi: float, *, unit: str | None = None,
                 scale: float = 1.0) -> None:
    """Joint limits ``lo < hi``, each checked by :func:`check_limit_value`."""
    for value in (lo, hi):
        check_limit_value(file, field, kind, value, unit=unit, scale=scale)
    if not lo < hi:
        raise RobotFileError(file, field, f"lower limit {lo!r} must be below upper limit {hi!r}")


def check_inertia_components(file: str, field: str, inertia: object) -> None:
    """Every component of a tensor within +-INERTIA_MAX (before anything is computed with it)."""
    check_magnitude(file, field, inertia, "inertia")


def check_gyration(file: str, field: str, m: float, largest: float, *, point_mass_ok: bool = False) -> None:
    """The largest principal moment ``largest`` of a body of mass ``m`` > 0 is m r^2 with
    GYRATION_MIN <= r <= GYRATION_MAX (r = 0 allowed with ``point_mass_ok``)."""
    if point_mass_ok and largest <= 0:
        return
    r = math.sqrt(max(largest, 0.0) / m)
    if not GYRATION_MIN <= r <= GYRATION_MAX:
        lo, hi = m * GYRATION_MIN**2, m * GYRATION_MAX**2
        raise PhysicallyInvalidRobot(
            file, field, f"largest principal moment {largest!r} kg m^2 is outside the physical range for a "
                         f"{m!r} kg body ({lo:g} to {hi:g} kg m^2: a radius of gyration sqrt(I/m) from "
                         f"{GYRATION_MIN:g} m to {GYRATION_MAX:g} m)")


def check_inertial(file: str, where: str, inertial: Inertial, *, allow_massless: bool = False,
                   massless_hint: str = TOML_MASSLESS_HINT) -> None:
    """Check that ``inertial`` is physically valid; ``where`` names the link (e.g. links[2]).

    Raises :class:`PhysicallyInvalidRobot` naming ``file``, the link and the field.
    A zero mass (with zero tensor) is accepted only with ``allow_massless``; else the
    message ends with ``massless_hint``, what the caller can do about it (a TOML file's
    ``kinematics_only = true`` by default; a loader's option where the API decided).
    Every value must be in its physical range (module docstring).
    """
    m = float(inertial.mass)
    check_finite_field(file, f"{where}.mass", m)
    check_finite_field(file, f"{where}.com", inertial.com)
    check_finite_field(file, f"{where}.inertia", inertial.inertia)
    if m < 0:
        raise PhysicallyInvalidRobot(file, f"{where}.mass", f"mass must be > 0 on a moving link, got {m}")
    check_mass(file, f"{where}.mass", m, zero_ok=allow_massless, massless_hint=massless_hint)
    check_magnitude(file, f"{where}.com", inertial.com, "length")
    check_inertia_components(file, f"{where}.inertia", inertial.inertia)
    I = np.asarray(inertial.inertia, dtype=float)
    scale = max(float(np.abs(I).max()), 1e-300)
    if np.abs(I - I.T).max() > REL_TOL * scale:
        raise PhysicallyInvalidRobot(file, f"{where}.inertia", "tensor is not symmetric")
    if m == 0:
        if np.abs(I).max() > 0:
            raise PhysicallyInvalidRobot(file, f"{where}.inertia", "massless link with non-zero inertia")
        return
    w = np.linalg.eigvalsh(0.5 * (I + I.T))
    if w[0] <= 0:
        raise PhysicallyInvalidRobot(
            file, f"{where}.inertia", f"tensor is not positive definite (principal moments {w.tolist()})"
        )
    if w[0] + w[1] < w[2] * (1 - REL_TOL):
        raise PhysicallyInvalidRobot(
            file,
            f"{where}.inertia",
            f"principal moments {w.tolist()} break the triangle inequality I1 + I2 >= I3",
        )
    check_gyration(file, f"{where}.inertia", m, float(w[2]))
