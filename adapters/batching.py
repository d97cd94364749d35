"""Batches for engine adapters: one helper shared by the batched Pinocchio and MuJoCo paths.

An engine built with ``batched=True`` accepts arrays (..., k) in every protocol method; the
method hands them to :func:`call`, which flattens the leading axes, runs the engine's
batched implementation (or the per-call method row by row where there is none) and gives
the result the leading axes back.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np
from numpy.typing import NDArray

from refmodel.errors import ShapeError


def call(engine: object, method: str, table: Mapping[str, Callable[..., NDArray]], *arrays: NDArray) -> NDArray:
    """``method`` of ``engine`` on a batch: arrays (..., k) with broadcast leading axes -> (..., out).

    ``table`` maps protocol methods to batched implementations taking (engine, (N, k) arrays);
    a method not in it is the per-call method of the engine's class applied to each row.
    """
    arrays = tuple(np.asarray(a, dtype=float) for a in arrays)
    try:
        lead = np.broadcast_shapes(*(a.shape[:-1] for a in arrays))
    except ValueError as e:
        raise ShapeError(f"batch sizes differ: {[a.shape for a in arrays]} ({method})") from e
    flat = [np.broadcast_to(a, lead + a.shape[-1:]).reshape(-1, a.shape[-1]) for a in arrays]
    fn = table.get(method)
    if fn is not None:
        out = fn(engine, *flat)
    else:
        per = getattr(type(engine), method)
        out = np.asarray([per(engine, *(a[k] for a in flat)) for k in range(flat[0].shape[0])], dtype=float)
    return out.reshape(lead + out.shape[1:])
