"""One-step integrators for first-order systems x' = f(t, x) (Siciliano 7.5, direct dynamics:
"compute qdd(t_k) and numerically integrate with step dt").

All steppers take ``f(t, x) -> x'`` with x of shape (..., m) (leading axes are a batch of
independent systems) and return x(t + dt):

- :func:`euler_step`, explicit Euler: x1 = x0 + dt f(t, x0); first order, its energy error
  on a conservative mechanical system grows linearly in time (O(t dt) drift).
- :func:`rk4_step`, classical Runge-Kutta: fourth order; energy error O(t dt^4), a slow
  drift (halving dt divides it by ~16).
- :func:`implicit_midpoint_step`, implicit midpoint rule
  x1 = x0 + dt f(t + dt/2, (x0 + x1)/2), solved by fixed-point iteration from an Euler
  predictor. Second order and symmetric; applied to a system in canonical coordinates
  (q, p) it is symplectic (Hairer, Lubich, Wanner, Geometric Numerical Integration, VI.3),
  so for a conservative mechanical system the energy error stays bounded, O(dt^2), with no
  secular drift over long horizons, and quadratic invariants (e.g. H of a linear system)
  are conserved up to the iteration tolerance. :mod:`refmodel.simulate` therefore
  applies it to (q, p = B(q) qd), not to (q, qd).

The fixed-point iteration contracts when dt L / 2 < 1 (L the Lipschitz constant of f); it
stops when the update is below ``tol`` relative to max(1, |x1|) and raises
:class:`NoConvergence` after ``max_iter`` iterations (step too large, or a discontinuous f
such as Coulomb friction sgn(qd) near qd = 0).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from refmodel.errors import RobocheckError

VectorField = Callable[[float, NDArray], NDArray]


class NoConvergence(RobocheckError, RuntimeError):
    """The fixed-point iteration of an implicit step did not converge."""


def euler_step(f: VectorField, t: float, x: NDArray, dt: float) -> NDArray:
    """Explicit Euler x1 = x0 + dt f(t, x0), shape of ``x``."""
    return x + dt * f(t, x)


def rk4_step(f: VectorField, t: float, x: NDArray, dt: float) -> NDArray:
    """Classical fourth-order Runge-Kutta step, shape of ``x``.

    k1 = f(t, x), k2 = f(t + dt/2, x + dt/2 k1), k3 = f(t + dt/2, x + dt/2 k2),
    k4 = f(t + dt, x + dt k3), x1 = x + dt/6 (k1 + 2 k2 + 2 k3 + k4).
    """
    k1 = f(t, x)
    k2 = f(t + 0.5 * dt, x + 0.5 * dt * k1)
    k3 = f(t + 0.5 * dt, x + 0.5 * dt * k2)
    k4 = f(t + dt, x + dt * k3)
    return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def implicit_midpoint_step(
    f: VectorField, t: float, x: NDArray, dt: float, *, tol: float = 1e-13, max_iter: int = 200
) -> NDArray:
    """Implicit midpoint x1 = x0 + dt f(t + dt/2, (x0 + x1)/2) by fixed-point iteration.

    Raises :class:`NoConvergence` when max |x1^(k+1) - x1^(k)| > tol max(1, |x1|) after
    ``max_iter`` iterations.
    """
    x1 = x + dt * f(t, x)
    tm = t + 0.5 * dt
    change = np.inf
    for _ in range(max_iter):
        x_new = x + dt * f(tm, 0.5 * (x + x1))
        change = float(np.max(np.abs(x_new - x1), initial=0.0))
        x1 = x_new
        if change <= tol * max(1.0, float(np.max(np.abs(x1), initial=0.0))):
            return x1
    raise NoConvergence(
        f"implicit midpoint: fixed-point iteration did not converge in {max_iter} iterations "
        f"(last update {change:.3g}, dt = {dt:g}); reduce dt"
    )


STEPPERS: dict[str, Callable[..., NDArray]] = {
    "euler": euler_step,
    "rk4": rk4_step,
    "midpoint": implicit_midpoint_step,
}
