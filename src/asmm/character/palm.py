"""The palm task of an arm: the gradient of the palm normal's error over the swivel and the distal joints.

A 7-DOF arm places the wrist centre with its shoulder and elbow; its palm
turns with what does not move the wrist: the three distal joints (forearm,
wrist flexion, wrist deviation) and the *swivel* of the whole arm about the
shoulder-wrist line.  :class:`PalmNormalGradient` is the direction model of
that sub-loop (the palm sub-loop of :class:`~asmm.character.arm_controller.ArmController`):
the gradient of ``E_palm = |n(q) - n_c|^2``, a look-ahead over a grid of
postures where the gradient leads into a stop, and the natural posture of the
arm (:class:`~asmm.character.swivel.SwivelPosture`) in the palm's null space.
"""

from __future__ import annotations

import numpy as np

from ..control.direction import DirectionModel
from ..errors import InvalidInputError
from ..kinematics.chain import cross, rotation_matrices
from ..validation import as_float_array, check_positive
from .arm import DISTAL_JOINTS, WRIST_FRAME, check_arm, swivel_shoulders

__all__ = ["PalmNormalGradient"]

#: Distal joints nearer than this to a stop [rad] do not take part in the palm's null space.
_STOP_MARGIN = 0.05
#: Step of the swivel turns the palm's look-ahead tries [rad], up to half a turn each way.
_LOOK_SWIVEL_STEP = np.radians(10.0)
#: Points of the look-ahead's grid over (forearm, wrist flexion, wrist deviation), each range inset by _STOP_MARGIN.
_LOOK_GRID = (17, 11, 3)
#: Cost of a distal posture in the look-ahead, in palm chord per radian from the neutral (all zero) wrist.
_LOOK_COMFORT = 0.02
#: Weight of the look-ahead's cost ``1 - cos`` of the turn from the natural elbow position, in palm chord.
_LOOK_POSTURE = 0.5
#: Palm chord above the look-ahead's best over which the palm heads for that posture (faded in between).
_LOOK_GAP = (0.1, 0.25)


class PalmNormalGradient(DirectionModel):
    """The gradient of ``E_palm = |n(q) - n_c|^2`` for the palm normal of a 7-DOF arm.

    The moved coordinates are the *swivel* of the arm about the shoulder-wrist
    line (a virtual, unbounded coordinate, see
    :func:`~asmm.character.arm.swivel_shoulder`) and the three distal
    joints (forearm, wrist flexion, wrist deviation): none of them moves the
    wrist centre.  The derivatives are ``dn/dq_j = axis_j x n`` with the
    world axis of each distal joint, and ``u x n`` for the swivel about the
    unit shoulder-wrist direction ``u``.

    Parameters
    ----------
    arm : KinematicChain
        A 7-joint arm of :func:`~asmm.character.arm.human_arm`.
    palm_normal : array_like of shape (3,)
        The palm normal in the frame of the last wrist joint (normalised here).
    posture : SwivelPosture, optional
        A second task: the swivel turns towards the natural elbow position
        (:mod:`asmm.character.swivel`) in the null space of the palm's (where that
        leaves the palm normal unchanged to first order), faded in over the last
        ``posture_tolerance`` of the palm error; and it takes the swivel from the
        palm while a limb is within half its clearance of the body.
    elbow_direction : array_like of shape (3,), optional
        The target of ``posture`` (its side's preferred elbow direction by default).
    swivel : bool
        Whether the palm may turn the swivel; False leaves it to ``posture`` (the palm then turns with
        the distal joints alone), as while the wrist is carried to a far target (the controller's choice).
    wrist_flexion : float, optional
        Largest wrist flexion and extension the palm may use [rad] (within the arm's range; all of
        it by default): a comfortable range, traded against the palm's accuracy.

    Attributes
    ----------
    n_inputs : int
        7, the arm's joint angles.
    n_dof : int
        4: ``[swivel, forearm, wrist flexion, wrist deviation]``.
    """

    name = "palm-normal gradient"
    target_dim = 3
    n_inputs = 7
    n_dof = 4

    def __init__(self, arm, palm_normal, posture=None, elbow_direction=None, swivel: bool = True,
                 wrist_flexion: float | None = None):
        check_arm(arm)
        if not isinstance(swivel, (bool, np.bool_)):
            raise InvalidInputError(f"swivel must be True or False, got {swivel!r}")
        self.swivel = bool(swivel)
        if posture is not None and not (isinstance(posture, DirectionModel) and posture.n_dof == self.n_dof
                                        and all(hasattr(posture, a) for a in ("clearance", "goal", "clearance_margin"))):
            raise InvalidInputError(f"posture must be a SwivelPosture of the arm, got {posture!r}")
        self.posture = posture
        #: Palm error (chord of the unit sphere, about radians) under which the posture task joins in.
        self.posture_tolerance = np.radians(45.0)

        if posture is not None:
            goal = posture.goal if elbow_direction is None else elbow_direction
            self.elbow_direction = as_float_array(goal, "elbow_direction", shape=(3,))
            self.name = "palm-normal gradient with posture"
        normal = as_float_array(palm_normal, "palm_normal", shape=(3,))
        if np.linalg.norm(normal) < 1e-9:
            raise InvalidInputError(f"palm_normal must be a non-zero vector, got {normal.tolist()}")
        self.arm = arm
        self.palm_local = normal / np.linalg.norm(normal)
        self.lower = np.r_[-np.inf, arm.lower[DISTAL_JOINTS]]
        self.upper = np.r_[np.inf, arm.upper[DISTAL_JOINTS]]
        if wrist_flexion is not None:
            limit = check_positive(wrist_flexion, "wrist_flexion")
            self.lower[2], self.upper[2] = max(self.lower[2], -limit), min(self.upper[2], limit)
        # the look-ahead's distal postures and their palm normals in the frame of the elbow
        grid = [np.linspace(lo + _STOP_MARGIN, hi - _STOP_MARGIN, k)
                for lo, hi, k in zip(self.lower[1:], self.upper[1:], _LOOK_GRID)]
        self._look_q = np.stack(np.meshgrid(*grid, indexing="ij"), axis=-1).reshape(-1, 3)
        rot = rotation_matrices(arm.axes[DISTAL_JOINTS][None], self._look_q)  # (m, 3, 3, 3)
        self._look_normals = rot[:, 0] @ rot[:, 1] @ rot[:, 2] @ self.palm_local  # (m, 3)
        k = int(np.ceil(np.pi / _LOOK_SWIVEL_STEP - 1e-9))
        self._look_swivels = _LOOK_SWIVEL_STEP * np.arange(-k, k + 1)

    def normal_and_jacobian(self, frames: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World palm normals (n, 3) and ``dn/d[swivel, q5, q6, q7]`` (n, 3, 4) from joint frames (n, 7, 4, 4)."""
        normal = frames[:, -1, :3, :3] @ self.palm_local
        distal = frames[:, DISTAL_JOINTS, :3, :3]  # (n, 3, 3, 3)
        axes = np.einsum("njik,jk->nji", distal, self.arm.axes[DISTAL_JOINTS])  # (n, 3, 3)
        swivel = frames[:, WRIST_FRAME, :3, 3] - self.arm.base[:3, 3]
        swivel = swivel / np.maximum(np.linalg.norm(swivel, axis=1, keepdims=True), 1e-9)
        dn = cross(np.concatenate([swivel[:, None], axes], axis=1), normal[:, None, :])  # (n, 4, 3)
        return normal, dn.transpose(0, 2, 1)

    def look_ahead(self, q, frames, target) -> tuple[np.ndarray, float]:
        """The posture nearest ``target`` among a grid of swivels and distal joints, for one arm pose.

        None of the coordinates moves the wrist, so every candidate keeps the
        wrist where it is; its palm normal is ``Rot(u, s) R_elbow R_5 R_6 R_7 n``
        with the swivel ``s`` about the shoulder-wrist direction ``u``.  The
        swivels tried are those reachable from the pose without leaving the
        shoulder's range (:func:`~asmm.character.arm.swivel_shoulders`, in
        steps of 10 deg up to half a turn each way, stopping at the first step
        out of range); the distal joints a grid within their limits.  The cost
        is the palm chord, plus :data:`_LOOK_COMFORT` per radian of the distal
        joints from neutral, plus :data:`_LOOK_POSTURE` times ``1 - cos`` of the
        turn from the natural elbow position
        (:meth:`~asmm.character.swivel.SwivelPosture.swivel_error`): none of it
        depends on the path the arm came by, so mirrored targets get mirrored
        postures.

        Parameters
        ----------
        q : ndarray of shape (7,)
            Joint angles [rad].
        frames : ndarray of shape (7, 4, 4)
            The arm's joint frames at ``q``.
        target : ndarray of shape (3,)
            Unit palm normal aimed at, world frame.

        Returns
        -------
        goal : ndarray of shape (4,)
            ``[swivel turn from q, forearm, wrist flexion, wrist deviation]`` of the best candidate [rad].
        chord : float
            Its palm error ``|n - n_c|``.
        """
        swivels = self._look_swivels if self.swivel else np.zeros(1)
        shoulders = swivel_shoulders(self.arm, q[:4], swivels)
        inside = ~np.isnan(shoulders[:, 0])
        middle = swivels.size // 2
        inside[middle] = True  # the current pose
        out = np.flatnonzero(~inside)
        first = out[out < middle].max() + 1 if (out < middle).any() else 0
        last = out[out > middle].min() if (out > middle).any() else swivels.size
        swivels = swivels[first:last]
        axis = frames[WRIST_FRAME, :3, 3] - self.arm.base[:3, 3]
        axis = axis / max(float(np.linalg.norm(axis)), 1e-9)
        elbow = rotation_matrices(axis[None], swivels) @ frames[3, :3, :3]  # (s, 3, 3)
        cosine = (elbow.transpose(0, 2, 1) @ target) @ self._look_normals.T  # n.n_c of each (swivel, grid point)
        chord = np.sqrt(np.maximum(2.0 - 2.0 * cosine, 0.0))  # (s, m)
        cost = chord + _LOOK_COMFORT * np.sqrt(np.sum(self._look_q**2, axis=1))[None, :]
        if self.posture is not None:  # away from the natural elbow position for this wrist, whatever the path
            natural = self.posture.swivel_error(q, self.elbow_direction, frames)
            cost = cost + _LOOK_POSTURE * (1.0 - np.cos(swivels - natural))[:, None]
        s, m = np.unravel_index(np.argmin(cost), chord.shape)
        return np.r_[swivels[s], self._look_q[m]], float(chord[s, m])

    def evaluate(self, q, target):
        frames = self.arm.frames(q)
        normal, jac = self.normal_and_jacobian(frames)
        err = normal - target
        direction = -np.einsum("nij,ni->nj", jac, err)
        size = np.einsum("ni,ni->n", err, err)
        # far from the target, the gradient may lead into a stop or vanish (at the opposite normal): the palm
        # heads straight (in joint space) for the look-ahead's best posture while it is much nearer the target
        chord = np.sqrt(size)
        for row in np.flatnonzero(chord > _LOOK_GAP[0]):
            goal, best = self.look_ahead(q[row], frames[row], target[row])
            x = np.clip((chord[row] - best - _LOOK_GAP[0]) / (_LOOK_GAP[1] - _LOOK_GAP[0]), 0.0, 1.0)
            if x > 0.0:
                way = goal - np.r_[0.0, q[row, DISTAL_JOINTS]]
                way *= chord[row] / max(float(np.linalg.norm(way)), 1e-12)
                w = x * x * (3.0 - 2.0 * x)
                direction[row] = (1.0 - w) * direction[row] + w * way
        crowded = np.full(q.shape[0], not self.swivel)  # rows whose swivel is the posture's, not the palm's
        if self.posture is None and not self.swivel:
            direction[:, 0] = 0.0
        if self.posture is not None:
            if self.swivel:  # a limb against the body: clearance comes before the palm
                crowded = np.array([self.posture.clearance(row, f) < 0.5 * self.posture.clearance_margin for row, f in zip(q, frames)])
            if crowded.any():  # the swivel is the posture's; the distal joints go on turning the palm
                rows = np.flatnonzero(crowded)
                wish, _ = self.posture.evaluate(q[rows], np.broadcast_to(self.elbow_direction, (rows.size, 3)), frames[rows])
                distal = np.linalg.norm(direction[rows, 1:], axis=1)
                direction[rows, 0] = wish[:, 0] * (1.0 + distal / np.maximum(np.abs(wish[:, 0]), 1e-3))
        near = (np.sqrt(size) < self.posture_tolerance) & ~crowded
        if self.posture is not None and near.any():
            # as the palm nears its target, the posture's turn where it leaves the normal unchanged: the
            # null space of dn/d[swivel, distal] with the distal joints near a stop taken out (they cannot help)
            rows = np.flatnonzero(near)
            wish, _ = self.posture.evaluate(q[rows], np.broadcast_to(self.elbow_direction, (rows.size, 3)), frames[rows])
            distal = q[rows][:, DISTAL_JOINTS]
            free = np.ones((rows.size, self.n_dof))
            free[:, 1:] = (distal - self.lower[1:] > _STOP_MARGIN) & (self.upper[1:] - distal > _STOP_MARGIN)
            j = jac[rows] * free[:, None, :]
            null = (np.eye(self.n_dof) - np.linalg.pinv(j, rcond=1e-8) @ j) * free[:, :, None] * free[:, None, :]
            # faded in as the palm comes nearer (no switching back and forth at the tolerance)
            x = np.clip(1.0 - np.sqrt(size[rows]) / self.posture_tolerance, 0.0, 1.0)
            second = np.einsum("nij,nj->ni", null, wish) * (x * x * (3.0 - 2.0 * x))[:, None]
            direction[rows] += second
            size[rows] += np.einsum("ni,ni->n", second, second)
        return direction, np.sqrt(size)
