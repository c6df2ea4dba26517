"""ASMM, the Adaptive Sensory-Motor Model (paper sections 5.2-5.3, figure 2).

The same loop as GSMM, but the direction is the learned map of equation 2,
``dq = f(q, da)`` with ``da = (a_c - a) / |a_c - a|`` the unit direction
towards the target in the sensory space, estimated by the GRNN memory
(:class:`~asmm.control.direction.LearnedDirection`).  Only the chain's
observed end point is used: no Jacobian, no model.

With ``online`` settings (:mod:`asmm.control.online`; off by default, as in
the paper) the memory also learns from every step the loop takes, and
forgets what a newer observation contradicts: reaches then run one after
the other, each learning from those before it.
"""

from __future__ import annotations


from .direction import LearnedDirection
from .loop import SensoryMotorLoop
from .online import OnlineDirection, OnlineLearning
from .settings import LoopParameters

__all__ = ["ASMM"]


class ASMM(SensoryMotorLoop):
    """The sensory-motor loop driven by a learned map.

    Parameters
    ----------
    chain : chain
        Anything with ``n_dof``, ``lower``, ``upper`` and a batched ``forward``.
    model : ASMMMap, GRNNRegressor or regressor
        The learned map; a regressor must take ``n_dof + 3`` inputs ``[q, da]``
        and give ``n_dof`` outputs (any fitted regressor with ``predict`` when not learning online).
    params : LoopParameters, optional
    online : OnlineLearning, optional
        Learn while moving (a GRNN memory only; a regressor given is changed in place).
        None (the default) leaves the memory as it is.

    Attributes
    ----------
    regressor : GRNNRegressor or regressor
        The memory that gives the direction.
    """

    def __init__(self, chain, model, params: LoopParameters | None = None, online: OnlineLearning | None = None):
        direction = LearnedDirection(chain, model) if online is None else OnlineDirection(chain, model, online)
        super().__init__(direction, params)
        self.chain = chain
        self.regressor = self.direction_model.regressor

    @property
    def online(self) -> OnlineLearning | None:
        """The online learning settings, None when the memory does not learn."""
        model = self.direction_model
        return model.settings if isinstance(model, OnlineDirection) else None

