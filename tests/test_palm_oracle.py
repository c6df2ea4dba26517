"""The palm oracle: the best palm error any posture within the joint limits reaches at a place."""

import numpy as np
import pytest

from asmm.character.arm import WRIST_FRAME
from asmm.character.body import Character
from asmm.character.hand import PALM_NORMALS
from asmm.errors import InvalidInputError
from asmm.experiments.palm_oracle import (
    LIMIT_TOLERANCE,
    OracleRow,
    named_places,
    oracle_table,
    palm_oracle,
    reachable_places,
    swivel_oracle,
)
from asmm.gestures.targets import palm_direction, place_position

STARTS = 8


@pytest.fixture(scope="module")
def character():
    return Character()


def wrist_and_palm(character, side, q):
    frames = character.arm(side).frames(q)
    return frames[WRIST_FRAME, :3, 3], frames[-1, :3, :3] @ np.array(PALM_NORMALS[side])


def angle(a, b):
    return np.degrees(np.arccos(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b), -1.0, 1.0)))


def test_better_than_the_zero_pose_and_a_posture_by_hand(character):
    arm = character.arm("right")
    # at the wrist of the zero pose, the palm facing outward: the zero pose is 180 deg off
    wrist0, palm0 = wrist_and_palm(character, "right", np.zeros(7))
    outward = palm_direction("outward")
    best = palm_oracle(character, "right", wrist0, outward, starts=STARTS)
    assert best.wrist_error < 1e-3
    assert best.palm_error <= angle(palm0, outward) + 1e-9
    # a posture by hand: arm forward, elbow bent, forearm fully pronated; the palm asked to face up
    by_hand = np.radians([60.0, 10.0, 20.0, 90.0, 80.0, -30.0, 0.0])
    place, palm = wrist_and_palm(character, "right", by_hand)
    up = palm_direction("up")
    best = palm_oracle(character, "right", place, up, starts=STARTS)
    assert best.wrist_error < 1e-3
    assert best.palm_error <= angle(palm, up) + 1e-9
    # the result describes its own posture
    wrist, palm = wrist_and_palm(character, "right", best.q)
    assert np.linalg.norm(wrist - place) == pytest.approx(best.wrist_error, abs=1e-12)
    assert angle(palm, up) == pytest.approx(best.palm_error, abs=1e-9)
    assert np.all(best.q >= arm.lower) and np.all(best.q <= arm.upper)
    assert not best.q.flags.writeable


@pytest.mark.parametrize("side", ["right", "left"])
def test_an_orientation_a_posture_reaches_is_found(character, side):
    arm = character.arm(side)
    rng = np.random.default_rng(3)
    for q in rng.uniform(arm.lower, arm.upper, size=(3, 7)):
        place, palm = wrist_and_palm(character, side, q)
        best = palm_oracle(character, side, place, palm, starts=STARTS, rng=rng)
        assert best.wrist_error < 1e-3
        assert best.palm_error < 0.5
        assert best.limiting == ()


def test_a_limit_the_optimum_presses_against(character):
    # palm outward in front of the face: the range of forearm pronation and of shoulder rotation stop the hand
    place = place_position(character, "head centre far")
    best = palm_oracle(character, "right", place, palm_direction("outward"), starts=STARTS)
    assert best.wrist_reached and best.palm_error > 5.0
    assert ("forearm_pronation", "upper") in best.limiting
    assert set(best.limiting) <= set(best.at_limit)
    arm = character.arm("right")
    for name, which in best.at_limit:
        i = arm.joint_names.index(name)
        limit = arm.lower[i] if which == "lower" else arm.upper[i]
        assert abs(best.q[i] - limit) < LIMIT_TOLERANCE
    # a wider pronation range lets the palm turn further
    upper = arm.upper.copy()
    upper[arm.joint_names.index("forearm_pronation")] += np.radians(20.0)
    wider = palm_oracle(character, "right", place, palm_direction("outward"), starts=STARTS, limits=(arm.lower, upper))
    assert wider.wrist_reached and wider.palm_error < best.palm_error - 1.0


def test_table_rows_and_the_left_arm_mirrors_the_right(character):
    kwargs = dict(places=["chest right near", "head centre far"], orientations=["down", "outward"], starts=STARTS)
    right = oracle_table(character, "right", **kwargs)
    left = oracle_table(character, "left", **kwargs)
    assert [(r.place, r.orientation) for r in right] == [
        ("chest right near", "down"), ("chest right near", "outward"),
        ("head centre far", "down"), ("head centre far", "outward"),
    ]
    assert all(isinstance(r, OracleRow) and r.wrist_error < 1e-3 for r in right + left)
    assert right[0].palm_error < 0.5 and right[0].limiting == ()
    for r, l in zip(right, left):
        assert l.palm_error == pytest.approx(r.palm_error, abs=0.05)
        assert l.limiting == r.limiting


def test_reachable_places_are_those_of_bench_motion(character):
    # bench_motion.py keeps the places nearer the shoulder than 95 % of the wrist's reach: these 10 of 30 are out
    out = ["head left near", "head left far", "chin left far", "shoulder left far", "chest left near", "chest left far",
           "waist right far", "waist centre far", "waist left near", "waist left far"]
    places = reachable_places(character)
    assert places == [p for p in named_places() if p not in out]
    assert len(places) == 20
    assert reachable_places(character, "left") == places  # the left arm's places are the mirror images


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(character="me"), "character must be a Character, got 'me'"),
        (dict(side="middle"), "side must be 'right' or 'left', got 'middle'"),
        (dict(place_position=[0.2, 0.3]), r"place_position must have shape \(3,\), got \(2,\)"),
        (dict(place_position=[0.2, np.nan, 1.0]), "place_position must contain only finite numbers"),
        (dict(palm_normal=[0.0, 0.0, 0.0]), r"palm_normal must be a non-zero vector, got \[0.0, 0.0, 0.0\]"),
        (dict(palm_normal="up"), "palm_normal must be an array of numbers, got 'up'"),
        (dict(starts=-1), "starts must be >= 0, got -1"),
        (dict(starts=2.5), "starts must be an integer, got 2.5"),
        (dict(rng="seed"), "rng must be a numpy Generator, an integer seed or None, got 'seed'"),
        (dict(limits=np.zeros(7)), r"limits must be None or \(lower, upper\)"),
        (dict(limits=(np.zeros(7), np.zeros(6))), r"limits upper must have shape \(7,\), got \(6,\)"),
        (dict(limits=(np.zeros(7), np.zeros(7))), "limits must have lower < upper for every joint"),
    ],
)
def test_bad_input_is_refused(character, kwargs, message):
    args = dict(character=character, side="right", place_position=[0.2, 0.3, 1.2], palm_normal=[0.0, 0.0, 1.0])
    args.update(kwargs)
    with pytest.raises(InvalidInputError, match=message):
        palm_oracle(**args)


def test_bad_table_input_is_refused(character):
    with pytest.raises(InvalidInputError, match="orientations must be names of .*, got 'sideways'"):
        oracle_table(character, orientations=["sideways"])
    with pytest.raises(InvalidInputError, match="side must be 'right' or 'left', got 'up'"):
        oracle_table(character, side="up")
    with pytest.raises(InvalidInputError, match="unknown word 'elbow'"):
        oracle_table(character, places=["elbow right near"])
    with pytest.raises(InvalidInputError, match="character must be a Character, got None"):
        reachable_places(None)


def test_the_swivel_oracle_keeps_the_wrist_and_cannot_beat_the_oracle(character):
    arm = character.arm("right")
    rng = np.random.default_rng(7)
    for q in rng.uniform(arm.lower, arm.upper, size=(3, 7)):
        place, palm = wrist_and_palm(character, "right", q)
        up = palm_direction("up")
        mine = swivel_oracle(character, "right", q, up)
        assert mine.wrist_error < 1e-9
        wrist, normal = wrist_and_palm(character, "right", mine.q)
        assert np.linalg.norm(wrist - place) < 1e-9 and angle(normal, up) == pytest.approx(mine.palm_error, abs=1e-9)
        assert np.all(mine.q >= arm.lower) and np.all(mine.q <= arm.upper)
        assert mine.palm_error <= angle(palm, up) + 1e-9  # no worse than staying
        assert mine.palm_error >= palm_oracle(character, "right", place, up, starts=STARTS).palm_error - 0.1
        assert swivel_oracle(character, "right", q, palm).palm_error < 0.5  # its own palm is reachable


def test_the_swivel_oracle_cannot_change_the_shoulders_decomposition(character):
    # the wrist above the right shoulder with the shoulder rotated in: palm outward needs the other stretch of the
    # swivel circle (abduction near 160 deg), which the swivel cannot reach without moving the wrist
    q = np.radians([112.0, 43.0, 69.0, 108.0, 80.0, 66.0, -5.0])
    place, _ = wrist_and_palm(character, "right", q)
    outward = palm_direction("outward")
    assert palm_oracle(character, "right", place, outward, starts=STARTS).palm_error < 1.0
    assert swivel_oracle(character, "right", q, outward).palm_error > 10.0


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(q=np.zeros(6)), r"q must have shape \(7,\), got \(6,\)"),
        (dict(palm_normal=[0.0, 0.0, 0.0]), "palm_normal must be a non-zero vector"),
        (dict(step=0.0), "step must be > 0, got 0.0"),
        (dict(step="wide"), "step must be"),
        (dict(side="up"), "side must be 'right' or 'left', got 'up'"),
        (dict(character=3), "character must be a Character, got 3"),
    ],
)
def test_bad_swivel_oracle_input_is_refused(character, kwargs, message):
    args = dict(character=character, side="right", q=np.zeros(7), palm_normal=[0.0, 0.0, 1.0])
    args.update(kwargs)
    with pytest.raises(InvalidInputError, match=message):
        swivel_oracle(**args)
