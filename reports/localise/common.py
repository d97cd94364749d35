"""What every localisation step shares: the finding record, thresholds, fits and angles."""

from __future__ import annotations

from typing import Any, cast

import numpy as np

#: Disagreeing samples a localisation looks at.
MAX_SAMPLES = 5
#: Relative threshold of the per-link comparisons (link frames, per-body inertial data). Engines in
#: double precision agree with the reference to ~1e-13 there, so a parameter error down to ~1e-8
#: of its own size is named (docs/tolerances.md, "Sensitivity").
LOC_TOL = 1e-9
#: Relative residual under which a hypothesis (a factor, a fit, a reordering) counts as explaining.
FIT_TOL = 1e-6


def finding(quantity: str, cause: str, detail: str, link: int | None = None, parameter: str = "") -> dict[str, Any]:
    """One finding: the quantity, its cause, the 1-based link (or None), the parameter, a detail."""
    return {"quantity": quantity, "cause": cause, "link": link, "parameter": parameter, "detail": detail}


def rot_angle(Ra: np.ndarray, Rb: np.ndarray) -> float:
    """Angle of Ra^T Rb, accurate at every size: atan2(|skew part| / sqrt 2, (tr - 1) / 2).

    arccos((tr - 1) / 2) alone loses half the digits near 0 (a 1e-8 rad rotation reads as 1e-8
    only to within ~1e-8), which made float32 rounding look like a joint axis error."""
    Rr = Ra.T @ Rb
    s = np.linalg.norm(Rr - Rr.T) / (2 * np.sqrt(2))
    c = (np.trace(Rr) - 1) / 2
    return float(np.arctan2(s, c))


def factor(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """Best alpha with a ~= alpha b, and the relative residual |a - alpha b| / |a|."""
    a, b = np.ravel(a), np.ravel(b)
    bb = float(b @ b)
    if bb == 0:
        return np.nan, np.inf
    alpha = float(a @ b) / bb
    return alpha, float(np.linalg.norm(a - alpha * b) / max(cast(float, np.linalg.norm(a)), 1e-300))


def close(a: np.ndarray, b: np.ndarray, rel: float = FIT_TOL) -> bool:
    """a == b to ``rel`` of the larger magnitude."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    scale = max(float(np.abs(a).max(initial=0)), float(np.abs(b).max(initial=0)), 1e-300)
    return bool(np.abs(a - b).max(initial=0) <= rel * scale)
