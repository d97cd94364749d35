"""Physical validity of rigid-body inertial data (design.md, "Link inertial data").

A rigid body has mass m > 0 and an inertia tensor about its centre of mass that is
symmetric positive definite with principal moments obeying the triangle inequality
I_1 + I_2 >= I_3 (for every permutation), since I_1 = int (y^2 + z^2) dm etc.
"""

from __future__ import annotations

import numpy as np

from refmodel.errors import PhysicallyInvalidRobot, RobotFileError
from refmodel.robot import Inertial

#: Relative slack on symmetry and the triangle inequality: a thin rod or flat plate is
#: exactly on the limit and rounding of the file's decimals must not reject it.
REL_TOL = 1e-9


def check_finite_field(file: str, field: str, value: object) -> None:
    """Raise :class:`RobotFileError` when ``value`` holds NaN or infinity."""
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise RobotFileError(file, field, f"non-finite value {np.asarray(value).tolist()}")


def check_inertial(file: str, where: str, inertial: Inertial, *, allow_massless: bool = False) -> None:
    """Check that ``inertial`` is physically valid; ``where`` names the link (e.g. links[2]).

    Raises :class:`PhysicallyInvalidRobot` naming ``file``, the link and the field.
    A zero mass (with zero tensor) is accepted only with ``allow_massless``.
    """
    m = float(inertial.mass)
    check_finite_field(file, f"{where}.mass", m)
    check_finite_field(file, f"{where}.com", inertial.com)
    check_finite_field(file, f"{where}.inertia", inertial.inertia)
    I = np.asarray(inertial.inertia, dtype=float)
    if m < 0 or (m == 0 and not allow_massless):
        raise PhysicallyInvalidRobot(
            file, f"{where}.mass", f"mass must be > 0 on a moving link, got {m}"
            + ("" if m < 0 else " (pass allow_massless for kinematics-only robots)")
        )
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
