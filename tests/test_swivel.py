"""The natural posture of the arms: the swivel task, the body avoidance, rest targets (character.swivel)."""

import numpy as np
import pytest

from asmm.character.arm import arm_wrist_chain, swivel_shoulder
from asmm.character.arm_controller import ArmController
from asmm.character.body import Character
from asmm.character.body_avoidance import BodyAvoidance
from asmm.character.hand import PALM_NORMALS
from asmm.character.palm import PalmNormalGradient
from asmm.character.parameters import REST_TOLERANCE
from asmm.character.swivel import SwivelPosture
from asmm.character.volumes import OBSTACLE_PARTS, body_ellipsoids, ellipsoid_gap
from asmm.control import LearningSettings
from asmm.control.direction import JacobianGradient
from asmm.errors import InvalidInputError
from asmm.gestures import Gesture, HandTarget, MotorProgram, Scheduler, palm_direction, place_position
from asmm.kinematics.mirror import mirror_vectors
from asmm.motion.posture import elbow_asymmetry, intrusion_frames, rest_error

CHARACTER = Character()
BODY = body_ellipsoids(CHARACTER.height, OBSTACLE_PARTS)


def _reach(ctrl, place, steps=250, palm=None):
    ctrl.set_position(place_position(CHARACTER, place))
    if palm is not None:
        ctrl.set_palm(palm_direction(palm))
    for _ in range(steps):
        ctrl.step()


def test_the_same_wrist_target_gives_the_same_posture_whatever_the_path():
    finals = []
    for start in ("shoulder right far", "waist right far", "head right near"):
        ctrl = ArmController(CHARACTER.arm("right"), None, PALM_NORMALS["right"], body=BODY, height=CHARACTER.height)
        _reach(ctrl, start)
        _reach(ctrl, "chest right near")
        assert ctrl.position_distance() < 0.005
        finals.append(CHARACTER.arm("right").joint_positions(ctrl.q)[3])  # the elbow
    spread = max(np.linalg.norm(a - b) for a in finals for b in finals)
    assert spread < 0.02
    without = ArmController(CHARACTER.arm("right"), None, PALM_NORMALS["right"], natural_posture=False)
    _reach(without, "head right near")
    _reach(without, "chest right near")
    elbow = CHARACTER.arm("right").joint_positions(without.q)[3]
    assert np.linalg.norm(elbow - finals[0]) > 0.02  # the posture task is what makes it path-independent


def test_the_elbow_hangs_lower_than_without_the_posture_task():
    heights = {}
    for natural in (True, False):
        ctrl = ArmController(CHARACTER.arm("left"), None, PALM_NORMALS["left"], natural_posture=natural)
        _reach(ctrl, "head right near")  # a path that lifts the elbow
        _reach(ctrl, "chin left near", palm="down")
        heights[natural] = CHARACTER.arm("left").joint_positions(ctrl.q)[3][2]
        assert ctrl.position_distance() < 0.005 and np.degrees(ctrl.palm_angle()) < 10
    assert heights[True] < heights[False] - 0.02


def test_the_swivel_task_turns_only_the_swivel():
    arm = CHARACTER.arm("right")
    model = SwivelPosture(arm, BODY, CHARACTER.height)
    rng = np.random.default_rng(0)
    for q in arm.random_configurations(5, rng):
        direction, turn = model.direction(q, model.elbow_direction("right"))
        assert np.all(direction[1:] == 0) and abs(turn) <= np.pi
    assert model.elbow_direction("left") @ mirror_vectors(model.elbow_direction("right")) == pytest.approx(1.0)


def test_body_avoidance_slides_the_wrist_along_the_chest_instead_of_through_it():
    arm = CHARACTER.arm("right")
    wrist = arm_wrist_chain(arm)
    avoiding = BodyAvoidance(JacobianGradient(wrist), BODY, radius=0.03)
    chest = [e.name for e in BODY].index("chest")
    touching = np.array([[0.0, BODY[chest].radii[1] + 0.03, BODY[chest].centre[2]]])  # the hand against the chest
    behind = np.array([0.0, -0.3, 1.24])  # a target straight through the chest
    error = avoiding.avoided_error(touching, behind - touching)
    _, normal = ellipsoid_gap(touching, BODY)
    assert error[0] @ normal[0, chest] >= -1e-9  # nothing left that points into the chest
    near = touching + [0.0, 0.03, 0.0]  # 3 cm off it: the part into the chest only reduced
    into = [(e @ normal[0, chest]) for e in (behind - near[0], avoiding.avoided_error(near, behind - near)[0])]
    assert into[0] < into[1] < 0
    far = np.array([[0.9, 0.9, 1.9]])
    np.testing.assert_allclose(avoiding.avoided_error(far, behind - far), behind - far)  # far away: untouched
    with pytest.raises(InvalidInputError, match="body must list at least one Ellipsoid"):
        BodyAvoidance(JacobianGradient(wrist), [])


def test_a_rest_target_brings_every_arm_joint_back():
    scheduler = Scheduler(CHARACTER)
    reach = HandTarget("right", position=place_position(CHARACTER, "chest right near"), palm=palm_direction("inward"))
    rest = [HandTarget(side, rest=True, sync="r") for side in ("right", "left")]
    motion = scheduler.run(MotorProgram([Gesture("reach", [reach, reach.mirrored()]), Gesture("rest", rest)]))
    errors = rest_error(motion, motion.times[-1])
    assert max(errors.values()) < REST_TOLERANCE
    assert rest_error(motion, motion.captions[0].end - motion.dt)["right"] > np.radians(20)  # it did move away
    assert [m.label for m in motion.targets if m.start >= motion.captions[1].start] == ["rest", "rest"]
    with pytest.raises(InvalidInputError, match="a rest target has no position"):
        HandTarget("right", rest=True, position=[0.2, 0.3, 1.2])


@pytest.fixture(scope="module")
def maps(tmp_path_factory):
    from asmm.character.cache import wrist_maps

    learned, _ = wrist_maps(CHARACTER, LearningSettings(n_samples=20_000), cache=tmp_path_factory.mktemp("cache"))
    return learned


def test_mirrored_targets_end_with_mirrored_elbows_whatever_the_arms_came_from(maps):
    apart = Gesture("apart", [HandTarget("right", position=place_position(CHARACTER, "head right far")),
                              HandTarget("left", position=place_position(CHARACTER, "waist left far"))])
    together = HandTarget("right", position=place_position(CHARACTER, "chest right near"), palm=palm_direction("inward"),
                          sync="s")
    motion = Scheduler(CHARACTER, maps).run(MotorProgram([apart, Gesture("together", [together, together.mirrored()])]))
    assert elbow_asymmetry(motion, motion.times[-1]) < 0.05
    assert not intrusion_frames(motion).any()


def test_turning_the_swivel_by_its_error_reaches_the_best_elbow():
    arm = CHARACTER.arm("right")
    model = SwivelPosture(arm, BODY, CHARACTER.height)
    q = np.radians([50.0, -10.0, -30.0, 90.0, 0.0, 0.0, 0.0])
    error = model.swivel_error(q, model.goal)
    assert abs(error) > np.radians(10)
    turned = q.copy()
    turned[:3] = swivel_shoulder(arm, q[:4], error)
    np.testing.assert_allclose(arm.frames(turned)[5, :3, 3], arm.frames(q)[5, :3, 3], atol=1e-9)  # the wrist stays
    assert abs(SwivelPosture(arm, BODY, CHARACTER.height).swivel_error(turned, model.goal)) < np.radians(6)


def test_the_posture_leaves_a_faced_palm_unchanged_to_first_order():
    arm = CHARACTER.arm("right")
    q = np.radians([50.0, -10.0, -30.0, 90.0, 10.0, 5.0, 0.0])
    plain = PalmNormalGradient(arm, PALM_NORMALS["right"])
    with_posture = PalmNormalGradient(arm, PALM_NORMALS["right"], posture=SwivelPosture(arm, BODY, CHARACTER.height))
    normal, jac = plain.normal_and_jacobian(arm.frames(q)[None])
    direction, _ = with_posture.direction(q, normal[0])  # the palm already faces its target
    assert abs(direction[0]) > 0.1  # the swivel turns ...
    np.testing.assert_allclose(jac[0] @ direction, 0.0, atol=1e-9)  # ... and the palm stays put
    with pytest.raises(InvalidInputError, match="posture must be a SwivelPosture"):
        PalmNormalGradient(arm, PALM_NORMALS["right"], posture=plain)


def test_a_rest_then_a_position_in_one_gesture_ends_before_its_timeout():
    scheduler = Scheduler(CHARACTER)
    program = MotorProgram([Gesture("up", [HandTarget("right", position=place_position(CHARACTER, "chest right near"),
                                                       palm=palm_direction("inward"))]),
                            Gesture("rest then reach", [HandTarget("right", rest=True),
                                                        HandTarget("right", 0.8, position=place_position(CHARACTER, "chin right far"))],
                                    timeout=6.0)])
    motion = scheduler.run(program)
    caption = motion.captions[1]
    assert caption.end - caption.start < 4.0
    assert motion.targets[-1].reached_at is not None


def test_overlapping_volumes_take_the_inward_part_away_once():
    arm = CHARACTER.arm("right")
    avoiding = BodyAvoidance(JacobianGradient(arm_wrist_chain(arm)), BODY, radius=0.03)
    names = [e.name for e in BODY]
    chest, abdomen = BODY[names.index("chest")], BODY[names.index("abdomen")]
    z = 0.5 * (chest.centre[2] - chest.radii[2] + abdomen.centre[2] + abdomen.radii[2])  # where both are near
    wrist = np.array([[0.0, max(chest.radii[1], abdomen.radii[1]) + 0.035, z]])
    error = np.array([[0.0, -0.3, 0.0]])  # straight into the belly
    out = avoiding.avoided_error(wrist, error)
    assert -0.3 < out[0, 1] <= 1e-9  # reduced, never turned into a push away from the body
    assert np.linalg.norm(out) <= np.linalg.norm(error) + 1e-12


def test_the_limbs_gap_gradient_opens_the_gap():
    arm = CHARACTER.arm("right")
    avoiding = BodyAvoidance(JacobianGradient(arm_wrist_chain(arm)), BODY, radius=0.03, height=CHARACTER.height)
    q = np.radians([[60.0, -10.0, -40.0, 110.0]])  # the forearm across the chest
    gap, gradient = avoiding.limb_gaps(q)
    assert gap.shape == (1, 2) and gradient.shape == (1, 2, 4)
    limb = int(np.argmin(gap[0]))
    step = 1e-3 * gradient[0, limb] / np.linalg.norm(gradient[0, limb])
    assert avoiding.limb_gaps(q + step)[0][0, limb] > gap[0, limb]


def test_limb_gaps_need_an_arm_wrist_chain():
    avoiding = BodyAvoidance(JacobianGradient(arm_wrist_chain(CHARACTER.arm("right"))), BODY, limb_gain=0.0)
    with pytest.raises(InvalidInputError):
        avoiding.limb_gaps(np.zeros((1, 4)))


@pytest.mark.parametrize("place", ["chest centre near", "shoulder left near"])
def test_the_forearm_and_upper_arm_stay_out_of_the_body_on_the_way_across_it(maps, place):
    # from rest to a place in front of or across the chest, both hands (the path once went through the chest)
    right = HandTarget("right", position=place_position(CHARACTER, place), palm=palm_direction("inward"), sync="s")
    motion = Scheduler(CHARACTER, maps).run(MotorProgram([Gesture("across", [right, right.mirrored()])]))
    assert not intrusion_frames(motion).any()
