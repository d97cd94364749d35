"""The Christoffel C(q, qd) from an engine's bias forces, for engines without (a usable) C.

The bias h(q, qd) = C(q, qd) qd + g(q) is quadratic in qd: with the Christoffel symbols of
the first kind c_ijk (symmetric in j, k; :mod:`refmodel.coriolis`), C qd = Gamma(qd, qd) for
the symmetric bilinear map Gamma(a, b)_i = sum_jk c_ijk a_j b_k, and the Christoffel C,
c_ij = sum_k c_ijk qd_k, has columns C e_j = Gamma(e_j, qd). So polarisation gives each
column exactly (up to rounding), for any step s > 0:

    C[:, j] = (h(q, qd + s e_j) - h(q, qd - s e_j)) / (4 s)

g(q) cancels in the difference; an engine that can switch gravity off does so, so that
the rounding of g does not enter C.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray


def christoffel_from_bias(h: Callable[[NDArray, NDArray], object], qd: NDArray, step: float = 1.0,
                          out: NDArray | None = None) -> NDArray:
    """C(q, qd) (n, n) by polarisation of the bias (see the module docstring).

    ``h(v, out)`` writes h(q, v) (n,) into ``out``, at the caller's configuration q (the
    engine's position stages already run). For each column j it is evaluated at
    v = qd + s e_j, then at v - 2 s e_j, with s = ``step``. ``out`` (n, n) receives C when given.
    """
    n = len(qd)
    C = np.empty((n, n)) if out is None else out
    hp, hm = np.empty(n), np.empty(n)
    for j in range(n):
        v = qd.copy()
        v[j] += step
        h(v, hp)
        v[j] -= 2.0 * step
        h(v, hm)
        C[:, j] = (hp - hm) / (4.0 * step)
    return C
