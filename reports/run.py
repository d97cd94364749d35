"""``robocheck run``: robots x engines x quantities cross-checked, written incrementally.

Layout of the output folder::

    run.json          the settings (robots, engines, N, seed, quantities, tol, rotor model)
    parts/NNN.csv     the rows of one robot, written atomically when it is done
    parts/NNN.json    that robot's localisation findings and engine notes
    results.csv       all rows (robot, engine, quantity, sample, abs_err, rel_err, tol, verdict, seed, message)
    summary.json      the matrix robot x engine x quantity: worst relative error and verdict
    junit.xml         one test case per robot x engine x quantity
    index.html        the report (reports/html.py)

An interrupted run keeps the robots it finished; ``--resume`` computes only the missing
ones (same settings required) and assembles the same results as an uninterrupted run.
A robot or engine that fails to build becomes an ``error`` row; the run goes on.
"""

from __future__ import annotations

import functools
import json
import os
import shutil
import sys
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from adapters.registry import REFERENCE, engine_factory, make_engine
from cases.catalog import bundled_cases, resolve_robot
from refmodel.errors import RobocheckError
from refmodel.sampling import sample_states
from reports import tolerances as tp
from reports.crosscheck import ALL_QUANTITIES, COLUMNS, crosscheck_robot
from reports.csv_rows import write_csv
from reports.rows import as_loaded, concat_rows, group_ids, read_part


class RunSettingsMismatch(RobocheckError, ValueError):
    """--resume on a folder written with other settings."""


@dataclass(frozen=True)
class RunSettings:
    """What a run computes; equal settings give equal results."""

    robots: tuple[str, ...]
    engines: tuple[str, ...]
    n_samples: int
    seed: int
    quantities: tuple[str, ...]
    tol: float
    rotor_model: str

    def to_json(self) -> dict[str, Any]:
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}


def default_engines() -> tuple[str, ...]:
    from adapters.registry import available_engines

    return tuple(e for e in available_engines() if e != REFERENCE)


def settings_from(robots: list[str] | None, engines: list[str] | None, n_samples: int, seed: int,
                  quantities: list[str] | None, tol: float, rotor_model: str) -> RunSettings:
    """Validate the arguments of a run (bad ones raise before anything is written)."""
    if n_samples < 1:
        raise RobocheckError(f"--n: must be >= 1, got {n_samples}")
    if not (tol > 0 and np.isfinite(tol)):
        raise RobocheckError(f"--tol: must be a positive number, got {tol}")
    if rotor_model not in ("armature", "full"):
        raise RobocheckError(f"--rotor-model: expected 'armature' or 'full', got {rotor_model!r}")
    robots = robots or [c.name for c in bundled_cases()]
    for spec in robots:
        resolve_robot(spec)  # bad robot files stop the run before any output (exit 2)
    engines = [e for e in (engines or list(default_engines())) if e != REFERENCE]
    if not engines:
        raise RobocheckError("--engines: no engine to compare with the reference (install robocheck[engines])")
    for e in engines:
        engine_factory(e)  # unknown engines / missing packages: exit 2
    quantities = quantities or list(ALL_QUANTITIES)
    for q in quantities:
        if q not in ALL_QUANTITIES:
            raise RobocheckError(f"--quantities: unknown quantity {q!r} (known: {', '.join(ALL_QUANTITIES)})")
    return RunSettings(tuple(robots), tuple(engines), n_samples, seed, tuple(quantities), tol, rotor_model)


def _atomic_write(path: Path, write: Callable[[Path], object]) -> None:
    tmp = path.with_name(path.name + ".part")
    write(tmp)
    os.replace(tmp, path)


def _progress(i: int, total: int, label: str, t0: float) -> None:
    width = 30
    done = int(width * i / total)
    line = f"\r[{'#' * done}{'.' * (width - done)}] {i}/{total} robots  {time.perf_counter() - t0:6.1f} s  {label:<28}"
    if sys.stderr.isatty():
        print(line, end="" if i < total else "\n", file=sys.stderr, flush=True)
    else:
        print(line.strip(), file=sys.stderr, flush=True)


def _robot_label(spec: str) -> str:
    return spec if spec in {c.name for c in bundled_cases()} else Path(spec).stem


def robot_labels(specs: tuple[str, ...] | list[str]) -> list[str]:
    """The ``robot`` label of each robot of a run: its bundled name or its file's stem, made
    unique ("panda-2") when two robots would share one (/a/arm.urdf and /b/arm.urdf, or a
    robot given twice), so that their rows never merge."""
    labels: list[str] = []
    for spec in specs:
        base = label = _robot_label(spec)
        k = 2
        while label in labels:
            label, k = f"{base}-{k}", k + 1
        labels.append(label)
    return labels


def check_one_robot(spec: str, settings: RunSettings, label: str | None = None) -> tuple[pd.DataFrame, dict[str, Any]]:
    """Rows and notes (localisation, engine errors) of one robot; never raises for engine failures.
    ``label``: the rows' robot label (default: :func:`robot_labels` of this robot alone)."""
    label = label or _robot_label(spec)
    robot = resolve_robot(spec)
    states = sample_states(robot, settings.n_samples, settings.seed)
    engines: dict[str, Any] = {}
    extra_rows: list[dict[str, Any]] = []
    notes: dict[str, Any] = {"robot": label, "notes": list(robot.notes), "engines": {}}
    for name in settings.engines:
        try:
            engines[name] = make_engine(name, robot, settings.rotor_model, batched=True)
            notes["engines"][name] = "built"
        except Exception as e:  # an engine failing to build is a result
            msg = f"{type(e).__name__}: {e}".splitlines()[0]
            notes["engines"][name] = msg
            verdict = tp.NOT_AVAILABLE if "rotor model" in msg else tp.ERROR
            extra_rows += [{"robot": label, "engine": name, "quantity": q, "sample": -1, "abs_err": np.nan,
                            "rel_err": np.nan, "tol": np.nan, "verdict": verdict, "seed": settings.seed,
                            "message": msg} for q in _subquantities(settings.quantities)]
    result = crosscheck_robot(robot, label, engines, states, seed=settings.seed,
                              rotor_model=settings.rotor_model,  # type: ignore[arg-type]
                              quantities=settings.quantities, tol=settings.tol)
    rows = pd.concat([result.rows, pd.DataFrame(extra_rows, columns=COLUMNS)], ignore_index=True) \
        if extra_rows else result.rows
    notes["localisation"] = result.localisation
    notes["cond_M_max"] = _cond_max(result)
    return rows, notes


def _cond_max(result: Any) -> float | None:
    if result.cond is None or not np.isfinite(result.cond).any():
        return None
    return float(np.nanmax(result.cond))


def _subquantities(quantities: tuple[str, ...]) -> list[str]:
    return [s for q in quantities for s in (("fk_pos", "fk_rot") if q == "fk" else (q,))]


def run(settings: RunSettings, out: Path, *, resume: bool = False, html: bool = True,
        properties: str | None = None) -> dict[str, Any]:
    """Compute (or complete, with ``resume``) the run into ``out``; returns the summary.

    ``properties``: also run the property suite on the engines under this Hypothesis profile
    (:func:`reports.properties.run_suite`; always re-run, also on ``resume``).
    """
    from reports.allocator import keep_freed_memory

    keep_freed_memory()  # the batched reference's temporaries are reused, not page-faulted (docs/performance.md)
    out.mkdir(parents=True, exist_ok=True)
    parts = out / "parts"
    parts.mkdir(exist_ok=True)
    manifest = out / "run.json"
    if resume and manifest.exists():
        old = json.loads(manifest.read_text())
        if old != settings.to_json():
            raise RunSettingsMismatch(f"{manifest}: settings: --resume needs the same settings as the "
                                      f"interrupted run ({old}), got {settings.to_json()}")
    else:
        for f in parts.glob("*"):
            f.unlink()
        _atomic_write(manifest, lambda p: p.write_text(json.dumps(settings.to_json(), indent=2)))
    t0 = time.perf_counter()
    total = len(settings.robots)
    fresh: dict[int, tuple[pd.DataFrame, dict[str, Any]]] = {}  # parts computed here: not read back
    for i, (spec, label) in enumerate(zip(settings.robots, robot_labels(settings.robots))):
        stem = parts / f"{i:03d}"
        if resume and stem.with_suffix(".csv").exists() and stem.with_suffix(".json").exists():
            _progress(i + 1, total, f"{label} (kept)", t0)
            continue
        _progress(i, total, label, t0)
        try:
            rows, notes = check_one_robot(spec, settings, label)
        except Exception as e:  # a robot failing to load or crashing: an error row, the run goes on
            msg = f"{type(e).__name__}: {e}".splitlines()[0]
            rows = pd.DataFrame([{"robot": label, "engine": "(robot)", "quantity": "build",
                                  "sample": -1, "abs_err": np.nan, "rel_err": np.nan, "tol": np.nan,
                                  "verdict": tp.ERROR, "seed": settings.seed, "message": msg}], columns=COLUMNS)
            notes = {"robot": label, "error": msg, "localisation": {}}

        notes_text = json.dumps(notes, indent=2, default=_json)

        def write_notes(p: Path, text: str = notes_text) -> None:
            p.write_text(text)

        _atomic_write(stem.with_suffix(".json"), write_notes)
        rows = as_loaded(rows)

        def write_rows(p: Path, r: pd.DataFrame = rows) -> None:
            write_csv(r, p)

        _atomic_write(stem.with_suffix(".csv"), write_rows)
        fresh[i] = (rows, json.loads(notes_text))  # the notes as load_parts reads them back
    _progress(total, total, "done", t0)
    props = None
    if properties:
        from reports.properties import run_suite

        props = run_suite(settings.engines, out, properties)
    return assemble(out, settings, duration=time.perf_counter() - t0, html=html, properties=props, parts=fresh)


def _json(o: Any) -> Any:
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, (np.floating,)):
        return float(o)
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o).__name__)


def load_parts(out: Path, settings: RunSettings,
               parts: dict[int, tuple[pd.DataFrame, dict[str, Any]]] | None = None,
               ) -> tuple[pd.DataFrame, list[dict[str, Any]]]:
    """All rows and notes of the run, in robot order (:mod:`reports.rows`): from ``parts``
    (robot index -> rows as :func:`reports.rows.as_loaded` gives them, notes as JSON gives
    them) where given, else from the part files."""
    frames, notes = [], []
    for i in range(len(settings.robots)):
        if parts is not None and i in parts:
            frames.append(parts[i][0])
            notes.append(parts[i][1])
            continue
        stem = out / "parts" / f"{i:03d}"
        frames.append(read_part(stem.with_suffix(".csv")))
        notes.append(json.loads(stem.with_suffix(".json").read_text()))
    return concat_rows(frames), notes


def _concatenate_parts(out: Path, settings: RunSettings, dest: Path) -> None:
    """results.csv = the parts' rows in order under one header: the same text that writing the
    loaded frame would give (the parts are written by the same writer), without formatting
    every float a second time."""
    with dest.open("wb") as fh:
        if not settings.robots:
            fh.write((",".join(COLUMNS) + "\n").encode())
        for i in range(len(settings.robots)):
            with (out / "parts" / f"{i:03d}.csv").open("rb") as part:
                header = part.readline()
                if i == 0:
                    fh.write(header)
                shutil.copyfileobj(part, fh)




def matrix(df: pd.DataFrame) -> list[dict[str, Any]]:
    """One cell per (robot, engine, quantity): worst relative error, verdict, counts."""
    if not len(df):
        return []
    # Column-wise over integer group ids (per-group pandas operations on string columns cost
    # ~0.5 s per 100k rows): groups in order of first appearance, as groupby(sort=False).
    gid = group_ids(df, ("robot", "engine", "quantity"))
    G = int(gid.max()) + 1
    row = np.arange(len(df))
    first = np.full(G, len(df))
    np.minimum.at(first, gid, row)
    codes, uniques = pd.factorize(df.verdict)  # on a categorical: its codes, no string compared
    uniques = list(uniques)
    order = tp.VERDICT_ORDER
    rank = np.array([order.index(v) if v in order else len(order) for v in uniques])[codes]

    def is_verdict(v: str) -> np.ndarray:
        return codes == uniques.index(v) if v in uniques else np.zeros(len(df), dtype=bool)

    best = np.full(G, len(tp.VERDICT_ORDER))
    np.minimum.at(best, gid, rank)
    rel = pd.to_numeric(df.rel_err, errors="coerce").to_numpy(dtype=float)
    finite = ~np.isnan(rel)
    key = np.where(finite, rel, -np.inf)
    top = np.full(G, -np.inf)
    np.maximum.at(top, gid, key)
    at_top = key == top[gid]  # per group: the first row holding its largest rel
    worst = np.full(G, len(df))
    np.minimum.at(worst, gid[at_top], row[at_top])
    has_rel = np.bincount(gid, weights=finite, minlength=G) > 0
    sample = df["sample"].to_numpy()
    counts = {name: np.bincount(gid, weights=mask, minlength=G).astype(int) for name, mask in
              (("samples", sample >= 0), ("discrepancies", is_verdict(tp.DISCREPANCY)),
               ("errors", is_verdict(tp.ERROR)))}
    codes, messages = pd.factorize(df.message)  # NaN -> -1
    messages = list(messages)
    has_msg = (codes >= 0) & np.array([isinstance(m, str) and m != "" for m in messages] + [False])[codes]
    msg_row = np.full(G, len(df))
    np.minimum.at(msg_row, gid[has_msg], row[has_msg])
    robots, engines, quantities = (df[c].iloc[first].tolist() for c in ("robot", "engine", "quantity"))
    verdict_of_first = df.verdict.iloc[first].tolist()
    cells = []
    for g in range(G):
        w = worst[g]
        cells.append({
            "robot": robots[g], "engine": engines[g], "quantity": quantities[g],
            "verdict": tp.VERDICT_ORDER[best[g]] if best[g] < len(tp.VERDICT_ORDER) else verdict_of_first[g],
            "worst_rel_err": float(rel[w]) if has_rel[g] else None,
            "worst_sample": int(sample[w]) if has_rel[g] else None,
            "samples": int(counts["samples"][g]),
            "discrepancies": int(counts["discrepancies"][g]),
            "errors": int(counts["errors"][g]),
            "message": messages[codes[msg_row[g]]] if msg_row[g] < len(df) else "",
        })
    return cells


def assemble(out: Path, settings: RunSettings, *, duration: float, html: bool = True,
             properties: dict[str, Any] | None = None,
             parts: dict[int, tuple[pd.DataFrame, dict[str, Any]]] | None = None) -> dict[str, Any]:
    """Write results.csv, summary.json, junit.xml (and index.html) from the finished parts.

    ``properties``: the property suite's results (:func:`reports.properties.run_suite`), kept
    in the summary under ``properties`` and shown in the report. ``parts``: the parts this
    process computed, in memory (:func:`load_parts`), so they are not parsed back.
    """
    df, notes = load_parts(out, settings, parts)
    cells = matrix(df)
    summary = {
        "settings": settings.to_json(),
        "versions": dict(engine_versions()),
        "duration_s": round(duration, 3),
        "robots": len(settings.robots),
        "rows": len(df),
        "discrepancies": int((df.verdict == tp.DISCREPANCY).sum()),
        "errors": int((df.verdict == tp.ERROR).sum()),
        "cells": cells,
        "robot_notes": notes,
        "policy": {"tol": settings.tol, "floor": tp.FLOOR,
                   "qdd": "tol x cond(B) (solved quantity)", "scale": "max |X_ref| over the sweep, floored"},
    }
    if properties is not None:
        summary["properties"] = properties
    _atomic_write(out / "results.csv", lambda p: _concatenate_parts(out, settings, p))
    _atomic_write(out / "summary.json", lambda p: p.write_text(json.dumps(summary, indent=2, default=_json)))
    from reports.junit import junit_xml

    _atomic_write(out / "junit.xml", lambda p: p.write_text(junit_xml(summary), encoding="utf-8"))
    if html:
        from reports.html import render_report

        render_report(out, df, summary)
    return summary


@functools.cache
def engine_versions() -> dict[str, str]:
    """Versions of Python and the packages behind the results (read once per process)."""
    import importlib.metadata as md

    out = {"python": sys.version.split()[0]}
    for dist in ("robocheck", "numpy", "pin", "mujoco", "pandas"):
        try:
            out[dist] = md.version(dist)
        except md.PackageNotFoundError:
            out[dist] = "not installed"
    return out


def print_summary(summary: dict[str, Any], out: Path) -> None:
    """A compact terminal summary: one line per robot x engine, worst error and verdict."""
    cells = [c for c in summary["cells"] if c["engine"] != REFERENCE]
    by: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for c in cells:
        by.setdefault((c["robot"], c["engine"]), []).append(c)
    w = max((len(r) for r, _ in by), default=5)
    for (robot, engine), cs in by.items():
        bad = [c["quantity"] for c in cs if c["verdict"] in (tp.DISCREPANCY, tp.ERROR)]
        worst = max((c["worst_rel_err"] for c in cs if c["worst_rel_err"] is not None
                     and c["verdict"] != tp.MODELLING), default=None)
        na = sum(c["verdict"] == tp.NOT_AVAILABLE for c in cs)
        mark = "ok " if not bad else "BAD"
        worst_s = f"{worst:.1e}" if worst is not None else "   -   "
        extra = f"  not available: {na}" if na else ""
        print(f"{mark} {robot:<{w}}  {engine:<10} worst rel err {worst_s}  "
              f"{'discrepant: ' + ', '.join(bad) if bad else ''}{extra}")
    s = summary["settings"]
    verdict = "all agree" if not summary["discrepancies"] and not summary["errors"] else \
        f"{summary['discrepancies']} discrepant samples, {summary['errors']} errors"
    print(f"robocheck run: {summary['robots']} robots x {len(s['engines'])} engines x {len(s['quantities'])} "
          f"quantities x {s['n_samples']} states (seed {s['seed']}): {verdict}; {summary['duration_s']:.1f} s; "
          f"report: {out / 'index.html'}")
