"""The five fingers of the hand (paper section 6.2): four 4-DOF chains and a thumb.

Each finger has three joints and four degrees of freedom: the metacarpo-
phalangeal joint (MCP) flexes and abducts, the proximal and distal
interphalangeal joints (PIP, DIP) flex.  The thumb is adapted to its own
anatomy: its carpometacarpal joint (CMC) at the base of the palm abducts away
from the palm and flexes across it, then its MCP and interphalangeal (IP)
joints flex.

Segment lengths are fractions of the hand length (wrist crease to the tip of
the middle finger, 0.108 H of body height H, Winter 2009) from Buchholz,
Armstrong & Goldstein, *Anthropometric data for describing the kinematics of
the human hand*, Ergonomics 35(3):261-273, 1992, table 2:

=========  ==========  ========  ======  ======
finger     metacarpal  proximal  middle  distal
=========  ==========  ========  ======  ======
thumb      0.251       0.196     --      0.158
index      0.374       0.265     0.143   0.097
middle     0.373       0.277     0.170   0.108
ring       0.336       0.259     0.165   0.107
little     0.295       0.206     0.117   0.093
=========  ==========  ========  ======  ======

The knuckles are spread over a hand breadth of 0.049 H (8.6 cm at the
reference height :data:`~asmm.character.arm.REFERENCE_HEIGHT`).  Joint ranges are
the AAOS average ranges of motion (Greene & Heckman, *The Clinical Measurement
of Joint Motion*, AAOS 1994): MCP flexion 90 deg and extension 45 deg, PIP
flexion 100 deg, DIP flexion 90 deg and extension 10 deg; thumb CMC palmar
abduction 70 deg, CMC flexion 15 deg and extension 20 deg, MCP flexion 50 deg,
IP flexion 80 deg and extension 20 deg.  Finger abduction (not tabulated by
the AAOS) is limited to 20 deg either way (15 deg for the middle finger).

Frames: every finger chain is expressed in the frame of the last wrist joint
of its arm (see :func:`~asmm.character.arm.human_arm`): at rest the
fingers point along ``-z``, the palm faces ``-x`` for the right hand and the
thumb side is ``+y``.  Flexion turns a finger towards the palm.
"""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInputError
from ..kinematics.chain import KinematicChain, rotation_matrices
from ..kinematics.mirror import mirror_chain
from ..validation import check_positive
from .arm import HAND_FRACTION, REFERENCE_HEIGHT, chain_name, check_side

__all__ = [
    "FINGER_NAMES",
    "FINGER_JOINT_NAMES",
    "THUMB_JOINT_NAMES",
    "PALM_NORMALS",
    "HAND_BREADTH_FRACTION",
    "human_finger",
]

FINGER_NAMES = ("thumb", "index", "middle", "ring", "little")
#: The normal of each palm (the way it faces) in the frame of the last wrist joint of its arm.
PALM_NORMALS = {"right": (-1.0, 0.0, 0.0), "left": (1.0, 0.0, 0.0)}
FINGER_JOINT_NAMES = ("mcp_abduction", "mcp_flexion", "pip_flexion", "dip_flexion")
THUMB_JOINT_NAMES = ("cmc_abduction", "cmc_flexion", "mcp_flexion", "ip_flexion")

#: Segment lengths as fractions of the hand length (Buchholz et al. 1992).
SEGMENT_FRACTIONS = {
    "thumb": (0.251, 0.196, 0.158),
    "index": (0.374, 0.265, 0.143, 0.097),
    "middle": (0.373, 0.277, 0.170, 0.108),
    "ring": (0.336, 0.259, 0.165, 0.107),
    "little": (0.295, 0.206, 0.117, 0.093),
}
HAND_BREADTH_FRACTION = 0.049

#: Position of each knuckle across the palm, in hand breadths towards the thumb side.
_KNUCKLE_SPREAD = {"index": 0.30, "middle": 0.10, "ring": -0.10, "little": -0.30}
#: Which way each finger abducts (away from the middle finger): +1 towards the thumb.
_ABDUCTION_SIDE = {"index": 1.0, "middle": 1.0, "ring": -1.0, "little": -1.0}

_FINGER_RANGES_DEG = ((-20.0, 20.0), (-45.0, 90.0), (0.0, 100.0), (-10.0, 90.0))
_MIDDLE_ABDUCTION_DEG = (-15.0, 15.0)
_THUMB_RANGES_DEG = ((0.0, 70.0), (-20.0, 15.0), (0.0, 50.0), (-20.0, 80.0))
#: The thumb's rest direction leans this far from the fingers towards the thumb side.
_THUMB_LEAN_DEG = 40.0


def human_finger(finger: str, height: float = REFERENCE_HEIGHT, side: str = "right") -> KinematicChain:
    """One finger of the hand, in the frame of the last wrist joint.

    Parameters
    ----------
    finger : {"thumb", "index", "middle", "ring", "little"}
    height : float
        Body height H [m].
    side : {"right", "left"}

    Returns
    -------
    KinematicChain
        Four joints; its base is the knuckle (the CMC joint for the thumb) in
        the wrist frame, its end point the finger tip.

    Raises
    ------
    InvalidInputError
        On an unknown finger or side, or a height that is not positive.

    Examples
    --------
    >>> f = human_finger("index")
    >>> f.n_dof, f.joint_names[1]
    (4, 'mcp_flexion')
    """
    height = check_positive(height, "height")
    if finger not in FINGER_NAMES:
        raise InvalidInputError(f"finger must be one of {FINGER_NAMES}, got {finger!r}")
    check_side(side)
    hand_length = HAND_FRACTION * height
    breadth = HAND_BREADTH_FRACTION * height
    lengths = [f * hand_length for f in SEGMENT_FRACTIONS[finger]]
    base = np.eye(4)
    if finger == "thumb":
        base[:3, 3] = [-0.15 * breadth, 0.35 * breadth, -0.10 * hand_length]
        base[:3, :3] = rotation_matrices(np.array([1.0, 0.0, 0.0]), np.radians(_THUMB_LEAN_DEG))
        axes = [[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 1.0, 0.0]]
        offsets = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, -lengths[0]], [0.0, 0.0, -lengths[1]]]
        tool = [0.0, 0.0, -lengths[2]]
        ranges, names = _THUMB_RANGES_DEG, THUMB_JOINT_NAMES
    else:
        base[:3, 3] = [0.0, _KNUCKLE_SPREAD[finger] * breadth, -lengths[0]]
        s = _ABDUCTION_SIDE[finger]
        axes = [[s, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 1.0, 0.0], [0.0, 1.0, 0.0]]
        offsets = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, -lengths[1]], [0.0, 0.0, -lengths[2]]]
        tool = [0.0, 0.0, -lengths[3]]
        ranges = (_MIDDLE_ABDUCTION_DEG,) + _FINGER_RANGES_DEG[1:] if finger == "middle" else _FINGER_RANGES_DEG
        names = FINGER_JOINT_NAMES
    limits = np.radians(np.array(ranges))
    right = KinematicChain(
        axes=axes,
        offsets=offsets,
        lower=limits[:, 0],
        upper=limits[:, 1],
        tool_offset=tool,
        base=base,
        joint_names=names,
        name=chain_name("right", finger),
    )
    return right if side == "right" else mirror_chain(right, chain_name("left", finger))
