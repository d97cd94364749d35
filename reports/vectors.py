"""Parsing command-line vectors ("0.1,-0.4,0") with errors that name the option."""

from __future__ import annotations

import math

import numpy as np

from refmodel.errors import RobocheckError


class UsageError(RobocheckError, ValueError):
    """Bad command-line input (exit code 2)."""


def parse_vector(option: str, text: str, length: int) -> np.ndarray:
    """Parse ``length`` comma-separated finite numbers given to ``option``."""
    parts = [p.strip() for p in text.split(",")] if text.strip() else []
    if len(parts) != length:
        raise UsageError(f"{option}: expected {length} comma-separated numbers, got {len(parts)} ({text!r})")
    out = []
    for i, p in enumerate(parts):
        try:
            v = float(p)
        except ValueError:
            raise UsageError(f"{option}[{i}]: not a number: {p!r}") from None
        if not math.isfinite(v):
            raise UsageError(f"{option}[{i}]: non-finite value {p!r}")
        out.append(v)
    return np.array(out)


def glue_negative_values(argv: list[str], options: set[str]) -> list[str]:
    """Turn ``--q -0.1,0.2`` into ``--q=-0.1,0.2`` so argparse does not read a flag."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        a = argv[i]
        if a in options and i + 1 < len(argv) and argv[i + 1].startswith("-") and not argv[i + 1].startswith("--"):
            out.append(f"{a}={argv[i + 1]}")
            i += 2
        else:
            out.append(a)
            i += 1
    return out
