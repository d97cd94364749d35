"""`robocheck run`: the main job end to end (exit codes, outputs, JUnit, resume)."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from adapters.registry import available_engines
from reports.run import run, settings_from

ROOT = Path(__file__).resolve().parents[1]


def robocheck(*args: str, env_extra: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, **(env_extra or {})}
    return subprocess.run([sys.executable, "-m", "reports.cli", *args], capture_output=True, text=True,
                          cwd=ROOT, timeout=600, env=env)


def test_run_of_correct_engines_exits_0_and_writes_every_output(tmp_path):
    out = tmp_path / "rep"
    r = robocheck("run", "--robots", "planar_2r_rotors,stanford_arm,ur5", "--n", "30", "--out", str(out))
    assert r.returncode == 0, r.stdout + r.stderr
    for name in ("results.csv", "summary.json", "junit.xml", "index.html", "report.css", "run.json"):
        assert (out / name).is_file(), name
    df = pd.read_csv(out / "results.csv")
    assert set(df.columns) >= {"robot", "engine", "quantity", "sample", "abs_err", "rel_err", "verdict", "seed"}
    assert set(df.engine) >= set(available_engines()) - {"refmodel"}
    assert (df.verdict != "discrepancy").all()
    # planar_2r_rotors has rotors: the full-minus-armature difference is reported, sized, never a discrepancy
    md = df[(df.verdict == "modelling difference") & (df.robot == "planar_2r_rotors")]
    assert set(md.quantity) >= {"M", "tau"} and md.rel_err.max() > 1e-3
    assert "all agree" in r.stdout


def test_faulty_engine_exits_1_and_the_bug_is_named_in_report_and_junit(tmp_path):
    out = tmp_path / "rep"
    r = robocheck("run", "--robots", "puma560", "--engines", "refmodel,faulty_engine:ComAtBodyOrigin",
                  "--n", "20", "--out", str(out), env_extra={"PYTHONPATH": str(ROOT / "tests")})
    assert r.returncode == 1, r.stdout + r.stderr
    junit = (out / "junit.xml").read_text()
    assert "<failure" in junit and "link 2 centre of mass" in junit
    assert "link 2 centre of mass" in (out / "index.html").read_text()


@pytest.mark.parametrize(("args", "needle"), [
    (("--robots", "nope.toml"), "nope.toml: file: no such file"),
    (("--engines", "nosuch"), "unknown engine 'nosuch'"),
    (("--n", "0"), "--n: must be >= 1"),
    (("--quantities", "fk,zz"), "--quantities: unknown quantity 'zz'"),
])
def test_bad_input_exits_2_and_writes_nothing(tmp_path, args, needle):
    out = tmp_path / "rep"
    r = robocheck("run", *args, "--out", str(out))
    assert r.returncode == 2
    assert needle in r.stderr and "Traceback" not in r.stderr
    assert not out.exists()


def _interrupted_copy(full, dest, done: int) -> None:
    """``dest``: the folder of the run in ``full`` as a kill after its first ``done`` robots leaves
    it (run.json and those parts, no result files)."""
    import shutil

    (dest / "parts").mkdir(parents=True)
    shutil.copy2(full / "run.json", dest / "run.json")
    for i in range(done):
        for suffix in (".csv", ".json"):
            shutil.copy2(full / "parts" / f"{i:03d}{suffix}", dest / "parts" / f"{i:03d}{suffix}")


def test_resume_after_interruption_gives_the_same_results(tmp_path):
    settings = settings_from(["planar_2r", "scara", "deluca_2r"], None, 15, 7, None, 1e-8, "armature")
    full = tmp_path / "full"
    run(settings, full, html=False)
    part = tmp_path / "part"
    _interrupted_copy(full, part, 1)  # only the first robot's part was written before the kill
    kept = (part / "parts" / "000.csv").stat().st_mtime_ns
    run(settings, part, resume=True, html=False)
    assert (part / "parts" / "000.csv").stat().st_mtime_ns == kept  # not recomputed
    assert (full / "results.csv").read_bytes() == (part / "results.csv").read_bytes()


def _damage_truncate(parts):
    data = (parts / "001.csv").read_bytes()
    (parts / "001.csv").write_bytes(data[: len(data) // 2])


def _damage_garbage_csv(parts):
    (parts / "001.csv").write_bytes(b"robot,engine\nnot,a part\n")


def _damage_same_size(parts):  # one digit changed: same size, another checksum
    data = bytearray((parts / "001.csv").read_bytes())
    k = data.index(b"e-")
    data[k - 1] = ord("7") if data[k - 1] != ord("7") else ord("3")
    (parts / "001.csv").write_bytes(bytes(data))


def _damage_notes(parts):
    (parts / "001.json").write_text("{ not json")


def _damage_swapped(parts):  # robot 1's files hold robot 2's part
    for suffix in (".csv", ".json"):
        (parts / f"001{suffix}").write_bytes((parts / f"002{suffix}").read_bytes())


def _damage_other_settings(parts):  # a part of the same robot from a run with another seed
    other = parts.parent.parent / "other"
    run(settings_from(["planar_2r", "scara", "deluca_2r"], ["pinocchio"], 6, 99, None, 1e-8, "armature", "built"),
        other, html=False)
    for suffix in (".csv", ".json"):
        (parts / f"001{suffix}").write_bytes((other / "parts" / f"001{suffix}").read_bytes())


def _damage_no_record(parts):  # a part written without the integrity record (an older robocheck)
    notes = json.loads((parts / "001.json").read_text())
    del notes["part"]
    (parts / "001.json").write_text(json.dumps(notes))


@pytest.mark.parametrize("damage", [_damage_truncate, _damage_garbage_csv, _damage_same_size, _damage_notes,
                                    _damage_swapped, _damage_other_settings, _damage_no_record],
                         ids=lambda f: f.__name__[8:])
def test_resume_recomputes_a_damaged_part_and_gives_the_uninterrupted_results(tmp_path, damage, capsys):
    """A resumed run keeps only intact parts of this run's robots: a truncated, corrupt, swapped
    or foreign part is recomputed (with a note naming it), never assembled into a wrong table."""
    settings = settings_from(["planar_2r", "scara", "deluca_2r"], ["pinocchio"], 6, 3, None, 1e-8, "armature",
                             "built")
    full = tmp_path / "full"
    run(settings, full, html=False)
    out = tmp_path / "resumed"
    _interrupted_copy(full, out, 3)
    damage(out / "parts")
    capsys.readouterr()
    run(settings, out, resume=True, html=False)
    assert f"{out / 'parts'}/001." in capsys.readouterr().err
    assert (full / "results.csv").read_bytes() == (out / "results.csv").read_bytes()
    assert (full / "parts" / "001.csv").read_bytes() == (out / "parts" / "001.csv").read_bytes()


def test_resume_with_other_settings_is_refused(tmp_path):
    out = tmp_path / "rep"
    run(settings_from(["planar_2r"], None, 5, 1, None, 1e-8, "armature"), out, html=False)
    r = robocheck("run", "--robots", "planar_2r", "--n", "6", "--seed", "1", "--out", str(out), "--resume")
    assert r.returncode == 2 and "settings" in r.stderr


def test_killed_run_resumed_equals_uninterrupted_run(tmp_path):
    """A real interruption: SIGKILL once the first robot is written, then --resume."""
    import time

    # the two engines built in, in both build modes (the others' known bugs would make the run exit 1)
    args = ["run", "--robots", "puma560,panda,xarm7,ur5,kinova", "--engines", "pinocchio,mujoco", "--n", "300",
            "--seed", "5"]
    full = tmp_path / "full"
    assert robocheck(*args, "--out", str(full)).returncode == 0
    out = tmp_path / "killed"
    proc = subprocess.Popen([sys.executable, "-m", "reports.cli", *args, "--out", str(out)], cwd=ROOT,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 300
    while not (out / "parts" / "000.csv").exists() and time.time() < deadline and proc.poll() is None:
        time.sleep(0.005)
    proc.kill()
    proc.wait()
    written = sorted(p.name for p in (out / "parts").glob("*.csv"))
    assert not (out / "results.csv").exists() or len(written) == 5  # killed before the end (or it won the race)
    r = robocheck(*args, "--out", str(out), "--resume")
    assert r.returncode == 0, r.stderr
    pd.testing.assert_frame_equal(pd.read_csv(full / "results.csv"), pd.read_csv(out / "results.csv"))


def test_robots_with_the_same_file_name_keep_their_own_rows(tmp_path):
    """Two files named arm.toml in different folders and a third one named like a bundled robot
    are three robots of the run, not two: labels arm, arm-2, planar_2r, planar_2r-2."""
    from cases.catalog import bundled_cases

    source = next(c for c in bundled_cases() if c.name == "planar_3r").path
    a, b, c = tmp_path / "a" / "arm.toml", tmp_path / "b" / "arm.toml", tmp_path / "c" / "planar_2r.toml"
    for f in (a, b, c):
        f.parent.mkdir()
        f.write_text(Path(source).read_text())
    out = tmp_path / "rep"
    summary = run(settings_from([str(a), str(b), "planar_2r", str(c)], ["pinocchio"], 5, 0, None, 1e-8,
                                "armature"), out)
    df = pd.read_csv(out / "results.csv")
    assert list(dict.fromkeys(df.robot)) == ["arm", "arm-2", "planar_2r", "planar_2r-2"]
    assert df.groupby(["robot", "engine", "build", "quantity"]).size().eq(5).all()  # 5 samples each, none merged
    assert set(df.build) == {"built", "native"}
    assert len({c["robot"] for c in summary["cells"]}) == 4
    assert len(list(out.glob("robot-*.html"))) == 4


def test_matrix_group_ids_number_groups_as_pandas_groupby():
    """reports.rows.group_ids (from category codes) against groupby(sort=False).ngroup(), the
    independent numbering, on str and categorical columns with NaN-free random labels."""
    import numpy as np

    from reports.rows import group_ids

    rng = np.random.default_rng(0)
    df = pd.DataFrame({"robot": rng.choice(["a", "b", "c,d"], 5000), "engine": rng.choice(["p", "m"], 5000),
                       "quantity": rng.choice(list("MCJgT"), 5000)})
    expected = df.groupby(["robot", "engine", "quantity"], sort=False).ngroup().to_numpy()
    assert (group_ids(df, ("robot", "engine", "quantity")) == expected).all()
    assert (group_ids(df.astype("category"), ("robot", "engine", "quantity")) == expected).all()


def test_engine_traits_name_what_an_engine_derives_for_any_factory():
    """summary.json's ``engines``: the derived quantities (method names mapped to the rows'
    quantities), the rotor models and the class, for built-in and module:attribute engines, and
    for a factory that declares nothing."""
    from reports.summary import engine_traits

    assert engine_traits("mujoco") == {"derived": ["C"], "rotor_models": ["armature"],
                                       "class": "adapters.mujoco_.MujocoEngine"}
    assert engine_traits("pinocchio")["derived"] == []
    # tests/ is on the path of the tests (faulty_engine.py, layout_engines.py)
    assert engine_traits("layout_engines:RefmodelWithCoriolisFromBias")["derived"] == ["C"]
    assert engine_traits("layout_engines:plain_factory") == {
        "derived": [], "rotor_models": ["armature"], "class": "layout_engines.plain_factory"}
    gone = engine_traits("no_such_module_here:Engine")
    assert gone["class"] is None and "no_such_module_here" in gone["error"]


PLUGINS = '''
import numpy as np
from adapters.refmodel_ import RefmodelEngine

class NanMass(RefmodelEngine):
    """The reference with B(q) all NaN."""
    def mass_matrix(self, q):
        return np.full(np.shape(super().mass_matrix(q)), np.nan)

def not_an_engine(robot):
    return {"robot": robot.name}

def failing(robot):
    raise RuntimeError("no licence server")
'''


@pytest.fixture
def plugins(tmp_path, monkeypatch):
    """A module ``run_plugins`` of engines for the tests (NanMass, not_an_engine, failing)."""
    import sys

    (tmp_path / "run_plugins.py").write_text(PLUGINS)
    monkeypatch.syspath_prepend(str(tmp_path))
    yield "run_plugins"
    sys.modules.pop("run_plugins", None)


def test_summary_json_writes_non_finite_values_as_null_with_the_reason(tmp_path, plugins):
    """An engine returning NaN gives infinite errors: summary.json (strict JSON, no NaN or
    Infinity) has null there, and non_finite names each such value."""
    out = tmp_path / "rep"
    summary = run(settings_from(["planar_2r"], [f"{plugins}:NanMass"], 3, 0, ["M"], 1e-8, "armature", "built"), out,
                  html=False)
    cell = next(c for c in summary["cells"] if c["engine"] == f"{plugins}:NanMass" and c["quantity"] == "M")
    assert cell["worst_rel_err"] == float("inf") and cell["verdict"] == "discrepancy"
    text = (out / "summary.json").read_text()
    written = json.loads(text, parse_constant=lambda c: pytest.fail(f"{c} in summary.json"))
    k = summary["cells"].index(cell)
    assert written["cells"][k]["worst_rel_err"] is None
    assert written["non_finite"][f"cells[{k}].worst_rel_err"].startswith("inf (not a JSON number")
    def refuse(constant: str) -> None:
        pytest.fail(f"{constant} in a part's notes")

    for part in (out / "parts").glob("*.json"):
        json.loads(part.read_text(), parse_constant=refuse)


def test_a_plugin_that_returns_no_engine_is_refused_before_anything_is_written(tmp_path, plugins):
    from adapters.registry import NotAnEngine

    with pytest.raises(NotAnEngine, match=r"'run_plugins:not_an_engine' returned a dict, not an engine"):
        settings_from(["planar_2r"], [f"{plugins}:not_an_engine"], 3, 0, None, 1e-8, "armature", "built")


def test_a_plugin_that_raises_when_built_is_an_error_row_of_the_run(tmp_path, plugins):
    out = tmp_path / "rep"
    summary = run(settings_from(["planar_2r"], [f"{plugins}:failing"], 3, 0, ["M"], 1e-8, "armature", "built"), out,
                  html=False)
    cell = next(c for c in summary["cells"] if c["engine"] == f"{plugins}:failing")
    assert cell["verdict"] == "error" and cell["message"] == "RuntimeError: no licence server"


@pytest.mark.parametrize(("robots", "engines", "quantities", "needle"), [
    (["planar_2r", "planar_2r"], ["pinocchio"], None, "robots: 'planar_2r' given twice"),
    (["planar_2r"], ["pinocchio", "pinocchio"], None, "--engines: 'pinocchio' given twice"),
    (["planar_2r"], ["pinocchio"], ["M", "M"], "--quantities: 'M' given twice"),
    ([], ["pinocchio"], None, "robots: no robot given"),
    (["planar_2r"], [], None, "--engines: no engine given"),
    (["planar_2r"], ["pinocchio"], [], "--quantities: empty list"),
])
def test_settings_refuse_empty_lists_and_names_given_twice(robots, engines, quantities, needle):
    from refmodel.errors import RobocheckError

    with pytest.raises(RobocheckError, match=re.escape(needle)):
        settings_from(robots, engines, 3, 0, quantities, 1e-8, "armature", "built")


def test_the_same_file_given_by_two_paths_is_one_robot(tmp_path):
    from cases.catalog import bundled_cases
    from refmodel.errors import RobocheckError

    source = next(c for c in bundled_cases() if c.name == "planar_3r").path
    f = tmp_path / "arm.toml"
    f.write_text(Path(source).read_text())
    (tmp_path / "sub").mkdir()
    with pytest.raises(RobocheckError, match="are the same robot"):
        settings_from([str(f), str(tmp_path / "sub" / ".." / "arm.toml")], ["pinocchio"], 3, 0, None, 1e-8,
                      "armature")


def test_seed_limits():
    from refmodel.errors import RobocheckError

    for seed in (0, 2**32 - 1):
        assert settings_from(["planar_2r"], ["pinocchio"], 2, seed, None, 1e-8, "armature").seed == seed
    for seed in (-1, 2**32, 2**64):
        with pytest.raises(RobocheckError, match=r"--seed: must be an integer from 0 to 4294967295"):
            settings_from(["planar_2r"], ["pinocchio"], 2, seed, None, 1e-8, "armature")


def test_a_fresh_run_deletes_only_part_files_of_its_folder(tmp_path):
    out = tmp_path / "rep"
    settings = settings_from(["planar_2r"], ["pinocchio"], 2, 0, ["fk"], 1e-8, "armature", "built")
    run(settings, out, html=False)
    (out / "parts" / "my-notes.txt").write_text("mine")
    (out / "parts" / "007.csv").write_text("a stale part")
    run(settings, out, html=False)
    assert (out / "parts" / "my-notes.txt").read_text() == "mine"
    assert sorted(p.name for p in (out / "parts").iterdir()) == ["000.csv", "000.json", "my-notes.txt"]


def test_robots_as_arguments_equal_robots_given_with_the_option(tmp_path):
    a = robocheck("run", "planar_2r", "--engines", "pinocchio", "scara", "--build", "built", "--n", "3",
                  "--quantities", "fk,M", "--out", str(tmp_path / "a"))  # robots before and after options
    b = robocheck("run", "--robots", "planar_2r,scara", "--engines", "pinocchio", "--build", "built", "--n", "3",
                  "--quantities", "fk,M", "--out", str(tmp_path / "b"))
    assert a.returncode == b.returncode == 0, a.stderr + b.stderr
    assert (tmp_path / "a" / "results.csv").read_bytes() == (tmp_path / "b" / "results.csv").read_bytes()


def test_ee_link_chooses_the_end_effector_of_every_urdf_robot_given_as_a_path(tmp_path):
    """--ee-link: the run checks the robot loaded with that link (run.json records it; a run
    without it writes no ee_link key, as before); bundled robots keep their own."""
    from adapters.refmodel_ import RefmodelEngine
    from cases.catalog import bundled_cases
    from refmodel.loading import load_robot

    ur5 = next(c for c in bundled_cases() if c.name == "ur5")
    settings = settings_from([str(ur5.path), "planar_2r"], ["pinocchio"], 3, 0, ["fk"], 1e-8, "armature", "built",
                             ee_link="wrist_2_link")
    out = tmp_path / "rep"
    summary = run(settings, out, html=False)
    assert json.loads((out / "run.json").read_text())["ee_link"] == "wrist_2_link"
    assert "end-effector link: 'wrist_2_link'" in summary["robot_notes"][0]["notes"]
    assert not any("wrist_2_link" in n for n in summary["robot_notes"][1]["notes"])
    df = pd.read_csv(out / "results.csv")
    assert (df.verdict == "agrees").all() and len(set(df.robot)) == 2
    chosen, default = load_robot(ur5.path, ee_link="wrist_2_link"), load_robot(ur5.path)
    assert chosen.n < default.n  # wrist_2_link ends the chain before the last joints
    assert not np.allclose(RefmodelEngine(chosen).fk(np.zeros(chosen.n)), RefmodelEngine(default).fk(np.zeros(6)))
    assert "ee_link" not in settings_from(["planar_2r"], ["pinocchio"], 3, 0, None, 1e-8, "armature").to_json()


def test_memory_budget_from_the_environment_and_the_largest_n_that_fits(monkeypatch):
    """ROBOCHECK_MEMORY_BUDGET sets the budget; a refused run names the estimate, the budget and
    the largest --n whose estimate fits (and that --n passes)."""
    from reports import budget as bd

    assert bd.parse_bytes("12GiB") == 12 << 30 and bd.parse_bytes("500 MB") == 500_000_000
    assert bd.parse_bytes("1e9") == 10**9 and bd.parse_bytes("64kib") == 65536
    for bad in ("", "-1GiB", "0", "12 parsecs", "GiB"):
        with pytest.raises(bd.RobocheckError, match="ROBOCHECK_MEMORY_BUDGET: expected a positive size"):
            bd.parse_bytes(bad)
    # a run is checked one chunk of 1000 states at a time: what grows with N is what is kept of
    # the chunks done (their digests, the rows the report shows), ~50 MiB per million states here
    monkeypatch.setenv("ROBOCHECK_MEMORY_BUDGET", "50MiB")
    assert bd.memory_budget() == (50 << 20, "ROBOCHECK_MEMORY_BUDGET=50MiB")  # pytest runs without ulimit -v
    with pytest.raises(bd.MemoryBudgetExceeded) as refused:
        settings_from(["panda"], ["pinocchio"], 1_000_000, 0, None, 1e-8, "armature", "built")
    msg = str(refused.value)
    assert "--n: 1000000 states of panda (7 joints) x 1 engine model x 11 quantities need about" in msg
    assert "above the budget of 50 MiB (ROBOCHECK_MEMORY_BUDGET=50MiB)" in msg
    fit = int(re.search(r"at most --n (\d+) fits", msg).group(1))
    settings_from(["panda"], ["pinocchio"], fit, 0, None, 1e-8, "armature", "built")
    with pytest.raises(bd.MemoryBudgetExceeded):
        settings_from(["panda"], ["pinocchio"], fit + 1, 0, None, 1e-8, "armature", "built")


def test_memory_estimates_grow_with_what_is_asked():
    from reports import budget as bd
    from reports.crosscheck import ALL_QUANTITIES

    one = bd.robot_run_bytes(7, 1000, ALL_QUANTITIES, ["mujoco"], 1)
    assert bd.robot_run_bytes(7, 500, ALL_QUANTITIES, ["mujoco"], 1) < one
    # one chunk (1000 states) at a time: the peak of checking stops growing, what is kept does not
    assert bd.robot_run_bytes(7, 10**6, ALL_QUANTITIES, ["mujoco"], 1) == one
    assert bd.kept_bytes(10**6, ALL_QUANTITIES, 1) > 10 * bd.kept_bytes(10**3, ALL_QUANTITIES, 1)
    assert bd.robot_run_bytes(7, 1000, ALL_QUANTITIES, ["mujoco"], 2) > one
    assert bd.robot_run_bytes(14, 1000, ALL_QUANTITIES, ["mujoco"], 1) > one
    assert bd.robot_run_bytes(7, 1000, ("fk",), ["mujoco"], 1) < one
    # Pinocchio's Data holds n^3 tensors: 4.0 GiB measured for one model of n = 400 (two copies)
    assert 3.5 * 2**30 < bd.model_bytes("pinocchio", 400, batched=False) < 5 * 2**30
    assert bd.eval_bytes(5000, ("M",), "refmodel") > bd.eval_bytes(5000, ("fk", "J"), "refmodel") * 10
