#!/usr/bin/python3
"""Writes sklearn_rng_vectors.json: numpy's legacy RandomState and scikit-learn's tree generator.

Run with Debian's python3-numpy (1.24) and python3-sklearn (1.2.1):
    /usr/bin/python3 tests/testdata/golden/make_sklearn_rng_vectors.py > \
        tests/testdata/golden/sklearn_rng_vectors.json
Checked by tests/core/random/mt19937_test.cc.
"""
import json
import sys

import numpy as np
import sklearn
from sklearn.utils._random import _our_rand_r_py

RAND_R_MAX = 0x7FFFFFFF
SEEDS = [0, 1, 2, 42, 5489, 12345, 2026, 2**31 - 1, 2**31, 2**32 - 1]
# (low, high) pairs drawn in turn from one RandomState: spans of one value (no output used),
# 32-bit masks with many rejections, the full 32-bit span, and spans needing 64-bit outputs.
RANGES = [(0, RAND_R_MAX), (0, 1), (0, 7), (-5, 5), (10, 1000), (0, 2**31 + 1), (0, 2**32),
          (7, 8), (0, 2**32 + 1), (0, 3 * 2**40), (-2**62, 2**62), (0, 3)]


def main():
    cases = []
    for seed in SEEDS:
        raw = np.random.RandomState(seed)
        # randint over [0, 2^32) as uint64 is one raw 32-bit output per draw.
        next_uint32 = [int(raw.randint(0, 2**32, dtype=np.uint64)) for _ in range(8)]
        state = np.random.RandomState(seed)
        draws = []
        for _ in range(3):
            for low, high in RANGES:
                draws.append([low, high, int(state.randint(low, high))])
        cases.append({
            "seed": seed,
            "next_uint32": next_uint32,
            "randint": draws,
            "splitter_seed": int(np.random.RandomState(seed).randint(0, RAND_R_MAX)),
        })
    rand_r_seeds = [0, 1, 2, 3, 12345, 209652396, RAND_R_MAX, 2**31, 2**32 - 1, 0xDEADBEEF]
    json.dump({
        "numpy": np.__version__,
        "sklearn": sklearn.__version__,
        "mt19937": cases,
        # scikit-learn's our_rand_r: one step from each state.
        "our_rand_r": [[s, int(_our_rand_r_py(s))] for s in rand_r_seeds],
    }, sys.stdout, indent=1)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
