"""The palm oracle: the best palm orientation the arm's joint ranges allow at a wrist position.

The controllers of :mod:`asmm.character` bring the wrist to a place
and then turn the palm towards its target; how near they come depends on the
controllers *and* on the joint ranges of the arm
(:data:`~asmm.character.arm.ARM_RANGES_DEG`).  The oracle separates the
two: it searches every posture of the seven arm joints within their limits
for the one whose wrist centre is at the place and whose palm normal is
nearest the target, by a many-start bounded least-squares optimisation
(:func:`scipy.optimize.least_squares`, method ``"dogbox"``, with the joint
limits as bounds; starts at the zero pose and at random postures) of the
residuals ::

    r(q) = [w (wrist(q) - place),  n(q) - n_c]        (6,)

with ``w`` = :data:`WRIST_WEIGHT` per metre, so that a millimetre of wrist
error weighs as much as a palm chord of 1 (60 deg): the wrist constraint
holds to far below a millimetre wherever the place is reachable.  Since
``|n - n_c| = 2 sin(theta / 2)`` grows with the angle ``theta`` between the
normals, the least-squares minimum is the smallest palm angle.  A palm error
the oracle cannot bring down is imposed by the joint ranges alone (body
volumes are not considered: only the joint limits).

``"dogbox"`` needs 5 to 8 times fewer evaluations than ``"trf"`` here (the
optima sit on the bounds) for the same minima.  On the 120 (place,
orientation) pairs of ``benchmarks/bench_palm_oracle.py`` the default
:data:`DEFAULT_STARTS` random starts give the same errors as 96 other starts
(within 0.05 deg), about 0.3 s a pair.

No command and no other module uses the oracle: it is a measuring instrument, run by
``benchmarks/bench_palm_oracle.py`` alone (and by the tests), to tell the controllers' palm errors
from those the joint ranges impose.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from ..character.arm import DISTAL_JOINTS, POSITION_JOINTS, WRIST_FRAME, check_side, swivel_shoulders
from ..character.body import Character
from ..character.hand import PALM_NORMALS
from ..errors import InvalidInputError
from ..gestures.targets import (PALM_ORIENTATIONS, PLACE_DEPTHS, PLACE_HEIGHTS, PLACE_SIDES, palm_direction,
                                place_position)
from ..kinematics.chain import rotation_matrices
from ..validation import as_float_array, check_int, check_positive, check_rng

__all__ = [
    "OracleResult",
    "OracleRow",
    "palm_oracle",
    "swivel_oracle",
    "oracle_table",
    "named_places",
    "reachable_places",
    "WRIST_WEIGHT",
    "WRIST_TOLERANCE",
    "LIMIT_TOLERANCE",
    "DEFAULT_STARTS",
    "REACH_FRACTION",
]

#: Weight of the wrist residuals [1/m]: 1 mm of wrist error weighs as a palm chord of 1.
WRIST_WEIGHT = 1000.0
#: Wrist error [m] below which a posture counts as having its wrist at the place.
WRIST_TOLERANCE = 1e-3
#: Distance to a joint limit [rad] within which a joint counts as sitting at it (about 0.06 deg).
LIMIT_TOLERANCE = 1e-3
#: Random starts of :func:`palm_oracle` besides the zero pose.
DEFAULT_STARTS = 24
#: Fraction of the full reach within which :func:`reachable_places` keeps a place (as ``benchmarks/bench_motion.py``).
REACH_FRACTION = 0.95


@dataclass(frozen=True, eq=False)
class OracleResult:
    """The best posture :func:`palm_oracle` found.

    Attributes
    ----------
    palm_error : float
        Angle between the palm normal and its target [deg].
    wrist_error : float
        Distance of the wrist centre to the place [m].
    q : ndarray of shape (7,)
        The joint angles of the posture [rad] (read-only).
    at_limit : tuple of (str, str)
        The joints that sit at a limit in it (within :data:`LIMIT_TOLERANCE`),
        as (joint name, ``"lower"`` or ``"upper"``), shoulder first.
    limiting : tuple of (str, str)
        Those of ``at_limit`` the optimum presses against: the gradient of the
        least-squares cost points beyond the limit, so a wider range there
        would lower the error.  Empty when the palm error is (near) zero.
    """

    palm_error: float
    wrist_error: float
    q: np.ndarray
    at_limit: tuple
    limiting: tuple

    @property
    def wrist_reached(self) -> bool:
        """Whether the wrist centre is within :data:`WRIST_TOLERANCE` of the place."""
        return self.wrist_error < WRIST_TOLERANCE


@dataclass(frozen=True)
class OracleRow:
    """One line of :func:`oracle_table`.

    Attributes
    ----------
    place : str
        A place of the signing space, e.g. ``"chest right near"``.
    orientation : str
        A name of :data:`~asmm.gestures.targets.PALM_ORIENTATIONS`.
    palm_error : float
        The oracle's palm error [deg].
    limiting : tuple of (str, str)
        (joint name, ``"lower"`` or ``"upper"``) of the limits the optimum presses against.
    wrist_error : float
        The wrist error of the oracle's posture [m].
    """

    place: str
    orientation: str
    palm_error: float
    limiting: tuple
    wrist_error: float


class _Problem:
    """Residuals and their analytic Jacobian for one (arm, place, normal); the frames of the last ``q`` are kept."""

    def __init__(self, arm, place, target, local_normal):
        self.arm, self.place, self.target, self.local = arm, place, target, local_normal
        self._q = None

    def at(self, q):
        if self._q is None or not np.array_equal(q, self._q):
            frames = self.arm.frames(q)
            self._q = q.copy()
            self.wrist = frames[WRIST_FRAME, :3, 3]
            self.normal = frames[-1, :3, :3] @ self.local
            self.axes = np.einsum("ijk,ik->ij", frames[:, :3, :3], self.arm.axes)  # world axis of each joint (7, 3)
            self.joints = frames[:, :3, 3]

    def residuals(self, q):
        self.at(q)
        return np.r_[WRIST_WEIGHT * (self.wrist - self.place), self.normal - self.target]

    def jacobian(self, q):
        self.at(q)
        wrist = np.cross(self.axes, self.wrist - self.joints).T  # joints beyond the wrist give zero columns
        normal = np.cross(self.axes, self.normal).T
        return np.vstack([WRIST_WEIGHT * wrist, normal])


def _palm_angle(normal, target) -> float:
    return float(np.degrees(np.arccos(np.clip(normal @ target / np.linalg.norm(normal), -1.0, 1.0))))


def _check_limits(limits, arm):
    if limits is None:
        return arm.lower, arm.upper
    if not isinstance(limits, (tuple, list)) or len(limits) != 2:
        raise InvalidInputError(f"limits must be None or (lower, upper), got {limits!r}")
    lower = as_float_array(limits[0], "limits lower", shape=(arm.n_dof,))
    upper = as_float_array(limits[1], "limits upper", shape=(arm.n_dof,))
    if np.any(lower >= upper):
        raise InvalidInputError(f"limits must have lower < upper for every joint, got lower {lower} and upper {upper}")
    return lower, upper


def palm_oracle(character, side, place_position, palm_normal, starts=DEFAULT_STARTS, rng=0, limits=None) -> OracleResult:
    """The smallest palm error any posture of the arm within its joint limits reaches with the wrist at a place.

    Parameters
    ----------
    character : Character
    side : {"right", "left"}
        The arm.
    place_position : array_like of shape (3,)
        Where the wrist centre must be, world frame [m].
    palm_normal : array_like of shape (3,)
        The direction the palm should face, world frame (normalised here).
    starts : int
        Random starts, uniform within the limits, besides the zero pose (>= 0).
    rng : numpy.random.Generator, int or None
        Source of the random starts.
    limits : (array_like of shape (7,), array_like of shape (7,)), optional
        (lower, upper) joint limits [rad] to use instead of the arm's, to ask
        what a wider (or narrower) range would allow.

    Returns
    -------
    OracleResult
        The posture of smallest palm error among those whose wrist is within
        :data:`WRIST_TOLERANCE` of the place; if no start brings the wrist
        there (the place is out of reach), the posture of smallest weighted
        cost, whose ``wrist_error`` then says how far the wrist stays.

    Raises
    ------
    InvalidInputError
        On a character that is not a :class:`~asmm.character.body.Character`,
        an unknown side, a place or normal that is not 3 finite numbers, a zero
        normal, a negative number of starts or bad limits.

    Examples
    --------
    >>> from asmm.gestures.targets import place_position as place
    >>> c = Character()
    >>> best = palm_oracle(c, "right", place(c, "chest right near"), [0.0, 0.0, -1.0], starts=4)
    >>> best.wrist_error < 1e-3, best.palm_error < 0.5
    (True, True)
    """
    if not isinstance(character, Character):
        raise InvalidInputError(f"character must be a Character, got {character!r}")
    check_side(side)
    place = as_float_array(place_position, "place_position", shape=(3,))
    target = as_float_array(palm_normal, "palm_normal", shape=(3,))
    norm = float(np.linalg.norm(target))
    if norm < 1e-9:
        raise InvalidInputError(f"palm_normal must be a non-zero vector, got {target.tolist()}")
    target = target / norm
    starts = check_int(starts, "starts", minimum=0)
    rng = check_rng(rng)
    arm = character.arm(side)
    lower, upper = _check_limits(limits, arm)
    problem = _Problem(arm, place, target, np.asarray(PALM_NORMALS[side], dtype=float))
    initial = np.vstack([np.clip(np.zeros(arm.n_dof), lower, upper), rng.uniform(lower, upper, size=(starts, arm.n_dof))])
    # strictly inside the bounds, as least_squares asks of its start
    initial = np.clip(initial, lower + 1e-9 * (upper - lower), upper - 1e-9 * (upper - lower))
    best, best_key = None, None
    for q0 in initial:
        fit = least_squares(problem.residuals, q0, jac=problem.jacobian, bounds=(lower, upper), method="dogbox",
                            xtol=1e-10, ftol=1e-10, gtol=1e-10, max_nfev=300)
        problem.at(fit.x)
        wrist_error = float(np.linalg.norm(problem.wrist - place))
        palm_error = _palm_angle(problem.normal, target)
        key = (0, palm_error) if wrist_error < WRIST_TOLERANCE else (1, 2.0 * fit.cost)
        if best_key is None or key < best_key:
            best, best_key = (fit.x, wrist_error, palm_error), key
    q, wrist_error, palm_error = best
    q = np.clip(q, lower, upper)
    gradient = problem.jacobian(q).T @ problem.residuals(q)  # of cost = |r|^2 / 2
    names = arm.joint_names
    at_lower = q - lower < LIMIT_TOLERANCE
    at_upper = upper - q < LIMIT_TOLERANCE
    at_limit = tuple((names[i], "lower" if at_lower[i] else "upper") for i in np.flatnonzero(at_lower | at_upper))
    # a limit binds when lowering the cost would take the joint beyond it (the Lagrange multiplier is positive)
    pressing = (at_lower & (gradient > 1e-8)) | (at_upper & (gradient < -1e-8))
    limiting = tuple((names[i], "lower" if at_lower[i] else "upper") for i in np.flatnonzero(pressing))
    q = q.copy()
    q.flags.writeable = False
    return OracleResult(palm_error=palm_error, wrist_error=wrist_error, q=q, at_limit=at_limit, limiting=limiting)


#: Step of the swivel [rad] along which :func:`swivel_oracle` follows the shoulder.
SWIVEL_STEP = np.radians(2.0)


def swivel_oracle(character, side, q, palm_normal, step=SWIVEL_STEP) -> OracleResult:
    """The smallest palm error the palm sub-loop can reach from a posture: by the swivel and the distal joints alone.

    :func:`palm_oracle` searches every posture with the wrist at the place;
    the palm sub-loop of :class:`~asmm.character.arm_controller.ArmController`
    only turns the arm about the shoulder-wrist line (the swivel, carried out
    by :func:`~asmm.character.arm.swivel_shoulder`) and moves the three
    distal joints.  The swivel is followed from ``q`` both ways in steps of
    ``step`` while the shoulder stays within its range (up to a full turn):
    the postures it passes are those the palm can reach without moving the
    wrist.  A posture of :func:`palm_oracle` on the other decomposition of the
    shoulder (a separate stretch of the swivel circle within the ranges) is
    out of its reach: only another path of the wrist gets there.

    Parameters
    ----------
    character : Character
    side : {"right", "left"}
    q : array_like of shape (7,)
        The posture to start from [rad] (clipped to the joint limits).
    palm_normal : array_like of shape (3,)
        The direction the palm should face, world frame (normalised here).
    step : float
        Swivel step [rad], > 0.

    Returns
    -------
    OracleResult
        The best posture found; ``wrist_error`` is its wrist's distance from
        the wrist of ``q`` (zero up to rounding); ``limiting`` is not
        computed (empty).

    Raises
    ------
    InvalidInputError
        As :func:`palm_oracle`, and on a ``q`` that is not 7 finite numbers or a step that is not positive.

    Examples
    --------
    >>> c = Character()
    >>> q = np.radians([40.0, 10.0, 20.0, 90.0, 0.0, 0.0, 0.0])
    >>> best = swivel_oracle(c, "right", q, [0.0, 0.0, 1.0])
    >>> best.wrist_error < 1e-9, best.palm_error < 0.5
    (True, True)
    """
    if not isinstance(character, Character):
        raise InvalidInputError(f"character must be a Character, got {character!r}")
    check_side(side)
    arm = character.arm(side)
    q = np.clip(as_float_array(q, "q", shape=(7,)), arm.lower, arm.upper)
    target = as_float_array(palm_normal, "palm_normal", shape=(3,))
    norm = float(np.linalg.norm(target))
    if norm < 1e-9:
        raise InvalidInputError(f"palm_normal must be a non-zero vector, got {target.tolist()}")
    target = target / norm
    step = check_positive(step, "step")
    local = np.asarray(PALM_NORMALS[side], dtype=float)
    lower, upper = arm.lower[DISTAL_JOINTS], arm.upper[DISTAL_JOINTS]
    # the stretch of the swivel circle within the shoulder's range, followed from q
    stretch = [q[POSITION_JOINTS].copy()]
    for sense in (1.0, -1.0):
        current, turned = q[POSITION_JOINTS].copy(), 0.0
        while turned < 2.0 * np.pi:
            shoulder = swivel_shoulders(arm, current, np.array([sense * step]))[0]
            if np.isnan(shoulder[0]):
                break
            current = np.r_[shoulder, current[3]]
            turned += step
            stretch.append(current.copy())
    stretch = np.array(stretch)
    frames = arm.frames(np.c_[stretch, np.zeros((len(stretch), 3))])
    # a grid of the distal joints scored at every swivel, the best few refined by bounded least squares
    grid = [np.linspace(lo, hi, k) for lo, hi, k in zip(lower, upper, (33, 31, 11))]
    mesh = np.stack(np.meshgrid(*grid, indexing="ij"), axis=-1).reshape(-1, 3)
    rot = rotation_matrices(arm.axes[DISTAL_JOINTS][None], mesh)
    normals = rot[:, 0] @ rot[:, 1] @ rot[:, 2] @ local  # in the elbow's frame
    cosine = (frames[:, 3, :3, :3].transpose(0, 2, 1) @ target) @ normals.T  # (swivels, grid)
    best = None
    for k in np.argsort(-cosine.max(axis=1), kind="stable")[:6]:
        elbow = frames[k, 3, :3, :3]

        def residuals(x, elbow=elbow):
            r = rotation_matrices(arm.axes[DISTAL_JOINTS], x)
            return elbow @ r[0] @ r[1] @ r[2] @ local - target

        x0 = np.clip(mesh[np.argmax(cosine[k])], lower + 1e-9 * (upper - lower), upper - 1e-9 * (upper - lower))
        fit = least_squares(residuals, x0, bounds=(lower, upper), method="dogbox", xtol=1e-10, ftol=1e-10, gtol=1e-10)
        error = _palm_angle(residuals(fit.x) + target, target)
        if best is None or error < best[0]:
            best = (error, np.r_[stretch[k], np.clip(fit.x, lower, upper)])
    error, posture = best
    wrist_error = float(np.linalg.norm(arm.frames(posture)[WRIST_FRAME, :3, 3] - arm.frames(q)[WRIST_FRAME, :3, 3]))
    names = arm.joint_names
    at_lower, at_upper = posture - arm.lower < LIMIT_TOLERANCE, arm.upper - posture < LIMIT_TOLERANCE
    at_limit = tuple((names[i], "lower" if at_lower[i] else "upper") for i in np.flatnonzero(at_lower | at_upper))
    posture.flags.writeable = False
    return OracleResult(palm_error=error, wrist_error=wrist_error, q=posture, at_limit=at_limit, limiting=())


def named_places() -> list:
    """Every named place of the signing space, ``"<height> <side> <depth>"``, heights first (30 places)."""
    return [f"{h} {s} {d}" for h in PLACE_HEIGHTS for s in PLACE_SIDES for d in PLACE_DEPTHS]


def reachable_places(character, side="right") -> list:
    """The named places within 95 % of the wrist's full reach from the shoulder of ``side``.

    The choice of ``benchmarks/bench_motion.py`` (its "reachable places"):
    the place is nearer the shoulder than ``REACH_FRACTION`` times
    :meth:`~asmm.character.body.Character.arm_reach`.  Places are the
    right-hand ones (mirrored for the left arm).

    Parameters
    ----------
    character : Character
    side : {"right", "left"}

    Returns
    -------
    list of str
        In the order of :func:`named_places`.

    Examples
    --------
    >>> len(reachable_places(Character()))
    20
    """
    if not isinstance(character, Character):
        raise InvalidInputError(f"character must be a Character, got {character!r}")
    check_side(side)
    shoulder = character.arm(side).base[:3, 3]
    reach = REACH_FRACTION * character.arm_reach(side)
    return [p for p in named_places()
            if np.linalg.norm(place_position(character, p, mirror=side == "left") - shoulder) < reach]


def oracle_table(character, side="right", places=None, orientations=None, starts=DEFAULT_STARTS, rng=0) -> list:
    """The oracle for every (place, orientation) pair.

    Parameters
    ----------
    character : Character
    side : {"right", "left"}
    places : sequence of str, optional
        Places of :func:`~asmm.gestures.targets.place_position` (right-hand
        names, mirrored for the left arm); by default :func:`reachable_places`.
    orientations : sequence of str, optional
        Names of :data:`~asmm.gestures.targets.PALM_ORIENTATIONS`, read for
        ``side``; by default all six.
    starts : int
        Random starts of each :func:`palm_oracle` call.
    rng : numpy.random.Generator, int or None
        Seed or generator; every pair draws its starts from a stream derived from it.

    Returns
    -------
    list of OracleRow
        Places in the outer loop, orientations in the inner one.

    Raises
    ------
    InvalidInputError
        On an unknown place or orientation, or as :func:`palm_oracle`.
    """
    if not isinstance(character, Character):
        raise InvalidInputError(f"character must be a Character, got {character!r}")
    check_side(side)
    places = reachable_places(character, side) if places is None else list(places)
    orientations = list(PALM_ORIENTATIONS) if orientations is None else list(orientations)
    for name in orientations:
        if name not in PALM_ORIENTATIONS:
            raise InvalidInputError(f"orientations must be names of {sorted(PALM_ORIENTATIONS)}, got {name!r}")
    positions = [place_position(character, p, mirror=side == "left") for p in places]
    seeds = iter(check_rng(rng).integers(2**63, size=len(places) * len(orientations)))
    rows = []
    for place, position in zip(places, positions):
        for name in orientations:
            best = palm_oracle(character, side, position, palm_direction(name, side), starts=starts, rng=int(next(seeds)))
            rows.append(OracleRow(place, name, best.palm_error, best.limiting, best.wrist_error))
    return rows
