"""The part files of a run: one robot's rows and notes, written atomically when it is done.

A run writes, per robot ``i`` (in the order of its settings)::

    parts/NNN.csv     the robot's rows (:data:`reports.rows.COLUMNS`, by :mod:`reports.csv_rows`)
    parts/NNN.json    its notes: localisation findings, engine build messages, cond(B)

with NNN = ``i`` on three digits. The notes are written first and the rows last, each to a
temporary name and then renamed, so a robot counts as done (:func:`has_part`) exactly when
both files are there, whenever the run was interrupted. ``results.csv`` is the
concatenation of the parts' text (:func:`concatenate_parts`).
"""

from __future__ import annotations

import json
import os
import shutil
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


def part_stem(out: Path, i: int) -> Path:
    """``out/parts/NNN``: the path of robot ``i``'s part files without their suffix."""
    return out / "parts" / f"{i:03d}"


def clear_parts(out: Path) -> None:
    """Delete every file of ``out/parts`` (a run that starts afresh)."""
    for f in (out / "parts").glob("*"):
        f.unlink()


def has_part(out: Path, i: int) -> bool:
    """Whether robot ``i`` is done: both of its part files are there."""
    stem = part_stem(out, i)
    return stem.with_suffix(".csv").exists() and stem.with_suffix(".json").exists()


def write_part(out: Path, i: int, rows: pd.DataFrame, notes: dict[str, Any]) -> Part:
    """Write robot ``i``'s part files; returns the part as :func:`load_parts` would read it back."""
    stem = part_stem(out, i)
    notes_text = json.dumps(notes, indent=2, default=json_default)

    def write_notes(p: Path) -> None:
        p.write_text(notes_text)

    atomic_write(stem.with_suffix(".json"), write_notes)
    loaded = as_loaded(rows)

    def write_rows(p: Path) -> None:
        write_csv(loaded, p)

    atomic_write(stem.with_suffix(".csv"), write_rows)
    return loaded, json.loads(notes_text)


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
        notes.append(json.loads(stem.with_suffix(".json").read_text()))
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
