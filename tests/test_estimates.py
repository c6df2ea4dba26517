"""asmm.estimates: the costs of the commands' work, and the limits that ask for --yes."""

import pytest

from asmm import estimates
from asmm.errors import InvalidInputError


def test_the_learning_estimate_grows_with_the_samples():
    small, big = estimates.learning_estimate(20_000), estimates.learning_estimate(estimates.BIG_SAMPLES + 1)
    assert small.seconds == pytest.approx(8.0) and small.bytes == 20_000 * estimates.BYTES_PER_SAMPLE
    assert not small.big and big.big
    assert estimates.learning_estimate(0).seconds == 0.0
    with pytest.raises(InvalidInputError, match="n_samples must be >= 0"):
        estimates.learning_estimate(-1)


def test_the_reaching_estimate_and_the_words_of_sizes_and_durations():
    assert estimates.reaching_seconds(1000) == pytest.approx(1000 * estimates.SECONDS_PER_REACH)
    with pytest.raises(InvalidInputError, match="n_reaches must be an integer"):
        estimates.reaching_seconds(2.5)
    assert [estimates.format_bytes(n) for n in (12, 3_100, 2_600_000, 1.2e9)] == ["12 bytes", "3.1 kB", "2.6 MB", "1.2 GB"]
    assert [estimates.format_duration(s) for s in (0.2, 42, 720, 7800)] == ["1 s", "42 s", "12 min", "2 h 10 min"]


def test_the_render_estimate_counts_frames_and_refuses_a_bad_duration():
    estimate = estimates.render_estimate(2.0, 25, (540, 720), gif=False)
    assert estimate.frames == 51 and estimate.memory == 0 and estimate.seconds > 0
    assert estimates.render_estimate(2.0, 25, (540, 720)).memory > 0  # the GIF's frames in memory
    assert "51 frames of 540x720 px" in estimate.describe()
    with pytest.raises(InvalidInputError, match="duration must be a finite number of seconds >= 0"):
        estimates.render_estimate(-1.0)


def test_the_machine_memory_is_a_number_of_bytes_or_none():
    memory = estimates.machine_memory()
    assert memory is None or memory > 0
