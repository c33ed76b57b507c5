#!/usr/bin/python3
"""Writes sklearn_ties.json: datasets full of tied columns and scikit-learn's trees on them.

Each dataset has the dimensions of an xrl environment and columns that tie by construction: a
feature repeated, a one-hot pair (x and 1 - x), a rounded copy of a sensor, a constant column, a
column constant on part of the data. scikit-learn 1.2.1 (Debian's python3-sklearn) fits
DecisionTreeClassifier / DecisionTreeRegressor for several max_depth and random_state values;
every node is recorded. Run:
    /usr/bin/python3 tests/testdata/sklearn_ties/make_sklearn_ties.py > \
        tests/testdata/sklearn_ties/sklearn_ties.json
Checked by tests/core/students/cart_ties_test.cc.

xrl's classification trees deliberately make no split that leaves the impurity unchanged
(scikit-learn would); the script refuses a classification tree with such a split, so the fixture
only holds trees on which the two rules agree.
"""
import json
import sys

import numpy as np
import sklearn
from sklearn.tree import DecisionTreeClassifier, DecisionTreeRegressor

RANDOM_STATES = [0, 1, 2, 7, 42, 12345, 2**32 - 1]
DEPTHS = [3, 6]
N = 240


def f32(a):
    return np.asarray(a, dtype=np.float32)


def classification_sets(rng):
    sets = []
    # Acrobot-v1 shape (6 features, 3 actions): two features repeated, one constant column.
    a, b, c = rng.uniform(-1, 1, N), rng.uniform(-1, 1, N), rng.uniform(-1, 1, N)
    y = (a > 0.2).astype(int) + (b > -0.3).astype(int)
    flip = rng.uniform(size=N) < 0.15
    y[flip] = rng.integers(0, 3, flip.sum())
    sets.append(("repeated", "Acrobot-v1", 3, np.column_stack([a, b, a, c, b, np.full(N, 0.5)]), y))
    # CartPole-v1 shape (4 features, 2 actions): a one-hot pair, a sensor and its rounded copy.
    p = (rng.uniform(size=N) < 0.5).astype(float)
    s = rng.normal(0, 1, N)
    y = ((p > 0.5) != (s > 0.4)).astype(int)
    flip = rng.uniform(size=N) < 0.1
    y[flip] = 1 - y[flip]
    sets.append(("one_hot_rounded", "CartPole-v1", 2,
                 np.column_stack([p, 1 - p, s, np.round(s * 2) / 2]), y))
    # CartPole-v1 shape, every column the same: the root's feature is the first one drawn.
    s = np.round(rng.normal(0, 1, N), 1)
    y = (s > 0.25).astype(int)
    flip = rng.uniform(size=N) < 0.2
    y[flip] = 1 - y[flip]
    sets.append(("all_equal", "CartPole-v1", 2, np.column_stack([s, s, s, s]), y))
    # Acrobot-v1 shape: coarse sensors (few distinct values, so many equal splits), a column that
    # is constant where another is negative, a constant column.
    u = np.round(rng.uniform(-2, 2, N))
    v = np.round(rng.uniform(-1, 1, N) * 2) / 2
    w = np.where(u < 0, 1.0, np.round(rng.uniform(0, 3, N)))
    y = np.clip((u + v > 0).astype(int) + (w > 1).astype(int), 0, 2)
    flip = rng.uniform(size=N) < 0.1
    y[flip] = rng.integers(0, 3, flip.sum())
    sets.append(("coarse", "Acrobot-v1", 3,
                 np.column_stack([u, v, w, -u, np.full(N, -1.0), v]), y))
    return sets


# Integer sample weights (sums stay exact) for the classification sets fitted a second time.
def weights(rng):
    return rng.integers(1, 4, N).astype(float)


def regression_sets(rng):
    sets = []
    # Pendulum-v1 shape (3 features): a repeated feature, a constant column; targets on a 1/8
    # grid, so every sum is exact whatever the order.
    a = rng.uniform(-1, 1, N)
    y = np.round(8 * np.sin(3 * a) + rng.normal(0, 1, N)) / 8
    sets.append(("repeated_exact", "Pendulum-v1", np.column_stack([a, a, np.zeros(N)]), y))
    # Pendulum-v1 shape: a one-hot pair and a rounded sensor; exact targets.
    p = (rng.uniform(size=N) < 0.4).astype(float)
    s = rng.uniform(-2, 2, N)
    y = np.round(4 * (p - 0.5) * np.round(s)) / 4 + np.round(rng.normal(0, 2, N)) / 4
    sets.append(("one_hot_rounded_exact", "Pendulum-v1", np.column_stack([p, 1 - p, np.round(s)]), y))
    # MountainCarContinuous-v0 shape (2 features): the same sensor twice; targets are arbitrary
    # float32 values, so the sums' rounding depends on the order scikit-learn sorts rows in.
    s = rng.uniform(-1, 1, N)
    y = np.tanh(3 * s + rng.normal(0, 0.3, N))
    sets.append(("repeated_float", "MountainCarContinuous-v0", np.column_stack([s, s]), y))
    # Pendulum-v1 shape: coarse sensors (many rows share each value) and arbitrary float targets:
    # the order in which rows of equal value enter the sums is scikit-learn's sort's.
    a = np.round(rng.uniform(-1, 1, N) * 3) / 3
    b = np.round(rng.uniform(-1, 1, N) * 2) / 2
    y = np.sin(2 * a + b) + rng.normal(0, 0.2, N)
    sets.append(("coarse_float", "Pendulum-v1", np.column_stack([a, b, -a]), y))
    return sets


def nodes(tree, classification):
    t = tree.tree_
    out = {
        "feature": t.feature.tolist(),
        "threshold": t.threshold.tolist(),
        "left": t.children_left.tolist(),
        "right": t.children_right.tolist(),
        "n_node_samples": t.n_node_samples.tolist(),
        "weighted_n_node_samples": t.weighted_n_node_samples.tolist(),
        "impurity": t.impurity.tolist(),
    }
    if classification:
        out["value"] = t.value[:, 0, :].tolist()  # weighted class counts
    else:
        out["value"] = t.value[:, 0, 0].tolist()
    return out


def zero_gain_splits(tree):
    t = tree.tree_
    bad = []
    for i in range(t.node_count):
        l, r = t.children_left[i], t.children_right[i]
        if l < 0:
            continue
        gain = (t.weighted_n_node_samples[i] * t.impurity[i]
                - t.weighted_n_node_samples[l] * t.impurity[l]
                - t.weighted_n_node_samples[r] * t.impurity[r])
        if gain <= 1e-9:
            bad.append(i)
    return bad


def main():
    rng = np.random.default_rng(20261222)
    out = {"sklearn": sklearn.__version__, "numpy": np.__version__, "classification": [],
           "regression": []}
    for name, env, k, X, y in classification_sets(rng):
        X = f32(X)
        assert sorted(set(y.tolist())) == list(range(k)), name
        w = weights(rng)
        fits = []
        for weighted in (False, True):
            for depth in DEPTHS:
                for rs in RANDOM_STATES:
                    tree = DecisionTreeClassifier(max_depth=depth, random_state=rs).fit(
                        X, y, sample_weight=w if weighted else None)
                    bad = zero_gain_splits(tree)
                    if bad:
                        sys.exit(f"{name} depth {depth} random_state {rs}: zero-gain splits {bad}")
                    fits.append({"max_depth": depth, "random_state": rs, "weighted": weighted,
                                 "nodes": nodes(tree, True)})
        out["classification"].append({"name": name, "env_id": env, "num_actions": k,
                                      "obs": X.astype(float).tolist(), "actions": y.tolist(),
                                      "weights": w.tolist(), "fits": fits})
    for name, env, X, y in regression_sets(rng):
        X = f32(X)
        y = f32(y).astype(np.float64)  # xrl's actions are float32
        fits = []
        for depth in DEPTHS:
            for rs in RANDOM_STATES:
                tree = DecisionTreeRegressor(max_depth=depth, random_state=rs).fit(X, y)
                fits.append({"max_depth": depth, "random_state": rs,
                             "nodes": nodes(tree, False)})
        out["regression"].append({"name": name, "env_id": env, "obs": X.astype(float).tolist(),
                                  "actions": y.tolist(), "fits": fits})
    json.dump(out, sys.stdout, separators=(",", ":"))
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
