"""The part files of a run: one robot's rows and notes, written atomically when it is done.

A run writes, per robot ``i`` (in the order of its settings)::

    parts/NNN.csv     the robot's rows (:data:`reports.rows.COLUMNS`, by :mod:`reports.csv_rows`)
    parts/NNN.json    its notes: localisation findings, engine build messages, cond(B)

with NNN = ``i`` on three digits. The rows are written to a temporary name first, then the
notes (atomically), then the rows are renamed into place, so a robot counts as done
(:func:`has_part`) exactly when both files are there, whenever the run was interrupted.
The notes record under ``part`` the stamp of the run's settings
(:meth:`reports.run.RunSettings.stamp`), and the CSV's size and CRC-32: a resumed run keeps
a part only when all three match and its robot is the one expected (:func:`kept_part`),
so a truncated or corrupt part, or one copied from another run, is recomputed rather than
assembled into a wrong table. ``results.csv`` is the concatenation of the parts' text
(:func:`concatenate_parts`). JSON is written without NaN or Infinity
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
from reports.rows import COLUMNS, as_loaded, concat_rows, read_part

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


def part_stem(out: Path, i: int) -> Path:
    """``out/parts/NNN``: the path of robot ``i``'s part files without their suffix."""
    return out / "parts" / f"{i:03d}"


#: The names of part files (and of their temporaries): the only files a run deletes.
PART_NAME = re.compile(r"\d{3,}\.(csv|json)(\.part)?")


def clear_parts(out: Path) -> None:
    """Delete the part files of ``out/parts`` (a run that starts afresh); anything else there is left alone."""
    for f in (out / "parts").glob("*"):
        if PART_NAME.fullmatch(f.name) and (f.is_file() or f.is_symlink()):
            f.unlink()


def has_part(out: Path, i: int) -> bool:
    """Whether robot ``i`` is done: both of its part files are there."""
    stem = part_stem(out, i)
    return stem.with_suffix(".csv").exists() and stem.with_suffix(".json").exists()


def write_part(out: Path, i: int, rows: pd.DataFrame, notes: dict[str, Any], stamp: str = "") -> Part:
    """Write robot ``i``'s part files, its notes recording ``stamp`` (the run's settings) and the
    CSV's size and checksum; returns the part as :func:`load_parts` would read it back."""
    stem = part_stem(out, i)
    csv_path = stem.with_suffix(".csv")
    loaded = as_loaded(rows)
    tmp = csv_path.with_name(csv_path.name + ".part")
    size, crc = write_csv(loaded, tmp)
    notes_text = finite_json_text({**notes, "part": {"settings": stamp, "csv_bytes": size, "csv_crc32": crc}})

    def write_notes(p: Path) -> None:
        p.write_text(notes_text)

    atomic_write(stem.with_suffix(".json"), write_notes)
    os.replace(tmp, csv_path)
    back = json.loads(notes_text)
    back.pop("part")
    return loaded, back


def kept_part(out: Path, i: int, stamp: str, label: str) -> tuple[Part | None, str | None]:
    """Robot ``i``'s part of an interrupted run, read back and checked: (part, None) when intact;
    (None, None) when it is not there (not done); (None, what is wrong) when it is damaged or
    not this run's (other settings, another robot), to be recomputed."""
    stem = part_stem(out, i)
    csv_path, json_path = stem.with_suffix(".csv"), stem.with_suffix(".json")
    if not (csv_path.exists() and json_path.exists()):
        return None, None
    try:
        notes = json.loads(json_path.read_bytes().decode("utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        return None, f"{json_path}: unreadable ({type(e).__name__})"
    record = notes.get("part") if isinstance(notes, dict) else None
    if not isinstance(record, dict) or not {"settings", "csv_bytes", "csv_crc32"} <= set(record):
        return None, f"{json_path}: no part record (damaged, or written by another version)"
    if record["settings"] != stamp:
        return None, f"{json_path}: written by a run with other settings"
    if notes.get("robot") != label:
        return None, f"{json_path}: the part of robot {notes.get('robot')!r}, expected {label!r}"
    try:
        data = csv_path.read_bytes()
    except OSError as e:
        return None, f"{csv_path}: unreadable ({e.strerror or e})"
    if len(data) != record["csv_bytes"] or zlib.crc32(data) != record["csv_crc32"]:
        return None, (f"{csv_path}: damaged ({len(data)} bytes, expected {record['csv_bytes']}"
                      f"{'' if len(data) != record['csv_bytes'] else '; checksum differs'})")
    try:
        rows = read_part(io.BytesIO(data))
    except (ValueError, KeyError) as e:  # the size and checksum match: only a part written so gets here
        return None, f"{csv_path}: unreadable ({type(e).__name__})"
    if list(rows.columns) != COLUMNS:
        return None, f"{csv_path}: columns {list(rows.columns)}, expected {COLUMNS}"
    notes.pop("part")
    return (rows, notes), None


def load_parts(out: Path, n_robots: int, parts: dict[int, Part] | None = None,
               ) -> tuple[pd.DataFrame, list[dict[str, Any]]]:
    """All rows and notes of the run's ``n_robots`` robots, in robot order (:mod:`reports.rows`):
    from ``parts`` (robot index -> :data:`Part`) where given, else from the part files."""
    frames, notes = [], []
    for i in range(n_robots):
        if parts is not None and i in parts:
            frames.append(parts[i][0])
            notes.append(parts[i][1])
            continue
        stem = part_stem(out, i)
        frames.append(read_part(stem.with_suffix(".csv")))
        note = json.loads(stem.with_suffix(".json").read_text())
        note.pop("part", None)
        notes.append(note)
    return concat_rows(frames), notes


def concatenate_parts(out: Path, n_robots: int, dest: Path) -> None:
    """results.csv = the parts' rows in order under one header: the same text that writing the
    loaded frame would give (the parts are written by the same writer), without formatting
    every float a second time."""
    with dest.open("wb") as fh:
        if not n_robots:
            fh.write((",".join(COLUMNS) + "\n").encode())
        for i in range(n_robots):
            with part_stem(out, i).with_suffix(".csv").open("rb") as part:
                header = part.readline()
                if i == 0:
                    fh.write(header)
                shutil.copyfileobj(part, fh)
