"""``robocheck sweep`` (reports/sweep*.py): the property suite at scale, on a real Dask LocalCluster.

The sweep must find the faulty engine's planted identity-violating bugs (the bugs and the
properties that catch them: tests/test_properties_vs_faulty.py, CAUGHT) with counterexamples
shrunk as small as the single-process suite's (MAX_JOINTS) and reproducing commands that
work; give the same robots tried, outcomes and counterexample files on 2 workers as in one
process; let a correct engine pass with every (property, engine) counting N robots; and refuse
bad options with one line, writing nothing.

The engines are ``faulty_engine:Name`` specs: tests/ is on ``sys.path`` here (conftest.py), and
the workers of a LocalCluster start with the client's ``sys.path`` (the sweep checks that every
worker imports every engine before it submits a task). ``tests.faulty_engine`` would not do in
this environment: dartpy installs a package named ``tests`` that shadows the folder.
"""

from __future__ import annotations

import json
import shlex
from pathlib import Path

import pytest
from test_properties_vs_faulty import CAUGHT, MAX_JOINTS

from adapters.pinocchio_ import PinocchioEngine
from cases.properties.harness import PROPERTIES
from refmodel.robot_toml import load_robot_toml
from reports.cli import main as cli_main
from reports.sweep_schedule import Sweep
from reports.sweep_tasks import Task, TaskResult, task_seed

#: faulty engine spec -> its planted bug; each is caught by one of PROPERTIES_CHECKED and
#: must pass the others (CAUGHT says which)
BUGS = {"faulty_engine:WrenchSign": "wrench_sign", "faulty_engine:JacobianWorldFrame": "jacobian_world_frame",
        "faulty_engine:FrictionMissing": "friction_missing", "faulty_engine:GravityAxis": "gravity_axis"}
PROPERTIES_CHECKED = ("virtual_work", "J_is_dFK_dq", "tau_B_qdd_C_qd_g", "base_rotation_invariance")
N, K, SEED = 20, 10, 3


class NoCoriolis(PinocchioEngine):
    """Pinocchio without a Coriolis matrix: the sweep skips Bdot_minus_2C_skew for it."""

    def coriolis_matrix(self, q, qd):
        raise NotImplementedError("this engine has no Coriolis matrix")


def _sweep(out: Path, *extra: str, engines=tuple(BUGS), props=PROPERTIES_CHECKED, robots=N, per_task=K) -> int:
    argv = ["sweep", "--engine", ",".join(engines), "--robots", str(robots), "--per-task", str(per_task),
            "--seed", str(SEED), "--out", str(out), *(["--properties", ",".join(props)] if props else []), *extra]
    return cli_main(argv)


@pytest.fixture(scope="module")
def faulty(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """The same sweep of the faulty engines on 2 local workers and in this process."""
    root = tmp_path_factory.mktemp("sweep")
    runs = {"cluster": root / "cluster", "here": root / "here"}
    assert _sweep(runs["cluster"], "--workers", "2", "--quiet") == 1
    assert _sweep(runs["here"], "--quiet") == 1
    return runs


def _load(out: Path) -> dict:
    return json.loads((out / "sweep.json").read_text(encoding="utf-8"))


def test_cluster_sweep_finds_the_planted_bugs_shrunk(faulty: dict[str, Path], capsys: pytest.CaptureFixture) -> None:
    summary = _load(faulty["cluster"])
    assert summary["settings"]["workers"] == 2 and summary["exit_code"] == 1
    results = {(r["property"], r["engine"]): r for r in summary["results"]}
    assert set(results) == {(p, e) for p in PROPERTIES_CHECKED for e in BUGS}
    caught = []
    for (prop, spec), r in results.items():
        if prop not in CAUGHT[BUGS[spec]]:  # a self-consistent quantity: N robots, no false alarm
            assert (r["outcome"], r["robots"], r["tasks"]) == ("passed", N, N // K), r
            continue
        assert r["outcome"] == "failed", r
        caught.append(BUGS[spec])
        # the first failing task ends the pair: its robots tried stop at the failure
        task = r["failing_task"]
        assert r["tasks"] == task["index"] + 1 and r["robots"] == task["index"] * K + task["robots_to_failure"]
        assert r["replay"]["reproduced"] and r["replay"]["first_failure_at"] == task["robots_to_failure"]
        cx = r["counterexample"]
        robot = load_robot_toml(cx["files"]["robot"])
        assert robot.n <= MAX_JOINTS, f"{spec}: {prop} shrunk to {robot.n} joints"
        assert Path(cx["files"]["robot"]).parent == faulty["cluster"] / "counterexamples"
        assert f"reproduce: {cx['commands'][0]}" in r["message"]
        argv = shlex.split(cx["commands"][0])
        assert argv[:2] == ["robocheck", "eval"]
        capsys.readouterr()
        assert cli_main(argv[1:]) == 0
        printed = json.loads(capsys.readouterr().out)
        assert printed["n"] == robot.n and all(q in printed for q in PROPERTIES[prop].quantities)
    assert sorted(caught) == sorted(BUGS.values())  # each planted bug caught once, by its property
    csv_lines = (faulty["cluster"] / "sweep.csv").read_text(encoding="utf-8").splitlines()
    assert len(csv_lines) == 1 + len(results) and sum(",failed," in line for line in csv_lines) == len(BUGS)


def _comparable(out: Path) -> dict:
    """sweep.json without timings and worker settings, paths relative to ``out``."""
    summary = json.loads((out / "sweep.json").read_text(encoding="utf-8").replace(str(out), "OUT"))
    for r in summary["results"]:
        r.pop("seconds")
        r.get("replay", {}).pop("seconds", None)
    return summary["results"]


def test_two_workers_give_what_one_process_gives(faulty: dict[str, Path]) -> None:
    cluster, here = faulty["cluster"], faulty["here"]
    assert _comparable(cluster) == _comparable(here)
    files = sorted(f.name for f in (cluster / "counterexamples").iterdir())
    assert files == sorted(f.name for f in (here / "counterexamples").iterdir()) and len(files) >= 2 * len(BUGS)
    for name in files:
        a = (cluster / "counterexamples" / name).read_text(encoding="utf-8").replace(str(cluster), "OUT")
        b = (here / "counterexamples" / name).read_text(encoding="utf-8").replace(str(here), "OUT")
        assert a == b, name


def _table(out: str) -> dict[str, list[str]]:
    return {line.split()[0]: line.split()[1:] for line in out.splitlines() if line.startswith("  ")}


def test_a_correct_engine_passes_and_every_pair_counts_n(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    out = tmp_path / "ok"
    n, k = 25, 10  # tasks of 10, 10 and 5 robots
    assert _sweep(out, engines=("pinocchio",), props=(), robots=n, per_task=k) == 0
    captured = capsys.readouterr()
    summary = _load(out)
    assert [r["property"] for r in summary["results"]] == list(PROPERTIES)
    assert all((r["outcome"], r["robots"], r["tasks"]) == ("passed", n, 3) for r in summary["results"])
    # the printed table: a row per property, N robots tried in every cell
    rows = _table(captured.out)
    assert rows.pop("robots") == ["tried", "pinocchio"] and rows == {p: [str(n)] for p in PROPERTIES}
    assert f"{n * len(PROPERTIES)} robots tried" in captured.out and "all hold" in captured.out
    # progress on stderr (not a terminal here): a line per ~10% of the tasks
    progress = [line for line in captured.err.splitlines() if line.startswith("[")]
    assert 8 <= len(progress) <= 12 and progress[-1].startswith("[" + "#" * 30 + f"] {3 * len(PROPERTIES)}/")
    assert list((out / "counterexamples").iterdir()) == []
    assert len((out / "sweep.csv").read_text(encoding="utf-8").splitlines()) == 1 + len(PROPERTIES)


def test_an_engine_without_a_quantity_is_skipped(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    out = tmp_path / "skip"
    assert _sweep(out, "--quiet", engines=("test_sweep:NoCoriolis",), props=("Bdot_minus_2C_skew", "qd_N_qd_zero"),
                  robots=6, per_task=3) == 0
    results = {r["property"]: r for r in _load(out)["results"]}
    skipped = results["Bdot_minus_2C_skew"]
    assert skipped["outcome"] == "skipped" and "Coriolis" in skipped["message"] and skipped["tasks"] == 1
    assert (results["qd_N_qd_zero"]["outcome"], results["qd_N_qd_zero"]["robots"]) == ("passed", 6)
    printed = capsys.readouterr().out
    assert _table(printed)["Bdot_minus_2C_skew"] == ["skip"] and "all hold, 1 skipped" in printed


def test_quiet_prints_no_progress_and_a_sweep_folder_is_reused(tmp_path: Path, capsys) -> None:
    out = tmp_path / "again"
    for _ in range(2):  # the second run replaces the first's files
        assert _sweep(out, "--quiet", engines=("pinocchio",), props=("J_is_dFK_dq",), robots=3, per_task=2) == 0
        assert capsys.readouterr().err == ""
    assert sorted(p.name for p in out.iterdir()) == ["counterexamples", "sweep.csv", "sweep.json"]


def test_seeds_depend_on_the_property_and_task_only() -> None:
    sweep = Sweep(["J_is_dFK_dq", "virtual_work"], ["pinocchio", "mujoco"], 25, 10, 7, "built")
    tasks = list(sweep.tasks())
    assert [(t.prop, t.spec, t.index, t.robots) for t in tasks[:4]] == [
        ("J_is_dFK_dq", "pinocchio", 0, 10), ("J_is_dFK_dq", "mujoco", 0, 10),
        ("virtual_work", "pinocchio", 0, 10), ("virtual_work", "mujoco", 0, 10)]
    assert [t.robots for t in tasks if (t.prop, t.spec) == ("J_is_dFK_dq", "mujoco")] == [10, 10, 5]
    by = {(t.prop, t.spec, t.index): t.seed for t in tasks}
    assert by[("J_is_dFK_dq", "pinocchio", 1)] == by[("J_is_dFK_dq", "mujoco", 1)] == task_seed(7, "J_is_dFK_dq", 1)
    assert len({by[("J_is_dFK_dq", "pinocchio", i)] for i in range(3)} | {by[("virtual_work", "mujoco", 0)]}) == 4
    assert task_seed(8, "J_is_dFK_dq", 1) != task_seed(7, "J_is_dFK_dq", 1)


def test_the_first_failing_task_decides_whatever_the_finishing_order() -> None:
    sweep = Sweep(["J_is_dFK_dq"], ["e"], 50, 10, 0, "built")
    pair = sweep.pairs[("J_is_dFK_dq", "e")]

    def result(index: int, outcome: str, robots: int = 10) -> TaskResult:
        return TaskResult(Task("J_is_dFK_dq", "e", "built", index, 10, 0), robots, outcome)  # type: ignore[arg-type]

    assert sweep.record(result(3, "failed", 4))  # finishes first
    assert [t.index for t in sweep.tasks()] == [0, 1, 2, 3]  # task 4 is not wanted any more
    assert not sweep.record(result(4, "passed"))  # was in flight: not counted
    sweep.record(result(0, "passed"))
    assert sweep.record(result(1, "failed", 7))  # an earlier failure takes over
    assert not sweep.record(result(2, "failed"))
    assert pair.done() and pair.first_bad == 1 and [r.robots for r in pair.counted()] == [10, 7]


@pytest.mark.parametrize("argv, needle", [
    (["--engine", "nosuchengine"], "unknown engine"),
    (["--engine", "pinocchio", "--properties", "J_is_dFK_dq,nope"], "unknown property 'nope'"),
    (["--engine", "pinocchio", "--robots", "0"], "--robots"),
    (["--engine", "pinocchio", "--robots", "-3"], "--robots"),
    (["--engine", "pinocchio", "--robots", "many"], "--robots"),
    (["--engine", "pinocchio", "--per-task", "0"], "--per-task"),
    (["--engine", "pinocchio", "--seed", "-1"], "--seed"),
    (["--engine", "pinocchio", "--workers", "2", "--scheduler", "tcp://127.0.0.1:9"], "give one"),
    (["--engine", "pinocchio", "--workers", "0"], "--workers"),
    (["--engine", "pinocchio", "--build", "both"], "--build"),
    (["--engine", "pinocchio,"], "empty engine"),
    (["--robots", "5"], "--engine"),
])
def test_bad_options_exit_2_with_one_line_and_write_nothing(argv, needle, tmp_path, capsys) -> None:
    out = tmp_path / "sweep"
    full = ["sweep", *(["--robots", "5"] if "--robots" not in argv else []), *argv, "--out", str(out)]
    try:
        rc = cli_main(full)
    except SystemExit as e:  # argparse's own refusals
        rc = e.code
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and needle in err, err
    assert not out.exists()


@pytest.mark.parametrize("make", ["file", "other_files", "under_a_file"])
def test_an_out_that_cannot_hold_a_sweep_is_refused(make, tmp_path, capsys) -> None:
    out = tmp_path / "sweep"
    if make == "file":
        out.write_text("mine")
    elif make == "other_files":
        out.mkdir()
        (out / "notes.txt").write_text("mine")
    else:
        (tmp_path / "f").write_text("mine")
        out = tmp_path / "f" / "sweep"
    before = sorted(str(p) for p in tmp_path.rglob("*"))
    assert cli_main(["sweep", "--engine", "pinocchio", "--robots", "2", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--out" in err, err
    assert sorted(str(p) for p in tmp_path.rglob("*")) == before


def test_a_seed_draws_the_same_robots_whatever_the_process_imported(tmp_path: Path, monkeypatch) -> None:
    """Hypothesis mines "local constants" from every non-library module imported in the process
    and draws them now and then: a worker and the client, which import different modules, drew
    different robots from one seed. Under process_independent() they draw the same."""
    import importlib
    import sys

    from hypothesis import given, settings
    from hypothesis import seed as with_seed

    from cases.properties import harness
    from reports.sweep_tasks import process_independent

    def draw(independent: bool) -> list[str]:
        seen: list[str] = []

        @with_seed(12345)
        @settings(max_examples=15, database=None, deadline=None, phases=[__import__("hypothesis").Phase.generate])
        @given(case=harness.cases("B_symmetric_positive_definite"))
        def body(case) -> None:
            seen.append(repr(case))

        if independent:
            with process_independent():
                body()
        else:
            body()
        return seen

    before, before_any = draw(True), draw(False)
    # a newly imported local module full of plausible robot numbers (lengths, masses, angles)
    (tmp_path / "my_robot_constants.py").write_text(
        "VALUES = [" + ", ".join(f"{0.0137 * k + 0.00123:.5f}" for k in range(1, 400)) + "]\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    importlib.import_module("my_robot_constants")
    try:
        assert draw(True) == before
        assert draw(False) != before_any  # what the context removes (if this fails, Hypothesis changed)
    finally:
        sys.modules.pop("my_robot_constants", None)
