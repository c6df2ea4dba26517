"""Planned trajectories: the minimum-jerk profile, Fitts durations, superposed sub-movements, smooth paths."""

import numpy as np
import pytest

from asmm.control.trajectory import FITTS_INTERCEPT, FITTS_SLOPE, Plan, SmoothPath, minimum_jerk, reach_duration
from asmm.errors import InvalidInputError


def test_the_minimum_jerk_profile_and_its_derivatives():
    phase = np.linspace(0.0, 1.0, 2001)
    s, ds, dds = minimum_jerk(phase)
    h = phase[1] - phase[0]
    inner = slice(1, -1)  # (one-sided differences at the ends)
    np.testing.assert_allclose(np.gradient(s, h)[inner], ds[inner], atol=1e-5)
    np.testing.assert_allclose(np.gradient(ds, h)[inner], dds[inner], atol=1e-4)
    assert s[0] == 0 and s[-1] == 1 and ds[0] == 0 and ds[-1] == 0 and dds[0] == 0 and dds[-1] == 0
    assert np.argmax(ds) == 1000 and ds.max() == pytest.approx(1.875)
    # at rest outside [0, 1]
    assert minimum_jerk([-1.0, 2.0])[0].tolist() == [0.0, 1.0] and minimum_jerk([-1.0, 2.0])[1].tolist() == [0.0, 0.0]


def test_durations_grow_with_the_log_of_the_distance():
    d = np.array([0.02, 0.04, 0.08, 0.16, 0.32])
    t = np.array([reach_duration(x) for x in d])
    np.testing.assert_allclose(np.diff(t), FITTS_SLOPE)  # one bit more for each doubling
    assert reach_duration(0.01) == reach_duration(0.0) == FITTS_INTERCEPT  # below one bit
    with pytest.raises(InvalidInputError, match="distance"):
        reach_duration(-0.1)


def test_a_plan_is_a_straight_minimum_jerk_movement():
    start, end = np.array([0.1, 0.2, 0.3]), np.array([0.4, -0.1, 0.5])
    plan = Plan(start)
    plan.add(1.0, end, 0.8)
    times = np.linspace(0.5, 2.5, 401)
    points = np.array([plan.point(t)[0] for t in times])
    velocity = np.array([plan.point(t)[1] for t in times])
    chord = (end - start) / np.linalg.norm(end - start)
    rel = points - start
    np.testing.assert_allclose(rel - np.outer(rel @ chord, chord), 0.0, atol=1e-12)  # on the line
    np.testing.assert_allclose(points[0], start) and np.testing.assert_allclose(points[-1], end)
    np.testing.assert_allclose(np.gradient(points, times, axis=0), velocity, atol=2e-3)
    speed = np.linalg.norm(velocity, axis=1)
    assert times[np.argmax(speed)] == pytest.approx(1.4, abs=0.01)  # the peak half-way
    assert plan.moving(1.7) and not plan.moving(1.81) and plan.end_time == pytest.approx(1.8)


def test_a_target_taken_up_on_the_way_keeps_the_velocity_continuous():
    plan = Plan(np.zeros(3))
    plan.add(0.0, [0.3, 0.0, 0.0], 1.0)
    before = [plan.point(t) for t in (0.4999, 0.5)]
    plan.add(0.5, [0.3, 0.2, 0.0], 1.0)  # superposed (Flash & Henis): the first goes on
    after = plan.point(0.5)
    np.testing.assert_allclose(after[0], before[1][0])
    np.testing.assert_allclose(after[1], before[1][1])
    np.testing.assert_allclose(plan.point(1.5)[0], [0.3, 0.2, 0.0])
    times = np.linspace(0.0, 1.6, 1601)
    velocity = np.array([plan.point(t)[1] for t in times])
    acceleration = np.linalg.norm(np.diff(velocity, axis=0), axis=1) / (times[1] - times[0])
    assert acceleration.max() < 3.0  # no corner: the velocity turns smoothly (a jump would be about 300 m/s^2)


def test_hold_stops_a_plan_where_it_is():
    plan = Plan(np.zeros(2))
    plan.add(0.0, [1.0, 1.0], 1.0)
    plan.hold([0.2, 0.1])
    assert plan.point(0.5)[0].tolist() == [0.2, 0.1] and not plan.moving(0.5)
    with pytest.raises(InvalidInputError, match="target"):
        plan.add(0.0, [1.0, 2.0, 3.0], 1.0)
    with pytest.raises(InvalidInputError, match="duration"):
        plan.add(0.0, [1.0, 2.0], 0.0)


def test_a_smooth_path_passes_its_points_with_no_corner():
    rows = np.array([[0.0, 0.0, 0.0, 0.0], [1.0, 0.3, 0.0, 0.0], [2.0, 0.3, 0.3, 0.0], [3.0, 0.0, 0.3, 0.1]])
    path = SmoothPath(rows)
    for row in rows:
        np.testing.assert_allclose(path.point(row[0])[0], row[1:], atol=1e-12)
    assert np.abs(path.point(0.0)[1]).max() == 0 and np.abs(path.point(3.0)[1]).max() == 0  # at rest at both ends
    times = np.linspace(0.0, 3.0, 3001)
    velocity = np.array([path.point(t)[1] for t in times])
    jumps = np.linalg.norm(np.diff(velocity, axis=0), axis=1)
    assert jumps.max() < 5e-3  # continuous (a polyline's velocity jumps by about 0.4 m/s at each corner)
    np.testing.assert_allclose(path.point(10.0)[0], rows[-1, 1:])
    assert SmoothPath(rows[:1]).point(0.5)[0].tolist() == [0.0, 0.0, 0.0]
    with pytest.raises(InvalidInputError, match="increasing"):
        SmoothPath(rows[::-1])


def test_an_arc_timed_path_moves_its_point_at_minimum_jerk_speed():
    from asmm.control.trajectory import ArcTimedPath
    from asmm.motion.quality import measure_movement

    # a two-joint planar arm: equal joint steps move the hand unevenly, the timing evens them out
    def forward(q):
        q = np.atleast_2d(q)
        elbow = np.c_[np.cos(q[:, 0]), np.sin(q[:, 0])] * 0.3
        hand = elbow + np.c_[np.cos(q[:, 0] + q[:, 1]), np.sin(q[:, 0] + q[:, 1])] * 0.25
        return np.c_[hand, np.zeros(len(q))]

    path = ArcTimedPath([[0.0, 0.1], [1.2, 2.0]], forward, 0.5, 1.0)
    times = np.arange(0.0, 2.0, 0.02)
    places = np.array([path.point(t)[0] for t in times])
    np.testing.assert_allclose(places[0], [0.0, 0.1]) and np.testing.assert_allclose(places[-1], [1.2, 2.0])
    np.testing.assert_allclose((places[:, 1] - 0.1) / 1.9, places[:, 0] / 1.2, atol=1e-9)  # on the straight line
    velocity = np.array([path.point(t)[1] for t in times])
    np.testing.assert_allclose(np.gradient(places, times, axis=0)[30:70], velocity[30:70], atol=0.05)
    hand = forward(places)
    speed = np.linalg.norm(np.gradient(hand, times, axis=0), axis=1)
    length = np.sum(np.linalg.norm(np.diff(hand, axis=0), axis=1))
    _, ds, _ = minimum_jerk((times - 0.5) / 1.0)
    np.testing.assert_allclose(speed, length * ds, atol=0.04 * speed.max())  # the hand's speed is minimum jerk's
    joints = np.linalg.norm(velocity, axis=1)
    assert np.abs(joints / joints.max() - ds / ds.max()).max() > 0.1  # (the joints' is not)
    assert measure_movement(hand, 0.02).peak_time == pytest.approx(0.5, abs=0.03)
    with pytest.raises(InvalidInputError, match="places"):
        ArcTimedPath([[0.0, 0.0]], forward, 0.0, 1.0)


def _ellipse(n=9, a=0.15, b=0.075):
    angle = np.linspace(0.0, 2.0 * np.pi, n)
    return np.c_[a * np.cos(angle), np.full(n, 0.4), 1.2 + b * np.sin(angle)]


def _resampled(rows, dt=0.02):
    t = np.arange(0.0, rows[-1, 0] + 1e-9, dt)
    return np.column_stack([np.interp(t, rows[:, 0], rows[:, k]) for k in (1, 2, 3)])


def test_an_untimed_path_follows_the_two_thirds_power_law_from_rest_to_rest():
    from asmm.control.trajectory import power_law_path
    from asmm.motion.quality import power_law_fit

    rows = power_law_path(_ellipse())
    assert rows[0, 0] == 0.0 and rows[-1, 0] == pytest.approx(reach_duration(0.73), abs=0.05)  # as long as a reach that long
    np.testing.assert_allclose(rows[0, 1:], rows[-1, 1:], atol=1e-9)  # a closed figure ends where it started
    beta, r2 = power_law_fit(_resampled(rows), 0.02)
    assert beta == pytest.approx(1 / 3, abs=0.03) and r2 > 0.95
    speed = np.linalg.norm(np.diff(rows[:, 1:], axis=0), axis=1) / np.diff(rows[:, 0])
    assert speed[0] < 0.02 * speed.max() and speed[-1] < 0.02 * speed.max()  # at rest at both ends
    # a straight path: constant speed between the ramps, the duration as given
    line = power_law_path([[0.0, 0.4, 1.0], [0.3, 0.4, 1.0]], duration=2.0)
    v = np.linalg.norm(np.diff(line[:, 1:], axis=0), axis=1) / np.diff(line[:, 0])
    assert line[-1, 0] == 2.0 and np.ptp(v[len(v) // 4: 3 * len(v) // 4]) < 0.01 * v.max()


def test_power_law_path_bad_input():
    from asmm.control.trajectory import power_law_path

    with pytest.raises(InvalidInputError, match="two distinct"):
        power_law_path([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]])
    with pytest.raises(InvalidInputError, match="duration"):
        power_law_path(_ellipse(), duration=-1.0)
    with pytest.raises(InvalidInputError, match="points"):
        power_law_path([[0.0, 0.0], [1.0, 1.0]])
