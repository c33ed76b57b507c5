#!/usr/bin/python3
"""Independent check of xrl's ONNX teacher import (issue 14).

MLP policies are built here with onnx.helper (not by xrl), in the shapes Stable-Baselines3's and
torch.onnx.export's writers produce: Gemm/MatMul+Add layers, Tanh/Relu, and as output logits,
Softmax probabilities or an ArgMax action index, one with a VecNormalize observation normaliser.
Debian's onnx 1.12 checker accepts each; xrl imports it (xrl_export_check import-onnx) and labels
10,000 observations (xrl_export_check label). A numpy forward pass written here must give the same
action on each, except where its top two scores are closer than float32 arithmetic can resolve
(relative gap < 1e-5; counted and bounded).

Usage: onnx_teacher_independent_test.py XRL_EXPORT_CHECK
"""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

F32 = np.float32
N_OBS = 10000


def weights(rng, shape, scale):
    return (rng.standard_normal(shape) * scale).astype(F32)


def init(name, array):
    return numpy_helper.from_array(np.asarray(array), name)


def dense_layers(rng, sizes, act, use_gemm, prefix):
    """len(sizes)-1 affine layers with `act` between: (nodes, initializers, params, output)."""
    nodes, inits, params = [], [], []
    x = "obs_n"
    for k in range(len(sizes) - 1):
        w = weights(rng, (sizes[k], sizes[k + 1]), 1.0 / np.sqrt(sizes[k]))
        b = weights(rng, (sizes[k + 1],), 0.1)
        params.append((w, b))
        out = f"{prefix}{k}"
        if use_gemm:
            # torch's nn.Linear: Gemm with B = W^T, transB = 1.
            inits += [init(f"W{k}", w.T.copy()), init(f"B{k}", b)]
            nodes.append(helper.make_node("Gemm", [x, f"W{k}", f"B{k}"], [out], name=f"gemm{k}",
                                          transB=1))
        else:
            inits += [init(f"W{k}", w), init(f"B{k}", b)]
            nodes.append(helper.make_node("MatMul", [x, f"W{k}"], [out + "_mm"], name=f"matmul{k}"))
            nodes.append(helper.make_node("Add", [out + "_mm", f"B{k}"], [out], name=f"add{k}"))
        x = out
        if k < len(sizes) - 2:
            nodes.append(helper.make_node(act, [x], [x + "_act"], name=f"act{k}"))
            x = x + "_act"
    return nodes, inits, params, x


def build(env_dim, n_actions, hidden, act, use_gemm, head, opset, seed):
    """An MLP policy; head: 'logits', 'probabilities' or 'action'. Returns (model, params)."""
    rng = np.random.default_rng(seed)
    nodes = [helper.make_node("Identity", ["obs"], ["obs_n"], name="input_identity")]
    layer_nodes, inits, params, x = dense_layers(rng, [env_dim] + hidden + [n_actions], act,
                                                   use_gemm, "z")
    nodes += layer_nodes
    if head == "logits":
        nodes.append(helper.make_node("Identity", [x], ["logits"], name="out"))
        out = helper.make_tensor_value_info("logits", TensorProto.FLOAT, ["N", n_actions])
    elif head == "probabilities":
        nodes.append(helper.make_node("Softmax", [x], ["probabilities"], name="softmax", axis=1))
        out = helper.make_tensor_value_info("probabilities", TensorProto.FLOAT, ["N", n_actions])
    else:
        nodes.append(helper.make_node("ArgMax", [x], ["action"], name="argmax", axis=1, keepdims=0))
        out = helper.make_tensor_value_info("action", TensorProto.INT64, ["N"])
    graph = helper.make_graph(nodes, "policy",
                              [helper.make_tensor_value_info("obs", TensorProto.FLOAT, ["N", env_dim])],
                              [out], initializer=inits)
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", opset)],
                              producer_name="onnx.helper test")
    model.ir_version = 8
    onnx.checker.check_model(model, full_check=True)
    return model, params


def forward(params, act, x):
    """numpy float32 forward pass to the last layer's scores (the head is argmax-equivalent)."""
    h = x.astype(F32)
    for k, (w, b) in enumerate(params):
        h = (h @ w + b).astype(F32)
        if k < len(params) - 1:
            h = np.tanh(h) if act == "Tanh" else np.maximum(h, F32(0))
    return h


CASES = [
    # env, obs dim, actions, hidden, activation, Gemm?, head, opset, obs scale, VecNormalize?
    ("CartPole-v1", 4, 2, [64, 64], "Tanh", True, "logits", 17, 2.0, True),
    ("Acrobot-v1", 6, 3, [32], "Relu", False, "probabilities", 11, 1.0, False),
    ("MountainCar-v0", 2, 3, [16, 16], "Relu", True, "action", 13, 1.0, False),
]


def main():
    helper_bin = sys.argv[1]
    failures = 0
    with tempfile.TemporaryDirectory() as tmp:
        for i, (env, dim, n_actions, hidden, act, gemm, head, opset, scale, use_norm) in enumerate(CASES):
            model, params = build(dim, n_actions, hidden, act, gemm, head, opset, seed=100 + i)
            onnx_path = os.path.join(tmp, f"{env}.onnx")
            onnx.save(model, onnx_path)
            rng = np.random.default_rng(200 + i)
            obs = (rng.uniform(-1, 1, (N_OBS, dim)) * scale).astype(F32)
            norm_arg = "-"
            x = obs.astype(np.float64)
            if use_norm:
                mean = rng.uniform(-0.5, 0.5, dim)
                var = rng.uniform(0.2, 3.0, dim)
                norm = {"mean": mean.tolist(), "var": var.tolist(), "clip_obs": 3.0, "epsilon": 1e-8}
                norm_arg = os.path.join(tmp, f"{env}.norm.json")
                with open(norm_arg, "w") as f:
                    json.dump(norm, f)
                # VecNormalize's normalize_obs, in float64 as numpy computes it.
                x = np.clip((x - mean) / np.sqrt(var + 1e-8), -3.0, 3.0)
            scores = forward(params, act, x.astype(F32)).astype(np.float64)
            want = np.argmax(scores, axis=1)
            top2 = np.sort(scores, axis=1)[:, -2:]
            close = (top2[:, 1] - top2[:, 0]) <= 1e-5 * np.maximum(1.0, np.abs(top2[:, 1]))

            teacher = os.path.join(tmp, f"{env}.teacher.json")
            subprocess.run([helper_bin, "import-onnx", onnx_path, env, "auto", norm_arg, teacher],
                           check=True)
            obs_path = os.path.join(tmp, f"{env}.obs")
            np.savetxt(obs_path, obs, fmt="%.9g")
            got = np.array(subprocess.run([helper_bin, "label", teacher, obs_path], check=True,
                                          capture_output=True, text=True).stdout.split(), dtype=np.int64)
            assert got.shape == (N_OBS,), got.shape
            differ = got != want
            unexplained = int(np.sum(differ & ~close))
            print(f"{env} ({head}, {act}, {'Gemm' if gemm else 'MatMul+Add'}, opset {opset}"
                  f"{', VecNormalize' if use_norm else ''}): {int(np.sum(~differ))}/{N_OBS} equal, "
                  f"{int(np.sum(close))} near-ties, {unexplained} unexplained differences")
            if unexplained > 0 or np.sum(differ) > 10:
                failures += 1
            # The actions are not all one: the comparison means something.
            if len(np.unique(want)) < 2:
                print(f"{env}: the test policy always takes one action")
                failures += 1
    print("FAIL" if failures else "PASS")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
