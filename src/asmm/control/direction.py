"""Direction models: which way a loop moves the joints (the seam between a task and the loop).

The sensory-motor loop of paper section 4 needs, at every control step, a
unit vector in joint space that brings the task's error down, and the size of
that error.  Each *direction model* gives both through one public call::

    direction, distance = model.direction(q, target)   # (n, n_dof), (n,)

with ``q`` of shape (n, n_inputs) or (n_inputs,) and ``target`` of shape
(n, target_dim) or (target_dim,).  The loop (:mod:`asmm.control.loop`)
turns them into motion: gain, GO signal, filter, joint limits.  The models:

* :class:`JacobianGradient`: the true gradient of ``E = |M(q) - a_c|^2``
  from a chain's analytic Jacobian (GSMM, equation 1).
* :class:`FiniteDifferenceGradient`: the same gradient by central
  differences of a chain's forward map, for any black box.
* :class:`LearnedDirection`: the learned map ``dq = f(q, da)`` of
  equation 2, a GRNN memory (ASMM).
* :class:`AngleGradient`: the gradient of ``|q - q_c|^2``, the direct,
  angle-driven GSMM (a finger of the character).
* :class:`InternalModelGradient`: the gradient of an internal model of the
  body with the error the sensors see (GSMM on a changed body).

The character's own tasks (the palm normal of an arm, its natural posture,
the body kept out of the way) are models of :mod:`asmm.character`.

A new model subclasses :class:`DirectionModel` and fills :meth:`~DirectionModel.evaluate`;
:func:`gradient_model` picks the gradient of a chain (analytic where it has a
Jacobian, finite differences otherwise).
"""

from __future__ import annotations

import abc

import numpy as np

from ..errors import InvalidInputError
from ..memory import GRNNRegressor
from ..validation import as_points, as_rows, check_chain, check_positive
from .learned_map import ASMMMap

__all__ = [
    "DirectionModel",
    "JacobianGradient",
    "FiniteDifferenceGradient",
    "LearnedDirection",
    "AngleGradient",
    "InternalModelGradient",
    "gradient_model",
]


class DirectionModel(abc.ABC):
    """Which way to move: the error of a task and a joint direction that reduces it.

    Subclasses set the attributes and fill :meth:`evaluate`.

    Attributes
    ----------
    n_inputs : int
        Length of the ``q`` the model reads (the chain's joints).
    n_dof : int
        Length of the directions it gives: the coordinates the loop moves.
    target_dim : int
        Length of a target (3 for a point or a direction in space).
    lower, upper : ndarray of shape (n_dof,)
        Limits of the moved coordinates [rad] (may be infinite).
    name : str
        What the direction comes from, for reprs and results.
    """

    n_inputs: int
    n_dof: int
    target_dim: int
    lower: np.ndarray
    upper: np.ndarray
    name: str

    def direction(self, q, target) -> tuple[np.ndarray, np.ndarray]:
        """The unit joint direction that brings the error down, and the size of the error.

        Parameters
        ----------
        q : array_like of shape (n_inputs,) or (n, n_inputs)
            Joint angles [rad].
        target : array_like of shape (target_dim,) or (n, target_dim)
            The task's target; one target is shared by every row of ``q``.

        Returns
        -------
        direction : ndarray of shape (n_dof,) or (n, n_dof)
            Unit rows (zero where the error is zero or has no gradient).
        distance : float or ndarray of shape (n,)
            Size of the error (in the target's units, [m] for a position).

        Raises
        ------
        InvalidInputError
            On wrong shapes or non-finite values.
        """
        if _checked(q, (None, self.n_inputs)) and _checked(target, (q.shape[0], self.target_dim)):
            qa, single, goal = q, False, target  # the loops' own arrays: already in shape
        else:
            qa, single = as_points(q, "q", self.n_inputs)
            goal = as_rows(target, "target", qa.shape[0], self.target_dim)
        raw, distance = self.evaluate(qa, goal)
        norm = np.sqrt(np.einsum("ni,ni->n", raw, raw))
        ok = norm > 1e-12
        unit = np.where(ok[:, None], raw / np.where(ok, norm, 1.0)[:, None], 0.0)
        return (unit[0], float(distance[0])) if single else (unit, distance)

    @abc.abstractmethod
    def evaluate(self, q: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The model's kernel, called by :meth:`direction` with checked arrays.

        Parameters
        ----------
        q : ndarray of shape (n, n_inputs)
        target : ndarray of shape (n, target_dim)

        Returns
        -------
        direction : ndarray of shape (n, n_dof)
            Need not be normalised; a zero row means "no direction".
        distance : ndarray of shape (n,)
        """

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r})"


def _checked(value, shape) -> bool:
    """Whether ``value`` is already a finite float64 array of ``shape`` (None: any positive length)."""
    return (type(value) is np.ndarray and value.dtype == np.float64 and value.ndim == len(shape)
            and all(s is None or s == v for s, v in zip(shape, value.shape)) and value.shape[0] > 0
            and bool(np.isfinite(value).all()))


def _limits(chain) -> tuple[np.ndarray, np.ndarray]:
    return np.asarray(chain.lower, dtype=np.float64), np.asarray(chain.upper, dtype=np.float64)


class _PositionTask(DirectionModel):
    """Shared set-up of the models whose task is the position of a chain's end point."""

    target_dim = 3

    def __init__(self, chain):
        check_chain(chain)
        self.chain = chain
        self.n_inputs = self.n_dof = int(chain.n_dof)
        self.lower, self.upper = _limits(chain)

    def gradient_direction(self, end: np.ndarray, jac: np.ndarray, target: np.ndarray):
        """``J^T (a_c - M(q))`` (equation 1 up to its norm) and ``|a_c - M(q)|`` for end points (n, 3), Jacobians (n, 3, n_dof)."""
        err = target - end
        return np.einsum("nij,ni->nj", jac, err), np.sqrt(np.einsum("ni,ni->n", err, err))


class JacobianGradient(_PositionTask):
    """The true gradient of ``E = |M(q) - a_c|^2`` from the chain's analytic Jacobian (GSMM).

    Parameters
    ----------
    chain : chain
        Anything with ``n_dof``, ``lower``, ``upper``, a batched ``forward(q)``
        and a batched ``jacobian(q)`` of shape (n, 3, n_dof) [m/rad].  A chain
        with ``forward_and_jacobian(q)`` (as :class:`~asmm.kinematics.KinematicChain`)
        gets both from one pass.

    Raises
    ------
    InvalidInputError
        If the chain has no callable ``jacobian``, or it does not give arrays of shape (n, 3, n_dof).

    Examples
    --------
    >>> from asmm import human_arm
    >>> arm = human_arm()
    >>> direction, distance = JacobianGradient(arm).direction(np.zeros(7), arm.forward(np.full(7, 0.3)))
    >>> direction.shape, round(float(np.linalg.norm(direction)), 6)
    ((7,), 1.0)
    """

    name = "analytic gradient"

    def __init__(self, chain):
        super().__init__(chain)
        if not callable(getattr(chain, "jacobian", None)):
            raise InvalidInputError(f"chain must have a jacobian(q) method for an analytic gradient, got {chain!r}")
        both = getattr(chain, "forward_and_jacobian", None)
        self._both = both if callable(both) else self._forward_then_jacobian
        self.evaluate(0.5 * (self.lower + self.upper)[None], np.zeros((1, 3)))  # the chain's answers checked once

    def _forward_then_jacobian(self, q):
        return self.chain.forward(q), self.chain.jacobian(q)

    def evaluate(self, q, target):
        end, jac = self._both(q)
        end = np.asarray(end, dtype=np.float64)
        jac = np.asarray(jac, dtype=np.float64)
        if jac.shape != (q.shape[0], 3, self.n_dof) or end.shape != (q.shape[0], 3):
            raise InvalidInputError(
                f"chain.jacobian must give shape (n, 3, {self.n_dof}) and forward (n, 3) for q of shape "
                f"(n, {self.n_dof}), got {jac.shape} and {end.shape} for n={q.shape[0]}"
            )
        return self.gradient_direction(end, jac, target)


class FiniteDifferenceGradient(_PositionTask):
    """The gradient of ``E = |M(q) - a_c|^2`` by central differences of ``forward`` (any black box).

    Each step evaluates ``forward`` at ``q`` and at ``q +- step e_j`` for every
    joint ``j``, in one batched call of ``2 n_dof + 1`` rows per row of ``q``;
    near a joint limit the difference is taken on the side within the limits.

    Parameters
    ----------
    chain : chain
        Anything with ``n_dof``, ``lower``, ``upper`` and a batched ``forward(q)``.
    step : float
        Difference step [rad].

    Examples
    --------
    >>> from asmm import human_arm
    >>> arm, q, goal = human_arm(), np.full(7, 0.2), np.array([0.3, 0.3, 1.0])
    >>> fd = FiniteDifferenceGradient(arm).direction(q, goal)[0]
    >>> bool(np.allclose(fd, JacobianGradient(arm).direction(q, goal)[0], atol=1e-6))
    True
    """

    name = "finite-difference gradient"

    def __init__(self, chain, step: float = 1e-6):
        super().__init__(chain)
        self.step = check_positive(step, "step")

    def forward_and_jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """End points (n, 3) [m] and the Jacobian (n, 3, n_dof) [m/rad] by central differences, for checked ``q`` (n, n_dof)."""
        n, dof = q.shape
        eye = np.eye(dof) * self.step
        plus = np.minimum(q[:, None, :] + eye, self.upper)  # (n, dof, dof)
        minus = np.maximum(q[:, None, :] - eye, self.lower)
        rows = np.concatenate([q[:, None, :], plus, minus], axis=1).reshape(-1, dof)
        points = np.asarray(self.chain.forward(rows), dtype=np.float64).reshape(n, 2 * dof + 1, 3)
        width = np.einsum("njj->nj", plus - minus)  # (n, dof)
        jac = (points[:, 1 : dof + 1] - points[:, dof + 1 :]) / width[:, :, None]  # (n, dof, 3)
        return points[:, 0], jac.transpose(0, 2, 1)

    def evaluate(self, q, target):
        end, jac = self.forward_and_jacobian(q)
        return self.gradient_direction(end, jac, target)


class InternalModelGradient(_PositionTask):
    """The gradient of an internal model of the body, with the error the sensors see.

    The direction is ``J_m(q)^T (a_c - a)``: the Jacobian ``J_m`` of ``model`` (the body as it was
    known) and the end point ``a`` sensed on ``chain`` (the body as it is).  When the body changes,
    the model does not follow: GSMM with a model that cannot adapt.

    Parameters
    ----------
    chain : chain
        The body as sensed: ``forward`` and the joint limits.
    model : chain
        A chain with an analytic Jacobian and as many joints.

    Raises
    ------
    InvalidInputError
        If ``model`` has no Jacobian or another number of joints.
    """

    name = "internal-model gradient"

    def __init__(self, chain, model):
        super().__init__(chain)
        self.model = JacobianGradient(model)
        if self.model.n_dof != self.n_dof:
            raise InvalidInputError(f"model must have {self.n_dof} joints like the chain, got {self.model.n_dof}")

    def evaluate(self, q, target):
        end = np.asarray(self.chain.forward(q), dtype=np.float64)
        return self.gradient_direction(end, np.asarray(self.model.chain.jacobian(q), dtype=np.float64), target)


def gradient_model(chain, step: float = 1e-6) -> DirectionModel:
    """The gradient of a chain: :class:`JacobianGradient` when ``chain.has_jacobian``, else :class:`FiniteDifferenceGradient`."""
    if getattr(chain, "has_jacobian", False):
        return JacobianGradient(chain)
    return FiniteDifferenceGradient(chain, step)


class LearnedDirection(_PositionTask):
    """The learned map ``dq = f(q, da)`` (equation 2): ASMM's direction, with no Jacobian and no model of the chain.

    ``da = (a_c - M(q)) / |a_c - M(q)|`` is the unit direction towards the
    target in the sensory space; only the chain's observed end point is used.

    Parameters
    ----------
    chain : chain
        Anything with ``n_dof``, ``lower``, ``upper`` and a batched ``forward``.
    model : ASMMMap, GRNNRegressor or regressor
        The learned map; a regressor must be fitted, take ``n_dof + 3`` inputs
        ``[q, da]`` and give ``n_dof`` outputs.  Any fitted regressor with a
        ``predict`` of that shape will do (a parametric one such as scikit-learn's
        ``MLPRegressor``, for the comparison of paper section 5.1).

    Raises
    ------
    InvalidInputError
        If the map was learned for another number of joints, other joint limits, other joint names or
        on a chain of another name (the other arm, say).
    """

    def __init__(self, chain, model):
        super().__init__(chain)
        if isinstance(model, ASMMMap):
            if model.n_dof != self.n_dof:
                raise InvalidInputError(f"model must be learned for {self.n_dof} joints, got a map of {model.n_dof}")
            if not (np.allclose(model.lower, self.lower) and np.allclose(model.upper, self.upper)):
                raise InvalidInputError(
                    f"model must be learned within the joint limits of {getattr(chain, 'name', 'the chain')!r}, "
                    f"got a map of {model.chain_name!r} learned within other limits"
                )
            names = tuple(getattr(chain, "joint_names", ()) or ())
            if model.joint_names and names and model.joint_names != names:
                raise InvalidInputError(
                    f"model must be learned for the joints of {getattr(chain, 'name', 'the chain')!r} {list(names)}, "
                    f"got a map of {model.chain_name!r} for {list(model.joint_names)}"
                )
            reason = model.mismatch(chain)  # another chain of the same joints: the other arm, say
            if reason is not None:
                raise InvalidInputError(f"model must be a map of {getattr(chain, 'name', 'the chain')!r}: {reason}")
            model = model.regressor()
        if not callable(getattr(model, "predict", None)) or not hasattr(model, "n_features_in_"):
            raise InvalidInputError(f"model must be an ASMMMap, a fitted GRNNRegressor or a fitted regressor, got {model!r}")
        if model.n_features_in_ != self.n_dof + 3:
            raise InvalidInputError(f"model must take {self.n_dof + 3} inputs [q, da], got {model.n_features_in_}")
        self.regressor = model
        if isinstance(model, GRNNRegressor):
            self.name = f"learned map (N={model.n_samples_fit_})"
        else:
            self.name = f"learned map ({type(model).__name__})"

    def evaluate(self, q, target):
        delta = target - self.chain.forward(q)
        distance = np.sqrt(np.einsum("ni,ni->n", delta, delta))
        ok = distance > 1e-12
        if ok.all():  # (the usual case, without the masks)
            x = np.concatenate([q, delta / distance[:, None]], axis=1)
            return np.asarray(self.regressor.predict(x), dtype=np.float64).reshape(-1, self.n_dof), distance
        out = np.zeros_like(q)
        if ok.any():
            da = delta[ok] / distance[ok, None]
            out[ok] = np.asarray(self.regressor.predict(np.hstack([q[ok], da])), dtype=np.float64).reshape(-1, self.n_dof)
        return out, distance


class AngleGradient(DirectionModel):
    """The gradient of ``E = |q - q_c|^2``: the direct, angle-driven GSMM of a finger.

    The sensory space is the joint space itself, so the direction is ``q_c - q``.

    Parameters
    ----------
    chain : chain
        Anything with ``n_dof``, ``lower`` and ``upper``.
    """

    name = "joint-angle gradient"

    def __init__(self, chain):
        self.chain = chain
        self.n_inputs = self.n_dof = self.target_dim = int(chain.n_dof)
        self.lower, self.upper = _limits(chain)

    def evaluate(self, q, target):
        err = target - q
        return err, np.sqrt(np.einsum("ni,ni->n", err, err))
