"""reports.csv_rows writes the same bytes as pandas' DataFrame.to_csv (the independent
oracle), and reports.rows gives a run's rows back the same from memory and from disk."""

from __future__ import annotations

import contextlib
import io
import math

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import reports.run as run_mod
from reports.csv_rows import csv_text, write_csv
from reports.parts import load_parts
from reports.rows import COLUMNS, as_loaded, concat_rows, engine_label, read_part

SPECIAL_FLOATS = [0.0, -0.0, math.nan, math.inf, -math.inf, 5e-324, 2.2250738585072014e-308, 1e300, -1e-300,
                  0.1, 1 / 3, 1e16, 123456789012345678.0, 1e-7]
floats = st.one_of(st.sampled_from(SPECIAL_FLOATS), st.floats(allow_nan=True, allow_infinity=True))
# text with every character CSV treats specially (but the carriage return: below), and some it does not
texts = st.text(alphabet=st.sampled_from(list("ab ,\"'\n\t;é\u2212x0")), max_size=8)


@st.composite
def frames(draw: st.DrawFn) -> pd.DataFrame:
    n = draw(st.integers(1, 30))
    repeated = draw(st.lists(floats, min_size=1, max_size=4))  # a sweep repeats its values
    return pd.DataFrame({
        "label": draw(st.lists(st.sampled_from(["panda", "ur5", "a,b", 'say "hi"', ""]), min_size=n, max_size=n)),
        "cat": pd.Categorical(draw(st.lists(texts, min_size=n, max_size=n))),
        "k": draw(st.lists(st.integers(-10**12, 10**12), min_size=n, max_size=n)),
        "x": draw(st.lists(st.one_of(floats, st.sampled_from(repeated)), min_size=n, max_size=n)),
        "note": draw(st.lists(st.one_of(texts, st.none()), min_size=n, max_size=n)),
        "y": draw(st.lists(floats, min_size=n, max_size=n)),
    })


@settings(max_examples=300, deadline=None)
@given(frames())
def test_csv_text_is_byte_identical_to_pandas(df):
    assert csv_text(df) == df.to_csv(index=False, lineterminator="\n")


def test_a_carriage_return_is_quoted_so_that_the_field_reads_back():
    """pandas (line ends "\\n") leaves a lone \\r unquoted and its own read_csv then splits the
    row there; csv_rows quotes it, as RFC 4180 asks for line-break characters."""
    df = pd.DataFrame({"a": ["x\ry", "z"], "b": [1, 2]})
    assert csv_text(df) == 'a,b\n"x\ry",1\nz,2\n'
    assert pd.read_csv(io.StringIO(csv_text(df))).a.tolist() == ["x\ry", "z"]
    assert len(pd.read_csv(io.StringIO(df.to_csv(index=False, lineterminator="\n")))) == 3  # pandas' own: 3 rows


def test_single_column_with_empty_fields_and_empty_frames():
    df = pd.DataFrame({"m": ["", "a", None]})
    assert csv_text(df) == df.to_csv(index=False, lineterminator="\n")
    empty = pd.DataFrame({c: [] for c in COLUMNS})
    assert csv_text(empty) == empty.to_csv(index=False, lineterminator="\n")


def test_a_swept_table_round_trips_exactly(tmp_path):
    """Floats written by repr read back bit for bit (NaN stays NaN, -0.0 keeps its sign)."""
    rng = np.random.default_rng(3)
    x = rng.standard_normal(1000) * 10.0 ** rng.integers(-300, 300, 1000)
    x[::7] = 0.0
    x[3] = -0.0
    x[5] = np.nan
    df = pd.DataFrame({"robot": "panda", "engine": "mujoco", "build": "built", "quantity": "M",
                       "sample": np.arange(1000),
                       "abs_err": x, "rel_err": x / 3, "tol": 1e-8, "verdict": "agrees", "seed": 0,
                       "message": ["" if k % 100 else "a, \"quoted\"\nmessage" for k in range(1000)]})
    rows = as_loaded(df)
    write_csv(rows, tmp_path / "p.csv")
    back = read_part(tmp_path / "p.csv")
    pd.testing.assert_frame_equal(back, rows, check_exact=True)
    assert np.signbit(back.abs_err[3]) and np.isnan(back.abs_err[5])


def _run_tables(tmp_path, robots, engines, rotor_model):
    """(rows assembled from memory, rows read back from the part files) of one run."""
    settings_ = run_mod.settings_from(robots, engines, 20, 0, None, 1e-8, rotor_model)
    seen = {}
    original = run_mod.assemble

    def spy(out, s, **kw):
        names = [t[0] for t in run_mod.part_tasks(s)]
        kept = kw["parts"]
        seen["memory"] = concat_rows([kept[n].rows for n in names]), [kept[n].notes for n in names]
        seen["disk"] = load_parts(out, names)
        return original(out, s, **kw)

    run_mod.assemble = spy
    try:
        with contextlib.redirect_stderr(io.StringIO()):
            run_mod.run(settings_, tmp_path / "out", html=False)
    finally:
        run_mod.assemble = original
    return seen["memory"], seen["disk"]


@pytest.mark.parametrize("robots,engines,rotor_model", [
    (["planar_2r_rotors", "scara"], ["pinocchio", "mujoco"], "full"),  # not-available rows (mujoco: armature only)
    (["puma560", "planar_2r"], ["faulty_engine:CoriolisSign", "pinocchio"], "armature"),  # discrepancies
])
def test_rows_from_memory_equal_rows_read_back(tmp_path, robots, engines, rotor_model):
    (mem, mem_notes), (disk, disk_notes) = _run_tables(tmp_path, robots, engines, rotor_model)
    pd.testing.assert_frame_equal(mem, disk, check_exact=True)
    assert mem_notes == disk_notes
    assert set(mem.verdict) > {"agrees"}  # the cases above do produce other verdicts


def test_concat_rows_unites_categories():
    a = as_loaded(pd.DataFrame({c: [] for c in COLUMNS}).astype({"sample": int, "seed": int}))
    b = as_loaded(pd.DataFrame([["r", "e", "built", "M", 0, 1.0, 1.0, 1e-8, "agrees", 0, ""]], columns=COLUMNS))
    c = as_loaded(pd.DataFrame([["s", "f", "native", "J", 1, np.nan, np.nan, np.nan, "error", 0, "boom"]],
                               columns=COLUMNS))
    both = concat_rows([a, b, c])
    assert list(both.robot) == ["r", "s"] and list(both.message) == ["", "boom"]
    assert all(isinstance(both[k].dtype, pd.CategoricalDtype) for k in ("robot", "engine", "verdict", "message"))


def test_report_groups_of_sample_rows_equal_a_groupby():
    """reports.html.model._runs_by_key (slices of contiguous blocks) against pandas' groupby on a
    table with two robots, rows with sample -1 and one (engine, quantity) split in two runs."""
    from reports.html.model import _runs_by_key

    def block(robot, engine, quantity, samples, build="built"):
        return pd.DataFrame({"robot": robot, "engine": engine, "build": build, "quantity": quantity,
                             "sample": samples, "abs_err": np.arange(len(samples), dtype=float), "rel_err": 0.0,
                             "tol": 1e-8, "verdict": "agrees", "seed": 0, "message": ""})
    df = pd.concat([block("a", "p", "M", [0, 1, 2]), block("a", "p", "J", [-1]), block("b", "p", "M", [0, 1]),
                    block("a", "m", "M", [0, 1]), block("a", "p", "M", [0, 1], "native"),
                    block("a", "p", "M", [3, 4]), block("a", "m", "J", [0])],
                   ignore_index=True).astype({c: "category" for c in ("robot", "engine", "build", "quantity",
                                                                         "verdict")})
    got = _runs_by_key(df, "a")
    rows = df[(df.robot == "a") & (df["sample"] >= 0)]
    expected = {(engine_label(e, b), q): rows.iloc[v]
                for (e, b, q), v in rows.groupby(["engine", "build", "quantity"], observed=True).indices.items()}
    assert set(got) == set(expected) == {("p", "M"), ("m", "M"), ("m", "J"), ("p (native)", "M")}
    for k in expected:
        pd.testing.assert_frame_equal(got[k], expected[k])
    assert list(got[("p", "M")]["sample"]) == [0, 1, 2, 3, 4]
