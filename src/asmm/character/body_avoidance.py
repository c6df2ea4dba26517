"""The body kept out of the way of an arm's position loop: the wrist slides along it, the limbs are pushed off it.

:class:`BodyAvoidance` wraps the direction model of an arm's wrist (ASMM's
learned map or a gradient): near the body, the part of the wrist's error that
points into it is taken away, so the hand slides along the surface (and may
rest on it at a contact place) instead of passing through; the upper arm and
forearm are pushed off the volumes they must keep out of
(:mod:`asmm.character.volumes`).
"""

from __future__ import annotations

import numpy as np

from ..control.direction import DirectionModel
from ..errors import InvalidInputError
from ..kinematics.chain import cross
from ..validation import check_nonnegative, check_positive
from .swivel import CLEARANCE
from .volumes import REFERENCE_HEIGHT, ellipsoid_gap, limb_capsules, stack_ellipsoids

__all__ = ["BodyAvoidance"]

#: Points sampled along each limb's axis for its gap to the body.
_LIMB_SAMPLES = 5


class BodyAvoidance(DirectionModel):
    """A position task kept out of the body: the wrist slides along it, the upper arm and forearm are pushed off it.

    Two sensory errors join the task's.  The hand: the error towards the
    target, ``e = a_c - a``, loses the part that points into a body volume
    once the wrist comes within ``margin`` of it (fully at contact, smoothly
    before), and gains a push out of any volume the wrist is inside; the
    wrapped model (ASMM's learned map or a gradient) then moves the joints
    towards ``a + e``.  The limbs: the signed distance between each limb
    capsule (upper arm, forearm) and the body volumes it must keep out of
    (:meth:`limb_gaps`); within ``limb_margin`` of the body, the part of the
    joint direction that closes that gap is taken away and a repulsion along
    the gap's joint gradient is added, growing as the gap closes
    (``limb_gain * (limb_margin - gap)`` metres of error, more inside).  The
    distance is the true distance to the target (and the repulsion's size
    while a limb is pushed).

    Parameters
    ----------
    model : DirectionModel
        A position task (``target_dim == 3``) with a ``chain`` whose end point is the wrist
        (:func:`~asmm.character.arm.arm_wrist_chain` of an arm, for the limbs).
    body : sequence of Ellipsoid
        The volumes to keep out of.
    radius : float
        Radius of the hand about the wrist centre [m].
    margin : float
        Distance from the surface at which the hand's avoidance starts [m].
    height : float
        Body height [m], for the limb radii.
    limb_margin : float
        Clearance [m] of a limb under which its repulsion starts: half of :data:`~asmm.character.swivel.CLEARANCE` by default,
        where the swivel goes to the natural posture (which clears the limb without moving the wrist)
        and the repulsion only acts when that is not enough.
    limb_gain : float
        Size of the limbs' repulsion against the wrist's error; 0 leaves the limbs out.
    """

    target_dim = 3

    def __init__(self, model, body, radius: float = 0.03, margin: float = 0.05, height: float = REFERENCE_HEIGHT,
                 limb_margin: float = 0.5 * CLEARANCE, limb_gain: float = 4.0):
        if not isinstance(model, DirectionModel) or model.target_dim != 3 or not hasattr(model, "chain"):
            raise InvalidInputError(f"model must be a position DirectionModel with a chain, got {model!r}")
        self.model = model
        self.chain = model.chain
        self.body = tuple(body)
        if not self.body:
            raise InvalidInputError("body must list at least one Ellipsoid, got none")
        self._body_stack = stack_ellipsoids(self.body)
        self.radius = check_nonnegative(radius, "radius")
        self.margin = check_positive(margin, "margin")
        self.height = check_positive(height, "height")
        self.limb_margin = check_positive(limb_margin, "limb_margin")
        self.limb_gain = check_nonnegative(limb_gain, "limb_gain")
        self.n_inputs, self.n_dof = model.n_inputs, model.n_dof
        self.lower, self.upper = model.lower, model.upper
        self.name = f"{model.name}, body avoided"
        # the limbs: only for a wrist chain of an arm (shoulder, shoulder, shoulder, elbow)
        self._limbs = None
        if self.limb_gain and getattr(self.chain, "n_dof", 0) == 4 and hasattr(self.chain, "frames"):
            side = "left" if self.chain.base[0, 3] < 0 else "right"
            upper_arm, forearm, _ = limb_capsules(side)
            t = np.linspace(0.0, 1.0, _LIMB_SAMPLES)
            radii = [np.interp(t, [0.0, 1.0], limb.radii(self.height)) for limb in (upper_arm, forearm)]
            allowed = np.array([[e.name not in limb.attached for e in self.body] for limb in (upper_arm, forearm)])
            self._limbs = (t, np.concatenate(radii), np.repeat(allowed, _LIMB_SAMPLES, axis=0))

    def limb_gaps(self, q: np.ndarray, frames=None, gradient: bool = True):
        """The signed distance [m] of the upper arm and forearm to the body, and its joint gradient.

        Parameters
        ----------
        q : ndarray of shape (n, 4)
            Shoulder and elbow angles [rad].
        frames : ndarray of shape (n, 4, 4, 4), optional
            The wrist chain's joint frames at ``q`` when already known.
        gradient : bool
            Also give the gradient (only the gaps otherwise).

        Returns
        -------
        gap : ndarray of shape (n, 2)
            Smallest clearance of the upper arm and of the forearm capsule from the volumes each keeps
            out of (negative inside), over points sampled along the limb.
        gradient : ndarray of shape (n, 2, 4)
            ``d gap / d q`` [m/rad] at the nearest point (the joint move that opens each gap fastest);
            only when ``gradient`` is True.

        Raises
        ------
        InvalidInputError
            If the wrapped chain is not the wrist chain of an arm (no limbs to measure).
        """
        if self._limbs is None:
            raise InvalidInputError(f"limb gaps need the wrist chain of an arm with limb_gain > 0, got {self.chain!r}")
        t, radii, allowed = self._limbs
        q = np.asarray(q, dtype=np.float64)
        frames = self.chain.frames(q) if frames is None else frames  # (n, 4, 4, 4)
        shoulder, elbow = frames[:, 0, :3, 3], frames[:, 3, :3, 3]
        wrist = elbow + frames[:, 3, :3, :3] @ self.chain.tool_offset
        k = t.size
        points = np.concatenate([shoulder[:, None] + t[:, None] * (elbow - shoulder)[:, None],
                                 elbow[:, None] + t[:, None] * (wrist - elbow)[:, None]], axis=1)  # (n, 2k, 3)
        gap, normal = ellipsoid_gap(points, self._body_stack)  # (n, 2k, m), (n, 2k, m, 3)
        clearance = np.where(allowed, gap - radii[:, None], np.inf)
        n, m = q.shape[0], len(self.body)
        flat = clearance.reshape(n, 2, k * m)
        nearest = np.argmin(flat, axis=2)  # (n, 2)
        rows = np.arange(n)[:, None]
        best = flat[rows, np.arange(2)[None, :], nearest]
        if not gradient:
            return best
        sample = np.arange(2)[None, :] * k + nearest // m
        point = points[rows, sample]  # (n, 2, 3)
        outward = normal[rows, sample, nearest % m]  # (n, 2, 3)
        axes = np.einsum("njik,jk->nji", frames[:, :, :3, :3], self.chain.axes)  # (n, 4, 3)
        lever = point[:, :, None, :] - frames[:, None, :, :3, 3]  # (n, 2, 4, 3)
        # d gap / d q_j = outward . (axis_j x lever_j) = (lever_j x outward) . axis_j
        grad = np.einsum("nljk,njk->nlj", cross(lever, outward[:, :, None, :]), axes)
        grad[:, 0, 3] = 0.0  # the elbow does not move the upper arm
        return best, grad

    def avoided_error(self, wrist: np.ndarray, error: np.ndarray) -> np.ndarray:
        """The error (n, 3) [m] with its part into the body removed near it, for wrist positions (n, 3).

        The volumes are taken one after the other, nearest first, each on the error the others
        left, so that overlapping volumes (chest and abdomen) remove the inward part once.
        """
        gap, normal = ellipsoid_gap(wrist, self._body_stack)  # (n, m), (n, m, 3)
        clearance = gap - self.radius
        error = np.array(error, dtype=np.float64)
        if not (clearance < self.margin).any():  # nowhere near the body: untouched
            return error
        weight = np.clip(1.0 - clearance / self.margin, 0.0, 1.0)  # 0 far away, 1 at contact
        weight = weight * weight * (3.0 - 2.0 * weight)
        for k in np.argsort(clearance.min(axis=0)):  # nearest volume first, each on what the others left
            into = np.einsum("ni,ni->n", error, normal[:, k])
            error -= (weight[:, k] * np.minimum(into, 0.0))[:, None] * normal[:, k]
        rows = np.arange(wrist.shape[0])
        deepest = np.argmin(clearance, axis=1)
        push = np.clip(-clearance[rows, deepest], 0.0, None)[:, None] * normal[rows, deepest]  # inside: straight out
        return error + push

    def evaluate(self, q, target):
        limbs = self._limbs is not None
        if limbs:  # one pass over the joint frames for the wrist and the limbs
            frames = self.chain.frames(q)
            wrist = frames[:, -1, :3, 3] + frames[:, -1, :3, :3] @ self.chain.tool_offset
        else:
            wrist = np.asarray(self.chain.forward(q), dtype=np.float64)
        error = target - wrist
        distance = np.sqrt(np.einsum("ni,ni->n", error, error))
        direction, _ = self.model.direction(q, wrist + self.avoided_error(wrist, error))
        if not limbs:
            return direction, distance
        gap = self.limb_gaps(q, frames, gradient=False)  # (n, 2)
        if not (gap < self.limb_margin).any():  # the limbs far from the body: the hand's avoidance alone
            return direction, distance
        gap, gradient = self.limb_gaps(q, frames)  # (n, 2), (n, 2, 4)
        weight = np.clip(1.0 - gap / self.limb_margin, 0.0, 1.0)
        weight = weight * weight * (3.0 - 2.0 * weight)  # 0 at the margin, 1 at contact
        size = np.sqrt(np.einsum("nlj,nlj->nl", gradient, gradient))
        unit = np.where(size[..., None] > 1e-9, gradient / np.maximum(size, 1e-9)[..., None], 0.0)
        raw = direction * distance[:, None]
        for limb in np.argsort(gap.min(axis=0)):  # nearest limb first, each on what the other left
            into = np.einsum("nj,nj->n", raw, unit[:, limb])
            raw -= (weight[:, limb] * np.minimum(into, 0.0))[:, None] * unit[:, limb]
        push = self.limb_gain * np.clip(self.limb_margin - gap, 0.0, None)  # [m], grows as the gap closes
        raw += np.einsum("nl,nlj->nj", push, unit)
        return raw, np.maximum(distance, np.sqrt(np.einsum("nl,nl->n", push, push)))
