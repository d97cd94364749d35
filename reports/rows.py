"""The result rows of a run as one in-memory table, whether computed now or read back.

Rows have the columns of :data:`reports.crosscheck.COLUMNS`. Label columns (robot,
engine, build, quantity, verdict, message) are pandas categoricals: a sweep has a handful of
distinct labels over hundreds of thousands of rows, and the summary matrix, the HTML pages
and the CSV writer select and group by them over and over, which on integer codes costs
nothing (on pandas' string dtype ~5 ms per comparison of 240k rows). Missing text is "",
missing numbers NaN, exactly as :func:`read_part` gives a part back from its CSV file, so
a resumed run assembles the same table as an uninterrupted one.
"""

from __future__ import annotations

from pathlib import Path
from typing import IO

import numpy as np
import pandas as pd
from pandas.api.types import union_categoricals

COLUMNS = ["robot", "engine", "build", "quantity", "sample", "abs_err", "rel_err", "tol", "verdict", "seed", "message"]
LABEL_COLUMNS = ("robot", "engine", "build", "quantity", "verdict", "message")
FLOAT_COLUMNS = ("abs_err", "rel_err", "tol")
INT_COLUMNS = ("sample", "seed")


def engine_label(engine: str, build: str) -> str:
    """How the report and the terminal name an engine in a build mode: ``pinocchio`` for the
    model built by the adapter, ``pinocchio (native)`` for the one its importer read."""
    return engine if build in ("built", "") else f"{engine} ({build})"


def split_label(label: str) -> tuple[str, str]:
    """The (engine, build) of an :func:`engine_label`."""
    if label.endswith(")") and " (" in label:
        engine, build = label[:-1].rsplit(" (", 1)
        return engine, build
    return label, "built"


def as_loaded(rows: pd.DataFrame) -> pd.DataFrame:
    """``rows`` as :func:`read_part` reads them back from their CSV part (the floats
    round-trip exactly: the part holds their repr)."""
    data: dict[str, object] = {}
    for c in COLUMNS:
        if c in INT_COLUMNS:
            data[c] = rows[c].to_numpy(dtype=np.int64)
        elif c in FLOAT_COLUMNS:
            data[c] = pd.to_numeric(rows[c], errors="coerce").to_numpy(dtype=float)
        elif isinstance(rows[c].dtype, pd.CategoricalDtype) and not rows[c].isna().any():
            data[c] = normalised(rows[c].array)
        else:
            data[c] = pd.Categorical(rows[c].fillna("").astype(str))
    return pd.DataFrame(data, columns=COLUMNS)


def normalised(cat: pd.Categorical) -> pd.Categorical:
    """``cat`` with only the categories it uses, sorted (as ``pd.Categorical(values)`` and
    ``read_csv(dtype="category")`` build them); one pass over the codes."""
    return from_codes(np.asarray(cat.codes), list(cat.categories), like=cat)


def from_codes(codes: np.ndarray, labels: list[str], like: pd.Categorical | None = None) -> pd.Categorical:
    """The categorical of ``labels[codes[i]]`` (codes >= 0) in the form of :func:`normalised`
    (``like``: a categorical with these codes and labels, returned as it is when already so)."""
    used = np.flatnonzero(np.bincount(codes, minlength=len(labels)))
    keep = sorted(used.tolist(), key=lambda i: labels[i])
    if keep == list(range(len(labels))):
        if like is not None:
            return like
        remapped = codes
    else:
        remap = np.zeros(len(labels), dtype=np.int32)
        remap[keep] = np.arange(len(keep))
        remapped = remap[codes]
    return pd.Categorical.from_codes(remapped, categories=pd.Index([str(labels[i]) for i in keep]))


def read_part(path: Path | IO[bytes]) -> pd.DataFrame:
    """The rows of one part file (CSV written by :mod:`reports.csv_rows`), from its path or its bytes."""
    return pd.read_csv(path, keep_default_na=False, na_values={c: [""] for c in FLOAT_COLUMNS},
                       dtype={**{c: "category" for c in LABEL_COLUMNS}, **{c: np.int64 for c in INT_COLUMNS},
                              **{c: float for c in FLOAT_COLUMNS}})


def concat_rows(frames: list[pd.DataFrame]) -> pd.DataFrame:
    """The frames one under the other, label columns kept categorical (their categories
    united; ``pd.concat`` would fall back to strings when they differ)."""
    if not frames:
        return as_loaded(pd.DataFrame(columns=COLUMNS))
    if len(frames) == 1:
        return frames[0].reset_index(drop=True)
    data: dict[str, object] = {}
    for c in COLUMNS:
        if c in LABEL_COLUMNS:
            data[c] = union_categoricals([pd.Categorical(f[c]) for f in frames])
        else:
            data[c] = np.concatenate([f[c].to_numpy() for f in frames])
    return pd.DataFrame(data, columns=COLUMNS)


def group_ids(df: pd.DataFrame, columns: tuple[str, ...]) -> np.ndarray:
    """Ids 0, 1, ... of the groups of equal ``columns`` values, numbered in order of first
    appearance (as ``groupby(columns, sort=False).ngroup()``), from each column's codes
    (on a categorical: its codes, no label compared)."""
    key = np.zeros(len(df), dtype=np.int64)
    for c in columns:
        codes, uniques = pd.factorize(df[c])
        key = key * (len(uniques) + 1) + (codes + 1)
    return pd.factorize(key)[0]
