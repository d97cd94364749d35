"""The output folder of ``robocheck run``, checked before anything is written.

``--out`` must be a folder or not exist yet (a file, or a path under a file, is refused); an
existing folder that holds anything must be a robocheck report folder (its run.json holds the
settings of a run), so a run never writes into, nor deletes from, a folder of other files; of
``parts/`` only the part files are ever deleted. ``--resume`` needs the settings of the run
that wrote the folder. Every refusal is a one-line error (exit code 2), nothing written.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Protocol

from refmodel.errors import RobocheckError
from reports.parts import PARQUET_DIR, PART_NAME, atomic_write, clear_parts


class RunSettingsMismatch(RobocheckError, ValueError):
    """--resume on a folder written with other settings."""


class OutputFolderError(RobocheckError, ValueError):
    """An --out that cannot hold a report: a file, under a file, a folder of other files, a
    damaged run.json (nothing is written)."""


class Settings(Protocol):
    """What the folder needs of a run's settings (:class:`reports.run.RunSettings`)."""

    def to_json(self) -> dict[str, Any]: ...


#: The files of a report folder, by name (the HTML report adds robot-*.html beside them).
OUTPUT_FILES = ("run.json", "results.csv", "summary.json", "junit.xml", "index.html", "report.css", "report.js")
#: The keys every run.json holds (an older one may lack later additions such as builds).
MANIFEST_KEYS = ("robots", "engines", "n_samples", "seed", "quantities", "tol", "rotor_model")


def prepare_out(out: Path, settings: Settings, resume: bool) -> bool:
    """Check that ``out`` can hold this run's report (see the module docstring) and prepare it:
    with ``resume`` and a run.json of these settings, keep its parts (returns True); otherwise
    delete the part files and write run.json (returns False). Raises :class:`OutputFolderError`
    or :class:`RunSettingsMismatch` before writing anything."""
    if not str(out).strip():
        raise OutputFolderError("--out: empty path")
    if out.exists() or out.is_symlink():
        if not out.is_dir():
            raise OutputFolderError(f"{out}: --out: exists and is not a folder (a report is never written over a file)")
    else:
        blocker = next((p for p in out.parents if p.exists() and not p.is_dir()), None)
        if blocker is not None:
            raise OutputFolderError(f"{out}: --out: {blocker} is a file, not a folder")
    manifest = out / "run.json"
    old = _read_manifest(out) if out.is_dir() else None
    for name in OUTPUT_FILES:
        if (out / name).exists() and not (out / name).is_file():
            raise OutputFolderError(f"{out / name}: exists and is not a file: a run cannot write it (move it away)")
    for folder in ("parts", PARQUET_DIR):
        if (out / folder).exists() and not (out / folder).is_dir():
            raise OutputFolderError(f"{out / folder}: exists and is not a folder: a run keeps its parts there "
                                    "(move it away)")
    if (out / "parts").is_dir():
        for f in sorted((out / "parts").iterdir()):
            if PART_NAME.fullmatch(f.name) and not f.is_file():
                raise OutputFolderError(f"{f}: exists and is not a file: a run cannot write its part there "
                                        "(move it away)")
    keep = resume and old is not None
    if keep and old != settings.to_json():
        raise RunSettingsMismatch(f"{manifest}: settings: --resume needs the same settings as the "
                                  f"interrupted run ({old}), got {settings.to_json()}")
    try:
        (out / "parts").mkdir(parents=True, exist_ok=True)
        if not keep:
            clear_parts(out)
            atomic_write(manifest, lambda p: p.write_text(json.dumps(settings.to_json(), indent=2)))
    except OSError as e:
        raise OutputFolderError(f"{out}: --out: cannot write the report there: {e.strerror or e}") from e
    return keep


def _read_manifest(out: Path) -> dict[str, Any] | None:
    """The settings in ``out/run.json``; None for a folder without one that holds nothing (or
    only an empty parts/). A folder of other files, or a run.json that holds no run's
    settings, is an :class:`OutputFolderError`: such a folder is not a report's."""
    manifest = out / "run.json"
    if not (manifest.exists() or manifest.is_symlink()):
        others = [p.name for p in out.iterdir() if not (p.name == "parts" and p.is_dir() and not any(p.iterdir()))]
        parts = out / "parts"
        if any((out / name).exists() for name in (*OUTPUT_FILES, PARQUET_DIR)) or (
                parts.is_dir() and any(PART_NAME.fullmatch(f.name) for f in parts.iterdir())):
            raise OutputFolderError(f"{manifest}: missing: the folder looks like a report, but the settings of its "
                                    "run are unknown, so its parts can be neither kept nor replaced safely: delete "
                                    "the folder or give another --out")
        if others:
            shown = ", ".join(sorted(others)[:3]) + (" ..." if len(others) > 3 else "")
            raise OutputFolderError(f"{out}: --out: the folder holds other files ({shown}) and no run.json: it is "
                                    "not a robocheck report folder (give a new or empty folder)")
        return None
    why = "not the settings of a robocheck run: --out another folder, or delete this one"
    if not manifest.is_file():
        raise OutputFolderError(f"{manifest}: not a file: {why}")
    try:
        data = json.loads(manifest.read_bytes().decode("utf-8"))
    except UnicodeDecodeError:
        raise OutputFolderError(f"{manifest}: not UTF-8 text: {why}") from None
    except json.JSONDecodeError as e:
        raise OutputFolderError(f"{manifest}: not valid JSON ({e.msg}, line {e.lineno}): {why}") from None
    except OSError as e:
        raise OutputFolderError(f"{manifest}: cannot be read ({e.strerror or e}): {why}") from None
    if not isinstance(data, dict) or not all(k in data for k in MANIFEST_KEYS):
        missing = [k for k in MANIFEST_KEYS if not isinstance(data, dict) or k not in data]
        raise OutputFolderError(f"{manifest}: no {', '.join(missing)}: {why}")
    return data
