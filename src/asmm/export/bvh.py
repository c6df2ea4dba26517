"""BVH (Biovision Hierarchy) export of a :class:`~asmm.motion.Motion`.

Skeleton
    One BVH joint per :class:`~asmm.character.body.Bone` of the character,
    with the same names and parents.  The root ``hips`` has six channels
    ``Xposition Yposition Zposition Zrotation Xrotation Yrotation``, every
    other joint three, ``Zrotation Xrotation Yrotation``.  A bone with an
    ``end`` (finger tips, the neck whose end is the top of the head) gets an
    ``End Site``.

Rest pose
    The BVH rest pose is the character's rest pose (all joint angles zero)
    with every joint frame aligned with the world axes.  ``OFFSET`` of a
    joint is the rest position of the bone minus that of its parent; the
    root ``OFFSET`` is the rest position of the hips, and the root position
    channels give the absolute hips position (they replace the root offset,
    as Blender and most readers take them).  An ``End Site`` offset is the
    limb tip in the rest pose relative to its bone, ``R0 @ end``.

Rotations
    With ``R(t)`` the world rotation of a bone and ``R0`` its rest world
    rotation, the world *delta* rotation is ``Q(t) = R(t) @ R0.T`` and the
    BVH channel rotation is the local ``L(t) = Q_parent(t).T @ Q(t)`` (the
    root: ``Q(t)`` itself).  The BVH forward kinematics
    ``p_child = p_parent + Q_parent @ OFFSET`` then gives back the bone
    positions of :meth:`~asmm.character.body.Character.bone_frames`.
    The three angles [deg] of ``Zrotation Xrotation Yrotation`` are the
    intrinsic Euler angles ``(z, x, y)`` with ``L = Rz(z) @ Rx(x) @ Ry(y)``
    (``scipy.spatial.transform.Rotation.as_euler("ZXY")``).  Of the two angle
    triples of a rotation, each frame takes the one nearer to the previous
    frame, shifted by whole turns, so that the channels have no 180 or 360
    degree jumps (as at ``x = +-90`` degrees, e.g. an arm pointing forward).

Axes and units
    asmm's world frame is x to the character's right, y forward, z up, in
    metres.  The file is Y-up with the character facing +Z, the convention
    of most BVH tools (Blender's importer, with its default forward -Z and
    up Y, turns it into a Z-up character facing -Y, i.e. facing its front
    view).  The fixed proper rotation ::

        C = [[-1, 0, 0],      BVH X = -x  (the character's left)
             [ 0, 0, 1],      BVH Y =  z  (up)
             [ 0, 1, 0]]      BVH Z =  y  (forward)

    maps asmm vectors to BVH: positions become ``scale * C @ p`` (the default
    ``scale=100`` writes centimetres, the usual BVH unit) and rotations
    ``C @ L @ C.T``.

Time
    ``Frames`` is the number of samples T and ``Frame Time`` the sampling
    period :attr:`~asmm.motion.Motion.dt` [s] (1 s for a single sample);
    BVH needs evenly spaced samples.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from ..fileio import atomic_write
from ..validation import check_positive
from ..errors import InvalidInputError
from ..motion.motion import Motion

__all__ = ["write_bvh", "BVH_FROM_WORLD", "ROOT_CHANNELS", "JOINT_CHANNELS"]

#: The rotation C taking asmm world vectors (x right, y forward, z up) to BVH (Y up, facing +Z).
BVH_FROM_WORLD = np.array([[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]])
BVH_FROM_WORLD.flags.writeable = False

#: Channels of the root joint, in file order.
ROOT_CHANNELS = ("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation")
#: Channels of every other joint, in file order.
JOINT_CHANNELS = ("Zrotation", "Xrotation", "Yrotation")

#: Printf format of every number in the file (1e-6 cm and 1e-6 deg resolution).
_NUMBER = "%.6f"
#: Allowed deviation of a sampling step from the period, relative to the period.
_STEP_TOLERANCE = 1e-3


def write_bvh(motion, path, *, scale: float = 100.0) -> Path:
    """Write ``motion`` as a BVH file.

    See the module documentation for the skeleton, axes and angle
    conventions.

    Parameters
    ----------
    motion : Motion
        T samples of the joint angles of every chain of the character, evenly
        spaced in time.
    path : path-like
        The file to write, in an existing directory; replaced if it exists.
        The file is written to a temporary file first, so a failed write
        leaves no partial file and an existing file as it was.
    scale : float
        File length units per metre (positive; 100 writes centimetres).

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    InvalidInputError
        If ``motion`` is not a Motion, its samples are not evenly spaced,
        ``scale`` is not a positive finite number, ``path`` is not a path or
        its directory does not exist.

    Examples
    --------
    >>> import tempfile, numpy as np
    >>> from asmm.character.body import Character
    >>> from asmm.motion import Motion
    >>> c = Character()
    >>> motion = Motion(c, np.arange(3) * 0.04, {n: np.zeros((3, ch.n_dof)) for n, ch in c.chains.items()})
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     text = write_bvh(motion, Path(folder) / "rest.bvh").read_text()
    >>> text.splitlines()[:5]
    ['HIERARCHY', 'ROOT hips', '{', '  OFFSET 0.000000 92.750000 0.000000', '  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation']
    >>> text.splitlines()[-5:-3]
    ['Frames: 3', 'Frame Time: 0.04']
    """
    if not isinstance(motion, Motion):
        raise InvalidInputError(f"motion must be a Motion, got {type(motion).__name__}")
    scale = check_positive(scale, "scale")
    if not isinstance(path, (str, os.PathLike)):
        raise InvalidInputError(f"path must be a file path, got {path!r}")
    path = Path(path)
    frame_time = _frame_time(motion)

    character = motion.character
    rest = character.rest_bone_frames()
    frames = motion.bone_frames()
    lines = ["HIERARCHY"]
    bones = _hierarchy(lines, character.bones, rest, scale)  # in file order
    c = BVH_FROM_WORLD

    # World delta rotations Q = R R0^T, then local ones L = Q_parent^T Q, in BVH axes: (n_bones, T, 3, 3).
    delta = {b.name: frames[b.name][:, :3, :3] @ rest[b.name][:3, :3].T for b in bones}
    local = np.stack([
        delta[b.name] if b.parent is None else np.swapaxes(delta[b.parent], 1, 2) @ delta[b.name]
        for b in bones
    ])
    local = c @ local @ c.T
    n_bones, n_frames = local.shape[:2]
    with warnings.catch_warnings():
        # At gimbal lock scipy still returns angles of the right rotation (third angle zero).
        warnings.filterwarnings("ignore", message="Gimbal lock detected")
        angles = Rotation.from_matrix(local.reshape(-1, 3, 3)).as_euler("ZXY", degrees=True)
    angles = _continuous(angles.reshape(n_bones, n_frames, 3))

    root_position = scale * frames[bones[0].name][:, :3, 3] @ c.T
    data = np.concatenate([root_position, np.moveaxis(angles, 0, 1).reshape(n_frames, 3 * n_bones)], axis=1)

    data = np.round(data, 6) + 0.0  # no "-0.000000"
    lines += ["MOTION", f"Frames: {n_frames}", f"Frame Time: {frame_time:.9g}"]
    with atomic_write(path, "w") as handle:
        handle.write("\n".join(lines) + "\n")
        np.savetxt(handle, data, fmt=_NUMBER, delimiter=" ", newline="\n")
    return path


def _frame_time(motion: Motion) -> float:
    """``motion.dt`` [s], checked to be the step between every two samples (1 s for a single sample)."""
    if motion.n_frames < 2:
        return 1.0
    steps = np.diff(motion.times)
    period = motion.dt
    if np.max(np.abs(steps - period)) > _STEP_TOLERANCE * period:
        raise InvalidInputError(
            f"motion.times must be evenly spaced for BVH, got steps from {steps.min():.6g} s to {steps.max():.6g} s"
        )
    return period


def _wrap(degrees: np.ndarray) -> np.ndarray:
    """Angles [deg] wrapped to [-180, 180)."""
    return (degrees + 180.0) % 360.0 - 180.0


def _continuous(angles: np.ndarray) -> np.ndarray:
    """Euler angle sequences without jumps between frames.

    Parameters
    ----------
    angles : ndarray of shape (n_bones, T, 3)
        Intrinsic (z, x, y) angles [deg] of each bone at each frame, as scipy
        gives them (middle angle in [-90, 90]).

    Returns
    -------
    ndarray of shape (n_bones, T, 3)
        The same rotations: at each frame, of the two angle triples of a
        rotation, ``(z, x, y)`` and ``(z + 180, 180 - x, y + 180)``, the one
        nearer to the previous frame, shifted by whole turns to lie within
        180 degrees of it.
    """
    other = angles + np.array([180.0, 0.0, 180.0])
    other[..., 1] = 180.0 - angles[..., 1]
    out = np.empty_like(angles)
    out[:, 0] = angles[:, 0]
    for t in range(1, angles.shape[1]):
        near = _wrap(angles[:, t] - out[:, t - 1])
        far = _wrap(other[:, t] - out[:, t - 1])
        pick = np.abs(far).sum(axis=1) < np.abs(near).sum(axis=1)
        out[:, t] = out[:, t - 1] + np.where(pick[:, None], far, near)
    return out


def _vector(v: np.ndarray, scale: float) -> str:
    return " ".join(_NUMBER % x for x in np.round(scale * (BVH_FROM_WORLD @ v), 6) + 0.0)


def _hierarchy(lines: list, bones, rest: dict, scale: float) -> list:
    """Append the HIERARCHY lines of ``bones`` (root first) to ``lines``; return the bones in file order."""
    children = {b.name: [] for b in bones}
    for b in bones:
        if b.parent is not None:
            children[b.parent].append(b)
    order = []

    def joint(bone, depth):
        order.append(bone)
        pad = "  " * depth
        if bone.parent is None:
            head, offset, channels = "ROOT", rest[bone.name][:3, 3], ROOT_CHANNELS
        else:
            head, channels = "JOINT", JOINT_CHANNELS
            offset = rest[bone.name][:3, 3] - rest[bone.parent][:3, 3]
        lines.extend([
            f"{pad}{head} {bone.name}",
            f"{pad}{{",
            f"{pad}  OFFSET {_vector(offset, scale)}",
            f"{pad}  CHANNELS {len(channels)} {' '.join(channels)}",
        ])
        for child in children[bone.name]:
            joint(child, depth + 1)
        if bone.end is not None:  # every leaf bone of the character has a tip: its End Site
            tip = rest[bone.name][:3, :3] @ bone.end
            lines.extend([f"{pad}  End Site", f"{pad}  {{", f"{pad}    OFFSET {_vector(tip, scale)}", f"{pad}  }}"])
        lines.append(f"{pad}}}")

    joint(bones[0], 0)
    return order
