"""The closed sensory-motor loop shared by GSMM and ASMM (paper sections 4 and 5).

At every control step of length ``dt`` the loop observes the end point
``a = M(q)``, compares it with the target ``a_c`` and moves the joints:

1. **Direction.**  A unit vector in joint space that should bring ``a``
   towards ``a_c``: the normalised negative gradient of
   ``E = |M(q) - a_c|^2`` for GSMM (equation 1), the learned map
   ``f(q, da)`` for ASMM (equation 2).  Components that would push a joint
   further into a limit it already touches are removed, and the rest is
   normalised again: the loop moves *within the joint limits*.
2. **Gain.**  The speed command is ``u = g(d) * direction`` [rad/s], with the
   sigmoid-shaped gain of the distance ``d = sqrt(E)`` [m]::

       g(d) = max_speed * d**2 / (d**2 + half_distance**2)

   ``g`` is nearly constant far from the target and falls steeply towards
   zero as ``d`` goes to zero (a Hill function of order 2, sigmoid in ``d``),
   which damps the approach and stops the loop from chattering.
3. **Second-order filter.**  The joint velocity ``v`` follows ``u`` through a
   critically damped second-order low-pass filter, two equal first-order
   stages of time constant ``tau``::

       w += alpha (u - w);   v += alpha (w - v);   alpha = 1 - exp(-dt / tau)

   so a reach from rest accelerates smoothly and the end-point speed has a
   single, bell-shaped peak.
4. **Integration within limits.**  ``q += v dt``, clipped to the joint
   limits; the filter states of a clipped joint are zeroed.

A trial ends when ``d < tolerance`` (*reached*), when the best distance has
not improved by ``stall_distance`` over ``stall_steps`` steps (*stalled*, a
local minimum), or after ``max_steps`` steps.
"""

from __future__ import annotations

import abc
from dataclasses import asdict, dataclass, fields

import numpy as np

from .._validation import as_float_array, check_int, check_nonnegative, check_positive
from ..errors import InvalidInputError

__all__ = ["LoopParameters", "ReachResult", "BatchReachResult", "SensoryMotorLoop", "gain"]

REACHED, STALLED, MAX_STEPS = "reached", "stalled", "max_steps"


@dataclass(frozen=True)
class LoopParameters:
    """Settings of the sensory-motor loop.

    Parameters
    ----------
    dt : float
        Control period [s].
    max_speed : float
        Saturation of the gain, the joint speed far from the target [rad/s].
    half_distance : float
        Distance at which the gain is half its maximum [m].
    tau : float
        Time constant of each stage of the second-order filter [s].
    tolerance : float
        A target is reached when the end point is nearer than this [m].
    max_steps : int
        Longest trial [steps].
    stall_steps : int
        Window of the stall test [steps].
    stall_distance : float
        Least improvement of the best distance over the window [m].
    """

    dt: float = 0.02
    max_speed: float = 3.0
    half_distance: float = 0.1
    tau: float = 0.05
    tolerance: float = 0.05
    max_steps: int = 400
    stall_steps: int = 50
    stall_distance: float = 0.002

    def __post_init__(self):
        for name in ("dt", "max_speed", "half_distance", "tau"):
            check_positive(getattr(self, name), name)
        check_nonnegative(self.tolerance, "tolerance")
        check_nonnegative(self.stall_distance, "stall_distance")
        check_int(self.max_steps, "max_steps", minimum=1)
        check_int(self.stall_steps, "stall_steps", minimum=1)

    def replace(self, **changes) -> "LoopParameters":
        """A copy with some fields changed."""
        unknown = set(changes) - {f.name for f in fields(self)}
        if unknown:
            raise InvalidInputError(f"unknown loop parameter(s) {sorted(unknown)}, expected some of {[f.name for f in fields(self)]}")
        return LoopParameters(**{**asdict(self), **changes})

    @property
    def alpha(self) -> float:
        """Smoothing factor of each filter stage, ``1 - exp(-dt / tau)``."""
        return float(1.0 - np.exp(-self.dt / self.tau))


def gain(distance, params: LoopParameters) -> np.ndarray:
    """The sigmoid-shaped gain ``g(d) = max_speed d^2 / (d^2 + half_distance^2)`` [rad/s].

    Parameters
    ----------
    distance : array_like
        Distances to the target [m], >= 0.
    params : LoopParameters

    Examples
    --------
    >>> float(gain(0.1, LoopParameters(max_speed=2.0, half_distance=0.1)))
    1.0
    """
    d2 = np.square(distance)
    return params.max_speed * d2 / (d2 + params.half_distance**2)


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
    """

    reached: bool
    steps: int
    residual: float
    status: str
    q: np.ndarray
    distance: np.ndarray
    dt: float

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
    """

    reached: np.ndarray
    steps: np.ndarray
    residual: np.ndarray
    status: np.ndarray
    q_final: np.ndarray
    distance: np.ndarray
    q: np.ndarray | None
    dt: float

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
        )


class SensoryMotorLoop(abc.ABC):
    """The closed loop of section 4; subclasses say where the direction comes from.

    Parameters
    ----------
    chain : chain
        Anything with ``n_dof``, ``lower``, ``upper`` and ``forward``.
    params : LoopParameters, optional
    """

    def __init__(self, chain, params: LoopParameters | None = None):
        self.chain = chain
        self.params = LoopParameters() if params is None else params
        if not isinstance(self.params, LoopParameters):
            raise InvalidInputError(f"params must be a LoopParameters, got {params!r}")

    @abc.abstractmethod
    def _direction(self, q: np.ndarray, end_point: np.ndarray, target: np.ndarray, aux) -> np.ndarray:
        """Joint-space direction of shape (n, n_dof) for checked arrays q (n, n_dof), end_point and target (n, 3).

        ``aux`` is what :meth:`_observe` returned beside the end points, for the same rows.
        The direction need not be normalised; the loop projects and normalises it.
        """

    def _observe(self, q: np.ndarray):
        """End points (n, 3) for checked q (n, n_dof), and an optional array of n rows for :meth:`_direction`."""
        return self.chain.forward(q), None

    # ------------------------------------------------------------------ public
    def reach(self, target, q0, record: bool = True) -> ReachResult:
        """Drive the chain from rest at ``q0`` to ``target``.

        Parameters
        ----------
        target : array_like of shape (3,)
            Target end-point position [m].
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
        target = as_float_array(target, "target", shape=(3,))
        q0 = as_float_array(q0, "q0", shape=(self.chain.n_dof,))
        return self.reach_batch(target[None], q0[None], record=True).trial(0)

    def reach_batch(self, targets, q0, record: bool = False) -> BatchReachResult:
        """Run independent reaches from rest, all in one batched loop.

        Parameters
        ----------
        targets : array_like of shape (n, 3)
            Target positions [m].
        q0 : array_like of shape (n, n_dof)
            Initial joint angles [rad], clipped to the limits.
        record : bool
            Keep the joint angles of every step.

        Returns
        -------
        BatchReachResult
        """
        targets = as_float_array(targets, "targets", shape=(None, 3))
        q0 = as_float_array(q0, "q0", shape=(targets.shape[0], self.chain.n_dof))
        return self._run(targets, q0, record)

    # ------------------------------------------------------------------ kernel
    def _run(self, targets: np.ndarray, q0: np.ndarray, record: bool) -> BatchReachResult:
        p = self.params
        n, dof = q0.shape
        lower, upper = self.chain.lower, self.chain.upper
        alpha = p.alpha
        q = np.clip(q0, lower, upper)
        w = np.zeros_like(q)  # first filter stage
        v = np.zeros_like(q)  # joint velocity [rad/s]
        distance = np.full((n, p.max_steps + 1), np.nan)
        q_hist = np.full((n, p.max_steps + 1, dof), np.nan) if record else None
        steps = np.zeros(n, dtype=np.int64)
        status = np.full(n, MAX_STEPS, dtype=object)
        best = np.full(n, np.inf)
        best_at = np.zeros(n, dtype=np.int64)
        active = np.arange(n)
        q_final = q.copy()
        for t in range(p.max_steps + 1):
            qa = q[active]
            a, aux = self._observe(qa)
            err = targets[active] - a
            d = np.sqrt(np.einsum("ni,ni->n", err, err))
            distance[active, t] = d
            if record:
                q_hist[active, t] = qa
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
                q_final[ended] = qa[done]
                keep = ~done
                active, qa, a, d = active[keep], qa[keep], a[keep], d[keep]
                aux = None if aux is None else aux[keep]
                if not active.size:
                    break
            direction = self._direction(qa, a, targets[active], aux)
            direction = _project_and_normalise(direction, qa, lower, upper)
            u = gain(d, p)[:, None] * direction
            wa = w[active]
            va = v[active]
            wa += alpha * (u - wa)
            va += alpha * (wa - va)
            q_new = qa + va * p.dt
            clipped = (q_new < lower) | (q_new > upper)
            q_new = np.clip(q_new, lower, upper)
            wa[clipped] = 0.0
            va[clipped] = 0.0
            q[active], w[active], v[active] = q_new, wa, va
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
        )


def _project_and_normalise(direction: np.ndarray, q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Remove components pushing into an active joint limit, then scale rows to unit length (zero rows stay zero)."""
    blocked = ((q <= lower) & (direction < 0)) | ((q >= upper) & (direction > 0))
    direction = np.where(blocked, 0.0, direction)
    norm = np.sqrt(np.einsum("ni,ni->n", direction, direction))
    safe = np.where(norm > 1e-12, norm, 1.0)
    return np.where((norm > 1e-12)[:, None], direction / safe[:, None], 0.0)
