"""Chains from URDF files (kinematics.urdf), checked against the forward kinematics of pybullet.

The URDF files are the ones the pybullet package ships (pybullet_data): nothing is downloaded.
"""

import os

import numpy as np
import pytest

from asmm import InvalidInputError, load_urdf

pybullet = pytest.importorskip("pybullet")
pybullet_data = pytest.importorskip("pybullet_data")
pytest.importorskip("yourdfpy")

ARMS = {  # file, tip link, moving joints
    "kuka_iiwa/model.urdf": ("lbr_iiwa_link_7", 7),
    "franka_panda/panda.urdf": ("panda_link8", 7),
}


def _path(name):
    return os.path.join(pybullet_data.getDataPath(), name)


@pytest.fixture(scope="module")
def client():
    cid = pybullet.connect(pybullet.DIRECT)
    yield cid
    pybullet.disconnect(cid)


@pytest.mark.parametrize("name", sorted(ARMS))
def test_forward_kinematics_matches_pybullet(client, name):
    tip, n_dof = ARMS[name]
    chain = load_urdf(_path(name), tip=tip)
    assert chain.n_dof == n_dof
    robot = pybullet.loadURDF(_path(name), useFixedBase=True, physicsClientId=client)
    index = {pybullet.getJointInfo(robot, j, physicsClientId=client)[1].decode(): j
             for j in range(pybullet.getNumJoints(robot, physicsClientId=client))}
    tip_index = next(j for j in index.values()
                     if pybullet.getJointInfo(robot, j, physicsClientId=client)[12].decode() == tip)
    rng = np.random.default_rng(0)
    for q in rng.uniform(chain.lower, chain.upper, size=(20, chain.n_dof)):
        for joint, angle in zip(chain.joint_names, q):
            pybullet.resetJointState(robot, index[joint], angle, physicsClientId=client)
        state = pybullet.getLinkState(robot, tip_index, computeForwardKinematics=True, physicsClientId=client)
        np.testing.assert_allclose(chain.forward(q), state[4], atol=1e-6)  # the link frame's origin
    pybullet.removeBody(robot, physicsClientId=client)


def test_limits_names_and_a_continuous_joint(tmp_path):
    chain = load_urdf(_path("kuka_iiwa/model.urdf"), tip="lbr_iiwa_link_7")
    assert chain.joint_names[0] == "lbr_iiwa_joint_1"
    np.testing.assert_allclose(chain.upper[1], 2.09439510239)  # the <limit> of lbr_iiwa_joint_2
    urdf = tmp_path / "wheel.urdf"
    urdf.write_text("""<robot name="wheel">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="spin" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
  <joint name="mount" type="fixed"><parent link="b"/><child link="c"/><origin xyz="0.5 0 0" rpy="0 0 0"/></joint>
</robot>""")
    wheel = load_urdf(urdf, tip="c")
    assert wheel.n_dof == 1 and wheel.lower[0] == pytest.approx(-np.pi) and wheel.upper[0] == pytest.approx(np.pi)
    np.testing.assert_allclose(wheel.forward([np.pi / 2]), [0.0, 0.5, 0.0], atol=1e-12)  # the fixed joint folded in


def test_bad_urdf_input_is_refused_clearly(tmp_path):
    path = _path("kuka_iiwa/model.urdf")
    with pytest.raises(InvalidInputError, match="tip must be a link"):
        load_urdf(path, tip="no_such_link")
    with pytest.raises(InvalidInputError, match="does not descend"):
        load_urdf(path, tip="lbr_iiwa_link_1", base="lbr_iiwa_link_5")
    with pytest.raises(InvalidInputError, match="existing URDF file"):
        load_urdf(tmp_path / "missing.urdf", tip="x")
    junk = tmp_path / "junk.urdf"
    junk.write_text("not xml at all")
    with pytest.raises(InvalidInputError, match="not a readable URDF"):
        load_urdf(junk, tip="x")
