"""Real-time controllers: one loop per chain, stepped at the control rate (paper section 7).

A controller keeps the state of one chain (a :class:`~asmm.control.loop.LoopState`
of one row: joint angles, filter, the time since its target was given) and
advances it one control step at a time while targets come and go, with the
same engine that runs whole reaches in batch
(:class:`~asmm.control.loop.SensoryMotorLoop`) and the direction models of
:mod:`asmm.control.direction`: the scheduler of :mod:`asmm.gestures` drives
one controller per chain.

* :class:`AngleController`: the direct, angle-driven GSMM of a finger
  (:class:`~asmm.control.direction.AngleGradient`).  The sensory space is the
  joint space itself, ``E = |q - q_c|^2`` [rad^2], so the gradient is ``q - q_c``.
* :class:`ArmController`: an arm, split in two sub-loops that share its
  time: a *position* loop moves the four shoulder and elbow joints to bring
  the wrist to its target (ASMM with a learned map of the wrist, or GSMM),
  and a *palm* sub-loop turns the forearm and wrist joints and swivels the
  whole arm about the shoulder-wrist line (none of which moves the wrist
  centre) to bring the palm normal ``n(q)`` to its target ``n_c`` along the
  gradient of ``E_palm = |n(q) - n_c|^2``
  (:class:`~asmm.control.direction.PalmNormalGradient`); a turn of the swivel
  is carried out on the shoulder by :func:`~asmm.kinematics.presets.swivel_shoulder`.
"""

from __future__ import annotations

import copy
import threading
from typing import Callable

import numpy as np

from ..errors import InvalidInputError
from ..kinematics.chain import KinematicChain
from ..kinematics.hand import human_finger
from ..kinematics.presets import (ARM_REST, DISTAL_JOINTS, POSITION_JOINTS, WRIST_FRAME, arm_wrist_chain, check_arm,
                                  swivel_shoulder)
from ..validation import as_float_array
from ..kinematics.volumes import REFERENCE_HEIGHT, capsule_contact, limb_capsules
from .direction import AngleGradient, DirectionModel, LearnedDirection, PalmNormalGradient, gradient_model
from .posture import BodyAvoidance, SwivelPosture
from .learned_map import ASMMMap
from .loop import LoopState, RowParameters, SensoryMotorLoop, advance_rows
from .online import OnlineDirection, OnlineLearning
from .settings import LoopParameters
from .trajectory import ArcTimedPath, Plan, bell_stretch, minimum_jerk, reach_duration

__all__ = ["AngleController", "ArmController", "step_controllers", "SETTLED_SPEED", "REST_TOLERANCE", "POSTURE_TOLERANCE", "POSTURE_STALL", "TRANSPORT_DISTANCE", "FINGER_PARAMETERS", "PALM_PARAMETERS", "ARM_PARAMETERS"]

#: Joint speed [rad/s] below which a loop that had a target has come to rest (it has converged, or is stuck).
SETTLED_SPEED = 0.02
#: Consecutive control steps below SETTLED_SPEED that make a loop settled (a turning point is not rest).
SETTLED_STEPS = 5
#: A stalled loop is settled while within this many times its tolerance (or stall distance) of its best distance.
_STALL_BAND = 0.5
#: Largest distance of every arm joint from its rest angle for a rest target to count as reached [rad].
REST_TOLERANCE = np.radians(2.0)
#: Smaller turns of the swivel [rad] are not carried out on the shoulder (a settled swivel's creep).
_SMALLEST_TURN = 1e-6
#: Swivel angle from the natural posture under which an arm has found it [rad].
POSTURE_TOLERANCE = np.radians(15.0)
#: Time [s] without a degree of progress after which the swivel comes no nearer its posture.
POSTURE_STALL = 0.3
#: Distance [m] of the wrist from its target beyond which the palm turns without the swivel (``transport_model``).
TRANSPORT_DISTANCE = 0.1
#: Gain of the tracking of a planned trajectory [1/s]: the wanted wrist velocity is the plan's own plus this
#: times the distance to the plan's point (a time constant of 40 ms, well under a reach's duration), at most
#: 0.5 / dt (a larger one makes the discrete loop ring: 25/s at the 50 Hz control rate).
TRACKING_GAIN = 25.0
#: Largest wrist speed [m/s] the tracking's feedback asks for on the plan of a fixed target, beyond the plan's own speed
#: (which also comes on top): at a target out of reach the plan's end leaves the wrist 10 cm or more behind, and 25/s
#: of that flung the arm back and forth at 25 Hz.
FEEDBACK_SPEED = 0.25
#: Bounds of the tracking gain's factor from the expressivity (its stiffness over the neutral one).
GAIN_RANGE = (0.5, 1.0)
#: Share of its error the unit direction asked of the direction model is corrected by at each step: the
#: observed wrist direction's miss, integrated (with a leak of CORRECTION_LEAK per step and at most 0.5 per
#: coordinate), so that a learned map's systematic bias does not bend the path.  A step whose observed
#: direction is further than CORRECTION_ALIGNMENT (a cosine) from the one asked is not counted: a direction
#: the arm cannot take (near a singular posture, a stop, the body) is no bias of the map.
DIRECTION_CORRECTION = 0.1
CORRECTION_LEAK = 0.05
CORRECTION_ALIGNMENT = 0.7
#: Share of a new observation in the running estimate of the wrist displacement per radian.
SENSITIVITY_SMOOTHING = 0.03
#: Largest joint speed of the tracking, in multiples of the loop's ``max_speed``.
SPEED_CAP = 3.0
#: A reach from the rest posture leaves it on a smooth joint-space way to the posture the loop reaches the
#: target in (found on a copy of the arm), its middle this share of the way from the middle of the straight
#: joint-space line towards the middle of the copy's own way (1: the copy's way; 0: the straight line).
LEAVE_BLEND = 0.5
#: A target the wrist comes no nearer to, by HOLD_PROGRESS [m] in HOLD_TIME [s] after its plan has ended, is left
#: to the paper's loop; once that comes no nearer either, the plan stops where the wrist is (as near as it gets).
HOLD_TIME = 0.3
HOLD_PROGRESS = 0.001
#: Order of the bell a rest's wrist speed follows (:func:`~asmm.control.trajectory.bell`; 3 is minimum jerk): a
#: little more peaked than a reach's, the arm let go rather than placed, its duration stretched so that the peak
#: acceleration stays minimum jerk's (:func:`~asmm.control.trajectory.bell_stretch`, 7 %).
REST_BELL = 3.5
#: Bounds of the observed wrist displacement per radian of the position joints [m/rad] (the tracking's step size).
_SENSITIVITY_RANGE = (0.05, 1.0)
#: Comfortable postures (traded against the palm's accuracy): the palm's swivel may not raise the elbow more than
#: this over the shoulder [m] (at the reference height), and the palm uses the wrist's flexion and extension up to
#: COMFORT_WRIST_FLEXION [rad] only.
COMFORT_ELBOW_RISE = 0.04
COMFORT_WRIST_FLEXION = np.radians(60.0)
#: The other arm (signed distances between capsules): the wrist closes the gap between its forearm or hand and the
#: other arm's at most at the gap over CONTACT_TIME [s] (so it slows down smoothly and touches at no speed), and is
#: pushed apart at the tracking's gain within _SKIN; a turn of the palm that would bring the hand within half of _SKIN
#: of the other arm waits (a turn that only comes nearer is taken: the push keeps the gap); pairs further apart than
#: ARMS_MARGIN [m] are not looked at.  The midline between two hands that meet is kept to the same way (the palm's
#: turns do not wait for it).
CONTACT_TIME = 0.1
ARMS_MARGIN = 0.1
_SKIN = 0.006  # gap [m] the other arm is kept at (the capsules' surfaces touch at this)
_PUSH = 1.0  # the push apart inside _SKIN, in multiples of the tracking's gain (more rings: the gain is at 0.5 / dt)
_TOUCHING = 0.03  # gap [m] under which the other arm holds the wrist back (a stall there is held)
_LEAVE_CONTACT = 0.06  # gap [m] to the other arm under which the way out of rest is left for a tracked plan
#: Radius of the hand about the wrist centre kept out of the body [m] (at the reference height).
_HAND_RADIUS = 0.03
#: Neutral loop parameters of the arm position loop (distances in metres): the defaults of
#: :class:`~asmm.control.settings.LoopParameters` 1.5 times faster, with the speed in the sensory
#: space (``sensitivity``, a typical 0.3 m of wrist travel per radian) and a GO signal that rises as
#: ``t**4`` to half its height in 0.85 s: a movement of 30-50 cm takes about 1.2 s, its speed peaking near its middle.
ARM_PARAMETERS = LoopParameters(tolerance=0.02, onset=1.275, go_exponent=4.0, sensitivity=0.3).time_scaled(1.5)
#: Neutral loop parameters of the palm sub-loop (the error is a chord of the unit sphere, about radians).
PALM_PARAMETERS = LoopParameters(max_speed=4.0, stiffness=14.0, onset=0.5, tolerance=np.radians(10.0))
#: Neutral loop parameters of the finger loops (errors in radians).
FINGER_PARAMETERS = LoopParameters(max_speed=4.0, stiffness=8.0, onset=0.5, limit_margin=0.05, tolerance=np.radians(5.0))


class _SubLoop:
    """One loop of a controller: its direction model, the engine with the current parameters, and one row of state."""

    def __init__(self, model: DirectionModel, q0: np.ndarray, params: LoopParameters):
        self.neutral = params
        self.loop = SensoryMotorLoop(model, params)
        self.state = LoopState.at_rest(np.clip(q0, model.lower, model.upper))
        self.has_target = False
        self.slow_steps = 0  # consecutive steps slower than SETTLED_SPEED
        self.best = (np.inf, 0)  # smallest distance to the target and the step it was seen (the stall rule)
        self.distance = np.inf  # the distance to the target seen at the last step

    @property
    def q(self) -> np.ndarray:
        """The moved coordinates [rad], shape (n_dof,) (a view of the state)."""
        return self.state.q[0]

    @property
    def params(self) -> LoopParameters:
        return self.loop.params

    @property
    def elapsed(self) -> float:
        """Time since the target was given [s] (the GO signal's clock)."""
        return float(self.state.steps[0]) * self.loop.params.dt

    def settled(self) -> bool:
        """As near as it gets after a target, once the GO signal is up: slower than :data:`SETTLED_SPEED` for
        :data:`SETTLED_STEPS` steps, or stalled (the distance has not shrunk by ``stall_distance`` for ``stall_steps``
        steps, the stall rule of :class:`~asmm.control.loop.SensoryMotorLoop`, and is still about as near as it has
        been: a loop held back by an obstacle or a stop may creep or tremble without coming nearer; one that
        moves away is not settled)."""
        p = self.params
        stalled = (self.has_target and int(self.state.steps[0]) - self.best[1] >= p.stall_steps
                   and self.distance <= self.best[0] + _STALL_BAND * max(p.stall_distance, p.tolerance))
        return self.elapsed > p.onset and (self.slow_steps >= SETTLED_STEPS or stalled)

    def retarget(self, params: LoopParameters, previous_reached: bool) -> None:
        """Take new parameters for a new target.

        The GO signal starts again from zero for a new movement; a target
        taken up while the loop is still on its way to the previous one
        (co-articulation: not reached, not at rest) keeps the GO signal up, so
        the motion flows on.
        """
        self.loop = SensoryMotorLoop(self.loop.direction_model, params)  # settled() reads the new onset
        if not self.has_target or previous_reached or self.settled():
            self.state.steps[:] = 0
        self.state.new_target()
        self.best = (np.inf, int(self.state.steps[0]))
        self.has_target = True

    def step(self, q_in: np.ndarray | None, target, model: DirectionModel | None = None) -> None:
        """One step towards ``target`` seen from angles ``q_in`` (the loop's own by default); no target brings it to rest.

        ``model`` replaces the loop's direction model for this step (one over the same coordinates).
        """
        model = self.loop.direction_model if model is None else model
        if target is None:
            self.loop.advance(self.state, np.zeros_like(self.state.q), np.zeros(1))
        else:
            q = self.state.q if q_in is None else q_in[None]
            direction, distance = model.direction(q, np.asarray(target, dtype=np.float64).reshape(1, -1))
            self.saw(float(distance[0]))
            self.loop.advance(self.state, direction, distance)
        self.moved()

    def saw(self, distance: float) -> None:
        """Before a step towards a target: keep the distance seen [error units] and the best one (the stall rule)."""
        self.distance = distance
        if distance < self.best[0] - self.params.stall_distance:
            self.best = (distance, int(self.state.steps[0]))

    def moved(self) -> None:
        """After a step: count the steps slower than :data:`SETTLED_SPEED`."""
        v = self.state.v[0]
        self.slow_steps = self.slow_steps + 1 if float(np.sqrt(v @ v)) < SETTLED_SPEED else 0


def _drive_joints(sub: _SubLoop, velocity: np.ndarray) -> None:
    """One step of ``sub`` at the joint ``velocity`` [rad/s] of shape (n_dof,) (a joint-space plan tracked)."""
    sub.loop.drive(sub.state, velocity[None], np.array([float(np.sqrt(velocity @ velocity))]))
    sub.moved()


def step_controllers(controllers) -> None:
    """One control step of every controller: the arms one by one, the angle-driven loops together.

    Each arm is first given the others' forearms and hands as obstacles (:attr:`ArmController.others`).
    The :class:`AngleController` of chains with as many joints and loop parameters that differ only in
    their time scale (:class:`~asmm.control.loop.RowParameters`) are stepped as the rows of one loop:
    the same arithmetic row by row as :meth:`AngleController.step`, in a few array operations instead of
    a few per chain (the ten fingers of a character).

    Parameters
    ----------
    controllers : iterable of AngleController or ArmController
    """
    controllers = list(controllers)
    arms = [c for c in controllers if isinstance(c, ArmController)]
    if len(arms) > 1:  # every arm keeps out of the others as they are at the start of the step
        capsules = [c.capsules() for c in arms]
        for i, c in enumerate(arms):
            c.others = tuple(x for j, own in enumerate(capsules) if j != i for x in own)
    groups: dict = {}
    for c in controllers:
        if isinstance(c, AngleController):
            groups.setdefault((c.chain.n_dof, RowParameters.key(c.params)), []).append(c)
        else:
            c.step()
    for group in groups.values():
        if len(group) == 1:
            group[0].step()
        else:
            _step_angle_rows(group)


#: The stacked parameters and limits of the last groups of loops stepped together, by the loops.
_ROWS: dict = {}
#: How many groups are kept (a character has one or two; its dry runs' copies a few more).
_ROWS_KEPT = 16
_ROWS_LOCK = threading.Lock()


def _step_angle_rows(group: list) -> None:
    """:meth:`AngleController.step` of several controllers at once (see :func:`step_controllers`)."""
    loops = [c._loop for c in group]
    state = LoopState(*(np.concatenate([getattr(sub.state, name) for sub in loops])
                        for name in ("q", "w", "v", "steps", "closing_rate", "seen")))
    has_target = np.array([c.target is not None for c in group])
    goal = np.stack([sub.state.q[0] if c.target is None else c.target for c, sub in zip(group, loops)])
    # the angle gradient is q_c - q whatever the chain: one model serves every row
    direction, distance = loops[0].loop.direction_model.direction(state.q, goal)
    direction[~has_target] = 0.0
    distance[~has_target] = 0.0
    for sub, seen, has in zip(loops, distance.tolist(), has_target):
        if has:
            sub.saw(seen)
    engines = tuple(sub.loop for sub in loops)  # an engine is replaced whole when its parameters change
    with _ROWS_LOCK:  # keyed by the engines themselves (by identity): kept alive, they cannot be mistaken for others
        kept = _ROWS.get(engines)
        if kept is None:
            kept = (RowParameters.stack([e.params for e in engines]), np.stack([e.lower for e in engines]),
                    np.stack([e.upper for e in engines]))
            if len(_ROWS) >= _ROWS_KEPT:
                _ROWS.pop(next(iter(_ROWS)))
            _ROWS[engines] = kept
    advance_rows(state, direction, distance, *kept)
    for i, sub in enumerate(loops):
        row = slice(i, i + 1)
        sub.state = LoopState(state.q[row], state.w[row], state.v[row], state.steps[row], state.closing_rate[row], state.seen[row])
        sub.moved()


class AngleController:
    """The angle-driven GSMM of one chain: its target is a set of joint angles.

    Parameters
    ----------
    chain : chain
        Anything with ``n_dof``, ``lower`` and ``upper``.
    params : LoopParameters, optional
        Neutral parameters (:data:`FINGER_PARAMETERS` by default).
    q0 : array_like of shape (n_dof,), optional
        Initial angles [rad] (zeros), clipped to the limits.
    """

    def __init__(self, chain, params: LoopParameters | None = None, q0=None):
        self.chain = chain
        q0 = np.zeros(chain.n_dof) if q0 is None else as_float_array(q0, "q0", shape=(chain.n_dof,))
        self._loop = _SubLoop(AngleGradient(chain), q0, FINGER_PARAMETERS if params is None else params)
        self.target: np.ndarray | None = None

    @property
    def q(self) -> np.ndarray:
        """Current joint angles [rad], shape (n_dof,)."""
        return self._loop.q

    @property
    def params(self) -> LoopParameters:
        """The loop parameters in use (after expressivity and synchronisation)."""
        return self._loop.params

    @property
    def neutral_params(self) -> LoopParameters:
        return self._loop.neutral

    def set_target(self, angles, params: LoopParameters | None = None) -> None:
        """Give a new target [rad] (clipped to the limits); a target taken up on the way to the previous one keeps the GO signal up."""
        angles = as_float_array(angles, "angles", shape=(self.chain.n_dof,))
        previous_reached = self.reached()
        self.target = np.clip(angles, self.chain.lower, self.chain.upper)
        self._loop.retarget(self._loop.neutral if params is None else params, previous_reached)

    def distance(self) -> float:
        """|q - q_c| [rad], NaN without a target."""
        if self.target is None:
            return float("nan")
        error = self.target - self.q
        return float(np.sqrt(error @ error))

    def error(self) -> float:
        """E = |q - q_c|^2 [rad^2], NaN without a target."""
        return self.distance() ** 2

    def reached(self) -> bool:
        """Whether the chain is within its tolerance of the target."""
        return self.target is not None and self.distance() < self._loop.params.tolerance

    def settled(self) -> bool:
        """Whether the loop has come to rest after its target was given (reached or as near as it gets)."""
        return self.target is not None and self._loop.settled()

    def step(self) -> None:
        """Advance one control step."""
        self._loop.step(None, self.target)

    def copy(self) -> "AngleController":
        """An independent copy sharing the (read-only) chain and direction model (for a dry run)."""
        model = self._loop.loop.direction_model
        return copy.deepcopy(self, {id(self.chain): self.chain, id(model): model})


class ArmController:
    """A 7-DOF arm: a wrist position loop (ASMM or GSMM) and a palm orientation sub-loop.

    Parameters
    ----------
    arm : KinematicChain
        An arm made by :func:`~asmm.kinematics.presets.human_arm`.
    wrist_map : ASMMMap or None
        A map learned for :func:`~asmm.kinematics.presets.arm_wrist_chain` of
        ``arm``; None drives the wrist with GSMM (the analytic gradient).
    palm_normal : array_like of shape (3,)
        The palm normal in the frame of the last wrist joint.
    position_params, palm_params : LoopParameters, optional
        Neutral parameters (:data:`ARM_PARAMETERS`, :data:`PALM_PARAMETERS`).
    q0 : array_like of shape (7,), optional
        Initial angles [rad] (the rest posture, :data:`~asmm.kinematics.presets.ARM_REST`).
    body : sequence of Ellipsoid, optional
        The body volumes the arm keeps out of (none by default; the scheduler
        gives the character's :data:`~asmm.kinematics.volumes.OBSTACLE_PARTS`).
    height : float
        Body height [m], for the limb radii.
    natural_posture : bool
        Turn the swivel towards the natural elbow position (:class:`~asmm.control.posture.SwivelPosture`);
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
        its plan (:data:`ARMS_MARGIN`); :func:`step_controllers` sets them before each step, none by default.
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
            self.position_model = BodyAvoidance(self.position_model, body, radius=_HAND_RADIUS * height / REFERENCE_HEIGHT, height=height)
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
        _, forearm, hand = limb_capsules(side)
        self._limb_radii = (forearm.radii(height), hand.radii(height))
        self._knuckle = human_finger("middle", height, side).frames(np.zeros(4))[1, :3, 3]  # in the last wrist frame
        self.others = ()
        #: x [m] of the plane between this hand and the other while the two meet (see :meth:`set_position`), or None.
        self.midline: float | None = None
        self._side = -1.0 if side == "left" else 1.0  # the sign of x on this arm's side of the body
        self._pos = _SubLoop(self.position_model, q0[POSITION_JOINTS], ARM_PARAMETERS if position_params is None else position_params)
        # the palm sub-loop moves the swivel angle (a virtual, unbounded coordinate) and the distal joints
        self._palm = _SubLoop(self.palm_model, np.r_[0.0, q0[DISTAL_JOINTS]],
                              PALM_PARAMETERS if palm_params is None else palm_params)
        self.target_position: np.ndarray | Callable | None = None
        self._path_start = 0.0
        self._clock = 0.0  # control time since the controller was made [s]: the plans' clock
        self._plan = None  # the planned wrist trajectory (a Plan, for a fixed target), or the rest's (an ArcTimedPath)
        self._path = None  # (clock at the hand-over, the offset of the wrist from the path's start [m], its duration [s])
        self._sensitivity = ARM_PARAMETERS.sensitivity  # observed wrist displacement per radian of the position joints
        self._hold = (np.inf, 0.0)  # (best distance to the target [m], when [s]) once the plan has ended
        self._correction = np.zeros(3)  # added to the unit direction asked of the map: its observed error, integrated
        self._mode = "track"  # "track" the plan; "reach" with the paper's loop once it leads no nearer; "held" there
        self._leave = None  # the joint-space way out of the rest posture (see _leaving_rest)
        self._wrist_velocity = np.zeros(3)  # over the last step [m/s]
        self._last_wrist = None  # the wrist positions at the last two tracking steps [m], the older first
        self._asked = None  # the unit wrist direction asked at the last step, shape (3,)
        self._touching = False  # the other arm within _TOUCHING at the last tracking step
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
        self.midline = None if midline is None else float(midline)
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
            self._sensitivity = ARM_PARAMETERS.sensitivity  # a new movement: what the last one's end saw says little
            self._correction = np.zeros(3)
        duration = reach_duration(float(np.linalg.norm(target - self._plan.end))) / scale
        self._plan.add(self._clock, target, duration)
        self._leave = None
        if (self.leave_rest and self.online_model is None and self._plan.n_movements == 1
                and self.rest_error() < np.radians(3.0)):  # (a map that learns online drives its reaches itself)
            self._leave = self._leaving_rest(target, params, duration)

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
        """Go back to the rest posture (:data:`~asmm.kinematics.presets.ARM_REST`: the arm hanging, the elbow a little bent).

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
        """Largest distance of a joint from its rest angle (:data:`~asmm.kinematics.presets.ARM_REST`) [rad]."""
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
        (:func:`~asmm.kinematics.volumes.limb_capsules`): what the other arm keeps out of (:attr:`others`).
        """
        frames = self.frames()
        elbow, wrist = frames[3, :3, 3], frames[WRIST_FRAME, :3, 3]
        knuckle = frames[-1, :3, :3] @ self._knuckle + frames[-1, :3, 3]
        (f0, f1), (h0, h1) = self._limb_radii
        return (elbow, wrist, f0, f1), (wrist, knuckle, h0, h1)

    def side_gaps(self, x: float) -> tuple[float, float]:
        """How far the forearm's and the hand's capsules keep from the plane at ``x`` [m] on this arm's side (the
        right arm's is ``+x``), surface to plane [m]: negative across it."""
        return tuple(min(self._side * (c[0][0] - x) - c[2], self._side * (c[1][0] - x) - c[3]) for c in self.capsules())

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
            gap_before = self._arm_gap()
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
        if abs(turn) > _SMALLEST_TURN:
            shoulder = swivel_shoulder(self.arm, self._pos.q, turn)
            if shoulder is not None and self._elbow_too_high(shoulder):
                shoulder = None  # a comfortable elbow comes before the palm
            if shoulder is None:  # the turn would leave the shoulder's range (or raise the elbow): the swivel stops there
                self._palm.q[0] = swivel_before
                self._palm.state.stop([0])
            else:
                self._pos.q[:3] = shoulder
        self._frames = self._q_now = None  # the angles have changed
        if touching and self._arm_gap() < min(gap_before, 0.5 * _SKIN):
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
            length = float(np.sqrt(shift @ shift))
            lo, hi = _SENSITIVITY_RANGE
            self._sensitivity = min(max(self._sensitivity + SENSITIVITY_SMOOTHING * (length / moved - self._sensitivity), lo), hi)
            if length > 1e-5 and self._asked is not None:
                seen_direction = shift / length
                # a direction the arm cannot take (near a singular posture, a stop, the body) is not corrected for
                gain = DIRECTION_CORRECTION if float(self._asked @ seen_direction) > CORRECTION_ALIGNMENT else 0.0
                self._correction = np.clip((1.0 - CORRECTION_LEAK) * self._correction
                                           + gain * (self._asked - seen_direction), -0.5, 0.5)
        if self.posture_model is not None and (self.position_reached() or self.position_settled()):
            self._track_posture()
        else:
            self._posture_best = None  # the stall window starts once the wrist is there (or as near as it gets)

    def _leaving_rest(self, target: np.ndarray, params: LoopParameters, duration: float):
        """The way out of the rest posture to ``target``, or None if the copy of the arm does not get there.

        From the rest posture the straight line is a way the map gives poorly (the hanging arm can
        only swing forward at first: its first steps go well away from the direction asked), so
        the loop runs ahead on a copy of the arm (the internal model, as the synchronisation's dry
        run), and the arm follows a smooth way in joint space to the posture the copy ends in, through
        a middle drawn half-way from the copy's own (:data:`LEAVE_BLEND`), the wrist's speed along it
        timed as minimum jerk over the plan's duration (:class:`~asmm.control.trajectory.ArcTimedPath`).
        """
        twin = self.copy()
        twin.leave_rest = False
        twin.set_position(target, params)
        angles = [twin._pos.q.copy()]
        for _ in range(int(np.ceil((duration + 1.0) / params.dt))):
            twin.step()
            angles.append(twin._pos.q.copy())
            if twin.position_reached():
                break
        if not twin.position_distance() < params.tolerance:
            return None
        angles = np.array(angles)
        start, goal = angles[0], angles[-1]
        # the middle of the copy's way, drawn towards the middle of the joint-space line (its wobbles smoothed out)
        arc = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(self.wrist.forward(angles), axis=0), axis=1))]
        middle = angles[int(np.searchsorted(arc, 0.5 * arc[-1]))]
        way = np.stack([start, LEAVE_BLEND * middle + (1.0 - LEAVE_BLEND) * 0.5 * (start + goal), goal])
        return ArcTimedPath(way, self.wrist.forward, self._clock, duration)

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
        elapsed = self._clock - start
        h = 0.5 * self._pos.params.dt
        ahead = np.asarray(self.target_position(elapsed + h), dtype=np.float64)
        behind = np.asarray(self.target_position(max(elapsed - h, 0.0)), dtype=np.float64)
        point = np.asarray(self.target_position(elapsed), dtype=np.float64)
        velocity = (ahead - behind) / (elapsed + h - max(elapsed - h, 0.0))
        s, ds, _ = minimum_jerk(elapsed / duration)
        return point + (1.0 - s) * offset, velocity - (ds / duration) * offset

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
        gain = self._tracking_gain()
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
        contacts = self._contacts()
        self._touching = any(gap < _TOUCHING for gap, _, _ in contacts)
        if self._mode == "held" and not any(other and gap < _TOUCHING for gap, _, other in contacts):
            self._pos.step(None, None)  # at rest where it is (the palm and the swivel go on: they do not move the wrist)
            self._last_wrist = None
            return None
        if self._leave is not None and self._leave.moving(self._clock) and any(gap < _LEAVE_CONTACT for gap, _, other in contacts
                                                                                if other):
            # the other arm is in the way out of rest: the wrist tracks a plan that avoids it from here on
            remaining = self._glide_on(wrist)
            self._plan.add(self._clock, target, remaining)
            self._leave = None
        if self._leave is not None and self._leave.moving(self._clock):
            q_point, q_velocity = self._leave.point(self._clock)
            self._asked = None  # (no direction asked: the way is in joint space)
            before = self._pos.q.copy()
            _drive_joints(self._pos, q_velocity + gain * (q_point - self._pos.q))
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
        for gap, normal, _ in contacts:  # the other arm: approached ever slower (the gap over CONTACT_TIME), pushed off inside
            closing = float(wanted @ normal)
            allowed = -max(gap - _SKIN, 0.0) / CONTACT_TIME
            if closing < allowed:
                wanted = wanted + (allowed - closing) * normal
            if gap < _SKIN:  # (at most as hard as at two skins deep: a hand far across the midline is not flung back)
                wanted = wanted + _PUSH * gain * min(_SKIN - gap, 3.0 * _SKIN) * normal
        speed = float(np.sqrt(wanted @ wanted))
        state = self._pos.state
        before = state.q.copy()
        self._asked = None
        if speed < 1e-6:
            direction, joint_speed = np.zeros_like(state.q), 0.0
        else:
            unit = wanted / speed
            if speed > 0.05:  # a movement, not the last millimetres: the observed error of the direction is corrected
                self._asked = unit
                ask = unit + self._correction
            else:
                ask = unit
            direction, _ = self.position_model.direction(state.q, (wrist + ask * (speed / gain))[None])
            joint_speed = min(speed / self._sensitivity, SPEED_CAP * p.max_speed)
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
        self._correction = np.zeros(3)
        return remaining

    def _contacts(self) -> list:
        """(gap [m], unit normal opening it, whether it is the other arm's) of each pair of this arm's forearm and
        hand and the other arm's (:attr:`others`) whose bounding spheres come within :data:`ARMS_MARGIN`, and of
        each of the two and the :attr:`midline`."""
        out = []
        if self.midline is not None:
            normal = np.array([self._side, 0.0, 0.0])
            out.extend((gap, normal, False) for gap in self.side_gaps(self.midline))
        if not self.others:
            return out
        for own in self.capsules():
            middle, reach = 0.5 * (own[0] + own[1]), 0.5 * float(np.linalg.norm(own[1] - own[0])) + max(own[2], own[3])
            for other in self.others:
                centre = 0.5 * (other[0] + other[1])
                bound = reach + 0.5 * float(np.linalg.norm(other[1] - other[0])) + max(other[2], other[3]) + ARMS_MARGIN
                if float(np.linalg.norm(middle - centre)) < bound:
                    out.append((*capsule_contact(own, other), True))
        return out

    def _arm_gap(self) -> float:
        """The smallest gap [m] between this arm's forearm and hand and the other arm's (inf when far)."""
        return min((gap for gap, _, other in self._contacts() if other), default=np.inf)

    def _tracking_gain(self) -> float:
        """:data:`TRACKING_GAIN` [1/s] scaled by the expressivity's stiffness (within :data:`GAIN_RANGE`), at most 0.5 / dt."""
        factor = self._pos.params.stiffness / self._pos.neutral.stiffness
        return min(TRACKING_GAIN * min(max(factor, GAIN_RANGE[0]), GAIN_RANGE[1]), 0.5 / self._pos.params.dt)

    def _rest_step(self) -> None:
        """One step of both sub-loops along the rest's plan in joint space (every joint to its rest angle on one schedule)."""
        point, velocity = self._plan.point(self._clock)
        self._last_wrist = None  # the next reach's tracking starts with no wrist speed seen
        wanted = velocity + self._tracking_gain() * (point - self.q)  # (7,) [rad/s]
        away = self.q - ARM_REST
        for sub, part, joints in ((self._pos, wanted[POSITION_JOINTS], POSITION_JOINTS),
                                  (self._palm, np.r_[0.0, wanted[DISTAL_JOINTS]], DISTAL_JOINTS)):
            sub.saw(float(np.linalg.norm(away[joints])))  # (the stall rule's distance)
            _drive_joints(sub, part)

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
