"""Bad robot files (TOML, URDF, MJCF) and non-physical values, refused through the command line.

Each entry of :data:`CORPUS` is one distinct bad input, run by :func:`tests.refusal.assert_refused`
(``robocheck eval FILE --q ...`` or ``robocheck run --robots FILE``) in a fresh interpreter:
exit 2, one line ``robocheck: error: FILE: FIELD: problem`` naming the file and the field,
no traceback, within the time and memory limit, and for ``run`` no report folder written.
The physical ranges are those of :mod:`refmodel.validation` (docs/input-limits.md).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

import pytest
from refusal import BadInput, assert_refused

# ------------------------------------------------------------------------------ TOML files

TOML_HEADER = 'name = "arm"\nconvention = "dh"\ngravity = [0.0, 0.0, -9.81]\n'
TOML_INERTIA = "{ xx = 0.001, yy = 0.02, zz = 0.02, xy = 0.0, xz = 0.0, yz = 0.0 }"
TOML_LINK = {"joint": '"revolute"', "a": "0.5", "alpha": "0.0", "d": "0.0", "theta": "0.0", "mass": "1.0",
             "com": "[-0.25, 0.0, 0.0]", "inertia": TOML_INERTIA}


def toml_link(drop: tuple[str, ...] = (), **over: str) -> str:
    """One ``[[links]]`` table: the good link with keys replaced (``over``) or dropped."""
    keys = {**TOML_LINK, **over}
    return "\n[[links]]\n" + "".join(f"{k} = {v}\n" for k, v in keys.items() if k not in drop)


def arm_toml(top: str = "", drop: tuple[str, ...] = (), **over: str) -> str:
    """A two-link DH file whose first link is changed by ``drop``/``over``; ``top``: extra top-level lines."""
    return TOML_HEADER + top + toml_link(drop, **over) + toml_link()


CHAIN_IDENTITY = "[[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]]"


def chain_toml(placement: str = CHAIN_IDENTITY, drop: tuple[str, ...] = ()) -> str:
    """A one-link chain file (``convention = "chain"``) with the given placement."""
    keys = {"joint": '"revolute"', "placement": placement, "frame": CHAIN_IDENTITY, "mass": "1.0",
            "com": "[0.0, 0.0, 0.1]", "inertia": TOML_INERTIA.replace("0.001", "0.02")}
    body = "".join(f"{k} = {v}\n" for k, v in keys.items() if k not in drop)
    return 'name = "chain"\nconvention = "chain"\n\n[[links]]\n' + body


# ------------------------------------------------------------------------------ URDF files

def ulink(name: str, mass: str = "1", inertia: tuple[str, ...] = ("0.01", "0", "0", "0.01", "0", "0.01"),
          com: str = "0 0 0.1") -> str:
    ixx, ixy, ixz, iyy, iyz, izz = inertia
    return (f'<link name="{name}"><inertial><origin xyz="{com}"/><mass value="{mass}"/>'
            f'<inertia ixx="{ixx}" ixy="{ixy}" ixz="{ixz}" iyy="{iyy}" iyz="{iyz}" izz="{izz}"/></inertial></link>')


def ujoint(name: str, parent: str, child: str, type: str = "revolute", axis: str = "0 0 1",
           xyz: str = "0 0 0.2", rpy: str = "0 0 0", limit: str = 'lower="-1" upper="1"', extra: str = "") -> str:
    lim = f"<limit {limit} effort=\"10\" velocity=\"1\"/>" if limit is not None else ""
    return (f'<joint name="{name}" type="{type}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/>{lim}{extra}</joint>')


def arm_urdf(l1: str | None = None, j1: str | None = None, extra: str = "") -> str:
    """base -> j1 -> l1 -> j2 -> l2, with link l1 and joint j1 replaceable and ``extra`` elements."""
    return ('<?xml version="1.0"?>\n<robot name="arm"><link name="base"/>'
            + (l1 if l1 is not None else ulink("l1")) + ulink("l2")
            + (j1 if j1 is not None else ujoint("j1", "base", "l1")) + ujoint("j2", "l1", "l2", axis="0 1 0")
            + extra + "</robot>\n")


# ------------------------------------------------------------------------------ MJCF files

def arm_mjcf(top: str = "", b1: str = 'pos="0 0 0.1"', j1: str = 'type="hinge" axis="0 0 1"',
             i1: str = 'pos="0 0 0.1" mass="1" diaginertia="0.01 0.01 0.01"', inner: str = "",
             compiler: str = 'angle="radian"') -> str:
    """world -> b1 (joint j1) -> b2 (joint j2); the first body, joint and inertial replaceable."""
    return (f'<mujoco model="arm"><compiler {compiler}/>{top}<worldbody>'
            f'<body name="b1" {b1}><joint name="j1" {j1}/><inertial {i1}/>'
            '<body name="b2" pos="0 0 0.2"><joint name="j2" type="hinge" axis="0 1 0"/>'
            f'<inertial pos="0 0 0.1" mass="1" diaginertia="0.01 0.01 0.01"/>{inner}</body></body>'
            "</worldbody></mujoco>\n")


def deep_mjcf_bodies(depth: int) -> str:
    """``depth`` nested bodies without any joint (no chain to move)."""
    return ('<mujoco model="deep"><worldbody>' + "".join(f'<body name="b{i}">' for i in range(depth))
            + "</body>" * depth + "</worldbody></mujoco>\n")


def deep_mjcf_defaults(depth: int) -> str:
    """``depth`` nested default classes, and a body whose joint names a class that does not exist."""
    defaults = "".join(f'<default class="c{i}">' for i in range(depth)) + "</default>" * depth
    return (f'<mujoco model="deep"><default>{defaults}</default><worldbody><body name="b1">'
            '<joint name="j1" class="nowhere"/><inertial pos="0 0 0" mass="1" diaginertia="0.1 0.1 0.1"/>'
            "</body></worldbody></mujoco>\n")


def deep_mjcf_frames(depth: int) -> str:
    """A joint inside ``depth`` nested frames (joints inside frames are out of scope)."""
    return ('<mujoco model="deep"><worldbody><body name="b1">' + "<frame>" * depth + '<joint name="j1"/>'
            + "</frame>" * depth + "</body></worldbody></mujoco>\n")


# ------------------------------------------------------------------------------ helpers

def q(n: int = 2) -> str:
    return ",".join(["0"] * n)


def eval_case(id: str, file: str, content: str | bytes | None, needles: tuple[str, ...], n: int = 2,
              **kw: object) -> BadInput:
    """``robocheck eval FILE --q 0,..`` on ``content`` written to ``file`` (None: nothing written)."""
    files = {} if content is None else {file: content}
    return BadInput(id, ("eval", file, "--q", q(n)), needles, files=files, **kw)  # type: ignore[arg-type]


def run_case(id: str, file: str, content: str | bytes | None, needles: tuple[str, ...], **kw: object) -> BadInput:
    """``robocheck run --robots FILE --out report``: refused before the report folder exists."""
    files = {} if content is None else {file: content}
    return BadInput(id, ("run", "--robots", file, "--engines", "pinocchio", "--n", "2", "--out", "report"),
                    needles, files=files, watch=("report",), **kw)  # type: ignore[arg-type]


def _mkdir(name: str) -> Callable[[Path], None]:
    def setup(tmp: Path) -> None:
        (tmp / name).mkdir()
    return setup


def _sparse(name: str, size: int) -> Callable[[Path], None]:
    def setup(tmp: Path) -> None:
        with open(tmp / name, "wb") as fh:
            fh.truncate(size)
    return setup


def _fifo(name: str) -> Callable[[Path], None]:
    def setup(tmp: Path) -> None:
        os.mkfifo(tmp / name)
    return setup


def _symlink(name: str, target: str) -> Callable[[Path], None]:
    def setup(tmp: Path) -> None:
        (tmp / name).symlink_to(target)
    return setup


GARBAGE = bytes(range(256)) * 64  # every byte value: binary garbage
LAUGHS = ('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aaaaaaaaaa">'
          + "".join(f'<!ENTITY {chr(98 + i)} "{("&" + chr(97 + i) + ";") * 10}">' for i in range(8))
          + ']><robot name="&i;"><link name="l"/></robot>\n')
RANGE = "is outside the physical range"

CORPUS: list[BadInput] = [
    # --- TOML: structure, encoding, nesting --------------------------------------------------
    eval_case("toml_deep_arrays", "deep.toml", "x = " + "[" * 5000 + "]" * 5000 + "\n",
              ("deep.toml: toml: arrays or inline tables nested too deeply",)),
    eval_case("toml_deep_inline_tables", "deep.toml", "x = " + "{ a = " * 3000 + "1" + " }" * 3000 + "\n",
              ("deep.toml: toml: arrays or inline tables nested too deeply",)),
    eval_case("toml_deep_array_as_com", "arm.toml", arm_toml(com="[" * 2000 + "0.0" + "]" * 2000),
              ("arm.toml: toml: arrays or inline tables nested too deeply",)),
    eval_case("toml_deep_dotted_key", "arm.toml", "a" + ".a" * 20000 + " = 1\n" + arm_toml(),
              ("arm.toml: toml: a dotted key of more than 64 parts",)),
    eval_case("toml_dotted_key_in_inline_table", "arm.toml", arm_toml() + "x = { " + "b." * 40000 + "c = 1 }\n",
              ("arm.toml: toml: a dotted key of more than 64 parts",)),
    eval_case("toml_deep_table_header", "arm.toml", arm_toml() + "[x" + ".x" * 20000 + "]\n",
              ("arm.toml: toml: a dotted key of more than 64 parts",)),
    eval_case("toml_empty", "arm.toml", "", ("arm.toml: toml: empty file",)),
    eval_case("toml_whitespace_only", "arm.toml", "\n\n   \t\n", ("arm.toml: toml: empty file",)),
    eval_case("toml_binary_garbage", "arm.toml", GARBAGE, ("arm.toml: file: not UTF-8 text",)),
    eval_case("toml_utf16", "arm.toml", arm_toml().encode("utf-16"), ("arm.toml: file: not UTF-8 text",)),
    eval_case("toml_latin1", "arm.toml", arm_toml().replace('"arm"', '"caf\u00e9"').encode("latin-1"),
              ("arm.toml: file: not UTF-8 text",)),
    eval_case("toml_nul_byte", "arm.toml", arm_toml().replace('"arm"', '"a\x00rm"'),
              ("arm.toml: toml: not valid TOML", "Illegal character")),
    eval_case("toml_syntax_error", "arm.toml", arm_toml().replace("a = 0.5", "a = "),
              ("arm.toml: toml: not valid TOML",)),
    eval_case("toml_duplicate_key", "arm.toml", arm_toml().replace("a = 0.5", "a = 0.5\na = 0.6", 1),
              ("arm.toml: toml: not valid TOML",)),
    eval_case("toml_unknown_top_key", "arm.toml", arm_toml(top='colour = "red"\n'), ("arm.toml: colour: unknown key",)),
    eval_case("toml_missing_name", "arm.toml", arm_toml().replace('name = "arm"\n', ""),
              ("arm.toml: name: missing required string",)),
    eval_case("toml_unknown_convention", "arm.toml", arm_toml().replace('"dh"', '"screw"'),
              ("arm.toml: convention: unknown convention 'screw'",)),
    eval_case("toml_unknown_joint_type", "arm.toml", arm_toml(joint='"spherical"'),
              ("arm.toml: links[0].joint: unknown joint type 'spherical'",)),
    eval_case("toml_no_links", "arm.toml", TOML_HEADER, ("arm.toml: links: expected at least one [[links]] table",)),
    eval_case("toml_links_not_tables", "arm.toml", TOML_HEADER + "links = [1, 2]\n",
              ("arm.toml: links[0]: expected a table",)),
    eval_case("toml_megabyte_key", "arm.toml", arm_toml(top="k" * 10**6 + " = 1\n"),
              ("arm.toml: kkkk", "... (1000000 characters): unknown key")),
    eval_case("toml_unknown_link_key", "arm.toml", arm_toml(lenght="1.0"), ("arm.toml: links[0].lenght: unknown key",)),
    eval_case("toml_string_for_number", "arm.toml", arm_toml(a='"0.5"'), ("arm.toml: links[0].a: expected a number",)),
    eval_case("toml_bool_for_mass", "arm.toml", arm_toml(mass="true"), ("arm.toml: links[0].mass: expected a number",)),
    eval_case("toml_com_wrong_length", "arm.toml", arm_toml(com="[0.0, 0.0]"),
              ("arm.toml: links[0].com: expected a list of 3 numbers",)),
    eval_case("toml_missing_inertia", "arm.toml", arm_toml(drop=("inertia",)),
              ("arm.toml: links[0].inertia: missing required table",)),
    eval_case("toml_kinematics_only_not_bool", "arm.toml", arm_toml(top='kinematics_only = "yes"\n'),
              ("arm.toml: kinematics_only: expected true or false",)),
    eval_case("toml_tool_unknown_key", "arm.toml", arm_toml(top="tool = { xyz = [0, 0, 0], rot = 1 }\n"),
              ("arm.toml: tool.rot: unknown key",)),
    # --- TOML: numbers and physical ranges -----------------------------------------------------
    eval_case("toml_nan_mass", "arm.toml", arm_toml(mass="nan"), ("arm.toml: links[0].mass: non-finite value nan",)),
    eval_case("toml_inf_length", "arm.toml", arm_toml(a="inf"), ("arm.toml: links[0].a: non-finite value inf",)),
    eval_case("toml_integer_too_large", "arm.toml", arm_toml(d="1" + "0" * 400),
              ("arm.toml: links[0].d: integer too large for a float",)),
    eval_case("toml_length_1e300", "arm.toml", arm_toml(a="1e300"),
              (f"arm.toml: links[0].a: 1e+300 m {RANGE} of a length (|x| <= 1000 m)",)),
    eval_case("toml_com_1e300", "arm.toml", arm_toml(com="[1e300, 0.0, 0.0]"),
              (f"arm.toml: links[0].com: 1e+300 m {RANGE} of a length",)),
    eval_case("toml_angle_1e300", "arm.toml", arm_toml(alpha="-1e300"),
              (f"arm.toml: links[0].alpha: -1e+300 rad {RANGE} of an angle (|x| <= 1000 rad)",)),
    eval_case("toml_base_xyz_1e300", "arm.toml", arm_toml(top="base = { xyz = [0.0, 1e300, 0.0] }\n"),
              (f"arm.toml: base.xyz: 1e+300 m {RANGE} of a length",)),
    eval_case("toml_mass_zero", "arm.toml",
              arm_toml(mass="0.0", inertia="{ xx = 0.0, yy = 0.0, zz = 0.0, xy = 0.0, xz = 0.0, yz = 0.0 }"),
              ("arm.toml: links[0].mass: mass must be > 0 on a moving link", "set kinematics_only = true in the file")),
    eval_case("toml_mass_subnormal", "arm.toml", arm_toml(mass="5e-324"),
              (f"arm.toml: links[0].mass: 5e-324 kg {RANGE} of a link mass (1e-09 kg to 1e+06 kg)",)),
    eval_case("toml_mass_subnormal_kinematics_only", "arm.toml",
              arm_toml(top="kinematics_only = true\n", drop=("com", "inertia"), mass="5e-324"),
              (f"arm.toml: links[0].mass: 5e-324 kg {RANGE} of a link mass", "0 for a massless link")),
    eval_case("toml_mass_negative", "arm.toml", arm_toml(mass="-1.0"),
              ("arm.toml: links[0].mass: mass must be > 0 on a moving link, got -1.0",)),
    eval_case("toml_mass_1e30", "arm.toml", arm_toml(mass="1e30"),
              (f"arm.toml: links[0].mass: 1e+30 kg {RANGE} of a link mass",)),
    eval_case("toml_inertia_not_positive_definite", "arm.toml",
              arm_toml(inertia="{ xx = 0.01, yy = 0.02, zz = -0.02, xy = 0.0, xz = 0.0, yz = 0.0 }"),
              ("arm.toml: links[0].inertia: tensor is not positive definite",)),
    eval_case("toml_inertia_triangle", "arm.toml",
              arm_toml(inertia="{ xx = 0.01, yy = 0.01, zz = 0.05, xy = 0.0, xz = 0.0, yz = 0.0 }"),
              ("arm.toml: links[0].inertia: principal moments", "break the triangle inequality")),
    eval_case("toml_inertia_component_1e300", "arm.toml",
              arm_toml(inertia="{ xx = 1e300, yy = 1e300, zz = 1e300, xy = 0.0, xz = 0.0, yz = 0.0 }"),
              (f"arm.toml: links[0].inertia: 1e+300 kg m^2 {RANGE} of an inertia component",)),
    eval_case("toml_inertia_large_for_mass", "arm.toml",
              arm_toml(inertia="{ xx = 1e9, yy = 1e9, zz = 1e9, xy = 0.0, xz = 0.0, yz = 0.0 }"),
              ("arm.toml: links[0].inertia: largest principal moment 1000000000.0 kg m^2", "radius of gyration")),
    eval_case("toml_inertia_tiny_for_mass", "arm.toml",
              arm_toml(inertia="{ xx = 1e-30, yy = 1e-30, zz = 1e-30, xy = 0.0, xz = 0.0, yz = 0.0 }"),
              ("arm.toml: links[0].inertia: largest principal moment 1e-30 kg m^2", "physical range for a 1.0 kg")),
    eval_case("toml_inertia_not_symmetric_table", "arm.toml",
              arm_toml(inertia="{ xx = 0.01, yy = 0.02, zz = 0.02, xy = 0.0, xz = 0.0, yz = 0.0, zx = 1.0 }"),
              ("arm.toml: links[0].inertia.zx: unknown key",)),
    eval_case("toml_gear_ratio_zero", "arm.toml", arm_toml(rotor="{ inertia = 1e-4, gear_ratio = 0.0 }"),
              (f"arm.toml: links[0].rotor.gear_ratio: 0.0 {RANGE} of a gear ratio",)),
    eval_case("toml_gear_ratio_nan", "arm.toml", arm_toml(rotor="{ inertia = 1e-4, gear_ratio = nan }"),
              ("arm.toml: links[0].rotor.gear_ratio: non-finite value nan",)),
    eval_case("toml_gear_ratio_1e9", "arm.toml", arm_toml(rotor="{ inertia = 1e-4, gear_ratio = -1e9 }"),
              (f"arm.toml: links[0].rotor.gear_ratio: -1000000000.0 {RANGE} of a gear ratio",)),
    eval_case("toml_rotor_inertia_negative", "arm.toml", arm_toml(rotor="{ inertia = -1e-4, gear_ratio = 100.0 }"),
              (f"arm.toml: links[0].rotor.inertia: -0.0001 kg m^2 {RANGE} of a rotor inertia",)),
    eval_case("toml_rotor_missing_gear_ratio", "arm.toml", arm_toml(rotor="{ inertia = 1e-4 }"),
              ("arm.toml: links[0].rotor.gear_ratio: missing required number",)),
    eval_case("toml_limits_1e308", "arm.toml", arm_toml(limits="[-1e308, 1e308]"),
              (f"arm.toml: links[0].limits: -1e+308 rad {RANGE} of an angle", "a joint without limits")),
    eval_case("toml_prismatic_limits_1e10", "arm.toml", arm_toml(joint='"prismatic"', limits="[0.0, 1e10]"),
              (f"arm.toml: links[0].limits: 10000000000.0 m {RANGE} of a length",)),
    eval_case("toml_limits_reversed", "arm.toml", arm_toml(limits="[1.0, -1.0]"),
              ("arm.toml: links[0].limits: lower limit 1.0 must be below upper limit -1.0",)),
    eval_case("toml_limits_wrong_length", "arm.toml", arm_toml(limits="[1.0]"),
              ("arm.toml: links[0].limits: expected a list of 2 numbers",)),
    eval_case("toml_friction_negative", "arm.toml", arm_toml(viscous_friction="-0.1"),
              (f"arm.toml: links[0].viscous_friction: -0.1 N m s/rad (N s/m) {RANGE} of a viscous friction",)),
    eval_case("toml_friction_1e300", "arm.toml", arm_toml(coulomb_friction="1e300"),
              (f"arm.toml: links[0].coulomb_friction: 1e+300 N m (N) {RANGE} of a Coulomb friction",)),
    eval_case("toml_gravity_1e300", "arm.toml", arm_toml().replace("[0.0, 0.0, -9.81]", "[0.0, 0.0, -1e300]"),
              (f"arm.toml: gravity: -1e+300 m/s^2 {RANGE} of a gravity component",)),
    eval_case("toml_gravity_wrong_length", "arm.toml", arm_toml().replace("[0.0, 0.0, -9.81]", "[0.0, -9.81]"),
              ("arm.toml: gravity: expected a list of 3 numbers",)),
    # --- TOML chain files --------------------------------------------------------------------------
    eval_case("chain_not_orthonormal", "chain.toml",
              chain_toml("[[1.0, 0.1, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]]"),
              ("chain.toml: links[0].placement: the rotation (first three columns) is not orthonormal",), n=1),
    eval_case("chain_rotation_1e300", "chain.toml",
              chain_toml("[[1e300, 0.0, 0.0, 0.0], [0.0, 1e300, 0.0, 0.0], [0.0, 0.0, 1e300, 0.0]]"),
              ("chain.toml: links[0].placement: the rotation (first three columns) is not orthonormal",), n=1),
    eval_case("chain_translation_1e300", "chain.toml",
              chain_toml("[[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 1e300], [0.0, 0.0, 1.0, 0.0]]"),
              (f"chain.toml: links[0].placement[1][3]: 1e+300 m {RANGE} of a length",), n=1),
    eval_case("chain_placement_not_rows", "chain.toml", chain_toml("[1.0, 0.0, 0.0]"),
              ("chain.toml: links[0].placement: expected three rows of four numbers",), n=1),
    eval_case("chain_missing_frame", "chain.toml", chain_toml(drop=("frame",)),
              ("chain.toml: links[0].frame: missing required transform",), n=1),
    # --- paths that are not robot files ---------------------------------------------------------------
    eval_case("toml_directory", "arm.toml", None, ("arm.toml: file: is a directory, not a robot file",),
              setup=_mkdir("arm.toml")),
    eval_case("urdf_directory", "arm.urdf", None, ("arm.urdf: file: is a directory, not a robot file",),
              setup=_mkdir("arm.urdf")),
    eval_case("mjcf_directory", "arm.xml", None, ("arm.xml: file: is a directory, not a robot file",),
              setup=_mkdir("arm.xml")),
    eval_case("toml_missing_file", "nowhere.toml", None, ("nowhere.toml: file: no such file",)),
    eval_case("toml_fifo", "arm.toml", None, ("arm.toml: file: not a regular file",), setup=_fifo("arm.toml")),
    eval_case("toml_symlink_to_dev_zero", "arm.toml", None, ("arm.toml: file: not a regular file",),
              setup=_symlink("arm.toml", "/dev/zero")),
    eval_case("toml_dangling_symlink", "arm.toml", None, ("arm.toml: file: no such file",),
              setup=_symlink("arm.toml", "gone.toml")),
    eval_case("toml_huge_file", "arm.toml", None, ("arm.toml: file: 40.0 MiB is more than a robot file may have",),
              setup=_sparse("arm.toml", 40 << 20)),
    eval_case("urdf_huge_file", "arm.urdf", None, ("arm.urdf: file: 64.0 MiB is more than a robot file may have",),
              setup=_sparse("arm.urdf", 64 << 20)),
    eval_case("unknown_suffix", "arm.yaml", "name: arm\n", ("arm.yaml: robot: not a bundled robot",)),
    # --- URDF: XML ---------------------------------------------------------------------------------------
    eval_case("urdf_truncated_xml", "arm.urdf", arm_urdf()[:200], ("arm.urdf: xml: not well-formed XML",)),
    eval_case("urdf_empty", "arm.urdf", "", ("arm.urdf: xml: empty file",)),
    eval_case("urdf_binary_garbage", "arm.urdf", GARBAGE, ("arm.urdf: xml: not well-formed XML",)),
    eval_case("urdf_entity_bomb", "arm.urdf", LAUGHS, ("arm.urdf: xml: not well-formed XML", "amplification")),
    eval_case("urdf_external_entity", "arm.urdf",
              '<?xml version="1.0"?><!DOCTYPE r [<!ENTITY x SYSTEM "file:///etc/passwd">]><robot name="&x;"/>',
              ("arm.urdf: xml: not well-formed XML", "external entity")),
    eval_case("urdf_unknown_encoding", "arm.urdf",
              arm_urdf().replace('version="1.0"', 'version="1.0" encoding="klingon"'),
              ("arm.urdf: xml: not well-formed XML (unknown encoding: klingon)",)),
    eval_case("urdf_latin1_declared_utf8", "arm.urdf",
              arm_urdf().replace('version="1.0"', 'version="1.0" encoding="utf-8"')
              .replace('name="arm"', 'name="caf\u00e9"').encode("latin-1"),
              ("arm.urdf: xml: not well-formed XML",)),
    eval_case("urdf_deeply_nested", "arm.urdf", '<robot name="r">' + "<x>" * 100000 + "</x>" * 100000 + "</robot>",
              ("arm.urdf: robot: no <link> elements",)),
    eval_case("urdf_wrong_root", "arm.urdf", arm_mjcf(),
              ("arm.urdf: robot: root element is <mujoco>, expected <robot>",)),
    eval_case("urdf_no_robot_name", "arm.urdf", arm_urdf().replace('<robot name="arm">', "<robot>"),
              ("arm.urdf: robot: missing attribute 'name' on <robot>",)),
    # --- URDF: structure ---------------------------------------------------------------------------------
    eval_case("urdf_missing_joint_name", "arm.urdf", arm_urdf(j1=ujoint("j1", "base", "l1").replace(' name="j1"', "")),
              ("arm.urdf: joint[#0]: missing attribute 'name' on <joint>",)),
    eval_case("urdf_missing_child", "arm.urdf",
              arm_urdf(j1=ujoint("j1", "base", "l1").replace('<child link="l1"/>', "")),
              ("arm.urdf: joint[j1].child: missing <child link=...>",)),
    eval_case("urdf_undefined_link", "arm.urdf", arm_urdf(j1=ujoint("j1", "base", "l9")),
              ("arm.urdf: joint[j1].child: link 'l9' is not defined",)),
    eval_case("urdf_unknown_joint_type", "arm.urdf", arm_urdf(j1=ujoint("j1", "base", "l1", type="ball")),
              ("arm.urdf: joint[j1].type: unknown joint type 'ball'",)),
    eval_case("urdf_floating_joint", "arm.urdf", arm_urdf(j1=ujoint("j1", "base", "l1", type="floating")),
              ("arm.urdf: joint[j1].type: floating joints are not supported",)),
    eval_case("urdf_duplicate_link", "arm.urdf", arm_urdf(extra=ulink("l2")),
              ("arm.urdf: link[l2]: link defined twice",)),
    eval_case("urdf_duplicate_joint", "arm.urdf", arm_urdf(extra=ulink("l3") + ujoint("j2", "l2", "l3")),
              ("arm.urdf: joint[j2]: joint defined twice",)),
    eval_case("urdf_cycle", "arm.urdf", arm_urdf(extra=ujoint("j0", "l2", "base")),
              ("arm.urdf: robot: no root link", "cycle")),
    eval_case("urdf_cycle_below_root", "arm.urdf",
              arm_urdf(extra=ulink("l3") + ulink("l4") + ujoint("j3", "l4", "l3") + ujoint("j4", "l3", "l4")),
              ("arm.urdf: joint[j3]: joints form a cycle through link 'l3'",)),
    eval_case("urdf_two_roots", "arm.urdf", arm_urdf(extra='<link name="other"/>'),
              ("arm.urdf: robot: several root links ['base', 'other']",)),
    eval_case("urdf_two_parents", "arm.urdf", arm_urdf(extra=ujoint("j9", "base", "l2")),
              ("arm.urdf: joint[j9].child: link 'l2' is already the child of joint 'j2'",)),
    eval_case("urdf_self_loop", "arm.urdf", arm_urdf(extra=ujoint("j9", "l2", "l2")),
              ("arm.urdf: joint[j9]: parent and child are the same link 'l2'",)),
    eval_case("urdf_mimic_on_chain", "arm.urdf",
              arm_urdf(j1=ujoint("j1", "base", "l1", extra='<mimic joint="j2"/>')),
              ("arm.urdf: joint[j1].mimic: mimic joints are not supported on the chain",)),
    eval_case("urdf_no_moving_joint", "arm.urdf",
              arm_urdf(j1=ujoint("j1", "base", "l1", type="fixed")).replace('type="revolute"', 'type="fixed"'),
              ("arm.urdf: robot: no moving joint between the root link 'base'",)),
    eval_case("urdf_revolute_without_limit", "arm.urdf", arm_urdf(j1=ujoint("j1", "base", "l1", limit=None)),
              ("arm.urdf: joint[j1].limit: missing <limit> (required for revolute joints)",)),
    # --- URDF: numbers and physical ranges -------------------------------------------------------------------
    eval_case("urdf_zero_axis", "arm.urdf", arm_urdf(j1=ujoint("j1", "base", "l1", axis="0 0 0")),
              ("arm.urdf: joint[j1].axis: zero axis",)),
    eval_case("urdf_subnormal_axis", "arm.urdf", arm_urdf(j1=ujoint("j1", "base", "l1", axis="5e-324 0 0")),
              ("arm.urdf: joint[j1].axis: zero axis",)),
    eval_case("urdf_nan_axis", "arm.urdf", arm_urdf(j1=ujoint("j1", "base", "l1", axis="0 nan 1")),
              ("arm.urdf: joint[j1].axis: non-finite value 'nan'",)),
    eval_case("urdf_axis_two_numbers", "arm.urdf", arm_urdf(j1=ujoint("j1", "base", "l1", axis="0 1")),
              ("arm.urdf: joint[j1].axis: expected 3 numbers",)),
    eval_case("urdf_xacro_leftover", "arm.urdf", arm_urdf(j1=ujoint("j1", "base", "l1", xyz="0 0 ${d1}")),
              ("arm.urdf: joint[j1].origin.xyz: could not parse '${d1}' as a number (unexpanded xacro?)",)),
    eval_case("urdf_origin_overflow", "arm.urdf", arm_urdf(j1=ujoint("j1", "base", "l1", xyz="0 0 1e999")),
              ("arm.urdf: joint[j1].origin.xyz: non-finite value '1e999'",)),
    eval_case("urdf_million_digit_number", "arm.urdf",
              arm_urdf(j1=ujoint("j1", "base", "l1", xyz="0 0 " + "1" * 10**6)),
              ("arm.urdf: joint[j1].origin.xyz: non-finite value '111", "(1000000 characters)' (overflows a double)")),
    eval_case("urdf_many_roots", "arm.urdf",
              '<robot name="r">' + "".join(f'<link name="l{i}"/>' for i in range(100000)) + "</robot>",
              ("arm.urdf: robot: several root links ['l0', 'l1', 'l2', 'l3', 'l4', '... 100000 in all']",)),
    eval_case("urdf_origin_1e300", "arm.urdf", arm_urdf(j1=ujoint("j1", "base", "l1", xyz="0 0 1e300")),
              (f"arm.urdf: joint[j1].origin.xyz: 1e+300 m {RANGE} of a length",)),
    eval_case("urdf_rpy_1e300", "arm.urdf", arm_urdf(j1=ujoint("j1", "base", "l1", rpy="1e300 0 0")),
              (f"arm.urdf: joint[j1].origin.rpy: 1e+300 rad {RANGE} of an angle",)),
    eval_case("urdf_com_1e300", "arm.urdf", arm_urdf(l1=ulink("l1", com="1e300 0 0")),
              (f"arm.urdf: link[l1].inertial.origin.xyz: 1e+300 m {RANGE} of a length",)),
    eval_case("urdf_limits_1e308", "arm.urdf",
              arm_urdf(j1=ujoint("j1", "base", "l1", limit='lower="-1e308" upper="1e308"')),
              (f"arm.urdf: joint[j1].limit.lower: -1e+308 rad {RANGE}", 'URDF: type="continuous"')),
    eval_case("urdf_limits_reversed", "arm.urdf", arm_urdf(j1=ujoint("j1", "base", "l1", limit='lower="1" upper="-1"')),
              ("arm.urdf: joint[j1].limit: lower 1.0 > upper -1.0",)),
    eval_case("urdf_mass_subnormal", "arm.urdf", arm_urdf(l1=ulink("l1", mass="5e-324")),
              (f"arm.urdf: link[l1].inertial.mass: 5e-324 kg {RANGE} of a link mass (1e-09 kg to 1e+06 kg",)),
    eval_case("urdf_mass_negative", "arm.urdf", arm_urdf(l1=ulink("l1", mass="-2")),
              ("arm.urdf: link[l1].inertial.mass: mass must be >= 0, got -2.0",)),
    eval_case("urdf_mass_1e300", "arm.urdf", arm_urdf(l1=ulink("l1", mass="1e300")),
              (f"arm.urdf: link[l1].inertial.mass: 1e+300 kg {RANGE} of a mass",)),
    eval_case("urdf_mass_missing_value", "arm.urdf", arm_urdf(l1=ulink("l1").replace(' value="1"', "")),
              ("arm.urdf: link[l1].inertial.mass: missing attribute 'value' on <mass>",)),
    eval_case("urdf_inertia_missing_attribute", "arm.urdf", arm_urdf(l1=ulink("l1").replace(' iyz="0"', "")),
              ("arm.urdf: link[l1].inertial.inertia.iyz: missing attribute 'iyz' on <inertia>",)),
    eval_case("urdf_inertia_not_psd", "arm.urdf",
              arm_urdf(l1=ulink("l1", inertia=("0.01", "0", "0", "0.01", "0", "-0.01"))),
              ("arm.urdf: link[l1].inertial.inertia: tensor is not positive semidefinite",)),
    eval_case("urdf_inertia_off_diagonal_not_spd", "arm.urdf",
              arm_urdf(l1=ulink("l1", inertia=("0.01", "0.02", "0", "0.01", "0", "0.01"))),
              ("arm.urdf: link[l1].inertial.inertia: tensor is not positive semidefinite",)),
    eval_case("urdf_inertia_triangle", "arm.urdf",
              arm_urdf(l1=ulink("l1", inertia=("0.01", "0", "0", "0.01", "0", "0.05"))),
              ("arm.urdf: link[l1].inertial.inertia: principal moments", "break the triangle inequality")),
    eval_case("urdf_inertia_1e300", "arm.urdf",
              arm_urdf(l1=ulink("l1", inertia=("1e300", "0", "0", "1e300", "0", "1e300"))),
              (f"arm.urdf: link[l1].inertial.inertia.ixx: 1e+300 kg m^2 {RANGE}",)),
    eval_case("urdf_inertia_large_for_mass", "arm.urdf",
              arm_urdf(l1=ulink("l1", mass="1e-6", inertia=("10", "0", "0", "10", "0", "10"))),
              ("arm.urdf: link[l1].inertial.inertia: largest principal moment 10.0 kg m^2", "radius of gyration")),
    eval_case("urdf_point_mass_moving_body", "arm.urdf", arm_urdf(l1=ulink("l1", inertia=("0",) * 6)),
              ("arm.urdf: link[l1].inertial.inertia: tensor is not positive definite",)),
    eval_case("urdf_fixed_part_mass_subnormal", "arm.urdf",
              arm_urdf(extra=ulink("tip", mass="5e-324", inertia=("0",) * 6)
                       + ujoint("jt", "l2", "tip", type="fixed", limit=None)),
              (f"arm.urdf: link[tip].inertial.mass: 5e-324 kg {RANGE} of a link mass",)),
    eval_case("urdf_damping_negative", "arm.urdf",
              arm_urdf(j1=ujoint("j1", "base", "l1", extra='<dynamics damping="-1"/>')),
              (f"arm.urdf: joint[j1].dynamics.damping: -1.0 N m s/rad (N s/m) {RANGE}",)),
    eval_case("urdf_friction_1e300", "arm.urdf",
              arm_urdf(j1=ujoint("j1", "base", "l1", extra='<dynamics friction="1e300"/>')),
              (f"arm.urdf: joint[j1].dynamics.friction: 1e+300 N m (N) {RANGE}",)),
    # --- MJCF ------------------------------------------------------------------------------------------------
    eval_case("mjcf_deep_bodies", "deep.xml", deep_mjcf_bodies(20000),
              ("deep.xml: worldbody: no joint between the world and the end-effector body 'b19999'",)),
    eval_case("mjcf_deep_defaults", "deep.xml", deep_mjcf_defaults(5000),
              ("deep.xml: default[nowhere]: no such default class",), n=1),
    eval_case("mjcf_deep_frames", "deep.xml", deep_mjcf_frames(5000),
              ("deep.xml: body[b1]", ".frame[#].joint: joints and inertials inside <frame> are not supported"), n=1),
    eval_case("mjcf_truncated_xml", "arm.xml", arm_mjcf()[:150], ("arm.xml: xml: not well-formed XML",)),
    eval_case("mjcf_wrong_root", "arm.xml", arm_urdf(),
              ("arm.xml: mujoco: root element is <robot>, expected <mujoco>",)),
    eval_case("mjcf_empty", "arm.mjcf", "  \n", ("arm.mjcf: xml: empty file",)),
    eval_case("mjcf_include", "arm.xml", arm_mjcf(top='<include file="other.xml"/>'),
              ("arm.xml: include[other.xml]: <include> is not supported",)),
    eval_case("mjcf_free_joint", "arm.xml", arm_mjcf(j1='type="free"'),
              ("arm.xml: body[b1].joint[j1].type: free joints are not supported",)),
    eval_case("mjcf_ball_joint", "arm.xml", arm_mjcf(j1='type="ball"'),
              ("arm.xml: body[b1].joint[j1].type: ball joints are not supported",)),
    eval_case("mjcf_two_joints_in_body", "arm.xml", arm_mjcf(inner='<joint name="j3"/>'),
              ("arm.xml: body[b2].joint: several joints in one body (j2, j3)",)),
    eval_case("mjcf_branching", "arm.xml",
              arm_mjcf(inner='<body name="f1"><joint name="f1j"/><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>'
                             '</body><body name="f2"><joint name="f2j"/><inertial pos="0 0 0" mass="1" '
                             'diaginertia="1 1 1"/></body>'),
              ("arm.xml: body[b2]: the tree branches into several subtrees with joints (bodies f1, f2)",)),
    eval_case("mjcf_duplicate_body", "arm.xml",
              arm_mjcf(inner='<body name="b1"><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/></body>'),
              ("arm.xml: body[b1]: body name defined twice",)),
    eval_case("mjcf_inertia_from_geoms", "arm.xml", arm_mjcf(compiler='angle="radian" inertiafromgeom="true"'),
              ("arm.xml: compiler.inertiafromgeom: masses from geoms are out of scope",)),
    eval_case("mjcf_zero_axis", "arm.xml", arm_mjcf(j1='type="hinge" axis="0 0 0"'),
              ("arm.xml: body[b1].joint[j1].axis: zero axis",)),
    eval_case("mjcf_zero_quaternion", "arm.xml", arm_mjcf(b1='pos="0 0 0.1" quat="0 0 0 0"'),
              ("arm.xml: body[b1].quat: zero quaternion",)),
    eval_case("mjcf_two_orientations", "arm.xml", arm_mjcf(b1='pos="0 0 0.1" quat="1 0 0 0" euler="0 0 0"'),
              ("arm.xml: body[b1].euler: several orientations given",)),
    eval_case("mjcf_nan_pos", "arm.xml", arm_mjcf(b1='pos="0 nan 0.1"'),
              ("arm.xml: body[b1].pos: non-finite value 'nan'",)),
    eval_case("mjcf_pos_1e300", "arm.xml", arm_mjcf(b1='pos="0 0 1e300"'),
              (f"arm.xml: body[b1].pos: 1e+300 m {RANGE} of a length",)),
    eval_case("mjcf_euler_degrees_1e300", "arm.xml", arm_mjcf(b1='pos="0 0 0.1" euler="0 1e300 0"', compiler=""),
              (f"arm.xml: body[b1].euler: 1e+300 deg {RANGE} of an angle (|x| <= 57295.8 deg)",)),
    eval_case("mjcf_range_1e308", "arm.xml",
              arm_mjcf(j1='type="hinge" axis="0 0 1" limited="true" range="-1e308 1e308"'),
              (f"arm.xml: body[b1].joint[j1].range: -1e+308 rad {RANGE}", 'MJCF: limited="false"')),
    eval_case("mjcf_range_reversed", "arm.xml", arm_mjcf(j1='type="hinge" axis="0 0 1" limited="true" range="1 -1"'),
              ("arm.xml: body[b1].joint[j1].range: limited joint needs lower < upper",)),
    eval_case("mjcf_slide_ref_1e300", "arm.xml", arm_mjcf(j1='type="slide" axis="0 0 1" ref="1e300"'),
              (f"arm.xml: body[b1].joint[j1].ref: 1e+300 m {RANGE} of a length",)),
    eval_case("mjcf_mass_subnormal", "arm.xml", arm_mjcf(i1='pos="0 0 0.1" mass="5e-324" diaginertia="0.01 0.01 0.01"'),
              (f"arm.xml: body[b1].inertial.mass: 5e-324 kg {RANGE} of a body mass",)),
    eval_case("mjcf_mass_negative", "arm.xml", arm_mjcf(i1='pos="0 0 0.1" mass="-1" diaginertia="0.01 0.01 0.01"'),
              ("arm.xml: body[b1].inertial.mass: mass must be >= 0, got -1.0",)),
    eval_case("mjcf_inertial_missing_pos", "arm.xml", arm_mjcf(i1='mass="1" diaginertia="0.01 0.01 0.01"'),
              ("arm.xml: body[b1].inertial.pos: missing attribute 'pos' on <inertial>",)),
    eval_case("mjcf_inertia_not_spd", "arm.xml", arm_mjcf(i1='pos="0 0 0.1" mass="1" diaginertia="0.01 0.01 -0.01"'),
              ("arm.xml: body[b1].inertial.inertia: tensor is not positive definite",)),
    eval_case("mjcf_inertia_triangle", "arm.xml", arm_mjcf(i1='pos="0 0 0.1" mass="1" diaginertia="0.01 0.01 0.05"'),
              ("arm.xml: body[b1].inertial.inertia: principal moments", "break the triangle inequality")),
    eval_case("mjcf_fullinertia_1e300", "arm.xml", arm_mjcf(i1='pos="0 0 0.1" mass="1" fullinertia="1e300 1 1 0 0 0"'),
              (f"arm.xml: body[b1].inertial.fullinertia: 1e+300 kg m^2 {RANGE}",)),
    eval_case("mjcf_armature_1e300", "arm.xml", arm_mjcf(j1='type="hinge" axis="0 0 1" armature="1e300"'),
              (f"arm.xml: body[b1].joint[j1].armature: 1e+300 kg m^2 {RANGE} of an armature",)),
    eval_case("mjcf_damping_negative", "arm.xml", arm_mjcf(j1='type="hinge" axis="0 0 1" damping="-1"'),
              ("arm.xml: body[b1].joint[j1].damping: must be >= 0, got -1.0",)),
    eval_case("mjcf_gravity_1e300", "arm.xml", arm_mjcf(top='<option gravity="0 0 -1e300"/>'),
              (f"arm.xml: option.gravity: -1e+300 m/s^2 {RANGE}",)),
    eval_case("mjcf_unknown_default_class", "arm.xml", arm_mjcf(j1='type="hinge" class="missing"'),
              ("arm.xml: default[missing]: no such default class",)),
    eval_case("mjcf_joint_spring", "arm.xml", arm_mjcf(j1='type="hinge" stiffness="10"'),
              ("arm.xml: body[b1].joint[j1].stiffness: joint springs are not supported",)),
    # --- run: the same refusals stop a run before its report folder exists ---------------------------------------
    run_case("run_toml_deep_arrays", "deep.toml", "x = " + "[" * 5000 + "]" * 5000 + "\n",
             ("deep.toml: toml: arrays or inline tables nested too deeply",)),
    run_case("run_toml_gear_ratio_zero", "arm.toml", arm_toml(rotor="{ inertia = 1e-4, gear_ratio = 0.0 }"),
             (f"arm.toml: links[0].rotor.gear_ratio: 0.0 {RANGE} of a gear ratio",)),
    run_case("run_urdf_limits_1e308", "arm.urdf",
             arm_urdf(j1=ujoint("j1", "base", "l1", limit='lower="-1e308" upper="1e308"')),
             (f"arm.urdf: joint[j1].limit.lower: -1e+308 rad {RANGE}",)),
    run_case("run_mjcf_mass_subnormal", "arm.xml",
             arm_mjcf(i1='pos="0 0 0.1" mass="5e-324" diaginertia="0.01 0.01 0.01"'),
             (f"arm.xml: body[b1].inertial.mass: 5e-324 kg {RANGE}",)),
    run_case("run_directory", "arm.toml", None, ("arm.toml: file: is a directory, not a robot file",),
             setup=_mkdir("arm.toml")),
    run_case("run_mjcf_deep_bodies", "deep.xml", deep_mjcf_bodies(20000),
             ("deep.xml: worldbody: no joint between the world and the end-effector body 'b19999'",)),
]

#: The corpus target of issue 15 for robot files and physical values.
TARGET = 65


def test_corpus_is_large_and_distinct() -> None:
    assert len(CORPUS) >= TARGET
    assert len({c.id for c in CORPUS}) == len(CORPUS), "duplicate ids"
    assert len({(c.argv, repr(sorted(c.files.items()))) for c in CORPUS if c.setup is None}) == \
        len([c for c in CORPUS if c.setup is None]), "two entries with the same input"


@pytest.mark.parametrize("case", CORPUS, ids=lambda c: c.id)
def test_refused(case: BadInput, tmp_path: Path) -> None:
    assert_refused(case, tmp_path)
