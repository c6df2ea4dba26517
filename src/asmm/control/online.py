"""Online learning of an ASMM map: the memory keeps learning while the loop moves.

ASMM (Adaptive Sensory-Motor Model, paper section 5) drives the loop with a map
``dq = f(q, da)`` held by a GRNN (General Regression Neural Network) memory.
The paper grows that memory offline, from random probes (section 5.3); here
every control step of the loop is a candidate sample as well:

* at step ``t`` the loop reads the joint angles ``q_t`` and the sensed end
  point ``a_t``, wants the unit sensory direction ``da_t`` towards its target,
  and the memory answers ``f(q_t, da_t)`` from its ``k`` nearest samples (its
  *voters*);
* at step ``t + 1`` the change actually made is observed: the unit joint
  change ``d = (q_{t+1} - q_t) / |q_{t+1} - q_t|`` (after the loop's filter and
  limits) and the unit sensory change ``da_obs = (a_{t+1} - a_t) / |a_{t+1} - a_t|``.
  ``([q_t, da_obs], d)`` is a true fact of the body as it is now, whatever the
  memory believed.

**Storing (the novelty rule).**  ``novelty="sensory"`` (the default): the step
itself is the probe of the paper's sensory test, and the candidate is stored
when the observed change misses the wanted one, ``|da_obs - da_t| > epsilon``
(no extra probe of the chain, which a moving body cannot make).
``novelty="joint"`` is the paper's step 4: the candidate is stored when the
memory's estimate at its own input misses its joint change,
``|f(q_t, da_obs) - d| > epsilon`` (one more query of the memory per step; on a
redundant arm nearly every step is stored, see :mod:`asmm.control.learning`).

**Forgetting (contradiction).**  When the observed change misses the wanted
one by more than ``contradiction``, the memory's voters were wrong about this
body here: they claimed that their joint changes give ``da_t`` from about
``q_t``, and their weighted mean gave ``da_obs`` instead.  The ``forget``
voters nearest to ``[q_t, da_t]`` (those with the most weight) are forgotten,
and the new sample takes their place.  Without this a changed body is outvoted:
one new sample among ``k = 40`` old neighbours moves the estimate by a
fortieth.  The memory never shrinks below ``min_samples``.

A step too short to show a direction (``|dq| < min_step`` or an end point that
did not move) is no sample; a jump longer than ``max_step`` (the loop put
somewhere else) ends the series of observations.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass

import numpy as np

from ..errors import InvalidInputError
from ..memory import GRNNRegressor, nadaraya_watson
from ..validation import check_int, check_nonnegative, check_positive
from .direction import LearnedDirection

__all__ = ["OnlineLearning", "OnlineDirection", "ONLINE_NOVELTY"]

#: The novelty tests of online learning.
ONLINE_NOVELTY = ("sensory", "joint")


@dataclass(frozen=True)
class OnlineLearning:
    """Settings of online learning (see the module docstring).

    Parameters
    ----------
    epsilon : float
        Novelty threshold: with ``novelty="sensory"`` on ``|da_obs - da_t|`` (a chord between unit
        vectors, 0 to 2; 0.26 is a 15 deg miss), with ``"joint"`` on ``|f(q, da_obs) - d|``.
    novelty : "sensory" or "joint"
        The novelty test.
    contradiction : float
        Sensory miss ``|da_obs - da_t|`` above which the voters are contradicted and forgotten.
    forget : int
        Voters forgotten per contradiction (0: nothing is ever forgotten).
    min_samples : int
        The memory is never made smaller than this by forgetting.
    min_step : float
        Shortest joint change that counts as a sample [rad].
    max_step : float
        Longest joint change between two steps that counts as one control step [rad].
    """

    epsilon: float = 0.26
    novelty: str = "sensory"
    contradiction: float = 0.6
    forget: int = 1
    min_samples: int = 1000
    min_step: float = 1e-4
    max_step: float = 0.5

    def __post_init__(self):
        check_nonnegative(self.epsilon, "epsilon")
        if self.novelty not in ONLINE_NOVELTY:
            raise InvalidInputError(f"novelty must be one of {ONLINE_NOVELTY}, got {self.novelty!r}")
        check_nonnegative(self.contradiction, "contradiction")
        check_int(self.forget, "forget", minimum=0)
        check_int(self.min_samples, "min_samples", minimum=1)
        check_positive(self.min_step, "min_step")
        check_positive(self.max_step, "max_step")
        if self.max_step <= self.min_step:
            raise InvalidInputError(f"max_step must be > min_step={self.min_step}, got {self.max_step}")

    def as_dict(self) -> dict:
        return asdict(self)


class OnlineDirection(LearnedDirection):
    """The learned map's direction, learning from every step the loop takes with it.

    Each call of :meth:`direction` for one row first learns from the change
    since the previous call (the step the loop made), then answers for the new
    state.  Calls for several rows at once answer without learning (the rows of
    a batch are not one series).

    Parameters
    ----------
    chain : chain
        The body as sensed now: ``forward`` gives the sensed end point.
    model : ASMMMap or GRNNRegressor
        The memory to start from; a map gives a memory of its own, a regressor
        is changed in place.
    settings : OnlineLearning, optional
    driver : regressor, optional
        A fitted regressor with ``predict`` that gives the direction instead of the memory (the memory
        still decides what is stored and forgotten: a parametric learner fed the same stream of
        samples through :attr:`listeners`).

    Attributes
    ----------
    stats : dict
        ``observed`` (steps seen as samples), ``stored``, ``forgotten``,
        ``contradicted`` (steps whose voters were forgotten) and ``seconds`` spent learning.
    listeners : list of callable
        Each is called as ``listener(x, d)`` with every stored sample, ``x = [q, da_obs]`` of shape
        (n_dof + 3,) and ``d`` of shape (n_dof,) (another learner can be given the same stream).
    """

    def __init__(self, chain, model, settings: OnlineLearning | None = None, driver=None):
        super().__init__(chain, model)
        if driver is not None and not callable(getattr(driver, "predict", None)):
            raise InvalidInputError(f"driver must be a fitted regressor with predict, got {driver!r}")
        self.driver = driver
        if not isinstance(self.regressor, GRNNRegressor):
            raise InvalidInputError(f"online learning needs a GRNN memory (an ASMMMap or a GRNNRegressor), got {self.regressor!r}")
        self.settings = OnlineLearning() if settings is None else settings
        if not isinstance(self.settings, OnlineLearning):
            raise InvalidInputError(f"settings must be an OnlineLearning, got {settings!r}")
        self.name = f"learned map, online (N={self.regressor.n_samples_fit_})" if driver is None else \
            f"learned map ({type(driver).__name__}), online"
        self.learning = True
        self.listeners = []
        self.stats = {"observed": 0, "stored": 0, "forgotten": 0, "contradicted": 0, "seconds": 0.0}
        self._pending = None  # (q_t, a_t, da_t, voters_t) of the last one-row call

    def break_series(self) -> None:
        """Forget the last state seen: the next call starts a new series (a new reach from elsewhere)."""
        self._pending = None

    def frozen(self) -> LearnedDirection:
        """A direction over the same memory that does not learn (for a dry run)."""
        return LearnedDirection(self.chain, self.regressor)

    def evaluate(self, q, target):
        memory = self.regressor
        end = self.chain.forward(q)
        if q.shape[0] == 1 and self.learning and self._pending is not None:
            started = time.perf_counter()
            self._learn(q[0], end[0])
            self.stats["seconds"] += time.perf_counter() - started
        delta = target - end
        distance = np.sqrt(np.einsum("ni,ni->n", delta, delta))
        out = np.zeros_like(q)
        ok = distance > 1e-12
        voters = None
        da = np.zeros_like(delta)
        if ok.any():
            da[ok] = delta[ok] / distance[ok, None]
            x = np.hstack([q[ok], da[ok]])
            sq, idx = memory.kneighbors(x)
            if self.driver is None:
                out[ok] = nadaraya_watson(sq, memory.stored_y_.take(idx, axis=0), memory.bandwidth)
            else:
                out[ok] = np.asarray(self.driver.predict(x), dtype=np.float64).reshape(-1, self.n_dof)
            voters = idx
        if q.shape[0] == 1 and self.learning:
            self._pending = (q[0].copy(), end[0].copy(), da[0].copy(), None if voters is None else voters[0].copy())
        return out, distance

    def _learn(self, q_now: np.ndarray, a_now: np.ndarray) -> None:
        """Learn from the step from the pending state to ``(q_now, a_now)``."""
        s, memory = self.settings, self.regressor
        q, a, wanted, voters = self._pending
        dq = q_now - q
        size = float(np.sqrt(dq @ dq))
        if size > s.max_step:
            self._pending = None
            return
        moved = a_now - a
        length = float(np.sqrt(moved @ moved))
        if size < s.min_step or length < 1e-12:
            return
        d = dq / size
        seen = moved / length
        x = np.r_[q, seen]
        self.stats["observed"] += 1
        aimed = voters is not None
        miss = float(np.linalg.norm(seen - wanted)) if aimed else np.inf
        if s.novelty == "sensory":
            novel = miss > s.epsilon
        else:
            novel = bool(np.linalg.norm(memory.predict(x[None])[0] - d) > s.epsilon)
        if aimed and miss > s.contradiction and s.forget:
            room = memory.n_samples_fit_ - s.min_samples
            if room > 0:
                gone = memory.remove(voters[: min(s.forget, room)])
                self.stats["forgotten"] += gone
                self.stats["contradicted"] += 1
        if novel:
            memory.partial_fit(x[None], d[None])
            self.stats["stored"] += 1
            for listener in self.listeners:
                listener(x, d)
