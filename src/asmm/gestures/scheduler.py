"""The real-time scheduler (paper section 7, figure 10): motor programs drive one controller per chain.

The scheduler runs at a fixed control rate (``dt``, 50 Hz by default).  At
every control step it hands over the targets whose time has come, advances
every controller by one step and records the joint angles of every chain: the
result is one :class:`~asmm.motion.Motion`.  :meth:`Scheduler.run` plays a
program in simulated time, as fast as it computes; the wall-clock mode
(:class:`~asmm.gestures.wall_clock.WallClock`) takes the same steps
(:meth:`Scheduler.playing`, :meth:`Scheduler.step`) at the pace of the wall
clock, with targets that arrive at any time from outside
(:meth:`Scheduler.hand_over`, :meth:`Scheduler.track`).

* Each arm has an :class:`~asmm.character.arm_controller.ArmController` (its wrist
  driven by an ASMM map when one is given, by GSMM otherwise, and a palm
  sub-loop); each finger an angle-driven
  :class:`~asmm.character.fingers.AngleController`.
* A target's :class:`~asmm.gestures.program.Expressivity` sets the loop
  parameters of every sub-loop it drives.
* **Synchronisation.**  When targets are handed over, the scheduler runs the
  controllers concerned ahead on copies (a dry run of the internal model)
  to predict when each sub-loop would arrive; the sub-loops of one target
  (wrist, palm, fingers) and of targets sharing a ``sync`` label are then
  slowed by :meth:`~asmm.control.settings.LoopParameters.time_scaled` with the
  ratio of their predicted arrival to the latest one (but not below
  :data:`MIN_TIME_SCALE`), so that they arrive together; a wrist waits only for the other wrist
  (a slower palm or fingers finish after it).  A moving target is tracked, not synchronised.
* **Co-articulation.**  A target is handed over at its time whatever the
  state of the previous one, and the loop's filter carries the motion over.
* A gesture ends when all its targets have been handed over and every
  sub-loop concerned has *arrived* -- reached its target within tolerance, or
  come to rest as near as it gets -- (or ``timeout`` has passed since the
  last hand-over), and then ``hold`` seconds more; the next gesture starts
  there.
"""

from __future__ import annotations


import numpy as np
from threadpoolctl import threadpool_limits

from ..character.arm import chain_name
from ..character.arm_controller import ArmController
from ..character.body import SIDES, Character
from ..character.fingers import AngleController
from ..character.hand import FINGER_NAMES, PALM_NORMALS
from ..character.parameters import ARM_PARAMETERS, FINGER_PARAMETERS, PALM_PARAMETERS
from ..character.stepping import step_controllers
from ..character.volumes import OBSTACLE_PARTS, body_ellipsoids
from ..errors import InvalidInputError
from ..motion import Caption, Motion, TargetMark
from ..validation import as_float_array, check_positive
from .hands import meet_hands
from .program import Expressivity, Gesture, HandTarget, MotorProgram
from .targets import hand_shape
from .units import Unit, apply_unit, dry_run, position_reached, unit_arrived

__all__ = ["Scheduler", "MIN_TIME_SCALE", "DT_RANGE"]

#: Synchronisation slows a sub-loop by at most this factor: one that is already at its target (a palm
#: that already faces the right way) keeps enough speed to hold it while the arm moves.
MIN_TIME_SCALE = 0.2

#: The units that move a wrist (synchronised with each other only, see Scheduler._synchronise).
_WRIST_PARTS = ("position", "rest")

#: Accepted control periods [s]: finer is slow for nothing, coarser makes the loops overshoot.
DT_RANGE = (0.001, 0.05)



class Scheduler:
    """Plays motor programs on a character.

    Parameters
    ----------
    character : Character, optional
    wrist_maps : dict of side to ASMMMap, optional
        Learned maps of the wrist chains (``arm_wrist_chain``); a side without
        a map is driven by GSMM.
    dt : float
        Control period [s], within :data:`DT_RANGE`.
    """

    def __init__(self, character: Character | None = None, wrist_maps: dict | None = None, dt: float = 0.02):
        self.character = Character() if character is None else character
        if not isinstance(self.character, Character):
            raise InvalidInputError(f"character must be a Character, got {character!r}")
        self.wrist_maps = dict(wrist_maps or {})
        unknown = set(self.wrist_maps) - set(SIDES)
        if unknown:
            raise InvalidInputError(f"wrist_maps keys must be 'right' or 'left', got {sorted(unknown)}")
        self.dt = check_positive(dt, "dt")
        #: The body volumes the arms keep out of.
        self.body = tuple(body_ellipsoids(self.character.height, OBSTACLE_PARTS))
        if not DT_RANGE[0] <= self.dt <= DT_RANGE[1]:
            raise InvalidInputError(f"dt must be between {DT_RANGE[0]} and {DT_RANGE[1]} s, got {dt!r}")
        #: Called as ``listener(time, targets, expressivity, tracker)`` at every hand-over (``tracker`` is
        #: the moving position of a tracked target, see :meth:`track`, None otherwise): what the wall-clock
        #: mode records to write a gesture file.
        self.listener = None
        self._tracks: dict = {}

    # ------------------------------------------------------------------ set-up
    @property
    def position_tolerance(self) -> float:
        """How near [m] a wrist must come for its target to count as reached."""
        return ARM_PARAMETERS.tolerance

    def controllers(self) -> dict:
        """Fresh controllers at the rest pose (arms hanging, hands relaxed): chain name -> controller."""
        out = {}
        relaxed = hand_shape("relaxed")
        for side in SIDES:
            arm = self.character.arm(side)
            out[arm.name] = ArmController(
                arm,
                self.wrist_maps.get(side),
                PALM_NORMALS[side],
                position_params=_with_dt(ARM_PARAMETERS, self.dt),
                palm_params=_with_dt(PALM_PARAMETERS, self.dt),
                body=self.body,
                height=self.character.height,
            )
        for side in SIDES:
            for finger, chain in zip(FINGER_NAMES, self.character.fingers(side)):
                out[chain.name] = AngleController(
                    chain, _with_dt(FINGER_PARAMETERS, self.dt), q0=relaxed[finger]
                )
        return out

    # ------------------------------------------------------------------ run
    def run(self, program: MotorProgram, progress=None) -> Motion:
        """Play ``program`` from the rest pose, in simulated time.

        Parameters
        ----------
        program : MotorProgram
        progress : callable, optional
            Called as ``progress(done_gestures, n_gestures)``.

        Returns
        -------
        Motion
        """
        if not isinstance(program, MotorProgram):
            raise InvalidInputError(f"program must be a MotorProgram, got {program!r}")
        self.start()
        with threadpool_limits(1):  # one query per step: extra OpenMP threads only cost time
            for i, gesture in enumerate(program.gestures):
                for _ in self.playing(gesture):
                    self.step()
                if progress is not None:
                    progress(i + 1, len(program.gestures))
        return self.motion()

    # ------------------------------------------------------------------ stepping (offline and live)
    @property
    def time(self) -> float:
        """The scheduler's clock [s]: control steps taken since :meth:`start` times ``dt``."""
        return self._t

    @property
    def n_recorded(self) -> int:
        """How many samples are recorded (kept since the last :meth:`forget`)."""
        return len(self._times)

    @property
    def states(self) -> dict:
        """The controllers of the current run (chain name -> controller), see :meth:`start`."""
        return self._ctrl

    def start(self) -> dict:
        """Begin a run: fresh controllers at the rest pose, an empty record; returns the controllers.

        :meth:`run` calls it; the wall-clock mode (:class:`~asmm.gestures.wall_clock.WallClock`) too.
        """
        self._ctrl = self.controllers()
        self._steps = 0
        self._t = 0.0
        self._times, self._q, self._errors = [], {n: [] for n in self._ctrl}, {n: [] for n in self._ctrl}
        self._marks: list[dict] = []
        self._captions: list[Caption] = []
        self._tracks = {}
        self._record(self._ctrl)
        return self._ctrl

    def step(self) -> None:
        """Advance every controller by one control step and record the angles."""
        self._step(self._ctrl)

    def playing(self, gesture: Gesture):
        """The control steps of one gesture: a generator that yields whenever a step is due.

        It hands the targets over when their time comes (on the scheduler's
        clock) and ends when the gesture is over; the caller takes the step
        (:meth:`step`) at each yield, at once (:meth:`run`) or at the pace of
        the wall clock.  Its caption is recorded when it ends.
        """
        ctrl = self._ctrl
        start = self._t
        pending = list(gesture.targets)
        active_units: list[Unit] = []
        last_handover = start
        eps = 1e-9
        stepped = False
        while True:
            due = [t for t in pending if start + t.at <= self._t + eps]
            if due:
                pending = pending[len(due):]
                units = self.hand_over(due, gesture.expressivity, gesture.timeout)
                replaced = set().union(*(u.slots for u in units))
                active_units = [u for u in active_units if not (u.slots & replaced)] + units
                last_handover = self._t
            if not pending and stepped and (self._t - last_handover >= gesture.timeout
                                            or all(unit_arrived(ctrl[u.chain], u) for u in active_units)):
                break
            yield
            stepped = True
        hold_until = self._t + gesture.hold
        while self._t < hold_until - eps:
            yield
        self._captions.append(Caption(start, self._t, gesture.name))

    def motion(self) -> Motion:
        """The motion recorded since :meth:`start` (since the last :meth:`forget`), its times from 0 there."""
        end = self._t
        t0 = self._times[0]
        marks = tuple(
            TargetMark(m["chain"], max(m["start"], t0) - t0, m.get("end", end) - t0, m["position"], m["label"],
                       None if m.get("reached_at") is None else m["reached_at"] - t0, m.get("moving", False),
                       m.get("time_scale", 1.0))
            for m in self._marks if m.get("end", end) >= t0
        )
        captions = tuple(Caption(max(c.start, t0) - t0, c.end - t0, c.text) for c in self._captions if c.end >= t0)
        return Motion(
            self.character,
            np.array(self._times) - t0,
            {n: np.array(v) for n, v in self._q.items()},
            marks,
            captions,
            {n: np.array(v) for n, v in self._errors.items()},
        )

    def forget(self, keep: int = 1) -> None:
        """Drop all but the last ``keep`` recorded samples (and the marks and captions that ended before them).

        The wall-clock mode keeps a short history while nothing is recorded.
        """
        keep = max(1, int(keep))
        drop = len(self._times) - keep
        if drop <= 0:
            return
        del self._times[:drop]
        for name in self._q:
            del self._q[name][:drop]
            del self._errors[name][:drop]
        t0 = self._times[0]
        self._marks = [m for m in self._marks if m.get("end", np.inf) >= t0]
        self._captions = [c for c in self._captions if c.end >= t0]

    def _record(self, ctrl) -> None:
        self._times.append(self._t)
        for name, c in ctrl.items():
            self._q[name].append(c.q.copy())
            self._errors[name].append(c.error())
        for m in self._marks:
            if "end" not in m and m.get("reached_at") is None and position_reached(ctrl[m["chain"]], m["path_end"]):
                m["reached_at"] = self._t

    def _step(self, ctrl) -> None:
        step_controllers(ctrl.values())
        self._steps += 1
        self._t = self._steps * self.dt
        self._record(ctrl)

    def hand_over(self, due: list, expressivity: Expressivity | None = None, horizon: float = 6.0) -> list:
        """Give targets to their controllers now, synchronised; returns the sub-loops concerned.

        Parameters
        ----------
        due : list of HandTarget
            Their ``at`` is not read: they are handed over at once.
        expressivity : Expressivity, optional
            The gesture's, for the targets that have none of their own (neutral by default).
        horizon : float
            How far ahead [s] the synchronisation's dry run looks (the gesture's ``timeout``).
        """
        ctrl = self._ctrl
        gesture_expressivity = Expressivity() if expressivity is None else expressivity
        units = []
        for target in due:
            expressivity = gesture_expressivity if target.expressivity is None else target.expressivity
            group = target.sync if target.sync is not None else f"target-{id(target)}"
            arm_name = chain_name(target.side, "arm")
            arm = ctrl[arm_name]
            pos_params, palm_params = arm.neutral_params
            if target.position is not None or target.path is not None:
                goal = target.position if target.path is None else target.position_at
                units.append(Unit(arm_name, "position", "track" if target.moving else group,
                                   expressivity.apply(pos_params), goal, target.path_end, target))
            if target.rest:  # both sub-loops back to the rest angles, each with its own parameters
                units.append(Unit(arm_name, "rest", group, expressivity.apply(pos_params), None, 0.0, target,
                                   expressivity.apply(palm_params)))
            if target.palm is not None:
                units.append(Unit(arm_name, "palm", group, expressivity.apply(palm_params), target.palm))
            if target.shape is not None:
                for finger in FINGER_NAMES:
                    name = chain_name(target.side, finger)
                    params = expressivity.apply(ctrl[name].neutral_params)
                    units.append(Unit(name, "shape", group, params, target.shape[finger]))
        kept = []
        for unit in units:  # two targets of one hand handed over together: the later one wins
            kept = [u for u in kept if not (u.slots & unit.slots)] + [unit]
        units = kept
        meet_hands(units, ctrl, self.character.height, gesture_expressivity, horizon, self.dt)
        self._synchronise(units, ctrl, horizon)
        if self.listener is not None:
            self.listener(self._t, list(due), gesture_expressivity, None)
        for unit in units:  # each target handed over once, with its synchronised parameters
            if unit.part in ("position", "rest"):
                self._open_mark(unit.chain, unit.source, ctrl[unit.chain],
                                position=unit.target if unit.part == "position" and not callable(unit.target) else None,
                                time_scale=ctrl[unit.chain].time_scale(unit.params))
            apply_unit(ctrl[unit.chain], unit, unit.params)
        return units

    def track(self, side: str, position, expressivity: Expressivity | None = None) -> bool:
        """Move the wrist target of ``side`` that is being tracked (a target dragged from outside).

        The first call hands over a moving target (a tracked path, not
        synchronised) that follows ``position``; later calls move it without a
        new hand-over, so the loop's GO signal carries on, until another
        target takes the wrist.

        Returns
        -------
        bool
            True when this call handed a new tracked target over.
        """
        position = as_float_array(position, "position", shape=(3,))
        arm_name = chain_name(side, "arm")
        arm = self._ctrl[arm_name]
        tracker = self._tracks.get(side)
        if tracker is not None and arm.target_position is tracker:
            tracker.position = position
            for m in self._marks:
                if m["chain"] == arm_name and "end" not in m:
                    m["position"] = position
            return False
        tracker = self._tracks[side] = _Track(position)
        expressivity = Expressivity() if expressivity is None else expressivity
        source = HandTarget(side, position=position, label="dragged")
        params = expressivity.apply(arm.neutral_params[0])
        if self.listener is not None:
            self.listener(self._t, [source], expressivity, tracker)
        self._open_mark(arm_name, source, arm, moving=True)
        apply_unit(arm, Unit(arm_name, "position", "track", params, tracker, 0.0, source), params)
        return True

    def _synchronise(self, units: list, ctrl, horizon: float) -> None:
        """Slow the sub-loops of each synchronised group so that they arrive together (scales the units' parameters)."""
        groups = {}
        for u in units:
            if u.group != "track":
                groups.setdefault(u.group, []).append(u)
        groups = {g: us for g, us in groups.items() if len(us) > 1}
        if not groups:
            return
        arrival = dry_run(ctrl, units, [u for us in groups.values() for u in us], horizon, self.dt)
        for us in groups.values():
            times = [arrival[(u.chain, u.part)] for u in us]
            finite = [t for t in times if t is not None and t > 0]
            if not finite:
                continue
            # a wrist waits for the other wrist, not for a palm or fingers slower than it (they finish after)
            arms = [t for u, t in zip(us, times) if u.part in _WRIST_PARTS and t is not None and t > 0]
            for u, t in zip(us, times):
                latest = max(arms, default=0.0) if u.part in _WRIST_PARTS else max(finite)
                if t is not None and 0 < t < latest:
                    u.scaled(max(t / latest, MIN_TIME_SCALE))

    def _open_mark(self, chain: str, target: HandTarget, arm, moving: bool | None = None, position=None,
                   time_scale: float = 1.0) -> None:
        for m in self._marks:
            if m["chain"] == chain and "end" not in m:
                m["end"] = self._t
        if position is None:
            position = arm.rest_wrist if target.rest else target.final_position
        moving = target.moving if moving is None else moving
        self._marks.append({"chain": chain, "start": self._t, "position": np.array(position),
                            "label": target.label, "path_end": target.path_end, "moving": moving,
                            "time_scale": float(time_scale)})


class _Track:
    """The moving position of a tracked target: a path whose point is set from outside."""

    def __init__(self, position: np.ndarray):
        self.position = position

    def __call__(self, elapsed: float) -> np.ndarray:
        return self.position


def _with_dt(params, dt):
    return params if params.dt == dt else params.replace(dt=dt)
