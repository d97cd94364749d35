"""The part files of a run: the rows and notes of one robot's chunk of states, written atomically when done.

A run writes, per robot ``i`` (in the order of its settings) and chunk ``c`` of its states
(:mod:`reports.chunks`), the part named :func:`part_name` (``NNN`` with NNN = ``i`` on three
digits for a robot of one chunk, ``NNN-CCCC`` with the chunk number otherwise)::

    parts/NAME.csv                the chunk's rows (:data:`reports.rows.COLUMNS`, by :mod:`reports.csv_rows`)
    results.parquet/NAME.parquet  the same rows with ``--format parquet`` (instead of the CSV part)
    parts/NAME.json               its notes: localisation findings, engine build messages, cond(B)

The rows are written to a temporary name first, then the notes (atomically), then the rows
are renamed into place, so a part counts as done exactly when both files are there, whenever
the run was interrupted. The notes record under ``part`` the stamp of the run's settings
(:meth:`reports.run.RunSettings.stamp`), and the rows file's size and CRC-32: a resumed run
keeps a part only when all three match and its robot is the one expected (:func:`kept_part`),
so a truncated or corrupt part, or one copied from another run, is recomputed rather than
assembled into a wrong table. ``results.csv`` is the concatenation of the CSV parts' text
(:func:`concatenate_parts`); the Parquet parts are themselves the results, one dataset that
``pandas.read_parquet(OUT / "results.parquet")`` and ``dask.dataframe.read_parquet`` read
whole, in order (the names sort in the run's order). JSON is written without NaN or Infinity
(:func:`finite_json_text`).
"""

from __future__ import annotations

import io
import json
import math
import os
import re
import shutil
import zlib
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from reports.csv_rows import write_csv
from reports.rows import COLUMNS, LABEL_COLUMNS, as_loaded, concat_rows, read_part

#: A part in memory: its rows (as :func:`reports.rows.as_loaded` gives them) and its notes
#: (as JSON reads them back).
Part = tuple[pd.DataFrame, dict[str, Any]]


def atomic_write(path: Path, write: Callable[[Path], object]) -> None:
    """``write(tmp)`` to a temporary file beside ``path``, then rename it to ``path``."""
    tmp = path.with_name(path.name + ".part")
    write(tmp)
    os.replace(tmp, path)


def json_default(o: Any) -> Any:
    """numpy scalars and arrays as JSON numbers and lists (``json.dumps(default=...)``)."""
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, (np.floating,)):
        return float(o)
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o).__name__)


def finite_json(obj: Any, path: str = "", replaced: dict[str, str] | None = None) -> Any:
    """``obj`` with every non-finite float (and numpy scalar or array entry) replaced by None;
    ``replaced`` collects the path of each ("cells[3].worst_rel_err") and its value."""
    if isinstance(obj, dict):
        return {k: finite_json(v, f"{path}.{k}" if path else str(k), replaced) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite_json(v, f"{path}[{i}]", replaced) for i, v in enumerate(obj)]
    if isinstance(obj, np.ndarray):
        return finite_json(obj.tolist(), path, replaced)
    if isinstance(obj, (float, np.floating)):
        if math.isfinite(obj):
            return float(obj)
        if replaced is not None:
            replaced[path] = repr(float(obj))
        return None
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def finite_json_text(obj: dict[str, Any]) -> str:
    """The JSON text of ``obj`` (indented) with no NaN or Infinity (JSON has neither): each
    non-finite value is null, and ``non_finite`` maps its path to the value it stood for."""
    replaced: dict[str, str] = {}
    clean = finite_json(obj, "", replaced)
    if replaced:
        clean["non_finite"] = {k: f"{v} (not a JSON number: written as null)" for k, v in replaced.items()}
    return json.dumps(clean, indent=2, allow_nan=False, default=json_default)


#: The formats of a run's rows: CSV parts concatenated into results.csv, or a Parquet dataset.
FORMATS = ("csv", "parquet")
#: The folder of the Parquet parts (one dataset).
PARQUET_DIR = "results.parquet"


def part_name(i: int, c: int = 0, chunks: int = 1) -> str:
    """The name of the part of robot ``i``'s chunk ``c`` (of ``chunks``): ``NNN`` for a robot of
    one chunk (the parts of runs of at most one chunk are named as they always were), else
    ``NNN-CCCC`` (the chunk on at least four digits, the same width for every chunk of a run,
    so that the names sort in the run's order)."""
    if chunks == 1:
        return f"{i:03d}"
    return f"{i:03d}-{c:0{max(4, len(str(chunks - 1)))}d}"


def part_stem(out: Path, name: str) -> Path:
    """``out/parts/NAME``: the path of a part's files without their suffix."""
    return out / "parts" / name


def rows_path(out: Path, name: str, fmt: str = "csv") -> Path:
    """The rows file of part ``name``: ``parts/NAME.csv`` or ``results.parquet/NAME.parquet``."""
    return out / PARQUET_DIR / f"{name}.parquet" if fmt == "parquet" else part_stem(out, name).with_suffix(".csv")


#: The names of part files (and of their temporaries): the only files a run deletes.
PART_NAME = re.compile(r"\d{3,}(-\d{4,})?\.(csv|json|parquet)(\.part)?")


def clear_parts(out: Path) -> None:
    """Delete the part files of ``out/parts`` and ``out/results.parquet`` (a run that starts
    afresh); anything else there is left alone."""
    for folder in (out / "parts", out / PARQUET_DIR):
        for f in folder.glob("*"):
            if PART_NAME.fullmatch(f.name) and (f.is_file() or f.is_symlink()):
                f.unlink()
    if (out / PARQUET_DIR).is_dir() and not any((out / PARQUET_DIR).iterdir()):
        (out / PARQUET_DIR).rmdir()


def _write_rows(rows: pd.DataFrame, path: Path, fmt: str) -> tuple[int, int]:
    """Write ``rows`` (as loaded) to ``path``; returns (bytes, CRC-32) of the file."""
    if fmt == "csv":
        return write_csv(rows, path)
    plain = rows.astype({c: str for c in LABEL_COLUMNS})  # plain strings: every part the same schema
    plain.to_parquet(path, engine="pyarrow", index=False, compression="zstd")
    data = path.read_bytes()
    return len(data), zlib.crc32(data)


def _read_rows(data: bytes, fmt: str) -> pd.DataFrame:
    if fmt == "csv":
        return read_part(io.BytesIO(data))
    return as_loaded(pd.read_parquet(io.BytesIO(data), engine="pyarrow"))


def write_part(out: Path, name: str, rows: pd.DataFrame, notes: dict[str, Any], stamp: str = "",
               fmt: str = "csv") -> Part:
    """Write part ``name``'s files, its notes recording ``stamp`` (the run's settings) and the
    rows file's size and checksum; returns the part as :func:`load_parts` would read it back."""
    stem = part_stem(out, name)
    dest = rows_path(out, name, fmt)
    loaded = as_loaded(rows)
    tmp = stem.with_name(dest.name + ".part")
    size, crc = _write_rows(loaded, tmp, fmt)
    notes_text = finite_json_text({**notes, "part": {"settings": stamp, "csv_bytes": size, "csv_crc32": crc}
                                   if fmt == "csv" else {"settings": stamp, "rows_bytes": size, "rows_crc32": crc}})

    def write_notes(p: Path) -> None:
        p.write_text(notes_text)

    atomic_write(stem.with_suffix(".json"), write_notes)
    dest.parent.mkdir(exist_ok=True)
    os.replace(tmp, dest)
    back = json.loads(notes_text)
    back.pop("part")
    return loaded, back


def kept_part(out: Path, name: str, stamp: str, label: str, fmt: str = "csv") -> tuple[Part | None, str | None]:
    """Part ``name`` of an interrupted run, read back and checked: (part, None) when intact;
    (None, None) when it is not there (not done); (None, what is wrong) when it is damaged or
    not this run's (other settings, another robot), to be recomputed."""
    stem = part_stem(out, name)
    csv_path, json_path = rows_path(out, name, fmt), stem.with_suffix(".json")
    if not (csv_path.exists() and json_path.exists()):
        return None, None
    try:
        notes = json.loads(json_path.read_bytes().decode("utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        return None, f"{json_path}: unreadable ({type(e).__name__})"
    record = notes.get("part") if isinstance(notes, dict) else None
    size_key, crc_key = ("csv_bytes", "csv_crc32") if fmt == "csv" else ("rows_bytes", "rows_crc32")
    if not isinstance(record, dict) or not {"settings", size_key, crc_key} <= set(record):
        return None, f"{json_path}: no part record (damaged, or written by another version)"
    if record["settings"] != stamp:
        return None, f"{json_path}: written by a run with other settings"
    if notes.get("robot") != label:
        return None, f"{json_path}: the part of robot {notes.get('robot')!r}, expected {label!r}"
    try:
        data = csv_path.read_bytes()
    except OSError as e:
        return None, f"{csv_path}: unreadable ({e.strerror or e})"
    if len(data) != record[size_key] or zlib.crc32(data) != record[crc_key]:
        return None, (f"{csv_path}: damaged ({len(data)} bytes, expected {record[size_key]}"
                      f"{'' if len(data) != record[size_key] else '; checksum differs'})")
    try:
        rows = _read_rows(data, fmt)
    except (ValueError, KeyError, OSError) as e:  # the size and checksum match: only a part written so gets here
        return None, f"{csv_path}: unreadable ({type(e).__name__})"
    if list(rows.columns) != COLUMNS:
        return None, f"{csv_path}: columns {list(rows.columns)}, expected {COLUMNS}"
    notes.pop("part")
    return (rows, notes), None


def load_parts(out: Path, names: list[str], parts: dict[str, Part] | None = None, fmt: str = "csv",
               ) -> tuple[pd.DataFrame, list[dict[str, Any]]]:
    """All rows and notes of the parts ``names``, in order (:mod:`reports.rows`): from ``parts``
    (name -> :data:`Part`) where given, else from the part files."""
    frames, notes = [], []
    for name in names:
        part = parts[name] if parts is not None and name in parts else read_back(out, name, fmt)
        frames.append(part[0])
        notes.append(part[1])
    return concat_rows(frames), notes


def read_back(out: Path, name: str, fmt: str = "csv") -> Part:
    """Part ``name`` read from its files (a finished run's: not checked as :func:`kept_part` does)."""
    rows = _read_rows(rows_path(out, name, fmt).read_bytes(), fmt)
    note = json.loads(part_stem(out, name).with_suffix(".json").read_text())
    note.pop("part", None)
    return rows, note


def concatenate_parts(out: Path, names: list[str], dest: Path) -> None:
    """results.csv = the CSV parts' rows in order under one header: the same text that writing
    the loaded frame would give (the parts are written by the same writer), without formatting
    every float a second time."""
    with dest.open("wb") as fh:
        if not names:
            fh.write((",".join(COLUMNS) + "\n").encode())
        for k, name in enumerate(names):
            with rows_path(out, name).open("rb") as part:
                header = part.readline()
                if k == 0:
                    fh.write(header)
                shutil.copyfileobj(part, fh)
