#!/usr/bin/python3
"""Independent check of xrl's ONNX and C exports of students (issue 14).

For each environment and student, xrl fits the student (tests/core/export/export_check_main.cc)
and writes it as ONNX and C. This test, which shares no code with xrl:
  * runs Debian's onnx 1.12 checker (full_check, so shape inference too) and reads the model's
    versions and metadata;
  * evaluates the ONNX graph with a numpy interpreter of ai.onnx.ml TreeEnsembleClassifier and
    LinearClassifier written here, in float32 as a runtime does;
  * compiles the C export with the system compiler (C99, -Werror, no libm);
and requires, on 10,000 observations per environment and student (the dataset's, every
threshold's float32 neighbours, random ones), that both give xrl's own labels. A logistic
regression's float32 ONNX scores may only disagree where xrl's top two logits are closer than
float32 arithmetic can resolve; the C export computes in double and must agree everywhere except
at exact ties (none are expected; the counts are printed).

Usage: onnx_c_independent_test.py XRL_EXPORT_CHECK TESTDATA_DIR
"""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np
import onnx
from onnx import numpy_helper  # noqa: F401  (the test's stated dependency: no runtime needed)

F32 = np.float32
N_OBS = 10000

ENVS = {
    # env id: (reference dataset or None for the helper's controller, students)
    "CartPole-v1": ("CartPole-v1_ppo_10k.csv", ["tree-d1", "tree-d3", "tree-d6", "logreg", "logreg-std"]),
    "MountainCar-v0": ("MountainCar-v0_ppo_10k.csv", ["tree-d2", "tree-d5", "logreg", "logreg-std"]),
    "Acrobot-v1": (None, ["tree-d3", "tree-d6", "logreg", "logreg-std"]),
}


def attributes(node):
    return {a.name: onnx.helper.get_attribute_value(a) for a in node.attribute}


def eval_tree_ensemble(node, x):
    """ai.onnx.ml TreeEnsembleClassifier (opset 3 attributes used by any writer), float32."""
    a = attributes(node)
    keys = list(zip(a["nodes_treeids"], a["nodes_nodeids"]))
    index = {k: i for i, k in enumerate(keys)}
    feature = np.array(a["nodes_featureids"], dtype=np.int64)
    value = np.array(a["nodes_values"], dtype=F32)
    modes = [m.decode() for m in a["nodes_modes"]]
    true_id = [index[(t, n)] if modes[i] != "LEAF" else -1
               for i, (t, n) in enumerate(zip(a["nodes_treeids"], a["nodes_truenodeids"]))]
    false_id = [index[(t, n)] if modes[i] != "LEAF" else -1
                for i, (t, n) in enumerate(zip(a["nodes_treeids"], a["nodes_falsenodeids"]))]
    labels = np.array(a["classlabels_int64s"], dtype=np.int64)
    n_classes = len(labels)
    # leaf index -> votes per class
    votes = {}
    for t, n, c, w in zip(a["class_treeids"], a["class_nodeids"], a["class_ids"], a["class_weights"]):
        votes.setdefault(index[(t, n)], np.zeros(n_classes, dtype=F32))[c] += F32(w)
    assert a.get("post_transform", b"NONE") in (b"NONE", "NONE")
    ops = {
        "BRANCH_LEQ": lambda u, v: u <= v, "BRANCH_LT": lambda u, v: u < v,
        "BRANCH_GTE": lambda u, v: u >= v, "BRANCH_GT": lambda u, v: u > v,
        "BRANCH_EQ": lambda u, v: u == v, "BRANCH_NEQ": lambda u, v: u != v,
    }
    roots = sorted({index[(t, n)] for t, n in keys if n == 0})
    scores = np.zeros((len(x), n_classes), dtype=F32)
    true_id, false_id = np.array(true_id), np.array(false_id)
    is_leaf = np.array([m == "LEAF" for m in modes])
    for root in roots:
        at = np.full(len(x), root)
        for _ in range(len(modes)):
            active = ~is_leaf[at]
            if not active.any():
                break
            rows = np.nonzero(active)[0]
            go_true = np.zeros(len(rows), dtype=bool)
            for mode, op in ops.items():
                sel = np.array([modes[i] == mode for i in at[rows]])
                if sel.any():
                    r = rows[sel]
                    go_true[sel] = op(x[r, feature[at[r]]], value[at[r]])
            at[rows] = np.where(go_true, true_id[at[rows]], false_id[at[rows]])
        for i in range(len(x)):
            scores[i] += votes[at[i]]
    return labels[np.argmax(scores, axis=1)], scores


def eval_linear_classifier(node, x):
    """ai.onnx.ml LinearClassifier, float32, as a runtime computes it."""
    a = attributes(node)
    labels = np.array(a["classlabels_ints"], dtype=np.int64)
    coef = np.array(a["coefficients"], dtype=F32).reshape(len(labels), x.shape[1])
    intercepts = np.array(a["intercepts"], dtype=F32)
    scores = (x.astype(F32) @ coef.T + intercepts).astype(F32)
    post = a.get("post_transform", b"NONE")
    post = post.decode() if isinstance(post, bytes) else post
    if post == "SOFTMAX":
        e = np.exp(scores - scores.max(axis=1, keepdims=True))
        probs = e / e.sum(axis=1, keepdims=True)
    else:
        assert post == "NONE", post
        probs = scores
    return labels[np.argmax(scores, axis=1)], probs, coef, intercepts


def float32_at_most(t):
    """The largest float32 <= t (this test's own version of the rule)."""
    f = F32(t)
    if float(f) > t:
        f = np.nextafter(f, F32(-np.inf))
    return f


def make_observations(dataset, artifact, rng):
    obs = dataset
    n_data = min(len(obs), 4000)
    parts = [obs[rng.choice(len(obs), n_data, replace=False)]]
    # Every threshold's float32 neighbours: the largest float32 <= t, the next one up, and the
    # float32 nearest t, each put into dataset rows.
    neighbours = []
    if artifact.get("format") == "xrl.decision_tree":
        nodes = artifact["nodes"]
        for feat, t in zip(nodes["feature"], nodes["threshold"]):
            if feat < 0:
                continue
            lo = float32_at_most(t)
            for v in (np.nextafter(lo, F32(-np.inf)), lo, np.nextafter(lo, F32(np.inf)), F32(t)):
                neighbours.append((feat, v))
    if neighbours:
        per = max(1, min(60, 3000 // len(neighbours)))
        for feat, v in neighbours:
            rows = obs[rng.choice(len(obs), per)].copy()
            rows[:, feat] = v
            parts.append(rows)
    have = sum(len(p) for p in parts)
    lo, hi = obs.min(axis=0), obs.max(axis=0)
    span = np.maximum(hi - lo, 1e-3)
    random = rng.uniform(lo - 0.5 * span, hi + 0.5 * span, size=(N_OBS - have, obs.shape[1]))
    parts.append(random.astype(F32))
    x = np.concatenate(parts).astype(F32)
    assert len(x) == N_OBS, len(x)
    return x


def xrl_logits(artifact, x):
    """xrl's logistic-regression logits in double, from the saved model (for the tie margin)."""
    classes = artifact["classes"]
    coef = np.array(artifact["coef"], dtype=np.float64)
    intercept = np.array(artifact["intercept"], dtype=np.float64)
    z = x.astype(np.float64)
    if artifact.get("mean"):
        z = (z - np.array(artifact["mean"])) / np.array(artifact["scale"])
    if len(classes) == 1:
        return np.zeros((len(x), 1))
    s = z @ coef.T + intercept
    return np.hstack([np.zeros((len(x), 1)), s]) if len(classes) == 2 else s


def check(helper, testdata, env_id, csv, student, work, rng):
    out = os.path.join(work, f"{env_id}-{student}")
    os.makedirs(out)
    dataset_arg = os.path.join(testdata, "reference", csv) if csv else "-"
    subprocess.run([helper, "fit", env_id, student, dataset_arg, out], check=True)
    artifact = json.load(open(os.path.join(out, "model.json")))
    model = onnx.load(os.path.join(out, "model.onnx"))
    onnx.checker.check_model(model, full_check=True)
    assert model.ir_version == 8, model.ir_version
    opsets = {o.domain: o.version for o in model.opset_import}
    assert opsets == {"": 17, "ai.onnx.ml": 3}, opsets
    meta = {p.key: p.value for p in model.metadata_props}
    assert meta["env_id"] == env_id, meta
    features = json.loads(meta["feature_names"])
    actions = json.loads(meta["action_names"])
    assert meta["xrl_version"] and meta["xrl_student"] in ("decision_tree", "logistic_regression")
    graph = model.graph
    assert [i.name for i in graph.input] == ["obs"] and [o.name for o in graph.output] == ["label", "probabilities"]
    assert len(graph.node) == 1 and graph.node[0].domain == "ai.onnx.ml"
    assert not any(n.op_type == "ZipMap" for n in graph.node)

    header = open(os.path.join(out, "dataset.csv")).readline().strip().split(",")
    n_feat = sum(1 for h in header if h.startswith("obs_"))
    assert n_feat == len(features)
    data = np.loadtxt(os.path.join(out, "dataset.csv"), delimiter=",", skiprows=1,
                      usecols=range(n_feat), dtype=np.float64).astype(F32)
    x = make_observations(data, artifact, rng)
    obs_path = os.path.join(out, "obs.txt")
    with open(obs_path, "w") as f:
        for row in x:
            f.write(" ".join("%.9g" % float(v) for v in row) + "\n")
    assert np.array_equal(np.loadtxt(obs_path, dtype=np.float64).astype(F32).reshape(x.shape), x)
    xrl = np.array(subprocess.run([helper, "label", os.path.join(out, "model.json"), obs_path],
                                  check=True, capture_output=True, text=True).stdout.split(), dtype=np.int64)
    assert len(xrl) == N_OBS

    node = graph.node[0]
    excused = 0
    if node.op_type == "TreeEnsembleClassifier":
        labels, probs = eval_tree_ensemble(node, x)
        bad = np.nonzero(labels != xrl)[0]
        assert len(bad) == 0, f"{env_id} {student}: ONNX labels differ on {len(bad)} rows, e.g. {x[bad[:3]]}"
        assert probs.shape == (N_OBS, len(actions))
        assert np.allclose(probs.sum(axis=1), 1.0, atol=1e-5)
    else:
        assert node.op_type == "LinearClassifier", node.op_type
        labels, probs, coef, intercepts = eval_linear_classifier(node, x)
        assert probs.shape == (N_OBS, len(actions))
        logits = xrl_logits(artifact, x)
        top2 = np.sort(logits, axis=1)[:, -2:] if logits.shape[1] > 1 else np.zeros((N_OBS, 2))
        margin = top2[:, 1] - top2[:, 0]
        # float32 scores: each product and sum rounds by at most 2^-24 relative.
        scale = np.abs(x.astype(np.float64)) @ np.abs(coef.astype(np.float64)).T + np.abs(intercepts)
        bound = 4 * (x.shape[1] + 2) * 2.0 ** -24 * scale.max(axis=1)
        bad = np.nonzero(labels != xrl)[0]
        excused = int(np.sum(margin[bad] <= bound[bad]))
        hard = bad[margin[bad] > bound[bad]]
        assert len(hard) == 0, f"{env_id} {student}: ONNX labels differ on {len(hard)} rows beyond float32 error"
        present = artifact["classes"]
        absent = [c for c in range(len(actions)) if c not in present]
        assert np.all(probs[:, absent] == 0.0), "absent classes must have probability 0"

    # The C export, compiled with the system compiler, no libm.
    harness = os.path.join(out, "harness.c")
    with open(harness, "w") as f:
        f.write('#include <stdio.h>\n#include "model.c"\n'
                "int main(int argc, char **argv) {\n"
                f"  float obs[{n_feat}];\n"
                '  FILE *in = fopen(argv[1], "r");\n  int j;\n  (void)argc;\n'
                "  if (!in) return 1;\n  for (;;) {\n"
                f"    for (j = 0; j < {n_feat}; ++j) if (fscanf(in, \"%f\", &obs[j]) != 1) return 0;\n"
                '    printf("%d\\n", xrl_policy_check(obs));\n  }\n}\n')
    exe = os.path.join(out, "harness")
    cc = os.environ.get("CC", "cc")
    subprocess.run([cc, "-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror", "-O2", "-c",
                    os.path.join(out, "model.c"), "-o", os.path.join(out, "model.o")], check=True)
    subprocess.run([cc, "-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror", "-O2", harness,
                    "-o", exe], check=True, cwd=out)
    c_labels = np.array(subprocess.run([exe, obs_path], check=True, capture_output=True,
                                       text=True).stdout.split(), dtype=np.int64)
    assert len(c_labels) == N_OBS
    c_bad = np.nonzero(c_labels != xrl)[0]
    if node.op_type == "TreeEnsembleClassifier":
        assert len(c_bad) == 0, f"{env_id} {student}: C labels differ on {len(c_bad)} rows"
    else:
        logits = xrl_logits(artifact, x)
        top2 = np.sort(logits, axis=1)[:, -2:]
        tie = top2[:, 1] - top2[:, 0] <= 1e-12 * (1 + np.abs(top2[:, 1]))
        assert np.all(tie[c_bad]), f"{env_id} {student}: C labels differ on {int(np.sum(~tie[c_bad]))} rows"
    print(f"{env_id:15s} {student:10s} {N_OBS} obs: ONNX == xrl, C == xrl"
          f" (float32 near-ties excused: {excused}, C ties: {len(c_bad)})")
    return excused


def main():
    helper, testdata = sys.argv[1], sys.argv[2]
    rng = np.random.default_rng(14)
    with tempfile.TemporaryDirectory() as work:
        for env_id, (csv, students) in ENVS.items():
            for student in students:
                check(helper, testdata, env_id, csv, student, work, rng)
    print("ok")


if __name__ == "__main__":
    main()
