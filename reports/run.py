"""``robocheck run``: robots x engines x quantities cross-checked, written incrementally.

The settings of a run (:class:`RunSettings`), the check of one robot against every engine
on one chunk of its states (:func:`check_one_robot`; :mod:`reports.chunks`), and the runner:
the parts (robot x chunk) one at a time or as Dask tasks, each written as a part
(:mod:`reports.parts`) when it is done, then the result files assembled (:func:`assemble`;
the matrix and summary.json, merged from the parts' digests: :mod:`reports.summary`).

Layout of the output folder::

    run.json          the settings (robots, engines, N, seed, quantities, tol, rotor model, build modes)
    parts/NNN.csv     the rows of one robot (parts/NNN-CCCC.csv: its chunk CCCC when N > 1000), written
                      atomically when done
    parts/NNN.json    that part's localisation findings and engine notes
    results.csv       all rows (robot, engine, build, quantity, sample, abs_err, rel_err, tol, verdict, seed, message)
    results.parquet/  with --format parquet, instead of the CSV parts and results.csv: one Parquet file per part
    summary.json      the matrix robot x engine x build mode x quantity: worst relative error and verdict
    junit.xml         one test case per robot x engine x build mode x quantity
    index.html        the report (reports/html/)

Every engine with a model importer is checked in both build modes by default (``--build``):
on the model its adapter built and on the one its importer read from the robot file
(:mod:`adapters.native_source`); the rows' ``build`` column says which.

An interrupted run keeps the robots it finished; ``--resume`` computes only the missing
ones (same settings required) and assembles the same results as an uninterrupted run. A
kept part is checked first (:func:`reports.parts.kept_part`: written under these settings,
for this robot, its CSV of the recorded size and checksum); a damaged one is recomputed,
with a note on stderr. A robot or engine that fails to build becomes an ``error`` row; the
run goes on.

Bad settings (:func:`settings_from`), a run that would not fit in memory
(:mod:`reports.budget`) and an unusable output folder (:mod:`reports.out_folder`) all raise
before the first write (exit code 2).
"""

from __future__ import annotations

import hashlib
import json
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from adapters.native_source import BUILD_MODES, NativeSourceUnavailable
from adapters.registry import REFERENCE, engine_factory, make_engine
from cases.catalog import bundled_cases, resolve_robot
from refmodel.errors import RobocheckError
from refmodel.robot import Robot
from reports import tolerances as tp
from reports.chunks import SHOWN_PER_CHUNK, chunk_range, chunk_states, n_chunks
from reports.crosscheck import ALL_QUANTITIES, COLUMNS, crosscheck_robot, row_quantities
from reports.out_folder import prepare_out
from reports.parts import (
    FORMATS,
    Part,
    atomic_write,
    concatenate_parts,
    finite_json_text,
    kept_part,
    part_name,
    read_back,
    write_part,
)
from reports.robot_notes import merge_chunk_notes
from reports.rows import concat_rows, engine_label
from reports.summary import build_summary, digest, merge_digests

#: The seeds a run takes: those of numpy's generators that every tool can repeat (32 bits).
SEED_MAX = 2**32 - 1
#: Robot files whose end-effector link --ee-link chooses.
EE_LINK_SUFFIXES = (".urdf", ".xml", ".mjcf")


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
    #: the engines' build modes checked: ("built",), ("native",) or both (adapters.native_source)
    builds: tuple[str, ...] = BUILD_MODES
    #: --ee-link: the end-effector link of every URDF/MJCF robot given as a path (None: the file's default)
    ee_link: str | None = None
    #: --format: the rows as CSV parts and results.csv, or as a Parquet dataset (reports.parts)
    format: str = "csv"

    def to_json(self) -> dict[str, Any]:
        out = {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}
        if out["ee_link"] is None:  # run.json of runs without --ee-link as before
            del out["ee_link"]
        if out["format"] == "csv":  # and of CSV runs
            del out["format"]
        return out

    def stamp(self) -> str:
        """A digest of the settings, recorded in every part (a part of another run is recomputed)."""
        return hashlib.sha256(json.dumps(self.to_json(), sort_keys=True).encode()).hexdigest()[:16]


def default_engines() -> tuple[str, ...]:
    """Every available engine except the reference."""
    from adapters.registry import available_engines

    return tuple(e for e in available_engines() if e != REFERENCE)


def settings_from(robots: list[str] | None, engines: list[str] | None, n_samples: int, seed: int,
                  quantities: list[str] | None, tol: float, rotor_model: str, build: str = "both", *,
                  ee_link: str | None = None, fmt: str = "csv") -> RunSettings:
    """Validate the arguments of a run (bad ones raise before anything is written).

    ``robots``, ``engines``, ``quantities``: None for the defaults (every bundled robot, every
    available engine, every quantity); an empty list or a name given twice is refused.
    ``build``: "built" (the adapters build each model from robocheck's description),
    "native" (each engine's importer reads the robot file; DH robots through their export)
    or "both" (the default: every robot is given as a file). ``ee_link``: the end-effector
    link of every URDF/MJCF robot given as a path. ``fmt``: "csv" or "parquet" (:mod:`reports.parts`).
    A run that would not fit in memory is refused (:func:`reports.budget.check_run`)."""
    from reports.budget import check_run

    if n_samples < 1:
        raise RobocheckError(f"--n: must be >= 1, got {n_samples}")
    if not 0 <= seed <= SEED_MAX:
        raise RobocheckError(f"--seed: must be an integer from 0 to {SEED_MAX} (2**32 - 1), got {seed}")
    if not (tol > 0 and np.isfinite(tol)):
        raise RobocheckError(f"--tol: must be a positive number, got {tol}")
    if build not in ("built", "native", "both"):
        raise RobocheckError(f"--build: expected 'built', 'native' or 'both', got {build!r}")
    if rotor_model not in ("armature", "full"):
        raise RobocheckError(f"--rotor-model: expected 'armature' or 'full', got {rotor_model!r}")
    if fmt not in FORMATS:
        raise RobocheckError(f"--format: expected {' or '.join(map(repr, FORMATS))}, got {fmt!r}")
    if robots is None:
        robots = [c.name for c in bundled_cases()]
    elif not robots:
        raise RobocheckError("robots: no robot given")
    if ee_link is not None and not any(takes_ee_link(r) for r in robots):
        raise RobocheckError(f"--ee-link: {ee_link!r} applies to URDF and MJCF robots given as paths, and the run "
                             "has none")
    loaded = [resolve_run_robot(spec, ee_link) for spec in robots]  # bad robot files: exit 2, nothing written
    _check_unique_robots(robots, ee_link)
    if engines is not None and not engines:
        raise RobocheckError("--engines: no engine given")
    engines = [e for e in (engines if engines is not None else list(default_engines())) if e != REFERENCE]
    for i, e in enumerate(engines):
        if e in engines[:i]:
            raise RobocheckError(f"--engines: {e!r} given twice")
    if not engines:
        raise RobocheckError("--engines: no engine to compare with the reference "
                             "(pip install 'robocheck[all-engines]' brings five more)")
    for e in engines:
        engine_factory(e)  # unknown engines / missing packages / not a factory: exit 2
        if ":" in e:
            _check_plugin(e, loaded[0], rotor_model)
    if quantities is not None and not quantities:
        raise RobocheckError(f"--quantities: empty list (known: {', '.join(ALL_QUANTITIES)})")
    quantities = quantities if quantities is not None else list(ALL_QUANTITIES)
    for i, q in enumerate(quantities):
        if q not in ALL_QUANTITIES:
            raise RobocheckError(f"--quantities: unknown quantity {q!r} (known: {', '.join(ALL_QUANTITIES)})")
        if q in quantities[:i]:
            raise RobocheckError(f"--quantities: {q!r} given twice")
    builds = BUILD_MODES if build == "both" else (build,)
    check_run([(spec, r.n) for spec, r in zip(robots, loaded)], n_samples, quantities, engines,
              len(builds))
    return RunSettings(tuple(robots), tuple(engines), n_samples, seed, tuple(quantities), tol, rotor_model, builds,
                       ee_link, fmt)


def takes_ee_link(spec: str) -> bool:
    """Whether --ee-link applies to the robot ``spec``: a URDF or MJCF file given as a path."""
    return spec not in {c.name for c in bundled_cases()} and Path(spec).suffix.lower() in EE_LINK_SUFFIXES


def resolve_run_robot(spec: str, ee_link: str | None = None) -> Robot:
    """The robot ``spec`` of a run: ``ee_link`` (--ee-link) applies to URDF and MJCF files given
    as paths; bundled robots keep their own end-effector link, TOML robots have none to choose."""
    return resolve_robot(spec, ee_link=ee_link) if ee_link is not None and takes_ee_link(spec) else resolve_robot(spec)


def _check_unique_robots(robots: list[str], ee_link: str | None) -> None:
    """Refuse a robot given twice (the same name, or the same file with the same end-effector link)."""
    cases = {c.name: c for c in bundled_cases()}
    seen: dict[tuple[str, str | None], str] = {}
    for spec in robots:
        if spec in cases:
            key = (str(cases[spec].path.resolve()), cases[spec].ee_link)
        else:
            key = (str(Path(spec).resolve()), ee_link if takes_ee_link(spec) else None)
        if key in seen:
            first = seen[key]
            same = "given twice" if first == spec else f"and {first!r} are the same robot ({key[0]})"
            raise RobocheckError(f"robots: {spec!r} {same}: give each robot once")
        seen[key] = spec


def _check_plugin(spec: str, robot: Robot, rotor_model: str) -> None:
    """Build a module:attribute engine once on the run's first robot: what it returns must be an
    engine (exit 2 before anything is written); a factory that raises is left to the run, where
    it becomes an error row."""
    from adapters.registry import NotAnEngine

    try:
        make_engine(spec, robot, rotor_model, batched=True)
    except NotAnEngine:
        raise
    except Exception:  # an engine failing to build is a result of the run, not bad input
        pass


def _progress(i: int, total: int, label: str, t0: float, unit: str = "robots") -> None:
    width = 30
    done = int(width * i / total)
    line = f"\r[{'#' * done}{'.' * (width - done)}] {i}/{total} {unit}  {time.perf_counter() - t0:6.1f} s  {label:<28}"
    if sys.stderr.isatty():
        print(line, end="" if i < total else "\n", file=sys.stderr, flush=True)
    elif total <= 50 or i in (0, total) or (10 * i) // total != (10 * (i - 1)) // total:  # a line per tenth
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


def check_one_robot(spec: str, settings: RunSettings, label: str | None = None,
                    chunk: int = 0) -> tuple[pd.DataFrame, dict[str, Any]]:
    """Rows and notes (localisation, engine errors) of one robot on chunk ``chunk`` of the run's
    states (:mod:`reports.chunks`; the rows' samples are numbered in the whole run); never raises
    for engine failures. ``label``: the rows' robot label (default: :func:`robot_labels` of this
    robot alone)."""
    return _check_chunk(resolve_run_robot(spec, settings.ee_link), settings, label or _robot_label(spec), chunk)


def _check_chunk(robot: Robot, settings: RunSettings, label: str, chunk: int) -> tuple[pd.DataFrame, dict[str, Any]]:
    start, _ = chunk_range(settings.n_samples, chunk)
    states = chunk_states(robot, settings.n_samples, settings.seed, chunk)
    engines: dict[str, Any] = {}
    extra_rows: list[dict[str, Any]] = []
    notes: dict[str, Any] = {"robot": label, "notes": list(robot.notes), "engines": {}}
    for name, build in ((e, b) for e in settings.engines for b in settings.builds):
        key = engine_label(name, build)
        try:
            engines[key] = make_engine(name, robot, settings.rotor_model, batched=True, build=build)
            notes["engines"][key] = "built"
            if build == "native":
                source = getattr(engines[key], "native_source", None)
                warned = [str(w) for w in getattr(engines[key], "import_warnings", ())]
                notes.setdefault("native", {})[key] = {"origin": source.origin, "notes": list(source.notes),
                                                       "importer": warned} if source is not None else {}
        except Exception as e:  # an engine failing to build is a result
            msg = f"{type(e).__name__}: {e}".splitlines()[0]
            notes["engines"][key] = msg
            unavailable = "rotor model" in msg or isinstance(e, NativeSourceUnavailable)
            verdict = tp.NOT_AVAILABLE if unavailable else tp.ERROR
            if chunk == 0:  # once per run, not once per chunk
                extra_rows += [{"robot": label, "engine": name, "build": build, "quantity": q, "sample": -1,
                                "abs_err": np.nan, "rel_err": np.nan, "tol": np.nan, "verdict": verdict,
                                "seed": settings.seed, "message": msg} for q in _subquantities(settings.quantities)]
    result = crosscheck_robot(robot, label, engines, states, seed=settings.seed,
                              rotor_model=settings.rotor_model,  # type: ignore[arg-type]
                              quantities=settings.quantities, tol=settings.tol)
    rows = result.rows
    if start:  # the samples of the whole run
        sample = rows["sample"].to_numpy()
        rows = rows.assign(sample=np.where(sample >= 0, sample + start, sample))
    if extra_rows:
        rows = pd.concat([rows, pd.DataFrame(extra_rows, columns=COLUMNS)], ignore_index=True)
    notes["localisation"] = result.localisation
    notes["cond_M_max"] = _cond_max(result)
    return rows, notes


def _cond_max(result: Any) -> float | None:
    if result.cond is None or not np.isfinite(result.cond).any():
        return None
    return float(np.nanmax(result.cond))


def _subquantities(quantities: tuple[str, ...]) -> list[str]:
    return [s for q in quantities for s in row_quantities(q)]


@dataclass
class Done:
    """What a run keeps in memory of a finished part: the digest of its rows
    (:func:`reports.summary.digest`), its notes, and its rows (all of them for a robot of one
    chunk; else those the report shows, :func:`shown_rows`)."""

    digest: dict[str, Any]
    notes: dict[str, Any]
    rows: pd.DataFrame


def shown_rows(rows: pd.DataFrame, chunk: int, chunks: int) -> pd.DataFrame:
    """The rows of chunk ``chunk`` (of ``chunks``) that the report shows: every row of the first
    chunk; of a later one the rows that do not agree (at most :data:`SHOWN_PER_CHUNK`)."""
    if chunk == 0 or chunks == 1:
        return rows
    keep = ~rows.verdict.isin([tp.AGREES, tp.NOT_AVAILABLE]).to_numpy()
    return rows.iloc[np.flatnonzero(keep)[:SHOWN_PER_CHUNK]].reset_index(drop=True)


def done_part(part: Part, chunk: int, chunks: int) -> Done:
    """The :class:`Done` of a written or kept part."""
    return Done(digest(part[0]), part[1], shown_rows(part[0], chunk, chunks))


def part_tasks(settings: RunSettings) -> list[tuple[str, int, int, str, str]]:
    """The parts of a run in order: (name, robot index, chunk, robot spec, robot label)."""
    chunks = n_chunks(settings.n_samples)
    return [(part_name(i, c, chunks), i, c, spec, label)
            for i, (spec, label) in enumerate(zip(settings.robots, robot_labels(settings.robots)))
            for c in range(chunks)]


def run(settings: RunSettings, out: Path, *, resume: bool = False, html: bool = True,
        properties: str | None = None, workers: int | None = None, scheduler: str | None = None) -> dict[str, Any]:
    """Compute (or complete, with ``resume``) the run into ``out``; returns the summary.

    ``properties``: also run the property suite on the engines under this Hypothesis profile
    (:func:`reports.property_suite.run_suite`; always re-run, also on ``resume``).
    ``workers`` / ``scheduler``: check the robots on a local Dask cluster of that many
    processes, or on the cluster at that address (:mod:`reports.distributed`); the results
    are the same as in this process.
    """
    from reports.allocator import keep_freed_memory
    from reports.distributed import check_cluster_options

    check_cluster_options(workers, scheduler)
    from reports.budget import check_disk

    check_disk(out, len(settings.robots), settings.n_samples, settings.quantities,
               len(settings.engines) * len(settings.builds), settings.format)
    keep_freed_memory()  # the batched reference's temporaries are reused, not page-faulted (docs/performance.md)
    with _cluster(workers, scheduler) as client:  # connected (or refused) before anything is written
        keep = prepare_out(out, settings, resume)
        t0 = time.perf_counter()
        fresh = _check_robots(out, settings, keep, t0, client)
    props = None
    if properties:
        from reports.property_suite import run_suite

        props = run_suite(settings.engines, out, properties)
    return assemble(out, settings, duration=time.perf_counter() - t0, html=html, properties=props, parts=fresh)


@contextmanager
def _cluster(workers: int | None, scheduler: str | None) -> Iterator[Any]:
    """The Dask client of ``--workers`` / ``--scheduler`` (None without either)."""
    if workers is None and scheduler is None:
        yield None
        return
    from reports.distributed import cluster_client

    with cluster_client(workers, scheduler) as client:
        yield client


def _check_robots(out: Path, settings: RunSettings, keep: bool, t0: float, client: Any = None) -> dict[str, Done]:
    """Check the robots, each chunk of each written as its part when it is done; with ``keep`` (a
    resumed run), a part that is there and intact (:func:`reports.parts.kept_part`) is kept, a
    damaged one recomputed. With a Dask ``client`` the parts to compute are tasks on its cluster
    (:mod:`reports.distributed`), else they are computed here one at a time. Returns what is kept
    in memory of every part (:class:`Done`), so that none is read twice."""
    tasks = part_tasks(settings)
    chunks = n_chunks(settings.n_samples)
    total = len(tasks)
    unit = "robots" if chunks == 1 else "parts"
    parts: dict[str, Done] = {}
    stamp = settings.stamp()
    todo = []
    for name, _i, c, spec, label in tasks:
        if keep:
            part, problem = kept_part(out, name, stamp, label, settings.format)
            if part is not None:
                parts[name] = done_part(part, c, chunks)
                continue
            if problem:
                print(f"robocheck: note: {problem}: recomputed", file=sys.stderr)
        todo.append((name, (spec, settings, label, c)))
    if len(parts):
        _progress(len(parts), total, "kept", t0, unit)
    chunk_of = {name: c for name, _i, c, _s, _l in tasks}

    def done(name: str, result: tuple[pd.DataFrame, dict[str, Any]]) -> None:
        part = write_part(out, name, result[0], result[1], stamp, settings.format)
        parts[name] = done_part(part, chunk_of[name], chunks)
        _progress(len(parts), total, str(result[1].get("robot", "")), t0, unit)

    if client is not None:
        from reports.distributed import check_parts_on

        labels = {name: args[2] for name, args in todo}
        check_parts_on(client, todo, check_robot_part, done,
                       lambda name, why: error_part(labels[name], settings, why))
    else:
        for name, args in todo:
            _progress(len(parts), total, args[2], t0, unit)
            done(name, check_robot_part(*args))
    _progress(total, total, "done", t0, unit)
    return parts


def check_robot_part(spec: str, settings: RunSettings, label: str,
                     chunk: int = 0) -> tuple[pd.DataFrame, dict[str, Any]]:
    """:func:`check_one_robot` on chunk ``chunk``; a robot failing to load gives one error row
    instead (in the first chunk's part only: the other chunks' parts hold the error in their
    notes), a chunk crashing gives one error row in its part (the task of a run, in this process
    or on a Dask worker)."""
    try:
        robot = resolve_run_robot(spec, settings.ee_link)
    except Exception as e:  # the run goes on
        msg = f"{type(e).__name__}: {e}".splitlines()[0]
        rows, notes = error_part(label, settings, msg)
        return (rows if chunk == 0 else rows.iloc[:0]), notes
    try:
        return _check_chunk(robot, settings, label, chunk)
    except Exception as e:  # the run goes on
        return error_part(label, settings, f"{type(e).__name__}: {e}".splitlines()[0])


def error_part(label: str, settings: RunSettings, msg: str) -> tuple[pd.DataFrame, dict[str, Any]]:
    """The part of a robot that could not be checked: one error row saying why."""
    rows = pd.DataFrame([{"robot": label, "engine": "(robot)", "build": "", "quantity": "build",
                          "sample": -1, "abs_err": np.nan, "rel_err": np.nan, "tol": np.nan,
                          "verdict": tp.ERROR, "seed": settings.seed, "message": msg}], columns=COLUMNS)
    return rows, {"robot": label, "error": msg, "localisation": {}}


def assemble(out: Path, settings: RunSettings, *, duration: float, html: bool = True,
             properties: dict[str, Any] | None = None,
             parts: dict[str, Done] | None = None) -> dict[str, Any]:
    """Write results.csv (with ``--format csv``), summary.json, junit.xml (and index.html) from
    the finished parts.

    ``properties``: the property suite's results (:func:`reports.property_suite.run_suite`), kept
    in the summary under ``properties`` and shown in the report. ``parts``: what this process
    kept of the parts (:class:`Done`), so they are not parsed back; a part not in it is read from
    its files. The summary is merged from the parts' digests (:func:`reports.summary.merge_digests`),
    so the rows of a run of many chunks are never all in memory.
    """
    tasks = part_tasks(settings)
    chunks = n_chunks(settings.n_samples)
    parts = dict(parts or {})
    for name, _i, c, _spec, _label in tasks:
        if name not in parts:
            parts[name] = done_part(read_back(out, name, settings.format), c, chunks)
    names = [t[0] for t in tasks]
    notes = [merge_chunk_notes([parts[n].notes for n in names[i * chunks:(i + 1) * chunks]])
             for i in range(len(settings.robots))]
    df = concat_rows([parts[n].rows for n in names])
    summary = build_summary(settings.to_json(), merge_digests([parts[n].digest for n in names]), notes,
                            duration=duration, properties=properties)
    if chunks > 1:
        summary["shown_rows"] = {"first_chunk": chunk_range(settings.n_samples, 0)[1],
                                 "per_later_chunk": SHOWN_PER_CHUNK, "rows": len(df)}
    if settings.format == "csv":
        atomic_write(out / "results.csv", lambda p: concatenate_parts(out, names, p))
    elif (out / "results.csv").is_file():  # an earlier CSV run's, not this run's rows
        (out / "results.csv").unlink()
    atomic_write(out / "summary.json", lambda p: p.write_text(finite_json_text(summary)))
    from reports.junit import junit_xml

    atomic_write(out / "junit.xml", lambda p: p.write_text(junit_xml(summary), encoding="utf-8"))
    if html:
        from reports.html import render_report

        render_report(out, df, summary)
    return summary
