import numpy as np
import pytest

from asmm import human_arm
from asmm.character.arm import FOREARM_FRACTION, WRIST_FRAME
from asmm.character.changes import BODY_CHANGES, TOOL_LENGTH, changed_arm
from asmm.errors import InvalidInputError


def test_each_change_alters_what_it_says():
    arm = human_arm()
    q = arm.random_configurations(50, 0)
    rotated = changed_arm(arm, "rotation")
    shoulder = arm.base[:3, 3]
    d0, d1 = arm.forward(q) - shoulder, rotated.forward(q) - shoulder
    np.testing.assert_allclose(d1[:, 2], d0[:, 2])
    np.testing.assert_allclose(np.linalg.norm(d1[:, :2], axis=1), np.linalg.norm(d0[:, :2], axis=1))
    cross = d0[:, 0] * d1[:, 1] - d0[:, 1] * d1[:, 0]
    np.testing.assert_allclose(cross / np.sum(d0[:, :2] ** 2, 1), np.sin(np.radians(30)))
    longer = changed_arm(arm, "forearm")
    elbow_to_wrist = np.linalg.norm(longer.frames(q[0])[WRIST_FRAME, :3, 3] - longer.frames(q[0])[3, :3, 3])
    assert elbow_to_wrist == pytest.approx(1.2 * FOREARM_FRACTION * 1.75)
    tool = changed_arm(arm, "tool")
    assert np.linalg.norm(tool.tool_offset) == pytest.approx(np.linalg.norm(arm.tool_offset) + TOOL_LENGTH)
    stiff = changed_arm(arm, "stiff-elbow")
    assert np.degrees(stiff.upper[3] - stiff.lower[3]) == pytest.approx(75.0)
    assert np.degrees(stiff.lower[3]) == pytest.approx(37.5)
    for change in BODY_CHANGES:
        assert changed_arm(arm, change).n_dof == 7


def test_unknown_change_is_refused():
    with pytest.raises(InvalidInputError, match="change must be one of"):
        changed_arm(human_arm(), "melt")
