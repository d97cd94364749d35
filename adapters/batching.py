"""Batches for engine adapters: what the batched modes of the Pinocchio and MuJoCo adapters share.

An engine built with ``batched=True`` accepts arrays (..., k) in every protocol method; one
configuration (k,) still takes the per-call path. :class:`Batchable` is the dispatch both
engines inherit: a batch goes to :func:`call`, which broadcasts and flattens the leading
axes, checks the rows (:func:`rows`), runs the engine's implementation on (N, k) arrays
(one configuration per row) and gives the result the leading axes back. A :class:`Rowwise`
runs a per-sample kernel over the rows into one preallocated result, so that a method
written once serves one configuration and a batch alike.
"""

from __future__ import annotations

from collections.abc import Callable
from contextlib import AbstractContextManager, nullcontext
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from adapters.protocol import QUANTITY_METHODS
from refmodel._arrays import as_batch
from refmodel.errors import ShapeError
from refmodel.robot import Robot

#: Protocol method -> the names of its array arguments, in order (q, qd, qdd, tau, wrench).
ARGUMENTS: dict[str, tuple[str, ...]] = dict(QUANTITY_METHODS.values())
#: Size of an array argument when it is not the number of joints n.
SIZES = {"wrench": 6}


def rows(name: str, x: NDArray, size: int) -> NDArray:
    """``x`` as a C-contiguous batch (N, size) of argument ``name``; ShapeError naming it otherwise."""
    arr = as_batch(name, x, (size,))
    if arr.ndim != 2:
        raise ShapeError(f"{name}: expected a batch of shape (N, {size}), got {arr.shape}")
    return np.ascontiguousarray(arr)


class Rowwise:
    """A per-sample kernel as the (N, k) implementation of a method, and as its per-call route.

    ``kernel(*row_k, out_k)`` writes the result for one sample into ``out_k``, a view of
    shape ``shape`` ((1,) for a scalar result, ``shape == ()``) of one preallocated array.
    ``guard`` (optional) is a context-manager factory entered once around the rows, e.g.
    to translate the engine's exceptions.
    """

    __slots__ = ("guard", "kernel", "shape")

    def __init__(self, kernel: Callable[..., object], shape: tuple[int, ...],
                 guard: Callable[[], AbstractContextManager[object]] = nullcontext) -> None:
        self.kernel, self.shape, self.guard = kernel, shape, guard

    def __call__(self, *arrays: NDArray) -> NDArray:
        """Rows (N, k) -> results (N, *shape)."""
        out = np.empty((len(arrays[0]), *(self.shape or (1,))))
        kernel = self.kernel
        with self.guard():
            for args in zip(*arrays, out):
                kernel(*args)
        return out if self.shape else out[:, 0]

    def one(self, *args: NDArray) -> NDArray | float:
        """One sample (k,) -> its result, an array of ``shape`` or a float."""
        out = np.empty(self.shape or (1,))
        with self.guard():
            self.kernel(*args, out)
        return out if self.shape else float(out[0])


def call(method: str, impl: Callable[..., NDArray], *arrays: ArrayLike) -> NDArray:
    """``impl`` on a batch: arrays (..., k) with broadcast leading axes -> (..., out).

    ``impl`` takes the (N, k) arrays (leading axes broadcast and flattened) and returns (N, ...).
    """
    given = [np.asarray(a, dtype=float) for a in arrays]
    try:
        lead = np.broadcast_shapes(*(a.shape[:-1] for a in given))
    except ValueError as e:
        raise ShapeError(f"batch sizes differ: {[a.shape for a in given]} ({method})") from e
    flat = [np.broadcast_to(a, lead + a.shape[-1:]).reshape(-1, a.shape[-1]) for a in given]
    out = impl(*flat)
    return out.reshape(lead + out.shape[1:])


class Batchable:
    """Dispatch of an engine adapter with a batched mode (``batched=True``).

    A protocol method is written as ``self._evaluate(method, impl, *arrays)`` with ``impl``
    taking checked (N, k) arrays; one configuration takes the per-call route ``one`` (default:
    ``impl.one`` of a :class:`Rowwise`, else ``impl`` on a batch of one, a scalar result
    returned as a float).
    Subclasses set ``robot`` and ``batched`` and define :meth:`_one`; they may override
    :meth:`_available`.
    """

    robot: Robot
    #: True on an engine built with ``batched=True``: every method then accepts a batch.
    batched = False
    #: The constructor takes ``batched`` (see :func:`adapters.registry.make_engine`).
    batch_option = True

    def _one(self, name: str, x: ArrayLike, size: int) -> NDArray:
        """Argument ``name`` as one configuration (size,), with the engine's ShapeError otherwise."""
        raise NotImplementedError

    def _available(self, method: str) -> None:
        """Raise NotImplementedError when the engine cannot evaluate ``method`` for its robot."""

    def _evaluate(self, method: str, impl: Callable[..., NDArray], *arrays: ArrayLike,
                  one: Callable[..., Any] | None = None) -> Any:
        """``method`` on one configuration (k,) or, in batched mode, on a batch (..., k)."""
        names, n = ARGUMENTS[method], self.robot.n
        if self.batched and any(np.ndim(a) > 1 for a in arrays):

            def checked(*flat: NDArray) -> NDArray:
                self._available(method)
                return impl(*(rows(name, a, SIZES.get(name, n)) for name, a in zip(names, flat)))

            return call(method, checked, *arrays)
        self._available(method)
        args = [self._one(name, a, SIZES.get(name, n)) for name, a in zip(names, arrays)]
        one = one or getattr(impl, "one", None)
        if one is not None:
            return one(*args)
        out = impl(*(a[None] for a in args))[0]
        return float(out) if out.ndim == 0 else out
