import zipfile

import numpy as np
import pytest

from asmm import ModelFileError, human_arm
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
