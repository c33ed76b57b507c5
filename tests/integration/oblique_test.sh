#!/usr/bin/env bash
# End to end: oblique-tree students (issue 27) through the real xrld and xrlctl: uploaded
# reference datasets of both action kinds distilled with --student oblique, the typed result,
# the rules (text with feature names, json version 2, dot), evaluate, the per-decision
# explanation with its terms, and the refusals of what is not built for oblique trees yet
# (onnx and c exports, regions).
# Usage: oblique_test.sh XRLD XRLCTL TESTDATA_DIR
set -uo pipefail

XRLD=$1
XRLCTL=$2
DATA=$3
# shellcheck source=tests/integration/lib.sh
source "$(dirname "$0")/lib.sh"
start_server

ctl -o json datasets upload "$DATA/reference/CartPole-v1_ppo_10k.csv" --env CartPole-v1 \
  >"$work/up.json"
check '[[ $? -eq 0 ]]' "upload the CartPole-v1 reference dataset"
dataset=$(json "$work/up.json" "d['id']")
ctl -o json submit distill --dataset "$dataset" --student oblique --max-depth 1 \
  --max-split-features 2 --wait >"$work/oblique.json"
check '[[ "$(json "$work/oblique.json" "d[\"state\"]")" == SUCCEEDED ]]' "oblique distill succeeded"
oblique=$(json "$work/oblique.json" "d['id']")
check '[[ "$(json "$work/oblique.json" "(s := d[\"spec\"][\"distill\"])[\"student\"], s[\"oblique\"][\"max_depth\"], s[\"oblique\"][\"max_split_features\"], s[\"oblique\"][\"criterion\"]")" == "STUDENT_OBLIQUE 1 2 gini" ]]' \
  "the stored spec: student, --max-depth and --max-split-features in oblique, defaults filled"
check '[[ "$(json "$work/oblique.json" "len((n := d[\"response\"][\"distill\"][\"tree\"][\"nodes\"][0])[\"split_features\"]) == 2 and max(abs(w) for w in n[\"split_weights\"]) == 1.0")" == True ]]' \
  "the typed tree's root is an oblique split, largest weight 1"
check '[[ "$(json "$work/oblique.json" "d[\"response\"][\"distill\"][\"train_accuracy\"] > 0.85 and d[\"response\"][\"distill\"][\"oblique_rounding\"].get(\"changed_rows\", 0) == 0")" == True ]]' \
  "one oblique split imitates the teacher; rounding changed no row's decision"

ctl rules get "$oblique" --format text >"$work/rules.txt"
check 'grep -qE "^\|--- Pole [A-Za-z ]+ [+-] [0-9.e-]+ \* Pole [A-Za-z ]+ <= " "$work/rules.txt"' \
  "text rules print the weighted sum with feature names"
ctl rules get "$oblique" --format json --out "$work/rules.json"
check '[[ "$(json "$work/rules.json" "d[\"version\"], len(d[\"tree\"][\"split_weights\"])")" == "2 2" ]]' \
  "json rules: version 2 with the split's weights"
ctl rules get "$oblique" --format dot >"$work/rules.dot"
check 'grep -q " \* Pole" "$work/rules.dot"' "dot rules"
ctl rules get "$oblique" --format c >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "FAILED_PRECONDITION" "$work/err" && grep -q "onnx and c export axis-aligned trees only" "$work/err"' \
  "c export of an oblique tree refused, naming what is built"
ctl rules get "$oblique" --format onnx --out "$work/o.onnx" >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "not built for oblique trees yet" "$work/err"' "onnx export refused"
ctl explain regions "$oblique" --where "Pole Angle>0" >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "regions .* not built for oblique trees yet" "$work/err"' "regions refused"

ctl -o json explain "$oblique" --obs 0,0,0.05,0.1 >"$work/explain.json"
check '[[ $? -eq 0 ]]' "explain a decision of the oblique tree"
check '[[ "$(json "$work/explain.json" "(p := d[\"tree\"][\"path\"][0]) and len(p[\"terms\"]) == 2 and abs(sum(t[\"contribution\"] for t in p[\"terms\"]) - p[\"value\"]) < 1e-9")" == True ]]' \
  "the path's oblique test lists its terms, whose contributions add up to the sum"

ctl -o json submit evaluate --policy "$oblique" --episodes 5 --wait >"$work/eval.json"
check '[[ "$(json "$work/eval.json" "d[\"state\"], len(d[\"response\"][\"evaluate\"][\"returns\"])")" == "SUCCEEDED 5" ]]' \
  "evaluate the oblique tree"

# A continuous-action dataset: regression leaves through the same student.
ctl -o json datasets upload "$DATA/reference/MountainCarContinuous-v0_controller_10k.csv" \
  --env MountainCarContinuous-v0 >"$work/up2.json"
car=$(json "$work/up2.json" "d['id']")
ctl -o json submit distill --dataset "$car" --student oblique --max-depth 2 --wait >"$work/car.json"
check '[[ "$(json "$work/car.json" "d[\"state\"], d[\"spec\"][\"distill\"][\"oblique\"][\"criterion\"], d[\"response\"][\"distill\"][\"train_r_squared\"] > 0.5")" == "SUCCEEDED squared_error True" ]]' \
  "oblique regression tree of a continuous-action dataset"
ctl rules get "$(json "$work/car.json" "d['id']")" --format text >"$work/car.txt"
check 'grep -q "Force = " "$work/car.txt"' "its rules name the action"

ctl submit distill --dataset "$dataset" --student oblique --max-depth 9 >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q -- "--max-depth" "$work/err" && grep -q "allowed 1..8" "$work/err"' \
  "depth out of range: refused naming the field and the range"
ctl submit distill --dataset "$dataset" --student oblique --method tune >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q -- "--method tune tunes axis-aligned trees only" "$work/err"' \
  "tuning oblique trees is refused in the CLI's terms"

finish
