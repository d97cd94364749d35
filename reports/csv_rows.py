"""Write the result rows as CSV text, column by column.

The text is the one ``DataFrame.to_csv(path, index=False)`` writes (pandas formats each
float64 with the shortest repr that round-trips, NaN as an empty field, and quotes a
field only when it holds a comma, a double quote or a line break, doubling the quotes:
RFC 4180 / ``csv.QUOTE_MINIMAL``), so ``pandas.read_csv`` gives the same values back. One
deliberate difference: a field holding a carriage return is quoted (pandas, ending lines
with "\n", leaves a lone "\r" bare, and its own ``read_csv`` then splits the row there).
pandas formats row block by row block through its generic machinery (~1 s per 240k rows
of :data:`reports.crosscheck.COLUMNS`). Here each column is factorised into integer codes
and a table of the text of its distinct values (a sweep repeats its labels, its exact
zeros and one tolerance per quantity, so ``repr`` runs on a tenth of the floats);
adjacent columns with few distinct values (robot, engine, quantity) are merged into one
table of their combinations, and the lines are joined in one pass (~5x faster than
pandas; ``tests/test_csv_rows.py`` checks byte equality with pandas).
"""

from __future__ import annotations

import zlib
from pathlib import Path

import numpy as np
import pandas as pd

_SPECIAL = (",", '"', "\n", "\r")
#: Adjacent columns are merged while the product of their distinct values stays below this.
MERGE_LIMIT = 4096


def quote(field: str) -> str:
    """One CSV field, quoted when it must be (``csv.QUOTE_MINIMAL`` with ``,`` and ``"``)."""
    if any(c in field for c in _SPECIAL):
        return '"' + field.replace('"', '""') + '"'
    return field


def coded(values: pd.Series) -> tuple[np.ndarray, list[str]]:
    """(codes, table): the CSV field of row i is ``table[codes[i]]``. Floats by repr (NaN:
    empty; -0.0 kept apart from 0.0), integers by str, anything else by str of the value,
    quoted when needed (missing values: empty)."""
    dtype = values.dtype
    codes, uniques = pd.factorize(values, use_na_sentinel=True)  # missing -> -1
    codes = np.asarray(codes, dtype=np.int64) + 1
    if pd.api.types.is_float_dtype(dtype):
        # factorize files 0.0 and -0.0 under whichever came first: write that one as 0.0 and
        # give the negative zeros their own entry
        u = np.asarray(uniques, dtype=float)
        table = ["", *map(repr, u.tolist())]
        for i in np.flatnonzero(u == 0):
            table[i + 1] = "0.0"
        x = values.to_numpy(dtype=float)
        negative_zero = (x == 0) & np.signbit(x)
        if negative_zero.any():
            codes[negative_zero] = len(table)
            table.append("-0.0")
    elif pd.api.types.is_integer_dtype(dtype) or pd.api.types.is_bool_dtype(dtype):
        table = ["", *map(str, np.asarray(uniques).tolist())]
    else:
        table = ["", *(quote(str(u)) for u in list(uniques))]
    return codes, table


def _merged(columns: list[tuple[np.ndarray, list[str]]]) -> list[tuple[np.ndarray, list[str]]]:
    out = [columns[0]]
    for codes, table in columns[1:]:
        prev_codes, prev_table = out[-1]
        if len(prev_table) * len(table) <= MERGE_LIMIT:
            out[-1] = (prev_codes * len(table) + codes, [f"{a},{b}" for a in prev_table for b in table])
        else:
            out.append((codes, table))
    return out


def _pieces(df: pd.DataFrame) -> list[str]:
    """The CSV text of ``df`` in pieces (header, body, final newline): joined, :func:`csv_text`."""
    header = ",".join(quote(str(c)) for c in df.columns) + "\n"
    if not len(df):
        return [header]
    columns = _merged([coded(df[c]) for c in df.columns])
    if len(df.columns) == 1:  # a line holding one empty field would be a blank line: the csv module writes ""
        columns = [(codes, [f or '""' for f in table]) for codes, table in columns]
    fields = [map(table.__getitem__, codes.tolist()) for codes, table in columns]  # lazily: no list per column
    return [header, "\n".join(map(",".join, zip(*fields))), "\n"]


def csv_text(df: pd.DataFrame) -> str:
    """The CSV text of ``df`` (header and one line per row, each ending in a newline)."""
    return "".join(_pieces(df))


def write_csv(df: pd.DataFrame, path: Path) -> tuple[int, int]:
    """Write ``df`` to ``path`` as :func:`csv_text` (UTF-8; the pieces written one after the
    other); returns the file's size in bytes and its CRC-32 (what a resumed run checks a
    part by, :mod:`reports.parts`)."""
    size, crc = 0, 0
    with Path(path).open("wb") as fh:
        for piece in _pieces(df):
            data = piece.encode("utf-8")
            fh.write(data)
            size, crc = size + len(data), zlib.crc32(data, crc)
    return size, crc
