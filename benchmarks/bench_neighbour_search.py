"""What the exact neighbour search costs the learning and the batched reach of the arm (N = 85,000).

Learns the arm's map (N = 85,000, seed 0) and runs ASMM batched over 250
targets (seed 5), one thread, with the kd-tree's queries timed (a subclass of
pykdtree's ``KDTree`` that adds up the time of each ``query``): the share of
the learning and of the reach spent in tree queries.  Then, on the queries a
control loop makes (40 reaches one after the other), the cost of one tree
query of k = 40 and k = 160 for several leaf sizes, and the geometry that
decides how long the neighbours kept between queries last: the distance to the
40th neighbour ``D_k``, how much farther the 160th is, and how far a control
step moves the query, relative to ``D_k``; the spread of the points along each
coordinate; and whether pykdtree searches less for a k = 160 query when given an
upper bound on its distances (from the last query's 160 nearest).

    python benchmarks/bench_neighbour_search.py
"""

import time

import numpy as np
from pykdtree.kdtree import KDTree
from scipy.spatial import cKDTree
from threadpoolctl import threadpool_limits

import asmm.memory.neighbours as neighbours
from asmm import human_arm
from asmm.control import ASMM, LearningSettings, learn_asmm_map
from asmm.experiments.protocol import draw_trials
from bench_grnn_predict import loop_queries

SPENT = [0.0]


class TimedTree(KDTree):
    """pykdtree's tree, adding the time of each query to ``SPENT``."""

    def query(self, *args, **kwargs):
        start = time.process_time()
        try:
            return super().query(*args, **kwargs)
        finally:
            SPENT[0] += time.process_time() - start


def timed(run):
    SPENT[0] = 0.0
    start = time.process_time()
    out = run()
    return out, time.process_time() - start, SPENT[0]


def main():
    arm = human_arm()
    with threadpool_limits(1):
        neighbours.KDTree = TimedTree
        learned, total, in_tree = timed(lambda: learn_asmm_map(arm, LearningSettings(n_samples=85_000), rng=0))
        print(f"learning N = 85,000: {total:.2f} s of CPU, {in_tree:.2f} s ({in_tree / total:.0%}) in kd-tree queries")
        targets, q0 = draw_trials(arm, 250, np.random.default_rng(5))
        model = learned.regressor()
        _, total, in_tree = timed(lambda: ASMM(arm, model).reach_batch(targets, q0))
        print(f"ASMM batched over 250 targets: {total:.2f} s of CPU, {in_tree:.2f} s ({in_tree / total:.0%}) "
              "in kd-tree queries (the refreshes of the kept neighbours)")
        neighbours.KDTree = KDTree
        weights = np.sqrt(learned.settings.feature_weights(learned.n_dof))
        points = learned.inputs * weights
        queries = loop_queries(arm, learned, 40) * weights
        sample = queries[::4][:250]
        order = cKDTree(points, leafsize=32, balanced_tree=False, compact_nodes=False).indices
        for leaf in (8, 16, 32, 64, 128):
            tree = KDTree(np.ascontiguousarray(points[order]), leafsize=leaf)
            costs = []
            for k in (40, 160):
                best = np.inf
                for _ in range(3):
                    start = time.perf_counter()
                    tree.query(sample, k=k, sqr_dists=True)
                    best = min(best, time.perf_counter() - start)
                costs.append(best / len(sample) * 1e6)
            print(f"tree query, leaf size {leaf:3d}: k = 40 {costs[0]:6.1f} us, k = 160 {costs[1]:6.1f} us (best of 3)")
        sq, near = tree.query(queries, k=160, sqr_dists=True)
        d_k, far = np.sqrt(sq[:, 39]), np.sqrt(sq[:, -1])
        step = np.linalg.norm(np.diff(queries, axis=0), axis=1) / d_k[1:]
        print(f"control-loop queries: D_k median {np.median(d_k):.2f}; the 160th neighbour {np.median(far / d_k) - 1:.0%} "
              f"farther; a step moves the query {np.median(step):.1%} of D_k (median)")
        spread = points.max(axis=0) - points.min(axis=0)
        print(f"the map's points span {spread.min():.2f} to {spread.max():.2f} along each coordinate")
        # the 160 nearest of the last query bound the next one's 160th distance: does pykdtree search less given it?
        tree = KDTree(np.ascontiguousarray(points[order]), leafsize=32)
        sorted_points = points[order]
        x, last = queries[1:], near[:-1]
        bound = np.sqrt(((sorted_points[last] - x[:, None, :]) ** 2).sum(axis=2).max(axis=1)) * (1 + 1e-9)
        costs, answers = [], []
        for bounded in (False, True):
            best, got = np.inf, []
            for _ in range(3):
                start, got = time.perf_counter(), []
                for row, limit in zip(x, bound):
                    got.append(tree.query(row[None], k=160, sqr_dists=True,
                                          distance_upper_bound=float(limit) if bounded else None)[1])
                best = min(best, time.perf_counter() - start)
            costs.append(best / len(x) * 1e6)
            answers.append(np.concatenate(got))
        print(f"k = 160, one point at a time: {costs[0]:.1f} us, given the last query's bound {costs[1]:.1f} us "
              f"(same answers: {np.array_equal(*answers)})")


if __name__ == "__main__":
    main()
