import zipfile

import numpy as np
import pytest

from asmm import InvalidInputError, ModelFileError, human_arm
from asmm.control import ASMMMap, LearningSettings, learn_asmm_map


@pytest.fixture(scope="module")
def small_map():
    return learn_asmm_map(human_arm(), LearningSettings(n_samples=300), rng=0)


def test_round_trip(tmp_path, small_map):
    path = small_map.save(tmp_path / "arm.npz")
    loaded = ASMMMap.load(path)
    np.testing.assert_array_equal(loaded.inputs, small_map.inputs)
    np.testing.assert_array_equal(loaded.outputs, small_map.outputs)
    assert loaded.settings == small_map.settings
    q = np.random.default_rng(0).normal(size=(5, 10))
    np.testing.assert_array_equal(loaded.regressor().predict(q), small_map.regressor().predict(q))
    with np.load(path, allow_pickle=False) as data:  # readable without pickles
        assert set(data.files) == {"inputs", "outputs", "lower", "upper", "metadata"}
    assert not list(tmp_path.glob(".*tmp"))  # no temporary file left behind


def test_truncated_file(tmp_path, small_map):
    path = small_map.save(tmp_path / "arm.npz")
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(ModelFileError, match="truncated or not an asmm map"):
        ASMMMap.load(path)


def test_altered_file(tmp_path, small_map):
    path = small_map.save(tmp_path / "arm.npz")
    with np.load(path, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    arrays["outputs"] = arrays["outputs"] + 1e-3
    np.savez(path, **arrays)
    with pytest.raises(ModelFileError, match="altered"):
        ASMMMap.load(path)


def test_not_a_map_and_missing(tmp_path):
    other = tmp_path / "other.npz"
    np.savez(other, a=np.zeros(3))
    with pytest.raises(ModelFileError, match="missing"):
        ASMMMap.load(other)
    with pytest.raises(ModelFileError, match="does not exist"):
        ASMMMap.load(tmp_path / "nothing.npz")
    text = tmp_path / "text.npz"
    text.write_text("hello")
    with pytest.raises(ModelFileError, match="truncated or not an asmm map"):
        ASMMMap.load(text)


def test_a_failed_save_keeps_the_old_file(tmp_path, small_map, monkeypatch):
    path = small_map.save(tmp_path / "arm.npz")
    before = path.read_bytes()

    def boom(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(np, "savez_compressed", boom)
    with pytest.raises(OSError, match="disk full"):
        small_map.save(path)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["arm.npz"]
    assert zipfile.is_zipfile(path)


def _rewrite_metadata(path, change, seal=True):
    """Rewrite a map file's metadata JSON through ``change(meta)``, with its checksum made again (``seal``)."""
    import json

    from asmm.control.learned_map import _digest

    with np.load(path, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    meta = json.loads(str(arrays.pop("metadata")[()]))
    change(meta)
    if seal:
        version = meta.get("format_version")
        meta["sha256"] = _digest(arrays, meta if isinstance(version, int) and version >= 3 else None)
    np.savez_compressed(path, metadata=np.array(json.dumps(meta)), **arrays)


def test_every_setting_round_trips_into_the_rebuilt_regressor(tmp_path):
    settings = LearningSettings(n_samples=200, n_neighbors=12, bandwidth=0.7, joint_weight=0.5, direction_weight=3.0,
                                epsilon=0.05, step=0.02, batch_size=64)
    learned = learn_asmm_map(human_arm(), settings, rng=1)
    loaded = ASMMMap.load(learned.save(tmp_path / "arm.npz"))
    assert loaded.settings == settings  # every field, the dataclass stored whole
    assert loaded.n_candidates == learned.n_candidates >= 200
    model = loaded.regressor()
    assert model.n_neighbors == 12 and model.bandwidth == 0.7
    np.testing.assert_array_equal(model.feature_weights, np.r_[np.full(7, 0.5), np.full(3, 3.0)])
    assert loaded.regressor(50, n_neighbors=5).n_neighbors == 5  # overrides


def test_a_format_1_file_loads_when_asked(tmp_path, small_map):
    path = small_map.save(tmp_path / "arm.npz")

    def as_version_1(meta):
        meta["format_version"] = 1
        meta["settings"]["n_candidates"] = meta.pop("n_candidates")

    _rewrite_metadata(path, as_version_1)
    with pytest.raises(ModelFileError, match="format version 1, whose checksum covers the arrays only"):
        ASMMMap.load(path)
    loaded = ASMMMap.load(path, allow_old=True)
    assert loaded.settings == small_map.settings and loaded.n_candidates == small_map.n_candidates


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda m: m.update(format_version=99), r"format_version 99, expected one of \[1, 2, 3\]: learn the map again"),
        (lambda m: m["settings"].update(n_neighbors=0), "inconsistent: n_neighbors must be >= 1, got 0"),
        (lambda m: m["settings"].update(bandwidth="x"), "inconsistent: bandwidth must be a real number, got 'x'"),
        (lambda m: m["settings"].update(colour="red"), r"inconsistent: settings must have only the keys .*got \['colour'\]"),
        (lambda m: m.update(settings=[1, 2]), "inconsistent: settings must be a dictionary"),
        (lambda m: m.update(n_candidates=-1), "inconsistent: n_candidates must be >= 0, got -1"),
    ],
)
def test_bad_settings_in_a_file_are_refused(tmp_path, small_map, change, message):
    path = small_map.save(tmp_path / "arm.npz")
    _rewrite_metadata(path, change)
    with pytest.raises(ModelFileError, match=message):
        ASMMMap.load(path)


def test_joint_names_travel_with_the_map_and_guard_it(tmp_path):
    from asmm import KinematicChain
    from asmm.control import LearningSettings, learn_asmm_map
    from asmm.control.direction import LearnedDirection

    def chain(names):
        return KinematicChain(axes=[[0, 0, 1], [0, 1, 0]], offsets=[[0, 0, 0], [0, 0, 1]], lower=[-1, -1],
                              upper=[1, 1], tool_offset=[0, 0, 1], joint_names=names)

    learned = learn_asmm_map(chain(("yaw", "pitch")), LearningSettings(n_samples=100), rng=0)
    again = ASMMMap.load(learned.save(tmp_path / "m.npz"))
    assert again.joint_names == ("yaw", "pitch")
    LearnedDirection(chain(("yaw", "pitch")), again)  # the same joints: accepted
    with pytest.raises(InvalidInputError, match="joints of"):
        LearnedDirection(chain(("pitch", "yaw")), again)


def test_edited_metadata_without_a_new_checksum_is_altered(tmp_path, small_map):
    path = small_map.save(tmp_path / "arm.npz")
    _rewrite_metadata(path, lambda m: m["settings"].update(n_neighbors=41), seal=False)
    with pytest.raises(ModelFileError, match="altered: its checksum does not match its contents"):
        ASMMMap.load(path)


def test_a_map_whose_joint_factors_do_not_match_its_joints_is_refused():
    import dataclasses

    from asmm.control import ASMMMap, LearningSettings
    from asmm.errors import InvalidInputError

    rng = np.random.default_rng(0)
    good = dict(inputs=rng.normal(size=(50, 10)), outputs=rng.normal(size=(50, 7)), lower=-np.ones(7), upper=np.ones(7))
    settings = LearningSettings(n_samples=50, n_neighbors=5)
    ASMMMap(**good, settings=dataclasses.replace(settings, joint_scale=(1.0,) * 7))
    with pytest.raises(InvalidInputError, match="joint_scale must have 7 factors"):
        ASMMMap(**good, settings=dataclasses.replace(settings, joint_scale=(0.0,)))


def test_a_map_of_a_robot_refuses_the_robot_changed_since(tmp_path):
    # yourdfpy is the optional asmm[urdf] extra, in the test extra that .ci/run installs: skipped only where it was not installed
    pytest.importorskip("yourdfpy")
    from dataclasses import replace

    from asmm.errors import ModelFileError
    from asmm.character.arm import human_arm
    from asmm.kinematics.urdf import load_urdf, write_urdf

    path = write_urdf(human_arm(), tmp_path / "robot.urdf")
    robot = load_urdf(path, tip="tip")
    learned = learn_asmm_map(robot, LearningSettings(n_samples=200), rng=0)
    assert learned.chain_source["geometry"] == robot.geometry_digest()
    saved = learned.save(tmp_path / "robot.npz")
    again = ASMMMap.load(saved)
    assert again.chain(saved).geometry_digest() == robot.geometry_digest() and again.mismatch(robot) is None
    write_urdf(replace(human_arm(), offsets=2.0 * human_arm().offsets), path)  # the robot's links doubled after learning
    with pytest.raises(ModelFileError, match="has changed since the map was learned"):
        again.chain(saved)
    assert "has changed since the map was learned" in again.mismatch(load_urdf(path, tip="tip"))
