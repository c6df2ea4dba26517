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
    assert learned.chain_source == {**chain.source, "geometry": chain.geometry_digest()}  # and its geometry, to refuse a changed robot
    again = learned.chain(tmp_path / "m.npz")
    np.testing.assert_array_equal(again.forward(np.zeros(7)), chain.forward(np.zeros(7)))
    assert learn_asmm_map(human_arm(), LearningSettings(n_samples=100), rng=0).chain() is None
    with pytest.raises(InvalidInputError, match="chain_source must be None or"):
        ASMMMap(learned.inputs, learned.outputs, learned.lower, learned.upper, chain_source={"urdf": 3})


# --- hostile files: each is refused quickly with a short, printable message naming what is at fault ---

LIMIT = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'


def _joint(name, parent, child, kind="revolute", inner=LIMIT):
    return f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>{inner}</joint>'


def _write(tmp_path, joints, links, file="robot.urdf"):
    path = tmp_path / file
    path.write_text('<robot name="r">' + "".join(f'<link name="{link}"/>' for link in links) + "".join(joints)
                    + "</robot>", encoding="utf-8")
    return path


def _two_links(tmp_path, inner=LIMIT, kind="revolute", name="A"):
    """The template: links l1 and l2 and one joint between them."""
    return _write(tmp_path, [_joint(name, "l1", "l2", kind, inner)], ["l1", "l2"])


def _serial(tmp_path, n, file="serial.urdf"):
    return _write(tmp_path, [_joint(f"j{i}", f"l{i}", f"l{i + 1}") for i in range(n)], [f"l{i}" for i in range(n + 1)],
                  file)


def _refusals(cases, timeout=60):
    """``(error type, message, seconds)`` of ``load_urdf(path, tip)`` for each case, run in a subprocess.

    A file that makes the reader hang fails the test on the timeout instead of hanging it.
    """
    import json
    import subprocess
    import sys

    code = """if True:
        import json, sys, time
        from asmm import load_urdf
        for path, tip in json.loads(sys.argv[1]):
            start = time.perf_counter()
            try:
                load_urdf(path, tip=tip)
                kind, message = None, ""
            except Exception as error:
                kind, message = type(error).__name__, str(error)
            print(json.dumps([kind, message, time.perf_counter() - start]))
    """
    done = subprocess.run([sys.executable, "-c", code, json.dumps([[str(p), t] for p, t in cases])],
                          capture_output=True, text=True, timeout=timeout, check=True)
    return [json.loads(line) for line in done.stdout.splitlines()]


def test_the_hostile_file_template_loads(tmp_path):
    chain = load_urdf(_two_links(tmp_path), tip="l2")
    assert chain.n_dof == 1 and chain.joint_names == ("A",)


def test_joint_cycles_are_refused_quickly_naming_their_links(tmp_path):
    two = _write(tmp_path, [_joint("A", "l1", "l2"), _joint("B", "l2", "l1")], ["l1", "l2"], "two.urdf")
    three = _write(tmp_path, [_joint("A", "l1", "l2"), _joint("B", "l2", "l3"), _joint("C", "l3", "l1")],
                   ["l1", "l2", "l3"], "three.urdf")
    rooted = _write(tmp_path, [_joint("R", "root", "l1"), _joint("A", "l1", "l2"), _joint("B", "l2", "l1")],
                    ["root", "l1", "l2"], "rooted.urdf")
    found = _refusals([(two, "l2"), (three, "l3"), (rooted, "l2"), (rooted, "l1")])
    for kind, message, seconds in found:
        assert kind == "InvalidInputError" and seconds < 5, (kind, message, seconds)
    assert "must form a tree, got a cycle of 2 links" in found[0][1] and "'l1' -> 'l2' -> 'l1'" in found[0][1]
    assert "cycle of 3 links" in found[1][1] and all(f"'l{i}'" in found[1][1] for i in (1, 2, 3))
    for _, message, _ in found[2:]:  # a cycle hung on a root gives a link two parents
        assert "link 'l1' of '" in message and "rooted.urdf'" in message
        assert "must be the child of one joint" in message and "'R' and 'B'" in message
    with pytest.raises(InvalidInputError, match="cycle of 2 links"):  # and in this process
        load_urdf(two, tip="l1", base="l2")


@pytest.mark.parametrize("kind, inner, words", [
    ("revolute", '<limit lower="-1e308" upper="1e308"/>', "<limit> lower and upper must be finite numbers of magnitude "
                                                           "at most 100 rad"),
    ("revolute", '<limit lower="-1" upper="inf"/>', "<limit> lower and upper must be finite"),
    ("revolute", '<limit lower="nan" upper="1"/>', "<limit> lower and upper must be finite"),
    ("continuous", '<limit lower="nan" upper="nan"/>', "<limit> lower and upper must be finite"),
    ("prismatic", '<limit lower="0" upper="1000"/>', "<limit> lower and upper must be finite numbers of magnitude "
                                                      "at most 100 m"),
    ("revolute", '<origin xyz="1e300 0 0"/>' + LIMIT, "<origin> xyz must be finite numbers of magnitude at most 100 m"),
    ("fixed", '<origin xyz="0 0 -101"/>', "<origin> xyz must be finite numbers of magnitude at most 100 m"),
    ("revolute", '<origin xyz="0 nan 0"/>' + LIMIT, "<origin> xyz must be finite"),
    ("revolute", '<origin xyz="0 0 0" rpy="0 inf 0"/>' + LIMIT, "<origin> rpy must be finite"),
    ("revolute", '<axis xyz="0 nan 1"/>' + LIMIT, "<axis> xyz must be finite"),
    ("revolute", '<axis xyz="0 0 0"/>' + LIMIT, "<axis> xyz must be 3 numbers, not all zero"),
])
def test_extreme_numbers_are_refused_naming_the_joint(tmp_path, kind, inner, words):
    if kind == "fixed":  # a fixed joint before the moving one
        path = _write(tmp_path, [_joint("F", "l0", "l1", "fixed", inner), _joint("A", "l1", "l2")], ["l0", "l1", "l2"])
    else:
        path = _two_links(tmp_path, inner, kind)
    with pytest.raises(InvalidInputError) as caught:
        load_urdf(path, tip="l2")
    message = str(caught.value)
    assert words in message and "robot.urdf'" in message
    assert f"joint {'F' if kind == 'fixed' else 'A'!r} of" in message


def test_large_but_real_numbers_are_kept(tmp_path):
    chain = load_urdf(_two_links(tmp_path, '<origin xyz="99 0 0" rpy="0 0 1e6"/><axis xyz="1e200 1e200 1e200"/>'
                                           '<limit lower="-99" upper="99"/>'), tip="l2")
    np.testing.assert_allclose(chain.axes[0], np.full(3, 3 ** -0.5))  # scaled before the norm: no overflow
    assert chain.offsets[0][0] == 99 and chain.upper[0] == 99


def test_moving_joints_file_size_and_tags_are_bounded(tmp_path):
    assert load_urdf(_serial(tmp_path, 32), tip="l32").n_dof == 32
    for n in (33, 125, 2000):
        with pytest.raises(InvalidInputError, match=f"at most 32 moving joints, got {n} between 'l0' and 'l{n}'"):
            load_urdf(_serial(tmp_path, n), tip=f"l{n}")
    big = tmp_path / "big.urdf"
    with open(big, "wb") as handle:
        handle.truncate(17 << 20)  # sparse: costs no disk
    with pytest.raises(InvalidInputError, match=r"at most 16,777,216 bytes, got '.*big.urdf' of more than 16,777,216 bytes \(17,825,792\)"):
        load_urdf(big, tip="l1")
    tags = tmp_path / "tags.urdf"
    tags.write_text("<robot name='r'><!--" + "<" * 100_000 + "--></robot>")
    with pytest.raises(InvalidInputError, match="at most 100000 tags, got 100003"):
        load_urdf(tags, tip="l1")


def test_a_misspelled_tip_lists_a_few_links_closest_first(tmp_path):
    path = _write(tmp_path, [], [f"link_{i}" for i in range(5000)] + ["forearm"])
    with pytest.raises(InvalidInputError) as caught:
        load_urdf(path, tip="forarm")
    message = str(caught.value)
    assert message.startswith("tip must be a link of") and "(5001 links: 'forearm', " in message
    assert message.count("'link_") == 19 and "and 4981 more), got 'forarm'" in message and len(message) < 1000


def test_names_in_messages_are_printable_and_short(tmp_path):
    long = "x" * 10_000
    path = _two_links(tmp_path, '<limit lower="nan" upper="1"/>', name="A\u202e\x85" + long)
    with pytest.raises(InvalidInputError) as caught:
        load_urdf(path, tip="l2")
    message = str(caught.value)
    assert message.isprintable() and len(message) < 400 and "'A\\u202e\\x85xxx" in message
    assert "... (10003 characters)" in message
    with pytest.raises(InvalidInputError) as caught:  # the caller's tip too
        load_urdf(path, tip="\x1b[2J" + long)
    assert str(caught.value).isprintable() and "\\x1b[2J" in str(caught.value) and len(str(caught.value)) < 400
    raw = tmp_path / "raw.urdf"  # a raw ESC is not XML: refused or read in recovery, but never shown raw
    raw.write_bytes(_two_links(tmp_path, '<limit lower="nan" upper="1"/>').read_bytes().replace(b'"A"', b'"A\x1b[31m"'))
    with pytest.raises(InvalidInputError) as caught:
        load_urdf(raw, tip="l2")
    assert str(caught.value).isprintable()


def test_only_regular_files_are_read(tmp_path):
    valid = _two_links(tmp_path)
    link = tmp_path / "link.urdf"
    link.symlink_to(valid)
    assert load_urdf(link, tip="l2").n_dof == 1  # a symbolic link to a regular file is followed
    with pytest.raises(InvalidInputError, match="path must be a regular file of at most 16,777,216 bytes, got a directory"):
        load_urdf(tmp_path, tip="l2")
    cases = []
    if hasattr(os, "mkfifo"):
        os.mkfifo(tmp_path / "fifo.urdf")  # opening it to read would block
        cases.append((tmp_path / "fifo.urdf", "a FIFO"))
    if os.path.exists("/dev/zero"):
        (tmp_path / "zero.urdf").symlink_to("/dev/zero")  # reading it would never end
        cases.append((tmp_path / "zero.urdf", "a character device"))
    for (kind, message, seconds), (_, words) in zip(_refusals([(p, "l2") for p, _ in cases]), cases):
        assert kind == "InvalidInputError" and f"must be a regular file of at most 16,777,216 bytes, got {words}" in message \
            and seconds < 5


def test_write_urdf_does_not_follow_a_symbolic_link(tmp_path):
    kept = tmp_path / "kept.txt"
    kept.write_text("mine")
    link = tmp_path / "arm.urdf"
    link.symlink_to(kept)
    with pytest.raises(InvalidInputError, match="symbolic link"):
        write_urdf(human_arm(), link)
    assert kept.read_text() == "mine"
    with pytest.raises(InvalidInputError, match="character device"):
        write_urdf(human_arm(), "/dev/null")
