"""Export of a :class:`~asmm.motion.Motion` to files other tools read: BVH (:func:`write_bvh`)."""

from .bvh import write_bvh

__all__ = ["write_bvh"]
