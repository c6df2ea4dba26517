"""The controller of an arm (paper section 7): a wrist position loop and a palm sub-loop sharing its time.

:class:`ArmController` keeps the state of the 7-DOF arm in two sub-loops
(:class:`~asmm.character.subloop.SubLoop`) stepped at the control rate while targets come and go:
a *position* loop moves the four shoulder and elbow joints to bring the wrist to its target (ASMM
with a learned map of the wrist, or GSMM), along a planned trajectory
(:mod:`asmm.character.tracking`); a *palm* sub-loop turns the forearm and wrist joints and swivels
the whole arm about the shoulder-wrist line (none of which moves the wrist centre) to bring the palm
normal ``n(q)`` to its target ``n_c`` along the gradient of ``E_palm = |n(q) - n_c|^2``
(:class:`~asmm.character.palm.PalmNormalGradient`); a turn of the swivel is carried out on the
shoulder by :func:`~asmm.character.arm.swivel_shoulder`.  The arm keeps out of the body
(:class:`~asmm.character.body_avoidance.BodyAvoidance`) and of the other arm
(:mod:`asmm.character.contacts`), and turns to a natural posture
(:class:`~asmm.character.swivel.SwivelPosture`); the scheduler drives one per chain
(:func:`~asmm.character.stepping.step_controllers`).  Constants: :mod:`asmm.character.parameters`.
"""

from __future__ import annotations

import copy
from typing import Callable

import numpy as np

from ..control.direction import LearnedDirection, gradient_model
from ..control.learned_map import ASMMMap
from ..control.online import OnlineDirection, OnlineLearning
from ..control.settings import LoopParameters
from ..control.trajectory import ArcTimedPath, Plan, bell_stretch, reach_duration
from ..errors import InvalidInputError
from ..kinematics.chain import KinematicChain
from ..validation import as_float_array
from .arm import ARM_REST, DISTAL_JOINTS, POSITION_JOINTS, WRIST_FRAME, arm_wrist_chain, check_arm, swivel_shoulder
from .body_avoidance import BodyAvoidance
from .contacts import arm_capsules, arm_gap, contacts, keep_apart, limb_geometry, side_gaps
from .palm import PalmNormalGradient
from .parameters import (ARM_PARAMETERS, COMFORT_ELBOW_RISE, COMFORT_WRIST_FLEXION, FEEDBACK_SPEED, HAND_RADIUS,
                         HOLD_PROGRESS, HOLD_TIME, LEAVE_CONTACT_GAP, PALM_PARAMETERS, POSTURE_STALL, POSTURE_TOLERANCE,
                         REST_BELL, REST_TOLERANCE, SKIN, SMALLEST_TURN, SPEED_CAP, TOUCHING_GAP, TRANSPORT_DISTANCE)
from .swivel import SwivelPosture
from .subloop import SubLoop, drive_joints
from .tracking import StepObserver, joined_path, tracking_gain, way_out_of_rest
from .volumes import REFERENCE_HEIGHT

__all__ = ["ArmController"]


class ArmController:
    """A 7-DOF arm: a wrist position loop (ASMM or GSMM) and a palm orientation sub-loop.

    Parameters
    ----------
    arm : KinematicChain
        An arm made by :func:`~asmm.character.arm.human_arm`.
    wrist_map : ASMMMap or None
        A map learned for :func:`~asmm.character.arm.arm_wrist_chain` of
        ``arm``; None drives the wrist with GSMM (the analytic gradient).
    palm_normal : array_like of shape (3,)
        The palm normal in the frame of the last wrist joint.
    position_params, palm_params : LoopParameters, optional
        Neutral parameters (:data:`ARM_PARAMETERS`, :data:`PALM_PARAMETERS`).
    q0 : array_like of shape (7,), optional
        Initial angles [rad] (the rest posture, :data:`~asmm.character.arm.ARM_REST`).
    body : sequence of Ellipsoid, optional
        The body volumes the arm keeps out of (none by default; the scheduler
        gives the character's :data:`~asmm.character.volumes.OBSTACLE_PARTS`).
    height : float
        Body height [m], for the limb radii.
    natural_posture : bool
        Turn the swivel towards the natural elbow position (:class:`~asmm.character.swivel.SwivelPosture`);
        False leaves the swivel to the palm alone.
    online : OnlineLearning, optional
        Let the wrist map keep learning from every step of the position loop
        (:mod:`asmm.control.online`; needs ``wrist_map``).  None (the default) leaves the map as learned.
    leave_rest : bool
        A reach from the rest posture follows the joint-space way the loop finds on a copy of the arm
        (see :meth:`set_position`); False tracks the straight line from rest too.

    Attributes
    ----------
    others : tuple of capsules
        The other arm's forearm and hand (:meth:`capsules`), kept out of as obstacles while the wrist tracks
        its plan (:data:`ARMS_MARGIN`); :func:`~asmm.character.stepping.step_controllers` sets them before each
        step, none by default.
    position_model : DirectionModel
        The direction of the wrist position loop over the four shoulder and elbow joints.
    palm_model : PalmNormalGradient
        The direction of the palm sub-loop over the swivel and the three distal joints.
    posture_model : SwivelPosture or None
        The swivel's posture task: alone while there is no palm target, and within ``palm_model``.
    """

    def __init__(self, arm: KinematicChain, wrist_map: ASMMMap | None, palm_normal, position_params=None,
                 palm_params=None, q0=None, body=(), height: float = REFERENCE_HEIGHT, natural_posture: bool = True,
                 online: OnlineLearning | None = None, leave_rest: bool = True):
        self.arm = check_arm(arm)
        self.wrist = arm_wrist_chain(arm)
        body = tuple(body)
        if online is not None and wrist_map is None:
            raise InvalidInputError("online learning needs a wrist map (wrist_map): GSMM has nothing to learn")
        #: The online-learning wrist direction (None when the map does not learn).
        self.online_model = None if online is None else OnlineDirection(self.wrist, wrist_map, online)
        if not isinstance(leave_rest, (bool, np.bool_)):
            raise InvalidInputError(f"leave_rest must be True or False, got {leave_rest!r}")
        self.leave_rest = bool(leave_rest)
        if self.online_model is not None:
            self.position_model = self.online_model
        else:
            self.position_model = gradient_model(self.wrist) if wrist_map is None else LearnedDirection(self.wrist, wrist_map)
        if body:
            self.position_model = BodyAvoidance(self.position_model, body, radius=HAND_RADIUS * height / REFERENCE_HEIGHT, height=height)
        self.posture_model = SwivelPosture(arm, body, height) if natural_posture else None
        self.palm_model = PalmNormalGradient(arm, palm_normal, posture=self.posture_model, wrist_flexion=COMFORT_WRIST_FLEXION)
        #: The palm while the wrist is carried to a far target: the distal joints turn it, the swivel keeps
        #: the natural posture of the wrist where it is (a swivel chosen for the palm on the way would be
        #: one for the wrong place, and may leave the shoulder against a stop there).
        self.transport_model = PalmNormalGradient(arm, palm_normal, posture=self.posture_model, swivel=False,
                                                  wrist_flexion=COMFORT_WRIST_FLEXION)
        self.resting = False
        self._posture_best = None  # (smallest swivel error [rad], when [s], current error [rad]), see _track_posture
        #: Where the wrist centre is at rest [m], shape (3,).
        self.rest_wrist = arm.frames(ARM_REST)[WRIST_FRAME, :3, 3]
        q0 = ARM_REST.copy() if q0 is None else as_float_array(q0, "q0", shape=(7,))
        q0 = np.clip(q0, arm.lower, arm.upper)
        self._comfort_rise = COMFORT_ELBOW_RISE * height / REFERENCE_HEIGHT
        side = "left" if arm.base[0, 3] < 0 else "right"
        self._limb_radii, self._knuckle = limb_geometry(side, height)
        self.others = ()
        #: x [m] of the plane between this hand and the other while the two meet (see :meth:`set_position`), or None.
        self.midline: float | None = None
        self._side = -1.0 if side == "left" else 1.0  # the sign of x on this arm's side of the body
        self._pos = SubLoop(self.position_model, q0[POSITION_JOINTS], ARM_PARAMETERS if position_params is None else position_params)
        # the palm sub-loop moves the swivel angle (a virtual, unbounded coordinate) and the distal joints
        self._palm = SubLoop(self.palm_model, np.r_[0.0, q0[DISTAL_JOINTS]],
                              PALM_PARAMETERS if palm_params is None else palm_params)
        self.target_position: np.ndarray | Callable | None = None
        self._path_start = 0.0
        self._clock = 0.0  # control time since the controller was made [s]: the plans' clock
        self._plan = None  # the planned wrist trajectory (a Plan, for a fixed target), or the rest's (an ArcTimedPath)
        self._path = None  # (clock at the hand-over, the offset of the wrist from the path's start [m], its duration [s])
        self._observed = StepObserver()  # the wrist's displacement per radian, the direction's miss, what was asked
        self._hold = (np.inf, 0.0)  # (best distance to the target [m], when [s]) once the plan has ended
        self._mode = "track"  # "track" the plan; "reach" with the paper's loop once it leads no nearer; "held" there
        self._leave = None  # the joint-space way out of the rest posture (see tracking.way_out_of_rest)
        self._wrist_velocity = np.zeros(3)  # over the last step [m/s]
        self._last_wrist = None  # the wrist positions at the last two tracking steps [m], the older first
        self._touching = False  # the other arm or the midline within TOUCHING_GAP at the last tracking step
        self._frames = None  # joint frames of the current q, computed when first asked for after a step
        self._q_now = None  # the current q, made when first asked for after a step
        self.target_palm: np.ndarray | None = None

    @property
    def q(self) -> np.ndarray:
        """Current joint angles [rad], shape (7,): read-only, the same array until the next step."""
        q = self._q_now
        if q is None:
            q = np.empty(7)
            q[POSITION_JOINTS] = self._pos.q
            q[DISTAL_JOINTS] = self._palm.q[1:]
            q.flags.writeable = False
            self._q_now = q
        return q

    @property
    def palm_local(self) -> np.ndarray:
        """The palm normal in the frame of the last wrist joint, unit vector of shape (3,)."""
        return self.palm_model.palm_local

    @property
    def neutral_params(self) -> tuple:
        """(position, palm) neutral loop parameters."""
        return self._pos.neutral, self._palm.neutral

    def set_position(self, target, params: LoopParameters | None = None, midline: float | None = None) -> None:
        """A new wrist target: a position [m] of shape (3,), or a callable ``elapsed [s] -> position`` (a path).

        A path is followed from its start: its time is counted from this call.  ``midline``, the x [m] of
        the plane between this hand and the other when the two meet (:func:`~asmm.gestures.hands.meeting_targets`),
        keeps the forearm and the hand on their side of it, as they keep out of the other arm (but the palm's
        turns do not wait for it): two hands that meet then end mirrored whichever arrives first.

        The wrist follows a planned trajectory (:mod:`asmm.control.trajectory`): a straight line
        with a minimum-jerk speed profile, lasting :func:`~asmm.control.trajectory.reach_duration`
        of its distance divided by the expressivity's speed (the ratio of the neutral ``onset`` to
        ``params.onset``).  A target given while the plan still moves adds a sub-movement to it
        (co-articulation, the velocity continuous); a path starts from where the wrist is and
        joins the path over the duration of that distance.  From the rest posture (with
        ``leave_rest``) the arm first follows the joint-space way the loop finds on a copy of itself.
        """
        if not callable(target):
            target = as_float_array(target, "target", shape=(3,))
        previous_reached = self.position_reached()
        was_resting = self.resting
        self.resting = False
        self._posture_best = None
        self.target_position = target
        self.midline = None if midline is None else float(as_float_array(midline, "midline", shape=()))
        params = self._pos.neutral if params is None else params
        self._pos.retarget(params, previous_reached)
        self._path_start = self._pos.elapsed
        scale = self.time_scale(params)
        wrist = self.wrist_position()
        self._hold = (np.inf, self._clock)
        self._mode = "track"
        if callable(target):
            offset = wrist - np.asarray(target(0.0), dtype=np.float64)
            self._plan, self._path = None, (self._clock, offset, reach_duration(float(np.linalg.norm(offset))) / scale)
            return
        self._path = None
        if self._leave is not None and self._leave.moving(self._clock):
            self._glide_on(wrist)  # taken up while the arm leaves rest on its joint-space way
        elif self._plan is None or was_resting or self._plan.start.shape != (3,) or not self._plan.moving(self._clock):
            self._plan = Plan(wrist)
            self._observed.new_movement()  # a new movement: what the last one's end saw says little
        duration = reach_duration(float(np.linalg.norm(target - self._plan.end))) / scale
        self._plan.add(self._clock, target, duration)
        self._leave = None
        if (self.leave_rest and self.online_model is None and self._plan.n_movements == 1
                and self.rest_error() < np.radians(3.0)):  # (a map that learns online drives its reaches itself)
            self._leave = way_out_of_rest(self.copy(), target, params, duration, self._clock)

    def set_palm(self, normal, params: LoopParameters | None = None) -> None:
        """A new palm orientation: the unit normal the palm should face, world frame, shape (3,)."""
        normal = as_float_array(normal, "normal", shape=(3,))
        if np.linalg.norm(normal) < 1e-9:
            raise InvalidInputError(f"normal must be a non-zero vector, got {normal.tolist()}")
        previous_reached = self.palm_reached()
        self.resting = False
        self._posture_best = None
        self.target_palm = normal / np.linalg.norm(normal)
        self._palm.retarget(self._palm.neutral if params is None else params, previous_reached)

    def set_rest(self, position_params: LoopParameters | None = None, palm_params: LoopParameters | None = None) -> None:
        """Go back to the rest posture (:data:`~asmm.character.arm.ARM_REST`: the arm hanging, the elbow a little bent).

        Every joint moves on one straight line in joint space to its rest angle, timed so that the
        wrist's speed is a bell of order :data:`REST_BELL` (:class:`~asmm.control.trajectory.ArcTimedPath`)
        over the duration of the wrist's distance, stretched to keep minimum jerk's peak acceleration;
        a later position or palm target ends the rest.
        """
        position_done = self.rest_reached() or self.position_reached()
        palm_done = self.rest_reached() or self.palm_reached()
        self.resting = True
        self.target_position = self.target_palm = None
        self.midline = None
        position_params = self._pos.neutral if position_params is None else position_params
        self._pos.retarget(position_params, position_done)
        self._palm.retarget(self._palm.neutral if palm_params is None else palm_params, palm_done)
        self._path_start = self._pos.elapsed
        # every joint on one straight line, timed so that the wrist's speed is a bell, as long as its way back takes
        scale = self.time_scale(position_params)
        distance = float(np.linalg.norm(self.wrist_position() - self.rest_wrist))
        self._path = None
        self._plan = ArcTimedPath(np.stack([self.q, ARM_REST]), lambda q: self.arm.frames(q)[:, WRIST_FRAME, :3, 3],
                                  self._clock, reach_duration(distance) * bell_stretch(REST_BELL) / scale, REST_BELL)

    def time_scale(self, params: LoopParameters) -> float:
        """How much faster than neutral a movement with the position loop's ``params`` is planned.

        The geometric mean of how much faster the GO signal rises (the neutral ``onset`` over theirs) and how
        much stiffer the loop is (their ``stiffness`` over the neutral one): ``s * k / sqrt(f)`` for an
        expressivity (:class:`~asmm.gestures.program.Expressivity`), times the synchronisation's factor.
        """
        neutral = self._pos.neutral
        return float(np.sqrt(neutral.onset / params.onset * params.stiffness / neutral.stiffness))

    def posture_settled(self) -> bool:
        """Whether the swivel has found the natural posture or comes no nearer.

        Found: within :data:`POSTURE_TOLERANCE`.  No nearer: the sub-loop has come to rest, or the
        error has not shrunk by a degree for :data:`POSTURE_STALL` seconds (the stall rule of the
        loop, for a swivel held back by the palm's null space or a joint stop); tracked by :meth:`step`.
        """
        if self.posture_model is None or self.resting:
            return True
        if self._posture_best is None:  # the wrist is not there yet
            return False
        _, since, error = self._posture_best
        return error < POSTURE_TOLERANCE or self._palm.settled() or self._pos.elapsed - since >= POSTURE_STALL

    def rest_error(self) -> float:
        """Largest distance of a joint from its rest angle (:data:`~asmm.character.arm.ARM_REST`) [rad]."""
        return float(np.max(np.abs(self.q - ARM_REST)))

    def rest_reached(self) -> bool:
        """Whether the arm is resting, its plan has ended and every joint is within :data:`REST_TOLERANCE` of its rest angle."""
        return self.resting and not self.plan_moving() and self.rest_error() < REST_TOLERANCE

    def plan_moving(self) -> bool:
        """Whether the planned trajectory of the wrist (or of the rest) is still under way."""
        return self._plan is not None and self._plan.moving(self._clock)

    def rest_settled(self) -> bool:
        """Whether the arm is resting and both sub-loops have come to rest."""
        return self.resting and self._pos.settled() and self._palm.settled()

    def current_target_position(self) -> np.ndarray | None:
        if self.target_position is None:
            return None
        if callable(self.target_position):
            return np.asarray(self.target_position(self.time_on_target()), dtype=np.float64)
        return self.target_position

    def capsules(self) -> tuple:
        """The forearm and the hand as capsules: two ``(start (3,), end (3,), start radius, end radius)`` [m].

        The forearm from the elbow to the wrist centre, the hand from there to the middle finger's knuckle
        (:func:`~asmm.character.volumes.limb_capsules`): what the other arm keeps out of (:attr:`others`).
        """
        return arm_capsules(self.frames(), self._knuckle, self._limb_radii)

    def side_gaps(self, x: float) -> tuple[float, float]:
        """How far the forearm's and the hand's capsules keep from the plane at ``x`` [m] on this arm's side (the
        right arm's is ``+x``), surface to plane [m]: negative across it."""
        return side_gaps(self.capsules(), self._side, x)

    def frames(self) -> np.ndarray:
        """Joint frames of the arm at its current angles, shape (7, 4, 4) (computed when first asked for after a step)."""
        if self._frames is None:
            self._frames = self.arm.frames(self.q)
        return self._frames

    def wrist_position(self) -> np.ndarray:
        """World position of the wrist centre [m], shape (3,)."""
        return self.frames()[WRIST_FRAME, :3, 3]

    def palm_normal(self) -> np.ndarray:
        """World palm normal, shape (3,)."""
        return self.frames()[-1, :3, :3] @ self.palm_local

    def time_on_target(self) -> float:
        """Time since the current position target (or path) was given [s]."""
        return self._pos.elapsed - self._path_start

    def position_distance(self) -> float:
        """Distance of the wrist to its target [m], NaN without a target."""
        target = self.current_target_position()
        if target is None:
            return float("nan")
        error = target - self.wrist_position()
        return float(np.sqrt(error @ error))

    def palm_angle(self) -> float:
        """Angle between the palm normal and its target [rad], NaN without a target."""
        if self.target_palm is None:
            return float("nan")
        return float(np.arccos(np.clip(self.palm_normal() @ self.target_palm, -1.0, 1.0)))

    def error(self) -> float:
        """E of the position loop, the squared distance of the wrist to its target [m^2] (of the rest wrist while resting)."""
        if self.resting:
            return float(np.sum((self.wrist_position() - self.rest_wrist) ** 2))
        return self.position_distance() ** 2

    def position_reached(self) -> bool:
        """Whether the wrist's plan has ended and the wrist is within the position tolerance of its target."""
        return (self.target_position is not None and not self.plan_moving()
                and self.position_distance() < self._pos.params.tolerance)

    def palm_reached(self) -> bool:
        """Whether the palm normal is within the palm tolerance [rad] of its target."""
        return self.target_palm is not None and self.palm_angle() < self._palm.params.tolerance

    def position_settled(self) -> bool:
        """Whether the position loop has come to rest after its target (reached or as near as it gets)."""
        return self.target_position is not None and self._pos.settled()

    def palm_settled(self) -> bool:
        """Whether the palm sub-loop has come to rest after its target."""
        return self.target_palm is not None and self._palm.settled()

    def reached(self) -> bool:
        """Whether the wrist and the palm are within their tolerances of the targets they have (False with none)."""
        if self.target_position is None and self.target_palm is None:
            return False
        return (self.target_position is None or self.position_reached()) and (
            self.target_palm is None or self.palm_reached()
        )

    def step(self) -> None:
        """Advance both sub-loops one control step (both see the same pose)."""
        q = self.q
        if self.resting:
            if self.online_model is not None:
                self.online_model.break_series()  # the rest loop moves the joints: no step of the map
            self._rest_step()
            self._frames = self._q_now = None
            self._clock += self._pos.params.dt
            return
        target = self.current_target_position()
        wrist_before = moved = None
        if target is None:
            self._pos.step(None, None)
        else:
            wrist_before = self.wrist_position().copy()
            moved = self._track_step(target, wrist_before)
        swivel_before = self._palm.q[0]
        touching = self._touching
        if touching:  # the other arm is near: a turn of the palm that would close the gap to it is not taken (below)
            self._frames = self._q_now = None
            gap_before = arm_gap(self._contacts())
            palm_before, shoulder_before = self._palm.q.copy(), self._pos.q[:3].copy()
        if self.target_palm is not None:
            far = self.position_distance() > TRANSPORT_DISTANCE  # (NaN without a position target: not far)
            self._palm.step(q, self.target_palm, self.transport_model if far else None)
        elif self.posture_model is not None and self.target_position is not None:
            self._palm.step(q, self.posture_model.goal, self.posture_model)
        else:
            self._palm.step(q, None)
        turn = self._palm.q[0] - swivel_before
        if self._leave is not None and self._leave.moving(self._clock) and abs(turn) > 0.0:
            self._palm.q[0] = swivel_before  # the shoulder follows the joint-space line while the arm leaves rest
            turn = 0.0
        if abs(turn) > SMALLEST_TURN:
            shoulder = swivel_shoulder(self.arm, self._pos.q, turn)
            if shoulder is not None and self._elbow_too_high(shoulder):
                shoulder = None  # a comfortable elbow comes before the palm
            if shoulder is None:  # the turn would leave the shoulder's range (or raise the elbow): the swivel stops there
                self._palm.q[0] = swivel_before
                self._palm.state.stop([0])
            else:
                self._pos.q[:3] = shoulder
        self._frames = self._q_now = None  # the angles have changed
        if touching and arm_gap(self._contacts()) < min(gap_before, 0.5 * SKIN):
            self._palm.q[:] = palm_before  # the hand would turn into the other arm: it waits
            self._pos.q[:3] = shoulder_before
            self._palm.state.stop(slice(None))
            self._frames = self._q_now = None
        self._clock += self._pos.params.dt
        if wrist_before is not None:
            shift = self.wrist_position() - wrist_before
            self._wrist_velocity = shift / self._pos.params.dt
        if moved is not None and moved > 1e-4:
            # what the step did, observed: the wrist's displacement per radian of the position joints (on the way out
            # of rest too, so that a plan taking over from it starts with it), and its direction
            self._observed.observe(shift, moved)
        if self.posture_model is not None and (self.position_reached() or self.position_settled()):
            self._track_posture()
        else:
            self._posture_best = None  # the stall window starts once the wrist is there (or as near as it gets)

    def _elbow_too_high(self, shoulder: np.ndarray) -> bool:
        """Whether the shoulder angles ``shoulder`` (3,) would raise the elbow more than :data:`COMFORT_ELBOW_RISE`
        over the shoulder, higher than it is now (a swivel of the palm's may not wing the elbow)."""
        before = self.frames()[3, 2, 3]
        after = self.arm.frames(np.r_[shoulder, self._pos.q[3], self._palm.q[1:]])[3, 2, 3]
        if before - self.arm.base[2, 3] > self._comfort_rise:  # already high (the wrist's own posture): only no higher
            return after > before + 1e-4
        return after - self.arm.base[2, 3] > self._comfort_rise

    def _planned(self) -> tuple[np.ndarray, np.ndarray]:
        """The planned wrist point [m] and velocity [m/s] now: the plan's, or the path's joined from the wrist."""
        if self._path is None:
            return self._plan.point(self._clock)
        start, offset, duration = self._path
        return joined_path(self.target_position, offset, duration, self._clock - start, self._pos.params.dt)

    def _track_step(self, target: np.ndarray, wrist: np.ndarray) -> float:
        """One step of the position loop along the planned trajectory; returns how far [rad] its joints moved.

        The wanted wrist velocity is the plan's plus :data:`TRACKING_GAIN` times the distance from the
        wrist (one step on at its last speed) to the plan's point; the direction model gives the joint
        direction towards the wrist moved that way (for ASMM, the learned map of that unit direction,
        corrected by the observed miss of the last steps: :data:`DIRECTION_CORRECTION`), and the joint
        speed is the wanted wrist speed over the observed wrist displacement per radian.  Nothing but
        the wrist's observed position is used: no Jacobian.  Once the plan has ended, a target the wrist
        comes no nearer to (:data:`HOLD_TIME`) is left to the paper's loop (its GO signal from zero),
        and once that has settled the hand rests where it is.
        """
        p = self._pos.params
        gain = tracking_gain(p, self._pos.neutral)
        distance = float(np.linalg.norm(target - wrist))
        if self._path is None and not self._plan.moving(self._clock) and self._mode != "held":
            best, since = self._hold
            if distance < best - HOLD_PROGRESS:
                self._hold = (distance, self._clock)
            elif self._mode == "track" and self._clock - since >= HOLD_TIME and distance > p.tolerance:
                if self._touching:
                    self._mode = "held"  # kept off its target by the other arm: the hands rest against each other
                    self._plan.hold(wrist)
                else:
                    # the straight path leads no nearer (near a singular posture, or the target out of reach): the
                    # paper's loop takes over, its GO signal from zero (a gentle start) and its own rule for when it has settled
                    self._mode = "reach"
                    self._pos.state.steps[:] = 0
                    self._pos.state.new_target()
                    self._pos.best = (np.inf, 0)
            elif self._mode == "reach" and (distance < p.tolerance or self._pos.settled() or (
                    self._pos.elapsed > 0.5 * p.onset and self._clock - since >= HOLD_TIME)):
                self._mode = "held"  # reached, or as near as it gets (no nearer since its GO signal is up): rest there
                self._plan.hold(wrist)
        if self._mode == "reach":
            self._pos.step(None, target)
            self._last_wrist = None
            return None
        self._pos.saw(distance)
        found = self._contacts()
        self._touching = any(gap < TOUCHING_GAP for gap, _, _ in found)
        if self._mode == "held" and not any(other and gap < TOUCHING_GAP for gap, _, other in found):
            self._pos.step(None, None)  # at rest where it is (the palm and the swivel go on: they do not move the wrist)
            self._last_wrist = None
            return None
        if self._leave is not None and self._leave.moving(self._clock) and any(gap < LEAVE_CONTACT_GAP for gap, _, other in found
                                                                                if other):
            # the other arm is in the way out of rest: the wrist tracks a plan that avoids it from here on
            remaining = self._glide_on(wrist)
            self._plan.add(self._clock, target, remaining)
            self._leave = None
        if self._leave is not None and self._leave.moving(self._clock):
            q_point, q_velocity = self._leave.point(self._clock)
            self._observed.asked = None  # (no direction asked: the way is in joint space)
            before = self._pos.q.copy()
            drive_joints(self._pos, q_velocity + gain * (q_point - self._pos.q))
            # the wrist seen on the way, so that a plan taking over predicts it from its speed at once
            self._last_wrist = (wrist.copy() if self._last_wrist is None else self._last_wrist[1], wrist.copy())
            step = self._pos.q - before
            return float(np.sqrt(step @ step))
        point, velocity = self._planned()
        # the wrist one step on at its speed over the last two steps: what the step now commanded can still
        # change (the loop sees the wrist a step late; without this the feedback rings at a few hertz, and
        # with the last step's speed alone at 25 Hz, every other step)
        older = wrist if self._last_wrist is None else self._last_wrist[0]
        self._last_wrist = (wrist.copy() if self._last_wrist is None else self._last_wrist[1], wrist.copy())
        feedback = gain * (point - (wrist + 0.5 * (wrist - older)))
        size, most = float(np.sqrt(feedback @ feedback)), FEEDBACK_SPEED + float(np.sqrt(velocity @ velocity))
        if size > most and self._path is None:  # (a plan of a fixed target ending far from the wrist: out of reach)
            feedback *= most / size
        wanted = velocity + feedback
        if self._path is None and not self._plan.moving(self._clock) and distance < p.tolerance:
            found = [c for c in found if not c[2]]  # at rest at its target: the moving arm keeps off (keep_apart)
        wanted = keep_apart(wanted, found, gain)
        speed = float(np.sqrt(wanted @ wanted))
        state = self._pos.state
        before = state.q.copy()
        self._observed.asked = None
        if speed < 1e-6:
            direction, joint_speed = np.zeros_like(state.q), 0.0
        else:
            unit = wanted / speed
            if speed > 0.05:  # a movement, not the last millimetres: the observed error of the direction is corrected
                self._observed.asked = unit
                ask = unit + self._observed.correction
            else:
                ask = unit
            direction, _ = self.position_model.direction(state.q, (wrist + ask * (speed / gain))[None])
            joint_speed = min(speed / self._observed.sensitivity, SPEED_CAP * p.max_speed)
        self._pos.loop.drive(state, direction, np.array([joint_speed]))
        self._pos.moved()
        step = state.q[0] - before[0]
        return float(np.sqrt(step @ step))

    def _glide_on(self, wrist: np.ndarray) -> float:
        """Leave the way out of rest for a plan from ``wrist`` whose velocity carries the way's on, fading over the
        time the way had left (velocity continuous, as a superposition); returns that time [s]."""
        remaining = max(self._leave.end_time - self._clock, 2 * self._pos.params.dt)
        self._plan = Plan(wrist)
        self._plan.glide(self._clock, self._wrist_velocity, remaining)
        self._observed.correction = np.zeros(3)
        return remaining

    def _contacts(self) -> list:
        """The contacts of this arm's forearm and hand with the other arm (:attr:`others`) and the :attr:`midline`
        (:func:`~asmm.character.contacts.contacts`)."""
        return contacts(self.capsules(), self.others, self.midline, self._side)

    def _rest_step(self) -> None:
        """One step of both sub-loops along the rest's plan in joint space (every joint to its rest angle on one schedule)."""
        point, velocity = self._plan.point(self._clock)
        self._last_wrist = None  # the next reach's tracking starts with no wrist speed seen
        wanted = velocity + tracking_gain(self._pos.params, self._pos.neutral) * (point - self.q)  # (7,) [rad/s]
        away = self.q - ARM_REST
        for sub, part, joints in ((self._pos, wanted[POSITION_JOINTS], POSITION_JOINTS),
                                  (self._palm, np.r_[0.0, wanted[DISTAL_JOINTS]], DISTAL_JOINTS)):
            sub.saw(float(np.linalg.norm(away[joints])))  # (the stall rule's distance)
            drive_joints(sub, part)

    def _track_posture(self) -> None:
        """Keep (smallest swivel error [rad], when [s], current error [rad]) since the wrist reached its target."""
        error = abs(self.posture_model.swivel_error(self.q, self.posture_model.goal, self.frames()))
        best = self._posture_best
        if best is None or error < best[0] - np.radians(1.0):
            best = (error, self._pos.elapsed)
        self._posture_best = (best[0], best[1], error)

    def copy(self) -> "ArmController":
        """An independent copy sharing the direction models (for a dry run).

        The models hold no state of the arm; the posture's cache of scored wrist cells is shared
        too (a scoring depends on the wrist position, not on who asked).  A wrist map learning online
        does not learn in the copy: the copy reads the same memory without changing it.
        """
        shared = (self.position_model, self.palm_model, self.transport_model, self.posture_model, self.arm, self.wrist)
        memo = {id(m): m for m in shared}
        if self.online_model is not None:
            memo.pop(id(self.position_model))  # copied (a BodyAvoidance around the frozen direction)...
            memo[id(self.online_model)] = self.online_model.frozen()  # ...or the frozen direction itself
        twin = copy.deepcopy(self, memo)
        if self.online_model is not None:
            twin.online_model = None
        return twin
