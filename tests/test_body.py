import numpy as np
import pytest

from asmm.character.body import Character
from asmm.character.hand import FINGER_NAMES, human_finger
from asmm.errors import InvalidInputError

MIRROR = np.diag([-1.0, 1.0, 1.0])


def test_character_has_two_arms_and_ten_four_dof_fingers():
    c = Character()
    assert [c.chains[f"{s}_arm"].n_dof for s in ("right", "left")] == [7, 7]
    fingers = [name for name in c.chains if not name.endswith("_arm")]
    assert len(fingers) == 10 and all(c.chains[f].n_dof == 4 for f in fingers)
    assert [ch.name for ch in c.fingers("left")] == [f"left_{f}" for f in FINGER_NAMES]
    names = [b.name for b in c.bones]
    assert len(names) == len(set(names))
    assert all(b.parent is None or names.index(b.parent) < names.index(b.name) for b in c.bones)


@pytest.mark.parametrize("finger", FINGER_NAMES)
def test_finger_limits_are_anatomical(finger):
    chain = human_finger(finger)
    lo, up = np.degrees(chain.lower), np.degrees(chain.upper)
    assert np.all(lo < up)
    assert np.all(up[1:] <= 100) and np.all(lo[1:] >= -45)  # flexions within the AAOS ranges
    assert np.abs(lo[0]) <= 20 and up[0] <= 70


def test_left_side_is_the_mirror_of_the_right():
    c = Character()
    rng = np.random.default_rng(0)
    q = {name: c.chains[name].random_configurations(5, rng) for name in c.chains}
    q_mirrored = dict(q)
    for name in c.chains:  # give the left chains the angles of the right ones
        if name.startswith("left_"):
            q_mirrored[name] = q["right_" + name[5:]]
    frames = c.bone_frames(q_mirrored)
    for bone in c.bones:
        if bone.name.startswith("right_"):
            right = frames[bone.name][:, :3, 3]
            left = frames["left_" + bone.name[6:]][:, :3, 3]
            np.testing.assert_allclose(left, right @ MIRROR, atol=1e-12)


def test_fingers_ride_on_the_wrist():
    c = Character()
    rest = {name: np.zeros((1, ch.n_dof)) for name, ch in c.chains.items()}
    moved = dict(rest)
    moved["right_arm"] = np.radians([[90, 0, 0, 45, 0, 0, 0]])
    f0, f1 = c.bone_frames(rest), c.bone_frames(moved)
    w0, w1 = f0["right_wrist"][0], f1["right_wrist"][0]
    for bone in ("right_index1", "right_thumb3"):
        local0 = np.linalg.solve(w0, f0[bone][0])
        local1 = np.linalg.solve(w1, f1[bone][0])
        np.testing.assert_allclose(local0, local1, atol=1e-12)
    assert not np.allclose(f0["right_index1"][0], f1["right_index1"][0])


def test_bad_input():
    c = Character()
    with pytest.raises(InvalidInputError, match="missing"):
        c.bone_frames({"right_arm": np.zeros((1, 7))})
    with pytest.raises(InvalidInputError, match="side must be"):
        c.arm("middle")
    with pytest.raises(InvalidInputError, match="finger must be one of"):
        human_finger("toe")
