"""Export to files other tools read: a :class:`~asmm.motion.Motion` as BVH (:func:`write_bvh`), a reach's
trajectory as CSV (:func:`write_trajectory`)."""

from .bvh import write_bvh
from .reach_csv import write_trajectory

__all__ = ["write_bvh", "write_trajectory"]
