"""ASMM, the Adaptive Sensory-Motor Model (paper sections 5.2-5.3, figure 2).

The same loop as GSMM, but the direction is the learned map of equation 2,
``dq = f(q, da)`` with ``da = (a_c - a) / |a_c - a|`` the unit direction
towards the target in the sensory space, estimated by the GRNN memory.
Only the chain's observed end point is used: no Jacobian, no model.
"""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInputError
from ..memory import GRNNRegressor
from .learned_map import ASMMMap
from .loop import LoopParameters, SensoryMotorLoop

__all__ = ["ASMM"]


class ASMM(SensoryMotorLoop):
    """The sensory-motor loop driven by a learned map.

    Parameters
    ----------
    chain : chain
        Anything with ``n_dof``, ``lower``, ``upper`` and a batched ``forward``.
    model : ASMMMap or GRNNRegressor
        The learned map; a regressor must take ``n_dof + 3`` inputs ``[q, da]``
        and give ``n_dof`` outputs.
    params : LoopParameters, optional
    """

    def __init__(self, chain, model, params: LoopParameters | None = None):
        super().__init__(chain, params)
        if isinstance(model, ASMMMap):
            if model.n_dof != chain.n_dof:
                raise InvalidInputError(f"model must be learned for {chain.n_dof} joints, got a map of {model.n_dof}")
            if not (np.allclose(model.lower, chain.lower) and np.allclose(model.upper, chain.upper)):
                raise InvalidInputError(
                    f"model must be learned within the joint limits of {getattr(chain, 'name', 'the chain')!r}, "
                    f"got a map of {model.chain_name!r} learned within other limits"
                )
            model = model.regressor()
        if not isinstance(model, GRNNRegressor) or not hasattr(model, "n_features_in_"):
            raise InvalidInputError(f"model must be an ASMMMap or a fitted GRNNRegressor, got {model!r}")
        if model.n_features_in_ != chain.n_dof + 3:
            raise InvalidInputError(
                f"model must take {chain.n_dof + 3} inputs [q, da], got {model.n_features_in_}"
            )
        self.model = model

    def _direction(self, q, end_point, target, aux):
        delta = target - end_point
        da = delta / np.linalg.norm(delta, axis=1, keepdims=True)
        return self.model.predict(np.hstack([q, da]))
