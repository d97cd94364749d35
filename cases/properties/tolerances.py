"""The tolerance policy of the property suite: every comparison has a tolerance derived
from the magnitudes involved and, for finite differences, from the step.

Two computations a, b of the same quantity are compared in the max norm,
|a - b|_max <= tol, with

- **rounding**: ``ROUNDING_ULPS * eps * S``, S the magnitude of the terms that were
  summed (e.g. |B|_max |qdd|_1 + |C|_max |qd|_1 + |g|_max for tau = B qdd + C qd + g),
  never the magnitude of the result (which may cancel to 0). eps = 2^-52; the budget of
  2^12 ulps covers the accumulated rounding of chains of n <= 8 rigid-body transforms
  (the correct engines stay below ~50 ulps, measured over the sweeps: docs/properties.md).
  Magnitudes that the engine does not expose come from the robot description
  (:class:`Scales`: reach, total mass, |g0|), so a quantity that happens to vanish does not
  turn rounding into a failure.
- **finite differences** (central, step h, independent of the engine's own derivative):
  D_h = (f(x + h v) - f(x - h v)) / (2h) has truncation error c h^2 + O(h^4); D_2h has
  4 c h^2, so |D_h - D_2h| estimates 3 c h^2 (Richardson). Tolerance:
  ``FD_SAFETY * |D_h - D_2h| + rounding(f) / h`` (rounding(f)/h: the rounding of the two
  evaluations of f, divided by the step). FD_SAFETY = 3 is a factor 9 over the estimated
  truncation error of D_h. The step ``H = 1e-5`` (rad or m) balances truncation (h^2 ~ 1e-10)
  against rounding (eps / h ~ 1e-11).
- **time integration** (energy balance): the residual of RK4 with step dt is compared with
  the difference between the residuals at dt and 2 dt (step doubling): an integration error
  of order p >= 1 makes the latter at least as large as the former, a bug does not.

With these tolerances the planted bugs of the faulty engine show errors 10^5 to 10^12
times the tolerance (docs/properties.md), and the correct engines pass the thorough sweep.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from refmodel.robot import Robot

EPS = float(np.finfo(float).eps)
#: Rounding budget in units in the last place of the magnitude of the summed terms.
ROUNDING_ULPS = 2.0**12
#: Finite-difference step (rad for revolute, m for prismatic joints).
H = 1e-5
#: Factor over the Richardson estimate |D_h - D_2h| of the truncation error.
FD_SAFETY = 3.0


#: Spacing of the subnormal numbers: results that underflow (qd ~ 1e-155 gives T ~ 1e-310)
#: keep an absolute error of a few of these, whatever their scale.
TINY = float(np.finfo(float).smallest_subnormal)


def rounding(scale: float) -> float:
    """Rounding tolerance ``ROUNDING_ULPS * (eps * scale + TINY)`` for terms of magnitude ``scale``."""
    return ROUNDING_ULPS * (EPS * float(scale) + TINY)


def amax(x: NDArray | float) -> float:
    """max |x| (0 for an empty array); NaN propagates."""
    a = np.abs(np.asarray(x, dtype=float))
    return float(a.max()) if a.size else 0.0


@dataclass(frozen=True)
class Scales:
    """Magnitudes from the robot description (for terms the engine does not expose).

    ``reach`` (m): an upper bound of every position on the robot at q (sum of the joint
    placements' offsets, the end-effector offset, the largest centre-of-mass offset and the
    prismatic joint values); ``mass`` (kg): links plus rotors; ``g0`` (m/s^2): |gravity|;
    ``torque`` (N m): mass * g0 * reach, the size of gravity torques and of U;
    ``inertia`` (kg m^2): sum over links of the largest principal moment plus m reach^2,
    and over rotors of k_r^2 I_m + m_m reach^2 -- the size of the terms summed into B(q)
    (a thin rod about its axis has a tiny B entry computed from large rotated moments).
    """

    reach: float
    mass: float
    g0: float
    inertia: float

    @property
    def torque(self) -> float:
        return self.mass * self.g0 * self.reach


def _norm(v: NDArray) -> float:
    """Euclidean norm without underflow (np.linalg.norm squares: |g0| = 1e-182 would give 0)."""
    return math.hypot(*(float(x) for x in np.ravel(v)))


def scales(robot: Robot, q: NDArray) -> Scales:
    """:class:`Scales` of ``robot`` at configuration ``q``."""
    reach = sum(_norm(j.placement[:3, 3]) for j in robot.joints)
    reach += _norm(robot.ee[:3, 3])
    reach += max(_norm(lk.frame[:3, :3] @ lk.inertial.com + lk.frame[:3, 3]) for lk in robot.links)
    reach += sum(abs(float(x)) for x, j in zip(q, robot.joints) if j.kind == "prismatic")
    reach = max(reach, 1e-3)
    mass = sum(float(lk.inertial.mass) for lk in robot.links)
    mass += sum(float(j.rotor.mass) for j in robot.joints if j.rotor is not None)
    inertia = sum(float(np.abs(np.linalg.eigvalsh(lk.inertial.inertia)).max()) for lk in robot.links)
    inertia += mass * reach**2
    inertia += sum(float(j.rotor.gear_ratio**2 * j.rotor.inertia) for j in robot.joints if j.rotor is not None)
    return Scales(reach=reach, mass=mass, g0=_norm(robot.gravity), inertia=inertia)
