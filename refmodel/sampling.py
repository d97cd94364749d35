"""Random configurations and states within joint limits (seeded, reproducible)."""

from __future__ import annotations

import numpy as np

from refmodel.robot import Robot
from refmodel.state import State

#: Range used for joints without limits: revolute [-pi, pi] rad, prismatic [-1, 1] m.
UNLIMITED = {"revolute": np.pi, "prismatic": 1.0}


def sample_configurations(robot: Robot, n_samples: int, rng: np.random.Generator) -> np.ndarray:
    """``n_samples`` configurations drawn uniformly within limits, shape (n_samples, n)."""
    lo = np.array([j.limits[0] if j.limits else -UNLIMITED[j.kind] for j in robot.joints])
    hi = np.array([j.limits[1] if j.limits else UNLIMITED[j.kind] for j in robot.joints])
    return lo + (hi - lo) * rng.random((n_samples, robot.n))


def sample_states(robot: Robot, n_samples: int, seed: int, tau_scale: float = 1.0) -> State:
    """Seeded states, a :class:`refmodel.state.State` batch of ``n_samples``.

    qd, qdd are standard normal (rad/s, rad/s^2 or m/s, m/s^2); tau is standard normal
    scaled by ``tau_scale`` (N m); the wrench [f; mu] standard normal (N, N m). The same
    (robot, n_samples, seed) always gives the same states.
    """
    rng = np.random.default_rng(seed)
    q = sample_configurations(robot, n_samples, rng)
    n = robot.n
    return State(
        q=q,
        qd=rng.standard_normal((n_samples, n)),
        qdd=rng.standard_normal((n_samples, n)),
        tau=tau_scale * rng.standard_normal((n_samples, n)),
        wrench=rng.standard_normal((n_samples, 6)),
    )
