"""Mirror images through the plane ``x = 0`` of the world frame: of points, directions and whole chains.

With ``x`` to a character's right, the plane ``x = 0`` is its sagittal plane (the midline of the body):
the mirror image of the right arm is the left arm, of a target of the right hand the left hand's.
"""

from __future__ import annotations

import numpy as np

from .chain import KinematicChain

__all__ = ["MIRROR", "mirror_vectors", "mirror_chain"]

#: The reflection through the sagittal plane ``x = 0`` (the body's midline): right becomes left.
MIRROR = np.diag([-1.0, 1.0, 1.0])
MIRROR.flags.writeable = False


def mirror_vectors(vectors) -> np.ndarray:
    """Points or directions reflected through the sagittal plane ``x = 0`` (``x`` negated).

    Parameters
    ----------
    vectors : array_like of shape (..., 3)
        World points [m] or directions.

    Returns
    -------
    ndarray of the same shape

    Examples
    --------
    >>> mirror_vectors([0.2, 0.3, 1.0]).tolist()
    [-0.2, 0.3, 1.0]
    """
    return np.asarray(vectors, dtype=np.float64) @ MIRROR


def mirror_chain(chain: KinematicChain, name: str) -> KinematicChain:
    """The mirror image of ``chain`` through the sagittal plane ``x = 0``.

    A reflection reverses the sense of rotations, so each axis ``a`` becomes
    ``-S a`` with ``S = diag(-1, 1, 1)``: the same joint angle then gives the
    mirrored posture, and the joint limits are unchanged.

    Parameters
    ----------
    chain : KinematicChain
    name : str
        The name of the mirrored chain.

    Returns
    -------
    KinematicChain
    """
    base = chain.base.copy()
    base[:3, :3] = MIRROR @ base[:3, :3] @ MIRROR
    base[:3, 3] = MIRROR @ base[:3, 3]
    return KinematicChain(
        axes=-(chain.axes @ MIRROR),
        offsets=chain.offsets @ MIRROR,
        lower=chain.lower,
        upper=chain.upper,
        tool_offset=MIRROR @ chain.tool_offset,
        base=base,
        joint_names=chain.joint_names,
        name=name,
    )
