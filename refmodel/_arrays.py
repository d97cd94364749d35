"""Argument checking for the public, batched entry points of refmodel.

Every numeric function accepts arrays with arbitrary leading batch axes: a
configuration ``q`` of shape ``(..., n)`` gives results of shape ``(..., *out)``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from refmodel.errors import ShapeError


def as_batch(name: str, value: ArrayLike, tail: tuple[int, ...], *, complex_ok: bool = False) -> NDArray:
    """Return ``value`` as an array whose trailing axes are ``tail``.

    Raises :class:`ShapeError` naming ``name``, the expected trailing shape and the shape
    received. Complex input is kept (for complex-step differentiation) when
    ``complex_ok``; otherwise the result is float64.
    """
    arr = np.asarray(value)
    if arr.dtype.kind == "c" and complex_ok:
        arr = arr.astype(np.complex128, copy=False)
    else:
        try:
            arr = arr.astype(np.float64, copy=False)
        except (TypeError, ValueError) as e:
            raise ShapeError(f"{name}: expected numbers, got {value!r}") from e
    k = len(tail)
    if arr.ndim < k or tuple(arr.shape[arr.ndim - k :]) != tail:
        want = "(..., " + ", ".join(map(str, tail)) + ")" if tail else "(...)"
        raise ShapeError(f"{name}: expected shape {want}, got {arr.shape}")
    return arr
