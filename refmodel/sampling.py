"""Random configurations and states within joint limits (seeded, reproducible).

Joints without limits are sampled in :data:`UNLIMITED`. Limits must lie in the physical
range of :mod:`refmodel.validation` (|limit| <= 1e3 rad or m), as the robot-file loaders
already require: limits of +-1e308 on a robot built in code would overflow ``hi - lo`` and
give infinite joint values, so they are refused here too (a joint without limits has
``limits=None``), naming the robot and the joint.
"""

from __future__ import annotations

import numpy as np

from refmodel.robot import Robot
from refmodel.state import State
from refmodel.validation import check_limit_value

#: Range used for joints without limits: revolute [-pi, pi] rad, prismatic [-1, 1] m.
UNLIMITED = {"revolute": np.pi, "prismatic": 1.0}


def sample_configurations(robot: Robot, n_samples: int, rng: np.random.Generator) -> np.ndarray:
    """``n_samples`` configurations drawn uniformly within limits, shape (n_samples, n).

    Raises :class:`refmodel.errors.RobotFileError` ``ROBOT: joint[NAME].limits: ...`` for a
    limit outside the physical range (module docstring)."""
    for name, j in zip(robot.joint_names, robot.joints):
        if j.limits is not None:
            for value in j.limits:
                check_limit_value(f"robot {robot.name!r}", f"joint[{name}].limits", j.kind, float(value))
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
