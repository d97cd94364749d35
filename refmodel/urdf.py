"""URDF robot descriptions mapped onto the internal chain of :mod:`refmodel.robot`.

Written from scratch on :mod:`xml.etree.ElementTree` (no URDF library), so that a parser
difference between robocheck and an engine shows up in the cross-checks.

URDF kinematics (ROS URDF spec): the frame of the child link C of a joint is
T_PC(q) = O @ M_a(q), with O the joint ``<origin xyz rpy>`` in the parent link frame P
(R = Rz(yaw) Ry(pitch) Rx(roll)) and M_a(q) a rotation by q about (or translation by q
along) the unit axis a, expressed in C = the joint frame. With R_a a constant rotation
taking z to a (:func:`axis_rotation`), M_a(q) = R_a Jz(q) R_a^T, so

.. math::

    T_{PC}(q) = \\underbrace{O \\, R_a}_{\\text{placement}} \\; J_z(q) \\; R_a^T

which is the internal chain X_b,j = X_b,j-1 placement_j Jz(q_j) (Siciliano 2.8: a
constant transform followed by the joint motion about z) with

- body frame j = joint frame after motion, link frame (the URDF child link frame) in the
  body: ``Link.frame = R_a^T``;
- ``placement_j = R_a(j-1)^T @ F @ O_j @ R_a(j)``, where F is the product of the origins of
  the fixed joints between the two moving joints (identity for the first joint; the root
  link frame is the world, ``Robot.base = I``);
- ``Robot.ee = R_a(n)^T @ F_ee``, F_ee the fixed joints from the last moving body to the
  end-effector link.

Inertial data stay in the URDF link frame: com = inertial origin xyz, tensor about the
centre of mass in link axes I_L = R I_o R^T (R from the inertial origin rpy). Links
attached by fixed joints to a moving body are merged into that body's inertial
(:func:`refmodel.inertia.combine`, Steiner's theorem); links fixed to the world (the root
and its fixed descendants) do not move and are ignored; both are reported in
``Robot.notes``.

Validation: every link merged into a moving body needs m >= 0 and a tensor that some
mass distribution has (positive semidefinite, triangle inequality: point masses and thin
rods on fixed joints are accepted, as real files have them); every moving body, after
merging, must pass :func:`refmodel.validation.check_inertial` (m > 0 unless
``allow_massless``, tensor positive definite). Dropped and world-fixed links are parsed
but not checked physically.

Choice of the chain (serial chains only):

- ``ee_link`` given: the chain is the path root -> ``ee_link``.
- otherwise walk from the root: where a link has exactly one child subtree that contains
  a moving joint, descend into it (subtrees of fixed joints only hanging off the way are
  rigid attachments and are merged); where it has no child subtree with a moving joint,
  follow single fixed joints; stop at a leaf or where the tree branches, i.e. at a link
  with two or more child subtrees containing moving joints (Panda: the two prismatic
  fingers on ``panda_hand``) or, past the last moving joint, with two or more fixed child
  joints (UR5: ``ee_link`` and ``tool0`` on ``wrist_3_link``). That link is the
  end-effector and ``Robot.notes`` names the branches; ``ee_link`` (``--ee-link NAME`` on
  the command line) picks another.

Moving joints off the chain are dropped with their subtrees (named in ``Robot.notes``,
with the mass left out). Revolute and continuous joints become "revolute" (continuous:
no limits), prismatic stays "prismatic", floating and planar joints are refused, mimic
joints are refused on the chain (allowed, because dropped, off it). Every number must be
in its physical range (:mod:`refmodel.validation`; joint limits included: an unlimited joint
is ``continuous``). Every problem is a :class:`refmodel.errors.RobotFileError` ``FILE:
FIELD: problem`` with fields such as ``joint[panda_joint3].axis`` or
``link[panda_link2].inertial.mass``.

Loading is linear in the size of the file (a 10,000-joint chain: reports/bench/loading.py).
"""

from __future__ import annotations

import contextlib
import site
import sys
import sysconfig
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from refmodel.errors import PhysicallyInvalidRobot, RobotFileError
from refmodel.file_reading import brief
from refmodel.inertia import combine
from refmodel.robot import Inertial, Joint, Link, Robot
from refmodel.transforms import rot4, xyz_rpy
from refmodel.validation import (
    REL_TOL,
    check_friction,
    check_gyration,
    check_inertia_components,
    check_inertial,
    check_limit_value,
    check_magnitude,
    check_mass,
)
from refmodel.xml_files import local_name, parse_number, read_root

JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
_MOVING = ("revolute", "continuous", "prismatic")


# ---------------------------------------------------------------------------- axis


def axis_rotation(a: np.ndarray) -> np.ndarray:
    """Minimal rotation R_a (3, 3) taking z = (0, 0, 1) to the unit vector ``a``.

    Rotation about v = z x a by the angle between z and a (Rodrigues, Siciliano 2.5):
    R_a = 1 + S(v) + (1 - c)(v_hat v_hat^T - 1), c = z^T a, written with v_hat so that it
    stays exact near a = -z; a = z gives the identity and a = -z a rotation by pi about x
    (diag(1, -1, -1)).
    """
    a = np.asarray(a, dtype=float)
    c = float(a[2])
    v = np.array([-a[1], a[0], 0.0])
    s = float(np.hypot(a[0], a[1]))
    if s == 0.0:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    vh = v / s
    S = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    return np.eye(3) + S + (1.0 - c) * (np.outer(vh, vh) - np.eye(3))


def unit_vector(v: np.ndarray) -> tuple[np.ndarray, float]:
    """``v / |v|`` and ``|v|`` without overflow or underflow (scaled by its largest component
    first: 1e300 components give the direction, not a zero vector); a zero vector gives zeros."""
    v = np.asarray(v, dtype=float)
    big = float(np.abs(v).max())
    if big == 0.0:
        return np.zeros_like(v), 0.0
    s = v / big
    n = float(np.linalg.norm(s))
    return s / n, big * n


# --------------------------------------------------------------------- raw parsing


@dataclass(frozen=True)
class _ULink:
    name: str
    inertial: Inertial  # in the URDF link frame (com in link frame, tensor about com)
    has_inertial: bool


@dataclass(frozen=True)
class _UJoint:
    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray  # (4, 4) child link frame in parent link frame at q = 0
    axis: np.ndarray | None  # unit (3,), moving joints only
    axis_norm: float
    limits: tuple[float, float] | None
    damping: float
    friction: float
    mimic: str | None

    @property
    def moving(self) -> bool:
        return self.type in _MOVING


def _children(el: ET.Element, tag: str) -> list[ET.Element]:
    return [c for c in el if local_name(c.tag) == tag]


def _child(el: ET.Element, tag: str) -> ET.Element | None:
    found = _children(el, tag)
    return found[0] if found else None


class _Parser:
    """Reads one file; every error names ``self.file`` and the field."""

    def __init__(self, file: str) -> None:
        self.file = file

    def error(self, field: str, problem: str) -> RobotFileError:
        return RobotFileError(self.file, field, problem)

    def attr(self, el: ET.Element, name: str, field: str, default: str | None = None) -> str:
        value = el.get(name)
        if value is None:
            if default is None:
                raise self.error(field, f"missing attribute '{name}' on <{local_name(el.tag)}>")
            return default
        return value

    def number(self, text: str, field: str) -> float:
        try:
            return parse_number(text)
        except ValueError as e:
            raise self.error(field, str(e)) from None

    def vector(self, text: str, field: str, n: int = 3) -> np.ndarray:
        parts = text.split()
        if len(parts) != n:
            raise self.error(field, f"expected {n} numbers, got '{brief(text.strip())}'")
        return np.array([self.number(p, field) for p in parts])

    def origin(self, el: ET.Element, field: str) -> np.ndarray:
        """``<origin xyz rpy>`` child of ``el`` as a (4, 4) transform (identity if absent)."""
        o = _child(el, "origin")
        if o is None:
            return np.eye(4)
        xyz = self.vector(o.get("xyz", "0 0 0"), f"{field}.origin.xyz")
        rpy = self.vector(o.get("rpy", "0 0 0"), f"{field}.origin.rpy")
        check_magnitude(self.file, f"{field}.origin.xyz", xyz, "length")
        check_magnitude(self.file, f"{field}.origin.rpy", rpy, "angle")
        return xyz_rpy(xyz, rpy)

    def link(self, el: ET.Element, index: int) -> _ULink:
        name = self.attr(el, "name", f"link[#{index}]")
        f = f"link[{name}].inertial"
        ie = _child(el, "inertial")
        if ie is None:
            return _ULink(name, Inertial.zero(), False)
        T_LI = self.origin(ie, f)
        me = _child(ie, "mass")
        if me is None:
            raise self.error(f"{f}.mass", "missing <mass> in <inertial>")
        m = self.number(self.attr(me, "value", f"{f}.mass"), f"{f}.mass")
        check_magnitude(self.file, f"{f}.mass", m, "mass")
        te = _child(ie, "inertia")
        if te is None:
            raise self.error(f"{f}.inertia", "missing <inertia> in <inertial>")
        c = {k: self.number(self.attr(te, k, f"{f}.inertia.{k}"), f"{f}.inertia.{k}")
             for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
        for k, value in c.items():
            check_inertia_components(self.file, f"{f}.inertia.{k}", value)
        I_o = np.array([[c["ixx"], c["ixy"], c["ixz"]],
                        [c["ixy"], c["iyy"], c["iyz"]],
                        [c["ixz"], c["iyz"], c["izz"]]])
        R = T_LI[:3, :3]
        I_L = R @ I_o @ R.T
        return _ULink(name, Inertial(m, T_LI[:3, 3].copy(), 0.5 * (I_L + I_L.T)), True)

    def joint(self, el: ET.Element, index: int) -> _UJoint:
        name = self.attr(el, "name", f"joint[#{index}]")
        f = f"joint[{name}]"
        jtype = self.attr(el, "type", f"{f}.type")
        if jtype not in JOINT_TYPES:
            expected = ", ".join(JOINT_TYPES)
            raise self.error(f"{f}.type", f"unknown joint type '{jtype}' (expected one of {expected})")
        if jtype in ("floating", "planar"):
            raise self.error(f"{f}.type", f"{jtype} joints are not supported (fixed-base serial chains only)")
        ends = []
        for end in ("parent", "child"):
            e = _child(el, end)
            if e is None:
                raise self.error(f"{f}.{end}", f"missing <{end} link=...>")
            ends.append(self.attr(e, "link", f"{f}.{end}"))
        origin = self.origin(el, f)
        axis, norm, limits, damping, friction, mimic = None, 1.0, None, 0.0, 0.0, None
        if jtype in _MOVING:
            ae = _child(el, "axis")
            a = self.vector(ae.get("xyz", "1 0 0") if ae is not None else "1 0 0", f"{f}.axis")
            axis, norm = unit_vector(a)
            if not norm > 1e-12:
                raise self.error(f"{f}.axis", f"zero axis {a.tolist()}")
            le = _child(el, "limit")
            if jtype != "continuous":
                if le is None:
                    raise self.error(f"{f}.limit", f"missing <limit> (required for {jtype} joints)")
                lo = self.number(le.get("lower", "0"), f"{f}.limit.lower")
                hi = self.number(le.get("upper", "0"), f"{f}.limit.upper")
                if lo > hi:
                    raise self.error(f"{f}.limit", f"lower {lo} > upper {hi}")
                for key, value in (("lower", lo), ("upper", hi)):
                    check_limit_value(self.file, f"{f}.limit.{key}", jtype, value)
                limits = (lo, hi)
            de = _child(el, "dynamics")
            if de is not None:
                damping = self.number(de.get("damping", "0"), f"{f}.dynamics.damping")
                friction = self.number(de.get("friction", "0"), f"{f}.dynamics.friction")
                check_friction(self.file, f"{f}.dynamics.damping", damping)
                check_friction(self.file, f"{f}.dynamics.friction", friction, coulomb=True)
            me = _child(el, "mimic")
            if me is not None:
                mimic = self.attr(me, "joint", f"{f}.mimic")
        return _UJoint(name, jtype, ends[0], ends[1], origin, axis, norm, limits, damping, friction, mimic)


# ------------------------------------------------------------------------ the tree


@dataclass
class _Tree:
    links: dict[str, _ULink]  # document order
    joints: dict[str, _UJoint]  # document order
    parent_joint: dict[str, _UJoint]  # child link -> joint
    children: dict[str, list[_UJoint]]  # link -> joints in document order
    root: str
    order: list[str]  # links, parents before children (preorder, document order)


def _build_tree(p: _Parser, links: list[_ULink], joints: list[_UJoint]) -> _Tree:
    L: dict[str, _ULink] = {}
    for link in links:
        if link.name in L:
            raise p.error(f"link[{link.name}]", "link defined twice")
        L[link.name] = link
    J: dict[str, _UJoint] = {}
    parent_joint: dict[str, _UJoint] = {}
    children: dict[str, list[_UJoint]] = {name: [] for name in L}
    for j in joints:
        if j.name in J:
            raise p.error(f"joint[{j.name}]", "joint defined twice")
        J[j.name] = j
        for end, lname in (("parent", j.parent), ("child", j.child)):
            if lname not in L:
                raise p.error(f"joint[{j.name}].{end}", f"link '{lname}' is not defined")
        if j.parent == j.child:
            raise p.error(f"joint[{j.name}]", f"parent and child are the same link '{j.child}' (cycle)")
        if j.child in parent_joint:
            raise p.error(
                f"joint[{j.name}].child",
                f"link '{j.child}' is already the child of joint '{parent_joint[j.child].name}' "
                "(kinematic loops are not supported)",
            )
        parent_joint[j.child] = j
        children[j.parent].append(j)
    if not L:
        raise p.error("robot", "no <link> elements")
    roots = [name for name in L if name not in parent_joint]
    if not roots:
        raise p.error("robot", "no root link (every link is a joint's child: the joints form a cycle)")
    if len(roots) > 1:
        shown = roots if len(roots) <= 5 else [*roots[:5], f"... {len(roots)} in all"]
        raise p.error("robot", f"several root links {shown} (the links do not form one tree)")
    order, stack = [], [roots[0]]
    while stack:
        name = stack.pop()
        order.append(name)
        stack.extend(j.child for j in reversed(children[name]))
    if len(order) != len(L):
        reached = set(order)
        lost = next(name for name in L if name not in reached)
        raise p.error(f"joint[{parent_joint[lost].name}]", f"joints form a cycle through link '{lost}'")
    return _Tree(L, J, parent_joint, children, roots[0], order)


def _default_ee(tree: _Tree) -> tuple[str, list[str]]:
    """End-effector link by the rule of the module docstring, and notes on the choice."""
    moving_below: dict[str, bool] = {}
    for name in reversed(tree.order):
        moving_below[name] = any(j.moving or moving_below[j.child] for j in tree.children[name])
    link = tree.root
    while True:
        kids = tree.children[link]
        branches = [j for j in kids if j.moving or moving_below[j.child]]
        if len(branches) == 1 or (len(kids) == 1 and not branches):
            link = (branches or kids)[0].child
            continue
        if not kids:
            return link, []
        names = ", ".join(j.name for j in (branches or kids))
        what = "branches with moving joints (at joints " if branches else "fixed joints ("
        return link, [f"the tree branches at link '{link}' into {len(branches or kids)} {what}{names}): "
                      f"end-effector set to '{link}'; choose another with --ee-link NAME (or ee_link = ... "
                      "in a chain TOML)"]


def _check_member(file: str, link: _ULink) -> None:
    """Validity of one link merged into a body: m >= 0 and a tensor that some mass
    distribution has (positive semidefinite, triangle inequality), so that point masses
    and thin rods attached by fixed joints are accepted; the merged body is checked
    strictly with :func:`refmodel.validation.check_inertial`."""
    where = f"link[{link.name}].inertial"
    m, I = link.inertial.mass, link.inertial.inertia
    if m < 0:
        raise PhysicallyInvalidRobot(file, f"{where}.mass", f"mass must be >= 0, got {m}")
    check_mass(file, f"{where}.mass", m)
    scale = float(np.abs(I).max())
    if m == 0:
        if scale > 0:
            raise PhysicallyInvalidRobot(file, f"{where}.inertia", "massless link with non-zero inertia")
        return
    w = np.linalg.eigvalsh(I)
    if w[0] < -REL_TOL * scale:
        raise PhysicallyInvalidRobot(
            file, f"{where}.inertia", f"tensor is not positive semidefinite (principal moments {w.tolist()})"
        )
    if w[0] + w[1] < w[2] - REL_TOL * scale:
        raise PhysicallyInvalidRobot(
            file, f"{where}.inertia",
            f"principal moments {w.tolist()} break the triangle inequality I1 + I2 >= I3",
        )
    check_gyration(file, f"{where}.inertia", m, float(w[2]), point_mass_ok=True)


# -------------------------------------------------------------------------- loader


def _mass_note(links: list[_ULink]) -> str:
    return f"{sum(lk.inertial.mass for lk in links):.6g} kg"


def load_urdf(path: str | Path, *, ee_link: str | None = None, allow_massless: bool = True) -> Robot:
    """Read a URDF file into a :class:`refmodel.robot.Robot` (serial chain, fixed base).

    ``ee_link`` names the end-effector link (any link of the tree; the chain is the path
    from the root to it); without it the rule of the module docstring applies.
    ``allow_massless`` accepts moving bodies of zero mass (kinematics-only files, links
    without ``<inertial>``). World = root link frame, gravity (0, 0, -9.81) m/s^2.

    Raises :class:`refmodel.errors.RobotFileError` (``FILE: FIELD: problem``) for any
    malformed or unsupported file, :class:`refmodel.errors.PhysicallyInvalidRobot` for
    inertial data no rigid body can have.
    """
    file = str(path)
    p = _Parser(file)
    root_el = read_root(file, Path(path), "robot")
    name = p.attr(root_el, "name", "robot")
    raw_links = [p.link(el, i) for i, el in enumerate(_children(root_el, "link"))]
    raw_joints = [p.joint(el, i) for i, el in enumerate(_children(root_el, "joint"))]
    tree = _build_tree(p, raw_links, raw_joints)
    ee, notes = _end_effector(p, tree, ee_link)
    chain = _moving_chain(p, tree, ee, hint=notes[-1] if ee_link is None and notes else None)
    groups = _rigid_groups(tree)
    joints, links, F_last = _bodies(file, tree, chain, groups, allow_massless, notes)
    notes += _tree_notes(tree, groups, {j.name for j in chain})
    notes.append(f"end-effector link: '{ee}'")
    return Robot(
        name=name,
        joints=tuple(joints),
        links=tuple(links),
        gravity=np.array([0.0, 0.0, -9.81]),
        ee=F_last @ groups.T_AL[ee],
        source=file,
        convention="urdf",
        notes=tuple(notes),
        ee_link=ee,
    )


def _end_effector(p: _Parser, tree: _Tree, ee_link: str | None) -> tuple[str, list[str]]:
    """The end-effector link (``ee_link``, or the module docstring's rule) and notes on it."""
    if ee_link is None:
        return _default_ee(tree)
    if ee_link not in tree.links:
        raise p.error("ee_link", f"no link named '{ee_link}' in the file")
    return ee_link, []


def _moving_chain(p: _Parser, tree: _Tree, ee: str, hint: str | None) -> list[_UJoint]:
    """The moving joints on the path root -> ``ee``, root first; none, or a mimic joint
    among them, is an error (``hint``: why the default end-effector was chosen)."""
    path_joints: list[_UJoint] = []
    link = ee
    while link != tree.root:
        path_joints.append(tree.parent_joint[link])
        link = tree.parent_joint[link].parent
    path_joints.reverse()
    chain = [j for j in path_joints if j.moving]
    if not chain:
        why = f"; {hint}" if hint else ""
        raise p.error("robot", f"no moving joint between the root link '{tree.root}' and the "
                               f"end-effector link '{ee}'{why}")
    for j in chain:
        if j.mimic is not None:
            raise p.error(f"joint[{j.name}].mimic",
                          f"mimic joints are not supported on the chain (follows '{j.mimic}')")
    return chain


@dataclass(frozen=True)
class _Groups:
    """Rigid groups of links: ``anchor[L]`` is the moving joint whose child group holds link
    L (None: the world), ``T_AL[L]`` the pose of L in that joint's child link frame (in
    the world frame for None)."""

    anchor: dict[str, str | None]
    T_AL: dict[str, np.ndarray]


def _rigid_groups(tree: _Tree) -> _Groups:
    """Links joined by fixed joints, grouped under the moving joint above them."""
    anchor: dict[str, str | None] = {tree.root: None}
    T_AL: dict[str, np.ndarray] = {tree.root: np.eye(4)}
    for lname in tree.order[1:]:
        j = tree.parent_joint[lname]
        anchor[lname] = j.name if j.moving else anchor[j.parent]
        T_AL[lname] = np.eye(4) if j.moving else T_AL[j.parent] @ j.origin
    return _Groups(anchor, T_AL)


def _bodies(
    file: str, tree: _Tree, chain: list[_UJoint], groups: _Groups, allow_massless: bool, notes: list[str]
) -> tuple[list[Joint], list[Link], np.ndarray]:
    """Joints and bodies of the chain (module docstring): placement_j = R_a(j-1)^T F O_j
    R_a(j), link frame R_a(j)^T, the body's inertial the merged group of joint j (checked).

    Appends the merge and axis notes to ``notes``; also returns R_a(n)^T, the link frame
    in the last body.
    """
    joints, links = [], []
    F_prev = np.eye(4)  # link frame in the previous body, R_a(j-1)^T
    group: dict[str | None, list[_ULink]] = {}  # moving joint -> the links of its body, in tree order
    for lk in tree.order:
        group.setdefault(groups.anchor[lk], []).append(tree.links[lk])
    for j in chain:
        assert j.axis is not None  # chain joints are moving joints, whose axis the parser always sets
        R = axis_rotation(j.axis)
        placement = F_prev @ groups.T_AL[j.parent] @ j.origin @ rot4(R)
        F = rot4(R.T)
        members = group[j.name]
        body = _merged_body(file, j, members, groups, allow_massless)
        if len(members) > 1:
            notes.append(f"merged by fixed joints into the body of joint '{j.name}': links "
                         f"{', '.join(lk.name for lk in members[1:])}")
        if abs(j.axis_norm - 1.0) > 1e-9:
            notes.append(f"joint '{j.name}': axis normalised (norm was {j.axis_norm:.6g})")
        joints.append(Joint(
            name=j.name,
            kind="prismatic" if j.type == "prismatic" else "revolute",
            placement=placement,
            limits=j.limits,
            viscous_friction=j.damping,
            coulomb_friction=j.friction,
        ))
        links.append(Link(name=j.child, frame=F, inertial=body,
                          has_inertial=any(lk.has_inertial for lk in members)))
        F_prev = F
    return joints, links, F_prev


def _merged_body(file: str, j: _UJoint, members: list[_ULink], groups: _Groups, allow_massless: bool) -> Inertial:
    """Inertial of the body of joint ``j``: its child link and the links fixed to it,
    combined in the child link frame (Steiner), each member and the result checked."""
    for lk in members:
        _check_member(file, lk)
    body = combine((lk.inertial, groups.T_AL[lk.name]) for lk in members)
    where = f"link[{j.child}].inertial"
    try:
        check_inertial(file, where, body, allow_massless=allow_massless,
                       massless_hint="load_urdf(..., allow_massless=True) accepts massless bodies")
    except PhysicallyInvalidRobot as e:
        extra = [lk.name for lk in members[1:]]
        if not extra:
            raise
        raise PhysicallyInvalidRobot(
            e.file, e.field, f"{e.problem} (body of joint '{j.name}' merged with links {extra})"
        ) from None
    return body


def _tree_notes(tree: _Tree, groups: _Groups, on_chain: set[str]) -> list[str]:
    """Notes on what the chain leaves out: links fixed to the world, dropped branches
    (moving joints off the chain, topmost), links without ``<inertial>``."""
    anchor = groups.anchor
    world = [tree.links[lk] for lk in tree.order if anchor[lk] is None]
    notes = [f"ignored (fixed to the world): links {', '.join(lk.name for lk in world)} "
             f"({_mass_note(world)})"]
    kept: set[str | None] = {*on_chain, None}  # groups of the chain's bodies and of the world
    for j in tree.joints.values():
        if j.moving and j.name not in on_chain and anchor[j.parent] in kept:
            sub = _subtree(tree, j.child)
            moving = [tree.parent_joint[lk].name for lk in sub if tree.parent_joint[lk].moving]
            notes.append(f"dropped branch at link '{j.parent}': joints {', '.join(moving)}, links "
                         f"{', '.join(sub)} ({_mass_note([tree.links[lk] for lk in sub])} not included)")
    missing = [lk.name for lk in tree.links.values() if not lk.has_inertial]
    if missing:
        notes.append(f"links without <inertial> (mass 0): {', '.join(missing)}")
    return notes


def _subtree(tree: _Tree, top: str) -> list[str]:
    """``top`` and its descendants, in tree order (preorder, document order)."""
    out, stack = [], [top]
    while stack:
        name = stack.pop()
        out.append(name)
        stack.extend(j.child for j in reversed(tree.children[name]))
    return out


# ------------------------------------------------------------- example-robot-data


def example_robot_data_dir() -> Path | None:
    """The ``robots`` directory of an installed example-robot-data (no download), or None.

    Looked for as ``cmeel.prefix/share/example-robot-data/robots`` in the site-packages
    directories of this interpreter, then as ``share/example-robot-data/robots`` under
    ``sys.prefix`` (conda, system packages).
    """
    bases: list[str] = []
    for key in ("purelib", "platlib"):
        bases.append(sysconfig.get_paths()[key])
    with contextlib.suppress(AttributeError):  # some virtualenv layouts lack it
        bases += site.getsitepackages()
    bases += [entry for entry in sys.path if entry]
    candidates = [Path(b) / "cmeel.prefix" / "share" / "example-robot-data" / "robots" for b in bases]
    candidates.append(Path(sys.prefix) / "share" / "example-robot-data" / "robots")
    for c in candidates:
        if c.is_dir():
            return c
    return None
