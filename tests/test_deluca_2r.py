"""De Luca's 2R arm in the vertical plane: the numeric reference against the seed's closed forms.

Seed (000_1052e02dbc0c7aa6.txt): with a1 = I_c1zz + m1 d1^2 + I_c2zz + m2 d2^2 + m2 l1^2,
a2 = m2 l1 d2, a3 = I_c2zz + m2 d2^2, a4 = g0 (m1 d1 + m2 l1), a5 = g0 m2 d2:
M = [[a1 + 2 a2 c2, a3 + a2 c2], [a3 + a2 c2, a3]], c = [-a2 s2 (qd2^2 + 2 qd1 qd2), a2 s2 qd1^2],
g = [a4 c1 + a5 c12, a5 c12].
"""

from __future__ import annotations

import numpy as np

from cases.catalog import resolve_robot
from refmodel.coriolis import coriolis_matrix
from refmodel.lagrange import gravity, inertia_matrix

# the physical parameters stated in cases/robots/deluca_2r.toml's header
l1, l2, d1, d2, m1, m2, r, g0 = 1.0, 0.8, 0.5, 0.4, 10.0, 6.0, 0.05, 9.81
I1 = m1 * (3 * r**2 + l1**2) / 12
I2 = m2 * (3 * r**2 + l2**2) / 12
a1 = I1 + m1 * d1**2 + I2 + m2 * d2**2 + m2 * l1**2
a2, a3 = m2 * l1 * d2, I2 + m2 * d2**2
a4, a5 = g0 * (m1 * d1 + m2 * l1), g0 * m2 * d2


def test_numeric_model_equals_the_seed_closed_forms_at_100_states():
    robot = resolve_robot("deluca_2r")
    rng = np.random.default_rng(2024)
    q, qd = rng.uniform(-np.pi, np.pi, (100, 2)), rng.normal(size=(100, 2))
    c1, c2, s2, c12 = np.cos(q[:, 0]), np.cos(q[:, 1]), np.sin(q[:, 1]), np.cos(q.sum(1))
    M = np.stack([np.stack([a1 + 2 * a2 * c2, a3 + a2 * c2], -1), np.stack([a3 + a2 * c2, a3 + 0 * c2], -1)], -2)
    c = np.stack([-a2 * s2 * (qd[:, 1] ** 2 + 2 * qd[:, 0] * qd[:, 1]), a2 * s2 * qd[:, 0] ** 2], -1)
    g = np.stack([a4 * c1 + a5 * c12, a5 * c12], -1)
    np.testing.assert_allclose(inertia_matrix(robot, q), M, rtol=0, atol=1e-13)
    np.testing.assert_allclose(np.einsum("kij,kj->ki", coriolis_matrix(robot, q, qd), qd), c, rtol=0, atol=1e-12)
    np.testing.assert_allclose(gravity(robot, q), g, rtol=0, atol=1e-12)
