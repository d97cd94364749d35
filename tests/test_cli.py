"""The robocheck command line: JSON of eval, exit codes, one-line errors (no traceback)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cases.catalog import resolve_robot
from refmodel.jacobians import jacobian
from refmodel.kinematics import fk

ROOT = Path(__file__).resolve().parents[1]


def robocheck(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "reports.cli", *args], capture_output=True, text=True,
                          cwd=cwd or ROOT, timeout=300)


def test_eval_prints_json_with_the_documented_keys():
    r = robocheck("eval", "planar_2r", "--engine", "refmodel", "--q", "0.1,-0.4", "--quantities", "fk,J")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert set(out) == {"robot", "engine", "build", "n", "q", "qd", "fk", "J"} and out["build"] == "built"
    assert out["n"] == 2 and out["q"] == [0.1, -0.4] and out["qd"] == [0.0, 0.0]
    robot = resolve_robot("planar_2r")
    np.testing.assert_allclose(out["fk"], fk(robot, np.array([0.1, -0.4])), atol=1e-15)
    np.testing.assert_allclose(out["J"], jacobian(robot, np.array([0.1, -0.4])), atol=1e-15)


def test_eval_accepts_a_path_and_negative_values(tmp_path):
    src = (ROOT / "cases" / "robots" / "planar_2r.toml").read_text()
    f = tmp_path / "mine.toml"
    f.write_text(src)
    r = robocheck("eval", str(f), "--q", "-0.1,0.2")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["q"] == [-0.1, 0.2]


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (("eval", "planar_2r", "--q", "0.1"), "--q: expected 2 comma-separated numbers"),
        (("eval", "planar_2r", "--q", "0.1,abc"), "--q[1]: not a number"),
        (("eval", "planar_2r", "--q", "0.1,nan"), "--q[1]: non-finite"),
        (("eval", "planar_2r", "--q", "0,0", "--engine", "nosuchengine"), "unknown engine 'nosuchengine'"),
        (("eval", "planar_2r", "--q", "0,0", "--engine", "nosuchmodule:X"), "cannot import module"),
        (("eval", "planar_2r", "--q", "0,0", "--quantities", "fk,bogus"), "unknown quantity 'bogus'"),
        (("eval", "no_such_robot", "--q", "0"), "no_such_robot: robot: not a bundled robot"),
        (("eval", "missing.toml", "--q", "0"), "missing.toml: file: no such file"),
        (("eval",), "the following arguments are required"),
        (("frobnicate",), "invalid choice"),
    ],
)
def test_bad_input_exits_2_with_one_line(args, needle):
    r = robocheck(*args)
    assert r.returncode == 2
    assert needle in r.stderr
    assert "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_bad_robot_file_exits_2_naming_file_and_field(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text((ROOT / "cases" / "robots" / "planar_2r.toml").read_text().replace(
        'joint = "revolute"', 'joint = "helical"', 1))
    r = robocheck("eval", str(f), "--q", "0,0")
    assert r.returncode == 2
    assert "bad.toml: links[0].joint: unknown joint type 'helical'" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_cases_lists_the_bundled_robots():
    r = robocheck("cases", "--json")
    assert r.returncode == 0, r.stderr
    names = {c["name"] for c in json.loads(r.stdout)}
    assert {"planar_2r", "planar_3r", "anthropomorphic_arm", "spherical_wrist", "stanford_arm",
            "scara", "puma560"} <= names


def test_run_writes_report_and_exits_0(tmp_path):
    out = tmp_path / "rep"
    r = robocheck("run", "--robots", "planar_2r,stanford_arm", "--n", "20", "--out", str(out))
    assert r.returncode == 0, r.stdout + r.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["discrepancies"] == 0 and summary["robots"] == 2
    assert (out / "index.html").read_text().count("<tr>") >= 3
    assert (out / "results.csv").is_file()


def test_run_on_bad_robot_writes_nothing(tmp_path):
    out = tmp_path / "rep"
    r = robocheck("run", "--robots", "planar_2r,nope.toml", "--out", str(out))
    assert r.returncode == 2
    assert not out.exists()


BAD_FILES = {
    "nan.toml": ('mass = 1.0', 'mass = nan', "links[0].mass: non-finite value nan"),
    "zero_mass.toml": ('mass = 1.0', 'mass = 0.0', "links[0].mass: mass must be > 0"),
    "short_com.toml": ('com = [-0.5, 0.0, 0.0]', 'com = [-0.5, 0.0]', "links[0].com: expected a list of 3 numbers"),
    "unknown_key.toml": ('joint = "revolute"', 'joint = "revolute"\nlenght = 2.0', "links[0].lenght: unknown key"),
    "syntax.toml": ('joint = "revolute"', 'joint = "revolute', "toml: not valid TOML"),
}


@pytest.mark.parametrize("name", sorted(BAD_FILES))
def test_each_kind_of_bad_toml_exits_2_from_the_cli(tmp_path, name):
    old, new, needle = BAD_FILES[name]
    src = (ROOT / "cases" / "robots" / "planar_2r.toml").read_text()
    assert old in src
    f = tmp_path / name
    f.write_text(src.replace(old, new, 1))
    r = robocheck("eval", str(f), "--q", "0,0")
    assert r.returncode == 2
    assert f"{f}: {needle}" in r.stderr
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_bad_urdf_exits_2_from_the_cli(tmp_path):
    f = tmp_path / "broken.urdf"
    f.write_text("<robot name='x'><link name='a'/><joint name='j' type='helical'><parent link='a'/>"
                 "<child link='b'/></joint><link name='b'/></robot>")
    r = robocheck("eval", str(f), "--q", "0")
    assert r.returncode == 2
    assert "broken.urdf" in r.stderr and "joint[j]" in r.stderr
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1


ENGINES = '''
import numpy as np
from adapters.refmodel_ import RefmodelEngine

class InfGravity(RefmodelEngine):
    """The reference with g(q) of +inf and NaN entries."""
    def gravity(self, q):
        g = np.array(super().gravity(q), dtype=float)
        g[0], g[-1] = np.inf, np.nan
        return g

class Crashes(RefmodelEngine):
    def mass_matrix(self, q):
        raise KeyError("joint_7")

def failing(robot):
    raise RuntimeError("no licence server")
'''


def _with_engines(tmp_path: Path) -> dict[str, str]:
    (tmp_path / "cli_engines.py").write_text(ENGINES)
    return {"PYTHONPATH": f"{tmp_path}:{ROOT}"}


def robocheck_env(*args: str, env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    import os

    return subprocess.run([sys.executable, "-m", "reports.cli", *args], capture_output=True, text=True, cwd=ROOT,
                          timeout=300, env={**os.environ, **env})


def test_eval_writes_non_finite_values_as_null_with_the_reason(tmp_path):
    r = robocheck_env("eval", "planar_3r", "--engine", "cli_engines:InfGravity", "--q", "0.1,0.2,0.3",
                      "--quantities", "g,fk", env=_with_engines(tmp_path))
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout, parse_constant=lambda c: pytest.fail(f"{c} in the JSON"))
    assert out["g"][0] is None and out["g"][2] is None and isinstance(out["g"][1], float)
    assert out["non_finite"] == {"g": "2 of 3 entries not finite (NaN, +inf; JSON has no such numbers): written as "
                                      "null at [[0], [2]]"}
    assert "fk" not in out["non_finite"]


@pytest.mark.parametrize(("engine", "needle"), [
    ("cli_engines:Crashes", "robocheck: error: engine 'cli_engines:Crashes': M (mass_matrix) failed: KeyError: "
                            "'joint_7'"),
    ("cli_engines:failing", "robocheck: error: engine 'cli_engines:failing': building it for planar_3r failed: "
                            "RuntimeError: no licence server"),
])
def test_an_engine_failing_in_eval_exits_1_with_one_line_as_the_error_row_of_run(tmp_path, engine, needle):
    r = robocheck_env("eval", "planar_3r", "--engine", engine, "--q", "0,0,0", "--quantities", "fk,M",
                      env=_with_engines(tmp_path))
    assert r.returncode == 1 and r.stderr.strip() == needle, r.stderr
    assert r.stdout == ""


def test_eval_ee_link_chooses_the_end_effector(tmp_path):
    from cases.catalog import bundled_cases

    ur5 = next(c for c in bundled_cases() if c.name == "ur5")
    r = robocheck("eval", str(ur5.path), "--ee-link", "wrist_2_link", "--q", "0,0,0,0,0", "--quantities", "fk")
    assert r.returncode == 0, r.stderr
    robot = resolve_robot(str(ur5.path), ee_link="wrist_2_link")
    assert json.loads(r.stdout)["n"] == robot.n == 5
    np.testing.assert_allclose(json.loads(r.stdout)["fk"], fk(robot, np.zeros(5)), atol=1e-15)
    assert "end-effector link: 'wrist_2_link'" in r.stderr


def test_engine_factory_checks():
    """What adapters.registry takes as an engine factory (module docstring)."""
    from adapters.registry import NotAnEngine, check_engine, check_factory

    check_factory("m:f", lambda robot: None)
    check_factory("m:f", lambda robot, rotor_model="full": None, ("rotor_model",))
    check_factory("m:f", dict)  # no signature: the call tells
    with pytest.raises(NotAnEngine, match="is a int, not an engine class"):
        check_factory("m:f", 3)
    with pytest.raises(NotAnEngine, match=r"cannot be called as f\(robot, rotor_model=...\)"):
        check_factory("m:f", lambda robot: None, ("rotor_model",))
    with pytest.raises(NotAnEngine, match=r"cannot be called as f\(robot\)"):
        check_factory("m:f", lambda: None)
    with pytest.raises(NotAnEngine, match="returned a list, not an engine"):
        check_engine("m:f", [])

    class OnlyFk:
        def fk(self, q: object) -> None: ...

    check_engine("m:f", OnlyFk())  # the other quantities are "not available"
