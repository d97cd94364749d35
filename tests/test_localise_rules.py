"""The localisation's small rules, on values whose answer is known by construction: the
effective joint value classification (reversed, offset, scaled, clamped, none), the rotation
angle at every size, and the float32 signature."""

from __future__ import annotations

import numpy as np
import pytest

from refmodel.rotations import Rz
from reports.localise.common import rot_angle
from reports.localise.frames import classify_joint_values
from reports.localise.precision import _is_float32

Q = np.array([0.7, -1.9, 2.5, -0.3, 1.2])


@pytest.mark.parametrize(("kind", "qe", "cause", "text"), [
    ("revolute", -Q, "axis or orientation", "reversed"),
    ("revolute", Q + 0.3, "zero position", "offset by 0.3 rad"),
    ("revolute", ((Q - 2.0) + np.pi) % (2 * np.pi) - np.pi, "zero position", "offset by -2 rad"),  # wrapped
    ("prismatic", 3 * Q, "axis length (motion scaled)", "scaled by 3"),
    ("revolute", np.clip(Q, -0.5, 1.0), "position clamped", "clamped to [-0.5, 1] rad"),
    ("revolute", np.clip(Q, -np.inf, 1.0), "position clamped", "clamped to <= 1 rad"),
])
def test_effective_joint_values_are_classified(kind, qe, cause, text):
    what, hypothesis = classify_joint_values(kind, Q, qe, (-2.8, 2.8))
    assert what == cause and text in hypothesis, hypothesis


def test_no_rule_is_claimed_when_none_fits():
    assert classify_joint_values("revolute", Q, Q**2 - 0.1, None) is None
    assert classify_joint_values("revolute", Q[:1], Q[:1] + 0.3, None) is None  # one sample: ambiguous


@pytest.mark.parametrize("angle", [1e-12, 1e-9, 1e-6, 0.1, 1.0, 3.0])
def test_rotation_angle_is_accurate_at_every_size(angle):
    assert rot_angle(np.eye(3), Rz(angle)) == pytest.approx(angle, rel=1e-9)


def test_float32_signature():
    x = np.array([0.1, 1 / 3, 2.5e-3])
    assert not _is_float32(x) and _is_float32(x.astype(np.float32).astype(float))
