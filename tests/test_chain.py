import numpy as np
import pytest

from asmm import BlackBoxChain, InvalidInputError, KinematicChain, human_arm
from asmm.kinematics import mirror_chain


@pytest.mark.parametrize("side", ["right", "left"])
@pytest.mark.parametrize("seed", range(5))
def test_jacobian_matches_finite_differences(side, seed):
    arm = human_arm(side=side)
    _assert_jacobian_exact(arm, arm.random_configurations(4, seed), atol=1e-8)


def _assert_jacobian_exact(chain, q, atol):
    """The analytic Jacobian of ``chain`` at ``q`` (n, n_dof) against central differences of ``forward``."""
    jac = chain.jacobian(q)
    h = 1e-6
    for i in range(chain.n_dof):
        dq = np.zeros(chain.n_dof)
        dq[i] = h
        fd = (chain.forward(q + dq) - chain.forward(q - dq)) / (2 * h)
        np.testing.assert_allclose(jac[:, :, i], fd, atol=atol)


def test_forward_is_batched_and_single():
    arm = human_arm()
    q = arm.random_configurations(6, 0)
    batch = arm.forward(q)
    assert batch.shape == (6, 3)
    np.testing.assert_allclose(arm.forward(q[2]), batch[2])
    frames = arm.frames(q)
    assert frames.shape == (6, 7, 4, 4)
    pts = arm.joint_positions(q)
    np.testing.assert_allclose(pts[:, -1], batch)
    # rotation parts are orthonormal
    R = frames[..., :3, :3]
    np.testing.assert_allclose(R @ np.swapaxes(R, -1, -2), np.broadcast_to(np.eye(3), R.shape), atol=1e-12)


def test_arm_segment_lengths_follow_height():
    arm = human_arm(height=2.0)
    pts = arm.joint_positions(np.zeros(7))
    shoulder, elbow, wrist, tip = pts[0], pts[3], pts[5], pts[7]
    assert np.linalg.norm(elbow - shoulder) == pytest.approx(0.186 * 2.0)
    assert np.linalg.norm(wrist - elbow) == pytest.approx(0.146 * 2.0)
    assert np.linalg.norm(tip - wrist) == pytest.approx(0.108 * 2.0)
    assert shoulder[2] == pytest.approx(0.818 * 2.0)


def test_flexion_brings_the_arm_forward():
    arm = human_arm()
    q = np.zeros(7)
    q[0] = np.pi / 2
    tip = arm.forward(q) - arm.base[:3, 3]
    assert tip[1] == pytest.approx(0.44 * 1.75)  # pointing forward, full arm length
    q = np.zeros(7)
    q[1] = np.pi / 2  # abduction: sideways, to the right for the right arm
    assert (arm.forward(q) - arm.base[:3, 3])[0] > 0.7


def test_left_arm_is_the_mirror_image():
    right, left = human_arm(side="right"), human_arm(side="left")
    q = right.random_configurations(10, 1)
    np.testing.assert_allclose(left.forward(q), right.forward(q) * [-1, 1, 1], atol=1e-12)
    np.testing.assert_allclose(left.lower, right.lower)
    back = mirror_chain(left, "again")
    np.testing.assert_allclose(back.forward(q), right.forward(q), atol=1e-12)


def test_chain_rejects_bad_definitions():
    with pytest.raises(InvalidInputError, match="lower must be < upper"):
        KinematicChain(axes=[[0, 0, 1]], offsets=[[0, 0, 0]], lower=[1.0], upper=[0.0])
    with pytest.raises(InvalidInputError, match="offsets must have shape"):
        KinematicChain(axes=[[0, 0, 1]], offsets=[[0, 0]], lower=[0.0], upper=[1.0])
    with pytest.raises(InvalidInputError, match="non-zero"):
        KinematicChain(axes=[[0, 0, 0]], offsets=[[0, 0, 0]], lower=[0.0], upper=[1.0])


def test_forward_rejects_bad_q():
    arm = human_arm()
    with pytest.raises(InvalidInputError, match=r"q must have shape \(7,\) or \(n, 7\), got \(3,\)"):
        arm.forward([0.0, 0.0, 0.0])
    with pytest.raises(InvalidInputError, match="finite"):
        arm.forward(np.full(7, np.nan))
    with pytest.raises(InvalidInputError, match="side"):
        human_arm(side="middle")


def _planar(q):
    c = np.cumsum(q, axis=1)
    return np.stack([np.cos(c).sum(1), np.sin(c).sum(1), np.zeros(len(q))], axis=1)


def test_black_box_chain():
    chain = BlackBoxChain(_planar, lower=[-2, -2, -2], upper=[2, 2, 2])
    assert chain.n_dof == 3 and not chain.has_jacobian
    np.testing.assert_allclose(chain.forward([0, 0, 0]), [3, 0, 0])
    with pytest.raises(InvalidInputError, match=r"shape \(n, 3\)"):
        BlackBoxChain(lambda q: q, lower=[-1, -1], upper=[1, 1])
    with pytest.raises(InvalidInputError, match="callable"):
        BlackBoxChain(3, lower=[-1], upper=[1])


def _rotation(rpy):
    """URDF's fixed-axis roll, pitch, yaw: Rz(yaw) Ry(pitch) Rx(roll)."""
    from asmm.kinematics.chain import rotation_matrices

    r, p, y = rpy
    x, yy, z = np.eye(3)
    return rotation_matrices(z, y) @ rotation_matrices(yy, p) @ rotation_matrices(x, r)


def _robot_like_chain():
    rng = np.random.default_rng(4)
    n = 6
    return KinematicChain(
        axes=rng.normal(size=(n, 3)), offsets=rng.uniform(-0.2, 0.2, size=(n, 3)),
        lower=np.full(n, -2.0), upper=np.full(n, 2.0), tool_offset=[0.05, 0.0, 0.1],
        origin_rotations=[_rotation(rpy) for rpy in rng.uniform(-np.pi, np.pi, size=(n, 3))],
        joint_types=("revolute", "revolute", "prismatic", "revolute", "revolute", "revolute"),
    )


def test_origin_rotations_and_a_prismatic_joint_keep_the_jacobian_exact():
    chain = _robot_like_chain()
    _assert_jacobian_exact(chain, np.random.default_rng(5).uniform(-1.5, 1.5, size=(10, chain.n_dof)), atol=1e-7)


def test_origin_rotation_turns_the_joint_frame():
    # a joint about z whose frame is turned 90 deg about x turns about the parent's -y
    turn = _rotation([np.pi / 2, 0.0, 0.0])
    chain = KinematicChain(axes=[[0, 0, 1]], offsets=[[0, 0, 0]], lower=[-3], upper=[3], tool_offset=[1, 0, 0],
                           origin_rotations=[turn])
    np.testing.assert_allclose(chain.forward([np.pi / 2]), [0.0, 0.0, 1.0], atol=1e-12)
    slide = KinematicChain(axes=[[0, 0, 1]], offsets=[[0, 0, 0.5]], lower=[0], upper=[1], joint_types=("prismatic",))
    np.testing.assert_allclose(slide.forward([0.25]), [0.0, 0.0, 0.75], atol=1e-12)


def test_bad_origins_and_joint_types_are_refused():
    with pytest.raises(InvalidInputError, match="origin_rotations must be rotation matrices"):
        KinematicChain(axes=[[0, 0, 1]], offsets=[[0, 0, 0]], lower=[-1], upper=[1], origin_rotations=[2 * np.eye(3)])
    with pytest.raises(InvalidInputError, match="joint_types"):
        KinematicChain(axes=[[0, 0, 1]], offsets=[[0, 0, 0]], lower=[-1], upper=[1], joint_types=("ball",))


def _planar(q):
    c = np.cumsum(q, axis=1)
    return np.stack([np.cos(c).sum(1), np.sin(c).sum(1), 0 * c[:, 0]], axis=1)


def test_black_box_limits_as_pairs_and_continuous_joints():
    chain = BlackBoxChain(_planar, [[-1.0, 1.0], [-np.inf, np.inf], [0.0, np.inf]])
    np.testing.assert_allclose(chain.lower, [-1.0, -np.pi, 0.0])
    np.testing.assert_allclose(chain.upper, [1.0, np.pi, 2 * np.pi])
    with pytest.raises(InvalidInputError, match=r"shape \(n_dof, 2\)"):
        BlackBoxChain(_planar, [-1.0, -1.0, -1.0])
    with pytest.raises(InvalidInputError, match="NaN"):
        BlackBoxChain(_planar, [-1.0, np.nan], [1.0, 1.0])


def test_a_forward_of_one_configuration_is_named_and_can_be_looped():
    def one(q):  # takes (n_dof,), returns (3,)
        return _planar(np.asarray(q)[None])[0]

    with pytest.raises(InvalidInputError, match="batched=False"):
        BlackBoxChain(one, [-1, -1], [1, 1])

    def fails(q):
        return [np.cos(q[0]) + np.cos(q[0] + q[1]), 0.0, 0.0]  # a scalar maths function on a row

    with pytest.raises(InvalidInputError, match="batched=False"):
        BlackBoxChain(lambda q: float(q), [-1, -1], [1, 1])
    chain = BlackBoxChain(one, [-1, -1], [1, 1], batched=False)
    np.testing.assert_allclose(chain.forward(np.zeros((4, 2))), [[2.0, 0.0, 0.0]] * 4)
    assert BlackBoxChain(fails, [-1, -1], [1, 1], batched=False).forward([0.0, 0.0])[0] == pytest.approx(2.0)


def test_a_few_configurations_give_the_frames_of_a_batch():
    # up to a few rows, the frames come from one product of local transforms a joint; beyond, joint by joint
    arm = human_arm()
    turned = KinematicChain(axes=[[0, 0, 1], [1, 0, 0], [0, 1, 0]], offsets=[[0, 0, 0.1], [0.2, 0, 0], [0, 0.3, 0]],
                            lower=[-1, -1, 0], upper=[1, 1, 0.5], joint_types=("revolute", "prismatic", "revolute"),
                            origin_rotations=[np.eye(3), [[0, -1, 0], [1, 0, 0], [0, 0, 1]], np.eye(3)])
    rng = np.random.default_rng(3)
    for chain in (arm, turned):
        q = rng.uniform(chain.lower, chain.upper, size=(40, chain.n_dof))
        batch = chain.frames(q)
        for n in (1, 2, 8):
            np.testing.assert_allclose(chain.frames(q[:n]), batch[:n], rtol=0, atol=1e-15)
        np.testing.assert_allclose(chain.frames(q[5]), batch[5], rtol=0, atol=1e-15)
    # the arm's joints have no turned origins: both ways are the same arithmetic, to the bit
    q = rng.uniform(arm.lower, arm.upper, size=(40, 7))
    assert np.array_equal(arm.frames(q[:3]), arm.frames(q)[:3])
