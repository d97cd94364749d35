"""The states of a run in chunks (reports/chunks.py), parts per chunk, the summary merged from
the parts' digests, and the Parquet format (reports/parts.py).

Expected values come from the definitions (a run of one chunk is sample_states(robot, N,
seed); chunk c >= 1 is seeded by SeedSequence([seed, c])), from identities (the digest of
all rows equals the merge of the parts' digests; a run of N > 1000 states has the run of
1000 states as its first chunk; CSV and Parquet hold the same rows; one process and a Dask
cluster write the same bytes), never from the code's own output copied in.
"""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from cases.catalog import resolve_robot
from refmodel.sampling import sample_states
from refmodel.state import PARTS
from reports import run as run_mod
from reports.chunks import STATE_CHUNK, chunk_range, chunk_seed, n_chunks, run_states, state_at
from reports.parts import load_parts
from reports.robot_notes import merge_chunk_notes
from reports.rows import LABEL_COLUMNS, concat_rows
from reports.summary import digest, merge_digests

N = 2 * STATE_CHUNK + 300  # three chunks, the last one short
ROBOTS = ["planar_2r", "scara"]
ENGINES = ["faulty_engine:CoriolisSign", "pinocchio"]  # discrepancies (C, tau, qdd) and agreement


def _run(out: Path, n: int = N, fmt: str = "csv", **kw) -> dict:
    settings = run_mod.settings_from(ROBOTS, ENGINES, n, 11, None, 1e-8, "armature", "built", fmt=fmt)
    with contextlib.redirect_stderr(io.StringIO()):
        return run_mod.run(settings, out, **kw)


@pytest.fixture(scope="module")
def csv_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("csv") / "rep"
    _run(out)
    return out


@pytest.fixture(scope="module")
def parquet_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("pq") / "rep"
    _run(out, fmt="parquet")
    return out


def _same_state(a, b) -> None:
    for p in PARTS:
        np.testing.assert_array_equal(getattr(a, p), getattr(b, p))


# ------------------------------------------------------------------------------ the states


def test_a_run_of_at_most_one_chunk_keeps_its_states() -> None:
    robot = resolve_robot("panda")
    for n in (1, 700, STATE_CHUNK):
        assert n_chunks(n) == 1
        _same_state(run_states(robot, n, 5), sample_states(robot, n, 5))


def test_the_first_chunk_of_any_run_is_the_run_of_one_chunk() -> None:
    robot = resolve_robot("puma560")
    states = run_states(robot, N, 3)
    assert len(states) == N and n_chunks(N) == 3 and chunk_range(N, 2) == (2 * STATE_CHUNK, N)
    first = sample_states(robot, STATE_CHUNK, 3)
    _same_state(run_states(robot, N, 3, upto=STATE_CHUNK), first)
    np.testing.assert_array_equal(states.q[:STATE_CHUNK], first.q)
    # later chunks: sample_states with the chunk's own seed, not a continuation of the first stream
    second = sample_states(robot, STATE_CHUNK, int(np.random.SeedSequence([3, 1]).generate_state(1, np.uint32)[0]))
    np.testing.assert_array_equal(states.qd[STATE_CHUNK:2 * STATE_CHUNK], second.qd)
    assert not np.array_equal(states.q[STATE_CHUNK:2 * STATE_CHUNK], first.q)
    for k in (0, STATE_CHUNK - 1, STATE_CHUNK, N - 1):
        one = state_at(robot, N, 3, k)
        for p in PARTS:
            np.testing.assert_array_equal(getattr(one, p), getattr(states, p)[k])
    with pytest.raises(IndexError):
        state_at(robot, N, 3, N)


def test_chunk_seeds_are_distinct_and_within_32_bits() -> None:
    seeds = {chunk_seed(s, c) for s in (0, 1, 2**32 - 1) for c in range(1, 1000)}
    assert len(seeds) == 3 * 999
    assert all(0 <= s < 2**32 for s in seeds)
    assert chunk_seed(42, 0) == 42


# ------------------------------------------------------------------------------ parts and digests


def test_parts_are_named_per_chunk_and_cover_every_sample(csv_run: Path) -> None:
    names = sorted(p.stem for p in (csv_run / "parts").glob("*.csv"))
    assert names == [f"{i:03d}-{c:04d}" for i in range(len(ROBOTS)) for c in range(3)]
    df = pd.read_csv(csv_run / "results.csv", keep_default_na=False)
    per = df[(df["sample"] >= 0)].groupby(["robot", "engine", "quantity"])["sample"]
    assert (per.nunique() == N).all() and (per.min() == 0).all() and (per.max() == N - 1).all()


def test_the_summary_merged_from_digests_is_the_digest_of_all_rows(csv_run: Path) -> None:
    names = [t[0] for t in run_mod.part_tasks(run_mod.settings_from(ROBOTS, ENGINES, N, 11, None, 1e-8,
                                                                   "armature", "built"))]
    rows, _notes = load_parts(csv_run, names)
    whole = digest(rows)
    summary = json.loads((csv_run / "summary.json").read_text())
    assert summary["cells"] == whole["cells"]
    assert (summary["rows"], summary["discrepancies"], summary["errors"]) == \
           (whole["rows"], whole["discrepancies"], whole["errors"])
    assert summary["discrepancies"] > 0  # the planted Coriolis sign disagrees
    parts = [load_parts(csv_run, [n])[0] for n in names]
    assert merge_digests([digest(p) for p in parts]) == whole
    bad = [c for c in summary["cells"] if c["verdict"] == "discrepancy"]
    assert bad and all(c["samples"] == N for c in bad)


def test_a_long_run_starts_with_the_rows_of_the_short_run(csv_run: Path, tmp_path: Path) -> None:
    _run(tmp_path / "short", n=STATE_CHUNK)
    for i in range(len(ROBOTS)):
        assert (tmp_path / "short" / "parts" / f"{i:03d}.csv").read_bytes() == \
               (csv_run / "parts" / f"{i:03d}-0000.csv").read_bytes()


def test_an_engine_failing_to_build_gives_its_rows_once_per_run(tmp_path: Path) -> None:
    settings = run_mod.settings_from(["planar_2r_rotors"], ["mujoco"], N, 0, ["M", "g"], 1e-8, "full", "built")
    with contextlib.redirect_stderr(io.StringIO()):
        run_mod.run(settings, tmp_path / "rep", html=False)
    df = pd.read_csv(tmp_path / "rep" / "results.csv", keep_default_na=False)
    assert sorted(df.quantity) == ["M", "g"] and (df["sample"] == -1).all()  # not 3 x 2 rows
    assert set(df.verdict) == {"not available"}


def test_chunk_notes_merge_by_lowest_chunk() -> None:
    a = {"robot": "r", "engines": {"x": "built"}, "localisation": {"x": []}, "cond_M_max": 10.0}
    b = {"robot": "r", "engines": {"x": "built"}, "localisation": {"x": [{"cause": "first"}]}, "cond_M_max": 30.0}
    c = {"robot": "r", "engines": {"x": "built"}, "localisation": {"x": [{"cause": "later"}]}, "cond_M_max": 20.0}
    merged = merge_chunk_notes([a, b, c])
    assert merged["localisation"] == {"x": [{"cause": "first"}]} and merged["cond_M_max"] == 30.0
    assert "error" not in merged
    failed = merge_chunk_notes([a, {"robot": "r", "error": "boom", "localisation": {}}])
    assert failed["error"] == f"chunk 1 (samples {STATE_CHUNK}-{2 * STATE_CHUNK - 1}): boom"
    assert merge_chunk_notes([b]) is b


def test_resume_keeps_the_finished_chunks(csv_run: Path, tmp_path: Path) -> None:
    import shutil

    out = tmp_path / "rep"
    shutil.copytree(csv_run, out)
    for f in (out / "parts").glob("001-0002.*"):
        f.unlink()
    (out / "results.csv").unlink()
    kept = {p.name: p.stat().st_mtime_ns for p in (out / "parts").glob("*.csv")}
    _run(out, resume=True, html=False)
    assert (out / "results.csv").read_bytes() == (csv_run / "results.csv").read_bytes()
    assert {p: (out / "parts" / p).stat().st_mtime_ns for p in kept} == kept


# ------------------------------------------------------------------------------ Parquet


def _values(df: pd.DataFrame) -> pd.DataFrame:
    return df.astype({c: str for c in LABEL_COLUMNS}).astype({c: object for c in LABEL_COLUMNS}).reset_index(drop=True)


def test_parquet_parts_are_one_dataset_with_the_csv_rows(csv_run: Path, parquet_run: Path) -> None:
    csv = pd.read_csv(csv_run / "results.csv", keep_default_na=False,
                      na_values={c: [""] for c in ("abs_err", "rel_err", "tol")})
    pq = pd.read_parquet(parquet_run / "results.parquet")
    pd.testing.assert_frame_equal(_values(pq), _values(csv), check_exact=True)
    dd = pytest.importorskip("dask.dataframe")
    pd.testing.assert_frame_equal(_values(dd.read_parquet(parquet_run / "results.parquet").compute()), _values(csv),
                                  check_exact=True)
    assert not (parquet_run / "results.csv").exists()
    assert sorted(p.stem for p in (parquet_run / "results.parquet").iterdir()) == \
           sorted(p.stem for p in (csv_run / "parts").glob("*.csv"))
    a, b = (json.loads((r / "summary.json").read_text()) for r in (csv_run, parquet_run))
    assert a["cells"] == b["cells"] and b["settings"]["format"] == "parquet" and "format" not in a["settings"]
    page = (parquet_run / "index.html").read_text()
    assert 'href="results.csv"' not in page and "results.parquet/" in page


def test_a_parquet_run_resumes_and_a_damaged_part_is_recomputed(parquet_run: Path, tmp_path: Path) -> None:
    import shutil

    out = tmp_path / "rep"
    shutil.copytree(parquet_run, out)
    victim = out / "results.parquet" / "000-0001.parquet"
    victim.write_bytes(victim.read_bytes()[:-10])
    err = io.StringIO()
    settings = run_mod.settings_from(ROBOTS, ENGINES, N, 11, None, 1e-8, "armature", "built", fmt="parquet")
    with contextlib.redirect_stderr(err):
        run_mod.run(settings, out, resume=True, html=False)
    assert "000-0001.parquet: damaged" in err.getvalue()
    assert victim.read_bytes() == (parquet_run / "results.parquet" / "000-0001.parquet").read_bytes()


def test_a_parquet_run_refuses_to_resume_a_csv_run(csv_run: Path, tmp_path: Path) -> None:
    import shutil

    from reports.out_folder import RunSettingsMismatch

    out = tmp_path / "rep"
    shutil.copytree(csv_run, out)
    settings = run_mod.settings_from(ROBOTS, ENGINES, N, 11, None, 1e-8, "armature", "built", fmt="parquet")
    with pytest.raises(RunSettingsMismatch):
        run_mod.run(settings, out, resume=True, html=False)


def test_an_unknown_format_is_refused() -> None:
    from refmodel.errors import RobocheckError

    with pytest.raises(RobocheckError, match="--format: expected 'csv' or 'parquet', got 'xlsx'"):
        run_mod.settings_from(ROBOTS, ENGINES, 10, 0, None, 1e-8, "armature", "built", fmt="xlsx")


# ------------------------------------------------------------------------------ the report


def test_the_report_of_a_chunked_run_says_what_it_shows(csv_run: Path) -> None:
    summary = json.loads((csv_run / "summary.json").read_text())
    shown = summary["shown_rows"]
    assert shown["first_chunk"] == STATE_CHUNK and shown["per_later_chunk"] > 0
    index = " ".join((csv_run / "index.html").read_text().split())
    assert "checked in chunks of 1000" in index
    page = " ".join(next(p for p in csv_run.glob("robot-*.html") if "planar" in p.name).read_text().split())
    assert "the form below covers the first chunk, samples 0 to 999" in page
    # the worst row of a discrepant cell is reproducible wherever its chunk is
    cells = [c for c in summary["cells"] if c["verdict"] == "discrepancy" and c["robot"] == "planar_2r"]
    assert cells and all(0 <= c["worst_sample"] < N for c in cells)


def test_memory_rows_and_disk_rows_of_a_chunked_run_agree(csv_run: Path) -> None:
    settings = run_mod.settings_from(ROBOTS, ENGINES, N, 11, None, 1e-8, "armature", "built")
    names = [t[0] for t in run_mod.part_tasks(settings)]
    rows, _ = load_parts(csv_run, names)
    # what the report keeps: every row of the first chunks, the disagreeing ones of the others
    shown = concat_rows([run_mod.shown_rows(load_parts(csv_run, [n])[0], int(n[-4:]), 3) for n in names])
    first = rows[rows["sample"] < STATE_CHUNK]
    later = rows[(rows["sample"] >= STATE_CHUNK) & ~rows.verdict.isin(["agrees", "not available"])]
    assert len(shown) == len(first) + min(len(later), 4 * run_mod.SHOWN_PER_CHUNK)


# ------------------------------------------------------------------------------ disk


def test_a_run_that_would_fill_the_disk_is_refused_before_writing(tmp_path: Path, monkeypatch) -> None:
    """Memory no longer grows with N, disk does: a run whose rows exceed the free space of the
    output's file system is refused up front (exit 2 at the command line), nothing written."""
    import shutil
    from collections import namedtuple

    from reports.budget import DISK_ROW_BYTES, DiskSpaceExceeded, run_rows

    rows = run_rows(len(ROBOTS), N, run_mod.ALL_QUANTITIES, len(ENGINES))
    Usage = namedtuple("Usage", "total used free")
    free = DISK_ROW_BYTES["csv"] * rows - 1  # one byte short for CSV, ample for Parquet
    monkeypatch.setattr(shutil, "disk_usage", lambda p: Usage(free * 2, free, free))
    out = tmp_path / "rep"
    with pytest.raises(DiskSpaceExceeded, match=r"--n: 2300 states x 2 robots x 2 engine models would write about "
                                                r".* of results \(csv\), more than the .* free on .*; at most --n "
                                                r"2299 fits \(--format parquet"):
        _run(out)
    assert not out.exists()
    _run(out, fmt="parquet", html=False)  # fits
    assert (out / "results.parquet").is_dir()
