"""One GRNNRegressor.predict of a single point against a bare cKDTree.query, same data.

Learns an ASMM map of the arm preset (N = 85,000, k = 40), then times, in the
same run and on the same 85,000 inputs and metric, ``GRNNRegressor.predict(x[None])``
and ``scipy.spatial.cKDTree(data).query(x, k=40)`` over two sequences of query
points ``[q, da]``:

* **control loop**: the queries ASMM makes while it reaches 40 targets one
  after the other, one target at a time (each query near the last, as in a
  real-time controller);
* **independent**: 2,000 points drawn like the learning candidates, each far
  from the last.

Prints the median of five repetitions of each and their ratios, and how often the
GRNN answered from the neighbours kept about a near centre (see
:mod:`asmm.memory.neighbours`); then the control loop's queries again with the
numpy version of that search in place of the C one (the install's fallback
where no C compiler is found).

    python benchmarks/bench_grnn_predict.py [--samples 85000] [--queries 2000] [--targets 40]
"""

import argparse
import time

import numpy as np
from scipy.spatial import cKDTree
from threadpoolctl import threadpool_limits

import asmm.memory.neighbours as neighbours
from asmm import human_arm
from asmm.control import ASMM, LearningSettings, learn_asmm_map
from asmm.control.learning import draw_candidates
from asmm.experiments.protocol import draw_trials

REPEATS = 5


def loop_queries(arm, learned, n_targets):
    """The [q, da] inputs ASMM asks its map for while reaching ``n_targets`` targets one by one, shape (m, 10)."""
    asked = []
    model = learned.regressor()
    predict = model.predict

    def recording(X):
        asked.append(np.array(X))
        return predict(X)
    model.predict = recording
    controller = ASMM(arm, model)
    targets, starts = draw_trials(arm, n_targets, np.random.default_rng(2))
    for target, q0 in zip(targets, starts):
        controller.reach(target, q0)
    return np.concatenate(asked)


def time_both(model, tree, queries, scaled, k):
    t_tree, t_grnn, reused = [], [], []
    index = model._index
    for _ in range(REPEATS):
        start = time.perf_counter()
        for x in scaled:
            tree.query(x, k=k)
        t_tree.append((time.perf_counter() - start) / len(scaled))
        index._near = None
        index.rows_asked = index.rows_reused = 0
        start = time.perf_counter()
        for x in queries:
            model.predict(x[None])
        t_grnn.append((time.perf_counter() - start) / len(queries))
        reused.append(index.rows_reused / index.rows_asked)
    return np.median(t_tree) * 1e6, np.median(t_grnn) * 1e6, float(np.median(reused))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=85_000)
    parser.add_argument("--queries", type=int, default=2_000)
    parser.add_argument("--targets", type=int, default=40)
    args = parser.parse_args()
    with threadpool_limits(1):
        arm = human_arm()
        learned = learn_asmm_map(arm, LearningSettings(n_samples=args.samples), rng=0)
        model = learned.regressor()
        weights = np.sqrt(learned.settings.feature_weights(learned.n_dof))
        tree = cKDTree(learned.inputs * weights)  # the same metric for the bare tree
        k = model.n_neighbors
        loop = loop_queries(arm, learned, args.targets)
        independent, _ = draw_candidates(arm, args.queries, learned.settings.step, np.random.default_rng(1))
        print(f"N = {args.samples}, k = {k}, median of {REPEATS} repetitions, time per single-point query")
        print(f"{'queries':40s} {'cKDTree.query':>14s} {'GRNN.predict':>13s} {'ratio':>6s} {'reused':>7s}")
        for name, queries in ((f"control loop ({len(loop)} queries, {args.targets} reaches)", loop),
                              (f"independent ({len(independent)} queries)", independent)):
            a, b, reused = time_both(model, tree, queries, queries * weights, k)
            print(f"{name:40s} {a:11.1f} us {b:10.1f} us {b / a:6.2f} {reused * 100:6.1f}%")
        if neighbours._kept_knn_c is not None:  # the same with the numpy version of the kept-point search
            compiled, neighbours._kept_knn_c = neighbours._kept_knn_c, None
            try:
                a, b, reused = time_both(model, tree, loop, loop * weights, k)
            finally:
                neighbours._kept_knn_c = compiled
            print(f"{'control loop, numpy kept-point search':40s} {a:11.1f} us {b:10.1f} us {b / a:6.2f} {reused * 100:6.1f}%")


if __name__ == "__main__":
    main()
