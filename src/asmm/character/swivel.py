"""A natural posture for the arm: the swivel people choose, and the body kept out of the way.

A 7-DOF arm has one more degree of freedom than the wrist position needs:
the *swivel* of the elbow about the shoulder-wrist line (Tolani, Goswami and
Badler 2000, the paper's reference 13).  People choose it consistently: the
elbow hangs low and a little out from the body (Soechting and Flanders'
posture studies; Kondo's elbow-low rule), the limbs stay clear of the trunk,
and the joints stay away from their stops.  :class:`SwivelPosture` turns that
choice into a second task of the arm's orientation sub-loop: for the current
wrist position it scores the elbow positions around the circle the swivel
can reach and gives the turn towards the best one.  The swivel does not move
the wrist centre, so the position loop (ASMM or GSMM) is undisturbed.

The position loop keeps the wrist and the limbs out of the body itself
(:class:`~asmm.character.body_avoidance.BodyAvoidance`).
"""

from __future__ import annotations

import numpy as np

from ..control.direction import DirectionModel
from ..kinematics.chain import cross, rotation_matrices
from ..kinematics.mirror import MIRROR
from ..validation import check_int, check_nonnegative, check_positive
from .arm import DISTAL_JOINTS, WRIST_FRAME, check_arm, check_side, swivel_shoulders
from .volumes import REFERENCE_HEIGHT, limb_capsules, segment_gap, stack_ellipsoids

__all__ = ["SwivelPosture", "ELBOW_DIRECTION", "CLEARANCE"]

#: Where the right elbow prefers to point from the shoulder-wrist line: down, a little out and back.
ELBOW_DIRECTION = np.array([0.35, -0.15, -1.0]) / np.linalg.norm([0.35, -0.15, -1.0])

#: Size of the cells of wrist positions [m] that share one scoring of the elbow circle.
_WRIST_CELL = 0.01
#: Scorings kept per arm.
_CACHE_SIZE = 512
#: Clearance [m] under which a limb near the body counts against a posture (the palm sub-loop gives the
#: swivel to the posture at half of it).
CLEARANCE = 0.04
#: Room [rad] before a shoulder stop under which a posture counts as uncomfortable.
_LIMIT_ROOM = 0.2


class SwivelPosture(DirectionModel):
    """The swivel of the arm towards the natural elbow position for the current wrist position.

    For the wrist where it is, the elbow can lie anywhere on a circle about
    the shoulder-wrist line.  Each of ``n_candidates`` positions on it is
    scored: how far the elbow points along the preferred direction (the
    target), how near the upper arm and forearm come to the body (within
    :data:`CLEARANCE`), and how near the shoulder joints come to their limits
    (positions beyond them are excluded).  The direction turns the swivel
    towards the best, refined between candidates; the distance is the angle
    left [rad].

    Parameters
    ----------
    arm : KinematicChain
        A 7-joint arm of :func:`~asmm.character.arm.human_arm`.
    body : sequence of Ellipsoid, optional
        The body to keep clear of (:func:`~asmm.character.volumes.body_ellipsoids`); none by default.
    height : float
        Body height [m], for the limb radii.
    n_candidates : int
        Elbow positions scored on the circle.
    clearance_weight, limit_weight : float
        Weights of the body and joint-limit terms against the elbow direction (which scores -1..1).

    Attributes
    ----------
    n_inputs : int
        7, the arm's joint angles.
    n_dof : int
        4, as :class:`~asmm.character.palm.PalmNormalGradient`: only the swivel (the first) moves.
    """

    name = "swivel posture"
    target_dim = 3
    n_inputs = 7
    n_dof = 4

    def __init__(self, arm, body=(), height: float = REFERENCE_HEIGHT, n_candidates: int = 36,
                 clearance_weight: float = 4.0, limit_weight: float = 1.0):
        self.arm = check_arm(arm)
        self.body = tuple(body)
        self.height = check_positive(height, "height")
        self.n_candidates = check_int(n_candidates, "n_candidates", minimum=8)
        self.clearance_weight = check_nonnegative(clearance_weight, "clearance_weight")
        self.limit_weight = check_nonnegative(limit_weight, "limit_weight")
        self.lower = np.r_[-np.inf, arm.lower[DISTAL_JOINTS]]
        self.upper = np.r_[np.inf, arm.upper[DISTAL_JOINTS]]
        #: The side of the arm, from where its shoulder is.
        self.side = "left" if arm.base[0, 3] < 0 else "right"
        #: Clearance [m] under which a limb near the body counts against a posture.
        self.clearance_margin = CLEARANCE
        #: The preferred elbow direction of this arm (the target to give this model), shape (3,).
        self.goal = self.elbow_direction(self.side)
        upper_arm, forearm, _ = limb_capsules(self.side)
        self._limbs = tuple((*limb.radii(self.height), stack_ellipsoids(limb.obstacles(self.body))) for limb in (upper_arm, forearm))
        self._angles = np.linspace(-np.pi, np.pi, self.n_candidates, endpoint=False)
        self._best = {}  # (wrist cell, elbow direction) -> best radial elbow offset [m], see swivel_error
        self._last_error = None  # ((pose, elbow direction) asked, the swivel error), see swivel_error

    @staticmethod
    def elbow_direction(side) -> np.ndarray:
        """The preferred elbow direction of ``side`` (the target of this model), shape (3,)."""
        return ELBOW_DIRECTION if check_side(side) == "right" else MIRROR @ ELBOW_DIRECTION

    def _points(self, q: np.ndarray, frames) -> tuple:
        """Shoulder, elbow and wrist centre [m] of posture ``q`` (7,), from its frames (7, 4, 4) when given."""
        frames = self.arm.frames(q) if frames is None else frames
        return self.arm.base[:3, 3], frames[3, :3, 3], frames[WRIST_FRAME, :3, 3]

    def _limb_gaps(self, shoulder, elbows, wrist) -> tuple:
        """Clearances [m] of the upper arms (shoulder to each elbow) and forearms (each elbow to the wrist)."""
        (r0, r1, parts_a), (r2, r3, parts_f) = self._limbs
        elbows = np.asarray(elbows)
        return (segment_gap(np.broadcast_to(shoulder, elbows.shape), elbows, r0, r1, parts_a, samples=5),
                segment_gap(elbows, np.broadcast_to(wrist, elbows.shape), r2, r3, parts_f, samples=5))

    def scores(self, q: np.ndarray, elbow_direction: np.ndarray, frames=None) -> np.ndarray:
        """The cost of each of the ``n_candidates`` turns of the swivel (evenly spaced over a turn from -pi,
        relative to the current swivel) for one arm posture ``q`` (7,); inf where infeasible.

        ``frames`` are the arm's joint frames at ``q`` (7, 4, 4) when already known.
        """
        shoulder, elbow, wrist = self._points(q, frames)
        axis = wrist - shoulder
        axis = axis / max(float(np.linalg.norm(axis)), 1e-9)
        turns = rotation_matrices(axis, self._angles)  # (k, 3, 3)
        elbows = shoulder + (turns @ (elbow - shoulder))  # (k, 3)
        radial = elbows - shoulder - np.outer((elbows - shoulder) @ axis, axis)
        cost = -(radial @ elbow_direction) / max(float(np.linalg.norm(radial[0])), 1e-9)
        if self.body and self.clearance_weight:
            for gap in self._limb_gaps(shoulder, elbows, wrist):
                cost = cost + self.clearance_weight * (np.clip(self.clearance_margin - gap, 0.0, None) / self.clearance_margin) ** 2
        shoulders = swivel_shoulders(self.arm, q[:4], self._angles)  # (k, 3), NaN beyond the limits
        if self.limit_weight:
            room = np.minimum(shoulders - self.arm.lower[:3], self.arm.upper[:3] - shoulders)
            cost = cost + self.limit_weight * np.sum(np.clip(1.0 - room / _LIMIT_ROOM, 0.0, None) ** 2, axis=1)
        return np.where(np.isnan(shoulders[:, 0]), np.inf, cost)

    def clearance(self, q: np.ndarray, frames=None) -> float:
        """The smallest gap [m] between the upper arm or forearm of posture ``q`` (7,) and the body (inf with no body)."""
        if not self.body:
            return float("inf")
        shoulder, elbow, wrist = self._points(q, frames)
        return float(min(gap[0] for gap in self._limb_gaps(shoulder, elbow[None], wrist)))

    def swivel_error(self, q: np.ndarray, elbow_direction: np.ndarray, frames=None) -> float:
        """The turn [rad] from the current swivel of ``q`` (7,) to the best one (0 for a straight arm).

        The best elbow position depends on the wrist position (the circle of
        elbows is the same for every posture with that wrist; which of its
        points the shoulder's range allows depends little on the rest); it is
        scored once per cell of :data:`_WRIST_CELL` metres and kept.
        ``frames`` are the arm's joint frames at ``q`` (7, 4, 4) when already known.
        """
        asked = (np.asarray(q, dtype=np.float64).tobytes(), np.asarray(elbow_direction, dtype=np.float64).tobytes())
        last = self._last_error  # the controller asks again at the next step, of the same pose
        if last is not None and last[0] == asked:
            return last[1]
        error = self._swivel_error(q, elbow_direction, frames)
        self._last_error = (asked, error)
        return error

    def _swivel_error(self, q: np.ndarray, elbow_direction: np.ndarray, frames) -> float:
        frames = self.arm.frames(q) if frames is None else frames
        shoulder, elbow, wrist = self._points(q, frames)
        axis = (wrist - shoulder) / max(float(np.linalg.norm(wrist - shoulder)), 1e-9)
        offset = elbow - shoulder
        radial = offset - (offset @ axis) * axis
        if np.linalg.norm(radial) < 0.01:  # the elbow on the line: no swivel to choose
            return 0.0
        key = (tuple(np.round(wrist / _WRIST_CELL).astype(int).tolist()), np.asarray(elbow_direction, dtype=np.float64).tobytes())
        best_radial = self._best.get(key)
        if best_radial is None:
            angle = self._best_turn(q, elbow_direction, frames)
            if angle is None:
                return 0.0
            best_radial = rotation_matrices(axis, angle) @ radial
            if len(self._best) >= _CACHE_SIZE:
                self._best.pop(next(iter(self._best)))
            self._best[key] = best_radial
        return float(np.arctan2(cross(radial, best_radial) @ axis, radial @ best_radial))

    def _best_turn(self, q: np.ndarray, elbow_direction: np.ndarray, frames) -> float | None:
        """The best turn of the swivel for ``q`` (7,), refined between candidates; None when none is feasible."""
        cost = self.scores(q, elbow_direction, frames)
        best = int(np.argmin(cost))
        if not np.isfinite(cost[best]):
            return None
        step = self._angles[1] - self._angles[0]
        before, after = cost[best - 1], cost[(best + 1) % cost.size]
        angle = self._angles[best]
        if np.isfinite(before) and np.isfinite(after) and before + after - 2 * cost[best] > 1e-12:
            angle += 0.5 * step * (before - after) / (before + after - 2 * cost[best])  # the parabola's minimum
        return float(angle)

    def evaluate(self, q, target, frames=None):
        """The swivel's turn as a direction over [swivel, distal joints]; ``frames`` (n, 7, 4, 4) when already known."""
        frames = self.arm.frames(q) if frames is None else frames
        error = np.array([self.swivel_error(row, goal, f) for row, goal, f in zip(q, target, frames)])
        direction = np.zeros((q.shape[0], self.n_dof))
        direction[:, 0] = error
        return direction, np.abs(error)
