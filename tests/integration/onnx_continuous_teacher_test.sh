#!/usr/bin/env bash
# End to end: a continuous-action ONNX policy built with onnx.helper (not by xrl) in the shape of
# Stable-Baselines3's export (outputs: actions, values, log-probability) imported as a Pendulum-v1
# teacher through the real xrld and xrlctl (`teachers import`), then explain (its action and
# sensitivities), collect, a regression-tree distill (BC and DAgger), evaluate and explain on it;
# a pipeline on it (pipeline --teacher); its observation normaliser; and the import's refusals (the log-probability output, a discrete
# output kind).
# Usage: onnx_continuous_teacher_test.sh XRLD XRLCTL
set -uo pipefail

XRLD=$1
XRLCTL=$2
DATA=""
# shellcheck source=tests/integration/lib.sh
source "$(dirname "$0")/lib.sh"

# A PD controller towards upright: torque = -10 sin(theta) - 2 theta_dot (obs = cos, sin,
# theta_dot), often beyond Pendulum's [-2, 2], so the teacher's clipping matters. As SB3 writes
# it: the mean reshaped to [N, 1] first, a value head, the Gaussian log-density summed with
# ReduceSum. A copy whose bias is shifted by -2, which a VecNormalize mean of 1 on theta_dot
# undoes (-2 (theta_dot - 1) - 2 = -2 theta_dot).
/usr/bin/python3 - "$work" <<'PY'
import json, sys
import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper
out = sys.argv[1]
def model(bias):
    inits = [numpy_helper.from_array(v, n) for n, v in [
        ("w", np.array([[0.0], [-10.0], [-2.0]], np.float32)),
        ("b", np.array([bias], np.float32)),
        ("wv", np.array([[1.0], [0.5], [0.1]], np.float32)),
        ("shape", np.array([-1, 1], np.int64)),
        ("two", np.array([2.0], np.float32)),
        ("var2", np.array([0.72], np.float32)),
        ("log_norm", np.array([0.4189385], np.float32)),
        ("axes", np.array([1], np.int64))]]
    nodes = [helper.make_node("Gemm", ["obs", "w", "b"], ["mean"], name="action_net"),
             helper.make_node("Reshape", ["mean", "shape"], ["actions"], name="reshape"),
             helper.make_node("Gemm", ["obs", "wv"], ["values"], name="value_net"),
             helper.make_node("Sub", ["actions", "mean"], ["d"], name="sub"),
             helper.make_node("Pow", ["d", "two"], ["d2"], name="pow"),
             helper.make_node("Div", ["d2", "var2"], ["q"], name="div"),
             helper.make_node("Neg", ["q"], ["nq"], name="neg"),
             helper.make_node("Sub", ["nq", "log_norm"], ["lp_each"], name="sub2"),
             helper.make_node("ReduceSum", ["lp_each", "axes"], ["log_prob"], name="sum",
                              keepdims=0)]
    g = helper.make_graph(nodes, "pendulum",
                          [helper.make_tensor_value_info("obs", TensorProto.FLOAT, ["N", 3])],
                          [helper.make_tensor_value_info("actions", TensorProto.FLOAT, ["N", 1]),
                           helper.make_tensor_value_info("values", TensorProto.FLOAT, ["N", 1]),
                           helper.make_tensor_value_info("log_prob", TensorProto.FLOAT, ["N"])],
                          initializer=inits)
    m = helper.make_model(g, opset_imports=[helper.make_opsetid("", 17)])
    m.ir_version = 8
    return m
good = model(0.0)
onnx.checker.check_model(good, full_check=True)
onnx.save(good, f"{out}/pendulum.onnx")
onnx.save(model(-2.0), f"{out}/shifted.onnx")
json.dump({"mean": [0, 0, 1], "var": [1, 1, 1], "clip_obs": 100.0, "epsilon": 1e-12},
          open(f"{out}/norm.json", "w"))
PY
check '[[ -s "$work/pendulum.onnx" && -s "$work/shifted.onnx" ]]' "models written by onnx.helper"

start_server

ctl -o json teachers import "$work/pendulum.onnx" --env Pendulum-v1 >"$work/import.json"
check '[[ $? -eq 0 ]]' "teachers import of a continuous-action policy"
teacher=$(json "$work/import.json" "d['id']")
check '[[ "$(json "$work/import.json" "d[\"state\"], d[\"kind\"], d[\"spec\"][\"teacher_import\"][\"output\"], d[\"spec\"][\"teacher_import\"][\"output_kind\"], d[\"response\"][\"teacher_import\"][\"action_dim\"]")" == "SUCCEEDED import actions action 1" ]]' \
  "import spec and result: the first output, kind action, one action component"

# theta = 0.1: torque -10 sin(0.1) - 2 * 0.1 = -1.19833, inside the bounds.
ctl -o json explain "$teacher" --obs 0.99500417,0.09983342,0.1 >"$work/explain.json"
check '[[ $? -eq 0 ]]' "explain the imported continuous teacher"
check '[[ "$(json "$work/explain.json" "abs(d[\"action_values\"][0] + 1.1983342) < 1e-5")" == True ]]' \
  "its action is the graph's output"
check '[[ "$(json "$work/explain.json" "[round(float(s[\"d_action\"][0]), 2) for s in d[\"teacher\"][\"sensitivity\"]], \"value\" in d[\"teacher\"]")" == "[0.0, -10.0, -2.0] False" ]]' \
  "sensitivities d torque / d feature: 0, -10, -2; no critic"
check '[[ "$(json "$work/explain.json" "d[\"teacher\"][\"sensitivity\"][0].get(\"below_resolution\", False), d[\"teacher\"][\"sensitivity\"][1].get(\"below_resolution\", False)")" == "True False" ]]' \
  "the cosine's zero sensitivity is below the resolution, the sine's is not"
ctl explain "$teacher" --obs 0.99500417,0.09983342,0.1 >"$work/explain.txt"
check '[[ $? -eq 0 ]] && grep -q "Torque = -1.19833" "$work/explain.txt" && grep -q "d action / d feature" "$work/explain.txt" && grep -q "value estimate: none (the teacher has no critic)" "$work/explain.txt"' \
  "explain as text: the action, the sensitivity table, no critic"
# theta = pi/2: -10, clipped to -2; clipping holds it there, so it does not move.
ctl -o json explain "$teacher" --obs 0,1,0 >"$work/explain_clip.json"
check '[[ "$(json "$work/explain_clip.json" "[float(v) for v in d[\"action_values\"]], [float(v) for v in d[\"teacher\"][\"sensitivity\"][1][\"d_action\"]]")" == "[-2.0] [0.0]" ]]' \
  "an action beyond the bounds is clipped to them, as SB3's predict() does"

ctl -o json submit collect --teacher "$teacher" --steps 1000 --seed 3 --wait >"$work/collect.json"
check '[[ "$(json "$work/collect.json" "d[\"state\"], d[\"spec\"][\"collect\"][\"env_id\"], int(d[\"response\"][\"collect\"][\"rows\"])")" == "SUCCEEDED Pendulum-v1 1000" ]]' \
  "collect from the imported teacher"
dataset=$(json "$work/collect.json" "d['id']")
ctl -o json submit distill --dataset "$dataset" --student tree --max-depth 6 --wait >"$work/tree.json"
check '[[ "$(json "$work/tree.json" "d[\"state\"], d[\"response\"][\"distill\"][\"train_r_squared\"] > 0.9")" == "SUCCEEDED True" ]]' \
  "a regression tree distilled from it fits its actions (R^2 > 0.9)"
tree=$(json "$work/tree.json" "d['id']")
ctl -o json submit distill --dataset "$dataset" --student tree --max-depth 6 --method dagger \
  --iterations 2 --wait >"$work/dagger.json"
check '[[ "$(json "$work/dagger.json" "d[\"state\"]")" == SUCCEEDED ]]' "DAgger asks the imported continuous teacher"

ctl -o json submit evaluate --policy "$teacher" --episodes 3 --seed 4 --wait >"$work/eval_teacher.json"
check '[[ "$(json "$work/eval_teacher.json" "d[\"state\"], d[\"spec\"][\"evaluate\"][\"env_id\"], d[\"response\"][\"evaluate\"][\"lengths\"]")" == "SUCCEEDED Pendulum-v1 [200, 200, 200]" ]]' \
  "evaluate the imported teacher"
ctl -o json submit evaluate --policy "$tree" --episodes 3 --seed 4 --wait >"$work/eval_tree.json"
check '[[ "$(json "$work/eval_tree.json" "d[\"state\"], d[\"spec\"][\"evaluate\"][\"teacher\"] == \"$teacher\", d[\"response\"][\"evaluate\"][\"action_mae\"] < 0.5, d[\"response\"][\"evaluate\"][\"action_r_squared\"] > 0.8")" == "SUCCEEDED True True True" ]]' \
  "the tree's action error against the imported teacher"
ctl explain "$tree" --obs 0.99500417,0.09983342,0.1 >"$work/explain_tree.txt"
check '[[ $? -eq 0 ]] && grep -q "path of tests (tree)" "$work/explain_tree.txt"' "explain the student"

# The shifted controller behind its VecNormalize acts as the original; without it, it does not.
ctl -o json teachers import "$work/shifted.onnx" --env Pendulum-v1 --obs-norm "$work/norm.json" \
  >"$work/import_norm.json"
shifted=$(json "$work/import_norm.json" "d['id']")
check '[[ "$(json "$work/import_norm.json" "d[\"state\"], d[\"spec\"][\"teacher_import\"][\"obs_norm\"]")" == "SUCCEEDED True" ]]' \
  "import with --obs-norm"
ctl -o json explain "$shifted" --obs 0.99500417,0.09983342,0.1 >"$work/explain_norm.json"
check '[[ "$(json "$work/explain_norm.json" "abs(d[\"action_values\"][0] + 1.1983342) < 1e-5")" == True ]]' \
  "the normaliser runs before the graph"

# A pipeline on the imported teacher (--teacher; the environment comes from it): no train
# child, the teacher's collect / distill / evaluate children, and the report.
ctl -o json pipeline --teacher "$teacher" --steps 300 --episodes 2 --depths 1 --no-logreg --wait \
  --out "$work/report" >"$work/pipeline.json"
check '[[ $? -eq 0 ]]' "pipeline --teacher on the imported continuous teacher"
check '[[ "$(json "$work/pipeline.json" "d[\"state\"], \" \".join(d[\"spec\"][\"pipeline\"][\"env_ids\"]), d[\"spec\"][\"pipeline\"][\"teachers\"] == [\"$teacher\"]")" == "SUCCEEDED Pendulum-v1 True" ]]' \
  "its spec: the teacher's environment, the teacher"
check '[[ "$(json "$work/pipeline.json" "\" \".join(sorted(c[\"kind\"] for c in d[\"response\"][\"pipeline\"][\"children\"]))")" == "collect distill evaluate evaluate" ]]' \
  "its children: collect, distill and two evaluations, no train"
check '[[ "$(json "$work/pipeline.json" "d[\"response\"][\"pipeline\"][\"envs\"][0][\"agents\"][0][\"name\"], d[\"response\"][\"pipeline\"][\"envs\"][0][\"agents\"][0][\"model_job\"] == \"$teacher\", d[\"response\"][\"pipeline\"][\"envs\"][0][\"agents\"][0][\"label\"]")" == "teacher True imported teacher" ]]' \
  "the teacher agent is the import"
check 'grep -q "imported (ONNX) as job $teacher" "$work/report/index.html"' \
  "the report names the imported teacher"
ctl pipeline --env CartPole-v1 --teacher "$teacher" --steps 300 >/dev/null 2>"$work/err"
rc=$?
check '[[ $rc -eq 1 ]] && grep -q -- "--teacher" "$work/err" && grep -q -- "not in --env" "$work/err"' \
  "a teacher of an environment the pipeline does not list: exit 1 naming --teacher and --env"
ctl pipeline --teacher j0123456789abcdef >/dev/null 2>"$work/err"
rc=$?
check '[[ $rc -eq 1 ]] && grep -q -- "--teacher" "$work/err"' "an unknown teacher: exit 1"
ctl pipeline --steps 300 >/dev/null 2>"$work/err"
rc=$?
check '[[ $rc -eq 2 ]] && grep -q -- "--env is required (or --teacher)" "$work/err"' \
  "neither --env nor --teacher: usage error"

# Refusals.
ctl teachers import "$work/pendulum.onnx" --env Pendulum-v1 --output log_prob >/dev/null \
  2>"$work/err"
rc=$?
check '[[ $rc -eq 1 ]] && grep -q "computed through a ReduceSum" "$work/err" && grep -q "actions, values, log_prob" "$work/err"' \
  "the log-probability output: exit 1 naming the ReduceSum and the graph's outputs"
ctl teachers import "$work/pendulum.onnx" --env Pendulum-v1 --output-kind logits >/dev/null \
  2>"$work/err"
rc=$?
check '[[ $rc -eq 1 ]] && grep -q "continuous actions" "$work/err"' \
  "a discrete output kind for a continuous-action environment: exit 1"
ctl teachers import "$work/pendulum.onnx" --env MountainCarContinuous-v0 >/dev/null 2>"$work/err"
rc=$?
check '[[ $rc -eq 1 ]] && grep -q "width 3" "$work/err"' "a wrong input width: exit 1 naming it"

finish
