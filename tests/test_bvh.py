"""BVH export, read back with the independent reader bvhio."""

import warnings

import numpy as np
import pytest

# an optional extra (asmm[urdf]/asmm[live]/bvhio), in the test extra that .ci/run installs: skipped only where it was not installed
bvhio = pytest.importorskip("bvhio")
glm = pytest.importorskip("glm")

import asmm.export.bvh as bvh_module  # noqa: E402
from asmm.errors import InvalidInputError  # noqa: E402
from asmm.export import write_bvh  # noqa: E402
from asmm.character.body import Character  # noqa: E402
from asmm.motion import Motion  # noqa: E402

T = 30
DT = 0.04
SCALE = 100.0
#: BVH (Y up, facing +Z) from asmm world (x right, y forward, z up), as documented by the module.
C = np.array([[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]])


def random_motion(seed=0, n=T):
    character = Character()
    rng = np.random.default_rng(seed)
    q = {name: chain.random_configurations(n, rng) for name, chain in character.chains.items()}
    return Motion(character, np.arange(n) * DT, q)


def rest_motion(n=2):
    character = Character()
    return Motion(character, np.arange(n) * DT, character_zero_angles(character, n))


def character_zero_angles(character, n):
    return {name: np.zeros((n, chain.n_dof)) for name, chain in character.chains.items()}


def to_world(v):
    """A BVH vector (glm or array) back to asmm world metres."""
    return C.T @ np.asarray(list(v), dtype=float) / SCALE


def bvh_joints(joint, parent=None):
    """(BvhJoint, parent name) pairs in file order."""
    out = [(joint, parent)]
    for child in joint.Children:
        out.extend(bvh_joints(child, joint.Name))
    return out


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    motion = random_motion()
    path = write_bvh(motion, tmp_path_factory.mktemp("bvh") / "random.bvh", scale=SCALE)
    return motion, path


def test_writes_the_skeleton_and_timing(written):
    motion, path = written
    assert path.is_file()
    container = bvhio.readAsBvh(str(path))
    assert container.FrameCount == T
    assert container.FrameTime == pytest.approx(DT, abs=1e-9)
    joints = bvh_joints(container.Root)
    assert {j.Name: parent for j, parent in joints} == {b.name: b.parent for b in motion.character.bones}
    assert len(joints) == len(motion.character.bones)
    assert container.Root.Name == "hips"
    assert container.Root.Channels == ["Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation"]
    assert all(j.Channels == ["Zrotation", "Xrotation", "Yrotation"] for j, parent in joints[1:])
    assert all(len(j.Keyframes) == T for j, _ in joints)


def test_joint_positions_match_forward_kinematics(written):
    motion, path = written
    frames = motion.bone_frames()
    root = bvhio.readAsHierarchy(str(path))
    for frame in (0, 1, 13, T - 1):
        root.loadPose(frame)
        for joint, _, _ in root.layout():
            got = to_world(joint.PositionWorld)
            np.testing.assert_allclose(got, frames[joint.Name][frame, :3, 3], atol=1e-6, err_msg=joint.Name)


def test_channel_rotations_follow_the_documented_convention(written):
    # bvhio turns "Zrotation Xrotation Yrotation" into the intrinsic product Rz Rx Ry itself; compare its
    # matrices with C (Q_parent^T Q) C^T, Q = R R0^T computed here from the bone frames.
    motion, path = written
    character = motion.character
    frames = motion.bone_frames()
    rest = character.rest_bone_frames()
    delta = {b.name: frames[b.name][:, :3, :3] @ rest[b.name][:3, :3].T for b in character.bones}
    parents = {b.name: b.parent for b in character.bones}
    container = bvhio.readAsBvh(str(path))
    for joint, parent in bvh_joints(container.Root):
        for frame in (0, 17):
            local = delta[joint.Name][frame]
            if parent is not None:
                local = delta[parents[joint.Name]][frame].T @ local
            got = np.array(glm.mat3_cast(joint.Keyframes[frame].Rotation), dtype=float)
            np.testing.assert_allclose(got, C @ local @ C.T, atol=1e-6, err_msg=joint.Name)


def test_end_sites_are_the_limb_tips(written):
    motion, path = written
    character = motion.character
    container = bvhio.readAsBvh(str(path))
    ends = {b.name for b in character.bones if b.end is not None}
    tips = {}
    for frame in (0, 22):
        # BVH forward kinematics from bvhio's parsed offsets and rotations.
        world = {}
        for joint, parent in bvh_joints(container.Root):
            key = joint.Keyframes[frame]
            rotation = np.array(glm.mat3_cast(key.Rotation), dtype=float)
            if parent is None:
                position = np.array(list(key.Position), dtype=float)
            else:
                p_rot, p_pos = world[parent]
                position = p_pos + p_rot @ np.array(list(joint.Offset), dtype=float)
                rotation = p_rot @ rotation
            world[joint.Name] = (rotation, position)
            if joint.Name in ends:
                tips[joint.Name] = to_world(position + rotation @ np.array(list(joint.EndSite), dtype=float))
        for name, chain in character.chains.items():
            if name.endswith("_arm"):
                continue
            np.testing.assert_allclose(tips[f"{name}3"], motion.end_points(name)[frame], atol=1e-6, err_msg=name)
        np.testing.assert_allclose(tips["neck"], [0.0, 0.0, character.landmark("head_top")], atol=1e-6)


def test_rest_pose_stands_y_up_facing_plus_z(tmp_path):
    container = bvhio.readAsBvh(str(write_bvh(rest_motion(), tmp_path / "rest.bvh")))
    root = bvhio.readAsHierarchy(str(tmp_path / "rest.bvh")).loadPose(0)
    positions = {j.Name: np.array(list(j.PositionWorld)) for j, _, _ in root.layout()}
    assert positions["neck"][1] > positions["hips"][1] > 80.0  # Y up, centimetres
    assert positions["right_shoulder"][0] < 0 < positions["left_shoulder"][0]  # right hand side is -X
    assert positions["right_thumb3"][2] > positions["right_little3"][2]  # thumbs point forward, +Z
    np.testing.assert_allclose(container.Root.Offset, [0.0, 0.53 * 175.0, 0.0], atol=1e-6)
    frame = [float(x) for x in (tmp_path / "rest.bvh").read_text().splitlines()[-1].split()]
    np.testing.assert_allclose(frame[3:], 0.0, atol=1e-9)


def test_gimbal_lock_and_wrapping_angles_still_round_trip(tmp_path):
    character = Character()
    n = 5
    q = character_zero_angles(character, n)
    q["right_arm"][:, 0] = np.radians([88.0, 90.0, 92.0, 90.0, 150.0])  # shoulder flexion through 90 deg
    q["left_arm"][:, 0] = np.radians([170.0, 178.0, 179.0, 180.0, 175.0])
    q["left_arm"][:, 1] = np.radians([170.0, 178.0, 179.0, 180.0, 175.0])
    motion = Motion(character, np.arange(n) * DT, q)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        path = write_bvh(motion, tmp_path / "lock.bvh")
    frames = motion.bone_frames()
    root = bvhio.readAsHierarchy(str(path))
    for frame in range(n):
        root.loadPose(frame)
        for joint, _, _ in root.layout():
            np.testing.assert_allclose(to_world(joint.PositionWorld), frames[joint.Name][frame, :3, 3], atol=1e-6)
    data = np.loadtxt(path, skiprows=path.read_text().splitlines().index("MOTION") + 3)
    assert np.all(np.abs(np.diff(data[:, 3:], axis=0)) < 180.0)


def test_scale_sets_the_length_unit(tmp_path):
    motion = random_motion(seed=3, n=4)
    root = bvhio.readAsHierarchy(str(write_bvh(motion, tmp_path / "m.bvh", scale=1.0)))
    root.loadPose(2)
    wrist = root.filter("right_wrist", isEqual=True)[0]
    np.testing.assert_allclose(C.T @ np.array(list(wrist.PositionWorld)), motion.bone_frames()["right_wrist"][2, :3, 3],
                               atol=1e-6)


def test_a_long_motion_has_every_channel_on_each_line(tmp_path):
    motion = random_motion(seed=1, n=1000)
    write_bvh(motion, tmp_path / "long.bvh")
    assert len((tmp_path / "long.bvh").read_text().splitlines()[-1].split()) == 6 + 3 * (len(motion.character.bones) - 1)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"motion": "not a motion"}, "motion must be a Motion"),
        ({"scale": 0.0}, "scale must be > 0"),
        ({"scale": -1.0}, "scale must be > 0"),
        ({"scale": float("nan")}, "scale must be finite"),
        ({"scale": "100"}, "scale must be a real number"),
        ({"path": None}, "path must be a file path"),
    ],
)
def test_bad_input_is_refused(tmp_path, kwargs, match):
    args = {"motion": random_motion(n=2), "path": tmp_path / "x.bvh", "scale": SCALE} | kwargs
    with pytest.raises(InvalidInputError, match=match):
        write_bvh(args["motion"], args["path"], scale=args["scale"])
    assert list(tmp_path.iterdir()) == []


def test_uneven_sampling_is_refused(tmp_path):
    character = Character()
    motion = Motion(character, [0.0, 0.04, 0.1], character_zero_angles(character, 3))
    with pytest.raises(InvalidInputError, match="evenly spaced"):
        write_bvh(motion, tmp_path / "x.bvh")
    assert list(tmp_path.iterdir()) == []


def test_single_sample_motion_is_written(tmp_path):
    container = bvhio.readAsBvh(str(write_bvh(rest_motion(n=1), tmp_path / "one.bvh")))
    assert container.FrameCount == 1 and container.FrameTime > 0


def test_missing_directory_raises_and_writes_nothing(tmp_path):
    with pytest.raises(InvalidInputError, match="existing directory"):
        write_bvh(random_motion(n=2), tmp_path / "missing" / "x.bvh")
    assert list(tmp_path.iterdir()) == []


def test_failed_write_leaves_an_existing_file_intact(tmp_path, monkeypatch):
    path = tmp_path / "x.bvh"
    path.write_text("previous content")

    def fail(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(bvh_module.np, "savetxt", fail)
    with pytest.raises(OSError, match="disk full"):
        write_bvh(random_motion(n=2), path)
    assert path.read_text() == "previous content"
    assert [p.name for p in tmp_path.iterdir()] == ["x.bvh"]
