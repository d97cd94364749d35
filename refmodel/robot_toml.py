"""Robot files in TOML: reading with full validation, and exact write-back.

Format (design.md, "Robot files")::

    name = "planar_2r"            # required
    source = "Siciliano et al. 2009, Sec. 2.9.1"
    convention = "dh"             # "dh" (standard, A = Rz Tz Tx Rx) | "mdh" (Craig)
    gravity = [0.0, -9.81, 0.0]   # g0 in base axes, m/s^2
    kinematics_only = false       # true: links may omit mass/com/inertia (zero mass)
    base = { xyz = [0, 0, 0], rpy = [0, 0, 0] }   # optional T_0^b
    tool = { xyz = [0, 0, 0.1], rpy = [0, 0, 0] } # optional T_e^n

    [[links]]                     # one table per DH row
    name = "upper_arm"            # optional
    joint = "revolute"            # | "prismatic"
    a = 1.0                       # m
    alpha = 0.0                   # rad
    d = 0.0                       # m   (joint variable adds to d for prismatic)
    theta = 0.0                   # rad (joint variable adds to theta for revolute)
    mass = 1.0                    # kg
    com = [-0.5, 0.0, 0.0]        # m, in link frame i
    inertia = { xx = 0.01, yy = 0.1, zz = 0.1, xy = 0.0, xz = 0.0, yz = 0.0 }  # about COM
    viscous_friction = 0.0        # N m s/rad (optional)
    coulomb_friction = 0.0        # N m (optional)
    limits = [-3.14, 3.14]        # optional, rad or m
    rotor = { inertia = 1e-4, gear_ratio = 100.0, mass = 0.5 }  # optional: motor of joint i

``convention = "chain"`` files hold a general serial chain instead of a DH table (any robot,
read from URDF or MJCF, exported exactly): :mod:`refmodel.chain_toml`.

Every error is a :class:`refmodel.errors.RobotFileError` whose message names the file
and the field, e.g. ``arm.toml: links[2].inertia: principal moments ... break the
triangle inequality``. Every number must be in its physical range
(:mod:`refmodel.validation`: lengths, angles, masses, inertias, gear ratios, friction,
gravity), e.g. ``arm.toml: links[0].rotor: 0.0 is outside the physical range of a gear
ratio ...``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, cast

import numpy as np

from refmodel.chain_toml import chain_to_dict, joint_fields, kinematics_only_and_links, parse_chain
from refmodel.errors import RobotFileError
from refmodel.file_reading import read_robot_bytes
from refmodel.robot import DHRow, Inertial, LinkSpec, Robot, Rotor, robot_from_dh
from refmodel.toml_fields import FieldReader, parse_toml
from refmodel.validation import (
    INERTIA_MAX,
    MASS_MAX,
    check_friction,
    check_gear_ratio,
    check_inertial,
    check_limits,
    check_magnitude,
    check_nonnegative,
)

TOP_KEYS = {"name", "source", "convention", "gravity", "kinematics_only", "base", "tool", "links"}
LINK_KEYS = {
    "name", "joint", "a", "alpha", "d", "theta", "mass", "com", "inertia",
    "viscous_friction", "coulomb_friction", "limits", "rotor",
}
INERTIA_KEYS = ("xx", "yy", "zz", "xy", "xz", "yz")
ROTOR_KEYS = {"inertia", "gear_ratio", "mass"}
POSE_KEYS = {"xyz", "rpy"}
JOINT_KINDS = ("revolute", "prismatic")


def _pose(r: FieldReader[RobotFileError], data: dict[str, Any],
          key: str) -> tuple[tuple[float, ...], tuple[float, ...]] | None:
    if key not in data:
        return None
    t = r.table(data[key], key, POSE_KEYS)
    xyz, rpy = r.vector(t, "xyz", key, 3, (0.0, 0.0, 0.0)), r.vector(t, "rpy", key, 3, (0.0, 0.0, 0.0))
    check_magnitude(r.file, f"{key}.xyz", xyz, "length")
    check_magnitude(r.file, f"{key}.rpy", rpy, "angle")
    return xyz, rpy


def _link(r: FieldReader[RobotFileError], raw: Any, i: int, kinematics_only: bool) -> tuple[DHRow, LinkSpec]:
    f = f"links[{i}]"
    t = r.table(raw, f, LINK_KEYS)
    kind = r.string(t, "joint", f)
    if kind not in JOINT_KINDS:
        raise r.fail(f"{f}.joint", f"unknown joint type {kind!r} (expected 'revolute' or 'prismatic')")
    row = DHRow(kind, r.number(t, "a", f), r.number(t, "alpha", f), r.number(t, "d", f),  # type: ignore[arg-type]
                r.number(t, "theta", f))
    for key in ("a", "alpha", "d", "theta"):
        check_magnitude(r.file, f"{f}.{key}", getattr(row, key), "angle" if key in ("alpha", "theta") else "length")
    inertial, limits, fv, fs, rotor = link_fields(r, t, f, kinematics_only)
    name = r.string(t, "name", f, f"link{i + 1}")
    return row, LinkSpec(name, inertial, limits, fv, fs, rotor)


def link_fields(r: FieldReader[RobotFileError], t: dict[str, Any], f: str, kinematics_only: bool
                ) -> tuple[Inertial, tuple[float, float] | None, float, float, Rotor | None]:
    """A link table's inertial data (checked), limits, viscous and Coulomb friction and rotor
    (DH and chain files alike, ``t["joint"]`` already checked); ``kinematics_only``: mass, com
    and inertia may be omitted (zero). Every value in its physical range (:mod:`refmodel.validation`)."""
    zero = 0.0 if kinematics_only else None
    mass = r.number(t, "mass", f, zero)
    com = r.vector(t, "com", f, 3, (0.0, 0.0, 0.0) if kinematics_only else None)
    if "inertia" in t:
        it = r.table(t["inertia"], f"{f}.inertia", set(INERTIA_KEYS))
        xx, yy, zz, xy, xz, yz = (r.number(it, k, f"{f}.inertia") for k in INERTIA_KEYS)
        inertia = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    elif kinematics_only:
        inertia = np.zeros((3, 3))
    else:
        raise r.fail(f"{f}.inertia", "missing required table {xx, yy, zz, xy, xz, yz}")
    inertial = Inertial(mass, np.array(com), inertia)
    check_inertial(r.file, f, inertial, allow_massless=kinematics_only)
    limits = None
    if "limits" in t:
        lo, hi = r.vector(t, "limits", f, 2)
        check_limits(r.file, f"{f}.limits", str(t.get("joint")), lo, hi)
        limits = (lo, hi)
    fv = r.number(t, "viscous_friction", f, 0.0)
    fs = r.number(t, "coulomb_friction", f, 0.0)
    check_friction(r.file, f"{f}.viscous_friction", fv)
    check_friction(r.file, f"{f}.coulomb_friction", fs, coulomb=True)
    rotor = None
    if "rotor" in t:
        rt = r.table(t["rotor"], f"{f}.rotor", ROTOR_KEYS)
        rotor = Rotor(r.number(rt, "inertia", f"{f}.rotor"), r.number(rt, "gear_ratio", f"{f}.rotor"),
                      r.number(rt, "mass", f"{f}.rotor", 0.0))
        check_nonnegative(r.file, f"{f}.rotor.inertia", rotor.inertia, "a rotor inertia", "kg m^2", INERTIA_MAX)
        check_gear_ratio(r.file, f"{f}.rotor.gear_ratio", rotor.gear_ratio)
        check_nonnegative(r.file, f"{f}.rotor.mass", rotor.mass, "a rotor mass", "kg", MASS_MAX)
    return inertial, limits, fv, fs, rotor


def parse_robot(data: dict[str, Any], file: str = "<robot>", *, allow_massless: bool = False) -> Robot:
    """Build a :class:`Robot` from parsed TOML data, validating every field."""
    r = FieldReader(file, RobotFileError)
    convention = r.string(data, "convention", "", "dh") if isinstance(data, dict) else "dh"
    if convention == "chain":
        return parse_chain(r, data, link_fields, allow_massless)
    r.table(data, "", TOP_KEYS)
    name = r.string(data, "name", "")
    if convention not in ("dh", "mdh"):
        raise r.fail("convention", f"unknown convention {convention!r} (expected 'dh', 'mdh' or 'chain')")
    gravity = cast(tuple[float, float, float], r.vector(data, "gravity", "", 3, (0.0, 0.0, -9.81)))
    check_magnitude(file, "gravity", gravity, "gravity")
    ko, links = kinematics_only_and_links(r, data)
    parsed = [_link(r, raw, i, ko or allow_massless) for i, raw in enumerate(links)]
    return robot_from_dh(
        name,
        [p[0] for p in parsed],
        [p[1] for p in parsed],
        convention=convention,  # type: ignore[arg-type]
        gravity=gravity,
        base=_pose(r, data, "base"),
        tool=_pose(r, data, "tool"),
        source=r.string(data, "source", "", ""),
        kinematics_only=ko,
    )


def load_robot_toml(path: str | Path, *, allow_massless: bool = False) -> Robot:
    """Read and validate a TOML robot file; errors name the file and the field (a missing
    file, a directory, one too large, not UTF-8, not TOML, nested too deeply: ``file`` or
    ``toml``)."""
    path = Path(path)
    file = str(path)
    data = parse_toml(file, read_robot_bytes(file, path), RobotFileError)
    return parse_robot(data, file, allow_massless=allow_massless)


def robot_to_dict(robot: Robot) -> dict[str, Any]:
    """Inverse of :func:`parse_robot` (exact: floats are kept as is): the DH/MDH table of a
    robot read from one, else the general chain (:mod:`refmodel.chain_toml`)."""
    if robot.dh is None or robot.convention not in ("dh", "mdh"):
        return chain_to_dict(robot, _inertia_table)
    out: dict[str, Any] = {"name": robot.name}
    if robot.source:
        out["source"] = robot.source
    out["convention"] = robot.convention
    out["gravity"] = [float(x) for x in robot.gravity]
    if robot.kinematics_only:
        out["kinematics_only"] = True
    for key, pose in (("base", robot.base_xyz_rpy), ("tool", robot.tool_xyz_rpy)):
        if pose is not None:
            out[key] = {"xyz": list(pose[0]), "rpy": list(pose[1])}
    links = []
    for row, joint, link in zip(robot.dh, robot.joints, robot.links):
        I = link.inertial.inertia
        t: dict[str, Any] = {"name": link.name, "joint": row.joint, "a": row.a, "alpha": row.alpha,
                             "d": row.d, "theta": row.theta}
        t["mass"] = float(link.inertial.mass)
        t["com"] = [float(x) for x in link.inertial.com]
        t["inertia"] = _inertia_table(I)
        t.update(joint_fields(joint))
        links.append(t)
    out["links"] = links
    return out


def _inertia_table(I: np.ndarray) -> dict[str, float]:
    """A tensor as the files write it: { xx, yy, zz, xy, xz, yz }."""
    return {k: float(I[a, b]) for k, (a, b) in zip(INERTIA_KEYS, [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)])}


def _toml_value(v: Any) -> str:
    """One TOML value on one line: floats by repr (exact round trip), inline tables."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(float(v))
    if isinstance(v, str):
        # a JSON string is a TOML basic string, except that TOML also forbids a raw DEL
        return json.dumps(v, ensure_ascii=False).replace("\x7f", "\\u007f")
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def dump_robot_toml(robot: Robot) -> str:
    """TOML text of a robot (DH/MDH table, or a general chain); ``parse_robot(tomllib.loads(text))``
    gives it back exactly."""
    data = robot_to_dict(robot)
    lines = [f"{k} = {_toml_value(v)}" for k, v in data.items() if k != "links"]
    for link in data["links"]:
        lines += ["", "[[links]]"] + [f"{k} = {_toml_value(v)}" for k, v in link.items()]
    return "\n".join(lines) + "\n"


def save_robot_toml(robot: Robot, path: str | Path) -> None:
    """Write the robot file atomically (temporary file then rename: nothing half-written)."""
    path = Path(path)
    text = dump_robot_toml(robot)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(path)
