"""Movement measures: path straightness, jerk against minimum jerk, speed profile, Fitts' law."""

import numpy as np
import pytest

from asmm.errors import InvalidInputError
from asmm.motion import quality as q

DT = 0.02


def padded(points, n=15):
    return np.concatenate([np.repeat(points[:1], n, axis=0), points, np.repeat(points[-1:], n, axis=0)])


@pytest.mark.parametrize("n", [21, 51, 101])
def test_a_minimum_jerk_movement_measures_as_one(n):
    start, end = np.array([0.1, 0.2, 1.0]), np.array([0.4, 0.3, 1.2])
    m = q.measure_movement(padded(q.minimum_jerk_path(start, end, n)), DT)
    assert m.path_ratio == pytest.approx(1.0) and m.largest_deviation == pytest.approx(0.0, abs=1e-12)
    assert m.jerk_gap == pytest.approx(0.0, abs=1e-6)
    assert m.peak_time == pytest.approx(0.5, abs=0.03)
    assert 0.2 < m.flat_share < 0.27
    assert m.distance == pytest.approx(np.linalg.norm(end - start), rel=0.01)


def test_a_curved_and_a_jerky_movement_measure_worse():
    start, end = np.zeros(3), np.array([0.3, 0.0, 0.0])
    line = q.minimum_jerk_path(start, end, 51)
    s = np.linspace(0.0, 1.0, 51)
    bow = line + np.outer(0.05 * np.sin(np.pi * (s**3 * (10 - 15 * s + 6 * s**2))), [0.0, 1.0, 0.0])
    curved = q.measure_movement(padded(bow), DT)
    assert curved.path_ratio > 1.05 and curved.largest_deviation == pytest.approx(0.05 / 0.3, rel=0.05)
    tremor = line + np.outer(0.002 * np.sin(2 * np.pi * 5.0 * s), [0.0, 0.0, 1.0])  # 5 Hz, 2 mm
    jerky = q.measure_movement(padded(tremor), DT)
    assert jerky.jerk_gap < -0.5 and jerky.path_ratio == pytest.approx(1.0, abs=0.02)
    # a step in speed: the filter leaves it jerkier than minimum jerk
    ramp = np.outer(np.linspace(0, 1, 51), end)
    assert q.measure_movement(padded(ramp), DT).jerk_gap < -1.0
    assert q.measure_movement(padded(ramp), DT).flat_share > 0.5


def test_the_dimensionless_jerk_does_not_depend_on_size_or_duration():
    a = q.log_dimensionless_jerk(padded(q.minimum_jerk_path(np.zeros(3), [0.1, 0, 0], 41)), DT)
    b = q.log_dimensionless_jerk(padded(q.minimum_jerk_path(np.zeros(3), [0.5, 0, 0], 41)), DT)
    assert a == pytest.approx(b, rel=1e-9)


def test_fitts_fit_recovers_a_line():
    d = np.array([0.02, 0.05, 0.1, 0.2, 0.4, 0.8])
    t = 0.3 + 0.12 * np.log2(2 * d / 0.02)
    slope, intercept, r2 = q.fitts_fit(d, t)
    assert slope == pytest.approx(0.12) and intercept == pytest.approx(0.3) and r2 == pytest.approx(1.0)
    with pytest.raises(InvalidInputError, match="at least 3"):
        q.fitts_fit([0.1, 0.2], [1.0, 1.1])
    with pytest.raises(InvalidInputError, match="distances must all be > 0"):
        q.fitts_fit([0.1, 0.0, 0.3], [1.0, 1.1, 1.2])


def test_bad_input_is_named():
    with pytest.raises(InvalidInputError, match="points"):
        q.path_ratio(np.zeros((4, 2)))
    with pytest.raises(InvalidInputError, match="closed path"):
        q.path_ratio(np.zeros((4, 3)))
    with pytest.raises(InvalidInputError, match="share"):
        q.movement_span([0.0, 1.0, 0.0], share=1.5)
    with pytest.raises(InvalidInputError, match="span"):
        q.log_dimensionless_jerk(np.random.default_rng(0).normal(size=(10, 3)), DT, span=(5, 2))
    assert q.measure_movement(np.zeros((20, 3)), DT) is None  # no movement
    from asmm.motion import TargetMark

    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(InvalidInputError, match="time_scale"):
            TargetMark("right_arm", 0.0, 1.0, np.zeros(3), time_scale=bad)


def test_power_law_fit_tells_the_two_thirds_law_from_a_constant_speed():
    angle = np.linspace(0.0, 2.0 * np.pi, 101)  # harmonic motion on an ellipse obeys the law exactly
    harmonic = np.c_[0.15 * np.cos(angle), np.zeros(101), 0.075 * np.sin(angle)]
    beta, r2 = q.power_law_fit(harmonic, DT)
    assert beta == pytest.approx(1 / 3, abs=0.02) and r2 > 0.99
    dense = np.linspace(0.0, 2.0 * np.pi, 20001)  # the same ellipse at constant speed
    points = np.c_[0.15 * np.cos(dense), np.zeros(dense.size), 0.075 * np.sin(dense)]
    arc = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))]
    at = np.interp(np.linspace(0.0, arc[-1], 101), arc, dense)
    constant = np.c_[0.15 * np.cos(at), np.zeros(101), 0.075 * np.sin(at)]
    assert abs(q.power_law_fit(constant, DT)[0]) < 0.05


def test_tremor_is_the_motion_above_five_hertz():
    from asmm.motion.quality import tremor

    t = np.arange(0.0, 3.0, 0.02)
    from asmm.control.trajectory import minimum_jerk

    reach = np.c_[0.3 * minimum_jerk(t / 3.0)[0], np.zeros_like(t), np.zeros_like(t)]  # a slow movement: no tremor
    assert tremor(reach, 0.02) < 1e-4
    shaking = reach + np.c_[np.zeros_like(t), 0.001 * np.sign(np.sin(2 * np.pi * 10.0 * t)), np.zeros_like(t)]
    assert 0.0008 < tremor(shaking, 0.02) < 0.0012  # a 1 mm square wave at 10 Hz
    with pytest.raises(InvalidInputError, match="points"):
        tremor(np.zeros((2, 3)), 0.02)
