"""One entry point for robot files: TOML (DH/MDH tables) or URDF, chosen by suffix."""

from __future__ import annotations

from pathlib import Path

from refmodel.errors import RobotFileError
from refmodel.file_reading import check_robot_path
from refmodel.robot import Robot


def load_robot(path: str | Path, *, allow_massless: bool = False, ee_link: str | None = None) -> Robot:
    """Load a robot file: ``.toml`` (robocheck format), ``.urdf`` or MJCF ``.xml``/``.mjcf`` (serial chains).

    URDF links without inertial data are accepted with zero mass and reported in
    ``Robot.notes`` (design.md); TOML files need ``kinematics_only = true`` or
    ``allow_massless`` for that. A path that is not a regular file (missing, a directory)
    or is too large is refused first (:func:`refmodel.file_reading.check_robot_path`).
    """
    path = Path(path)
    suffix = path.suffix.lower()
    check_robot_path(str(path), path)
    if suffix == ".toml":
        if ee_link is not None:
            raise RobotFileError(str(path), "ee_link", "only URDF and MJCF robots name an end-effector link")
        from refmodel.robot_toml import load_robot_toml

        return load_robot_toml(path, allow_massless=allow_massless)
    if suffix == ".urdf":
        from refmodel.urdf import load_urdf

        return load_urdf(path, ee_link=ee_link)
    if suffix in (".xml", ".mjcf"):
        from refmodel.mjcf import load_mjcf

        return load_mjcf(path, ee_body=ee_link)
    raise RobotFileError(str(path), "file", f"unknown robot file type {suffix!r} (expected .toml, .urdf or .xml/.mjcf)")
