"""Chains from URDF robot descriptions.

:func:`load_urdf` reads a URDF file with `yourdfpy <https://github.com/clemense/yourdfpy>`_
(the optional extra ``asmm[urdf]``) and turns the joints from a base link to a tip link into a
:class:`~asmm.kinematics.chain.KinematicChain`:

* each joint's ``<origin>`` (``xyz`` and ``rpy``) becomes its offset and origin rotation, its
  ``<axis>`` (x by default, as URDF says) its axis in its own frame;
* ``revolute`` and ``prismatic`` joints keep their ``<limit>``; a ``continuous`` joint is bounded
  to one turn, ``[-pi, pi]``, unless its ``<limit>`` gives a range;
* ``fixed`` joints are folded into the next moving joint's origin, or into the tool point after
  the last one (the tip link's origin is the end point);
* ``floating`` and ``planar`` joints, which a serial chain of one-coordinate joints cannot hold,
  are refused.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InvalidInputError
from .chain import KinematicChain

__all__ = ["load_urdf"]

#: URDF joint types and the chain's joint type they become (None: folded in).
_TYPES = {"revolute": "revolute", "continuous": "revolute", "prismatic": "prismatic", "fixed": None}


def _read(path: Path):
    try:
        import yourdfpy
    except ImportError as error:  # an optional extra
        raise InvalidInputError("loading a URDF needs yourdfpy: pip install 'asmm[urdf]'") from error
    if not path.is_file():
        raise InvalidInputError(f"path must be an existing URDF file, got {str(path)!r}")
    try:
        return yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False,
                                  build_collision_scene_graph=False, load_collision_meshes=False)
    except Exception as error:  # the library's own parse errors, whatever their type
        raise InvalidInputError(f"{str(path)!r} is not a readable URDF file: {error}") from error


def load_urdf(path, tip: str, base: str | None = None, name: str | None = None) -> KinematicChain:
    """The chain of a URDF robot from ``base`` to ``tip``.

    Parameters
    ----------
    path : path-like
        A URDF file (meshes are not read).
    tip : str
        The link whose origin is the chain's end point.
    base : str, optional
        The link the chain starts from (its frame is the world frame); the robot's root link by default.
    name : str, optional
        The chain's name (the robot's name by default).

    Returns
    -------
    KinematicChain
        Joint names and limits from the file; angles in radians, lengths in metres.

    Raises
    ------
    InvalidInputError
        If yourdfpy is missing, the file is not a URDF, a link is unknown, ``tip`` does not descend
        from ``base``, a joint on the way is floating or planar, or there is no moving joint.
    """
    path = Path(path)
    robot = _read(path).robot
    links = [link.name for link in robot.links]
    parent_joint = {joint.child: joint for joint in robot.joints}
    roots = [link for link in links if link not in parent_joint]
    base = roots[0] if base is None and roots else base
    for label, link in (("tip", tip), ("base", base)):
        if not isinstance(link, str) or link not in links:
            raise InvalidInputError(f"{label} must be a link of {str(path)!r} ({', '.join(links)}), got {link!r}")
    joints, link = [], tip
    while link != base:
        if link not in parent_joint:
            raise InvalidInputError(f"tip must be a link below base: {tip!r} does not descend from {base!r}")
        joints.append(parent_joint[link])
        link = parent_joint[link].parent
    joints.reverse()

    axes, offsets, rotations, lower, upper, types, names = [], [], [], [], [], [], []
    pending = np.eye(4)  # fixed transforms since the last moving joint
    for joint in joints:
        if joint.type not in _TYPES:
            raise InvalidInputError(f"joint {joint.name!r} is {joint.type}: a chain holds revolute, continuous, "
                                    f"prismatic and fixed joints only")
        origin = pending @ (np.eye(4) if joint.origin is None else np.asarray(joint.origin, dtype=np.float64))
        if _TYPES[joint.type] is None:
            pending = origin
            continue
        pending = np.eye(4)
        axis = np.array([1.0, 0.0, 0.0]) if joint.axis is None else np.asarray(joint.axis, dtype=np.float64)
        limit = joint.limit
        lo = None if limit is None or limit.lower is None else float(limit.lower)
        hi = None if limit is None or limit.upper is None else float(limit.upper)
        if joint.type == "continuous" and not (lo is not None and hi is not None and lo < hi):
            lo, hi = -np.pi, np.pi  # one turn
        if lo is None or hi is None or not lo < hi:
            raise InvalidInputError(f"joint {joint.name!r} ({joint.type}) needs a <limit> with lower < upper, "
                                    f"got lower={lo}, upper={hi}")
        axes.append(axis)
        offsets.append(origin[:3, 3])
        rotations.append(origin[:3, :3])
        lower.append(lo)
        upper.append(hi)
        types.append(_TYPES[joint.type])
        names.append(joint.name)
    if not axes:
        raise InvalidInputError(f"no moving joint between {base!r} and {tip!r} in {str(path)!r}")
    return KinematicChain(axes=axes, offsets=offsets, lower=lower, upper=upper, tool_offset=pending[:3, 3],
                          joint_names=tuple(names), name=name or robot.name or path.stem,
                          origin_rotations=rotations, joint_types=tuple(types))
