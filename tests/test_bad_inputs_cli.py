"""Bad command lines, sizes and output folders, refused through the command line.

Each entry of :data:`CORPUS` is one distinct bad input, run by :func:`tests.refusal.assert_refused`
in a fresh interpreter (cwd: a fresh folder, so engine modules written there can be named as
``module:attribute``): exit 2, one line ``robocheck: error: ...`` naming the option (or file)
and what is wrong, no traceback, within the time and memory limit (3 GiB of address space:
what does not fit is refused by :mod:`reports.budget` before it is allocated), and the
``watch``-ed paths (the user's files, a report folder) untouched. The limits are those of
docs/input-limits.md, "Command line, sizes and output folders".
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import pytest
from refusal import BadInput, assert_refused

# ------------------------------------------------------------------------------ inputs


def chain_toml(n: int) -> str:
    """A DH chain of ``n`` revolute links (unit masses): a robot of any size."""
    link = ('[[links]]\njoint = "revolute"\na = 0.1\nalpha = 0.3\nd = 0.05\ntheta = 0.0\nmass = 1.0\n'
            'com = [-0.05, 0.0, 0.0]\ninertia = { xx = 0.01, yy = 0.01, zz = 0.01, xy = 0.0, xz = 0.0, yz = 0.0 }\n')
    return 'name = "chain"\nconvention = "dh"\ngravity = [0.0, 0.0, -9.81]\n' + link * n


def write_chain(name: str, n: int) -> Callable[[Path], None]:
    def setup(tmp: Path) -> None:
        (tmp / name).write_text(chain_toml(n))
    return setup


def zeros(n: int) -> str:
    return ",".join(["0"] * n)


INERTIAL = '<inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>'


def two_link_urdf(inertial: tuple[bool, bool] = (True, True)) -> str:
    """A two-joint URDF arm; ``inertial``: which of its links l1, l2 have inertial data."""
    links = "".join(f'<link name="l{i + 1}">{INERTIAL if has else ""}</link>' for i, has in enumerate(inertial))
    joint = ('<joint name="j{i}" type="revolute"><parent link="{p}"/><child link="l{i}"/><origin xyz="{x} 0 0"/>'
             '<axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>')
    return (f'<robot name="arm"><link name="base"/>{links}{joint.format(i=1, p="base", x=0)}'
            f'{joint.format(i=2, p="l1", x=0.5)}</robot>')


#: Engines a user might name by mistake, in a module of the folder the command runs in.
ENGINES = {"myengines.py": '''
def returns_none(robot):
    return None

class NeedsTwo:
    def __init__(self, robot, urdf_path):
        pass

ENGINE_NAMES = ["fast", "slow"]
'''}

#: The settings of a small run, as run.json holds them.
SETTINGS = {"robots": ["planar_2r"], "engines": ["pinocchio"], "n_samples": 2, "seed": 0,
            "quantities": ["fk", "J", "M", "C", "bias", "g", "tau", "qdd", "static_torque", "T", "U"],
            "tol": 1e-8, "rotor_model": "armature", "builds": ["built"]}
RUN = ("run", "planar_2r", "--engines", "pinocchio", "--build", "built", "--n", "2")


def report(run_json: str | bytes | None = json.dumps(SETTINGS, indent=2), **extra: str) -> dict[str, str | bytes]:
    """The files of a report folder ``rep`` (its run.json as given; None: none), plus ``extra``."""
    files: dict[str, str | bytes] = {"rep/results.csv": "robot,engine\nplanar_2r,pinocchio\n",
                                     "rep/summary.json": "{}", "rep/index.html": "<html></html>",
                                     "rep/parts/000.csv": "robot,engine\nplanar_2r,pinocchio\n",
                                     "rep/parts/000.json": '{"robot": "planar_2r"}', **extra}
    if run_json is not None:
        files["rep/run.json"] = run_json
    return files


def make_dir(rel: str) -> Callable[[Path], None]:
    def setup(tmp: Path) -> None:
        p = tmp / rel
        if p.is_file():
            p.unlink()
        p.mkdir(parents=True)
        (p / "inside.txt").write_text("the user's file")
    return setup


# ------------------------------------------------------------------------------ the corpus

EVAL = ("eval", "planar_2r")
Q = ("--q", "0.1,0.2")

CORPUS: list[BadInput] = [
    # --- eval: vectors
    BadInput("eval-q-short", (*EVAL, "--q", "0.1"), ("--q: expected 2 comma-separated numbers, got 1",)),
    BadInput("eval-q-long", (*EVAL, "--q", "0,0,0"), ("--q: expected 2 comma-separated numbers, got 3",)),
    BadInput("eval-q-empty", (*EVAL, "--q", " "), ("--q: expected 2 comma-separated numbers, got 0",)),
    BadInput("eval-q-empty-entry", ("eval", "planar_3r", "--q", "0,,0"), ("--q[1]: not a number: ''",)),
    BadInput("eval-q-word", (*EVAL, "--q", "0.1,abc"), ("--q[1]: not a number: 'abc'",)),
    BadInput("eval-q-nan", (*EVAL, "--q", "0.1,nan"), ("--q[1]: non-finite value 'nan'",)),
    BadInput("eval-q-inf", (*EVAL, "--q", "-inf,0"), ("--q[0]: non-finite value '-inf'",)),
    BadInput("eval-q-overflow", (*EVAL, "--q", "0,1e400"), ("--q[1]: non-finite value '1e400'",)),
    BadInput("eval-q-digit-separator", (*EVAL, "--q", "1_0,0"), ("--q[0]: not a number: '1_0'",)),
    BadInput("eval-q-hex", (*EVAL, "--q", "0x1,0"), ("--q[0]: not a number: '0x1'",)),
    BadInput("eval-q-semicolons", (*EVAL, "--q", "0;0"), ("--q[0]: not a number: '0;0'",)),
    BadInput("eval-qd-short", (*EVAL, *Q, "--qd", "1", "--quantities", "C"),
             ("--qd: expected 2 comma-separated numbers, got 1",)),
    BadInput("eval-tau-nan", (*EVAL, *Q, "--tau", "nan,0", "--quantities", "qdd"), ("--tau[0]: non-finite value",)),
    BadInput("eval-qdd-words", (*EVAL, *Q, "--qdd", "a,b", "--quantities", "tau"), ("--qdd[0]: not a number: 'a'",)),
    BadInput("eval-wrench-short", (*EVAL, *Q, "--wrench", "1,2,3", "--quantities", "static_torque"),
             ("--wrench: expected 6 comma-separated numbers, got 3",)),
    BadInput("eval-wrench-long", (*EVAL, *Q, "--wrench", "1,2,3,4,5,6,7", "--quantities", "static_torque"),
             ("--wrench: expected 6 comma-separated numbers, got 7",)),
    BadInput("eval-wrench-inf", (*EVAL, *Q, "--wrench", "0,0,0,0,0,inf", "--quantities", "static_torque"),
             ("--wrench[5]: non-finite value 'inf'",)),
    # --- eval: quantities
    BadInput("eval-qdd-without-tau", (*EVAL, *Q, "--quantities", "qdd"), ("--quantities: qdd needs --tau",)),
    BadInput("eval-tau-without-qdd", (*EVAL, *Q, "--quantities", "fk,tau"), ("--quantities: tau needs --qdd",)),
    BadInput("eval-static-without-wrench", (*EVAL, *Q, "--quantities", "static_torque"),
             ("--quantities: static_torque needs --wrench",)),
    BadInput("eval-quantities-empty", (*EVAL, *Q, "--quantities", ""), ("--quantities: empty list",)),
    BadInput("eval-quantities-empty-name", (*EVAL, *Q, "--quantities", "fk,,J"),
             ("--quantities[1]: empty name in 'fk,,J'",)),
    BadInput("eval-quantities-unknown", (*EVAL, *Q, "--quantities", "fk,bogus"),
             ("--quantities: unknown quantity 'bogus'",)),
    BadInput("eval-quantities-case", (*EVAL, *Q, "--quantities", "FK"), ("--quantities: unknown quantity 'FK'",)),
    BadInput("eval-quantities-twice", (*EVAL, *Q, "--quantities", "fk,J,fk"), ("--quantities: 'fk' given twice",)),
    # --- eval: engines
    BadInput("eval-engine-unknown", (*EVAL, *Q, "--engine", "nosuchengine"),
             ("engine: unknown engine 'nosuchengine'",)),
    BadInput("eval-engine-no-module", (*EVAL, *Q, "--engine", "nosuchmodule:Engine"),
             ("engine: cannot import module 'nosuchmodule'",)),
    BadInput("eval-engine-no-attribute", (*EVAL, *Q, "--engine", "os:NoSuchEngine"),
             ("engine: module 'os' has no attribute 'NoSuchEngine'",)),
    BadInput("eval-engine-a-string", (*EVAL, *Q, "--engine", "os:sep"),
             ("engine: 'os:sep' is a str, not an engine class or factory",)),
    BadInput("eval-engine-a-list", (*EVAL, *Q, "--engine", "myengines:ENGINE_NAMES"),
             ("engine: 'myengines:ENGINE_NAMES' is a list, not an engine class or factory",), files=ENGINES),
    BadInput("eval-engine-takes-no-robot", (*EVAL, *Q, "--engine", "os:getcwd"),
             ("engine: 'os:getcwd' is not an engine factory: it cannot be called as getcwd(robot)",)),
    BadInput("eval-engine-takes-more", (*EVAL, *Q, "--engine", "myengines:NeedsTwo"),
             ("engine: 'myengines:NeedsTwo' is not an engine factory: it cannot be called as NeedsTwo(robot)",
              "missing a required argument: 'urdf_path'"), files=ENGINES),
    BadInput("eval-engine-returns-none", (*EVAL, *Q, "--engine", "myengines:returns_none"),
             ("engine: 'myengines:returns_none' returned a NoneType, not an engine: it has none of the protocol "
              "methods",), files=ENGINES),
    BadInput("eval-engine-returns-str", (*EVAL, *Q, "--engine", "builtins:str"),
             ("engine: 'builtins:str' returned a str, not an engine",)),
    BadInput("eval-engine-relative-module", (*EVAL, *Q, "--engine", "../engines:X"),
             ("engine: '../engines:X' is not of the form module:attribute",)),
    BadInput("eval-engine-no-module-name", (*EVAL, *Q, "--engine", ":Engine"),
             ("engine: ':Engine' is not of the form module:attribute",)),
    BadInput("eval-engine-no-attribute-name", (*EVAL, *Q, "--engine", "os:"),
             ("engine: 'os:' is not of the form module:attribute",)),
    BadInput("eval-native-without-importer", (*EVAL, *Q, "--build", "native"),
             ("engine 'refmodel' has no model importer (native build mode)",)),
    BadInput("eval-rotor-model-unsupported", (*EVAL, *Q, "--engine", "mujoco", "--rotor-model", "full"),
             ("--rotor-model: engine 'mujoco' cannot represent rotor model 'full' (it supports: armature)",)),
    BadInput("eval-rotor-model-choice", (*EVAL, *Q, "--rotor-model", "half"),
             ("argument --rotor-model: invalid choice: 'half'",)),
    BadInput("eval-build-both", (*EVAL, *Q, "--build", "both"), ("argument --build: invalid choice: 'both'",)),
    # --- eval: arguments and robots
    BadInput("eval-without-q", EVAL, ("the following arguments are required: --q",)),
    BadInput("eval-unknown-option", (*EVAL, *Q, "--frobnicate"), ("unrecognized arguments: --frobnicate",)),
    BadInput("eval-two-robots", (*EVAL, "planar_3r", *Q), ("unrecognized arguments: planar_3r",)),
    BadInput("eval-robot-unknown", ("eval", "no_such_robot", *Q), ("no_such_robot: robot: not a bundled robot",)),
    BadInput("eval-robot-missing-file", ("eval", "missing.toml", *Q), ("missing.toml: file: no such file",)),
    BadInput("eval-robot-path-with-a-newline", ("eval", "my\narm.toml", *Q), ("my\\narm.toml: file: no such file",)),
    BadInput("eval-ee-link-unknown", ("eval", "arm.urdf", *Q, "--ee-link", "nope"),
             ("arm.urdf: ee_link: ", "'nope'"), files={"arm.urdf": two_link_urdf()}),
    BadInput("eval-ee-link-of-toml", (*EVAL, *Q, "--ee-link", "link2"),
             ("planar_2r: ee_link: only URDF and MJCF robots name an end-effector link",)),
    BadInput("eval-qdd-no-mass", ("eval", "bare.urdf", *Q, "--tau", "1,1", "--quantities", "fk,qdd"),
             ("bare.urdf: inertial: the robot has no mass to invert (links without mass: l1, l2): B(q) is singular",),
             files={"bare.urdf": two_link_urdf((False, False))}),
    BadInput("eval-qdd-last-link-no-mass", ("eval", "half.urdf", *Q, "--tau", "1,1", "--quantities", "qdd"),
             ("half.urdf: inertial: the robot has no mass to invert (links without mass: l2)",),
             files={"half.urdf": two_link_urdf((True, False))}),
    # --- eval: sizes
    BadInput("eval-huge-robot-M-C-qdd", ("eval", "chain.toml", "--q", zeros(10_000), "--tau", zeros(10_000),
                                         "--quantities", "M,C,qdd"),
             ("chain.toml: robot: 10000 joints: M, C, qdd with engine 'refmodel' need about", "above the budget of"),
             setup=write_chain("chain.toml", 10_000)),
    BadInput("eval-robot-too-big-for-pinocchio", ("eval", "chain.toml", "--q", zeros(400), "--engine", "pinocchio"),
             ("chain.toml: robot: 400 joints: fk, J with engine 'pinocchio' need about",
              "pinocchio's model alone takes"), setup=write_chain("chain.toml", 400)),
    # --- run: sizes and numbers
    BadInput("run-n-zero", (*RUN, "--n", "0"), ("--n: must be >= 1, got 0",), watch=("robocheck-report",)),
    BadInput("run-n-negative", (*RUN, "--n", "-5"), ("--n: must be >= 1, got -5",), watch=("robocheck-report",)),
    BadInput("run-n-not-an-integer", (*RUN, "--n", "1e3"), ("argument --n: invalid int value: '1e3'",)),
    BadInput("run-n-too-large", (*RUN, "--n", "1000000000"),
             ("--n: 1000000000 states of planar_2r (2 joints) x 1 engine model x 11 quantities need about",
              "above the budget of", "at most --n "), watch=("robocheck-report",)),
    BadInput("run-n-too-large-for-all-engines", ("run", "panda", "--n", "1000000000"),
             ("--n: 1000000000 states of panda (7 joints) x 14 engine models", "at most --n "),
             watch=("robocheck-report",)),
    BadInput("run-robot-too-big", ("run", "chain.toml", "--engines", "pinocchio", "--n", "2"),
             ("chain.toml: robot: 1000 joints are too many to check within the memory budget of",
              "Pinocchio's grows as n^3"), setup=write_chain("chain.toml", 1000), watch=("robocheck-report",)),
    BadInput("run-n-too-large-for-a-big-robot", ("run", "chain.toml", "--engines", "mujoco", "--build", "built"),
             ("--n: 100 states of chain.toml (3000 joints) x 1 engine model", "at most --n "),
             setup=write_chain("chain.toml", 3000), watch=("robocheck-report",)),
    BadInput("run-seed-negative", (*RUN, "--seed", "-1"),
             ("--seed: must be an integer from 0 to 4294967295 (2**32 - 1), got -1",), watch=("robocheck-report",)),
    BadInput("run-seed-too-large", (*RUN, "--seed", "4294967296"),
             ("--seed: must be an integer from 0 to 4294967295 (2**32 - 1), got 4294967296",)),
    BadInput("run-seed-64-bit", (*RUN, "--seed", str(2**64)), (f"--seed: must be an integer from 0 to 4294967295 "
                                                             f"(2**32 - 1), got {2**64}",)),
    BadInput("run-tol-negative", (*RUN, "--tol", "-1e-8"), ("--tol: must be a positive number, got -1e-08",)),
    BadInput("run-tol-zero", (*RUN, "--tol", "0"), ("--tol: must be a positive number, got 0.0",)),
    BadInput("run-tol-nan", (*RUN, "--tol", "nan"), ("--tol: must be a positive number, got nan",)),
    BadInput("run-tol-inf", (*RUN, "--tol", "inf"), ("--tol: must be a positive number, got inf",)),
    BadInput("run-tol-underflow", (*RUN, "--tol", "1e-400"), ("--tol: must be a positive number, got 0.0",)),
    # --- run: lists
    BadInput("run-quantities-empty", (*RUN, "--quantities", ""), ("--quantities: empty list",)),
    BadInput("run-quantities-commas", (*RUN, "--quantities", ",,"), ("--quantities: empty list",)),
    BadInput("run-quantities-unknown", (*RUN, "--quantities", "fk,zz"), ("--quantities: unknown quantity 'zz'",)),
    BadInput("run-quantities-twice", (*RUN, "--quantities", "M,C,M"), ("--quantities: 'M' given twice",)),
    BadInput("run-engines-empty", ("run", "planar_2r", "--engines", ""), ("--engines: empty list",)),
    BadInput("run-engines-only-reference", ("run", "planar_2r", "--engines", "refmodel"),
             ("--engines: no engine to compare with the reference",)),
    BadInput("run-engines-twice", ("run", "planar_2r", "--engines", "pinocchio,mujoco,pinocchio"),
             ("--engines: 'pinocchio' given twice",)),
    BadInput("run-engines-unknown", ("run", "planar_2r", "--engines", "pinocchio,nosuch"),
             ("engine: unknown engine 'nosuch'",), watch=("robocheck-report",)),
    BadInput("run-engine-takes-no-robot", ("run", "planar_2r", "--engines", "os:getcwd"),
             ("engine: 'os:getcwd' is not an engine factory",), watch=("robocheck-report",)),
    BadInput("run-engine-returns-no-engine", ("run", "planar_2r", "--engines", "myengines:returns_none"),
             ("engine: 'myengines:returns_none' returned a NoneType, not an engine",), files=ENGINES,
             watch=("robocheck-report",)),
    BadInput("run-robots-empty", ("run", "--robots", "", "--engines", "pinocchio"), ("--robots: empty list",)),
    BadInput("run-robots-empty-name", ("run", "--robots", "planar_2r,,scara"),
             ("--robots[1]: empty name in 'planar_2r,,scara'",)),
    BadInput("run-robot-twice", ("run", "planar_2r", "scara", "planar_2r", "--engines", "pinocchio"),
             ("robots: 'planar_2r' given twice: give each robot once",), watch=("robocheck-report",)),
    BadInput("run-same-file-twice", ("run", "arm.urdf", "./arm.urdf", "--engines", "pinocchio"),
             ("robots: './arm.urdf' and 'arm.urdf' are the same robot",), files={"arm.urdf": two_link_urdf()}),
    BadInput("run-robots-both-ways", ("run", "planar_2r", "--robots", "scara"),
             ("robots: given both as arguments (planar_2r) and with --robots (scara): give them one way",)),
    BadInput("run-robot-missing-file", ("run", "planar_2r", "nope.toml"), ("nope.toml: file: no such file",),
             watch=("robocheck-report",)),
    BadInput("run-ee-link-without-urdf", (*RUN, "--ee-link", "tool0"),
             ("--ee-link: 'tool0' applies to URDF and MJCF robots given as paths, and the run has none",)),
    BadInput("run-ee-link-unknown", ("run", "arm.urdf", "--engines", "pinocchio", "--ee-link", "nope"),
             ("arm.urdf: ee_link: ", "'nope'"), files={"arm.urdf": two_link_urdf()}, watch=("robocheck-report",)),
    BadInput("run-rotor-model-choice", (*RUN, "--rotor-model", "half"),
             ("argument --rotor-model: invalid choice: 'half'",)),
    BadInput("run-build-choice", (*RUN, "--build", "imported"), ("argument --build: invalid choice: 'imported'",)),
    # --- run: output folders (nothing the user has is touched)
    BadInput("out-empty", (*RUN, "--out", ""), ("--out: empty path",)),
    BadInput("out-is-a-file", (*RUN, "--out", "notes.txt"),
             ("notes.txt: --out: exists and is not a folder",), files={"notes.txt": "my notes"}, watch=("notes.txt",)),
    BadInput("out-under-a-file", (*RUN, "--out", "notes.txt/report"),
             ("notes.txt/report: --out: notes.txt is a file, not a folder",), files={"notes.txt": "my notes"},
             watch=("notes.txt",)),
    BadInput("out-folder-of-other-files", (*RUN, "--out", "thesis"),
             ("thesis: --out: the folder holds other files (chapter1.tex, figures) and no run.json",),
             files={"thesis/chapter1.tex": "text", "thesis/figures/a.png": b"\x89PNG"}, watch=("thesis",)),
    BadInput("out-folder-with-a-parts-folder-of-its-own", (*RUN, "--out", "work"),
             ("work: --out: the folder holds other files (parts) and no run.json",),
             files={"work/parts/list.txt": "bolts, nuts"}, watch=("work",)),
    BadInput("out-current-folder-of-other-files", (*RUN, "--out", "."),
             (".: --out: the folder holds other files", "no run.json"), files={"data.csv": "1,2"},
             watch=("data.csv",)),
    BadInput("resume-run-json-garbage", (*RUN, "--out", "rep", "--resume"),
             ("rep/run.json: not valid JSON (Expecting value, line 1): not the settings of a robocheck run",),
             files=report("garbage"), watch=("rep",)),
    BadInput("start-over-run-json-garbage", (*RUN, "--out", "rep"),
             ("rep/run.json: not valid JSON", "--out another folder, or delete this one"),
             files=report("{not json"), watch=("rep",)),
    BadInput("resume-run-json-truncated", (*RUN, "--out", "rep", "--resume"),
             ("rep/run.json: not valid JSON (",), files=report(json.dumps(SETTINGS)[:40]), watch=("rep",)),
    BadInput("resume-run-json-a-list", (*RUN, "--out", "rep", "--resume"),
             ("rep/run.json: no robots, engines, n_samples, seed, quantities, tol, rotor_model: not the settings",),
             files=report("[1, 2]"), watch=("rep",)),
    BadInput("resume-run-json-of-another-tool", (*RUN, "--out", "rep", "--resume"),
             ("rep/run.json: no robots, engines, n_samples", "not the settings of a robocheck run"),
             files=report('{"name": "my-experiment", "steps": 3}'), watch=("rep",)),
    BadInput("resume-run-json-not-text", (*RUN, "--out", "rep", "--resume"),
             ("rep/run.json: not UTF-8 text",), files=report(b"\xff\xfe\x00r\x00u"), watch=("rep",)),
    BadInput("resume-run-json-a-folder", (*RUN, "--out", "rep", "--resume"),
             ("rep/run.json: not a file: not the settings of a robocheck run",),
             files=report(None), setup=make_dir("rep/run.json"), watch=("rep",)),
    BadInput("resume-run-json-missing", (*RUN, "--out", "rep", "--resume"),
             ("rep/run.json: missing: the folder looks like a report, but the settings of its run are unknown",),
             files=report(None), watch=("rep",)),
    BadInput("resume-other-settings", (*RUN, "--out", "rep", "--resume", "--n", "3"),
             ("rep/run.json: settings: --resume needs the same settings as the interrupted run",),
             files=report(), watch=("rep",)),
    BadInput("resume-parts-a-file", (*RUN, "--out", "rep", "--resume"),
             ("rep/parts: exists and is not a folder",),
             files={"rep/run.json": json.dumps(SETTINGS), "rep/parts": "not a folder"}, watch=("rep",)),
    BadInput("parquet-folder-a-file", (*RUN, "--out", "rep", "--format", "parquet"),
             ("rep/results.parquet: exists and is not a folder",),
             files={"rep/run.json": json.dumps(SETTINGS), "rep/results.parquet": "not a folder"}, watch=("rep",)),
    BadInput("run-format-unknown", (*RUN, "--format", "xlsx"),
             ("argument --format: invalid choice: 'xlsx'",), watch=("robocheck-report",)),
    BadInput("resume-part-a-folder", (*RUN, "--out", "rep", "--resume"),
             ("rep/parts/000.json: exists and is not a file",),
             files={"rep/run.json": json.dumps(SETTINGS)}, setup=make_dir("rep/parts/000.json"), watch=("rep",)),
    BadInput("results-csv-a-folder", (*RUN, "--out", "rep"), ("rep/results.csv: exists and is not a file",),
             files=report(), setup=make_dir("rep/results.csv"), watch=("rep",)),
    BadInput("summary-json-a-folder", (*RUN, "--out", "rep", "--resume"),
             ("rep/summary.json: exists and is not a file",), files=report(), setup=make_dir("rep/summary.json"),
             watch=("rep",)),
    # --- bench
    BadInput("bench-n-batch-negative", ("bench", "--n-batch", "-5"), ("--n-batch: must be >= 1, got -5",)),
    BadInput("bench-n-batch-zero", ("bench", "--quick", "--n-batch", "0"), ("--n-batch: must be >= 1, got 0",)),
    BadInput("bench-repeat-zero", ("bench", "--repeat", "0"), ("--repeat: must be >= 1, got 0",)),
    BadInput("bench-n-single-negative", ("bench", "--n-single", "-1"), ("--n-single: must be >= 1, got -1",)),
    BadInput("bench-n-run-negative", ("bench", "--n-run", "-100"), ("--n-run: must be >= 1, got -100",)),
    BadInput("bench-n-memory-negative", ("bench", "--n-memory", "-1"), ("--n-memory: must be >= 1, got -1",)),
    BadInput("bench-n-memory-too-large", ("bench", "--n-memory", "100000000"),
             ("--n-memory: 100000000 states of panda (7 joints)", "above the budget of", "at most --n-memory ")),
    BadInput("bench-n-batch-too-large", ("bench", "--n-batch", "1000000000"),
             ("--n-batch: 1000000000 states of random DH chain (32 joints)", "at most --n-batch ")),
    BadInput("bench-n-batch-not-an-integer", ("bench", "--n-batch", "ten"),
             ("argument --n-batch: invalid int value: 'ten'",)),
    BadInput("bench-json-a-folder", ("bench", "--quick", "--json", "out"), ("out: --json: is a folder, not a file",),
             setup=make_dir("out"), watch=("out",)),
    BadInput("bench-json-under-a-file", ("bench", "--quick", "--json", "notes.txt/bench.json"),
             ("notes.txt/bench.json: --json: notes.txt is not a folder",), files={"notes.txt": "mine"},
             watch=("notes.txt",)),
    # --- the command itself
    BadInput("no-command", (), ("the following arguments are required: command",)),
    BadInput("unknown-command", ("frobnicate",), ("argument command: invalid choice: 'frobnicate'",)),
    BadInput("cases-unknown-option", ("cases", "--xml"), ("unrecognized arguments: --xml",)),
]

@pytest.mark.parametrize("case", CORPUS, ids=lambda c: c.id)
def test_refused(case: BadInput, tmp_path: Path) -> None:
    assert_refused(case, tmp_path)
    if case.argv[:1] == ("run",) and "--out" not in case.argv:
        assert not (tmp_path / "robocheck-report").exists(), f"{case.id}: a report folder was written"


def _key(case: BadInput) -> tuple[object, ...]:
    """What makes an entry's input: its command line, its files and what its setup writes."""
    made = tuple(cell.cell_contents for cell in (case.setup.__closure__ or ())) if case.setup else ()
    return case.argv, tuple(sorted((k, repr(v)) for k, v in case.files.items())), made


def test_the_corpus_is_large_and_its_entries_distinct() -> None:
    assert len(CORPUS) >= 60
    assert len({c.id for c in CORPUS}) == len(CORPUS)
    assert len({_key(c) for c in CORPUS}) == len(CORPUS)
