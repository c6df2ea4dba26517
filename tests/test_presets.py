import numpy as np
import pytest

from asmm.character.arm import WRIST_FRAME, chain_name, human_arm, other_side, split_chain_name, swivel_shoulder
from asmm.character.body import Character
from asmm.errors import InvalidInputError
from asmm.kinematics.mirror import mirror_vectors

CHARACTER = Character()


@pytest.mark.parametrize("side", ["right", "left"])
def test_the_swivel_turns_the_arm_about_the_shoulder_wrist_line(side):
    arm = CHARACTER.arm(side)
    q = np.radians([40.0, 20.0, 10.0, 90.0])
    before = arm.frames(np.r_[q, np.zeros(3)])
    shoulder = swivel_shoulder(arm, q, 0.3)
    after = arm.frames(np.r_[shoulder, q[3], np.zeros(3)])
    np.testing.assert_allclose(after[WRIST_FRAME, :3, 3], before[WRIST_FRAME, :3, 3], atol=1e-9)
    assert not np.allclose(after[3, :3, 3], before[3, :3, 3])  # the elbow moved round
    # the elbow turned by the angle asked about the shoulder-wrist line
    axis = before[WRIST_FRAME, :3, 3] - arm.base[:3, 3]
    axis /= np.linalg.norm(axis)
    radial = [p - arm.base[:3, 3] - ((p - arm.base[:3, 3]) @ axis) * axis for p in (before[3, :3, 3], after[3, :3, 3])]
    angle = np.arctan2(np.cross(radial[0], radial[1]) @ axis, radial[0] @ radial[1])
    assert angle == pytest.approx(0.3, abs=1e-9)
    big = [swivel_shoulder(arm, np.radians([40.0, 20.0, 65.0, 90.0]), turn) for turn in (1.5, -1.5)]
    assert any(b is None for b in big)  # one way, a large turn leaves the shoulder's range: refused
    assert all(np.all((b >= arm.lower[:3]) & (b <= arm.upper[:3])) for b in big if b is not None)


def test_swivel_checks_its_input():
    with pytest.raises(InvalidInputError, match=r"q_position must have shape \(4,\)"):
        swivel_shoulder(human_arm(), np.zeros(7), 0.1)
    with pytest.raises(InvalidInputError, match="arm must be a 7-joint"):
        swivel_shoulder(CHARACTER.chains["right_index"], np.zeros(4), 0.1)


def test_chain_names_are_made_and_read_in_one_place():
    assert chain_name("left", "arm") == "left_arm"
    assert split_chain_name("right_index") == ("right", "index")
    assert all(split_chain_name(name)[0] in ("right", "left") for name in CHARACTER.chains)
    assert other_side("right") == "left" and other_side("left") == "right"
    with pytest.raises(InvalidInputError, match="chain name must be"):
        split_chain_name("middle_arm")
    with pytest.raises(InvalidInputError, match="side must be"):
        chain_name("up", "arm")


def test_the_left_arm_is_the_mirror_of_the_right_one():
    q = np.radians([30.0, 40.0, 10.0, 60.0, 20.0, 10.0, 5.0])
    right, left = CHARACTER.arm("right"), CHARACTER.arm("left")
    np.testing.assert_allclose(left.joint_positions(q), mirror_vectors(right.joint_positions(q)), atol=1e-12)
