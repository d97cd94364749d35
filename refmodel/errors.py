"""Exception hierarchy of robocheck (shared by every package).

One base class, :class:`RobocheckError`; input errors that are also ``ValueError``;
errors that the CLI maps to exit code 2 carry a one-line message naming the file and
field at fault.
"""

from __future__ import annotations


class RobocheckError(Exception):
    """Base class of every error robocheck raises on purpose."""


class ShapeError(RobocheckError, ValueError):
    """An array argument has the wrong shape (message names argument, expected, got)."""


class RobotFileError(RobocheckError, ValueError):
    """A robot file (TOML or URDF) is malformed.

    The message has the form ``FILE: FIELD: what is wrong`` so that one line is enough
    to find and fix the problem.
    """

    def __init__(self, file: str, field: str, problem: str) -> None:
        self.file = file
        self.field = field
        self.problem = problem
        super().__init__(f"{file}: {field}: {problem}")


class PhysicallyInvalidRobot(RobotFileError):
    """Inertial data that no rigid body can have (mass <= 0, tensor not SPD, triangle)."""


class UnreachableTarget(RobocheckError, ValueError):
    """An inverse-kinematics target lies outside the workspace of the structure."""


class EngineNotAvailable(RobocheckError):
    """An engine was asked for whose Python package is not installed."""


def check_finite(name: str, value: object) -> None:
    """Raise ``ValueError`` naming ``name`` when ``value`` holds NaN or infinity."""
    import numpy as np

    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise RobocheckError(f"{name}: non-finite value in {arr.tolist()}")
