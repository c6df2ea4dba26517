"""The 7-DOF human arm of the paper (section 6.2, figure 4), the sides of the body and its height.

Segment lengths are fractions of body height ``H`` from the anthropometric
table of Drillis & Contini (1966) as reproduced in D. A. Winter,
*Biomechanics and Motor Control of Human Movement*, 4th ed., Wiley 2009,
figure 4.1: upper arm 0.186 H, forearm 0.146 H, hand 0.108 H, shoulder
height 0.818 H, shoulder width (biacromial) 0.259 H.

Joint ranges are the average adult active ranges of motion of the American
Academy of Orthopaedic Surgeons, *Joint Motion: Method of Measuring and
Recording* (1965), as tabulated in Greene & Heckman, *The Clinical
Measurement of Joint Motion*, AAOS 1994:

==========================  =============================  ==============
joint                       motion (positive direction)    range [deg]
==========================  =============================  ==============
shoulder_flexion            flexion / extension            -60 .. 180
shoulder_abduction          abduction / adduction          -30 .. 180
shoulder_rotation           internal / external rotation   -90 .. 70
elbow_flexion               flexion                          0 .. 150
forearm_pronation           pronation / supination         -80 .. 80
wrist_flexion               flexion / extension            -70 .. 80
wrist_deviation             radial / ulnar deviation       -30 .. 20
==========================  =============================  ==============

World frame: ``x`` to the character's right, ``y`` forward, ``z`` up, the
origin on the floor between the feet.  At ``q = 0`` the arm hangs along the
body with the palm facing the thigh and the thumb forward.
"""

from __future__ import annotations

import weakref

import numpy as np

from ..errors import InvalidInputError
from ..kinematics.chain import KinematicChain, rotation_matrices
from ..kinematics.mirror import mirror_chain
from ..validation import as_float_array, check_between

__all__ = [
    "REFERENCE_HEIGHT",
    "HEIGHT_RANGE",
    "check_height",
    "human_arm",
    "arm_wrist_chain",
    "check_side",
    "check_arm",
    "other_side",
    "chain_name",
    "split_chain_name",
    "ARM_JOINT_NAMES",
    "ARM_RANGES_DEG",
    "ARM_REST_DEG",
    "ARM_REST",
    "SIDES",
    "WRIST_FRAME",
    "swivel_shoulder",
    "swivel_shoulders",
    "POSITION_JOINTS",
    "DISTAL_JOINTS",
    "UPPER_ARM_FRACTION",
    "FOREARM_FRACTION",
    "HAND_FRACTION",
    "SHOULDER_HEIGHT_FRACTION",
    "SHOULDER_WIDTH_FRACTION",
]

#: Joint names of the arm preset, from the shoulder to the wrist.
ARM_JOINT_NAMES = (
    "shoulder_flexion",
    "shoulder_abduction",
    "shoulder_rotation",
    "elbow_flexion",
    "forearm_pronation",
    "wrist_flexion",
    "wrist_deviation",
)

#: (lower, upper) range of motion of each arm joint [deg] (AAOS 1965).
ARM_RANGES_DEG = (
    (-60.0, 180.0),
    (-30.0, 180.0),
    (-90.0, 70.0),
    (0.0, 150.0),
    (-80.0, 80.0),
    (-70.0, 80.0),
    (-30.0, 20.0),
)

#: The rest posture of an arm, the start of every animation and where a ``rest`` target goes back to [deg]:
#: hanging along the body, the elbow a little bent as a relaxed arm's is (not straight against its stop,
#: where no small joint motion can lift the hand: a reach from there would start sideways).
ARM_REST_DEG = (0.0, 0.0, 0.0, 15.0, 0.0, 0.0, 0.0)
#: :data:`ARM_REST_DEG` in radians, shape (7,).
ARM_REST = np.radians(ARM_REST_DEG)
ARM_REST.flags.writeable = False

#: The two sides of the body, the character's own right and left.
SIDES = ("right", "left")

#: Index of the arm joint frame whose origin is the wrist centre (the first wrist joint).
WRIST_FRAME = 5

#: The arm joints that place the wrist centre: the shoulder's three and the elbow.
POSITION_JOINTS = slice(0, 4)
#: The arm joints that turn the hand about the wrist centre without moving it: forearm and wrist.
DISTAL_JOINTS = slice(4, 7)

#: The body height H [m] of the presets by default (near the adult mean of anthropometric surveys); the sizes
#: written for the body (its volumes, the scene's framing) are given at this height and scale with it.
REFERENCE_HEIGHT = 1.75
#: Accepted body heights H [m]: the segment proportions are those of human bodies, whose heights lie in this range.
HEIGHT_RANGE = (0.5, 2.75)


def check_height(height, name: str = "height") -> float:
    """``height`` as a float [m] if it is a human body height (within :data:`HEIGHT_RANGE`).

    Raises
    ------
    InvalidInputError
        Otherwise, naming the range and its reason.
    """
    return check_between(height, name, *HEIGHT_RANGE, unit="m",
                         reason="a human body height, for which the anthropometric segment proportions hold")


#: Segment lengths and shoulder placement as fractions of the body height (Winter; Drillis and Contini).
UPPER_ARM_FRACTION = 0.186
FOREARM_FRACTION = 0.146
HAND_FRACTION = 0.108
SHOULDER_HEIGHT_FRACTION = 0.818
SHOULDER_WIDTH_FRACTION = 0.259

def check_side(side) -> str:
    """``side`` if it is "right" or "left".

    Raises
    ------
    InvalidInputError
        Otherwise.
    """
    if side not in SIDES:
        raise InvalidInputError(f"side must be 'right' or 'left', got {side!r}")
    return side


def check_arm(arm) -> KinematicChain:
    """``arm`` if it is a 7-joint :class:`~asmm.kinematics.chain.KinematicChain` (an arm of :func:`human_arm`).

    Raises
    ------
    InvalidInputError
        Otherwise.
    """
    if not isinstance(arm, KinematicChain) or arm.n_dof != 7:
        raise InvalidInputError(f"arm must be a 7-joint KinematicChain from human_arm, got {arm!r}")
    return arm


def other_side(side) -> str:
    """The other side of the body: "left" for "right" and the reverse."""
    return SIDES[1 - SIDES.index(check_side(side))]


def chain_name(side, part: str) -> str:
    """The name of a chain of the character: ``"<side>_<part>"``, e.g. ``chain_name("left", "arm") == "left_arm"``."""
    return f"{check_side(side)}_{part}"


def split_chain_name(name: str) -> tuple[str, str]:
    """``(side, part)`` of a chain name made by :func:`chain_name`.

    Raises
    ------
    InvalidInputError
        If ``name`` is not ``"<side>_<part>"`` with a side of :data:`SIDES`.

    Examples
    --------
    >>> split_chain_name("right_index")
    ('right', 'index')
    """
    side, _, part = str(name).partition("_")
    if side not in SIDES or not part:
        raise InvalidInputError(f"chain name must be '<side>_<part>' with side 'right' or 'left', got {name!r}")
    return side, part


def human_arm(height: float = REFERENCE_HEIGHT, side: str = "right") -> KinematicChain:
    """The 7-DOF human arm: shoulder 3, elbow 1, forearm 1, wrist 2.

    Parameters
    ----------
    height : float
        Body height H [m]; segment lengths and the shoulder position scale with it.
    side : {"right", "left"}
        Which arm; the left one is the mirror image of the right one.

    Returns
    -------
    KinematicChain
        Its end point is the tip of the hand (0.108 H beyond the wrist).

    Raises
    ------
    InvalidInputError
        If ``height`` is outside :data:`HEIGHT_RANGE` or ``side`` is unknown.

    Examples
    --------
    >>> arm = human_arm()
    >>> arm.n_dof
    7
    >>> round(float(np.linalg.norm(arm.forward(np.zeros(7)) - arm.base[:3, 3])), 4)
    0.77
    """
    height = check_height(height)
    check_side(side)
    upper_arm = UPPER_ARM_FRACTION * height
    forearm = FOREARM_FRACTION * height
    hand = HAND_FRACTION * height
    base = np.eye(4)
    base[:3, 3] = [SHOULDER_WIDTH_FRACTION * height / 2.0, 0.0, SHOULDER_HEIGHT_FRACTION * height]
    limits = np.radians(np.array(ARM_RANGES_DEG))
    right = KinematicChain(
        axes=[
            [1.0, 0.0, 0.0],  # flexion brings the arm forward
            [0.0, -1.0, 0.0],  # abduction lifts it sideways, away from the body
            [0.0, 0.0, 1.0],  # internal rotation about the humerus
            [1.0, 0.0, 0.0],  # elbow flexion
            [0.0, 0.0, 1.0],  # pronation about the forearm
            [0.0, 1.0, 0.0],  # wrist flexion, toward the palm
            [1.0, 0.0, 0.0],  # radial deviation, toward the thumb
        ],
        offsets=[
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0],
            [0.0, 0.0, -upper_arm],
            [0.0, 0.0, 0.0],
            [0.0, 0.0, -forearm],
            [0.0, 0.0, 0.0],
        ],
        lower=limits[:, 0],
        upper=limits[:, 1],
        tool_offset=[0.0, 0.0, -hand],
        base=base,
        joint_names=ARM_JOINT_NAMES,
        name=chain_name("right", "arm"),
    )
    return right if side == "right" else mirror_chain(right, chain_name("left", "arm"))


def arm_wrist_chain(arm: KinematicChain) -> KinematicChain:
    """The first four joints of an arm preset, with the wrist centre as end point.

    The forearm rotation turns about the forearm's own axis and the wrist
    joints sit at the wrist centre, so the wrist position depends on the
    shoulder and elbow angles only: this 4-DOF chain places the wrist, and the
    last three joints of the arm are left to orient the hand.

    Parameters
    ----------
    arm : KinematicChain
        A chain made by :func:`human_arm`.

    Returns
    -------
    KinematicChain
        Named ``"<arm name>_wrist"``.

    Examples
    --------
    >>> arm = human_arm()
    >>> q = np.radians([30.0, 20.0, 10.0, 45.0, 50.0, 10.0, 5.0])
    >>> bool(np.allclose(arm_wrist_chain(arm).forward(q[:4]), arm.frames(q)[WRIST_FRAME, :3, 3]))
    True
    """
    check_arm(arm)
    return KinematicChain(
        axes=arm.axes[POSITION_JOINTS],
        offsets=arm.offsets[POSITION_JOINTS],
        lower=arm.lower[POSITION_JOINTS],
        upper=arm.upper[POSITION_JOINTS],
        tool_offset=arm.offsets[WRIST_FRAME],
        base=arm.base,
        joint_names=arm.joint_names[POSITION_JOINTS],
        name=f"{arm.name}_wrist",
    )


#: The wrist chain of each arm swivelled (:func:`swivel_shoulders` needs only the shoulder and elbow joints).
_wrist_chains: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def swivel_shoulder(arm: KinematicChain, q_position, angle: float) -> np.ndarray | None:
    """Shoulder angles after turning the whole arm by ``angle`` about the shoulder-wrist line.

    The wrist stays where it is (the elbow angle is unchanged): this is the
    arm's one redundant motion for a wrist position.  The new shoulder rotation
    is decomposed into the three shoulder joints (intrinsic x, y, z, each about
    its own sign of axis), the solution nearest the current angles.

    Parameters
    ----------
    arm : KinematicChain
        A 7-joint arm of :func:`human_arm`.
    q_position : array_like of shape (4,)
        The shoulder and elbow angles (:data:`POSITION_JOINTS`) [rad].
    angle : float
        The turn about the unit shoulder-to-wrist direction [rad] (right-handed).

    Returns
    -------
    ndarray of shape (3,) or None
        The new shoulder angles [rad]; None when they would leave the joint limits.

    Examples
    --------
    >>> arm = human_arm()
    >>> q = np.radians([40.0, 20.0, 10.0, 90.0])
    >>> shoulder = swivel_shoulder(arm, q, 0.3)
    >>> wrist = arm_wrist_chain(arm)
    >>> bool(np.allclose(wrist.forward(np.r_[shoulder, q[3]]), wrist.forward(q)))
    True
    """
    best = swivel_shoulders(arm, q_position, np.array([float(angle)]))[0]
    return None if np.isnan(best[0]) else best


#: The diagonal of the shoulder's three axes, ``arm.axes[_DIAGONAL]``.
_DIAGONAL = (np.arange(3), np.arange(3))


def swivel_shoulders(arm: KinematicChain, q_position, angles) -> np.ndarray:
    """:func:`swivel_shoulder` for many turns at once.

    Parameters
    ----------
    arm : KinematicChain
    q_position : array_like of shape (4,) [rad]
    angles : array_like of shape (k,) [rad]

    Returns
    -------
    ndarray of shape (k, 3)
        Shoulder angles [rad]; rows of NaN where the turn leaves the joint limits.
    """
    check_arm(arm)
    q_position = as_float_array(q_position, "q_position", shape=(4,))
    angles = as_float_array(angles, "angles", ndim=1)
    wrist_chain = _wrist_chains.get(arm)
    if wrist_chain is None:
        wrist_chain = _wrist_chains[arm] = arm_wrist_chain(arm)
    frames = wrist_chain.batch_frames(q_position[None])[0]  # checked above; the shoulder's and the elbow's frames
    axis = wrist_chain.end_points(frames[None])[0] - arm.base[:3, 3]  # to the wrist centre
    norm = float(np.linalg.norm(axis))
    current = q_position[:3]
    if norm < 1e-9:
        return np.broadcast_to(current, (angles.size, 3)).copy()
    r = arm.base[:3, :3].T @ rotation_matrices(axis / norm, angles) @ frames[2, :3, :3]  # (k, 3, 3)
    # r = Rx(a) Ry(b) Rz(c): the intrinsic x, y, z angles in closed form, and the other solution
    candidates = np.empty((angles.size, 2, 3))
    a = candidates[:, 0, 0] = np.arctan2(-r[:, 1, 2], r[:, 2, 2])
    b = candidates[:, 0, 1] = np.arcsin(np.minimum(np.maximum(r[:, 0, 2], -1.0), 1.0))
    c = candidates[:, 0, 2] = np.arctan2(-r[:, 0, 1], r[:, 0, 0])
    candidates[:, 1, 0], candidates[:, 1, 1], candidates[:, 1, 2] = a + np.pi, np.pi - b, c + np.pi
    signs = np.sign(arm.axes[_DIAGONAL])  # the shoulder turns about +-x, then +-y, then +-z
    candidates = candidates * signs  # (k, 2, 3)
    candidates = (candidates - current + np.pi) % (2 * np.pi) - np.pi + current  # nearest turn
    pick = np.argmin(np.abs(candidates - current).sum(axis=2), axis=1)
    best = candidates[np.arange(angles.size), pick]
    outside = np.any((best < arm.lower[:3]) | (best > arm.upper[:3]), axis=1)
    best[outside] = np.nan
    return best
