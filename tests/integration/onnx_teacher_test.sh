#!/usr/bin/env bash
# End to end: an ONNX policy built with onnx.helper (not by xrl) imported as a teacher through the
# real xrld and xrlctl (`teachers import`), then collect, distill (BC and DAgger) and evaluate on
# it; export -> import of a trained teacher; and the import's refusals (an op outside the subset, a wrong input width, a bad flag).
# Usage: onnx_teacher_test.sh XRLD XRLCTL
set -uo pipefail

XRLD=$1
XRLCTL=$2
DATA=""
# shellcheck source=tests/integration/lib.sh
source "$(dirname "$0")/lib.sh"

# A CartPole MLP: hidden unit tanh(10 (theta + 0.5 theta_dot)) (push towards where the pole
# falls), logits [0, h]. A copy whose first bias is shifted by -2.5, which a VecNormalize mean of
# -0.25 on theta undoes; and a copy with an op outside the subset.
/usr/bin/python3 - "$work" <<'PY'
import json, sys
import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper
out = sys.argv[1]
w1 = np.zeros((4, 8), np.float32); w1[2, 0] = 10.0; w1[3, 0] = 5.0
b1 = np.zeros(8, np.float32)
w2 = np.zeros((8, 2), np.float32); w2[0, 1] = 1.0
b2 = np.zeros(2, np.float32)
def model(act):
    nodes = [helper.make_node("Gemm", ["obs", "w1", "b1"], ["h"], name="fc1"),
             helper.make_node(act, ["h"], ["a"], name="act1"),
             helper.make_node("Gemm", ["a", "w2", "b2"], ["logits"], name="fc2")]
    inits = [numpy_helper.from_array(v, n) for n, v in
             [("w1", w1), ("b1", b1), ("w2", w2), ("b2", b2)]]
    g = helper.make_graph(nodes, "cartpole",
                          [helper.make_tensor_value_info("obs", TensorProto.FLOAT, ["N", 4])],
                          [helper.make_tensor_value_info("logits", TensorProto.FLOAT, ["N", 2])],
                          initializer=inits)
    m = helper.make_model(g, opset_imports=[helper.make_opsetid("", 17)])
    m.ir_version = 8
    return m
good = model("Tanh")
onnx.checker.check_model(good, full_check=True)
onnx.save(good, f"{out}/policy.onnx")
onnx.save(model("Erf"), f"{out}/erf.onnx")
# Normalised theta = theta + 0.25; the bias subtracts 10 * 0.25 again.
b1[0] = -2.5
onnx.save(model("Tanh"), f"{out}/shifted.onnx")
json.dump({"mean": [0, 0, -0.25, 0], "var": [1, 1, 1, 1], "clip_obs": 100.0},
          open(f"{out}/norm.json", "w"))
PY
check '[[ -s "$work/policy.onnx" && -s "$work/shifted.onnx" ]]' "models written by onnx.helper"

start_server

ctl -o json teachers import "$work/policy.onnx" --env CartPole-v1 >"$work/import.json"
check '[[ $? -eq 0 ]]' "teachers import"
teacher=$(json "$work/import.json" "d['id']")
check '[[ "$(json "$work/import.json" "d[\"state\"], d[\"kind\"]")" == "SUCCEEDED import" ]]' \
  "an import job, SUCCEEDED"
check '[[ "$(json "$work/import.json" "d[\"spec\"][\"teacher_import\"][\"output\"], d[\"spec\"][\"teacher_import\"][\"output_kind\"], d[\"response\"][\"teacher_import\"][\"num_actions\"]")" == "logits logits 2" ]]' \
  "import spec and result: output, kind, actions"

ctl -o json submit collect --teacher "$teacher" --steps 800 --wait >"$work/collect.json"
check '[[ "$(json "$work/collect.json" "d[\"state\"], int(d[\"response\"][\"collect\"][\"rows\"])")" == "SUCCEEDED 800" ]]' \
  "collect from the imported teacher"
dataset=$(json "$work/collect.json" "d['id']")
ctl -o json submit distill --dataset "$dataset" --student tree --max-depth 2 --wait >"$work/tree.json"
check '[[ "$(json "$work/tree.json" "d[\"state\"]")" == SUCCEEDED ]]' "distill a tree from it"
tree=$(json "$work/tree.json" "d['id']")
ctl -o json submit distill --dataset "$dataset" --student tree --max-depth 2 --method dagger \
  --iterations 2 --wait >"$work/dagger.json"
check '[[ "$(json "$work/dagger.json" "d[\"state\"]")" == SUCCEEDED ]]' "DAgger asks the imported teacher"
ctl submit distill --dataset "$dataset" --student tree --max-depth 2 --method viper \
  >/dev/null 2>"$work/err"
check '[[ $? -ne 0 ]] && grep -q -- "--q-estimator" "$work/err"' \
  "VIPER's critic estimator refused for a teacher without a value function, naming the flag"
ctl -o json submit distill --dataset "$dataset" --student tree --max-depth 2 --method viper \
  --q-estimator rollout --iterations 2 --steps-per-iteration 300 --wait >"$work/viper.json"
check '[[ "$(json "$work/viper.json" "d[\"state\"], d[\"spec\"][\"distill\"][\"dagger\"][\"q_estimator\"]")" == "SUCCEEDED Q_ESTIMATOR_ROLLOUT" ]]' \
  "VIPER with --q-estimator rollout on the imported teacher"
ctl explain "$teacher" --obs 0.01,0.02,0.03,0.4 >"$work/explain_teacher.txt"
check '[[ $? -eq 0 ]] && grep -q "value estimate: none (the teacher has no critic)" "$work/explain_teacher.txt" && grep -q "margin (logit" "$work/explain_teacher.txt" && grep -q "Pole Angular Velocity" "$work/explain_teacher.txt"' \
  "explain an imported teacher: margin and sensitivities, no critic"
ctl -o json submit evaluate --policy "$teacher" --episodes 5 --wait >"$work/eval_teacher.json"
check '[[ "$(json "$work/eval_teacher.json" "d[\"state\"], d[\"spec\"][\"evaluate\"][\"env_id\"]")" == "SUCCEEDED CartPole-v1" ]]' \
  "evaluate the imported teacher"
# The controller balances the pole: far above a random policy's ~22.
check '[[ "$(json "$work/eval_teacher.json" "d[\"response\"][\"evaluate\"][\"mean_return\"] > 100")" == True ]]' \
  "the imported controller balances the pole"
ctl -o json submit evaluate --policy "$tree" --episodes 5 --wait >"$work/eval_tree.json"
check '[[ "$(json "$work/eval_tree.json" "d[\"state\"], d[\"spec\"][\"evaluate\"][\"teacher\"] == \"$teacher\", 0 <= d[\"response\"][\"evaluate\"][\"fidelity\"] <= 1")" == "SUCCEEDED True True" ]]' \
  "the student's fidelity to the imported teacher"

# The shifted controller behind its VecNormalize balances the pole as well; without it, it does
# not.
ctl -o json teachers import "$work/shifted.onnx" --env CartPole-v1 --obs-norm "$work/norm.json" \
  >"$work/import_norm.json"
check '[[ "$(json "$work/import_norm.json" "d[\"state\"], d[\"spec\"][\"teacher_import\"][\"obs_norm\"]")" == "SUCCEEDED True" ]]' \
  "import with --obs-norm"
shifted=$(json "$work/import_norm.json" "d['id']")
ctl -o json submit evaluate --policy "$shifted" --episodes 5 --wait >"$work/eval_norm.json"
check '[[ "$(json "$work/eval_norm.json" "d[\"response\"][\"evaluate\"][\"mean_return\"] > 100")" == True ]]' \
  "the normaliser is applied before the graph"
ctl -o json teachers import "$work/shifted.onnx" --env CartPole-v1 >"$work/import_raw.json"
raw=$(json "$work/import_raw.json" "d['id']")
ctl -o json submit evaluate --policy "$raw" --episodes 5 --wait >"$work/eval_raw.json"
check '[[ "$(json "$work/eval_raw.json" "d[\"response\"][\"evaluate\"][\"mean_return\"] < 50")" == True ]]' \
  "without the normaliser the shifted model fails"

# Export -> import of a trained teacher: xrl's teacher as ONNX, imported back, plays the same
# episodes (same evaluation seed, same actions, so the same returns).
ctl -o json submit train --env CartPole-v1 --timesteps 4096 --seed 5 --wait >"$work/train.json"
train=$(json "$work/train.json" "d['id']")
ctl rules get "$train" --format onnx --out "$work/exported.onnx"
check '[[ $? -eq 0 && -s "$work/exported.onnx" ]]' "rules get --format onnx of a train job"
ctl -o json teachers import "$work/exported.onnx" --env CartPole-v1 >"$work/reimport.json"
reimported=$(json "$work/reimport.json" "d['id']")
check '[[ "$(json "$work/reimport.json" "d[\"state\"], d[\"spec\"][\"teacher_import\"][\"output\"]")" == "SUCCEEDED logits" ]]' \
  "the exported teacher imports"
ctl -o json submit evaluate --policy "$train" --episodes 10 --seed 11 --wait >"$work/eval_native.json"
ctl -o json submit evaluate --policy "$reimported" --episodes 10 --seed 11 --wait >"$work/eval_round.json"
check '[[ "$(json "$work/eval_round.json" "d[\"response\"][\"evaluate\"][\"returns\"]")" == "$(json "$work/eval_native.json" "d[\"response\"][\"evaluate\"][\"returns\"]")" ]]' \
  "export -> import: the same returns episode by episode as xrl's teacher"

# A pipeline on the imported controller beside a trained Acrobot-v1 teacher: CartPole-v1 has no
# train child; its teacher agent is the import.
ctl -o json pipeline --env CartPole-v1,Acrobot-v1 --teacher "$teacher" --timesteps 512 \
  --steps 300 --episodes 2 --depths 1 --no-logreg --wait --out "$work/report" >"$work/pipeline.json"
check '[[ $? -eq 0 ]]' "pipeline --teacher on the imported discrete teacher"
check '[[ "$(json "$work/pipeline.json" "\" \".join(c[\"role\"] for c in d[\"response\"][\"pipeline\"][\"children\"] if c[\"kind\"] == \"train\")")" == "Acrobot-v1/train/teacher" ]]' \
  "one train child, for the environment without a given teacher"
check '[[ "$(json "$work/pipeline.json" "d[\"response\"][\"pipeline\"][\"envs\"][0][\"env_id\"], d[\"response\"][\"pipeline\"][\"envs\"][0][\"agents\"][0][\"model_job\"] == \"$teacher\", d[\"response\"][\"pipeline\"][\"envs\"][0][\"agents\"][0][\"label\"]")" == "CartPole-v1 True imported teacher" ]]' \
  "CartPole-v1's teacher agent is the import"

# Refusals.
ctl teachers import "$work/erf.onnx" --env CartPole-v1 >/dev/null 2>"$work/err"
rc=$?
check '[[ $rc -eq 1 ]] && grep -q "node '"'"'act1'"'"' (op Erf)" "$work/err" && grep -q "supported ops: Abs, Add" "$work/err"' \
  "an op outside the subset: exit 1 naming the node and op, listing the supported ones"
ctl teachers import "$work/policy.onnx" --env Acrobot-v1 >/dev/null 2>"$work/err"
rc=$?
check '[[ $rc -eq 1 ]] && grep -q "width 4" "$work/err"' "a wrong input width: exit 1 naming it"
ctl teachers import "$work/policy.onnx" --env CartPole-v1 --output-kind argmax >/dev/null 2>&1
check '[[ $? -eq 2 ]]' "a bad --output-kind: usage error"
head -c 100 "$work/policy.onnx" >"$work/truncated.onnx"
ctl teachers import "$work/truncated.onnx" --env CartPole-v1 >/dev/null 2>"$work/err"
rc=$?
check '[[ $rc -eq 1 ]]' "a truncated model: exit 1"
ctl submit collect --teacher "$tree" --steps 10 >/dev/null 2>"$work/err"
check '[[ $? -ne 0 ]] && grep -q "import" "$work/err"' "a student is no teacher (the error lists train and import)"

finish
