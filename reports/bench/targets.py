"""The performance targets (docs/performance.md) and whether the bench's figures meet them.

Batched refmodel against the bare Pinocchio call per configuration on the Panda: M at most
2x, C at most 3x, fk + J at most 2x; the end-to-end run at most 1.5x its bare engine calls;
the cost of the fast M growing no faster than n^2.5 over n = 8..32; the peak memory of the
batched reference below 2 GiB.
"""

from __future__ import annotations

from typing import Any

GiB = 1024**3


def targets(panda: dict[str, dict[str, float]], exps: dict[str, dict[str, float]], run: dict[str, float],
            mem: dict[str, Any]) -> list[tuple[str, str, bool | None]]:
    """(target, measured, passed) of each performance target; passed is None when not measured."""
    f, p = panda["ref fast"], panda.get("pin call")
    out: list[tuple[str, str, bool | None]] = []
    if p:
        for label, num, den, limit in (("M: batched refmodel / pin crba per call", f["M"], p["M"], 2.0),
                                       ("C: batched refmodel / pin computeCoriolisMatrix", f["C"], p["C"], 3.0),
                                       ("fk + J: batched refmodel / pin fk + frame Jacobian", f["fk"] + f["J"],
                                        p["fk"] + p["J"], 2.0)):
            out.append((f"{label} <= {limit:g}x", f"{num:.2f} / {den:.2f} us = {num / den:.2f}x", num / den <= limit))
    out.append(("run overhead: run / bare engine calls <= 1.5x", f"{run['overhead']:.2f}x "
                f"(without HTML {run['overhead_no_html']:.2f}x)", run["overhead"] <= 1.5))
    e = exps.get("ref fast", {}).get("M")
    out.append(("cost of M grows no faster than n^2.5 (n = 8..32)", f"n^{e:.2f}" if e is not None else "-",
                e <= 2.5 if e is not None else None))
    peak = mem.get("reference_peak_MiB")
    out.append((f"peak memory, batched reference, N = {mem['n']:,} < 2 GiB",
                f"{peak:.0f} MiB" if peak is not None else "failed", peak * 2**20 < 2 * GiB if peak else None))
    return out
