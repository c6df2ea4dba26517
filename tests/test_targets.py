"""Places, palm orientations and labels of targets, and how they are mirrored for the other hand."""

import numpy as np
import pytest

from asmm.character.arm import SIDES, other_side
from asmm.character.body import Character
from asmm.gestures.targets import (
    PALM_ORIENTATIONS,
    PLACE_DEPTHS,
    PLACE_HEIGHTS,
    format_vector,
    mirror_label,
    palm_direction,
    place_position,
)
from asmm.kinematics.mirror import mirror_vectors

CHARACTER = Character()


@pytest.mark.parametrize("name", sorted(PALM_ORIENTATIONS))
def test_the_left_hand_palms_are_the_mirror_images_of_the_right_hand_ones(name):
    right, left = (palm_direction(name, side) for side in SIDES)
    np.testing.assert_array_equal(right, PALM_ORIENTATIONS[name])
    np.testing.assert_array_equal(left, mirror_vectors(right))


def test_only_inward_and_outward_depend_on_the_hand():
    differ = {name for name in PALM_ORIENTATIONS
              if not np.array_equal(palm_direction(name, "right"), palm_direction(name, "left"))}
    assert differ == {"inward", "outward"}
    for side in SIDES:  # inward faces the midline: from the right hand towards -x, from the left towards +x
        shoulder_x = CHARACTER.arm(side).base[0, 3]
        assert np.sign(palm_direction("inward", side)[0]) == -np.sign(shoulder_x)
        np.testing.assert_array_equal(palm_direction("outward", side), -palm_direction("inward", side))


def test_a_palm_vector_is_taken_as_given_for_either_hand():
    for side in SIDES:
        np.testing.assert_allclose(palm_direction([3.0, 0.0, 4.0], side), [0.6, 0.0, 0.8])


@pytest.mark.parametrize("height", PLACE_HEIGHTS)
@pytest.mark.parametrize("depth", sorted(PLACE_DEPTHS))
def test_a_mirrored_place_is_the_place_on_the_other_side(height, depth):
    for side in SIDES:
        text = f"{height} {side} {depth}"
        mirrored = place_position(CHARACTER, text, mirror=True)
        np.testing.assert_array_equal(mirrored, mirror_vectors(place_position(CHARACTER, text)))
        np.testing.assert_allclose(mirrored, place_position(CHARACTER, f"{height} {other_side(side)} {depth}"))
    centre = place_position(CHARACTER, f"{height} centre {depth}")
    np.testing.assert_array_equal(place_position(CHARACTER, f"{height} centre {depth}", mirror=True), centre)


def test_format_vector():
    assert format_vector([0.2275, 0.28, 1.26]) == "(0.228, 0.28, 1.26)"
    assert format_vector(np.array([-1e-5, 0.0, 100.0])) == "(-1e-05, 0, 100)"


@pytest.mark.parametrize("label, mirrored", [
    ("chest right far, palm inward, flat", "chest left far, palm inward, flat"),
    ("left chin near", "right chin near"),
    ("chest centre far", "chest centre far"),
    ("position (0.2, 0.35, 1.3), palm (0.707, -0.707, 0), V", "position (-0.2, 0.35, 1.3), palm (-0.707, -0.707, 0), V"),
    ("position (-1e-05, 0.3, 1)", "position (1e-05, 0.3, 1)"),
    ("position (0, 0.3, 1)", "position (0, 0.3, 1)"),
    ("path of 2 points, chest right near to position (0.1, 0.3, 1.3)",
     "path of 2 points, chest left near to position (-0.1, 0.3, 1.3)"),
    ("custom shape (thumb, index, ring)", "custom shape (thumb, index, ring)"),
    ("rest", "rest"),
    ("held (2 s, then more, then rest)", "held (2 s, then more, then rest)"),
    ("", ""),
])
def test_mirror_label(label, mirrored):
    assert mirror_label(label) == mirrored
    assert mirror_label(mirrored) == label


def test_mirror_label_agrees_with_the_mirrored_vector():
    for vector in ([0.2, 0.35, 1.3], [-0.123456, 1.0, -2.0], [0.0, 0.1, 0.2], [1e-7, 0.0, 0.0]):
        assert mirror_label(f"position {format_vector(vector)}") == f"position {format_vector(mirror_vectors(vector))}"
