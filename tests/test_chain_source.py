import os

import pytest

from asmm.chain_source import ChainSource
from asmm.character import arm as arm_preset
from asmm.character.arm import human_arm
from asmm.control import ROBOT_LEARNING, ROBOT_LOOP, LearningSettings, LoopParameters
from asmm.errors import InvalidInputError


def test_the_arm_preset_at_the_reference_height_by_default():
    source = ChainSource()
    assert not source.is_robot and source.height is None and source.arm_height == arm_preset.REFERENCE_HEIGHT
    arm = source.load()
    assert arm.name == "right_arm" and arm.geometry_digest() == human_arm().geometry_digest()
    assert source.defaults() == (LearningSettings(), LoopParameters())  # the paper's


def test_a_height_is_checked_and_scales_the_arm():
    source = ChainSource(height=1.6)
    assert source.arm_height == 1.6 and source.load().geometry_digest() == human_arm(1.6).geometry_digest()
    with pytest.raises(InvalidInputError, match="height must be between 0.5 and 2.75 m"):
        ChainSource(height=-1.0)


def test_the_reference_height_is_read_where_it_is_declared(monkeypatch):
    monkeypatch.setattr(arm_preset, "REFERENCE_HEIGHT", 1.6)
    assert ChainSource().arm_height == 1.6 and ChainSource().load().geometry_digest() == human_arm(1.6).geometry_digest()


@pytest.mark.parametrize(
    "values, message",
    [
        (dict(urdf="robot.urdf"), "tip must name a link of the URDF robot, got None"),
        (dict(urdf="robot.urdf", tip=3), "tip must name a link of the URDF robot, got 3"),
        (dict(urdf="robot.urdf", tip="t", base=4), "base must name a link of the URDF robot, got 4"),
        (dict(urdf="robot.urdf", tip="t", height=1.8), r"height is the arm preset's body height and does not apply to "
                                                       r"a URDF robot \(urdf='robot.urdf'\), got 1.8"),
        (dict(tip="t"), r"tip must be given with urdf \(the human arm has no links to choose\), got 't'"),
        (dict(base="b"), "base must be given with urdf"),
    ],
)
def test_a_source_that_names_no_one_chain_is_refused(values, message):
    with pytest.raises(InvalidInputError, match=message):
        ChainSource(**values)


def test_a_robot_gets_the_robot_defaults_before_it_is_loaded(tmp_path):
    source = ChainSource(urdf=tmp_path / "robot.urdf", tip="tip")  # checked, not read
    assert source.is_robot and source.arm_height is None and source.urdf == os.fspath(tmp_path / "robot.urdf")
    assert source.defaults() == (ROBOT_LEARNING, ROBOT_LOOP)
    with pytest.raises(InvalidInputError, match="path must be an existing URDF file"):
        source.load()


def test_a_urdf_robot_is_loaded_from_its_file():
    # an optional extra (asmm[urdf]), in the test extra that .ci/run installs: skipped only where it was not installed
    pybullet_data = pytest.importorskip("pybullet_data")
    pytest.importorskip("yourdfpy")
    path = os.path.join(pybullet_data.getDataPath(), "kuka_iiwa/model.urdf")
    chain = ChainSource(urdf=path, tip="lbr_iiwa_link_7").load()
    assert chain.n_dof == 7 and chain.source["tip"] == "lbr_iiwa_link_7"
