"""The wall-clock mode of the scheduler: controllers stepped in real time, targets arriving from outside.

:class:`WallClock` runs a :class:`~asmm.gestures.scheduler.Scheduler` in a
thread of its own, one control step every ``dt`` seconds of wall time (50 Hz
by default), with the scheduler's own code: a gesture is played by
:meth:`Scheduler.playing <asmm.gestures.scheduler.Scheduler.playing>`, a target
is handed over by :meth:`Scheduler.hand_over
<asmm.gestures.scheduler.Scheduler.hand_over>` (synchronised as offline), a
dragged target is tracked by :meth:`Scheduler.track
<asmm.gestures.scheduler.Scheduler.track>`.  Other threads (a viewer, a test)
call :meth:`WallClock.give`, :meth:`WallClock.track` and :meth:`WallClock.play`
at any time: the requests are queued and carried out at the start of the next
control step, in the order they came.  After every step the pose and the
loop's numbers are published as a :class:`Snapshot`.

While nothing is recorded only the last few seconds are kept; between
:meth:`WallClock.start_recording` and :meth:`WallClock.stop_recording`
everything is, and the result is a :class:`Recording`: the motion and the
targets handed over, from which a gesture file that replays it is written
(:func:`Recording.program`).
"""

from __future__ import annotations

import collections
import logging
import queue
import threading
import time
from dataclasses import dataclass, field

import numpy as np
from threadpoolctl import threadpool_limits

from ..character.arm import ARM_REST, SIDES, chain_name
from ..character.hand import FINGER_NAMES
from ..character.parameters import REST_TOLERANCE
from ..errors import InvalidInputError
from ..motion import Motion
from .program import Expressivity, Gesture, HandTarget, MotorProgram
from .scheduler import Scheduler
from .targets import hand_shape

__all__ = ["WallClock", "Snapshot", "Recording", "HISTORY_SECONDS"]

log = logging.getLogger(__name__)

#: Seconds of motion kept while nothing is recorded (the wrist trails need a little).
HISTORY_SECONDS = 4.0
#: Steps over which the step time and the control rate are measured.
_WINDOW = 100
#: A tracked target that moved less than this [m] since its last path point adds no point to the recording.
_PATH_STEP = 0.002


@dataclass(frozen=True)
class Snapshot:
    """The state published after a control step.

    Attributes
    ----------
    time : float
        The scheduler's clock [s].
    q : dict of chain name to ndarray
        Joint angles [rad].
    targets : dict of side to ndarray of shape (3,) or None
        The wrist target of each hand now [m].
    distance : dict of side to float
        Distance of each wrist to its target [m] (NaN without one).
    rate_hz : float
        Control steps taken per second of wall time over the last :data:`_WINDOW` steps.
    step_ms : float
        Median time of a control step (the controllers and the recording) over them [ms].
    step_p99_ms : float
        Their 99th percentile [ms].
    playing : str
        The gesture being played ("" for none).
    recording : bool
    """

    time: float
    q: dict
    targets: dict
    distance: dict
    rate_hz: float = float("nan")
    step_ms: float = float("nan")
    step_p99_ms: float = float("nan")
    playing: str = ""
    recording: bool = False


@dataclass
class _Event:
    """A hand-over seen while recording: when [s, from the start of the recording], what, how."""

    at: float
    targets: list
    expressivity: Expressivity
    tracker: object = None
    path: list = field(default_factory=list)  # (t from the hand-over [s], position) of a tracked target


@dataclass(frozen=True)
class Recording:
    """What was played between :meth:`WallClock.start_recording` and :meth:`WallClock.stop_recording`.

    Attributes
    ----------
    motion : Motion
        Every control step, times from 0.
    events : tuple
        The targets handed over, in order (a tracked target with the path it followed).
    """

    motion: Motion
    events: tuple

    def program(self, name: str = "recording") -> MotorProgram:
        """A motor program that replays the recording: one gesture, every target at its time.

        A tracked (dragged) target becomes a moving target along the points
        it went through.  The gesture's expressivity is that of the first
        target; a later target handed over with another keeps its own
        (:attr:`HandTarget.expressivity <asmm.gestures.program.HandTarget.expressivity>`);
        the gesture's ``hold`` lasts until the end of the recording.  When the
        recording started away from the rest pose, a first gesture brings each
        hand there (its wrist, palm and fingers as they were), so the replay
        starts from about the same pose.

        Raises
        ------
        InvalidInputError
            If nothing was handed over while recording.
        """
        targets = []
        first = self.events[0].expressivity if self.events else None
        for event in self.events:
            for target in event.targets:
                own = target.expressivity if target.expressivity is not None else event.expressivity
                own = None if own == first else own
                if event.tracker is not None:
                    # a path even of one point: a dragged target is tracked from where the hand is, as it was live
                    points = [(t, p) for t, p in event.path] or [(0.0, target.position)]
                    path = np.array([[t, *p] for t, p in points])
                    target = HandTarget(target.side, event.at, path=path, label="dragged", expressivity=own)
                else:
                    target = HandTarget(target.side, event.at, position=target.position, path=target.path,
                                        palm=None if target.rest else target.palm, shape=target.shape,
                                        label=target.label, sync=target.sync, rest=target.rest, expressivity=own)
                targets.append(target)
        if not targets:
            raise InvalidInputError("nothing was handed over while recording: there is no gesture to write")
        last = max(t.at + t.path_end for t in targets)
        hold = float(np.clip(self.motion.duration - last, 0.0, 600.0))
        gesture = Gesture(name, tuple(targets), first, hold=min(hold, 5.0),
                          timeout=max(6.0, min(600.0, self.motion.duration)))
        start = self._start_targets()
        return MotorProgram(((Gesture("to the start of the recording", start),) if start else ()) + (gesture,),
                            name=name)

    def _start_targets(self) -> list:
        """Targets for the pose of each hand that was not at rest when the recording started."""
        motion, out = self.motion, []
        relaxed = hand_shape("relaxed")
        for side in SIDES:
            arm = motion.q[chain_name(side, "arm")][0]
            shape = {f: motion.q[chain_name(side, f)][0] for f in FINGER_NAMES}
            if np.max(np.abs(arm - ARM_REST)) < REST_TOLERANCE and all(np.allclose(shape[f], relaxed[f], atol=1e-3)
                                                            for f in FINGER_NAMES):
                continue
            out.append(HandTarget(side, position=motion.control_points(chain_name(side, "arm"))[0],
                                  palm=motion.palm_normals(side)[0], shape=shape, label="start of the recording",
                                  sync="start"))
        return out


class WallClock:
    """A scheduler stepped on the wall clock, in a thread of its own.

    Parameters
    ----------
    scheduler : Scheduler
        Its controllers are made afresh (:meth:`Scheduler.start`).
    on_step : callable, optional
        Called with each :class:`Snapshot`, in the control thread (keep it short).

    Examples
    --------
    >>> from asmm.gestures.scheduler import Scheduler
    >>> clock = WallClock(Scheduler())
    >>> clock.track("right", [0.2, 0.3, 1.25])
    >>> for _ in range(5):  # without start(): one step at a time
    ...     clock.step_now()
    >>> clock.snapshot().time
    0.1
    """

    def __init__(self, scheduler: Scheduler, on_step=None):
        if not isinstance(scheduler, Scheduler):
            raise InvalidInputError(f"scheduler must be a Scheduler, got {scheduler!r}")
        self.scheduler = scheduler
        self.dt = scheduler.dt
        self.on_step = on_step
        self._requests: queue.SimpleQueue = queue.SimpleQueue()
        self._queue: collections.deque = collections.deque()  # gestures still to play
        self._gesture = None  # (Gesture, generator) being played
        self._step_times = collections.deque(maxlen=_WINDOW)
        self._tick_starts = collections.deque(maxlen=_WINDOW)
        self._recording = None  # (first sample index, start time, events) while recording
        self._stop = threading.Event()
        self._thread = None
        self._lock = threading.Lock()  # one step at a time (the thread, or step_now)
        self._failure = ""  # the last error of a control step, logged once
        scheduler.start()
        scheduler.listener = self._handed_over
        self._snapshot = self._make_snapshot()

    # ------------------------------------------------------------------ requests (any thread)
    def give(self, targets, expressivity: Expressivity | None = None) -> None:
        """Hand ``targets`` (a HandTarget or a list of them) over at the next control step.

        They are synchronised as the targets of one gesture; ``at`` is not read.
        """
        targets = [targets] if isinstance(targets, HandTarget) else list(targets)
        if not targets or not all(isinstance(t, HandTarget) for t in targets):
            raise InvalidInputError(f"targets must be HandTargets, got {targets!r}")
        self._requests.put(lambda: self.scheduler.hand_over(targets, expressivity))

    def track(self, side: str, position, expressivity: Expressivity | None = None) -> None:
        """Move the dragged wrist target of ``side`` to ``position`` [m] at the next control step (see
        :meth:`Scheduler.track <asmm.gestures.scheduler.Scheduler.track>`)."""
        if side not in SIDES:
            raise InvalidInputError(f"side must be one of {SIDES}, got {side!r}")
        position = np.array(position, dtype=np.float64)
        if position.shape != (3,) or not np.all(np.isfinite(position)):
            raise InvalidInputError(f"position must be 3 finite numbers [m], got {position!r}")
        self._requests.put(lambda: self.scheduler.track(side, position, expressivity))

    def play(self, program: MotorProgram) -> None:
        """Play the gestures of ``program`` from where the hands are, instead of what was being played."""
        if not isinstance(program, MotorProgram):
            raise InvalidInputError(f"program must be a MotorProgram, got {program!r}")

        def request():
            self._queue.clear()
            self._queue.extend(program.gestures)
            self._gesture = None
        self._requests.put(request)

    def stop_playing(self) -> None:
        """Stop the gestures being played (the hands stay where their loops take them)."""
        def request():
            self._queue.clear()
            self._gesture = None
        self._requests.put(request)

    def start_recording(self) -> None:
        """Keep everything from the next control step on (see :meth:`stop_recording`)."""
        def request():
            s = self.scheduler
            self._recording = (s.n_recorded - 1, s.time, [])
        self._requests.put(request)

    def stop_recording(self, timeout: float = 5.0) -> Recording:
        """End the recording and return it (waits for the control thread to carry the request out).

        Raises
        ------
        InvalidInputError
            If nothing is being recorded.
        """
        done = queue.SimpleQueue()

        def request():
            if self._recording is None:
                done.put(None)
                return
            first, _, events = self._recording
            self._recording = None
            s = self.scheduler
            s.forget(s.n_recorded - first)  # the history from the start of the recording
            done.put(Recording(s.motion(), tuple(events)))
            s.forget(max(1, int(HISTORY_SECONDS / self.dt)))
        self._requests.put(request)
        if self._thread is None or not self._thread.is_alive():
            self.step_now()
        result = done.get(timeout=timeout)
        if result is None:
            raise InvalidInputError("nothing is being recorded: call start_recording first")
        return result

    def snapshot(self) -> Snapshot:
        """The state after the last control step."""
        return self._snapshot

    # ------------------------------------------------------------------ the control thread
    def start(self) -> "WallClock":
        """Start stepping in a thread at 1/dt steps per second of wall time; returns self."""
        if self._thread is not None and self._thread.is_alive():
            return self
        self._stop.clear()
        self._thread = threading.Thread(target=self._run, name="asmm-wall-clock", daemon=True)
        self._thread.start()
        return self

    def close(self) -> None:
        """Stop the control thread (and wait for it)."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
            self._thread = None

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.close()

    def _run(self) -> None:
        with threadpool_limits(1):  # one query per step: extra OpenMP threads only cost time
            next_tick = time.perf_counter()
            while not self._stop.is_set():
                self.step_now()
                next_tick += self.dt
                delay = next_tick - time.perf_counter()
                if delay > 0:
                    self._stop.wait(delay)
                elif delay < -10 * self.dt:  # far behind (a long dry run): start the beat again, no burst
                    next_tick = time.perf_counter()

    def step_now(self) -> None:
        """Carry out the queued requests and take one control step now (what the thread does every ``dt``)."""
        with self._lock:
            started = time.perf_counter()
            self._tick_starts.append(started)
            while True:
                try:
                    request = self._requests.get_nowait()
                except queue.Empty:
                    break
                try:
                    request()
                except Exception as exc:  # a request from outside never stops the loop
                    log.warning("request ignored: %s", exc)
            try:
                self._advance()
            except Exception as exc:  # the loop goes on: the gesture being played is dropped, said once
                if str(exc) != self._failure:
                    log.exception("control step failed; the gesture being played is dropped")
                self._failure = str(exc)
                self._queue.clear()
                self._gesture = None
            self._step_times.append(time.perf_counter() - started)
            self._snapshot = self._make_snapshot()
        if self.on_step is not None:
            self.on_step(self._snapshot)

    def _advance(self) -> None:
        s = self.scheduler
        while self._gesture is None and self._queue:
            gesture = self._queue.popleft()
            self._gesture = (gesture, s.playing(gesture))
        if self._gesture is not None:
            try:
                next(self._gesture[1])  # hands over what is due; ends when the gesture is over
            except StopIteration:
                self._gesture = None
                return self._advance()
        s.step()
        if self._recording is not None:
            self._follow_paths()
        elif s.n_recorded > 2 * HISTORY_SECONDS / self.dt:
            s.forget(int(HISTORY_SECONDS / self.dt))

    def _handed_over(self, t, targets, expressivity, tracker) -> None:
        if self._recording is None:
            return
        _, start, events = self._recording
        event = _Event(round(t - start, 6), list(targets), expressivity, tracker)
        if tracker is not None:
            event.path.append((0.0, np.array(tracker.position)))
        events.append(event)

    def _follow_paths(self) -> None:
        """Add the points a tracked target went through to its event (while it is the wrist's target)."""
        s = self.scheduler
        _, start, events = self._recording
        for side in SIDES:
            arm = s.states[chain_name(side, "arm")]
            for event in reversed(events):
                if event.tracker is not None and event.targets[0].side == side:
                    if arm.target_position is event.tracker:
                        last = event.path[-1][1]
                        position = np.array(event.tracker.position)
                        if np.linalg.norm(position - last) >= _PATH_STEP:
                            t = round(s.time - start - event.at, 6)
                            held = round(t - self.dt, 6)
                            if held > event.path[-1][0] + 1e-9:  # it stood still until the last step
                                event.path.append((held, last))
                            if t > event.path[-1][0]:
                                event.path.append((t, position))
                    break

    def _make_snapshot(self) -> Snapshot:
        s = self.scheduler
        ctrl = s.states
        targets, distance = {}, {}
        for side in SIDES:
            arm = ctrl[chain_name(side, "arm")]
            target = arm.current_target_position()
            targets[side] = None if target is None else np.array(target)
            distance[side] = arm.position_distance()
        steps = sorted(self._step_times)  # [s]; the median and the 99th percentile read off it
        starts = self._tick_starts
        rate = (len(starts) - 1) / (starts[-1] - starts[0]) if len(starts) > 1 and starts[-1] > starts[0] else float("nan")
        return Snapshot(
            s.time, {name: c.q.copy() for name, c in ctrl.items()}, targets, distance, rate,
            _quantile(steps, 0.5) * 1e3,
            _quantile(steps, 0.99) * 1e3,
            "" if self._gesture is None else self._gesture[0].name,
            self._recording is not None,
        )


def _quantile(ordered: list, share: float) -> float:
    """The ``share`` quantile of sorted numbers, interpolated between neighbours as ``np.quantile`` (NaN for none)."""
    if not ordered:
        return float("nan")
    position = share * (len(ordered) - 1)
    below = int(position)
    above = min(below + 1, len(ordered) - 1)
    return ordered[below] + (position - below) * (ordered[above] - ordered[below])
