"""The catalogue of bundled robots: textbook robot files shipped in ``cases/robots`` and the
real URDF robots shipped by the ``example-robot-data`` package (found in site-packages,
never downloaded).

A robot argument anywhere in robocheck is a bundled name (``robocheck cases`` lists them)
or a path to a TOML, URDF or MJCF file.
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from refmodel.errors import RobotFileError
from refmodel.loading import load_robot
from refmodel.robot import Robot
from refmodel.urdf import example_robot_data_dir

ROBOTS_DIR = Path(__file__).parent / "robots"
#: Importer edge cases (URDF and MJCF), each file opening with a comment on what it probes.
ZOO_DIR = Path(__file__).parent / "zoo"
#: Robot file suffixes: robocheck's TOML, URDF, MJCF.
ROBOT_SUFFIXES = (".toml", ".urdf", ".xml", ".mjcf")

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
    kind: str  # "textbook" | "urdf" | "zoo"
    source: str
    ee_link: str | None = None

    @property
    def format(self) -> str:
        """"toml", "urdf" or "mjcf": the kind of file."""
        return {".toml": "toml", ".urdf": "urdf"}.get(self.path.suffix.lower(), "mjcf")


@lru_cache(maxsize=1)
def bundled_cases() -> tuple[CaseInfo, ...]:
    """All bundled robots: textbook files (sorted by name), real URDF robots, the importer zoo."""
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
    for path in sorted(p for p in ZOO_DIR.glob("*") if p.suffix in ROBOT_SUFFIXES):
        out.append(CaseInfo(f"zoo_{path.stem}" if path.suffix == ".urdf" else f"zoo_{path.stem}_mjcf", path, "zoo",
                            _first_comment(path)))
    return tuple(out)


def _first_comment(path: Path) -> str:
    """The sentence a zoo file opens with (its first XML comment): what it probes."""
    match = re.search(r"<!--(.*?)-->", path.read_text(encoding="utf-8"), re.S)
    return " ".join(match.group(1).split()) if match else ""


def case_names(readable_by: tuple[str, ...] | None = None) -> list[str]:
    """The bundled robots' names; ``readable_by`` (file formats of an engine's importer, e.g.
    ``("urdf",)``): only those whose own file it can read natively (TOML robots always: their
    export is written in the engine's format)."""
    return [c.name for c in bundled_cases() if readable_by is None or c.format in ("toml", *readable_by)]


def resolve_robot(spec: str, *, allow_massless: bool = False, ee_link: str | None = None) -> Robot:
    """A bundled robot by name, or a robot file by path (``.toml``, ``.urdf``, ``.xml``/``.mjcf``).

    ``ee_link`` (``--ee-link NAME``) names the end-effector link (URDF) or body (MJCF) instead
    of the bundled robot's or the file's default; a name the file lacks, or any name for a
    TOML robot, is a :class:`RobotFileError`."""
    for case in bundled_cases():
        if case.name == spec:
            if ee_link is not None and case.format == "toml":
                raise RobotFileError(spec, "ee_link", "only URDF and MJCF robots name an end-effector link")
            return load_robot(case.path, allow_massless=allow_massless,
                              ee_link=case.ee_link if ee_link is None else ee_link)
    path = Path(spec)
    if path.suffix.lower() in ROBOT_SUFFIXES:
        return load_robot(path, allow_massless=allow_massless, ee_link=ee_link)
    raise RobotFileError(spec, "robot", f"not a bundled robot ({', '.join(case_names())}) "
                         "nor a robot file path (.toml, .urdf, .xml/.mjcf)")
