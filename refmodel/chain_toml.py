"""TOML robot files of a general serial chain (``convention = "chain"``): any robot, exactly.

The DH/MDH tables of :mod:`refmodel.robot_toml` cannot say a chain of general joint
placements (a URDF or MJCF robot). A ``chain`` file writes the internal chain itself
(design.md, "Conventions": X_b,j = X_b,j-1 placement_j Jz(q_j)) with the transforms as the
three top rows of their homogeneous matrices, numbers by repr, so that a robot read from
any file exports to TOML and reads back bit for bit::

    name = "ur5"
    convention = "chain"
    gravity = [0.0, 0.0, -9.81]
    ee = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0823]]  # in the last body
    ee_link = "tool0"                        # optional: the file's end-effector link

    [[links]]
    name = "shoulder_link"                   # the link (body) name
    joint_name = "shoulder_pan_joint"
    joint = "revolute"                       # | "prismatic": motion about / along local z
    placement = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.089159]]
    frame = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]]  # link frame in the body
    mass = 3.7                               # omitted (with com and inertia): a link without inertial data
    com = [0.0, 0.0, 0.0]
    inertia = { xx = 0.0102, yy = 0.0102, zz = 0.0067, xy = 0.0, xz = 0.0, yz = 0.0 }
    limits = [-6.28, 6.28]                   # optional; viscous_friction, coulomb_friction, rotor as in DH files

A transform's rotation must be orthonormal with determinant +1 (to 1e-9), its translation a
length in the physical range (:mod:`refmodel.validation`); every error is a
:class:`refmodel.errors.RobotFileError` naming the file and the field.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from refmodel.errors import RobotFileError
from refmodel.robot import Joint, Link, Robot
from refmodel.toml_fields import FieldReader
from refmodel.validation import check_magnitude

CHAIN_TOP_KEYS = {"name", "source", "convention", "gravity", "kinematics_only", "ee", "ee_link", "links"}
CHAIN_LINK_KEYS = {"name", "joint_name", "joint", "placement", "frame", "mass", "com", "inertia",
                   "viscous_friction", "coulomb_friction", "limits", "rotor"}
#: How far from orthonormal a transform's rotation may be (|R^T R - 1|, |det R - 1|).
ORTHONORMAL_TOL = 1e-9


def transform_rows(T: np.ndarray) -> list[list[float]]:
    """The three top rows of a homogeneous transform, as TOML writes them."""
    return [[float(x) for x in row] for row in np.asarray(T, dtype=float)[:3]]


def read_transform(r: FieldReader[RobotFileError], raw: Any, field: str) -> np.ndarray:
    """A (4, 4) transform from three rows [r11, r12, r13, x], ...; the rotation checked."""
    if not isinstance(raw, list) or len(raw) != 3 or not all(isinstance(row, list) and len(row) == 4
                                                             for row in raw):
        raise r.fail(field, "expected three rows of four numbers [[r11, r12, r13, x], [..], [..]]")
    values = []
    for i, row in enumerate(raw):
        for j, x in enumerate(row):
            if isinstance(x, bool) or not isinstance(x, (int, float)) or not np.isfinite(x):
                raise r.fail(f"{field}[{i}][{j}]", f"expected a finite number, got {x!r}")
            values.append(float(x))
    T = np.eye(4)
    T[:3] = np.array(values).reshape(3, 4)
    for i in range(3):
        check_magnitude(r.file, f"{field}[{i}][3]", T[i, 3], "length")
    R = T[:3, :3]
    if np.abs(R).max() > 1 + ORTHONORMAL_TOL or np.abs(R.T @ R - np.eye(3)).max() > ORTHONORMAL_TOL \
            or abs(np.linalg.det(R) - 1.0) > ORTHONORMAL_TOL:
        raise r.fail(field, "the rotation (first three columns) is not orthonormal with determinant +1")
    return T


def kinematics_only_and_links(r: FieldReader[RobotFileError], data: dict[str, Any]) -> tuple[bool, list[Any]]:
    """The ``kinematics_only`` flag (default false) and the non-empty ``[[links]]`` list of a
    robot TOML file (DH, MDH or chain)."""
    ko = data.get("kinematics_only", False)
    if not isinstance(ko, bool):
        raise r.fail("kinematics_only", f"expected true or false, got {ko!r}")
    links = data.get("links")
    if not isinstance(links, list) or not links:
        raise r.fail("links", "expected at least one [[links]] table")
    return ko, links


def parse_chain(r: FieldReader[RobotFileError], data: dict[str, Any],
                link_data: Any, allow_massless: bool) -> Robot:
    """A :class:`Robot` from the data of a ``chain`` file. ``link_data(r, table, field,
    massless_ok)`` reads a link's inertial data, limits, friction and rotor as a DH file's
    (:func:`refmodel.robot_toml.link_fields`)."""
    r.table(data, "", CHAIN_TOP_KEYS)
    ko, links = kinematics_only_and_links(r, data)
    joints, bodies = [], []
    for i, raw in enumerate(links):
        f = f"links[{i}]"
        t = r.table(raw, f, CHAIN_LINK_KEYS)
        kind = r.string(t, "joint", f)
        if kind not in ("revolute", "prismatic"):
            raise r.fail(f"{f}.joint", f"unknown joint type {kind!r} (expected 'revolute' or 'prismatic')")
        has_inertial = "mass" in t
        inertial, limits, fv, fs, rotor = link_data(r, t, f, ko or allow_massless or not has_inertial)
        if "placement" not in t or "frame" not in t:
            raise r.fail(f"{f}.{'placement' if 'placement' not in t else 'frame'}", "missing required transform")
        joints.append(Joint(r.string(t, "joint_name", f, f"joint{i + 1}"), kind,  # type: ignore[arg-type]
                            read_transform(r, t["placement"], f"{f}.placement"), limits, fv, fs, rotor))
        bodies.append(Link(r.string(t, "name", f, f"link{i + 1}"), read_transform(r, t["frame"], f"{f}.frame"),
                           inertial, has_inertial))
    ee = read_transform(r, data["ee"], "ee") if "ee" in data else np.eye(4)
    gravity = r.vector(data, "gravity", "", 3, (0.0, 0.0, -9.81))
    check_magnitude(r.file, "gravity", gravity, "gravity")
    return Robot(name=r.string(data, "name", ""), joints=tuple(joints), links=tuple(bodies),
                 gravity=np.array(gravity), ee=ee,
                 source=r.string(data, "source", "", ""), convention="urdf", kinematics_only=ko,
                 ee_link=r.string(data, "ee_link", "", "") or None)


def joint_fields(joint: Joint) -> dict[str, Any]:
    """A link table's optional joint keys (DH and chain files alike): viscous and Coulomb
    friction where non-zero, limits and rotor where given."""
    t: dict[str, Any] = {}
    if joint.viscous_friction:
        t["viscous_friction"] = joint.viscous_friction
    if joint.coulomb_friction:
        t["coulomb_friction"] = joint.coulomb_friction
    if joint.limits is not None:
        t["limits"] = list(joint.limits)
    if joint.rotor is not None:
        t["rotor"] = {"inertia": joint.rotor.inertia, "gear_ratio": joint.rotor.gear_ratio, "mass": joint.rotor.mass}
    return t


def chain_to_dict(robot: Robot, inertia_table: Any) -> dict[str, Any]:
    """The ``chain`` file of any robot (inverse of :func:`parse_chain`, exact);
    ``inertia_table(I)`` writes a tensor as the DH files do."""
    out: dict[str, Any] = {"name": robot.name}
    if robot.source:
        out["source"] = robot.source
    out["convention"] = "chain"
    out["gravity"] = [float(x) for x in robot.gravity]
    if robot.kinematics_only:
        out["kinematics_only"] = True
    out["ee"] = transform_rows(robot.ee)
    if robot.ee_link:
        out["ee_link"] = robot.ee_link
    links = []
    for joint, link in zip(robot.joints, robot.links):
        t: dict[str, Any] = {"name": link.name, "joint_name": joint.name, "joint": joint.kind,
                             "placement": transform_rows(joint.placement), "frame": transform_rows(link.frame)}
        if link.has_inertial:
            t["mass"] = float(link.inertial.mass)
            t["com"] = [float(x) for x in link.inertial.com]
            t["inertia"] = inertia_table(link.inertial.inertia)
        t.update(joint_fields(joint))
        links.append(t)
    out["links"] = links
    return out
