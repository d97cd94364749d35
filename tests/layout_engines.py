"""Test-only engines under other names, given to ``robocheck run`` as ``layout_engines:<Class>``.

They are the reference or Pinocchio behind another name, for tests about how the report,
the summary and the terminal output grow with the number of engines (seven columns of
engines with long names); they are not further engines and their numbers are the wrapped
engine's own. Two of them change what they declare, truthfully: one derives C from its
bias (as the MuJoCo adapter does), one leaves out the statics.
"""

from __future__ import annotations

import numpy as np

from adapters.pinocchio_ import PinocchioEngine
from adapters.refmodel_ import RefmodelEngine
from refmodel.robot import Robot


class RefmodelUnderAnotherName(RefmodelEngine):
    """The reference, unchanged."""


class PinocchioUnderAnotherName(PinocchioEngine):
    """Pinocchio, unchanged."""


class RefmodelWithCoriolisFromBias(RefmodelEngine):
    """The reference with C computed from its bias by polarisation (:mod:`adapters.christoffel`):
    C[:, j] = (h(q, qd + e_j) - h(q, qd - e_j)) / 4, on one state or a batch."""

    derived = frozenset({"coriolis_matrix"})

    def coriolis_matrix(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        qd = np.asarray(qd, dtype=float)
        e = np.eye(qd.shape[-1])
        return np.stack([(self.bias(q, qd + e[j]) - self.bias(q, qd - e[j])) / 4.0 for j in range(len(e))], axis=-1)


class RefmodelWithoutStatics(RefmodelEngine):
    """The reference without tau = J^T gamma: that quantity is "not available"."""

    def static_torque(self, q: np.ndarray, wrench: np.ndarray) -> np.ndarray:
        raise NotImplementedError("static_torque: this test engine leaves out J^T gamma")


class ReferenceEngineWithAQuiteLongClassName(RefmodelEngine):
    """The reference, under a long name (the engine columns must not grow with it)."""


def plain_factory(robot: Robot) -> RefmodelEngine:
    """A factory function declaring nothing (no ``derived``, no ``rotor_models``): the reference
    in the armature model."""
    return RefmodelEngine(robot, rotor_model="armature")


#: The five engines, as ``--engines`` arguments.
SPECS = tuple(f"layout_engines:{c.__name__}" for c in (
    RefmodelUnderAnotherName, PinocchioUnderAnotherName, RefmodelWithCoriolisFromBias, RefmodelWithoutStatics,
    ReferenceEngineWithAQuiteLongClassName))
