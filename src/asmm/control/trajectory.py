"""Planned trajectories: the moving virtual target that a loop tracks (minimum jerk, Fitts durations).

People plan the path of the hand, not of the joints: a reach follows a nearly
straight line with a bell-shaped speed that minimises the jerk (Flash & Hogan,
J. Neurosci. 5(7), 1985), and it lasts longer the farther it goes (Fitts,
J. Exp. Psychol. 47(6), 1954).  A :class:`Plan` holds such a trajectory in any
space (the wrist's 3 coordinates, or joint angles) as a sum of minimum-jerk
*sub-movements*: a new target given while the plan still moves adds a
sub-movement from where the plan would have ended to the new target, started
now, instead of turning the movement at once (the superposition of Flash &
Henis, J. Cogn. Neurosci. 3(3), 1991), so co-articulation keeps the velocity
continuous.  :class:`SmoothPath` turns a path of timed points into a C2 curve
through them.

The sensory-motor loop tracks the plan's point ``x*(t)`` (its velocity fed
forward); with ASMM the direction still comes from the learned map alone.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.special import beta as beta_function, betainc

from ..errors import InvalidInputError
from ..validation import as_float_array, check_nonnegative, check_positive

__all__ = ["FITTS_INTERCEPT", "FITTS_SLOPE", "FITTS_WIDTH", "minimum_jerk", "bell", "bell_stretch", "reach_duration", "Plan", "ArcTimedPath", "SmoothPath",
           "power_law_path", "POWER_LAW_RADII", "POWER_LAW_RAMP"]

#: Intercept ``a`` of the planned duration ``a + b log2(2 D / W)`` [s].
FITTS_INTERCEPT = 0.3
#: Slope ``b`` of the planned duration [s/bit]: 0.12 s/bit, within the slopes reported for aimed arm
#: movements (about 0.07 to 0.2 s/bit; MacKenzie, Human-Computer Interaction 7, 1992, table 3).
FITTS_SLOPE = 0.12
#: Width ``W`` of a target in the planned duration [m]: the arm's position tolerance.
FITTS_WIDTH = 0.02


def minimum_jerk(phase) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The minimum-jerk profile ``s = 10 p^3 - 15 p^4 + 6 p^5`` and its first two derivatives in ``p``.

    Parameters
    ----------
    phase : array_like
        Time over duration; clipped to [0, 1] (at rest before and after).

    Returns
    -------
    s, ds, dds : ndarray
        Position share (0 to 1), its rate and its acceleration per unit of phase.

    Examples
    --------
    >>> s, ds, dds = minimum_jerk([0.0, 0.5, 1.0])
    >>> s.tolist(), ds.tolist()
    ([0.0, 0.5, 1.0], [0.0, 1.875, 0.0])
    """
    p = np.clip(np.asarray(phase, dtype=np.float64), 0.0, 1.0)
    p2 = p * p
    s = p2 * p * (10.0 - 15.0 * p + 6.0 * p2)
    ds = 30.0 * p2 * (1.0 - p) ** 2
    dds = 60.0 * p * (1.0 - p) * (1.0 - 2.0 * p)
    return s, ds, dds


def bell(phase, order: float = 3.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A bell-shaped profile of the family of minimum jerk: speed ``p^(a-1) (1 - p)^(a-1) / B(a, a)``.

    The position share is the regularized incomplete beta function ``I_p(a, a)``; ``a = 3`` is the
    minimum-jerk profile (:func:`minimum_jerk`), ``a = 4`` minimum snap's.  A larger order gives a
    more peaked bell (peak speed 1.875 times the mean at 3, 2.04 at 3.5, 2.19 at 4), at rest with zero
    acceleration at both ends for any order above 2.

    Parameters
    ----------
    phase : array_like
        Time over duration; clipped to [0, 1] (at rest before and after).
    order : float
        ``a``, at least 3.

    Returns
    -------
    s, ds, dds : ndarray
        Position share (0 to 1), its rate and its acceleration per unit of phase.

    Examples
    --------
    >>> s, ds, _ = bell([0.0, 0.5, 1.0], 3.5)
    >>> s.round(3).tolist(), ds.round(3).tolist()
    ([0.0, 0.5, 1.0], [0.0, 2.037, 0.0])
    """
    order = _bell_order(order)
    if order == 3.0:
        return minimum_jerk(phase)
    p = np.clip(np.asarray(phase, dtype=np.float64), 0.0, 1.0)
    u = p * (1.0 - p)
    norm = 1.0 / beta_function(order, order)
    return betainc(order, order, p), norm * u ** (order - 1.0), norm * (order - 1.0) * u ** (order - 2.0) * (1.0 - 2.0 * p)


def bell_stretch(order: float) -> float:
    """How much longer a :func:`bell` of ``order`` must last than minimum jerk's for the same peak acceleration.

    The peak of ``|dds|`` is ``(a - 1) u^(a-2) sqrt(1 - 4u) / B(a, a)`` at ``u = p (1 - p) = (a - 2) / (4a - 6)``;
    the acceleration scales as the inverse square of the duration.

    Examples
    --------
    >>> bell_stretch(3.0), round(bell_stretch(3.5), 3)
    (1.0, 1.07)
    """
    def peak(a):
        u = (a - 2.0) / (4.0 * a - 6.0)
        return (a - 1.0) * u ** (a - 2.0) * np.sqrt(1.0 - 4.0 * u) / beta_function(a, a)
    return float(np.sqrt(peak(_bell_order(order)) / peak(3.0)))


def _bell_order(order) -> float:
    """``order`` as a float, checked to be at least 3."""
    order = check_positive(order, "order")
    if order < 3.0:
        raise InvalidInputError(f"order must be at least 3 (minimum jerk), got {order!r}")
    return float(order)


def reach_duration(distance: float, width: float = FITTS_WIDTH, intercept: float = FITTS_INTERCEPT,
                   slope: float = FITTS_SLOPE) -> float:
    """Planned duration of a movement of ``distance`` [m]: ``intercept + slope * log2(2 D / W)`` [s].

    A movement shorter than half the width takes the intercept alone (its index of difficulty is below 1 bit).

    Examples
    --------
    >>> round(reach_duration(0.4), 3)   # 40 cm: log2(40) = 5.32 bits
    0.939
    >>> round(reach_duration(0.05), 3)
    0.579
    """
    distance = check_nonnegative(distance, "distance")
    width = check_positive(width, "width")
    bits = np.log2(max(2.0 * distance / width, 1.0))
    return float(check_nonnegative(intercept, "intercept") + check_nonnegative(slope, "slope") * bits)


class Plan:
    """A trajectory as a sum of minimum-jerk sub-movements from a start point.

    ``x*(t) = start + sum_k delta_k s((t - t_k) / T_k)`` with ``s`` the minimum-jerk profile
    (:func:`minimum_jerk`).

    Parameters
    ----------
    start : array_like of shape (d,)
        Where the plan starts (at rest).

    Examples
    --------
    >>> plan = Plan([0.0, 0.0, 0.0])
    >>> plan.add(0.0, [0.3, 0.0, 0.0], 1.0)
    >>> plan.point(0.5)[0].tolist(), plan.point(0.5)[1].round(3).tolist()
    ([0.15, 0.0, 0.0], [0.562, 0.0, 0.0])
    >>> plan.add(0.5, [0.3, 0.2, 0.0], 1.0)   # taken up on the way: the first sub-movement goes on
    >>> plan.end.tolist(), plan.end_time
    ([0.3, 0.2, 0.0], 1.5)
    """

    def __init__(self, start):
        self.start = as_float_array(start, "start", shape=(None,))
        self._t0: list = []
        self._duration: list = []
        self._delta: list = []
        self._glides: list = []  # (t0, duration, velocity): a velocity that fades out (see glide)

    @property
    def end(self) -> np.ndarray:
        """Where the plan ends, shape (d,)."""
        glided = sum((0.5 * duration * velocity for _, duration, velocity in self._glides), np.zeros_like(self.start))
        return self.start + glided + (np.sum(self._delta, axis=0) if self._delta else 0.0)

    @property
    def end_time(self) -> float:
        """When its last sub-movement ends [s] (-inf for a plan that does not move)."""
        ends = [t + d for t, d in zip(self._t0, self._duration)] + [t + d for t, d, _ in self._glides]
        return max(ends, default=-np.inf)

    def glide(self, time: float, velocity, duration: float) -> None:
        """Carry on at ``velocity`` [units/s] from ``time`` [s], fading out as the minimum-jerk profile over ``duration``.

        The velocity of a movement under way when the plan is made anew (it goes ``duration / 2`` times
        ``velocity`` further): the sub-movements added after it start from where it ends.
        """
        velocity = as_float_array(velocity, "velocity", shape=self.start.shape)
        self._glides.append((float(time), check_positive(duration, "duration"), velocity))

    def add(self, time: float, target, duration: float) -> None:
        """Add a sub-movement from :attr:`end` to ``target``, starting at ``time`` [s], lasting ``duration`` [s]."""
        target = as_float_array(target, "target", shape=self.start.shape)
        self._t0.append(float(time))
        self._duration.append(check_positive(duration, "duration"))
        self._delta.append(target - self.end)

    @property
    def n_movements(self) -> int:
        """How many sub-movements (and glides) the plan holds."""
        return len(self._t0) + len(self._glides)

    def hold(self, point) -> None:
        """Stop the plan at ``point`` (shape (d,)): it stays there from now on (a target given up)."""
        self.start = as_float_array(point, "point", shape=self.start.shape)
        self._t0, self._duration, self._delta, self._glides = [], [], [], []

    def point(self, time: float) -> tuple[np.ndarray, np.ndarray]:
        """The planned point and velocity at ``time`` [s]: two arrays of shape (d,) [units, units/s]."""
        x = self.start.copy()
        v = np.zeros_like(x)
        for t0, duration, delta in zip(self._t0, self._duration, self._delta):
            s, ds, _ = minimum_jerk((time - t0) / duration)
            x += s * delta
            v += (ds / duration) * delta
        for t0, duration, velocity in self._glides:
            p = min(max((time - t0) / duration, 0.0), 1.0)
            s, _, _ = minimum_jerk(p)
            x += velocity * duration * (p - p**4 * (2.5 - 3.0 * p + p * p))  # the integral of 1 - s
            v += velocity * (1.0 - s)
        return x, v

    def moving(self, time: float) -> bool:
        """Whether some sub-movement is still under way at ``time``."""
        return time < self.end_time


class ArcTimedPath:
    """A smooth path in one space (joint angles) timed so that a point it moves goes at minimum-jerk speed along its way.

    A rest drives every joint of an arm on one straight line in joint space; timed as minimum jerk
    along that line, the hand's speed would be skewed and flat-topped (a radian of the shoulder moves
    the hand more as the arm straightens).  Here the path's parameter is chosen at each time so
    that the hand's distance travelled follows the minimum-jerk profile instead: a single
    bell-shaped speed, peaking half-way.

    Parameters
    ----------
    places : array_like of shape (m, d)
        ``m >= 2`` places the path goes through (joint angles [rad]), joined by a cubic spline at rest
        at both ends (two places: the straight line between them).
    forward : callable
        ``forward(places) -> points``: where the moved point is [m], shape (k, 3), for places (k, d).
    time : float
        When the movement starts [s].
    duration : float
        How long it lasts [s].
    order : float
        The :func:`bell` the moved point's distance travelled follows (3, the default: minimum jerk).

    Examples
    --------
    >>> path = ArcTimedPath([[0.0, 0.0], [1.0, 2.0]], lambda q: np.c_[q, np.zeros(len(q))], 0.0, 1.0)
    >>> path.point(0.5)[0].round(3).tolist(), path.moving(1.0)
    ([0.5, 1.0], False)
    """

    def __init__(self, places, forward, time: float, duration: float, order: float = 3.0):
        places = as_float_array(places, "places", shape=(None, None))
        if places.shape[0] < 2:
            raise InvalidInputError(f"places must give at least 2 places along the path, got {places.shape[0]}")
        knots = np.linspace(0.0, 1.0, places.shape[0])
        self._places = CubicSpline(knots, places, axis=0, bc_type="clamped")(np.linspace(0.0, 1.0, _ARC_SAMPLES))
        points = as_float_array(forward(self._places), "forward(places)", shape=(_ARC_SAMPLES, 3))
        arc = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))]
        share = np.linspace(0.0, 1.0, _ARC_SAMPLES)
        # the arc length as a share of the whole, strictly increasing (a point that barely moves: the path itself)
        arc = arc / arc[-1] if arc[-1] > 1e-9 else share.copy()
        arc = np.maximum.accumulate(arc + 1e-9 * share)
        self._arc = arc / arc[-1]
        self.start = self._places[0].copy()
        self._t0 = float(time)
        self._duration = check_positive(duration, "duration")
        self._order = _bell_order(order)

    @property
    def end_time(self) -> float:
        """When the movement ends [s]."""
        return self._t0 + self._duration

    def moving(self, time: float) -> bool:
        """Whether the movement is still under way at ``time``."""
        return time < self.end_time

    def point(self, time: float) -> tuple[np.ndarray, np.ndarray]:
        """The place on the path and its velocity at ``time`` [s], two arrays of shape (d,)."""
        s, ds, _ = bell((time - self._t0) / self._duration, self._order)
        k = min(max(int(np.searchsorted(self._arc, s, side="right")), 1), self._arc.size - 1)
        width = max(self._arc[k] - self._arc[k - 1], 1e-12)
        x = min(max((s - self._arc[k - 1]) / width, 0.0), 1.0)
        a, b = self._places[k - 1], self._places[k]
        return a + x * (b - a), (b - a) * (ds / self._duration) / width


#: Places along an ArcTimedPath at which its moved point is computed (the timing's resolution).
_ARC_SAMPLES = 65


class SmoothPath:
    """A C2 curve through timed points, at rest at both ends: a moving target with no corners.

    The points are joined by a cubic spline in time with zero velocity at the first and last
    point, so the target passes through every point at its time, its velocity and acceleration
    continuous (a polyline's velocity jumps at each corner).  It stays at the last point.

    Parameters
    ----------
    rows : array_like of shape (m, 1 + d)
        ``(t, x...)`` rows, times increasing from 0 [s].
    """

    def __init__(self, rows):
        rows = as_float_array(rows, "rows", shape=(None, None))
        if rows.shape[0] < 1 or rows.shape[1] < 2:
            raise InvalidInputError(f"rows must be (t, x...) rows, at least one, got shape {rows.shape}")
        if np.any(np.diff(rows[:, 0]) <= 0):
            raise InvalidInputError("rows must have increasing times")
        self.rows = rows
        self._spline = None if rows.shape[0] == 1 else CubicSpline(rows[:, 0], rows[:, 1:], axis=0, bc_type="clamped")

    @property
    def end_time(self) -> float:
        """The time of the last point [s]."""
        return float(self.rows[-1, 0])

    def point(self, time: float) -> tuple[np.ndarray, np.ndarray]:
        """The point and velocity at ``time`` [s], two arrays of shape (d,)."""
        if self._spline is None or time >= self.end_time:
            return self.rows[-1, 1:].copy(), np.zeros(self.rows.shape[1] - 1)
        time = max(float(time), 0.0)
        return self._spline(time), self._spline(time, 1)


#: Radii of curvature [m] the two-thirds power law's timing is bounded to (a straight stretch is not infinitely fast).
POWER_LAW_RADII = (0.005, 0.5)
#: Share of an untimed path's duration over which its speed rises from rest, and falls back to rest at its end.
POWER_LAW_RAMP = 0.15


def _ramp(x: np.ndarray) -> np.ndarray:
    """The rate of progress of an untimed path over its time share ``x``: 1, rising from 0 and falling back smoothly."""
    edge = np.minimum(x / POWER_LAW_RAMP, (1.0 - x) / POWER_LAW_RAMP)
    return minimum_jerk(edge)[0]  # (clipped to [0, 1] there)


def power_law_path(points, duration: float | None = None, samples: int = 400) -> np.ndarray:
    """Timed rows ``(t, x, y, z)`` of a smooth curve through untimed via-points, traversed by the two-thirds power law.

    The curve is a cubic spline through the points by chord length (periodic when the last point
    is the first: a closed figure).  Along it the hand's speed is proportional to the radius of
    curvature to the power 1/3 (the two-thirds power law of drawing movements: Lacquaniti, Terzuolo
    & Viviani, Acta Psychol. 54, 1983), radii bounded to :data:`POWER_LAW_RADII`, the whole scaled by
    a rate that rises from rest over the first :data:`POWER_LAW_RAMP` of the time and falls back to
    rest over the last (so that the path starts and ends at rest, without a corner).

    Parameters
    ----------
    points : array_like of shape (m, 3)
        Via-points [m], m >= 2, in order.
    duration : float, optional
        How long the path takes [s]; by default the planned duration of a reach as long as the curve
        (:func:`reach_duration`).
    samples : int
        Points of the curve the timing is computed on.

    Returns
    -------
    ndarray of shape (n, 4)
        ``(t, x, y, z)`` rows from ``t = 0`` to ``duration``, every 10 ms at most (for :class:`SmoothPath`).

    Examples
    --------
    >>> rows = power_law_path([[0.0, 0.0, 1.0], [0.2, 0.0, 1.0]], duration=1.0)
    >>> rows[0].tolist(), rows[-1].tolist()
    ([0.0, 0.0, 0.0, 1.0], [1.0, 0.2, 0.0, 1.0])
    """
    points = as_float_array(points, "points", shape=(None, 3))
    keep = np.r_[True, np.linalg.norm(np.diff(points, axis=0), axis=1) > 1e-9]
    points = points[keep]
    if points.shape[0] < 2:
        raise InvalidInputError(f"points must hold at least two distinct via-points, got {points.shape[0]}")
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 10:
        raise InvalidInputError(f"samples must be an integer >= 10, got {samples!r}")
    chord = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))]
    closed = points.shape[0] >= 4 and np.linalg.norm(points[-1] - points[0]) < 1e-9
    if points.shape[0] == 2:
        curve = CubicSpline(chord, points, axis=0, bc_type="natural")
    else:
        if closed:
            points = np.vstack([points[:-1], points[:1]])
        curve = CubicSpline(chord, points, axis=0, bc_type="periodic" if closed else "natural")
    u = np.linspace(0.0, chord[-1], samples)
    d1, d2 = curve(u, 1), curve(u, 2)
    speed = np.linalg.norm(d1, axis=1)
    curvature = np.linalg.norm(np.cross(d1, d2), axis=1) / np.maximum(speed, 1e-12) ** 3
    radius = np.clip(1.0 / np.maximum(curvature, 1e-12), *POWER_LAW_RADII)
    arc = np.r_[0.0, np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(u))]
    # the power law's own time along the curve: d(tau) = ds / R^(1/3)
    rate = radius ** (1.0 / 3.0)
    tau = np.r_[0.0, np.cumsum(np.diff(arc) * 0.5 * (1.0 / rate[1:] + 1.0 / rate[:-1]))]
    tau /= tau[-1]
    duration = reach_duration(float(arc[-1])) if duration is None else check_positive(duration, "duration")
    n = max(int(np.ceil(duration / 0.01)) + 1, 3)
    t = np.linspace(0.0, duration, n)
    x = np.linspace(0.0, 1.0, 2001)  # the share of the power law's time reached at each share of the duration
    ramp = _ramp(x)
    progress = np.r_[0.0, np.cumsum(0.5 * (ramp[1:] + ramp[:-1]) * np.diff(x))]
    progress /= progress[-1]
    share = np.interp(t / duration, x, progress)
    where = np.interp(share, tau, u)
    return np.column_stack([t, curve(where)])
