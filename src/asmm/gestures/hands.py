"""Two hands sent to one place (paper section 7, synchronisation): they meet side by side.

A signer who brings both hands to the centre of the signing space puts each on
its own side of the midline, palms facing and nearly touching; sent to one
point, two wrists would pass through each other.  :func:`meeting_targets` moves
two wrist targets handed over together apart across the body when they are
nearer than :data:`HAND_SEPARATION`, and says whether it did, so that the
scheduler can turn palms that were given no orientation towards each other.
"""

from __future__ import annotations

import numpy as np

from ..kinematics.volumes import REFERENCE_HEIGHT, limb_capsules
from ..validation import as_float_array, check_positive

__all__ = ["HAND_SEPARATION", "meeting_targets"]

#: Least distance [m] across the body between the wrist targets of two hands handed over together (at the
#: reference height): twice the radius of a hand's capsule (:func:`~asmm.kinematics.volumes.limb_capsules`)
#: and 1 cm, so the hands meet side by side, palms about 1 cm apart, instead of at one point.
HAND_SEPARATION = 2.0 * max(limb_capsules("right")[2].radii(REFERENCE_HEIGHT)) + 0.01


def meeting_targets(right, left, height: float = REFERENCE_HEIGHT) -> tuple[np.ndarray, np.ndarray] | None:
    """The wrist targets of the right and left hand moved apart across the body, or None when they are far enough.

    Parameters
    ----------
    right, left : array_like of shape (3,)
        Wrist targets [m]; the right hand is on the ``+x`` side of the body.
    height : float
        Body height [m]: the separation scales with it.

    Returns
    -------
    (ndarray, ndarray) or None
        Both targets shifted along ``x``, symmetrically, so that ``right[0] - left[0]`` is the separation.

    Examples
    --------
    >>> right, left = meeting_targets([0.0, 0.3, 1.2], [0.0, 0.3, 1.2])
    >>> right.round(3).tolist(), left.round(3).tolist()
    ([0.035, 0.3, 1.2], [-0.035, 0.3, 1.2])
    >>> meeting_targets([0.2, 0.3, 1.2], [-0.2, 0.3, 1.2]) is None
    True
    """
    right = as_float_array(right, "right", shape=(3,))
    left = as_float_array(left, "left", shape=(3,))
    separation = HAND_SEPARATION * check_positive(height, "height") / REFERENCE_HEIGHT
    gap = float(right[0] - left[0])
    if gap >= separation:
        return None
    shift = np.array([(separation - gap) / 2.0, 0.0, 0.0])
    return right + shift, left - shift
