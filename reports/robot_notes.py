"""The notes of one robot from those of its chunks (:mod:`reports.chunks`).

Every chunk of a robot's states is checked on its own and writes its notes (engine build
messages, importer notes, localisation findings, cond(B)) in its part. The robot's notes are
the first chunk's, with

- ``localisation``: per engine, the findings of the lowest chunk that has any (the chunks
  are checked alike; the first one that disagrees explains the engine);
- ``cond_M_max``: the largest over the chunks;
- ``error``: the first chunk's error, or else the first error of a later chunk, naming it.

A robot of one chunk keeps its notes as they are.
"""

from __future__ import annotations

from typing import Any

from reports.chunks import STATE_CHUNK


def merge_chunk_notes(notes: list[dict[str, Any]]) -> dict[str, Any]:
    """The robot's notes from its chunks' ``notes`` (in chunk order; see the module docstring)."""
    if len(notes) == 1:
        return notes[0]
    merged = dict(notes[0])
    localisation: dict[str, Any] = {}
    for note in notes:
        for engine, findings in (note.get("localisation") or {}).items():
            if findings and not localisation.get(engine):
                localisation[engine] = findings
            localisation.setdefault(engine, findings)
    merged["localisation"] = localisation
    conds = [n["cond_M_max"] for n in notes if n.get("cond_M_max") is not None]
    if "cond_M_max" in merged or conds:
        merged["cond_M_max"] = max(conds) if conds else None
    if not merged.get("error"):
        first = next(((c, n["error"]) for c, n in enumerate(notes) if n.get("error")), None)
        if first is not None:
            c, msg = first
            merged["error"] = f"chunk {c} (samples {c * STATE_CHUNK}-{(c + 1) * STATE_CHUNK - 1}): {msg}"
    return merged
