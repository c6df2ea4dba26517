"""A parametric learner of the ASMM map, for the comparison of paper section 5.1.

Section 5.1 argues for non-parametric learning (the GRNN, whose samples each
act only near themselves) over parametric learning (a multi-layer perceptron,
whose weights are shared by the whole domain) but measures neither.  Here a
scikit-learn :class:`~sklearn.neural_network.MLPRegressor` learns the same map
``dq = f(q, da)`` from exactly the samples the GRNN stores, and drives the
same loop (:class:`~asmm.control.direction.LearnedDirection` takes any fitted
regressor); :class:`OnlineMLP` keeps training it on the stream of samples an
online GRNN memory stores (:mod:`asmm.control.online`).
"""

from __future__ import annotations

import time
import warnings

import numpy as np
from sklearn.exceptions import ConvergenceWarning
from sklearn.neural_network import MLPRegressor
from threadpoolctl import threadpool_limits

from ..errors import InvalidInputError
from ..validation import check_int

__all__ = ["MLP_HIDDEN", "fit_mlp", "OnlineMLP", "LEARNERS"]

#: The learners of the experiments: the paper's GRNN and the parametric baseline.
LEARNERS = ("grnn", "mlp")
#: Hidden layers of the perceptron (two of 64 units; 128 gave no fewer failures on the arm at N = 20,000).
MLP_HIDDEN = (64, 64)
#: Most passes over the samples (early stopping on a tenth held out usually ends it before).
MLP_MAX_ITER = 200


def fit_mlp(X, y, seed: int = 0) -> tuple[MLPRegressor, float]:
    """Train a perceptron on the samples ``(X, y)`` of a memory.

    Parameters
    ----------
    X : ndarray of shape (n, n_dof + 3)
        ``[q, da]`` [rad, unitless].
    y : ndarray of shape (n, n_dof)
        Unit joint changes ``d_i``.
    seed : int
        Seed of the weights' initialisation and of the held-out split.

    Returns
    -------
    model : MLPRegressor
        Fitted (Adam, early stopping on 10 % of the samples).
    seconds : float
        Wall-clock training time [s], with one BLAS thread (as the GRNN's insertion, and so that
        the weights do not depend on the machine's threads).
    """
    check_int(seed, "seed", minimum=0)
    model = MLPRegressor(hidden_layer_sizes=MLP_HIDDEN, max_iter=MLP_MAX_ITER, early_stopping=True, random_state=seed)
    started = time.perf_counter()
    with warnings.catch_warnings(), threadpool_limits(1):
        warnings.simplefilter("ignore", ConvergenceWarning)
        model.fit(X, y)
    return model, time.perf_counter() - started


class OnlineMLP:
    """Keep training a fitted perceptron on a stream of samples (a listener of an online memory).

    Every ``batch`` samples received, the perceptron takes ``passes`` steps of
    :meth:`~sklearn.neural_network.MLPRegressor.partial_fit` on them, mixed with ``replay``
    times as many samples drawn at random from ``memory`` (the samples the GRNN holds now):
    without them, a stream of samples along a few reaches pulls the whole map towards them
    (the global effect of a local change of section 5.1).

    Parameters
    ----------
    model : MLPRegressor
        Fitted; changed in place (its early stopping is turned off: every update trains it).
    batch : int
        Samples per update.
    passes : int
        ``partial_fit`` calls per update.
    memory : GRNNRegressor, optional
        Where replayed samples are drawn from (needed when ``replay > 0``).
    replay : int
        Replayed samples per new sample.
    seed : int
        Seed of the replay draws.

    Attributes
    ----------
    seconds : float
        Time spent training [s].
    received : int
    """

    def __init__(self, model: MLPRegressor, batch: int = 32, passes: int = 1, memory=None, replay: int = 0, seed: int = 0):
        self.model = model
        self.replay = check_int(replay, "replay", minimum=0)
        if self.replay and memory is None:
            raise InvalidInputError("replay needs the memory to draw samples from")
        self.memory = memory
        self._rng = np.random.default_rng(seed)
        if model.early_stopping:
            model.set_params(early_stopping=False)
            if getattr(model, "best_loss_", None) is None:  # kept only without early stopping; partial_fit reads it
                model.best_loss_ = float(np.min(model.loss_curve_))
        self.batch = check_int(batch, "batch", minimum=1)
        self.passes = check_int(passes, "passes", minimum=1)
        self._x, self._d = [], []
        self.seconds = 0.0
        self.received = 0

    def __call__(self, x: np.ndarray, d: np.ndarray) -> None:
        self._x.append(x)
        self._d.append(d)
        self.received += 1
        if len(self._x) >= self.batch:
            started = time.perf_counter()
            X, Y = np.array(self._x), np.array(self._d)
            if self.replay:
                stored_x, stored_d = self.memory.stored_samples()
                pick = self._rng.integers(0, stored_x.shape[0], size=self.replay * X.shape[0])
                X, Y = np.vstack([X, stored_x[pick]]), np.vstack([Y, stored_d[pick]])
            for _ in range(self.passes):
                self.model.partial_fit(X, Y)
            self._x, self._d = [], []
            self.seconds += time.perf_counter() - started
