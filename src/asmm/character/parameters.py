"""The character's loop parameters and the named constants of its controllers.

The neutral :class:`~asmm.control.settings.LoopParameters` of the arm position loop
(:data:`ARM_PARAMETERS`), of the palm sub-loop (:data:`PALM_PARAMETERS`) and of the fingers
(:data:`FINGER_PARAMETERS`), which an expressivity and the synchronisation scale in time; and the
constants of the real-time controllers (:mod:`asmm.character.arm_controller`,
:mod:`asmm.character.fingers`): when a loop has settled, how the wrist tracks its plan, how the arms
keep out of each other (:mod:`asmm.character.contacts`), the comfortable postures.
"""

from __future__ import annotations

import numpy as np

from ..control.settings import LoopParameters

__all__ = [
    "SETTLED_SPEED",
    "SETTLED_STEPS",
    "STALL_BAND",
    "REST_TOLERANCE",
    "SMALLEST_TURN",
    "POSTURE_TOLERANCE",
    "POSTURE_STALL",
    "TRANSPORT_DISTANCE",
    "TRACKING_GAIN",
    "FEEDBACK_SPEED",
    "GAIN_RANGE",
    "DIRECTION_CORRECTION",
    "CORRECTION_LEAK",
    "CORRECTION_ALIGNMENT",
    "SENSITIVITY_SMOOTHING",
    "SPEED_CAP",
    "LEAVE_BLEND",
    "HOLD_TIME",
    "HOLD_PROGRESS",
    "REST_BELL",
    "SENSITIVITY_RANGE",
    "COMFORT_ELBOW_RISE",
    "COMFORT_WRIST_FLEXION",
    "CONTACT_TIME",
    "ARMS_MARGIN",
    "SKIN",
    "PUSH",
    "TOUCHING_GAP",
    "LEAVE_CONTACT_GAP",
    "HAND_RADIUS",
    "ARM_TIME_SCALE",
    "ARM_ONSET",
    "ARM_PARAMETERS",
    "PALM_PARAMETERS",
    "FINGER_PARAMETERS",
]

#: Joint speed [rad/s] below which a loop that had a target has come to rest (it has converged, or is stuck).
SETTLED_SPEED = 0.02
#: Consecutive control steps below SETTLED_SPEED that make a loop settled (a turning point is not rest).
SETTLED_STEPS = 5
#: A stalled loop is settled while within this many times its tolerance (or stall distance) of its best distance.
STALL_BAND = 0.5
#: Largest distance of every arm joint from its rest angle for a rest target to count as reached [rad].
REST_TOLERANCE = np.radians(2.0)
#: Smaller turns of the swivel [rad] are not carried out on the shoulder (a settled swivel's creep).
SMALLEST_TURN = 1e-6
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
SENSITIVITY_RANGE = (0.05, 1.0)
#: Comfortable postures (traded against the palm's accuracy): the palm's swivel may not raise the elbow more than
#: this over the shoulder [m] (at the reference height), and the palm uses the wrist's flexion and extension up to
#: COMFORT_WRIST_FLEXION [rad] only.
COMFORT_ELBOW_RISE = 0.04
COMFORT_WRIST_FLEXION = np.radians(60.0)
#: The other arm (signed distances between capsules): the wrist closes the gap between its forearm or hand and the
#: other arm's at most at the gap over CONTACT_TIME [s] (so it slows down smoothly and touches at no speed), and is
#: pushed apart at the tracking's gain within SKIN; a turn of the palm that would bring the hand within half of SKIN
#: of the other arm waits (a turn that only comes nearer is taken: the push keeps the gap); pairs further apart than
#: ARMS_MARGIN [m] are not looked at.  The midline between two hands that meet is kept to the same way (the palm's
#: turns do not wait for it).
CONTACT_TIME = 0.1
ARMS_MARGIN = 0.1
#: Gap [m] the other arm is kept at (the capsules' surfaces touch at this).
SKIN = 0.006
#: The push apart inside SKIN, in multiples of the tracking's gain (more rings: the gain is at 0.5 / dt).
PUSH = 1.0
#: Gap [m] under which the other arm holds the wrist back (a stall there is held).
TOUCHING_GAP = 0.03
#: Gap [m] to the other arm under which the way out of rest is left for a tracked plan.
LEAVE_CONTACT_GAP = 0.06
#: Radius of the hand about the wrist centre kept out of the body [m] (at the reference height).
HAND_RADIUS = 0.03
#: How much faster than the defaults of :class:`~asmm.control.settings.LoopParameters` the arm position loop runs
#: (:meth:`~asmm.control.settings.LoopParameters.time_scaled`: its rates times this, its time constants divided by it).
ARM_TIME_SCALE = 1.5
#: The GO signal's onset of the arm position loop before :data:`ARM_TIME_SCALE` [s]: its half-rise time
#: (``go(onset) = stiffness / 2``), 0.85 s once scaled (1.275 / 1.5).
ARM_ONSET = 1.275
#: Neutral loop parameters of the arm position loop (distances in metres): the defaults of
#: :class:`~asmm.control.settings.LoopParameters` :data:`ARM_TIME_SCALE` times faster, with the speed in the sensory
#: space (``sensitivity``, a typical 0.3 m of wrist travel per radian) and a GO signal that rises as
#: ``t**4`` to half its height in 0.85 s (:data:`ARM_ONSET`): a movement of 30-50 cm takes about 1.2 s, its speed
#: peaking near its middle.
ARM_PARAMETERS = LoopParameters(tolerance=0.02, onset=ARM_ONSET, go_exponent=4.0, sensitivity=0.3).time_scaled(ARM_TIME_SCALE)
#: Neutral loop parameters of the palm sub-loop (the error is a chord of the unit sphere, about radians).
PALM_PARAMETERS = LoopParameters(max_speed=4.0, stiffness=14.0, onset=0.5, tolerance=np.radians(10.0))
#: Neutral loop parameters of the finger loops (errors in radians).
FINGER_PARAMETERS = LoopParameters(max_speed=4.0, stiffness=8.0, onset=0.5, limit_margin=0.05, tolerance=np.radians(5.0))
