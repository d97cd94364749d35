"""The catalogue of bundled robots: textbook robot files shipped in ``cases/robots`` and the
real URDF robots shipped by the ``example-robot-data`` package (found in site-packages,
never downloaded).

A robot argument anywhere in robocheck is a bundled name (``robocheck cases`` lists them)
or a path to a TOML or URDF file.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from refmodel.errors import RobotFileError
from refmodel.loading import load_robot
from refmodel.robot import Robot
from refmodel.urdf import example_robot_data_dir

ROBOTS_DIR = Path(__file__).parent / "robots"

#: Real robots from example-robot-data: name -> (path below robots/, end-effector link, note).
URDF_ROBOTS: dict[str, tuple[str, str | None, str]] = {
    "panda": ("panda_description/urdf/panda.urdf", "panda_hand",
              "Franka Emika Panda, 7 DOF; fingers dropped, hand merged into link 7."),
    "ur5": ("ur_description/urdf/ur5_robot.urdf", "tool0", "Universal Robots UR5, 6 DOF, flange tool0."),
    "kinova": ("kinova_description/robots/kinova.urdf", "j2s6s200_end_effector",
               "Kinova Jaco2 j2s6s200, 6 DOF (continuous joints); fingers merged."),
    "xarm7": ("xarm_description/urdf/xarm7.urdf", None, "UFactory xArm7, 7 DOF, end-effector link_eef."),
}


@dataclass(frozen=True)
class CaseInfo:
    """One bundled robot: its name, file, kind (textbook or URDF), source and end-effector link."""

    name: str
    path: Path
    kind: str  # "textbook" | "urdf"
    source: str
    ee_link: str | None = None


@lru_cache(maxsize=1)
def bundled_cases() -> tuple[CaseInfo, ...]:
    """All bundled robots, textbook files first (sorted by name), then real URDF robots."""
    out = []
    for path in sorted(ROBOTS_DIR.glob("*.toml")):
        with path.open("rb") as fh:
            data = tomllib.load(fh)
        out.append(CaseInfo(str(data.get("name", path.stem)), path, "textbook", str(data.get("source", ""))))
    erd = example_robot_data_dir()
    if erd is not None:
        for name, (rel, ee, note) in URDF_ROBOTS.items():
            if (erd / rel).is_file():
                out.append(CaseInfo(name, erd / rel, "urdf", f"example-robot-data: {rel}. {note}", ee))
    return tuple(out)


def case_names() -> list[str]:
    return [c.name for c in bundled_cases()]


def resolve_robot(spec: str, *, allow_massless: bool = False) -> Robot:
    """A bundled robot by name, or a robot file by path (``.toml`` / ``.urdf``)."""
    for case in bundled_cases():
        if case.name == spec:
            return load_robot(case.path, allow_massless=allow_massless, ee_link=case.ee_link)
    path = Path(spec)
    if path.suffix.lower() in (".toml", ".urdf"):
        return load_robot(path, allow_massless=allow_massless)
    raise RobotFileError(spec, "robot", f"not a bundled robot ({', '.join(case_names())}) nor a .toml/.urdf path")
