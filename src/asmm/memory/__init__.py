"""Memory: the GRNN estimator, its kernel (equations 3-4) and the kd-tree neighbour index."""

from .grnn import GRNNRegressor
from .kernel import nadaraya_watson
from .neighbours import NeighbourIndex

__all__ = ["GRNNRegressor", "nadaraya_watson", "NeighbourIndex"]
