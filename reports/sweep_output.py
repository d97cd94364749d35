"""The output folder of ``robocheck sweep``: checked before anything runs, written at the end.

``--out DIR`` (default ./robocheck-sweep) must be a folder or not exist yet; an existing folder
may hold only what a sweep writes there (``sweep.json``, ``sweep.csv``, ``counterexamples/``),
so a sweep never writes into, nor deletes from, a folder of other files. A refusal is one
line (exit 2), nothing written. The results are written when every task has finished: the
previous sweep's files are removed first (``sweep.json`` before anything else), the client's
replays write the counterexamples, then ``sweep.csv`` and last ``sweep.json``, each through
a temporary file renamed into place: a folder with a ``sweep.json`` holds one whole sweep.
"""

from __future__ import annotations

import csv
import io
import os
import shutil
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from refmodel.errors import RobocheckError
from reports.parts import finite_json_text

#: What a sweep writes in its folder (and the temporary files it renames into place).
SWEEP_FILES = ("sweep.json", "sweep.csv", "counterexamples", "sweep.json.tmp", "sweep.csv.tmp")
CSV_COLUMNS = ("property", "engine", "robots", "outcome", "tasks", "seconds", "counterexample", "reproduce",
               "message")


class SweepFolderError(RobocheckError, ValueError):
    """An --out that cannot hold a sweep (nothing is written)."""


def check_out(out: Path) -> None:
    """Refuse an --out that cannot hold a sweep's results (see the module docstring)."""
    if not str(out).strip():
        raise SweepFolderError("--out: empty path")
    if out.exists() or out.is_symlink():
        if not out.is_dir():
            raise SweepFolderError(f"{out}: --out: exists and is not a folder")
        others = sorted(p.name for p in out.iterdir() if p.name not in SWEEP_FILES)
        if others:
            shown = ", ".join(others[:3]) + (" ..." if len(others) > 3 else "")
            raise SweepFolderError(f"{out}: --out: the folder holds other files ({shown}): it is not a robocheck "
                                   "sweep folder (give a new or empty folder)")
        for name, is_ok in (("sweep.json", Path.is_file), ("sweep.csv", Path.is_file),
                            ("counterexamples", Path.is_dir)):
            if (out / name).exists() and not is_ok(out / name):
                kind = "folder" if name == "counterexamples" else "file"
                raise SweepFolderError(f"{out / name}: exists and is not a {kind}: a sweep cannot write it "
                                       "(move it away)")
        existing = out
    else:
        existing = next((p for p in out.parents if p.exists()), Path("."))
        if not existing.is_dir():
            raise SweepFolderError(f"{out}: --out: {existing} is a file, not a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise SweepFolderError(f"{out}: --out: {existing} is not writable")


def clear(out: Path) -> Path:
    """Remove the previous sweep's files (sweep.json first); return the empty counterexample folder."""
    try:
        out.mkdir(parents=True, exist_ok=True)
        for name in ("sweep.json", "sweep.csv", "sweep.json.tmp", "sweep.csv.tmp"):
            (out / name).unlink(missing_ok=True)
        folder = out / "counterexamples"
        shutil.rmtree(folder, ignore_errors=True)
        folder.mkdir()
    except OSError as e:
        raise SweepFolderError(f"{out}: --out: cannot write the sweep there: {e.strerror or e}") from e
    return folder


def _atomic(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(path)


def csv_text(results: Sequence[dict[str, Any]]) -> str:
    """The table of results, one row per (property, engine)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for r in results:
        cx = r.get("counterexample") or {}
        w.writerow([r["property"], r["engine"], r["robots"], r["outcome"], r["tasks"], f"{r['seconds']:.3f}",
                    (cx.get("files") or {}).get("robot", ""), (cx.get("commands") or [""])[0],
                    r["message"].splitlines()[0] if r["message"] else ""])
    return buf.getvalue()


def write(out: Path, summary: dict[str, Any]) -> None:
    """sweep.csv, then sweep.json (the marker of a whole sweep), each renamed into place."""
    try:
        _atomic(out / "sweep.csv", csv_text(summary["results"]))
        _atomic(out / "sweep.json", finite_json_text(summary) + "\n")
    except OSError as e:
        raise SweepFolderError(f"{out}: --out: cannot write the sweep there: {e.strerror or e}") from e


def table(summary: dict[str, Any]) -> list[str]:
    """Robots tried per property (rows) and engine (columns): a number when every robot held,
    ``FAIL n`` / ``ERROR n`` after n robots, ``skip`` when the engine lacks a quantity."""
    engines = summary["settings"]["engines"]
    props = summary["settings"]["properties"]
    cells = {(r["property"], r["engine"]): r for r in summary["results"]}

    def cell(p: str, e: str) -> str:
        r = cells[(p, e)]
        return {"passed": str(r["robots"]), "skipped": "skip", "failed": f"FAIL {r['robots']}",
                "error": f"ERROR {r['robots']}"}[r["outcome"]]

    w = max([len("robots tried"), *map(len, props)])
    cols = [max(len(e), 7, *(len(cell(p, e)) for p in props)) for e in engines]
    lines = [f"  {'robots tried':<{w}}  " + "  ".join(f"{e:>{c}}" for e, c in zip(engines, cols))]
    lines += [f"  {p:<{w}}  " + "  ".join(f"{cell(p, e):>{c}}" for e, c in zip(engines, cols)) for p in props]
    return lines
