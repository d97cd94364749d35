"""Single-precision engines: errors that are rounding, not a wrong parameter.

An engine computing (or returning) float32 has relative errors ~eps32 = 1.2e-7 on every
quantity; above the default tolerance (1e-8), so it is a discrepancy, but no link frame,
mass or axis explains it, and reading it as one (a 1e-7 rad "axis error") misleads. The
signature is exact: every number the engine returns is a float32 value (x == float32(x)),
which a double-precision computation essentially never gives on a non-trivial output.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from adapters.protocol import QUANTITY_METHODS
from refmodel.state import State
from reports.localise.common import finding

EPS32 = float(np.finfo(np.float32).eps)


def _is_float32(x: np.ndarray) -> bool:
    x = np.asarray(x, dtype=float)
    return bool(np.isfinite(x).all() and np.array_equal(x.astype(np.float32).astype(float), x))


def _trivial(x: np.ndarray) -> bool:
    """An output made of small integers (zeros, ones) is float32 in any precision."""
    x = np.asarray(x, dtype=float)
    return bool(np.array_equal(x, np.round(x)))


def precision_finding(ref_engine: Any, engine: Any, states: State, k: int, bad: set[str],
                      worst_rel: float) -> list[dict[str, Any]]:
    """A finding when every disagreeing quantity of ``engine`` at sample ``k`` is float32 while
    the reference's is not (module docstring); [] otherwise."""
    names = sorted({"fk" if q.startswith("fk") else q for q in bad} & set(QUANTITY_METHODS))
    checked = []
    for quantity in names:
        method, needs = QUANTITY_METHODS[quantity]
        args = [getattr(states, f)[k] for f in needs]
        try:
            value = np.asarray(getattr(engine, method)(*args), dtype=float)
            reference = np.asarray(getattr(ref_engine, method)(*args), dtype=float)
        except Exception:  # an engine failing here is reported by the cross-check rows
            return []
        if _trivial(reference):
            continue
        if not _is_float32(value) or _is_float32(reference):
            return []
        checked.append(quantity)
    if not checked:
        return []
    return [finding(sorted(bad)[0], "single precision (float32) arithmetic",
                    f"every value the engine returns for {', '.join(checked)} is exactly a float32 number (the "
                    f"reference's are not): the errors (worst {worst_rel:.2g} relative) are single-precision "
                    f"rounding, eps32 = {EPS32:.2g}, not a wrong parameter", None, "precision")]
