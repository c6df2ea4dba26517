import numpy as np
import pytest

from asmm.character.arm import arm_wrist_chain, human_arm
from asmm.character.cache import CacheRepairWarning, cache_dir, cached_map, map_cache_path
from asmm.control import LearningSettings

SMALL = LearningSettings(n_samples=300, batch_size=128)


def test_cache_folder_follows_the_environment(monkeypatch, tmp_path):
    monkeypatch.delenv("ASMM_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache_dir() == tmp_path / "xdg" / "asmm"
    monkeypatch.setenv("ASMM_CACHE_DIR", str(tmp_path / "mine"))
    assert cache_dir() == tmp_path / "mine"
    assert cache_dir(tmp_path / "flag") == tmp_path / "flag"


def test_learned_once_then_reused(tmp_path):
    chain = arm_wrist_chain(human_arm())
    first, learned = cached_map(chain, SMALL, seed=3, folder=tmp_path)
    assert learned and map_cache_path(chain, SMALL, 3, tmp_path).is_file()
    again, learned_again = cached_map(chain, SMALL, seed=3, folder=tmp_path)
    assert not learned_again
    np.testing.assert_array_equal(first.inputs, again.inputs)
    _, other = cached_map(chain, SMALL, seed=4, folder=tmp_path)  # another seed is another map
    assert other
    left = arm_wrist_chain(human_arm(side="left"))
    assert map_cache_path(left, SMALL, 3, tmp_path) != map_cache_path(chain, SMALL, 3, tmp_path)


def test_a_damaged_cache_entry_is_learned_again(tmp_path):
    chain = arm_wrist_chain(human_arm())
    cached_map(chain, SMALL, seed=0, folder=tmp_path)
    path = map_cache_path(chain, SMALL, 0, tmp_path)
    path.write_bytes(path.read_bytes()[:100])
    with pytest.warns(CacheRepairWarning, match="moved to"):
        restored, learned = cached_map(chain, SMALL, seed=0, folder=tmp_path)
    assert learned and restored.n_samples == SMALL.n_samples
    assert len(list(tmp_path.glob("*.damaged-*.npz"))) == 1  # kept for the user to inspect
