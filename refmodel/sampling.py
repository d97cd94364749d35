"""Random configurations within joint limits (seeded, reproducible)."""

from __future__ import annotations

import numpy as np

from refmodel.robot import Robot

#: Range used for joints without limits: revolute [-pi, pi] rad, prismatic [-1, 1] m.
UNLIMITED = {"revolute": np.pi, "prismatic": 1.0}


def sample_configurations(robot: Robot, n_samples: int, rng: np.random.Generator) -> np.ndarray:
    """``n_samples`` configurations drawn uniformly within limits, shape (n_samples, n)."""
    lo = np.array([j.limits[0] if j.limits else -UNLIMITED[j.kind] for j in robot.joints])
    hi = np.array([j.limits[1] if j.limits else UNLIMITED[j.kind] for j in robot.joints])
    return lo + (hi - lo) * rng.random((n_samples, robot.n))
