"""GSMM, the Gradient Sensory-Motor Model (paper section 4, equation 1).

The direction is the normalised negative gradient of
``E(q) = (M(q) - a_c)^T (M(q) - a_c)``::

    -grad_q E / |grad_q E| = J(q)^T (a_c - M(q)) / |J(q)^T (a_c - M(q))|

with ``J = dM/dq`` the analytic Jacobian of the chain.
"""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInputError
from .loop import LoopParameters, SensoryMotorLoop

__all__ = ["GSMM"]


class GSMM(SensoryMotorLoop):
    """The sensory-motor loop driven by the true gradient.

    Parameters
    ----------
    chain : KinematicChain
        A chain with an analytic Jacobian.
    params : LoopParameters, optional

    Raises
    ------
    InvalidInputError
        If the chain has no Jacobian (use :class:`asmm.control.ASMM`).

    Examples
    --------
    >>> from asmm import human_arm
    >>> arm = human_arm()
    >>> q_goal = np.radians([40, 20, 0, 60, 0, 0, 0])
    >>> result = GSMM(arm).reach(arm.forward(q_goal), np.zeros(7))
    >>> result.reached
    True
    """

    def __init__(self, chain, params: LoopParameters | None = None):
        if not getattr(chain, "has_jacobian", False):
            raise InvalidInputError(
                f"GSMM needs a chain with an analytic Jacobian, got {type(chain).__name__}; use ASMM for black-box chains"
            )
        super().__init__(chain, params)

    def _observe(self, q):
        jac, end = self.chain._jacobian_and_end(q)
        return end, jac

    def _direction(self, q, end_point, target, jac):
        return np.einsum("nij,ni->nj", jac, target - end_point)
