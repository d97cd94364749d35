"""MJCF (MuJoCo XML) serial chains mapped onto the internal chain of :mod:`refmodel.robot`.

Written from scratch on :mod:`xml.etree.ElementTree` (no MuJoCo), so that a parser
difference between robocheck and MuJoCo shows up in the cross-checks. Semantics follow
the MJCF reference (MuJoCo documentation, "XML Reference").

Kinematics. A ``<body>`` B has a constant pose T_PB in its parent body P (``pos`` and one
orientation: ``quat`` w x y z normalised, ``axisangle`` x y z angle, ``euler`` with
``compiler eulerseq``, ``xyaxes`` Gram-Schmidt orthonormalised, ``zaxis`` the minimal
rotation taking z to it; ``<frame>`` elements compose their pose onto what they hold). A
hinge or slide joint of B at ``pos`` p with unit ``axis`` a (in B) and reference ``ref``
(the joint value at which B has the pose of the file) moves B as

.. math::

    T_{PB}(q) = T_{PB} \\, T(p) \\, M_a(q - q_{ref}) \\, T(-p)
              = \\underbrace{T_{PB} \\, T(p) \\, R_a \\, J_z(-q_{ref})}_{\\text{placement}}
                \\; J_z(q) \\; \\underbrace{R_a^T \\, T(-p)}_{\\text{link frame}}

with M_a(x) = R_a Jz(x) R_a^T the motion about/along a and R_a the minimal rotation
taking z to a (:func:`refmodel.urdf.axis_rotation`). That is the internal chain
X_b,j = X_b,j-1 placement_j Jz(q_j) (Siciliano 2.8) with

- ``Link.frame = R_a^T T(-p)``: the MJCF body frame in the internal body frame;
- ``placement_j = L_(j-1) F T_PB T(p) R_a Jz(-q_ref)``, where L_(j-1) is the previous
  moving body's link frame and F the poses of the bodies without joint between the two
  moving bodies (for the first joint: between the world and it; ``Robot.base = I``);
- ``Robot.ee = L_n F_ee``, F_ee the pose of the end-effector body in the last moving body.

Units: ``<compiler angle>`` (default **degree**) applies to ``euler``, ``axisangle`` and a
hinge's ``range`` and ``ref``; quaternions and slide values are unaffected.
``eulerseq`` (default "xyz") names the axes; lower case rotates about the moving
(intrinsic) axes, R = R R_axis, upper case about the fixed ones, R = R_axis R.

Dynamics. ``<inertial pos mass>`` with ``diaginertia`` in the inertial frame (``quat``
etc.) or ``fullinertia`` (xx yy zz xy xz yz, body axes; MJCF allows no orientation with it):
com = pos, I = R diag(d) R^T about the centre of mass, in MJCF body axes. Bodies without
a joint are rigid attachments: merged into the moving body above them
(:func:`refmodel.inertia.combine`, Steiner), or ignored when fixed to the world (named in
``Robot.notes``). Joint ``damping`` is the viscous friction F_v, ``frictionloss`` the
Coulomb friction F_s, ``armature`` a rotor with gear ratio 1 and I_m = armature, so that
``Robot.armature`` = k_r^2 I_m = armature: exact in the armature rotor model, which is
what MJCF means; the full rotor model (``--rotor-model full``) would add the coupling
terms of a gear-ratio-1 rotor, which MuJoCo does not have (noted). Limits: ``range`` when
``limited="true"``, or ``limited="auto"`` (the default) with a range given (own or from
the defaults) and lower < upper, as MuJoCo does; ``<compiler autolimits="false"/>`` with a
range but ``limited="auto"`` is refused, as MuJoCo does. ``<option gravity>`` (default 0 0 -9.81) is g0;
``<flag gravity|damper|frictionloss|constraint="disable">`` zero what they disable.
Joint attributes come from ``<default>`` classes too (``class``, ``childclass``, nested
defaults, the top-level class "main").

The chain (serial chains only): ``ee_body`` given (``--ee-link NAME`` on the command
line), the path world -> ``ee_body``; otherwise descend from the world into the one child
subtree holding a joint, then past the last joint through single jointless children, to a
leaf or to a body with several jointless children (noted). ``Robot.ee_link`` is that
body's name, joints keep their MJCF names.

Every number must be in its physical range (:mod:`refmodel.validation`; angles in the
file's unit, joint ranges included: an unlimited joint is ``limited="false"``). Bodies
nest as deep as the chain is long, so the reader walks the tree without recursion and in
linear time (a 10,000-joint chain: reports/bench/loading.py).

Out of scope, each refused as :class:`refmodel.errors.RobotFileError` ``FILE: FIELD:
problem``: ``<include>``; free and ball joints, several joints in one body, joints off the
chain; masses from geoms (``inertiafromgeom="true"``, or a body with geoms but no
``<inertial>`` under the default "auto": MuJoCo would compute its mass from the geoms);
``<equality>`` and ``<tendon>`` elements; joint springs (``stiffness``, ``springdamper``);
``gravcomp``; ``boundmass``, ``boundinertia``, ``settotalmass`` (they alter inertias);
``coordinate="global"``; ``replicate``, ``attach``, ``composite``, ``flexcomp``; unnamed
joints on the chain and an unnamed end-effector body (the engines' importers find them by
name). A body with neither ``<inertial>`` nor geoms is massless (noted), and so is every
body without ``<inertial>`` under ``inertiafromgeom="false"``. Actuators, sensors, geoms,
sites, contacts, assets and keyframes do not enter the reference and are ignored.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from refmodel.axis_angle import axis_angle_to_matrix
from refmodel.errors import PhysicallyInvalidRobot, RobotFileError
from refmodel.file_reading import brief
from refmodel.inertia import combine
from refmodel.robot import Inertial, Joint, Link, Robot, Rotor
from refmodel.rotations import Rx, Ry, Rz
from refmodel.transforms import homogeneous, joint_motion, rot4, trans
from refmodel.urdf import axis_rotation, unit_vector
from refmodel.validation import (
    INERTIA_MAX,
    check_friction,
    check_inertia_components,
    check_inertial,
    check_limit_value,
    check_magnitude,
    check_mass,
    check_nonnegative,
)
from refmodel.xml_files import local_name, parse_number, read_root

_ORIENTATIONS = ("quat", "axisangle", "xyaxes", "zaxis", "euler")
_UNSUPPORTED_TAGS = {
    "include": "<include> is not supported (write the included file into this one)",
    "replicate": "<replicate> is not supported (serial chains written out body by body)",
    "attach": "<attach> is not supported (write the attached model into this file)",
    "composite": "<composite> is not supported (serial chains only)",
    "flexcomp": "<flexcomp> is not supported (rigid serial chains only)",
}
_JOINT_KINDS = {"hinge": "revolute", "slide": "prismatic"}
#: ``<flag NAME="disable">`` that change what the reference computes, and what they zero.
_FLAGS = {"gravity": "gravity", "damper": "damping (viscous friction)",
          "frictionloss": "frictionloss (Coulomb friction)", "constraint": "frictionloss (Coulomb friction)",
          "spring": "joint springs"}


@dataclass(frozen=True)
class _Compiler:
    degree: bool
    eulerseq: str
    autolimits: bool
    inertiafromgeom: str


@dataclass
class _MJoint:
    name: str
    kind: str  # "revolute" | "prismatic"
    pos: np.ndarray
    axis: np.ndarray  # unit
    axis_norm: float
    ref: float  # rad or m
    limits: tuple[float, float] | None
    armature: float
    damping: float
    frictionloss: float


@dataclass
class _MBody:
    name: str
    label: str  # name, or "#k" (document order) for an unnamed body
    T: np.ndarray  # pose in the parent body frame
    joint: _MJoint | None
    inertial: Inertial | None  # in the body frame
    geoms: int
    parent: _MBody | None
    children: list[_MBody] = field(default_factory=list)
    joint_below: bool = False  # this body or a descendant has a joint (set by :func:`_mark_joints_below`)


class _Reader:
    """Reads one file; every error names ``self.file`` and the field."""

    def __init__(self, file: str, root: ET.Element) -> None:
        self.file = file
        self.root = root
        self.compiler = self._compiler()
        self.flags = self._flags()
        self.defaults = self._defaults()
        self.n_bodies = 0
        self.notes: list[str] = []

    def error(self, field: str, problem: str) -> RobotFileError:
        return RobotFileError(self.file, field, problem)

    # -- numbers -------------------------------------------------------------------

    def number(self, text: str, field: str) -> float:
        try:
            return parse_number(text)
        except ValueError as e:
            raise self.error(field, str(e)) from None

    def numbers(self, text: str, field: str, n: int) -> np.ndarray:
        parts = text.split()
        if len(parts) != n:
            raise self.error(field, f"expected {n} numbers, got '{brief(text.strip())}'")
        return np.array([self.number(p, field) for p in parts])

    def angle(self, x: float) -> float:
        """An angle of the file in rad (``compiler angle``)."""
        return x * (np.pi / 180.0) if self.compiler.degree else x

    def angle_unit(self) -> tuple[str, float]:
        """The unit of the file's angles and its size in rad^-1 (for range messages)."""
        return ("deg", 180.0 / np.pi) if self.compiler.degree else ("rad", 1.0)

    def check_angles(self, field: str, values: object) -> None:
        """Angles of the file (its unit) within the physical range of an angle."""
        unit, scale = self.angle_unit()
        check_magnitude(self.file, field, values, "angle", unit=unit, scale=scale)

    # -- file-level settings -------------------------------------------------------

    def _sections(self, tag: str) -> list[ET.Element]:
        return [c for c in self.root if local_name(c.tag) == tag]

    def _compiler(self) -> _Compiler:
        attrs: dict[str, str] = {}
        for el in self._sections("compiler"):
            attrs.update(el.attrib)
        angle = attrs.get("angle", "degree")
        if angle not in ("degree", "radian"):
            raise self.error("compiler.angle", f"expected 'degree' or 'radian', got '{angle}'")
        seq = attrs.get("eulerseq", "xyz")
        if len(seq) != 3 or any(ch not in "xyzXYZ" for ch in seq):
            raise self.error("compiler.eulerseq", f"expected three of x, y, z, X, Y, Z, got '{seq}'")
        autolimits = attrs.get("autolimits", "true")
        if autolimits not in ("true", "false"):
            raise self.error("compiler.autolimits", f"expected 'true' or 'false', got '{autolimits}'")
        fromgeom = attrs.get("inertiafromgeom", "auto")
        if fromgeom not in ("auto", "true", "false"):
            raise self.error("compiler.inertiafromgeom", f"expected 'auto', 'true' or 'false', got '{fromgeom}'")
        if fromgeom == "true":
            raise self.error("compiler.inertiafromgeom", "masses from geoms are out of scope: give every body an "
                                                         "<inertial> and set inertiafromgeom=\"false\" or \"auto\"")
        if attrs.get("coordinate", "local") != "local":
            raise self.error("compiler.coordinate", "only local coordinates are supported")
        for key in ("boundmass", "boundinertia"):
            if key in attrs and self.number(attrs[key], f"compiler.{key}") > 0:
                raise self.error(f"compiler.{key}", f"{key} > 0 alters small masses or inertias: not supported")
        if "settotalmass" in attrs and self.number(attrs["settotalmass"], "compiler.settotalmass") > 0:
            raise self.error("compiler.settotalmass", "rescaling the masses is not supported")
        return _Compiler(angle == "degree", seq, autolimits == "true", fromgeom)

    def _flags(self) -> set[str]:
        """The ``<option><flag>`` settings that disable something the reference models."""
        off = set()
        for opt in self._sections("option"):
            for flag in (c for c in opt if local_name(c.tag) == "flag"):
                off |= {k for k, v in flag.attrib.items() if k in _FLAGS and v == "disable"}
        return off

    def gravity(self) -> np.ndarray:
        g = np.array([0.0, 0.0, -9.81])
        for opt in self._sections("option"):
            if "gravity" in opt.attrib:
                g = self.numbers(opt.attrib["gravity"], "option.gravity", 3)
        for flag in sorted(self.flags):
            self.notes.append(f"<flag {flag}=\"disable\">: {_FLAGS[flag]} set to 0")
        if "gravity" in self.flags:
            g = np.zeros(3)
        check_magnitude(self.file, "option.gravity", g, "gravity")
        return g

    def _defaults(self) -> dict[str, tuple[str | None, dict[str, str]]]:
        """Default classes: name -> (parent class, the attributes of its ``<joint>``)."""
        out: dict[str, tuple[str | None, dict[str, str]]] = {}
        # preorder without recursion (nested defaults may be deep): (element, parent class)
        stack: list[tuple[ET.Element, str | None]] = [(el, None) for el in reversed(self._sections("default"))]
        while stack:
            el, parent = stack.pop()
            name = el.get("class", "main" if parent is None else None)
            if name is None:
                raise self.error("default", "nested <default> without a class attribute")
            if name in out:
                raise self.error(f"default[{name}]", "default class defined twice")
            joint: dict[str, str] = {}
            for c in el:
                tag = local_name(c.tag)
                if tag == "joint":
                    joint.update(c.attrib)
            out[name] = (parent, joint)
            stack.extend((c, name) for c in reversed(el) if local_name(c.tag) == "default")
        return out

    def joint_attr(self, el: ET.Element, cls: str, key: str) -> str | None:
        """Attribute ``key`` of a joint: its own, else from its class and the classes above."""
        if key in el.attrib:
            return el.attrib[key]
        c: str | None = cls
        while c is not None:
            if c not in self.defaults:
                if c == "main":
                    return None
                raise self.error(f"default[{c}]", "no such default class")
            parent, attrs = self.defaults[c]
            if key in attrs:
                return attrs[key]
            c = parent
        return None

    def check_sections(self) -> None:
        """Refuse the elements out of scope (module docstring); note the ignored actuators."""
        for el in self.root.iter():
            tag = local_name(el.tag)
            if tag in _UNSUPPORTED_TAGS:
                where = f"{tag}[{el.get('file') or el.get('name') or '#'}]"
                raise self.error(where, _UNSUPPORTED_TAGS[tag])
        for tag in ("equality", "tendon"):
            for section in self._sections(tag):
                items = list(section)
                if items:
                    first = items[0]
                    raise self.error(f"{tag}.{local_name(first.tag)}[{first.get('name', '#')}]",
                                     f"{tag} constraints are not supported (serial chains without couplings only)")
        actuators = [c for s in self._sections("actuator") for c in s]
        if actuators:
            self.notes.append(f"{len(actuators)} actuators ignored (the reference has no actuation)")

    # -- orientation and poses -----------------------------------------------------

    def rotation(self, el: ET.Element, field: str, allowed: tuple[str, ...] = _ORIENTATIONS) -> np.ndarray:
        """Rotation (3, 3) of an element's orientation attribute (identity if none)."""
        given = [k for k in allowed if k in el.attrib]
        if len(given) > 1:
            raise self.error(f"{field}.{given[1]}", f"several orientations given ({', '.join(given)})")
        if not given:
            return np.eye(3)
        key = given[0]
        f = f"{field}.{key}"
        text = el.attrib[key]
        if key == "quat":
            Q = self.numbers(text, f, 4)
            Q, n = unit_vector(Q)
            if not n > 1e-14:
                raise self.error(f, "zero quaternion")
            h, x, y, z = Q
            return np.array([
                [1 - 2 * (y * y + z * z), 2 * (x * y - h * z), 2 * (x * z + h * y)],
                [2 * (x * y + h * z), 1 - 2 * (x * x + z * z), 2 * (y * z - h * x)],
                [2 * (x * z - h * y), 2 * (y * z + h * x), 1 - 2 * (x * x + y * y)],
            ])
        if key == "axisangle":
            v = self.numbers(text, f, 4)
            a, n = unit_vector(v[:3])
            if not n > 1e-14:
                raise self.error(f, "zero rotation axis")
            self.check_angles(f, v[3])
            return np.asarray(axis_angle_to_matrix(self.angle(float(v[3])), a))
        if key == "zaxis":
            a, n = unit_vector(self.numbers(text, f, 3))
            if not n > 1e-14:
                raise self.error(f, "zero z axis")
            return axis_rotation(a)
        if key == "xyaxes":
            v = self.numbers(text, f, 6)
            x, nx = unit_vector(v[:3])
            if not nx > 1e-14:
                raise self.error(f, "zero x axis")
            y, _ = unit_vector(v[3:])
            y = y - (y @ x) * x
            ny = float(np.linalg.norm(y))
            if not ny > 1e-14:
                raise self.error(f, "y axis parallel to the x axis")
            y = y / ny
            return np.stack([x, y, np.cross(x, y)], axis=1)
        angles = self.numbers(text, f, 3)
        self.check_angles(f, angles)
        R = np.eye(3)
        for axis, a in zip(self.compiler.eulerseq, angles):
            Ra = {"x": Rx, "y": Ry, "z": Rz}[axis.lower()](self.angle(float(a)))
            R = R @ Ra if axis.islower() else Ra @ R
        return R

    def pose(self, el: ET.Element, field: str) -> np.ndarray:
        """``pos`` and orientation of a body or frame as a (4, 4) transform."""
        p = self.numbers(el.get("pos", "0 0 0"), f"{field}.pos", 3)
        check_magnitude(self.file, f"{field}.pos", p, "length")
        return homogeneous(self.rotation(el, field), p)

    # -- elements ------------------------------------------------------------------

    def inertial(self, el: ET.Element, field: str) -> Inertial:
        f = f"{field}.inertial"
        if "pos" not in el.attrib:
            raise self.error(f"{f}.pos", "missing attribute 'pos' on <inertial>")
        if "mass" not in el.attrib:
            raise self.error(f"{f}.mass", "missing attribute 'mass' on <inertial>")
        com = self.numbers(el.attrib["pos"], f"{f}.pos", 3)
        check_magnitude(self.file, f"{f}.pos", com, "length")
        mass = self.number(el.attrib["mass"], f"{f}.mass")
        if "fullinertia" in el.attrib:
            if "diaginertia" in el.attrib:
                raise self.error(f"{f}.fullinertia", "both diaginertia and fullinertia given")
            if any(k in el.attrib for k in _ORIENTATIONS):
                raise self.error(f"{f}.fullinertia", "an orientation cannot be given with fullinertia")
            full = self.numbers(el.attrib["fullinertia"], f"{f}.fullinertia", 6)
            check_inertia_components(self.file, f"{f}.fullinertia", full)
            xx, yy, zz, xy, xz, yz = full
            I = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
        elif "diaginertia" in el.attrib:
            d = self.numbers(el.attrib["diaginertia"], f"{f}.diaginertia", 3)
            check_inertia_components(self.file, f"{f}.diaginertia", d)
            R = self.rotation(el, f)
            I = R @ np.diag(d) @ R.T
            I = 0.5 * (I + I.T)
        else:
            raise self.error(f"{f}.diaginertia", "missing diaginertia or fullinertia on <inertial>")
        if mass < 0:
            raise PhysicallyInvalidRobot(self.file, f"{f}.mass", f"mass must be >= 0, got {mass}")
        check_mass(self.file, f"{f}.mass", mass, "a body mass")
        return Inertial(mass, com, I)

    def joint(self, el: ET.Element, cls: str, field: str) -> _MJoint:
        name = el.get("name", "")
        f = f"{field}.joint[{name or '#'}]"
        if cls not in self.defaults and cls != "main":
            raise self.error(f"default[{cls}]", "no such default class")

        def get(key: str, default: str) -> str:
            value = self.joint_attr(el, cls, key)
            return default if value is None else value

        jtype = get("type", "hinge")
        if jtype not in _JOINT_KINDS:
            raise self.error(f"{f}.type", f"{jtype} joints are not supported (hinge and slide joints only)")
        kind = _JOINT_KINDS[jtype]
        pos = self.numbers(get("pos", "0 0 0"), f"{f}.pos", 3)
        check_magnitude(self.file, f"{f}.pos", pos, "length")
        raw_axis = self.numbers(get("axis", "0 0 1"), f"{f}.axis", 3)
        axis, norm = unit_vector(raw_axis)
        if not norm > 1e-14:
            raise self.error(f"{f}.axis", f"zero axis {raw_axis.tolist()}")
        unit, scale = self.angle_unit() if kind == "revolute" else ("m", 1.0)

        def value(key: str, angular: bool = False) -> float:
            x = self.number(get(key, "0"), f"{f}.{key}")
            if angular:
                check_magnitude(self.file, f"{f}.{key}", x, "length" if kind == "prismatic" else "angle",
                                unit=unit, scale=scale)
            return self.angle(x) if angular and kind == "revolute" else x

        if value("stiffness") != 0 and "spring" not in self.flags:
            raise self.error(f"{f}.stiffness", "joint springs are not supported")
        spring = self.numbers(get("springdamper", "0 0"), f"{f}.springdamper", 2)
        if spring.any():
            raise self.error(f"{f}.springdamper", "joint springs are not supported")
        limited = get("limited", "auto")
        if limited not in ("true", "false", "auto"):
            raise self.error(f"{f}.limited", f"expected 'true', 'false' or 'auto', got '{limited}'")
        has_range = self.joint_attr(el, cls, "range") is not None
        if limited == "auto" and has_range and not self.compiler.autolimits:
            raise self.error(f"{f}.limited", "a range without limited under autolimits=\"false\" (MuJoCo refuses "
                                             "it): set limited=\"true\" or \"false\"")
        lo, hi = self.numbers(get("range", "0 0"), f"{f}.range", 2)
        if limited != "false":
            for x in (lo, hi):
                check_limit_value(self.file, f"{f}.range", kind, x, unit=unit, scale=scale)
        if kind == "revolute":
            lo, hi = self.angle(lo), self.angle(hi)
        limits = None
        if limited == "true" and not lo < hi:
            raise self.error(f"{f}.range", f"limited joint needs lower < upper, got {lo} and {hi}")
        if limited == "true" or (limited == "auto" and has_range and lo < hi):  # MuJoCo: auto needs lo < hi
            limits = (float(lo), float(hi))
        coeffs = {}
        for key in ("armature", "damping", "frictionloss"):
            coeffs[key] = value(key)
            if coeffs[key] < 0:
                raise self.error(f"{f}.{key}", f"must be >= 0, got {coeffs[key]}")
        check_nonnegative(self.file, f"{f}.armature", coeffs["armature"], "an armature", "kg m^2", INERTIA_MAX)
        check_friction(self.file, f"{f}.damping", coeffs["damping"])
        check_friction(self.file, f"{f}.frictionloss", coeffs["frictionloss"], coulomb=True)
        if "damper" in self.flags:
            coeffs["damping"] = 0.0
        if self.flags & {"frictionloss", "constraint"}:
            coeffs["frictionloss"] = 0.0
        return _MJoint(name, kind, pos, axis, norm, value("ref", angular=True), limits,
                       coeffs["armature"], coeffs["damping"], coeffs["frictionloss"])

    def body(self, el: ET.Element, parent: _MBody, T_prefix: np.ndarray,
             cls: str) -> tuple[_MBody, list[tuple[ET.Element, str, np.ndarray]]]:
        """The body of ``el`` (not yet among ``parent``'s children) and its child bodies to
        read: (element, default class, pose prefix from its ``<frame>`` elements)."""
        self.n_bodies += 1
        name = el.get("name", "")
        label = name or f"#{self.n_bodies}"
        f = f"body[{label}]"
        cls = el.get("childclass", cls)
        if el.get("gravcomp") is not None and self.number(el.attrib["gravcomp"], f"{f}.gravcomp") != 0:
            raise self.error(f"{f}.gravcomp", "gravity compensation is not supported")
        contents = self.contents(el, f)
        joints = [(c, k) for c, k, _ in contents if local_name(c.tag) in ("joint", "freejoint")]
        if len(joints) > 1:
            names = ", ".join(c.get("name", "#") for c, _ in joints)
            raise self.error(f"{f}.joint", f"several joints in one body ({names}): one hinge or slide per body only")
        joint = None
        if joints:
            jel, jcls = joints[0]
            if local_name(jel.tag) == "freejoint":
                raise self.error(f"{f}.freejoint", "free joints are not supported (fixed-base serial chains only)")
            joint = self.joint(jel, jel.get("class", jcls or cls), f)
        inertials = [c for c in el if local_name(c.tag) == "inertial"]
        if len(inertials) > 1:
            raise self.error(f"{f}.inertial", "several <inertial> elements")
        geoms = sum(1 for c, _, _ in contents if local_name(c.tag) == "geom")
        inertial = self.inertial(inertials[0], f) if inertials else None
        if inertial is None and geoms and self.compiler.inertiafromgeom == "auto":
            raise self.error(f"{f}.inertial", "no <inertial>: MuJoCo would compute the mass from the geoms "
                                              "(inertiafromgeom), which is out of scope; give an <inertial> or "
                                              "set <compiler inertiafromgeom=\"false\"/> (massless)")
        body = _MBody(name, label, T_prefix @ self.pose(el, f), joint, inertial, geoms, parent)
        return body, [(c, k or cls, T) for c, k, T in contents if local_name(c.tag) == "body"]

    def contents(self, el: ET.Element, field: str) -> list[tuple[ET.Element, str | None, np.ndarray]]:
        """The children of a body (or the world), with ``<frame>`` elements flattened (in
        document order, without recursion): each child with the class its frame gives (None:
        the body's) and the frame's pose."""
        out: list[tuple[ET.Element, str | None, np.ndarray]] = []
        # open frames: (their remaining children, field, pose, class); the body itself at the bottom
        stack: list[tuple[Iterator[ET.Element], str, np.ndarray, str | None]] = [(iter(el), field, np.eye(4), None)]
        while stack:
            children, f, T, cls = stack[-1]
            c = next(children, None)
            if c is None:
                stack.pop()
                continue
            tag = local_name(c.tag)
            if tag == "frame":
                cf = f"{f}.frame[{c.get('name', '#')}]"
                stack.append((iter(c), cf, T @ self.pose(c, cf), c.get("childclass", cls)))
            elif len(stack) > 1 and tag in ("joint", "freejoint", "inertial"):
                raise self.error(f"{f}.{tag}", "joints and inertials inside <frame> are not supported")
            else:
                out.append((c, cls, T))
        return out

    def world(self) -> _MBody:
        """The body tree, read in document order (preorder) without recursion."""
        world = _MBody("world", "world", np.eye(4), None, None, 0, None)
        todo: list[tuple[ET.Element, _MBody, np.ndarray, str]] = []
        for wb in self._sections("worldbody"):
            for c, k, T in self.contents(wb, "worldbody"):
                tag = local_name(c.tag)
                if tag in ("joint", "freejoint", "inertial"):
                    raise self.error(f"worldbody.{tag}", f"<{tag}> directly in <worldbody>")
                if tag == "body":
                    todo.append((c, world, T, k or "main"))
        stack = todo[::-1]
        while stack:
            el, parent, T, cls = stack.pop()
            body, kids = self.body(el, parent, T, cls)
            parent.children.append(body)
            stack.extend((c, body, Tc, kc) for c, kc, Tc in reversed(kids))
        return world


def _all_bodies(b: _MBody) -> list[_MBody]:
    """``b`` and its descendants, preorder (document order), without recursion."""
    out, stack = [], [b]
    while stack:
        x = stack.pop()
        out.append(x)
        stack.extend(reversed(x.children))
    return out


def _mark_joints_below(preorder: list[_MBody]) -> None:
    """Set ``joint_below`` of every body (given in preorder): children before parents."""
    for b in reversed(preorder):
        b.joint_below = b.joint is not None or any(c.joint_below for c in b.children)


def _default_ee(r: _Reader, world: _MBody) -> _MBody:
    """The end-effector body by the rule of the module docstring."""
    b = world
    while True:
        branches = [c for c in b.children if c.joint_below]
        if len(branches) > 1:
            names = ", ".join(c.label for c in branches)
            raise r.error(f"body[{b.label}]", f"the tree branches into several subtrees with joints (bodies {names}): "
                                              "serial chains only")
        if branches or len(b.children) == 1:
            b = (branches or b.children)[0]
            continue
        if b.children:
            names = ", ".join(c.label for c in b.children)
            r.notes.append(f"the chain branches at body '{b.label}' into bodies without joints ({names}): "
                           f"end-effector set to '{b.label}'; choose another with --ee-link NAME")
        return b


def load_mjcf(path: str | Path, *, ee_body: str | None = None, allow_massless: bool = True) -> Robot:
    """Read an MJCF file (serial chain of hinge/slide joints) into a :class:`refmodel.robot.Robot`.

    ``ee_body`` names the end-effector body (the chain is the path world -> it); without
    it the rule of the module docstring applies. ``allow_massless`` accepts moving bodies
    of zero mass. See the module docstring for the mapping and what is out of scope.

    Raises :class:`refmodel.errors.RobotFileError` (``FILE: FIELD: problem``) for a
    malformed or unsupported file, :class:`refmodel.errors.PhysicallyInvalidRobot` for
    inertial data no rigid body can have.
    """
    file = str(path)
    root = read_root(file, Path(path), "mujoco")
    r = _Reader(file, root)
    r.check_sections()
    gravity = r.gravity()
    world = r.world()
    preorder = _all_bodies(world)
    _mark_joints_below(preorder)
    bodies = preorder[1:]
    _check_unique_names(r, bodies)
    ee = _end_effector(r, world, bodies, ee_body)
    chain = _chain_bodies(r, world, bodies, ee)
    anchor, T_A = _rigid_groups(preorder)
    joints, links, L_prev = _chain(r, bodies, chain, anchor, T_A, allow_massless)
    _note_summary(r, bodies, anchor, links, chain, ee)
    return Robot(
        name=root.get("model") or Path(path).stem,
        joints=tuple(joints),
        links=tuple(links),
        gravity=gravity,
        ee=L_prev @ T_A[id(ee)],
        source=file,
        convention="urdf",
        notes=tuple(r.notes),
        ee_link=ee.name,
    )


def _check_unique_names(r: _Reader, bodies: list[_MBody]) -> None:
    """Raise :class:`RobotFileError` for a body name defined twice."""
    seen: set[str] = set()
    for b in bodies:
        if b.name and b.name in seen:
            raise r.error(f"body[{b.name}]", "body name defined twice")
        seen.add(b.name)


def _end_effector(r: _Reader, world: _MBody, bodies: list[_MBody], ee_body: str | None) -> _MBody:
    """The end-effector body: the one named ``ee_body``, else by the rule of the module
    docstring; it must have a name."""
    if ee_body is None:
        ee = _default_ee(r, world)
    else:
        found = [b for b in bodies if b.name == ee_body]
        if not found:
            raise r.error("ee_body", f"no body named '{ee_body}' in the file")
        ee = found[0]
    if not ee.name:
        raise r.error(f"body[{ee.label}]", "the end-effector body has no name (name it, or choose another with "
                                            "--ee-link NAME)")
    return ee


def _chain_bodies(r: _Reader, world: _MBody, bodies: list[_MBody], ee: _MBody) -> list[_MBody]:
    """The bodies with a (named) joint on the path world -> ``ee``, in order; raises if there
    is none, for a joint off that path (serial chains only) and for an unnamed chain joint."""
    path_bodies: list[_MBody] = []
    up: _MBody | None = ee
    while up is not None and up is not world:
        path_bodies.append(up)
        up = up.parent
    path_bodies.reverse()
    chain = [b for b in path_bodies if b.joint is not None]
    if not chain:
        raise r.error("worldbody", f"no joint between the world and the end-effector body '{ee.label}'")
    on_path = {id(b) for b in path_bodies}
    for b in bodies:
        if b.joint is not None and id(b) not in on_path:
            raise r.error(f"body[{b.label}].joint[{b.joint.name or '#'}]",
                          f"joint off the chain world -> '{ee.label}' (serial chains only; remove it, or choose "
                          "another end-effector with --ee-link NAME)")
    for b in chain:
        assert b.joint is not None
        if not b.joint.name:
            raise r.error(f"body[{b.label}].joint", "unnamed joint on the chain (name it: engines find joints by name)")
    return chain


def _note_summary(r: _Reader, bodies: list[_MBody], anchor: dict[int, _MBody | None], links: list[Link],
                  chain: list[_MBody], ee: _MBody) -> None:
    """Append the reading's summary notes: bodies fixed to the world (ignored), moving bodies
    without ``<inertial>``, armature read as rotors, the end-effector body."""
    world_fixed = [b for b in bodies if anchor[id(b)] is None]
    if world_fixed:
        mass = sum(b.inertial.mass for b in world_fixed if b.inertial is not None)
        labels = ", ".join(b.label for b in world_fixed)
        r.notes.append(f"ignored (fixed to the world): bodies {labels} ({mass:.6g} kg)")
    missing = [lk.name for lk in links if not lk.has_inertial]
    if missing:
        r.notes.append(f"moving bodies without <inertial> (mass 0): {', '.join(missing)}")
    armature = [b.joint.name for b in chain if b.joint is not None and b.joint.armature]
    if armature:
        r.notes.append(f"armature of joints {', '.join(armature)} read as rotors of gear ratio 1 "
                       "(exact in the armature rotor model; the full model would add coupling terms)")
    r.notes.append(f"end-effector body: '{ee.name}'")


def _rigid_groups(preorder: list[_MBody]) -> tuple[dict[int, _MBody | None], dict[int, np.ndarray]]:
    """For every body (by id; ``preorder``: the world and its descendants): the body with a
    joint at or above it (None: the world) and the body's pose in that body's MJCF frame
    (world frame for None)."""
    world = preorder[0]
    anchor: dict[int, _MBody | None] = {id(world): None}
    T_A: dict[int, np.ndarray] = {id(world): np.eye(4)}
    for b in preorder[1:]:
        assert b.parent is not None
        if b.joint is not None:
            anchor[id(b)], T_A[id(b)] = b, np.eye(4)
        else:
            anchor[id(b)], T_A[id(b)] = anchor[id(b.parent)], T_A[id(b.parent)] @ b.T
    return anchor, T_A


def _chain(r: _Reader, bodies: list[_MBody], chain: list[_MBody], anchor: dict[int, _MBody | None],
           T_A: dict[int, np.ndarray], allow_massless: bool) -> tuple[list[Joint], list[Link], np.ndarray]:
    """Joints and links of the chain (module docstring; ``anchor``, ``T_A`` from
    :func:`_rigid_groups`); also the last link frame L_n."""
    group: dict[int, list[_MBody]] = {}  # id of a body with a joint -> the bodies it moves, preorder
    for m in bodies:
        a = anchor[id(m)]
        if a is not None:
            group.setdefault(id(a), []).append(m)
    joints, links = [], []
    L_prev = np.eye(4)
    for b in chain:
        j = b.joint
        assert j is not None and b.parent is not None
        R_a = rot4(axis_rotation(j.axis))
        placement = (L_prev @ T_A[id(b.parent)] @ b.T @ trans(j.pos) @ R_a
                     @ joint_motion(j.kind, -j.ref))
        L = rot4(axis_rotation(j.axis).T) @ trans(-j.pos)
        members = group[id(b)]
        inertial = combine((m.inertial or Inertial.zero(), T_A[id(m)]) for m in members)
        where = f"body[{b.label}].inertial"
        try:
            check_inertial(r.file, where, inertial, allow_massless=allow_massless,
                           massless_hint="load_mjcf(..., allow_massless=True) accepts massless bodies")
        except PhysicallyInvalidRobot as e:
            if len(members) == 1:
                raise
            extra = [m.label for m in members[1:]]
            raise PhysicallyInvalidRobot(e.file, e.field, f"{e.problem} (merged with bodies {extra})") from None
        massive = [m.label for m in members[1:] if m.inertial is not None and m.inertial.mass > 0]
        if massive:
            r.notes.append(f"merged into the body of joint '{j.name}': bodies {', '.join(massive)}")
        if abs(j.axis_norm - 1.0) > 1e-9:
            r.notes.append(f"joint '{j.name}': axis normalised (norm was {j.axis_norm:.6g})")
        joints.append(Joint(
            name=j.name,
            kind=j.kind,  # type: ignore[arg-type]
            placement=placement,
            limits=j.limits,
            viscous_friction=j.damping,
            coulomb_friction=j.frictionloss,
            rotor=Rotor(inertia=j.armature, gear_ratio=1.0) if j.armature else None,
        ))
        links.append(Link(name=b.name or b.label, frame=L, inertial=inertial,
                          has_inertial=any(m.inertial is not None for m in members)))
        L_prev = L
    return joints, links, L_prev
