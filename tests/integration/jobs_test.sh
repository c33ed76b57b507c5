#!/usr/bin/env bash
# End-to-end job service test: the real xrld (ephemeral port, temporary data dir) driven by the
# real xrlctl: the train -> collect -> distill -> evaluate chain on small budgets, listing,
# cancellation, bad input, and recovery after SIGKILL.
# Usage: jobs_test.sh XRLD XRLCTL TESTDATA_DIR
set -uo pipefail

XRLD=$1
XRLCTL=$2
DATA=$3
# shellcheck source=tests/integration/lib.sh
source "$(dirname "$0")/lib.sh"
start_server

# The chain, waiting for each job; -o json gives one Job message per job (protobuf's JSON mapping:
# proto field names, enums by name, 64-bit integers as strings, `response.<kind>` when done).
ctl -o json submit train --env CartPole-v1 --timesteps 5120 --seed 3 --wait >"$work/train.json"
check '[[ $? -eq 0 ]]' "train --wait"
train=$(json "$work/train.json" "d['id']")
check '[[ "$(json "$work/train.json" "d[\"state\"]")" == SUCCEEDED ]]' "train succeeded"
check '[[ "$(json "$work/train.json" "d[\"done\"]")" == True ]]' "train done"
check '[[ -f "$work/data/artifacts/$train.json" ]]' "teacher artifact on disk"
check '[[ "$(json "$work/train.json" "int(d[\"response\"][\"train\"][\"timesteps\"]) >= 5120 and int(d[\"spec\"][\"train\"][\"timesteps\"]) == 5120")" == True ]]' \
  "train result: timesteps (an int64, printed as a string)"
check '[[ "$(json "$work/train.json" "d[\"spec\"][\"train\"][\"seed\"], len(d[\"response\"][\"train\"][\"curve\"]) > 0")" == "3 True" ]]' \
  "train spec seed and training curve"
ctl -o json submit collect --teacher "$train" --steps 800 --wait >"$work/collect.json"
dataset=$(json "$work/collect.json" "d['id']")
check '[[ "$(json "$work/collect.json" "int(d[\"response\"][\"collect\"][\"rows\"])")" == 800 ]]' "collect rows"
check '[[ "$(json "$work/collect.json" "sum(int(c) for c in d[\"response\"][\"collect\"][\"class_counts\"])")" == 800 ]]' \
  "collect class counts add up to the rows"
ctl -o json submit distill --dataset "$dataset" --student tree --max-depth 2 --wait >"$work/tree.json"
tree=$(json "$work/tree.json" "d['id']")
check '[[ "$(json "$work/tree.json" "len(d[\"response\"][\"distill\"][\"feature_importances\"])")" == 4 ]]' "importances per feature"
check '[[ "$(json "$work/tree.json" "d[\"response\"][\"distill\"][\"tree\"][\"depth\"] <= 2 and d[\"response\"][\"distill\"][\"tree\"][\"n_leaves\"] <= 4")" == True ]]' "tree size"
check '[[ "$(json "$work/tree.json" "len(d[\"response\"][\"distill\"][\"tree\"][\"nodes\"]) == 2 * d[\"response\"][\"distill\"][\"tree\"][\"n_leaves\"] - 1")" == True ]]' \
  "typed tree: one node per leaf and split"
check '[[ "$(json "$work/tree.json" "0.5 < d[\"response\"][\"distill\"][\"train_accuracy\"] <= 1")" == True ]]' "train accuracy"
check '[[ "$(json "$work/tree.json" "d[\"spec\"][\"distill\"][\"student\"], d[\"spec\"][\"distill\"][\"method\"], d[\"spec\"][\"distill\"][\"tree\"][\"max_depth\"]")" == "STUDENT_TREE METHOD_BC 2" ]]' \
  "--max-depth is tree.max_depth; the stored spec names student and method"
ctl jobs get "$tree" >"$work/tree.txt"
check 'grep -q "^spec.tree  *max_depth=2" "$work/tree.txt" && grep -q "^result.n_leaves  *[1-4]$" "$work/tree.txt"' \
  "table output shows the typed spec and result"
check 'grep -q "^result.feature_importances  *Pole" "$work/tree.txt"' "table names the important features"
ctl -o json submit distill --dataset "$dataset" --student logreg --wait >"$work/logreg.json"
check '[[ "$(json "$work/logreg.json" "d[\"state\"], len(d[\"response\"][\"distill\"][\"logreg\"][\"feature_names\"])")" == "SUCCEEDED 4" ]]' "logreg distill"
ctl -o json submit distill --dataset "$dataset" --student tree --max-depth 2 --method dagger \
  --iterations 3 --wait >"$work/dagger.json"
check '[[ "$(json "$work/dagger.json" "d[\"state\"], d[\"response\"][\"distill\"][\"method\"], len(d[\"response\"][\"distill\"][\"rounds\"])")" == "SUCCEEDED METHOD_DAGGER 3" ]]' \
  "dagger distill: 3 rounds"
check '[[ "$(json "$work/dagger.json" "int(d[\"response\"][\"distill\"][\"aggregated_rows\"])")" == 2400 ]]' \
  "dagger aggregates 3 rounds of the dataset's 800 steps"
check '[[ "$(json "$work/dagger.json" "d[\"spec\"][\"distill\"][\"dagger\"][\"iterations\"]")" == 3 ]]' \
  "--iterations is dagger.iterations"
ctl submit distill --dataset "$dataset" --student tree --iterations 3 >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q -- "--iterations applies to --method dagger or viper only" "$work/err"' \
  "dagger options without --method dagger: refused, naming the flag"
ctl submit distill --dataset "$dataset" --student tree --method boosting >/dev/null 2>&1
check '[[ $? -eq 2 ]]' "unknown --method: usage error"
ctl -o json submit evaluate --policy "$tree" --episodes 7 --wait >"$work/eval.json"
check '[[ "$(json "$work/eval.json" "len(d[\"response\"][\"evaluate\"][\"returns\"])")" == 7 ]]' "returns per episode"
check '[[ "$(json "$work/eval.json" "(e := d[\"response\"][\"evaluate\"])[\"min_return\"] <= e[\"mean_return\"] <= e[\"max_return\"] and e[\"std_return\"] >= 0 and e[\"episodes\"] == 7")" == True ]]' "eval summary"
check '[[ "$(json "$work/eval.json" "0 <= d[\"response\"][\"evaluate\"][\"fidelity\"] <= 1")" == True ]]' "fidelity"
ctl submit evaluate --policy "$train" --episodes 3 --watch >"$work/out" 2>"$work/err"
check '[[ $? -eq 0 ]] && grep -q "SUCCEEDED" "$work/err"' "watch prints progress lines"
extra_jobs=0
if command -v script >/dev/null; then
  extra_jobs=1
  # On a terminal --watch redraws one progress bar instead.
  script -qec "$XRLCTL --server 127.0.0.1:$port submit evaluate --policy $train --episodes 3 --watch" \
    /dev/null >"$work/tty" 2>&1
  check 'grep -q "\[##############################\]" "$work/tty"' "progress bar on a terminal"
fi

# Artifacts over RPC: rules in three formats, explanations, downloads, uploads.
ctl rules get "$tree" --format text >"$work/rules.txt"
check 'grep -q "|--- Pole" "$work/rules.txt" && grep -q "class: Push cart" "$work/rules.txt"' "text rules with names"
ctl rules get "$tree" --format json --out "$work/rules.json"
check '[[ "$(json "$work/rules.json" "d[\"format\"]")" == xrl.tree_rules ]]' "json rules"
ctl rules get "$tree" --format dot >"$work/rules.dot"
check 'grep -q "digraph Tree" "$work/rules.dot"' "dot rules"
ctl rules get "$(json "$work/logreg.json" "d['id']")" >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "logreg student, which has no rules" "$work/err"' "rules of a logistic regression refused"
# Deployable students: ONNX (read back by Debian's onnx: /usr/bin/python3 has it) and C99
# (compiled by the system compiler).
logreg=$(json "$work/logreg.json" "d['id']")
ctl rules get "$tree" --format onnx --out "$work/tree.onnx"
check '/usr/bin/python3 -c "import onnx, sys; m = onnx.load(sys.argv[1]); onnx.checker.check_model(m, full_check=True); assert m.graph.node[0].op_type == \"TreeEnsembleClassifier\"" "$work/tree.onnx"' \
  "tree as ONNX"
ctl rules get "$logreg" --format onnx --out "$work/logreg.onnx"
check '/usr/bin/python3 -c "import onnx, sys; m = onnx.load(sys.argv[1]); onnx.checker.check_model(m, full_check=True); assert m.graph.node[0].op_type == \"LinearClassifier\"" "$work/logreg.onnx"' \
  "logistic regression as ONNX"
ctl rules get "$tree" --format c >"$work/tree.c"
check 'grep -q "int xrl_policy_cartpole_v1_tree(const float obs\[4\])" "$work/tree.c" && cc -std=c99 -pedantic -Wall -Werror -c "$work/tree.c" -o "$work/tree.o"' \
  "tree as C, compiled"
ctl rules get "$logreg" --format c --c-name lr --out "$work/lr.c"
check 'grep -q "int xrl_policy_lr(const float obs\[4\])" "$work/lr.c" && cc -std=c99 -pedantic -Wall -Werror -c "$work/lr.c" -o "$work/lr.o"' \
  "logistic regression as C, named"
ctl rules get "$tree" --format onnx >/dev/null 2>&1
check '[[ $? -eq 2 ]]' "onnx without --out is a usage error"
ctl -o json explain "$tree" --obs 0.01,0.02,0.03,0.4 >"$work/explain.json"
check '[[ "$(json "$work/explain.json" "len(d[\"tree\"][\"path\"]) >= 1 and \"logreg\" not in d and \"teacher\" not in d")" == True ]]' "tree explanation path"
check '[[ "$(json "$work/explain.json" "abs(sum(d[\"probabilities\"]) - 1) < 1e-9, [f[\"name\"] for f in d[\"observation\"]][2]")" == "True Pole Angle" ]]' \
  "explanation: probabilities and the named observation"
ctl explain "$tree" --obs 0.01,0.02,0.03,0.4 >"$work/explain.txt"
check 'grep -q "because Pole" "$work/explain.txt"' "explanation names features"
ctl -o json explain "$train" --obs 0,0,0,0 >"$work/explain2.json"
check '[[ "$(json "$work/explain2.json" "len(d[\"teacher\"][\"sensitivity\"])")" == 4 ]]' "teacher explanation: a sensitivity per feature"
ctl explain "$train" --obs 0,0,0,0 >"$work/explain2.txt"
check 'grep -q "value estimate" "$work/explain2.txt" && grep -q "Pole Angular Velocity" "$work/explain2.txt"' \
  "teacher explanation table"
ctl -o json explain "$(json "$work/logreg.json" "d['id']")" --obs 0.01,0.02,0.03,0.4 >"$work/explain3.json"
check '[[ "$(json "$work/explain3.json" "len(d[\"logreg\"][\"contributions\"]) >= 1 and len(d[\"logreg\"][\"contributions\"][0][\"features\"])")" == 4 ]]' \
  "logistic-regression explanation: contributions per feature"
# Counterfactuals (issue 17): each per-feature change flips the tree's action (checked by asking
# again at the new value), smallest scaled change first; the teacher has none.
check '[[ "$(json "$work/explain.json" "len(d[\"counterfactuals\"]) >= 1 and d[\"counterfactuals\"] == sorted(d[\"counterfactuals\"], key=lambda c: c[\"scaled_change\"]) and all(c[\"action\"] != d[\"action\"] for c in d[\"counterfactuals\"]) and len(d[\"feature_std\"]) == 4")" == True ]]' \
  "tree counterfactuals: sorted, each to another action"
cf=$(json "$work/explain.json" "(lambda c, o: ','.join(repr(c['value']) if i == c['feature'] else repr(v) for i, v in enumerate(o)))(d['counterfactuals'][0], [0.01, 0.02, 0.03, 0.4])")
ctl -o json explain "$tree" --obs "$cf" >"$work/explain_cf.json"
check '[[ "$(json "$work/explain_cf.json" "d[\"action\"]")" == "$(json "$work/explain.json" "d[\"counterfactuals\"][0][\"action\"]")" ]]' \
  "the first counterfactual's value does switch the action"
check '[[ "$(json "$work/explain2.json" "d.get(\"counterfactuals\", []) == [] and \"nearest_counterfactual\" not in d")" == True ]]' "no counterfactuals for a teacher"
ctl explain "$tree" --obs 0.01,0.02,0.03,0.4 | grep -q "what would change the action"
check '[[ $? -eq 0 ]]' "table output shows counterfactuals"
# Region queries: leaves meeting a box, shares of the teacher's states, exact action answers.
ctl -o json explain regions "$tree" --where "Pole Angular Velocity>0.5" --action 1 >"$work/regions.json"
check '[[ "$(json "$work/regions.json" "len(d[\"regions\"]) >= 1 and all(float(r[\"upper\"][3]) > 0.5 for r in d[\"regions\"]) and d[\"chooses_action\"] and len(d[\"witness\"]) == 4 and float(d[\"witness\"][3]) > 0.5")" == True ]]' \
  "regions meet the box; the tree pushes right somewhere in it"
ctl -o json explain regions "$tree" >"$work/regions_all.json"
check '[[ "$(json "$work/regions_all.json" "abs(sum(r[\"share_in_leaf\"] for r in d[\"regions\"]) - 1) < 1e-9")" == True ]]' \
  "the whole space: every leaf, shares sum to 1"
ctl explain regions "$tree" --where "Pole Wobble>1" >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "Pole Wobble" "$work/err" && grep -q "Pole Angle" "$work/err"' \
  "unknown feature in a region query: named, with the known names"
ctl explain regions "$tree" --where "Pole Angle>0.1,Pole Angle<0.05" >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -qi "empty" "$work/err"' "empty query box refused"
# A return-tuned depth-2 tree with a small budget: its search return never falls below its start's.
# --exhaustive-grid reaches the stored spec (CartPole-v1 tunes have one start whatever it is).
ctl -o json submit distill --dataset "$dataset" --student tree --max-depth 2 --method tune --budget 40 \
  --search-episodes 10 --exhaustive-grid 16 --wait >"$work/tune.json"
check '[[ "$(json "$work/tune.json" "(t := d[\"response\"][\"distill\"][\"tune\"])[\"search_return\"] >= t[\"start_search_return\"] and 0 < int(t[\"evaluations\"]) <= 40 and len(t[\"start_tree\"][\"nodes\"]) >= 1 and d[\"spec\"][\"distill\"][\"tune\"][\"search_episodes\"] == 10 and d[\"spec\"][\"distill\"][\"tune\"][\"exhaustive_grid\"] == 16 and t[\"start\"] == \"imitation\"")" == True ]]' \
  "tune: search return >= start, budget and grid kept, start tree recorded, imitation start"
ctl submit distill --dataset "$dataset" --student logreg --method tune >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q -- "--method tune tunes axis-aligned trees only" "$work/err"' "tune of a logistic regression refused"
ctl explain "$tree" --obs 1,2,3 >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "observation: observation has 3 values" "$work/err"' "wrong observation length"
ctl artifacts download "$train" --out "$work/teacher.json"
check 'cmp -s "$work/teacher.json" "$work/data/artifacts/$train.json"' "download equals the stored artifact"
ctl -o json datasets upload "$DATA/reference/CartPole-v1_ppo_10k.csv" --env CartPole-v1 >"$work/upload.json"
upload=$(json "$work/upload.json" "d['id']")
check '[[ "$(json "$work/upload.json" "d[\"kind\"], int(d[\"response\"][\"upload\"][\"rows\"])")" == "upload 10000" ]]' "upload rows"
ctl -o json submit distill --dataset "$upload" --student tree --max-depth 3 --wait >"$work/ref.json"
check '[[ "$(json "$work/ref.json" "d[\"response\"][\"distill\"][\"train_accuracy\"]")" == 0.9253 ]]' "uploaded dataset gives scikit-learn's depth-3 accuracy"
ctl submit distill --dataset "$upload" --student tree --method viper >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "needs a dataset collected from a teacher" "$work/err"' \
  "viper on an uploaded dataset (no teacher): refused"
printf 'obs_0,obs_1,obs_2,obs_3,action\n0,0,0,0,1\n0,0,x,0,1\n' >"$work/bad.csv"
ctl datasets upload "$work/bad.csv" --env CartPole-v1 >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "CSV line 3, column 3" "$work/err"' "bad CSV names line and column"
# Issue 15: 1e300 became infinity, then JSON null, and every distill on it failed later.
printf 'obs_0,obs_1,obs_2,obs_3,action\n0,1e300,0,0,1\n' >"$work/huge.csv"
ctl datasets upload "$work/huge.csv" --env CartPole-v1 >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "column 2: .1e300. is outside the float32 range" "$work/err"' \
  "a value beyond float32 is refused at upload"

# A continuous-action upload (float actions): a regression tree whose R^2 on the data is
# scikit-learn's (0.407032 at depth 3, reference/sklearn_regression_reference.json; the service
# scores the float32, clipped actions, hence the margin), its rules with leaf values, an explanation
# with the action value, and the students a continuous dataset does not take.
ctl -o json datasets upload "$DATA/reference/Pendulum-v1_controller_10k.csv" --env Pendulum-v1 \
  >"$work/cupload.json"
cupload=$(json "$work/cupload.json" "d['id']")
check '[[ "$(json "$work/cupload.json" "int(d[\"response\"][\"upload\"][\"rows\"])")" == 10000 ]]' "continuous upload rows"
ctl -o json submit distill --dataset "$cupload" --student tree --max-depth 3 --wait >"$work/cref.json"
check '[[ "$(json "$work/cref.json" "abs(d[\"response\"][\"distill\"][\"train_r_squared\"] - 0.407032031132901) < 1e-4")" == True ]]' "regression tree R^2 is scikit-learn's"
ctree=$(json "$work/cref.json" "d['id']")
ctl rules get "$ctree" --format text >"$work/crules.txt"
check 'grep -q "|--- Torque = " "$work/crules.txt"' "regression rules show leaf values"
ctl -o json explain "$ctree" --obs 1,0,0 >"$work/cexplain.json"
check '[[ "$(json "$work/cexplain.json" "len(d[\"action_values\"]), d[\"action_name\"].startswith(\"Torque = \")")" == "1 True" ]]' "explain gives the action value"
ctl submit distill --dataset "$cupload" --student logreg >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q -- "--student: --student logreg is for discrete-action" "$work/err"' "logreg refused for a continuous dataset"

# PPO overrides from a file, read as xrl.v1.PpoOverrides: the stored spec has them, and the
# preset's value for every key the file leaves out.
printf '{"n_steps": 64, "hidden": [16]}\n' >"$work/ppo.json"
ctl -o json submit train --env CartPole-v1 --timesteps 1024 --config "$work/ppo.json" --wait \
  >"$work/small.json"
check '[[ "$(json "$work/small.json" "(c := d[\"spec\"][\"train\"][\"config\"])[\"n_steps\"], c[\"hidden\"], c[\"num_envs\"], d[\"state\"]")" == "64 [16] 8 SUCCEEDED" ]]' \
  "--config overrides n_steps and hidden, the preset keeps num_envs"
# A mistake in the file is refused before anything is submitted, naming the key.
printf '{"n_steps": 64, "n_stepz": 3}\n' >"$work/typo.json"
ctl submit train --env CartPole-v1 --config "$work/typo.json" >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "n_stepz" "$work/err" && grep -q -- "--config" "$work/err"' \
  "unknown key in --config: refused (exit 1), naming the key"
printf '{"num_envs": "eight"}\n' >"$work/mistyped.json"
ctl submit train --env CartPole-v1 --config "$work/mistyped.json" >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "num_envs" "$work/err"' "mistyped value in --config: refused, naming the key"
printf '{"tree": {"max_depth": 2, "min_samples_leaf": 5, "criterion": "entropy"}}\n' >"$work/options.json"
ctl -o json submit distill --dataset "$dataset" --student tree --options "$work/options.json" --wait \
  >"$work/opt.json"
check '[[ "$(json "$work/opt.json" "(t := d[\"spec\"][\"distill\"][\"tree\"])[\"min_samples_leaf\"], t[\"criterion\"], d[\"response\"][\"distill\"][\"tree\"][\"criterion\"]")" == "5 entropy entropy" ]]' \
  "distill --options: typed tree options reach the fit"
printf '{"tree": {"depth": 2}}\n' >"$work/badopt.json"
ctl submit distill --dataset "$dataset" --student tree --options "$work/badopt.json" >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "depth" "$work/err" && grep -q -- "--options" "$work/err"' \
  "unknown key in --options: refused, naming it"

# Listing: the basic view by default (no results, no progress figures), every page followed.
jobs_so_far=$((14 + extra_jobs))  # with the tuned tree and the continuous upload and its tree
ctl -o json jobs list >"$work/list.json"
check '[[ "$(json "$work/list.json" "len(d[\"jobs\"]), d[\"next_page_token\"]")" == "$jobs_so_far " ]]' "every job listed"
check '[[ "$(json "$work/list.json" "d[\"jobs\"][0][\"id\"]")" == "$train" ]]' "submission order"
check '[[ "$(json "$work/list.json" "[int(j[\"sequence\"]) for j in d[\"jobs\"]] == list(range(1, len(d[\"jobs\"]) + 1))")" == True ]]' \
  "sequence numbers 1, 2, ... in listing order"
check '[[ "$(json "$work/list.json" "any(\"response\" in j or \"metrics\" in j for j in d[\"jobs\"])")" == False ]]' \
  "jobs list defaults to the basic view: no response, no metrics"
check '[[ "$(json "$work/list.json" "all(\"spec\" in j for j in d[\"jobs\"])")" == True ]]' "the basic view keeps the spec"
ctl -o json jobs list --view full >"$work/full.json"
check '[[ "$(json "$work/full.json" "all(\"response\" in j for j in d[\"jobs\"] if j[\"state\"] == \"SUCCEEDED\") and len(d[\"jobs\"]) == $jobs_so_far")" == True ]]' \
  "jobs list --view full has every succeeded job's response"
check '[[ "$(json "$work/full.json" "int(d[\"jobs\"][0][\"response\"][\"train\"][\"timesteps\"]) >= 5120")" == True ]]' \
  "the full listing carries typed results"
ctl -o json jobs list --page-size 2 >"$work/paged.json"
check '[[ "$(json "$work/paged.json" "[j[\"id\"] for j in d[\"jobs\"]]")" == "$(json "$work/list.json" "[j[\"id\"] for j in d[\"jobs\"]]")" ]]' \
  "pages of 2 give the same $jobs_so_far jobs in the same order"
ctl -o json jobs list --page-size 1000 --view full --kind distill >"$work/one.json"
check '[[ "$(json "$work/one.json" "len(d[\"jobs\"])")" == 7 ]]' "filter by kind"
ctl jobs list --page-size 3 >"$work/list.txt"
check '[[ $(grep -c "^j[0-9a-f]\{16\} " "$work/list.txt") -eq $jobs_so_far ]]' "table listing over pages of 3"
check 'grep -q "^$train  *train  *SUCCEEDED  *100%  *CartPole-v1" "$work/list.txt"' "table row: id, kind, state, progress, env"
ctl -o json jobs get "$tree" --view basic >"$work/basic.json"
check '[[ "$(json "$work/basic.json" "\"response\" in d, d[\"state\"], d[\"done\"]")" == "False SUCCEEDED True" ]]' \
  "jobs get --view basic leaves the response out"
ctl jobs list --view everything >/dev/null 2>&1
check '[[ $? -eq 2 ]]' "bad --view is a usage error"

# Cancellation of a running job, honoured quickly; the watch then fails with exit 1.
ctl -o json submit train --env Acrobot-v1 --timesteps 50000000 >"$work/long.json"
long=$(json "$work/long.json" "d['id']")
check 'wait_state "$long" RUNNING' "long job runs"
ctl jobs cancel "$long" >/dev/null
check 'wait_state "$long" CANCELLED' "cancelled within 10 s"
ctl jobs watch "$long" >/dev/null 2>&1
check '[[ $? -eq 1 ]]' "watch of a cancelled job exits 1"

# Bad input: clear messages and exit codes; nothing stored changes.
ctl submit train --env Pong-v5 >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q -- "--env: unknown environment" "$work/err"' "unknown env, naming the flag"
ctl submit collect --teacher "$tree" >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "a train or import job is needed" "$work/err"' "wrong-kind reference"
ctl submit collect --teacher j0000000000000000 >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "NOT_FOUND" "$work/err"' "missing reference"
ctl jobs get ../../etc/passwd >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "INVALID_ARGUMENT" "$work/err"' "malformed id"
ctl submit distill --dataset "$dataset" --student forest >/dev/null 2>&1
check '[[ $? -eq 2 ]]' "bad --student is a usage error"
ctl submit train --env CartPole-v1 --timesteps -1 >/dev/null 2>&1
check '[[ $? -eq 2 ]]' "negative timesteps is a usage error"
ctl submit train --env CartPole-v1 --timesteps 0 >/dev/null 2>&1
check '[[ $? -eq 2 ]]' "zero timesteps is a usage error (leave it out for the preset's)"
# Admission control (issue 15): work far beyond the machine is refused before it starts.
ctl pipeline --env CartPole-v1 --steps 10000000 >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q -- "RESOURCE_EXHAUSTED: --steps: 10000000 dataset rows exceed this server.s limit of 2000000 (xrld --max-dataset-rows)" "$work/err"' \
  "a 10M-row pipeline is refused naming the limit"
ctl submit train --env CartPole-v1 --timesteps 1 >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q -- "--timesteps: 1 is less than one rollout" "$work/err"' \
  "fewer timesteps than one rollout is refused, saying the least"
ctl submit train --env CartPole-v1 --seed -1 >/dev/null 2>&1
check '[[ $? -eq 2 ]]' "negative seed is a usage error"
ctl submit train --env CartPole-v1 --config "$work/no-such.json" >/dev/null 2>&1
check '[[ $? -eq 2 ]]' "missing --config file is a usage error"
ctl jobs cancel j00000000000000ff >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "NOT_FOUND" "$work/err"' "cancel of an unknown job"
ctl explain "$dataset" --obs 0,0,0,0 >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "is a collect job; a train or import or distill job is needed" "$work/err"' "explain of a dataset"
ctl artifacts download "$(json "$work/eval.json" "d['id']")" --out "$work/none.json" >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "has no artifact" "$work/err" && [[ ! -e "$work/none.json" ]]' "evaluate jobs have no artifact"
ctl rules get "$tree" --format yaml >/dev/null 2>&1
check '[[ $? -eq 2 ]]' "bad rules format is a usage error"
ctl jobs delete "$train" >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "is used by job" "$work/err"' "delete of a referenced job refused"
check '[[ -f "$work/data/artifacts/$train.json" ]]' "refused delete kept the artifact"

# SIGKILL during training: after a restart the finished jobs and artifacts are served and the
# interrupted job runs again from the start.
ctl -o json submit train --env MountainCar-v0 --timesteps 300000 >"$work/killed.json"
killed=$(json "$work/killed.json" "d['id']")
check 'wait_state "$killed" RUNNING' "job running before the kill"
kill -KILL "$server_pid"
wait "$server_pid" 2>/dev/null
start_server
ctl -o json jobs get "$tree" >"$work/tree2.json"
check '[[ "$(json "$work/tree2.json" "d[\"response\"]")" == "$(json "$work/tree.json" "d[\"response\"]")" ]]' "finished job survives SIGKILL (the whole result)"
ctl -o json jobs watch "$killed" >"$work/killed2.json" 2>/dev/null
check '[[ $? -eq 0 && "$(json "$work/killed2.json" "d[\"state\"]")" == SUCCEEDED ]]' "interrupted job re-ran to success"
ctl -o json submit evaluate --policy "$tree" --episodes 7 --wait >"$work/eval2.json"
check '[[ "$(json "$work/eval2.json" "d[\"response\"][\"evaluate\"][\"returns\"]")" == "$(json "$work/eval.json" "d[\"response\"][\"evaluate\"][\"returns\"]")" ]]' "artifact after restart gives the same returns"
ctl jobs delete "$(json "$work/eval2.json" "d['id']")" >/dev/null
check '[[ $? -eq 0 ]]' "delete a finished job"

kill -TERM "$server_pid"
wait "$server_pid"
check '[[ $? -eq 0 ]]' "graceful shutdown"
server_pid=""

# Bearer-token authentication: every RPC needs the token; health checks do not.
echo "s3cret-token" >"$work/token"
echo "wrong" >"$work/wrong"
# Hygiene (issue 15): a token file others can read is refused, naming the fix.
chmod 644 "$work/token"
"$XRLD" --listen 127.0.0.1:0 --data-dir "$work/data-auth" --auth-token-file "$work/token" \
  >"$work/err" 2>&1
check '[[ $? -eq 1 ]] && grep -q "readable or writable by others (mode 0644): run chmod 600" "$work/err"' \
  "token file readable by others refused"
chmod 600 "$work/token"
# Both sides read the same token from a file with surrounding blanks.
printf '  s3cret-token \t\nsecond line\n' >"$work/token-blanks"
chmod 600 "$work/token-blanks"
rm -f "$work/port"
"$XRLD" --listen 127.0.0.1:0 --port-file "$work/port" --data-dir "$work/data-auth" \
  --auth-token-file "$work/token" >>"$work/xrld.log" 2>&1 &
server_pid=$!
for _ in $(seq 1 100); do [[ -s "$work/port" ]] && break; sleep 0.05; done
port=$(cat "$work/port")
ctl jobs list >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "UNAUTHENTICATED" "$work/err"' "no token: UNAUTHENTICATED"
ctl envs list >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "UNAUTHENTICATED" "$work/err"' "environment service needs the token too"
ctl --token-file "$work/wrong" jobs list >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "UNAUTHENTICATED" "$work/err"' "wrong token refused"
ctl --token-file "$work/token" jobs list >/dev/null
check '[[ $? -eq 0 ]]' "right token accepted"
XRL_TOKEN_FILE="$work/token" ctl envs list >/dev/null
check '[[ $? -eq 0 ]]' "token from XRL_TOKEN_FILE"
ctl --token-file "$work/token-blanks" envs list >/dev/null 2>"$work/err"
check '[[ $? -eq 0 ]] && ! grep -q warning "$work/err"' "xrlctl strips the token as xrld does"
ctl --token-file "$work/wrong" jobs list >/dev/null 2>"$work/err"
check 'grep -q "warning: --token-file .* is readable or writable by others" "$work/err"' \
  "xrlctl warns about a token file others can read"
# Everything under the data dir is the owner's alone.
check '[[ $(stat -c %a "$work/data-auth") == 700 && $(stat -c %a "$work/data-auth/jobs.db") == 600 ]]' \
  "data dir 0700, jobs.db 0600"
kill -TERM "$server_pid"
wait "$server_pid"
server_pid=""

# TLS: a client that trusts the certificate connects; a plaintext client cannot.
openssl req -x509 -newkey rsa:2048 -nodes -keyout "$work/key.pem" -out "$work/cert.pem" -days 1 \
  -subj "/CN=localhost" -addext "subjectAltName=IP:127.0.0.1,DNS:localhost" >/dev/null 2>&1
rm -f "$work/port"
"$XRLD" --listen 127.0.0.1:0 --port-file "$work/port" --data-dir "$work/data-tls" \
  --tls-cert "$work/cert.pem" --tls-key "$work/key.pem" >>"$work/xrld.log" 2>&1 &
server_pid=$!
for _ in $(seq 1 100); do [[ -s "$work/port" ]] && break; sleep 0.05; done
port=$(cat "$work/port")
ctl --tls-ca "$work/cert.pem" envs list >/dev/null
check '[[ $? -eq 0 ]]' "TLS client connects"
ctl --timeout 3 envs list >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]]' "plaintext client refused by a TLS server"
"$XRLD" --listen 127.0.0.1:0 --data-dir "$work/data-x" --tls-cert "$work/cert.pem" >/dev/null 2>"$work/err"
check '[[ $? -eq 2 ]] && grep -q "given together" "$work/err"' "--tls-cert without --tls-key"
openssl req -x509 -newkey rsa:2048 -nodes -keyout "$work/key2.pem" -out "$work/cert2.pem" -days 1 \
  -subj "/CN=other" >/dev/null 2>&1
"$XRLD" --listen 127.0.0.1:0 --data-dir "$work/data-x" --tls-cert "$work/cert.pem" \
  --tls-key "$work/key2.pem" >"$work/err" 2>&1
check '[[ $? -eq 1 ]] && grep -q "is the private key of" "$work/err"' \
  "a key that is not the certificate's is named as such"
"$XRLD" --listen 127.0.0.1:0 --data-dir "$work/data-x" --max-rpc-threads 3 >/dev/null 2>"$work/err"
check '[[ $? -eq 2 ]] && grep -q "max-rpc-threads 3 is out of range: allowed 16..4096" "$work/err"' \
  "--max-rpc-threads range"
kill -TERM "$server_pid"
wait "$server_pid"
server_pid=""

finish
