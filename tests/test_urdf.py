"""Chains from URDF files (kinematics.urdf), checked against the forward kinematics of pybullet.

The URDF files are the ones the pybullet package ships (pybullet_data): nothing is downloaded.
"""

import os

import numpy as np
import pytest

from asmm import InvalidInputError, KinematicChain, human_arm, load_urdf, write_urdf

# an optional extra (asmm[urdf]/asmm[live]/bvhio), in the test extra that .ci/run installs: skipped only where it was not installed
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


def _pybullet_matches(client, path, chain, tip):
    """Assert that pybullet's forward kinematics of the URDF file ``path`` is ``chain.forward`` to 1e-6 m."""
    robot = pybullet.loadURDF(str(path), useFixedBase=True, physicsClientId=client)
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


@pytest.mark.parametrize("name", sorted(ARMS))
def test_forward_kinematics_matches_pybullet(client, name):
    tip, n_dof = ARMS[name]
    chain = load_urdf(_path(name), tip=tip)
    assert chain.n_dof == n_dof
    _pybullet_matches(client, _path(name), chain, tip)


def _turned_chain():
    """Two revolute joints with turned origins and a prismatic one, on a base that is moved and turned."""
    base = np.eye(4)
    base[:3, :3] = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    base[:3, 3] = [0.1, -0.2, 0.3]
    tilt = np.array([[1.0, 0.0, 0.0], [0.0, 0.6, -0.8], [0.0, 0.8, 0.6]])
    return KinematicChain(axes=[[0, 0, 1], [0, 1, 1], [1, 0, 0]], offsets=[[0, 0, 0.1], [0.3, 0, 0], [0, 0.2, 0]],
                          lower=[-2, -1.5, 0.0], upper=[2, 1.5, 0.25], tool_offset=[0.05, 0.0, 0.1], base=base,
                          joint_names=("turn", "tilt", "slide"), name="turned & slid",
                          origin_rotations=[np.eye(3), tilt, tilt.T], joint_types=("revolute", "revolute", "prismatic"))


@pytest.mark.parametrize("make", [human_arm, _turned_chain, lambda: load_urdf(_path("franka_panda/panda.urdf"), tip="panda_link8")])
def test_written_urdf_reads_back_as_the_same_chain(client, tmp_path, make):
    chain = make()
    path = write_urdf(chain, tmp_path / "chain.urdf")
    copy = load_urdf(path, tip="tip")
    assert copy.joint_names == chain.joint_names and copy.joint_types == chain.joint_types
    assert copy.name == chain.name
    np.testing.assert_array_equal(copy.lower, chain.lower)
    np.testing.assert_array_equal(copy.upper, chain.upper)
    q = chain.random_configurations(50, rng=1)
    np.testing.assert_allclose(copy.forward(q), chain.forward(q), atol=1e-12)
    _pybullet_matches(client, path, chain, "tip")  # another reader of the file agrees


def test_write_urdf_refuses_what_it_cannot_name(tmp_path):
    with pytest.raises(InvalidInputError, match="must be a KinematicChain"):
        write_urdf("arm", tmp_path / "x.urdf")
    with pytest.raises(InvalidInputError, match="link names must differ"):
        write_urdf(human_arm(), tmp_path / "x.urdf", tip_link="base")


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


def test_a_map_records_the_robot_it_was_learned_on(tmp_path):
    from asmm.control import ASMMMap, LearningSettings, learn_asmm_map

    chain = load_urdf(_path("kuka_iiwa/model.urdf"), tip="lbr_iiwa_link_7")
    assert chain.source == {"urdf": os.path.realpath(_path("kuka_iiwa/model.urdf")), "tip": "lbr_iiwa_link_7", "base": "lbr_iiwa_link_0"}
    learned = ASMMMap.load(learn_asmm_map(chain, LearningSettings(n_samples=100), rng=0).save(tmp_path / "m.npz"))
    assert learned.chain_source == chain.source
    again = learned.chain(tmp_path / "m.npz")
    np.testing.assert_array_equal(again.forward(np.zeros(7)), chain.forward(np.zeros(7)))
    assert learn_asmm_map(human_arm(), LearningSettings(n_samples=100), rng=0).chain() is None
    with pytest.raises(InvalidInputError, match="chain_source must be None or"):
        ASMMMap(learned.inputs, learned.outputs, learned.lower, learned.upper, chain_source={"urdf": 3})
