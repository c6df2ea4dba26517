"""The sub-loops of a hand-over and the dry run on copies of the controllers."""

import numpy as np
import pytest

from asmm.character.arm_controller import ArmController
from asmm.character.body import Character
from asmm.character.hand import PALM_NORMALS
from asmm.character.parameters import ARM_PARAMETERS
from asmm.gestures.targets import place_position
from asmm.gestures.units import Unit, apply_unit, dry_run, run_alone, unit_arrived

CHARACTER = Character()


def arm():
    return ArmController(CHARACTER.arm("right"), None, PALM_NORMALS["right"])


def test_a_rest_drives_both_sub_loops_and_slowing_scales_both():
    unit = Unit("right_arm", "rest", "g", ARM_PARAMETERS, None, palm_params=ARM_PARAMETERS)
    assert unit.slots == {("right_arm", "position"), ("right_arm", "palm")}
    unit.scaled(0.5)
    assert unit.params.onset == pytest.approx(2 * ARM_PARAMETERS.onset)
    assert unit.palm_params.onset == pytest.approx(2 * ARM_PARAMETERS.onset)


def test_the_dry_run_predicts_the_arrival_on_copies_and_leaves_the_controllers_alone():
    controller = arm()
    q_before = controller.q.copy()
    goal = place_position(CHARACTER, "chest right far")
    unit = Unit("right_arm", "position", "g", ARM_PARAMETERS, goal)
    arrival = dry_run({"right_arm": controller}, [unit], [unit], horizon=4.0, dt=ARM_PARAMETERS.dt)
    assert 0.3 < arrival[("right_arm", "position")] < 3.0
    np.testing.assert_array_equal(controller.q, q_before)  # the copy moved, not the arm
    assert dry_run({"right_arm": controller}, [unit], [unit], horizon=0.1, dt=ARM_PARAMETERS.dt)[("right_arm", "position")] is None


def test_an_arm_run_alone_ends_at_its_target_and_the_original_stays():
    controller = arm()
    goal = place_position(CHARACTER, "chest right far")
    unit = Unit("right_arm", "position", "g", ARM_PARAMETERS, goal)
    twin = run_alone(controller, [unit], horizon=4.0, dt=ARM_PARAMETERS.dt)
    assert unit_arrived(twin, unit) and np.linalg.norm(twin.wrist_position() - goal) < ARM_PARAMETERS.tolerance
    assert not unit_arrived(controller, unit) or controller.target_position is None
    apply_unit(controller, unit, unit.params)
    assert controller.target_position is not None and np.allclose(controller.target_position, goal)
