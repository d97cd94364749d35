"""robocheck run on a real Dask cluster (reports/distributed.py): the same bytes as a single
process, a worker killed mid-task survived, a client killed mid-run resumed.

Every comparison is with a single-process run of the same settings, computed here: the
cluster changes where the robots are checked, never what is found."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

pytest.importorskip("distributed")

from reports.run import run, settings_from

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = ["planar_2r", "puma560", "stanford_arm", "panda"]
ENGINES = ["pinocchio", "mujoco"]


def _settings(n: int = 40):
    return settings_from(ROBOTS, ENGINES, n, 7, None, 1e-8, "armature", "both")


@pytest.fixture(scope="module")
def single(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("single") / "rep"
    run(_settings(), out, html=False)
    return out


def _same_results(a: Path, b: Path) -> None:
    assert (a / "results.csv").read_bytes() == (b / "results.csv").read_bytes()
    for i in range(len(ROBOTS)):
        assert (a / "parts" / f"{i:03d}.csv").read_bytes() == (b / "parts" / f"{i:03d}.csv").read_bytes()
    assert (a / "junit.xml").read_bytes() != b"" and (b / "junit.xml").read_bytes() != b""


def test_two_local_workers_give_the_same_bytes(single: Path, tmp_path: Path) -> None:
    out = tmp_path / "rep"
    run(_settings(), out, html=False, workers=2)
    _same_results(single, out)


def test_a_killed_worker_loses_nothing(single: Path, tmp_path: Path) -> None:
    from distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                           silence_logs=50)
    watcher = Client(cluster)
    out = tmp_path / "rep"
    errors: list[BaseException] = []

    def go() -> None:
        try:
            run(_settings(n=400), out, html=False, scheduler=cluster.scheduler_address)
        except BaseException as e:  # reported below
            errors.append(e)

    t = threading.Thread(target=go)
    t.start()
    killed = None
    try:
        deadline = time.monotonic() + 120
        while killed is None and time.monotonic() < deadline and t.is_alive():
            busy = [w for w, keys in watcher.processing().items() if keys]
            if busy:
                pid = watcher.run(os.getpid, workers=[busy[0]])[busy[0]]
                os.kill(pid, signal.SIGKILL)  # the worker process dies mid-task
                killed = pid
            time.sleep(0.05)
        t.join(timeout=600)
    finally:
        watcher.close()
        cluster.close()
    assert killed is not None, "no task was seen running: nothing was killed"
    with pytest.raises(ProcessLookupError):
        os.kill(killed, 0)
    assert not errors, errors
    assert not t.is_alive()
    single400 = tmp_path / "single400"
    run(_settings(n=400), single400, html=False)
    _same_results(single400, out)


def test_resume_after_the_client_is_killed(single: Path, tmp_path: Path) -> None:
    out = tmp_path / "rep"
    argv = [sys.executable, "-m", "reports.cli", "run", *ROBOTS, "--engines", ",".join(ENGINES), "--n", "40",
            "--seed", "7", "--out", str(out), "--workers", "2"]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    p = subprocess.Popen(argv, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                         start_new_session=True)
    try:
        deadline = time.monotonic() + 180
        while time.monotonic() < deadline and p.poll() is None:
            if list((out / "parts").glob("*.json")) and not (out / "results.csv").exists():
                break
            time.sleep(0.02)
        assert p.poll() is None, "the run finished before it could be killed"
        os.killpg(p.pid, signal.SIGKILL)  # the client and its local cluster die
        p.wait(timeout=30)
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
    kept = sorted(f.name for f in (out / "parts").glob("*.csv"))
    assert kept and not (out / "results.csv").exists()
    before = {name: (out / "parts" / name).stat().st_mtime_ns for name in kept}
    r = subprocess.run([*argv, "--resume"], env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode in (0, 1), r.stderr[-2000:]
    _same_results(single, out)
    # the parts the killed client had written were kept, not recomputed
    assert {name: (out / "parts" / name).stat().st_mtime_ns for name in kept} == before


@pytest.mark.parametrize("argv, needle", [
    (["--workers", "0"], "--workers"),
    (["--workers", "2", "--scheduler", "tcp://127.0.0.1:9"], "give one"),
    (["--scheduler", "tcp://127.0.0.1:9"], "cannot connect"),
])
def test_bad_cluster_options_write_nothing(tmp_path: Path, argv: list[str], needle: str) -> None:
    out = tmp_path / "rep"
    r = subprocess.run([sys.executable, "-m", "reports.cli", "run", "planar_2r", "--engines", "pinocchio", "--n", "5",
                        "--out", str(out), *argv], env={**os.environ, "PYTHONPATH": str(ROOT)},
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and needle in r.stderr, r.stderr
    assert not out.exists()


def test_one_robot_of_many_chunks_is_spread_over_the_workers(tmp_path: Path) -> None:
    """A run of one robot and 3 chunks of states: one task per chunk, each on some worker, and the
    same bytes (parts, results.csv, the summary's cells) as in one process."""
    import json

    settings = settings_from(["panda"], ENGINES, 2300, 3, None, 1e-8, "armature", "built")
    run(settings, tmp_path / "one", html=False)
    run(settings, tmp_path / "two", html=False, workers=2)
    names = sorted(p.name for p in (tmp_path / "one" / "parts").glob("*.csv"))
    assert names == ["000-0000.csv", "000-0001.csv", "000-0002.csv"]
    for name in names:
        assert (tmp_path / "one" / "parts" / name).read_bytes() == (tmp_path / "two" / "parts" / name).read_bytes()
    assert (tmp_path / "one" / "results.csv").read_bytes() == (tmp_path / "two" / "results.csv").read_bytes()
    a, b = (json.loads((tmp_path / k / "summary.json").read_text()) for k in ("one", "two"))
    assert a["cells"] == b["cells"] and a["robot_notes"] == b["robot_notes"]
