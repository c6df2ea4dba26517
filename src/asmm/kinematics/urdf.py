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

:func:`write_urdf` does the converse: it writes a :class:`~asmm.kinematics.chain.KinematicChain`
(the human arm, say) as a URDF file that other kinematics libraries can read, and that
:func:`load_urdf` reads back as the same forward map.
"""

from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from ..errors import InvalidInputError
from .chain import KinematicChain

__all__ = ["load_urdf", "write_urdf"]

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
                          origin_rotations=rotations, joint_types=tuple(types),
                          source={"urdf": str(path.resolve()), "tip": tip, "base": base})


def _rpy(rotation: np.ndarray) -> np.ndarray:
    """URDF roll, pitch, yaw of a rotation matrix: ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)``."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_matrix(rotation).as_euler("xyz")  # extrinsic x, y, z: URDF's convention


def _numbers(values) -> str:
    return " ".join(repr(float(v)) for v in values)


def write_urdf(chain: KinematicChain, path, base_link: str = "base", tip_link: str = "tip") -> Path:
    """Write a chain as a URDF file.

    The links are ``base_link``, one per joint (``<joint name>_link``) and ``tip_link``, whose origin
    is the chain's end point. Each moving joint carries its offset, origin rotation (as ``rpy``),
    axis and limits (the first one's origin also the chain's ``base`` transform), and a last fixed
    joint, ``<tip_link>_joint``, the tool offset. No inertia or geometry is written: the file
    describes kinematics only.

    Parameters
    ----------
    chain : KinematicChain
        The chain; its joint names become the URDF joint names.
    path : path-like
        The file to write.
    base_link, tip_link : str
        Names of the first and last links (to pass as ``load_urdf(path, tip=tip_link)``).

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    InvalidInputError
        If ``chain`` is not a :class:`KinematicChain`, or two links or two joints would have the same name.

    Examples
    --------
    >>> import tempfile, numpy as np
    >>> from asmm import human_arm, load_urdf
    >>> arm = human_arm()
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     copy = load_urdf(write_urdf(arm, folder + "/arm.urdf"), tip="tip")
    >>> q = arm.random_configurations(5, rng=0)
    >>> bool(np.abs(copy.forward(q) - arm.forward(q)).max() < 1e-12)
    True
    """
    if not isinstance(chain, KinematicChain):
        raise InvalidInputError(f"chain must be a KinematicChain, got {chain!r}")
    links = [base_link] + [f"{name}_link" for name in chain.joint_names] + [tip_link]
    joints = list(chain.joint_names) + [f"{tip_link}_joint"]
    for kind, names in (("link", links), ("joint", joints)):
        if len(set(names)) != len(names):
            raise InvalidInputError(f"{kind} names must differ, got {names}")
    lines = [f"<robot name={quoteattr(chain.name)}>"]
    lines += [f"  <link name={quoteattr(link)}/>" for link in links]

    def joint(name, kind, parent, child, xyz, rotation, extra=()):
        lines.append(f"  <joint name={quoteattr(name)} type=\"{kind}\">")
        lines.append(f"    <parent link={quoteattr(parent)}/>")
        lines.append(f"    <child link={quoteattr(child)}/>")
        lines.append(f"    <origin xyz=\"{_numbers(xyz)}\" rpy=\"{_numbers(_rpy(rotation))}\"/>")
        lines.extend(f"    {line}" for line in extra)
        lines.append("  </joint>")

    for i, name in enumerate(chain.joint_names):
        origin = np.eye(4)
        origin[:3, :3], origin[:3, 3] = chain.origin_rotations[i], chain.offsets[i]
        if i == 0:  # the base transform goes into the first joint's origin
            origin = chain.base @ origin
        limit = (f"<limit lower=\"{float(chain.lower[i])!r}\" upper=\"{float(chain.upper[i])!r}\" "
                 f"effort=\"1.0\" velocity=\"1.0\"/>")
        joint(name, chain.joint_types[i], links[i], links[i + 1], origin[:3, 3], origin[:3, :3],
              (f"<axis xyz=\"{_numbers(chain.axes[i])}\"/>", limit))
    joint(f"{tip_link}_joint", "fixed", links[-2], tip_link, chain.tool_offset, np.eye(3))
    lines.append("</robot>")
    path = Path(path)
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path
