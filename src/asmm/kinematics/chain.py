"""Serial chains of revolute (and prismatic) joints (paper section 3).

A chain maps a state ``q`` (joint angles, the *state space*) to the position of
its end point (the *sensory space*): the forward map ``M`` of the paper.  Joint
``i`` sits at ``offset_i`` in the frame of joint ``i - 1``, its frame turned by
``origin_rotation_i`` (the ``rpy`` of a URDF joint origin; identity by default),
and turns about its unit ``axis_i`` (or slides along it, for a prismatic joint)::

    T_world_joint[i] = T_world_joint[i-1] @ Trans(offset_i) @ Rot(origin_rotation_i) @ Rot(axis_i, q_i)
    end_point        = T_world_joint[-1] @ tool_offset

(``Trans(axis_i * q_i)`` in place of ``Rot(axis_i, q_i)`` for a prismatic joint.)

Every function is batched: ``q`` may be one configuration of shape
``(n_dof,)`` or many of shape ``(n, n_dof)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..validation import as_float_array
from ..errors import InvalidInputError
from .base import ChainBase

__all__ = ["KinematicChain", "rotation_matrices", "cross", "JOINT_TYPES"]

#: The kinds of joint a chain may have.
JOINT_TYPES = ("revolute", "prismatic")


#: Up to this many angles, :func:`rotation_matrices` works on whole matrices (fewer numpy calls), beyond entry by entry.
_FEW_ANGLES = 64
#: Entry ``3 i + j`` of a flattened 3x3 matrix -> the entry holding ``t x_min(i,j) x_max(i,j)`` of the outer product.
_SYMMETRIC = np.array([0, 1, 2, 1, 4, 5, 2, 5, 8])
_EYE9 = np.eye(3).ravel()
#: ``axes @ _SKEW9`` is the flattened cross-product matrix ``[u]_x`` of each axis ``u``.
_SKEW9 = np.array([[0, 0, 0, 0, 0, -1, 0, 1, 0], [0, 0, 1, 0, 0, 0, -1, 0, 0], [0, -1, 0, 1, 0, 0, 0, 0, 0]], dtype=np.float64)


def rotation_matrices(axes: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """Rotation matrices about unit ``axes`` by ``angles`` (Rodrigues' formula).

    Parameters
    ----------
    axes : ndarray of shape (..., 3)
        Unit rotation axes (assumed normalised).
    angles : ndarray of shape (...)
        Angles [rad].

    Returns
    -------
    ndarray of shape (..., 3, 3)
    """
    angles = np.asarray(angles, dtype=np.float64)
    if angles.size <= _FEW_ANGLES:  # a few matrices: whole-matrix operations, the same arithmetic entry by entry
        c, s = np.cos(angles)[..., None], np.sin(angles)[..., None]
        tx = (1.0 - c) * axes
        outer = (tx[..., :, None] * axes[..., None, :]).reshape(tx.shape[:-1] + (9,))[..., _SYMMETRIC]
        r = outer + c * _EYE9 + s * (axes @ _SKEW9)
        return r.reshape(r.shape[:-1] + (3, 3))
    x, y, z = axes[..., 0], axes[..., 1], axes[..., 2]
    c, s = np.cos(angles), np.sin(angles)
    t = 1.0 - c
    r = np.empty(np.broadcast(x, angles).shape + (3, 3))
    r[..., 0, 0] = t * x * x + c
    r[..., 0, 1] = t * x * y - s * z
    r[..., 0, 2] = t * x * z + s * y
    r[..., 1, 0] = t * x * y + s * z
    r[..., 1, 1] = t * y * y + c
    r[..., 1, 2] = t * y * z - s * x
    r[..., 2, 0] = t * x * z - s * y
    r[..., 2, 1] = t * y * z + s * x
    r[..., 2, 2] = t * z * z + c
    return r


#: Up to this many configurations, frames are computed by :meth:`KinematicChain._compute_few_frames` (fewer,
#: larger array operations: the cost of one is mostly numpy's per-call overhead); more go joint by joint.
_FEW = 8


def _local_parts(axes, offsets, origin_rotations, prismatic) -> tuple:
    """What the local transforms of a chain's joints are made of, for :meth:`KinematicChain._compute_few_frames`.

    Returns ``fixed`` (n_dof, 4, 4), ``Trans(offset_i) @ Rot(origin_rotation_i)``, and ``slide`` (n_dof, 3),
    each prismatic axis (zero for a revolute joint).
    """
    n = axes.shape[0]
    fixed = np.zeros((n, 4, 4))
    fixed[:, :3, :3] = origin_rotations
    fixed[:, :3, 3] = offsets
    fixed[:, 3, 3] = 1.0
    slide = np.where(prismatic[:, None], axes, 0.0)
    for part in (fixed, slide):
        part.flags.writeable = False
    return fixed, slide


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.cross`` of 3-vectors along the last axis (broadcast), in a few array operations.

    The same arithmetic as ``np.cross`` (so the same bits), without its
    axis handling, which costs more than the product for a few vectors.

    Parameters
    ----------
    a, b : ndarray of shape (..., 3)

    Returns
    -------
    ndarray of shape (..., 3)
    """
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


@dataclass(frozen=True, eq=False)
class KinematicChain(ChainBase):
    """A serial chain of revolute (or prismatic) joints with joint limits.

    Parameters
    ----------
    axes : array_like of shape (n_dof, 3)
        Rotation axis of each joint in its parent frame (normalised here).
    offsets : array_like of shape (n_dof, 3)
        Position of each joint in the frame of the previous joint [m]; the
        first is relative to the base.
    lower, upper : array_like of shape (n_dof,)
        Joint limits [rad], ``lower < upper``.
    tool_offset : array_like of shape (3,)
        The end point in the frame of the last joint [m].
    base : array_like of shape (4, 4), optional
        ``T_world_base``, the homogeneous transform of the base; identity by default.
    joint_names : sequence of str, optional
        One name per joint.
    name : str
        A name for the chain.
    origin_rotations : array_like of shape (n_dof, 3, 3), optional
        Rotation of each joint's frame relative to the previous one, applied after the offset and
        before the joint's own motion (rotation matrices; identity by default).
    joint_types : sequence of str, optional
        ``"revolute"`` (angles in rad, the default) or ``"prismatic"`` (displacements in m) per joint.
    source : dict, optional
        Where the chain was read from: ``{"urdf": path, "tip": link, "base": link or None}`` for
        :func:`~asmm.kinematics.urdf.load_urdf`; learned maps record it.

    Raises
    ------
    InvalidInputError
        If shapes disagree, an axis is zero, a limit is not finite or ``lower >= upper``.

    Examples
    --------
    >>> chain = KinematicChain(axes=[[0, 0, 1], [0, 0, 1]],
    ...                        offsets=[[0, 0, 0], [1, 0, 0]],
    ...                        lower=[-3, -3], upper=[3, 3], tool_offset=[1, 0, 0])
    >>> chain.forward([0.0, 0.0]).round(6).tolist()
    [2.0, 0.0, 0.0]
    """

    axes: np.ndarray
    offsets: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    tool_offset: np.ndarray = field(default_factory=lambda: np.zeros(3))
    base: np.ndarray = field(default_factory=lambda: np.eye(4))
    joint_names: tuple = ()
    name: str = "chain"
    origin_rotations: np.ndarray | None = None
    joint_types: tuple = ()
    source: dict | None = field(default=None, compare=False)

    def __post_init__(self):
        axes = as_float_array(self.axes, "axes", ndim=2)
        n = axes.shape[0]
        if n < 1 or axes.shape[1] != 3:
            raise InvalidInputError(f"axes must have shape (n_dof, 3) with n_dof >= 1, got {axes.shape}")
        norms = np.linalg.norm(axes, axis=1)
        if np.any(norms < 1e-12):
            raise InvalidInputError(f"axes must be non-zero vectors, got a zero axis at joint {int(np.argmin(norms))}")
        offsets = as_float_array(self.offsets, "offsets", shape=(n, 3))
        lower = as_float_array(self.lower, "lower", shape=(n,))
        upper = as_float_array(self.upper, "upper", shape=(n,))
        if np.any(lower >= upper):
            bad = int(np.argmax(lower >= upper))
            raise InvalidInputError(
                f"lower must be < upper for every joint, got lower={lower[bad]} >= upper={upper[bad]} at joint {bad}"
            )
        tool = as_float_array(self.tool_offset, "tool_offset", shape=(3,))
        base = as_float_array(self.base, "base", shape=(4, 4))
        names = tuple(self.joint_names) if self.joint_names else tuple(f"joint{i}" for i in range(n))
        if len(names) != n:
            raise InvalidInputError(f"joint_names must have {n} entries, got {len(names)}")
        if self.origin_rotations is None:
            origins = np.broadcast_to(np.eye(3), (n, 3, 3))
        else:
            origins = as_float_array(self.origin_rotations, "origin_rotations", shape=(n, 3, 3))
            error = np.abs(np.einsum("nij,nkj->nik", origins, origins) - np.eye(3)).max(axis=(1, 2))
            if np.any(error > 1e-6) or np.any(np.linalg.det(origins) < 0):
                bad = int(np.argmax((error > 1e-6) | (np.linalg.det(origins) < 0)))
                raise InvalidInputError(f"origin_rotations must be rotation matrices, got a matrix that is not at joint {bad}")
        types = tuple(self.joint_types) if self.joint_types else ("revolute",) * n
        if len(types) != n or any(t not in JOINT_TYPES for t in types):
            raise InvalidInputError(f"joint_types must be {n} of {JOINT_TYPES}, got {list(types)}")
        for attr, value in (
            ("axes", axes / norms[:, None]),
            ("offsets", offsets),
            ("lower", lower),
            ("upper", upper),
            ("tool_offset", tool),
            ("base", base),
            ("joint_names", names),
            ("origin_rotations", np.array(origins)),
            ("joint_types", types),
        ):
            value = value if isinstance(value, tuple) else value.copy()
            if isinstance(value, np.ndarray):
                value.flags.writeable = False
            object.__setattr__(self, attr, value)
        # per joint, whether its origin rotation is not the identity (skipped in batch_frames when it is)
        object.__setattr__(self, "_turned", tuple(bool(np.abs(r - np.eye(3)).max() > 0.0) for r in self.origin_rotations))
        object.__setattr__(self, "_prismatic", np.array([t == "prismatic" for t in types]))
        object.__setattr__(self, "_local_parts", _local_parts(self.axes, self.offsets, self.origin_rotations, self._prismatic))

    def __repr__(self) -> str:
        kinds = "" if set(self.joint_types) == {"revolute"} else f", joint_types={self.joint_types!r}"
        return f"KinematicChain(name={self.name!r}, n_dof={self.n_dof}, joint_names={self.joint_names!r}{kinds})"

    @property
    def n_dof(self) -> int:
        """Number of joints (degrees of freedom)."""
        return self.axes.shape[0]

    @property
    def has_jacobian(self) -> bool:
        """True: the analytic Jacobian is known (GSMM can drive this chain)."""
        return True

    def batch_frames(self, q: np.ndarray) -> np.ndarray:
        """Joint frames for checked angles ``q``: :meth:`frames` without its checks, for callers whose arrays are in shape.

        Parameters
        ----------
        q : ndarray of shape (n, n_dof)
            Finite joint angles [rad], float64 (not checked).

        Returns
        -------
        ndarray of shape (n, n_dof, 4, 4)

        Notes
        -----
        A controller asks for the frames of one configuration several times in a control step
        (its direction models, its distance): the frames of the last single configuration are
        kept, and a copy returned when the same angles come again.
        """
        n = q.shape[0]
        if n == 1:
            key = q.tobytes()
            last = self.__dict__.get("_last_frames")  # (key, frames), replaced whole: safe across threads
            if last is not None and last[0] == key:
                return last[1].copy()
            frames = self._compute_frames(q)
            self.__dict__["_last_frames"] = (key, frames.copy())
            return frames
        return self._compute_frames(q)

    def _compute_frames(self, q: np.ndarray) -> np.ndarray:
        n = q.shape[0]
        if n <= _FEW:
            return self._compute_few_frames(q)
        rot = rotation_matrices(self.axes[None, :, :], q)  # (n, n_dof, 3, 3)
        frames = np.empty((n, self.n_dof, 4, 4))
        R = np.broadcast_to(self.base[:3, :3], (n, 3, 3))
        p = np.broadcast_to(self.base[:3, 3], (n, 3))
        for i in range(self.n_dof):
            p = p + R @ self.offsets[i]
            if self._turned[i]:
                R = R @ self.origin_rotations[i]
            if self._prismatic[i]:
                p = p + (R @ self.axes[i]) * q[:, i, None]
            else:
                R = R @ rot[:, i]
            frames[:, i, :3, :3] = R
            frames[:, i, :3, 3] = p
        frames[:, :, 3, :3] = 0.0
        frames[:, :, 3, 3] = 1.0
        return frames

    def _compute_few_frames(self, q: np.ndarray) -> np.ndarray:
        """:meth:`_compute_frames` for a few rows: every joint's local transform at once, then one 4x4 product a joint."""
        fixed, slide = self._local_parts
        n = q.shape[0]
        motion = np.zeros((n, self.n_dof, 4, 4))
        turn = np.where(self._prismatic, 0.0, q) if self._prismatic.any() else q
        motion[..., :3, :3] = rotation_matrices(self.axes, turn)  # the identity for a slide
        motion[..., :3, 3] = slide * q[..., None]
        motion[..., 3, 3] = 1.0
        local = fixed @ motion  # (n, n_dof, 4, 4)
        frames = np.empty((n, self.n_dof, 4, 4))
        T = self.base[None]  # (1, 4, 4): the first product broadcasts it
        for i in range(self.n_dof):
            T = frames[:, i] = T @ local[:, i]
        return frames

    def geometry_digest(self) -> str:
        """A SHA-256 digest of what the chain's motion depends on: axes, offsets, origin rotations, limits,
        joint types, tool offset and base (rounded to 1e-12), as hexadecimal text.

        A map learned on a robot records it, so that a changed robot is refused (:meth:`ASMMMap.mismatch`).
        """
        import hashlib
        import json

        rotations = np.zeros((self.n_dof, 3, 3)) if self.origin_rotations is None else self.origin_rotations
        parts = [np.asarray(a, dtype=float).round(12).tolist() for a in
                 (self.axes, self.offsets, rotations, self.lower, self.upper, self.tool_offset, self.base)]
        parts.append(list(self.joint_types))
        return hashlib.sha256(json.dumps(parts).encode()).hexdigest()

    def frames(self, q) -> np.ndarray:
        """Homogeneous transforms ``T_world_joint`` of every joint, after its rotation.

        Parameters
        ----------
        q : array_like of shape (n_dof,) or (n, n_dof)
            Joint angles [rad].

        Returns
        -------
        ndarray of shape (n_dof, 4, 4) or (n, n_dof, 4, 4)
            Positions in metres.
        """
        qa, single = self._q(q)
        frames = self.batch_frames(qa)
        return frames[0] if single else frames

    def end_points(self, frames: np.ndarray) -> np.ndarray:
        """End points [m], shape (n, 3), of joint frames of shape (n, n_dof, 4, 4) (of :meth:`batch_frames`)."""
        last = frames[:, -1]
        return last[:, :3, 3] + last[:, :3, :3] @ self.tool_offset

    def forward(self, q) -> np.ndarray:
        """End point ``M(q)`` of the chain.

        Parameters
        ----------
        q : array_like of shape (n_dof,) or (n, n_dof)
            Joint angles [rad].

        Returns
        -------
        ndarray of shape (3,) or (n, 3)
            End-point positions in the world frame [m].
        """
        qa, single = self._q(q)
        ends = self.end_points(self.batch_frames(qa))
        return ends[0] if single else ends

    def joint_positions(self, q) -> np.ndarray:
        """Positions of every joint followed by the end point.

        Returns
        -------
        ndarray of shape (n_dof + 1, 3) or (n, n_dof + 1, 3)  [m]
        """
        qa, single = self._q(q)
        frames = self.batch_frames(qa)
        pts = np.concatenate([frames[:, :, :3, 3], self.end_points(frames)[:, None]], axis=1)
        return pts[0] if single else pts

    def jacobian(self, q) -> np.ndarray:
        """Analytic Jacobian ``dM/dq`` of the end point.

        Column ``i`` is ``axis_world_i x (end_point - joint_position_i)`` (``axis_world_i`` for a prismatic joint).

        Parameters
        ----------
        q : array_like of shape (n_dof,) or (n, n_dof)
            Joint angles [rad].

        Returns
        -------
        ndarray of shape (3, n_dof) or (n, 3, n_dof)
            [m/rad].
        """
        _, jac = self.forward_and_jacobian(q)
        return jac

    def forward_and_jacobian(self, q) -> tuple[np.ndarray, np.ndarray]:
        """End point and Jacobian from one pass over the joint frames.

        Parameters
        ----------
        q : array_like of shape (n_dof,) or (n, n_dof)
            Joint angles [rad].

        Returns
        -------
        end_point : ndarray of shape (3,) or (n, 3)
            [m].
        jacobian : ndarray of shape (3, n_dof) or (n, 3, n_dof)
            [m/rad], as :meth:`jacobian`.
        """
        qa, single = self._q(q)
        frames = self.batch_frames(qa)
        end = self.end_points(frames)
        axes_world = np.einsum("nijk,ik->nij", frames[:, :, :3, :3], self.axes)  # (n, n_dof, 3)
        lever = end[:, None, :] - frames[:, :, :3, 3]
        jac = cross(axes_world, lever)
        if self._prismatic.any():  # a slide moves the end point along its axis
            jac[:, self._prismatic] = axes_world[:, self._prismatic]
        jac = jac.transpose(0, 2, 1)
        return (end[0], jac[0]) if single else (end, jac)
