"""Two hands sent to one place meet side by side."""

import numpy as np
import pytest

from asmm.errors import InvalidInputError
from asmm.gestures.hands import HAND_SEPARATION, meeting_targets


def test_hands_nearer_than_the_separation_are_moved_apart_symmetrically():
    right, left = meeting_targets([0.01, 0.3, 1.2], [0.02, 0.35, 1.25])  # even crossed over
    assert right[0] - left[0] == pytest.approx(HAND_SEPARATION)
    assert (right[0] + left[0]) / 2 == pytest.approx(0.015)  # about their own middle
    np.testing.assert_allclose([right[1:], left[1:]], [[0.3, 1.2], [0.35, 1.25]])  # only across the body
    big = meeting_targets([0.0, 0.3, 1.2], [0.0, 0.3, 1.2], height=2.0)
    assert big[0][0] - big[1][0] == pytest.approx(HAND_SEPARATION * 2.0 / 1.75)


def test_hands_far_enough_apart_are_left_alone_and_bad_input_is_named():
    assert meeting_targets([0.04, 0.3, 1.2], [-0.04, 0.3, 1.2]) is None
    with pytest.raises(InvalidInputError, match="right"):
        meeting_targets([0.0, 0.3], [0.0, 0.3, 1.2])
    with pytest.raises(InvalidInputError, match="height"):
        meeting_targets([0.0, 0.3, 1.2], [0.0, 0.3, 1.2], height=-1.0)
