"""The closed sensory-motor loop shared by GSMM and ASMM (paper sections 4 and 5).

At every control step of length ``dt`` the loop observes the end point
``a = M(q)``, compares it with the target ``a_c`` and moves the joints:

1. **Direction.**  A unit vector in joint space that should bring ``a``
   towards ``a_c``, from a *direction model* (:mod:`asmm.control.direction`):
   the normalised negative gradient of ``E = |M(q) - a_c|^2`` for GSMM
   (equation 1), the learned map ``f(q, da)`` for ASMM (equation 2), or any
   other model with the same call.  The loop moves *within the joint
   limits*: a component that drives a joint towards a limit is scaled by
   ``smoothstep(room / limit_margin)``, ``room`` being the angle left to that
   limit, so joints slow down smoothly before their stops instead of hitting
   them; the result is normalised again (by at most a factor 1/0.3, so that
   a command heading almost entirely into limits fades out).

   *Joint-limit avoidance* (``limit_avoidance > 0``; off by default, as in
   the paper).  Before the limits are applied, the unit direction gains a
   term that pushes every joint back towards the middle of its range,
   ``-limit_avoidance * s**3`` with ``s`` the joint's place in its range
   (-1 at the lower limit, 1 at the upper), the gradient of a joint-range
   cost as a secondary task (Liégeois, IEEE Trans. SMC 7(12), 1977) but
   without a Jacobian to project it: the end-point loop corrects what it
   moves.  It costs nothing near the middle of the ranges and keeps the
   chain away from the corners of its joint box, where a reach otherwise
   stalls with several joints pinned at their stops (robot arms with tight
   limits).
2. **Gain.**  The speed command is ``u = g(d, t) * direction`` [rad/s], with
   ``d = sqrt(E)`` [m] and ``t`` the time since the target was given [s]::

       g(d, t) = max_speed * tanh(go(t) * d / max_speed)
       go(t)   = stiffness * t**2 / (t**2 + onset**2)

   ``g`` is sigmoid-shaped in the error: proportional to ``d`` near the
   target (slope ``go(t)``, which damps the approach and stops the loop from
   chattering) and saturating at ``max_speed`` far from it.  ``go`` is the
   *GO signal* of Bullock and Grossberg's VITE model (Psychological Review
   95(1), 1988): it grows from zero when a movement starts (as ``t**2``, or
   ``t**go_exponent``), so the hand accelerates gradually and the end-point
   speed has a single bell-shaped peak instead of starting at full speed.

   *Speed in the sensory space* (``sensitivity > 0``; off by default, as in
   the paper).  A unit joint speed moves the end point by a different amount
   in every posture, so with the gain above a reach's time course depends
   on where the arm is, not only on the distance.  The loop then observes,
   at each step, how much the distance shrank per radian the joints moved
   (the *closing rate*, from the errors it sees: no Jacobian) and multiplies the
   gain by ``sensitivity / closing rate`` (within :data:`SPEED_FACTOR_RANGE`): the *end point*
   approaches at the rate the gain asks for, ``sensitivity * go(t)`` per
   second near the target, in every posture.  The distance then decays the
   same way whatever the posture and the reach, which is what Fitts' law
   asks of the movement time (Fitts, J. Exp. Psychol. 47(6), 1954).
3. **Second-order filter.**  The joint velocity ``v`` follows ``u`` through a
   critically damped second-order low-pass filter, two equal first-order
   stages of time constant ``tau``::

       w += alpha (u - w);   v += alpha (w - v);   alpha = 1 - exp(-dt / tau)

   A larger ``tau`` gives smoother, more fluid and more lagging motion.
4. **Integration within limits.**  ``q += v dt``, clipped to the joint
   limits; the filter states of a clipped joint are zeroed.

A trial ends when ``d < tolerance`` (*reached*), when the best distance has
not improved by ``stall_distance`` over ``stall_steps`` steps (*stalled*, a
local minimum), or after ``max_steps`` steps.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInputError
from ..validation import as_float_array, as_rows
from .direction import DirectionModel
from .loop_state import LoopState
from .settings import LoopParameters

__all__ = ["ReachResult", "BatchReachResult", "SensoryMotorLoop", "advance", "advance_rows", "gain", "go_signal",
           "limit_and_normalise"]

REACHED, STALLED, MAX_STEPS = "reached", "stalled", "max_steps"


def go_signal(elapsed, params: LoopParameters) -> np.ndarray:
    """The GO signal ``stiffness t^n / (t^n + onset^n)`` [rad/s per m] at ``elapsed`` seconds, ``n = go_exponent``.

    Examples
    --------
    >>> float(go_signal(1.0, LoopParameters(stiffness=10.0, onset=1.0)))
    5.0
    """
    n = params.go_exponent
    tn = np.square(elapsed) if n == 2.0 else np.power(elapsed, n)
    return params.stiffness * tn / (tn + params.onset**n)


def gain(distance, elapsed, params: LoopParameters) -> np.ndarray:
    """The gain ``g(d, t) = max_speed tanh(go(t) d / max_speed)`` [rad/s].

    Parameters
    ----------
    distance : array_like
        Distances to the target [m], >= 0.
    elapsed : array_like
        Time since each target was given [s], >= 0 (broadcast with ``distance``).
    params : LoopParameters

    Examples
    --------
    >>> p = LoopParameters(max_speed=2.0, stiffness=10.0, onset=1.0)
    >>> round(float(gain(0.01, 1.0, p)), 4)   # near the target: about go(t) * d
    0.05
    >>> round(float(gain(5.0, 1.0, p)), 4)    # far away: saturated
    2.0
    """
    return params.max_speed * np.tanh(go_signal(elapsed, params) * np.asarray(distance) / params.max_speed)


@dataclass(frozen=True)
class ReachResult:
    """One reach.

    Attributes
    ----------
    reached : bool
    steps : int
        Iterations of the loop until the trial ended.
    residual : float
        Final distance to the target [m].
    status : str
        ``"reached"``, ``"stalled"`` or ``"max_steps"``.
    q : ndarray of shape (steps + 1, n_dof)
        Joint angles at every step [rad].
    distance : ndarray of shape (steps + 1,)
        Distance to the target at every step [m]; ``E = distance**2``.
    dt : float
        Control period [s].
    direction : str
        What drove the loop (the direction model's name).
    """

    reached: bool
    steps: int
    residual: float
    status: str
    q: np.ndarray
    distance: np.ndarray
    dt: float
    direction: str = ""

    @property
    def time(self) -> np.ndarray:
        """Time of every sample [s], shape (steps + 1,)."""
        return np.arange(self.steps + 1) * self.dt


@dataclass(frozen=True)
class BatchReachResult:
    """Many independent reaches run together.

    Attributes
    ----------
    reached : ndarray of bool, shape (n,)
    steps : ndarray of int, shape (n,)
    residual : ndarray of shape (n,) [m]
    status : ndarray of str, shape (n,)
    q_final : ndarray of shape (n, n_dof) [rad]
    distance : ndarray of shape (n, max_steps + 1) [m]
        Distance at every step; NaN after a trial ended.
    q : ndarray of shape (n, max_steps + 1, n_dof) or None
        Joint angles at every step (NaN after the end), when recorded.
    dt : float
    direction : str
        What drove the loop (the direction model's name).
    """

    reached: np.ndarray
    steps: np.ndarray
    residual: np.ndarray
    status: np.ndarray
    q_final: np.ndarray
    distance: np.ndarray
    q: np.ndarray | None
    dt: float
    direction: str = ""

    @classmethod
    def concatenate(cls, parts) -> "BatchReachResult":
        """One result of the trials of ``parts`` (results of the same loop), in order."""
        parts = list(parts)
        first = parts[0]
        return cls(
            reached=np.concatenate([p.reached for p in parts]),
            steps=np.concatenate([p.steps for p in parts]),
            residual=np.concatenate([p.residual for p in parts]),
            status=np.concatenate([p.status for p in parts]),
            q_final=np.concatenate([p.q_final for p in parts]),
            distance=np.concatenate([p.distance for p in parts]),
            q=None if first.q is None else np.concatenate([p.q for p in parts]),
            dt=first.dt,
            direction=first.direction,
        )

    def __len__(self) -> int:
        return self.reached.shape[0]

    def trial(self, i: int) -> ReachResult:
        """The :class:`ReachResult` of trial ``i`` (needs recorded joint angles)."""
        if self.q is None:
            raise InvalidInputError("trial() needs the joint angles: run the batch with record=True")
        n = int(self.steps[i])
        return ReachResult(
            reached=bool(self.reached[i]),
            steps=n,
            residual=float(self.residual[i]),
            status=str(self.status[i]),
            q=self.q[i, : n + 1].copy(),
            distance=self.distance[i, : n + 1].copy(),
            dt=self.dt,
            direction=self.direction,
        )


class SensoryMotorLoop:
    """The closed loop of section 4, driven by any direction model.

    One engine steps every loop of the package: whole reaches in batch for the
    experiments (:meth:`reach_batch`), and one control step at a time for the
    real-time controllers (:meth:`step`, :meth:`advance`).

    Parameters
    ----------
    direction_model : DirectionModel
        Where the direction comes from (:mod:`asmm.control.direction`).
    params : LoopParameters, optional

    Examples
    --------
    >>> from asmm import human_arm
    >>> from asmm.control.direction import FiniteDifferenceGradient
    >>> arm = human_arm()
    >>> loop = SensoryMotorLoop(FiniteDifferenceGradient(arm))
    >>> loop.reach(arm.forward(np.radians([40, 20, 0, 60, 0, 0, 0])), np.zeros(7)).reached
    True
    """

    def __init__(self, direction_model, params: LoopParameters | None = None):
        if not isinstance(direction_model, DirectionModel):
            raise InvalidInputError(f"direction_model must be a DirectionModel, got {direction_model!r}")
        self.direction_model = direction_model
        self.params = LoopParameters() if params is None else params
        if not isinstance(self.params, LoopParameters):
            raise InvalidInputError(f"params must be a LoopParameters, got {params!r}")
        if self.params.relative_tolerance is not None:  # "5%": of this chain's workspace radius
            chain = getattr(direction_model, "chain", None)
            if chain is None or not hasattr(chain, "workspace_radius"):
                raise InvalidInputError(f"a relative tolerance ({self.params.tolerance}) needs a direction model with a "
                                        f"chain, got {direction_model!r}")
            self.params = self.params.resolved(chain.workspace_radius())

    def __repr__(self) -> str:
        chain = getattr(self.direction_model, "chain", None)
        where = f"chain={getattr(chain, 'name', chain)!r}, " if chain is not None else ""
        return f"{type(self).__name__}({where}direction={self.direction_model.name!r})"

    @property
    def lower(self) -> np.ndarray:
        """Lower limits of the moved coordinates [rad], shape (n_dof,)."""
        return self.direction_model.lower

    @property
    def upper(self) -> np.ndarray:
        """Upper limits of the moved coordinates [rad], shape (n_dof,)."""
        return self.direction_model.upper

    # ------------------------------------------------------------------ one step
    def advance(self, state: LoopState, direction, distance) -> None:
        """One control step of ``state`` along ``direction`` with the gain of ``distance`` (in place).

        Parameters
        ----------
        state : LoopState
            ``n`` rows; their angles, filter and clock are advanced.
        direction : ndarray of shape (n, n_dof)
            Joint directions (a zero row brings that row to rest).
        distance : ndarray of shape (n,)
            Size of each row's error, for the gain.
        """
        advance_rows(state, direction, distance, self.params, self.lower, self.upper)

    def drive(self, state: LoopState, direction, speed) -> None:
        """One control step along ``direction`` at a commanded joint ``speed`` instead of the gain (in place).

        The rest of the loop is the same: the joint limits, the second-order filter, the
        integration.  A planner that sets the speed itself (a tracked trajectory,
        :mod:`asmm.control.trajectory`) steps the loop this way.

        Parameters
        ----------
        state : LoopState
            ``n`` rows.
        direction : ndarray of shape (n, n_dof)
            Joint directions (normalised here; a zero row brings that row to rest).
        speed : ndarray of shape (n,)
            Commanded joint speed [rad/s], >= 0.
        """
        state.q, state.w, state.v = advance(state.q, state.w, state.v, direction, np.asarray(speed, dtype=np.float64),
                                            self.lower, self.upper, self.params)
        state.steps = state.steps + 1

    def step(self, state: LoopState, target) -> np.ndarray:
        """Observe, then move: one control step towards ``target`` (in place).

        Parameters
        ----------
        state : LoopState
        target : array_like of shape (target_dim,) or (n, target_dim)

        Returns
        -------
        ndarray of shape (n,)
            The distance to the target before the step.
        """
        model = self.direction_model
        if model.n_inputs != model.n_dof:
            raise InvalidInputError(f"step needs a model that moves the joints it reads, got {model!r}: use advance")
        direction, distance = model.direction(state.q, target)
        self.advance(state, direction, distance)
        return distance

    # ------------------------------------------------------------------ whole reaches
    def reach(self, target, q0) -> ReachResult:
        """Drive the chain from rest at ``q0`` to ``target``.

        Parameters
        ----------
        target : array_like of shape (target_dim,)
            The target (an end-point position [m] for GSMM and ASMM).
        q0 : array_like of shape (n_dof,)
            Initial joint angles [rad], clipped to the limits.

        Returns
        -------
        ReachResult

        Raises
        ------
        InvalidInputError
            On wrong shapes or non-finite values.
        """
        model = self.direction_model
        target = as_float_array(target, "target", shape=(model.target_dim,))
        q0 = as_float_array(q0, "q0", shape=(model.n_dof,))
        return self.reach_batch(target[None], q0[None], record=True).trial(0)

    def reach_batch(self, targets, q0, record: bool = False) -> BatchReachResult:
        """Run independent reaches from rest, all in one batched loop.

        A direction model that learns while it moves (it has ``break_series``, as
        :class:`~asmm.control.online.OnlineDirection`) runs them one after the other instead,
        each learning from those before.

        Parameters
        ----------
        targets : array_like of shape (n, target_dim)
            Targets (end-point positions [m] for GSMM and ASMM).
        q0 : array_like of shape (n_dof,) or (n, n_dof)
            Initial joint angles [rad], clipped to the limits; one row is shared by every target.
        record : bool
            Keep the joint angles of every step.

        Returns
        -------
        BatchReachResult
        """
        model = self.direction_model
        if model.n_inputs != model.n_dof:
            raise InvalidInputError(f"reach_batch needs a model that moves the joints it reads, got {model!r}")
        targets = as_float_array(targets, "targets", shape=(None, model.target_dim))
        q0 = as_rows(q0, "q0", targets.shape[0], model.n_dof)
        return self._run(targets, q0, record)

    def _run(self, targets: np.ndarray, q0: np.ndarray, record: bool) -> BatchReachResult:
        break_series = getattr(self.direction_model, "break_series", None)
        if break_series is None:
            return self._run_together(targets, q0, record)
        parts = []  # a model that learns while it moves: one reach after the other, each learning from those before
        for i in range(targets.shape[0]):
            break_series()
            parts.append(self._run_together(targets[i : i + 1], q0[i : i + 1], record))
        break_series()
        return BatchReachResult.concatenate(parts)

    def _run_together(self, targets: np.ndarray, q0: np.ndarray, record: bool) -> BatchReachResult:
        p = self.params
        n, dof = q0.shape
        state = LoopState.at_rest(np.clip(q0, self.lower, self.upper))
        distance = np.full((n, p.max_steps + 1), np.nan)
        q_hist = np.full((n, p.max_steps + 1, dof), np.nan) if record else None
        steps = np.zeros(n, dtype=np.int64)
        status = np.full(n, MAX_STEPS, dtype=object)
        best = np.full(n, np.inf)
        best_at = np.zeros(n, dtype=np.int64)
        active = np.arange(n)
        q_final = state.q.copy()
        for t in range(p.max_steps + 1):
            rows = state.rows(active)
            direction, d = self.direction_model.direction(rows.q, targets[active])
            distance[active, t] = d
            if record:
                q_hist[active, t] = rows.q
            improved = d < best[active] - p.stall_distance
            best[active] = np.where(improved, d, best[active])
            best_at[active] = np.where(improved, t, best_at[active])
            done_reached = d < p.tolerance
            done_stalled = ~done_reached & (t - best_at[active] >= p.stall_steps)
            done = done_reached | done_stalled | (t == p.max_steps)
            if done.any():
                ended = active[done]
                steps[ended] = t
                status[active[done_reached]] = REACHED
                status[active[done_stalled]] = STALLED
                q_final[ended] = rows.q[done]
                keep = ~done
                active, direction, d = active[keep], direction[keep], d[keep]
                rows = rows.rows(keep)
                if not active.size:
                    break
            self.advance(rows, direction, d)
            state.set_rows(active, rows)
        residual = distance[np.arange(n), steps]
        return BatchReachResult(
            reached=status == REACHED,
            steps=steps,
            residual=residual,
            status=status.astype(str),
            q_final=q_final,
            distance=distance,
            q=q_hist,
            dt=p.dt,
            direction=self.direction_model.name,
        )


def advance_rows(state: LoopState, direction, distance, params, lower, upper) -> None:
    """One control step of ``state`` along ``direction`` with the gain of ``distance`` (in place).

    :meth:`SensoryMotorLoop.advance` for rows that may have limits and time scales of their own
    (the fingers of a character, stepped together).

    Parameters
    ----------
    state : LoopState
        ``n`` rows.
    direction : ndarray of shape (n, n_dof)
    distance : ndarray of shape (n,)
    params : LoopParameters or RowParameters
        The parameters of every row, or of each row.
    lower, upper : ndarray of shape (n_dof,) or (n, n_dof)
        Joint limits [rad].
    """
    speed = gain(distance, state.steps * params.dt, params)
    if params.sensitivity > 0:
        speed = speed * _speed_factor(state, distance, params.sensitivity)
    q_before = state.q
    state.q, state.w, state.v = advance(state.q, state.w, state.v, direction, speed, lower, upper, params)
    state.steps = state.steps + 1
    if params.sensitivity > 0:
        moved = state.q - q_before
        state.seen = np.empty((distance.shape[0], 2))
        state.seen[:, 0], state.seen[:, 1] = distance, np.sqrt(np.einsum("ni,ni->n", moved, moved))


def advance(q, w, v, direction, speed, lower, upper, params: LoopParameters):
    """One control step (items 1, 3 and 4 of the module docstring), for checked rows.

    Parameters
    ----------
    q, w, v : ndarray of shape (n, n_dof)
        Joint angles [rad], first filter stage and joint velocity [rad/s].
    direction : ndarray of shape (n, n_dof)
        Raw direction (need not be normalised).
    speed : ndarray of shape (n,)
        Gain, the commanded joint speed [rad/s].
    lower, upper : ndarray of shape (n_dof,) or (n, n_dof)
        Joint limits [rad].
    params : LoopParameters or RowParameters

    Returns
    -------
    q, w, v : new arrays of shape (n, n_dof)
    """
    if params.limit_avoidance > 0:
        direction = direction + params.limit_avoidance * _towards_the_middle(direction, q, lower, upper)
    u = speed[:, None] * limit_and_normalise(direction, q, lower, upper, params.limit_margin)
    alpha = params.alpha
    w = w + alpha * (u - w)
    v = v + alpha * (w - v)
    q_new = q + v * params.dt
    clipped = (q_new < lower) | (q_new > upper)
    w = np.where(clipped, 0.0, w)
    v = np.where(clipped, 0.0, v)
    return np.minimum(np.maximum(q_new, lower), upper), w, v  # np.clip, without its per-call overhead


def _towards_the_middle(direction: np.ndarray, q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """The joint-limit avoidance term for a unit ``direction``: ``-s**3 * |direction|``, shape (n, n_dof).

    ``s = (q - middle) / half range`` in [-1, 1]; scaled by the direction's length so that a
    zero direction (rest) stays zero and the term's weight is relative to a unit direction.
    """
    middle, half = (upper + lower) / 2.0, (upper - lower) / 2.0
    s = (q - middle) / np.where(half > 0, half, 1.0)
    length = np.sqrt(np.einsum("ni,ni->n", direction, direction))
    return -(s ** 3) * length[:, None]


def limit_and_normalise(direction: np.ndarray, q: np.ndarray, lower: np.ndarray, upper: np.ndarray, margin: float) -> np.ndarray:
    """Slow components heading into a near joint limit (smoothstep over ``margin``), then scale rows to unit length.

    The rescaling to unit length is limited to a factor ``1 / _KEEP``: when
    nearly all of the motion heads into limits, the command fades to zero
    instead of pushing the blocked joints at full speed.  Zero rows stay zero.
    With ``margin == 0`` a component is removed only when its joint is at the limit.
    """
    room = np.where(direction > 0, upper - q, q - lower)
    if margin > 0:
        x = np.minimum(np.maximum(room / margin, 0.0), 1.0)
        factor = x * x * (3.0 - 2.0 * x)
    else:
        factor = (room > 0).astype(np.float64)
    before = np.sqrt(np.einsum("ni,ni->n", direction, direction))
    direction = direction * factor
    after = np.sqrt(np.einsum("ni,ni->n", direction, direction))
    norm = np.maximum(after, _KEEP * before)
    safe = np.where(norm > 1e-12, norm, 1.0)
    return np.where((norm > 1e-12)[:, None], direction / safe[:, None], 0.0)


#: Least share of the direction's length that is rescaled to unit length (see ``limit_and_normalise``).
_KEEP = 0.3

#: Bounds of the speed factor ``sensitivity / closing rate`` (see the module docstring).
SPEED_FACTOR_RANGE = (0.4, 1.6)
#: Share of a new observation in the running estimate of the closing rate (an exponential average over a few steps).
CLOSING_RATE_SMOOTHING = 0.3
#: A step shorter than this [rad] says too little about the closing rate to update it.
_SHORTEST_OBSERVED_STEP = 1e-4


def _speed_factor(state: LoopState, distance: np.ndarray, sensitivity: float) -> np.ndarray:
    """Update ``state.closing_rate`` with the last step's observed one; the gain's factor ``sensitivity / closing rate``."""
    last_distance, last_step = state.seen[:, 0], state.seen[:, 1]
    observed = np.isfinite(last_distance) & (last_step > _SHORTEST_OBSERVED_STEP)
    if observed.any():
        seen = (last_distance[observed] - distance[observed]) / last_step[observed]
        before = state.closing_rate[observed]
        state.closing_rate = state.closing_rate.copy()
        state.closing_rate[observed] = np.where(np.isfinite(before), before + CLOSING_RATE_SMOOTHING * (seen - before),
                                                seen)
    lo, hi = SPEED_FACTOR_RANGE
    rate = np.where(np.isfinite(state.closing_rate), state.closing_rate, sensitivity)
    factor = np.minimum(np.maximum(sensitivity / np.maximum(rate, sensitivity / hi), lo), hi)  # np.clip, faster
    # a distance that hardly closes says the direction is poor (an obstacle, a stop), not that the posture is slow:
    # below sensitivity / hi the factor falls back to 1 at a closing rate of 0
    weak = np.minimum(np.maximum(rate * hi / sensitivity, 0.0), 1.0)
    return np.where(rate < sensitivity / hi, 1.0 + (hi - 1.0) * weak, factor)
