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

import contextlib
import difflib
import io
import logging
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from ..errors import InvalidInputError
from ..fileio import atomic_write, check_output_file, read_regular_file
from .chain import KinematicChain

__all__ = ["load_urdf", "write_urdf"]

#: URDF joint types and the chain's joint type they become (None: folded in).
_TYPES = {"revolute": "revolute", "continuous": "revolute", "prismatic": "prismatic", "fixed": None}

#: Longest URDF file read [bytes]. A URDF names its meshes rather than holding them: real ones are well
#: under 1 MB (the largest of pybullet_data is 34 kB), and parsing one costs some 30 bytes of memory per
#: byte of file, so this bound keeps a hostile file well under 1 GB.
_MAX_BYTES = 16 << 20
#: Most tags (``<`` characters, an upper bound of the elements) of a URDF file: yourdfpy takes some 10 us
#: per element, and the largest file of pybullet_data (microtaur.urdf) has 1,097.
_MAX_TAGS = 100_000
#: Most moving joints of a chain: arms have 6 or 7 (the human arm 7), a mobile manipulator with a torso
#: about a dozen; no arm has more than 32, and the learned maps grow with the joints (numpy refuses
#: arrays of more than 127 dimensions at 125 joints; 200 take minutes).
_MAX_JOINTS = 32
#: Largest joint origin coordinate and prismatic limit [m]: the largest robots (gantries, linear tracks)
#: are tens of metres long, so a larger value is a mistake or an attack (1e300 breaks the learning later).
_MAX_LENGTH = 100.0
#: Largest revolute limit [rad]: about 16 turns, where multi-turn joints have a few (1e308 overflows later).
_MAX_ANGLE = 100.0
#: Most characters of a name, and most link names, a message shows.
_NAME_CHARS, _LISTED = 60, 20


def _show(name, limit: int = _NAME_CHARS) -> str:
    """``name`` for a message: quoted, non-printable characters escaped (``repr``), long ones cut."""
    text = name if isinstance(name, str) else repr(name)
    if len(text) <= limit:
        return repr(text)
    return f"{text[:limit]!r}... ({len(text)} characters)"


def _some(names: list, near) -> str:
    """At most :data:`_LISTED` of ``names`` for a message, those closest to ``near`` first."""
    # a match is short, and difflib's cost grows with the square of the length
    short = [n for n in names if isinstance(n, str) and len(n) <= 4 * _NAME_CHARS]
    close = difflib.get_close_matches(near[:4 * _NAME_CHARS], short, n=_LISTED) if isinstance(near, str) else []
    listed = close + [n for n in names[:2 * _LISTED] if n not in close][:_LISTED - len(close)]
    more = f" and {len(names) - len(listed)} more" if len(names) > len(listed) else ""
    return ", ".join(map(_show, listed)) + more if names else "none"


def _read_bytes(path: Path, where: str) -> bytes:
    """The bytes of the URDF file ``path``: a regular file (or a symbolic link to one) of at most :data:`_MAX_BYTES`,
    of at most :data:`_MAX_TAGS` tags."""
    try:
        data = read_regular_file(path, _MAX_BYTES, "path", follow_symlinks=True)  # never a FIFO, a device, a folder
    except InvalidInputError:
        raise
    except (FileNotFoundError, ValueError):  # (a name with a NUL byte)
        raise InvalidInputError(f"path must be an existing URDF file, got {where}") from None
    tags = data.count(b"<")
    if tags > _MAX_TAGS:
        raise InvalidInputError(f"a URDF file must have at most {_MAX_TAGS} tags, got {tags} '<' in {where}")
    return data


class _Collect(logging.Handler):
    """The messages logged to it, kept rather than shown (they quote the file unescaped)."""

    def __init__(self):
        super().__init__()
        self.messages = []

    def emit(self, record):
        self.messages.append(record.getMessage())


@contextlib.contextmanager
def _logged(name: str):
    """Collect what the logger ``name`` logs in the block (not passed on to the root logger)."""
    logger, collect = logging.getLogger(name), _Collect()
    propagate, logger.propagate = logger.propagate, False
    logger.addHandler(collect)
    try:
        yield collect.messages
    finally:
        logger.removeHandler(collect)
        logger.propagate = propagate


def _read(path: Path, where: str):
    try:
        import yourdfpy
    except ImportError as error:  # an optional extra
        raise InvalidInputError("loading a URDF needs yourdfpy: pip install 'asmm[urdf]'") from error
    data = _read_bytes(path, where)
    with _logged("yourdfpy") as messages, np.errstate(all="ignore"):  # NaN and inf are refused later
        try:
            return yourdfpy.URDF.load(io.BytesIO(data), build_scene_graph=False, load_meshes=False,
                                      build_collision_scene_graph=False, load_collision_meshes=False)
        except Exception as error:  # the library's own parse errors, whatever their type
            reason = messages[0] if messages else str(error)
            reason = f"an element lacks its attribute {reason}" if isinstance(error, KeyError) else reason
    raise InvalidInputError(f"{where} is not a readable URDF file: {_show(reason, 200)}")


def _parent_joints(robot, where: str) -> dict:
    """Each link's parent joint, once the joints are checked to form a tree of the file's links.

    Raises
    ------
    InvalidInputError
        If a joint names a link the file lacks, a link is the child of two joints, or a link is its
        own ancestor (a cycle, which has no root and would make the walk to the base endless).
    """
    links = {link.name for link in robot.links}
    parents = {}
    for joint in robot.joints:
        for role, link in (("parent", joint.parent), ("child", joint.child)):
            if link not in links:
                raise InvalidInputError(f"joint {_show(joint.name)} of {where} must have a link of the file as "
                                        f"{role}, got {_show(link)}")
        if joint.child in parents:
            raise InvalidInputError(f"link {_show(joint.child)} of {where} must be the child of one joint (a URDF is "
                                    f"a tree), got two: {_show(parents[joint.child].name)} and {_show(joint.name)}")
        parents[joint.child] = joint
    rooted = set()  # links known to descend from a root
    for start in parents:
        trail, link = {}, start  # link -> its place on the way up from start
        while link in parents and link not in rooted:
            if link in trail:
                cycle = list(trail)[trail[link]:][::-1]  # parent first
                shown = " -> ".join(map(_show, cycle[:_LISTED])) + (" -> ..." if len(cycle) > _LISTED else "")
                raise InvalidInputError(f"the joints of {where} must form a tree, got a cycle of {len(cycle)} "
                                        f"links, each the parent of the next: {shown} -> {_show(cycle[0])}")
            trail[link] = len(trail)
            link = parents[link].parent
        rooted.update(trail)
    return parents


def _finite(values, what: str, joint, where: str, bound: float | None = None, unit: str = "") -> np.ndarray:
    """``values`` as finite floats of magnitude at most ``bound``, or an error naming ``joint`` of file ``where``."""
    array = np.asarray(values, dtype=np.float64)
    bad = not np.all(np.isfinite(array)) or (bound is not None and np.any(np.abs(array) > bound))
    if bad:
        got = np.array2string(array.ravel()[:6], precision=6) + (" ..." if array.size > 6 else "")
        expected = "finite numbers" + ("" if bound is None else f" of magnitude at most {bound:g}{unit}")
        raise InvalidInputError(f"joint {_show(joint.name)} of {where}: {what} must be {expected}, got {got}")
    return array


def load_urdf(path, tip: str, base: str | None = None, name: str | None = None) -> KinematicChain:
    """The chain of a URDF robot from ``base`` to ``tip``.

    The file is checked before use, so that a hostile one is refused quickly with a short message:
    it must be a regular file (not a FIFO or device) of at most 16 MB and 100,000 tags (real ones are
    well under 1 MB and a few thousand tags);
    its joints must form a tree (a cycle is refused, naming its links); the chain must have at most
    32 moving joints (no arm has more; the learned maps grow with the joints); joint origins must be
    finite, within 100 m; limits finite, within 100 rad (revolute) or 100 m (prismatic); axes finite and
    non-zero. Names in messages are escaped and cut short, and at most 20 link names are listed.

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
        If yourdfpy is missing, the file is not a regular URDF file within the bounds above, its joints do not
        form a tree, a link is unknown, ``tip`` does not descend from ``base``, a joint on the way is
        floating or planar, a number is out of the bounds above, or there is no moving joint or more than 32.
    """
    path = Path(path)
    where = _show(str(path), 300)
    robot = _read(path, where).robot
    links = [link.name for link in robot.links]
    parent_joint = _parent_joints(robot, where)
    roots = [link for link in links if link not in parent_joint]
    base = roots[0] if base is None and roots else base
    known = set(links)
    for label, link in (("tip", tip), ("base", base)):
        if not isinstance(link, str) or link not in known:
            raise InvalidInputError(f"{label} must be a link of {where} ({len(links)} links: {_some(links, link)}), "
                                    f"got {_show(link)}")
    joints, link = [], tip
    while link != base:  # ends: the links form a tree
        if link not in parent_joint:
            raise InvalidInputError(f"tip must be a link below base: {_show(tip)} does not descend from {_show(base)}")
        joints.append(parent_joint[link])
        link = parent_joint[link].parent
    joints.reverse()
    moving = sum(joint.type != "fixed" for joint in joints)
    if moving > _MAX_JOINTS:
        raise InvalidInputError(f"a chain must have at most {_MAX_JOINTS} moving joints, got {moving} between "
                                f"{_show(base)} and {_show(tip)} in {where}")

    axes, offsets, rotations, lower, upper, types, names = [], [], [], [], [], [], []
    pending = np.eye(4)  # fixed transforms since the last moving joint
    for joint in joints:
        if joint.type not in _TYPES:
            raise InvalidInputError(f"joint {_show(joint.name)} is {_show(joint.type)}: a chain holds revolute, "
                                    f"continuous, prismatic and fixed joints only")
        own = np.eye(4) if joint.origin is None else np.asarray(joint.origin, dtype=np.float64)
        _finite(own[:3, 3], "<origin> xyz", joint, where, _MAX_LENGTH, " m")
        _finite(own[:3, :3], "<origin> rpy", joint, where)  # any finite rpy is a rotation
        origin = pending @ own
        if _TYPES[joint.type] is None:
            pending = origin
            continue
        pending = np.eye(4)
        axis = np.array([1.0, 0.0, 0.0]) if joint.axis is None else _finite(joint.axis, "<axis> xyz", joint, where)
        if axis.shape != (3,) or not np.any(axis):
            raise InvalidInputError(f"joint {_show(joint.name)} of {where}: <axis> xyz must be 3 numbers, "
                                    f"not all zero, got {np.array2string(axis.ravel()[:6])}")
        axis = axis / np.abs(axis).max()  # scaled first: the norm of (1e200, 1e200, 0) would overflow
        limit = joint.limit
        lo = None if limit is None or limit.lower is None else float(limit.lower)
        hi = None if limit is None or limit.upper is None else float(limit.upper)
        bound, unit = (_MAX_LENGTH, " m") if joint.type == "prismatic" else (_MAX_ANGLE, " rad")
        _finite([v for v in (lo, hi) if v is not None], "<limit> lower and upper", joint, where, bound, unit)
        if joint.type == "continuous" and not (lo is not None and hi is not None and lo < hi):
            lo, hi = -np.pi, np.pi  # one turn
        if lo is None or hi is None or not lo < hi:
            raise InvalidInputError(f"joint {_show(joint.name)} ({joint.type}) needs a <limit> with lower < upper, "
                                    f"got lower={lo}, upper={hi}")
        axes.append(axis / np.linalg.norm(axis))
        offsets.append(origin[:3, 3])
        rotations.append(origin[:3, :3])
        lower.append(lo)
        upper.append(hi)
        types.append(_TYPES[joint.type])
        names.append(joint.name)
    if not axes:
        raise InvalidInputError(f"no moving joint between {_show(base)} and {_show(tip)} in {where}")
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
    path = check_output_file(path, "path")  # a regular file or a new name: never a symbolic link, a device, a FIFO
    with atomic_write(path, "w") as handle:
        handle.write("\n".join(lines) + "\n")
    return path
