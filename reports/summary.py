"""The summary of a run: the matrix robot x engine x quantity and the content of summary.json.

A cell of the matrix gathers the rows of one (robot, engine, build mode, quantity): the most severe
verdict among them (:data:`reports.tolerances.VERDICT_ORDER`), the worst relative error
and its sample, the numbers of samples, discrepancies and errors, and the first message.
The summary adds the settings, the package versions, what each engine declares about
itself (:func:`engine_traits`: the quantities its adapter derives, its rotor models, its
class), the totals, the robots' notes and the tolerance policy; :func:`print_summary`
gives its one-line-per-robot-and-engine form.
"""

from __future__ import annotations

import functools
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from adapters.protocol import QUANTITY_METHODS
from adapters.registry import REFERENCE, engine_factory
from reports import tolerances as tp
from reports.crosscheck import row_quantities
from reports.rows import engine_label, group_ids

#: The distributions whose versions a summary records (PyPI names): the harness, its numerics, and the
#: engines' packages, built in or to come ("not installed" when absent).
VERSIONED = ("robocheck", "numpy", "pin", "mujoco", "pandas", "pybullet", "drake", "idyntree", "dartpy",
             "roboticstoolbox-python")
#: What a derived quantity is, in the report's tooltips, the JUnit output and the terminal.
DERIVED = "derived by the adapter from the engine's other outputs"


def matrix(df: pd.DataFrame) -> list[dict[str, Any]]:
    """One cell per (robot, engine, build mode, quantity): worst relative error, verdict, counts."""
    if not len(df):
        return []
    # Column-wise over integer group ids (per-group pandas operations on string columns cost
    # ~0.5 s per 100k rows): groups in order of first appearance, as groupby(sort=False).
    gid = group_ids(df, ("robot", "engine", "build", "quantity"))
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
    robots, engines, builds, quantities = (df[c].iloc[first].tolist() for c in ("robot", "engine", "build", "quantity"))
    verdict_of_first = df.verdict.iloc[first].tolist()
    cells = []
    for g in range(G):
        w = worst[g]
        cells.append({
            "robot": robots[g], "engine": engines[g], "build": builds[g], "quantity": quantities[g],
            "verdict": tp.VERDICT_ORDER[best[g]] if best[g] < len(tp.VERDICT_ORDER) else verdict_of_first[g],
            "worst_rel_err": float(rel[w]) if has_rel[g] else None,
            "worst_sample": int(sample[w]) if has_rel[g] else None,
            "samples": int(counts["samples"][g]),
            "discrepancies": int(counts["discrepancies"][g]),
            "errors": int(counts["errors"][g]),
            "message": messages[codes[msg_row[g]]] if msg_row[g] < len(df) else "",
        })
    return cells


def digest(df: pd.DataFrame) -> dict[str, Any]:
    """What the summary needs of some rows: their cells (:func:`matrix`) and row counts. The
    digest of a part is all a run keeps of it in memory when its rows are too many to hold
    (:func:`merge_digests` gives the digest of all the parts' rows together)."""
    return {"cells": matrix(df), "rows": len(df), "discrepancies": int((df.verdict == tp.DISCREPANCY).sum()),
            "errors": int((df.verdict == tp.ERROR).sum())}


def merge_digests(digests: list[dict[str, Any]]) -> dict[str, Any]:
    """The digest of the concatenated rows of ``digests`` (in order), exactly what :func:`digest`
    of those rows gives: cells of the same (robot, engine, build, quantity) merged (the most
    severe verdict; the worst relative error and its sample, the earlier on a tie; the counts
    summed; the first message), cells in order of first appearance."""
    if len(digests) == 1:
        return digests[0]
    cells: dict[tuple[str, str, str, str], dict[str, Any]] = {}
    rank = {v: i for i, v in enumerate(tp.VERDICT_ORDER)}
    for d in digests:
        for c in d["cells"]:
            key = (c["robot"], c["engine"], c["build"], c["quantity"])
            m = cells.get(key)
            if m is None:
                cells[key] = dict(c)
                continue
            if rank.get(c["verdict"], len(rank)) < rank.get(m["verdict"], len(rank)):
                m["verdict"] = c["verdict"]
            worse = c["worst_rel_err"] is not None and (m["worst_rel_err"] is None
                                                         or c["worst_rel_err"] > m["worst_rel_err"])
            if worse:
                m["worst_rel_err"], m["worst_sample"] = c["worst_rel_err"], c["worst_sample"]
            for k in ("samples", "discrepancies", "errors"):
                m[k] += c[k]
            if not m["message"]:
                m["message"] = c["message"]
    totals = {k: sum(d[k] for d in digests) for k in ("rows", "discrepancies", "errors")}
    return {"cells": list(cells.values()), **totals}


def build_summary(settings: dict[str, Any], rows: pd.DataFrame | dict[str, Any], notes: list[dict[str, Any]], *,
                  duration: float, properties: dict[str, Any] | None = None) -> dict[str, Any]:
    """The content of summary.json for the rows (or their :func:`digest`) and robot ``notes`` of a
    run with these ``settings`` (``RunSettings.to_json()``), which took ``duration`` s;
    ``properties``: the property suite's results, kept under ``properties`` when given."""
    d = digest(rows) if isinstance(rows, pd.DataFrame) else rows
    summary = {
        "settings": settings,
        "versions": dict(engine_versions()),
        "engines": {spec: engine_traits(spec) for spec in settings["engines"]},
        "duration_s": round(duration, 3),
        "robots": len(settings["robots"]),
        "rows": d["rows"],
        "discrepancies": d["discrepancies"],
        "errors": d["errors"],
        "cells": d["cells"],
        "robot_notes": notes,
        "policy": {"tol": settings["tol"], "floor": tp.FLOOR,
                   "qdd": "tol x cond(B) (solved quantity)", "scale": "max |X_ref| over the sweep, floored"},
    }
    if properties is not None:
        summary["properties"] = properties
    return summary


@functools.cache
def engine_versions() -> dict[str, str]:
    """Versions of Python and the packages behind the results (read once per process)."""
    import importlib.metadata as md

    out = {"python": sys.version.split()[0]}
    for dist in VERSIONED:
        try:
            out[dist] = md.version(dist)
        except md.PackageNotFoundError:
            out[dist] = "not installed"
    return out


def _names(declared: object) -> list[str]:
    """A declared name or collection of names as a list (anything else: none)."""
    if isinstance(declared, str):
        return [declared]
    try:
        return [str(x) for x in declared]  # type: ignore[attr-defined]
    except TypeError:
        return []


def engine_traits(spec: str) -> dict[str, Any]:
    """What the engine ``spec`` (a name or "module:attribute") declares on its class or factory.

    ``derived``: the rows' quantities (display order of the protocol) whose method the engine
    lists in ``derived``, computed by the adapter from the engine's other outputs rather than
    by an engine call of their own (fk stands for fk_pos and fk_rot); ``rotor_models``: the
    declared ones, or ["armature"] for an engine declaring none (as
    :func:`adapters.registry.make_engine` takes it); ``class``: the dotted name of the class or
    factory. A factory without these attributes derives nothing; one that cannot be imported
    any more has ``class`` None and an ``error``.
    """
    try:
        factory = engine_factory(spec)
    except Exception as e:  # a summary is written for whatever ran
        return {"derived": [], "rotor_models": [], "class": None, "error": f"{type(e).__name__}: {e}"}
    derived = set(_names(getattr(factory, "derived", ())))
    declared = getattr(factory, "rotor_models", None)
    name = getattr(factory, "__qualname__", None) or type(factory).__qualname__
    return {"derived": [s for q, (method, _) in QUANTITY_METHODS.items() if method in derived
                        for s in row_quantities(q)],
            "rotor_models": _names(declared) if declared is not None else ["armature"],
            "class": f"{getattr(factory, '__module__', None) or type(factory).__module__}.{name}"}


def print_summary(summary: dict[str, Any], out: Path) -> None:
    """A compact terminal summary: one line per robot x engine, worst error and verdict; the
    quantities the adapters derive; the totals."""
    cells = [c for c in summary["cells"] if c["engine"] != REFERENCE]
    by: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for c in cells:
        by.setdefault((c["robot"], engine_label(c["engine"], c.get("build", "built"))), []).append(c)
    w = max((len(r) for r, _ in by), default=5)
    we = max((len(e) for _, e in by), default=6)
    for (robot, engine), cs in by.items():
        bad = [c["quantity"] for c in cs if c["verdict"] in (tp.DISCREPANCY, tp.ERROR)]
        worst = max((c["worst_rel_err"] for c in cs if c["worst_rel_err"] is not None
                     and c["verdict"] != tp.MODELLING), default=None)
        na = sum(c["verdict"] == tp.NOT_AVAILABLE for c in cs)
        mark = "ok " if not bad else "BAD"
        worst_s = f"{worst:.1e}" if worst is not None else "   -   "
        tail = "  ".join(t for t in ("discrepant: " + ", ".join(bad) if bad else "",
                                     f"not available: {na}" if na else "") if t)
        print(f"{mark} {robot:<{w}}  {engine:<{we}}  worst rel err {worst_s}  {tail}".rstrip())
    derived = [f"{e} ({', '.join(t['derived'])})" for e, t in summary.get("engines", {}).items() if t.get("derived")]
    if derived:
        print(f"{DERIVED}: {'; '.join(derived)}")
    s = summary["settings"]
    verdict = "all agree" if not summary["discrepancies"] and not summary["errors"] else \
        f"{summary['discrepancies']} discrepant samples, {summary['errors']} errors"
    builds = s.get("builds", ["built"])
    modes = f" ({' and '.join(builds)})" if len(builds) > 1 or builds != ["built"] else ""
    print(f"robocheck run: {summary['robots']} robots x {len(s['engines'])} engines{modes} x {len(s['quantities'])} "
          f"quantities x {s['n_samples']} states (seed {s['seed']}): {verdict}; {summary['duration_s']:.1f} s; "
          f"report: {out / 'index.html'}")
