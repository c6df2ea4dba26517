"""How human a hand's movement is: the measures of reaching studies, from sampled wrist positions.

Every function reads positions sampled at a fixed period (the wrist centre of
an exported skeleton, :meth:`~asmm.motion.Motion.control_points`) and nothing
of the controllers, so a BVH file read back gives the same numbers.

* :func:`movement_span`: where a movement starts and ends (speed above a share
  of its peak).
* :func:`path_ratio`, :func:`largest_deviation`: how straight the hand's path
  is (people: 1.0-1.1, Morasso, Exp. Brain Res. 42, 1981).
* :func:`log_dimensionless_jerk` (Hogan & Sternad, J. Mot. Behav. 41(6),
  2009) and :func:`jerk_gap`, its distance below the minimum-jerk movement of
  the same end points and duration (Flash & Hogan, J. Neurosci. 5(7), 1985).
* :func:`peak_time`, :func:`flat_share`, :func:`peak_acceleration`: the shape
  of the speed profile.
* :func:`fitts_fit`: movement duration against the index of difficulty
  ``log2(2 D / W)`` (Fitts, J. Exp. Psychol. 47(6), 1954).
* :func:`power_law_fit`: the exponent of speed against the radius of curvature
  along a curve (the two-thirds power law, Lacquaniti et al., Acta Psychol. 54, 1983).
* :func:`measure_movement`: all of them for one movement.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.signal import butter, sosfiltfilt

from ..errors import InvalidInputError
from ..validation import as_float_array, check_positive

__all__ = ["LOWPASS_HZ", "SPAN_SHARE", "TREMOR_HZ", "tremor", "lowpass", "movement_span", "path_ratio", "largest_deviation", "minimum_jerk_path",
           "log_dimensionless_jerk", "jerk_gap", "peak_time", "flat_share", "peak_acceleration", "fitts_fit", "power_law_fit",
           "MovementMeasures", "measure_movement", "Movement", "movements"]

#: Cut-off of the low-pass filter applied to wrist positions before their derivatives are taken [Hz]
#: (human reaching has little power above 8 Hz; the jerk of unfiltered samples measures the sampling).
LOWPASS_HZ = 8.0
#: A movement lasts while its speed is above this share of its peak.
SPAN_SHARE = 0.05


def _points(points, name: str = "points", least: int = 2) -> np.ndarray:
    points = as_float_array(points, name, shape=(None, 3))
    if points.shape[0] < least:
        raise InvalidInputError(f"{name} must have at least {least} samples, got {points.shape[0]}")
    return points


def lowpass(points, dt: float, cutoff: float = LOWPASS_HZ) -> np.ndarray:
    """Positions low-passed with a zero-lag 2nd-order Butterworth filter, shape (n, 3) [m].

    The ends are padded with the end samples (the hand at rest before and after), so a short
    movement is filtered whole.  Cut-offs at or above the Nyquist frequency leave the samples as they are.
    """
    points = _points(points)
    dt = check_positive(dt, "dt")
    nyquist = 0.5 / dt
    if check_positive(cutoff, "cutoff") >= nyquist:
        return points.copy()
    sos = butter(2, cutoff / nyquist, output="sos")
    pad = max(3 * int(np.ceil(1.0 / (cutoff * dt))), 12)
    padded = np.concatenate([np.repeat(points[:1], pad, axis=0), points, np.repeat(points[-1:], pad, axis=0)])
    return sosfiltfilt(sos, padded, axis=0, padtype=None)[pad:-pad]


def _speed(points: np.ndarray, dt: float) -> np.ndarray:
    return np.linalg.norm(np.gradient(points, dt, axis=0), axis=1)


def movement_span(speed, share: float = SPAN_SHARE) -> tuple[int, int]:
    """First and last sample (inclusive) of the movement: the speed above ``share`` of its peak.

    Parameters
    ----------
    speed : array_like of shape (n,)
        Speed at each sample [m/s].
    share : float
        In (0, 1).

    Returns
    -------
    (int, int)
        Indices; (0, n - 1) when the speed never rises above zero.
    """
    speed = np.asarray(speed, dtype=np.float64).ravel()
    if not 0 < share < 1:
        raise InvalidInputError(f"share must be between 0 and 1, got {share!r}")
    if speed.size == 0 or not np.isfinite(speed).all():
        raise InvalidInputError("speed must be a non-empty array of finite numbers")
    above = np.flatnonzero(speed > share * speed.max())
    if above.size == 0:
        return 0, speed.size - 1
    return int(above[0]), int(above[-1])


def path_ratio(points) -> float:
    """Length of the path over the straight distance between its ends (1 for a straight path).

    Examples
    --------
    >>> path_ratio([[0, 0, 0], [1, 1, 0], [2, 0, 0]])  # doctest: +ELLIPSIS
    1.414...
    """
    points = _points(points)
    chord = np.linalg.norm(points[-1] - points[0])
    if chord <= 0:
        raise InvalidInputError("points must end elsewhere than they start for a path ratio, got a closed path")
    return float(np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1)) / chord)


def largest_deviation(points) -> float:
    """Largest distance of the path from the straight line between its ends, over that line's length."""
    points = _points(points)
    chord = points[-1] - points[0]
    length = np.linalg.norm(chord)
    if length <= 0:
        raise InvalidInputError("points must end elsewhere than they start for a deviation, got a closed path")
    rel = points - points[0]
    along = rel @ (chord / length)
    across = np.linalg.norm(rel - along[:, None] * (chord / length), axis=1)
    return float(across.max() / length)


def minimum_jerk_path(start, end, n: int) -> np.ndarray:
    """The minimum-jerk movement from ``start`` to ``end`` in ``n`` samples (rest at both ends), shape (n, 3) [m].

    ``x(s) = start + (end - start) (10 s^3 - 15 s^4 + 6 s^5)`` for ``s`` from 0 to 1 (Flash & Hogan 1985).
    """
    start = as_float_array(start, "start", shape=(3,))
    end = as_float_array(end, "end", shape=(3,))
    if n < 2:
        raise InvalidInputError(f"n must be at least 2, got {n!r}")
    s = np.linspace(0.0, 1.0, int(n))
    return start + (end - start) * (s**3 * (10.0 - 15.0 * s + 6.0 * s**2))[:, None]


def log_dimensionless_jerk(points, dt: float, span: tuple[int, int] | None = None, cutoff: float = LOWPASS_HZ) -> float:
    """``-ln(T^3 / v_peak^2 * integral |d^2 v / dt^2|^2 dt)`` of a movement (Hogan & Sternad 2009).

    Parameters
    ----------
    points : array_like of shape (n, 3)
        Positions [m], low-passed at ``cutoff`` first (as a whole, the hand taken at rest beyond the ends).
    dt : float
        Sampling period [s].
    span : (int, int), optional
        First and last sample of the movement (all of them by default); the derivatives are those
        of the whole window, so a span that starts in motion is not taken as starting from rest.

    Returns
    -------
    float
        Larger (less negative) is smoother; the minimum-jerk movement gives about -5.3.
    """
    return _ldj(lowpass(_points(points, least=5), dt, cutoff), dt, span)


def _ldj(points: np.ndarray, dt: float, span) -> float:
    """:func:`log_dimensionless_jerk` of positions already low-passed."""
    first, last = (0, points.shape[0] - 1) if span is None else (int(span[0]), int(span[1]))
    if not 0 <= first < last < points.shape[0]:
        raise InvalidInputError(f"span must be two increasing sample indices within 0..{points.shape[0] - 1}, got {span!r}")
    velocity = np.gradient(points, dt, axis=0)
    jerk = np.gradient(np.gradient(velocity, dt, axis=0), dt, axis=0)[first:last + 1]
    duration = (last - first) * dt
    peak = np.linalg.norm(velocity[first:last + 1], axis=1).max()
    if peak <= 0:
        raise InvalidInputError("points must move for a jerk measure, got a hand at rest")
    integral = np.sum(np.einsum("ni,ni->n", jerk, jerk)) * dt
    return float(-np.log(duration**3 / peak**2 * max(integral, 1e-300)))


def jerk_gap(points, dt: float, span: tuple[int, int] | None = None, cutoff: float = LOWPASS_HZ) -> float:
    """The log dimensionless jerk of a movement minus that of the minimum-jerk movement of the same ends and duration.

    0 is as smooth as minimum jerk; -0.7 is about twice its squared jerk (``e^0.7``).  Without
    ``span`` the reference runs from the first sample to the last, at rest at both.  With a
    ``span`` found by :func:`movement_span` (a movement whose ends are cut where its speed falls
    below :data:`SPAN_SHARE` of its peak), the reference is the minimum-jerk movement whose own span,
    found by the same rule, has the same ends and duration, measured over that span: a
    minimum-jerk movement measured this way gives 0.
    """
    points = _points(points, least=5)
    return _jerk_gap(points, lowpass(points, dt, cutoff), dt, span, cutoff)


def _jerk_gap(points: np.ndarray, smooth: np.ndarray, dt: float, span, cutoff: float) -> float:
    """:func:`jerk_gap` given the positions and the same low-passed (the reference is low-passed here)."""
    measured = _ldj(smooth, dt, span)
    if span is None:
        return measured - log_dimensionless_jerk(minimum_jerk_path(points[0], points[-1], points.shape[0]), dt, None, cutoff)
    first, last = int(span[0]), int(span[1])
    s0 = _MJ_SPAN_START
    n = int(round((last - first) / (1.0 - 2.0 * s0))) + 1
    shape = s0**3 * (10.0 - 15.0 * s0 + 6.0 * s0**2)  # the share of the distance before the span
    start, end = points[first], points[last]
    full = minimum_jerk_path(start - (end - start) * shape / (1 - 2 * shape), end + (end - start) * shape / (1 - 2 * shape), n)
    pad = n // 2 + 12
    window = np.concatenate([np.repeat(full[:1], pad, axis=0), full, np.repeat(full[-1:], pad, axis=0)])
    reference = lowpass(window, dt, cutoff)
    return measured - _ldj(reference, dt, movement_span(_speed(reference, dt)))


#: Where the minimum-jerk speed ``30 s^2 (1 - s)^2`` first rises above SPAN_SHARE of its peak, as a share of its duration.
_MJ_SPAN_START = float(0.5 - np.sqrt(0.25 - np.sqrt(SPAN_SHARE * 1.875 / 30.0)))


def peak_time(speed) -> float:
    """When the speed peaks, as a share of the movement (:func:`movement_span`); 0.5 for minimum jerk."""
    speed = np.asarray(speed, dtype=np.float64).ravel()
    first, last = movement_span(speed)
    return float((np.argmax(speed) - first) / max(1, last - first))


def flat_share(speed, level: float = 0.9) -> float:
    """Share of the movement (:func:`movement_span`) with the speed above ``level`` of its peak (0.26 for minimum jerk).

    Both times are measured between the samples (the speed interpolated linearly, 20 points a sample), so that
    the share of a movement of 45 samples does not jump by a sample's 2 %.

    Examples
    --------
    >>> p = np.linspace(0.0, 1.0, 46)
    >>> round(flat_share(30 * p**2 * (1 - p)**2), 3)   # minimum jerk at 50 Hz over 0.9 s (0.257 finely sampled)
    0.255
    """
    speed = np.asarray(speed, dtype=np.float64).ravel()
    movement_span(speed)  # (checks the speed)
    fine = np.interp(np.linspace(0.0, speed.size - 1.0, 20 * (speed.size - 1) + 1), np.arange(speed.size), speed)
    first, last = movement_span(fine)
    return float(np.mean(fine[first:last + 1] > level * fine.max()))


#: Frequency [Hz] above which a hand at rest is trembling (:func:`tremor`).
TREMOR_HZ = 5.0


def tremor(points, dt: float, cutoff: float = TREMOR_HZ) -> float:
    """RMS distance [m] of the positions from themselves low-passed at ``cutoff``: the motion above it.

    A hand at rest should not tremble: under 1 mm above 5 Hz.

    Examples
    --------
    >>> t = np.arange(0.0, 2.0, 0.02)
    >>> drifting = np.c_[np.zeros_like(t), np.zeros_like(t), 0.001 * t]   # 1 mm/s, slowly
    >>> shaking = drifting + np.c_[0.002 * np.sin(2 * np.pi * 12.0 * t), np.zeros_like(t), np.zeros_like(t)]
    >>> tremor(drifting, 0.02) < 1e-5, round(tremor(shaking, 0.02) * 1000, 1)
    (True, 1.4)
    """
    points = _points(points, least=3)
    return float(np.sqrt(np.mean(np.sum((points - lowpass(points, dt, cutoff)) ** 2, axis=1))))


def peak_acceleration(points, dt: float, cutoff: float = LOWPASS_HZ) -> float:
    """Largest acceleration of the positions low-passed at ``cutoff`` [m/s^2]."""
    return _peak_acceleration(lowpass(_points(points, least=3), dt, cutoff), dt)


def _peak_acceleration(smooth: np.ndarray, dt: float) -> float:
    acceleration = np.gradient(np.gradient(smooth, dt, axis=0), dt, axis=0)
    return float(np.linalg.norm(acceleration, axis=1).max())


def power_law_fit(points, dt: float, cutoff: float = LOWPASS_HZ, radii=(0.005, 1.0), share: float = 0.2,
                  middle: float = 0.15) -> tuple[float, float]:
    """The exponent of the two-thirds power law along a curved movement: ``v = K R^beta`` fitted, (beta, R^2).

    People drawing a curve move at a speed ``v`` that grows as the radius of curvature ``R`` to the
    power 1/3, the angular speed as the curvature to the power 2/3 (Lacquaniti, Terzuolo & Viviani,
    Acta Psychol. 54, 1983); a constant speed gives 0.  Fitted by least squares on ``log v`` against
    ``log R``, over the samples of the positions low-passed at ``cutoff`` whose speed is above
    ``share`` of its peak and whose radius is within ``radii`` [m], leaving out the first and last
    ``middle`` of the movement (its start from and stop to rest).

    Parameters
    ----------
    points : array_like of shape (T, 3)
        Positions [m] every ``dt`` [s].

    Returns
    -------
    beta : float
        The exponent (NaN with fewer than 10 samples to fit).
    r2 : float
        The fit's coefficient of determination.
    """
    points = _points(points, least=10)
    dt = check_positive(dt, "dt")
    smooth = lowpass(points, dt, cutoff)
    velocity = np.gradient(smooth, dt, axis=0)
    acceleration = np.gradient(velocity, dt, axis=0)
    speed = np.linalg.norm(velocity, axis=1)
    curvature = np.linalg.norm(np.cross(velocity, acceleration), axis=1) / np.maximum(speed, 1e-12) ** 3
    radius = 1.0 / np.maximum(curvature, 1e-12)
    moving = np.flatnonzero(speed > share * speed.max())
    if moving.size < 10:
        return float("nan"), float("nan")
    first, last = moving[0], moving[-1]
    cut = int(round(middle * (last - first)))
    index = np.arange(first + cut, last - cut + 1)
    index = index[(speed[index] > share * speed.max()) & (radius[index] >= radii[0]) & (radius[index] <= radii[1])]
    if index.size < 10:
        return float("nan"), float("nan")
    x, y = np.log(radius[index]), np.log(speed[index])
    beta, k = np.polyfit(x, y, 1)
    residual = y - (beta * x + k)
    total = float(np.sum((y - y.mean()) ** 2))
    return float(beta), float(1.0 - np.sum(residual**2) / total) if total > 0 else float("nan")


def fitts_fit(distances, durations, width: float = 0.02) -> tuple[float, float, float]:
    """Least-squares line of movement durations against ``log2(2 D / W)``: (slope [s/bit], intercept [s], R^2).

    Parameters
    ----------
    distances : array_like of shape (n,)
        Straight distances of the movements [m], > 0.
    durations : array_like of shape (n,)
        Their durations [s].
    width : float
        Target width ``W`` [m].
    """
    d = np.asarray(distances, dtype=np.float64).ravel()
    t = np.asarray(durations, dtype=np.float64).ravel()
    if d.shape != t.shape or d.size < 3:
        raise InvalidInputError(f"distances and durations must be as many, at least 3, got {d.size} and {t.size}")
    if not (d > 0).all():
        raise InvalidInputError("distances must all be > 0")
    index = np.log2(2.0 * d / check_positive(width, "width"))
    slope, intercept = np.polyfit(index, t, 1)
    residual = t - (slope * index + intercept)
    total = np.sum((t - t.mean()) ** 2)
    return float(slope), float(intercept), float(1.0 - np.sum(residual**2) / total) if total > 0 else 0.0


@dataclass(frozen=True)
class MovementMeasures:
    """The measures of one movement (see the module's functions).

    Attributes
    ----------
    start, end : int
        Its first and last sample in the positions given.
    distance : float
        Straight distance between its ends [m].
    duration : float
        [s].
    path_ratio, largest_deviation, jerk_gap, peak_time, flat_share : float
    peak_acceleration : float
        [m/s^2].
    peak_speed : float
        [m/s].
    """

    start: int
    end: int
    distance: float
    duration: float
    path_ratio: float
    largest_deviation: float
    jerk_gap: float
    peak_time: float
    flat_share: float
    peak_acceleration: float
    peak_speed: float


def measure_movement(points, dt: float) -> MovementMeasures | None:
    """Every measure of the movement within ``points`` (a window that holds one movement, rest around it).

    The movement is the span with the speed of the low-passed positions above :data:`SPAN_SHARE`
    of its peak.  None when the hand moves less than 1 cm in the window.
    """
    points = _points(points, least=5)
    dt = check_positive(dt, "dt")
    smooth = lowpass(points, dt)
    speed = _speed(smooth, dt)
    first, last = movement_span(speed)
    part = points[first:last + 1]
    distance = float(np.linalg.norm(part[-1] - part[0]))
    if last - first < 4 or distance < 0.01:
        return None
    return MovementMeasures(
        start=first, end=last, distance=distance, duration=(last - first) * dt,
        path_ratio=path_ratio(part), largest_deviation=largest_deviation(part),
        jerk_gap=_jerk_gap(points, smooth, dt, (first, last), LOWPASS_HZ),
        peak_time=peak_time(speed), flat_share=flat_share(speed),
        peak_acceleration=_peak_acceleration(smooth, dt), peak_speed=float(speed.max()))


@dataclass(frozen=True)
class Movement:
    """One movement of a wrist in a motion, between the hand-over of its target and the next.

    Attributes
    ----------
    chain : str
        The arm.
    label : str
        The target's label.
    kind : str
        ``"reach"`` (from rest to rest), ``"rest"`` (back to the hanging rest, from rest), ``"path"``
        (a moving target) or ``"flowing"`` (started or ended in motion: co-articulation, a gesture cut short).
    measures : MovementMeasures
        Sample indices counted in the whole motion.
    time_scale : float
        The target's :attr:`~asmm.motion.TargetMark.time_scale` (1: planned at neutral speed, not slowed to
        arrive with another target).
    """

    chain: str
    label: str
    kind: str
    measures: MovementMeasures
    time_scale: float = 1.0


def movements(motion, chains=None, share: float = SPAN_SHARE, wrists: dict | None = None) -> list[Movement]:
    """The movements of the wrists of ``motion``, one per target mark where the wrist moved at least 1 cm.

    Parameters
    ----------
    motion : Motion
    chains : sequence of str, optional
        Arms to measure (both by default).
    share : float
        A movement starts (ends) at rest when the speed there is below ``share`` of its peak.
    wrists : dict of chain name to array of shape (T, 3), optional
        The wrist positions [m] to measure (read back from a BVH file, say); the motion's own by default.
    """
    names = [c for c in motion.character.chains if c.endswith("_arm")] if chains is None else list(chains)
    dt = motion.dt
    out = []
    for chain in names:
        raw = motion.control_points(chain) if wrists is None else as_float_array(wrists[chain], f"wrists[{chain!r}]",
                                                                                  shape=(motion.n_frames, 3))
        speed = _speed(lowpass(raw, dt), dt)
        # whether the hand is at rest at a hand-over: the speed of the step before it (the filter spreads what follows)
        step_speed = np.r_[0.0, np.linalg.norm(np.diff(raw, axis=0), axis=1) / dt]
        for mark in (m for m in motion.targets if m.chain == chain):
            i0 = int(np.searchsorted(motion.times, mark.start - 1e-9))
            i1 = int(np.searchsorted(motion.times, mark.end + 1e-9)) - 1
            if i1 - i0 < 5:
                continue
            measures = measure_movement(raw[i0:i1 + 1], dt)
            if measures is None:
                continue
            peak = speed[i0:i1 + 1].max()
            from_rest = step_speed[i0] < share * peak
            to_rest = step_speed[i1] < share * peak
            if mark.moving:
                kind = "path"
            elif from_rest and to_rest:
                kind = "rest" if mark.label == "rest" else "reach"
            else:
                kind = "flowing"
            measures = replace(measures, start=measures.start + i0, end=measures.end + i0)
            out.append(Movement(chain, mark.label, kind, measures, mark.time_scale))
    return out
