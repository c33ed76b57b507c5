#!/usr/bin/env bash
# Bit-identical resume (issue 15): a training job whose xrld is SIGKILLed at 10 random moments
# and restarted each time resumes from its last checkpoint and ends with the same model file,
# byte for byte, as an uninterrupted run of the same spec on another data dir; then a DAgger
# distill of that teacher, killed 3 times, ends with the tree file of the same spec run whole.
# Usage: resume_test.sh XRLD XRLCTL
# XRL_RESUME_TIMESTEPS and XRL_RESUME_CHECKPOINT_SECONDS change the job's length and the
# checkpoint interval (bench/resume_bench.sh uses them); the last line but one reports the wall
# times of both runs.
set -uo pipefail
XRLD=$1
XRLCTL=$2
source "$(dirname "$0")/lib.sh"

# start_in DIR [FLAGS...]: xrld on DIR (one worker), sets port and server_pid.
start_in() {
  local dir=$1
  shift
  rm -f "$work/port"
  "$XRLD" --listen 127.0.0.1:0 --port-file "$work/port" --data-dir "$dir" --workers 1 "$@" \
    >>"$work/xrld.log" 2>&1 &
  server_pid=$!
  for _ in $(seq 1 200); do [[ -s "$work/port" ]] && break; sleep 0.05; done
  [[ -s "$work/port" ]] || { echo "FAIL: xrld did not start"; cat "$work/xrld.log"; exit 1; }
  port=$(cat "$work/port")
}
# About 14 s uninterrupted on an idle machine (85,000 steps/s), twice the most running time ten
# kills take (10 x 0.6 s), so even a machine twice as fast is still training at the tenth.
# Rollouts of 8 x 256 steps keep the curve, and so each checkpoint, small (~590 iterations).
echo '{"n_steps": 256}' >"$work/config.json"
spec=(submit train --env CartPole-v1 --seed 11 --timesteps "${XRL_RESUME_TIMESTEPS:-1200000}"
  --config "$work/config.json")
interval=${XRL_RESUME_CHECKPOINT_SECONDS:-0.2}
submit() { ctl -o json "${spec[@]}" | python3 -c "import json,sys; print(json.load(sys.stdin)['id'])"; }
await_done() {  # await_done ID SECONDS
  for _ in $(seq 1 $(($2 * 10))); do
    ctl -o json jobs get "$1" --view basic >"$work/poll.json" 2>/dev/null
    case "$(json "$work/poll.json" "d['state']" 2>/dev/null)" in
      SUCCEEDED | FAILED | CANCELLED) return 0 ;;
    esac
    sleep 0.1
  done
  return 1
}

# kill_during ID KIND DELAY...: for each DELAY, waits until the job (one that has not started
# before) has started on the current server (its log's next "(KIND) started"), lets it run DELAY
# seconds, then SIGKILLs xrld and restarts it, unless the job has ended by then; sets `kills` to
# the number of kills.
kill_during() {
  local id=$1 kind=$2 delay
  shift 2
  kills=0
  for delay in "$@"; do
    for _ in $(seq 1 1200); do
      [[ $(grep -c "job $id ($kind) started" "$work/xrld.log") -gt $kills ]] && break
      sleep 0.05
    done
    sleep "$delay"
    grep -q "job $id SUCCEEDED" "$work/xrld.log" && break
    kill -KILL "$server_pid"
    wait "$server_pid" 2>/dev/null
    kills=$((kills + 1))
    start_in "$work/killed" --checkpoint-seconds "$interval"
  done
}

# 1. Uninterrupted, checkpoints off.
start_in "$work/plain" --checkpoint-seconds 0
t0=$(date +%s.%N)
plain=$(submit)
check 'await_done "$plain" 300' "the uninterrupted run ends"
t1=$(date +%s.%N)
check '[[ "$(json "$work/poll.json" "d[\"state\"]")" == SUCCEEDED ]]' "and succeeds"
ctl artifacts download "$plain" --out "$work/plain.json" >/dev/null
ctl -o json jobs get "$plain" >"$work/plain_job.json"
kill -TERM "$server_pid"
wait "$server_pid" 2>/dev/null
check '! grep -q "resumed from its checkpoint" "$work/xrld.log"' "no checkpoint is taken with --checkpoint-seconds 0"

# 2. The same spec, SIGKILLed at 10 random moments; checkpoints every $interval s.
: >"$work/xrld.log"
start_in "$work/killed" --checkpoint-seconds "$interval"
t2=$(date +%s.%N)
killed=$(submit)
# Each kill comes 0.3..0.6 s (fixed-seed random) after the run started on the restarted server,
# as its log says: moments of the job's own running time, so a loaded machine changes when they
# come, not whether the job is still running then.
mapfile -t delays < <(python3 -c "
import random
r = random.Random(20261218)
print(*(round(r.uniform(0.3, 0.6), 3) for _ in range(10)), sep='\n')")
kill_during "$killed" train "${delays[@]}"
tkills=$kills
check '[[ $kills -eq 10 ]]' "the job was still running at each of the 10 kills (killed $kills times)"
check 'await_done "$killed" 300' "the killed job ends after its last restart"
t3=$(date +%s.%N)
check '[[ "$(json "$work/poll.json" "d[\"state\"]")" == SUCCEEDED ]]' "and succeeds"
ctl artifacts download "$killed" --out "$work/killed.json" >/dev/null
check 'cmp -s "$work/plain.json" "$work/killed.json"' "its model file is byte-identical to the uninterrupted run's"

# Every restart after the first checkpoint resumed, never from an earlier point than before.
grep -o "resumed from its checkpoint at [0-9]*" "$work/xrld.log" | awk '{print $NF}' >"$work/resumed.txt"
resumed=$(wc -l <"$work/resumed.txt")
check '[[ $resumed -ge 8 ]]' "at least 8 of the 10 restarts resumed from a checkpoint ($resumed did)"
check 'sort -n -c "$work/resumed.txt" 2>/dev/null' "resumed timesteps never go back: $(tr '\n' ' ' <"$work/resumed.txt")"
check '! grep -q "checkpoint was not used\|checkpoint cannot be used" "$work/xrld.log"' "no checkpoint was refused"
ctl -o json jobs get "$killed" >"$work/final.json"
curve() { json "$1" "[(p['timesteps'], p['mean_return']) for p in d['response']['train']['curve']]"; }
check '[[ "$(curve "$work/final.json")" == "$(curve "$work/plain_job.json")" ]]' "its training curve is the uninterrupted run's, point for point"
# 3. A DAgger distill of that teacher, SIGKILLed 3 times, ends with the same tree file as the same
# spec run uninterrupted on the same server: DAgger resumes from its rounds' checkpoints.
collect=$(ctl -o json submit collect --teacher "$killed" --steps 1500 --wait | python3 -c "import json,sys; print(json.load(sys.stdin)['id'])")
echo '{"dagger": {"eval_episodes": 20}}' >"$work/dagger.json"
distill=(submit distill --dataset "$collect" --student tree --max-depth 3 --method dagger
  --iterations 20 --steps-per-iteration 20000 --options "$work/dagger.json")
ref=$(ctl -o json "${distill[@]}" --wait | python3 -c "import json,sys; print(json.load(sys.stdin)['id'])")
ctl artifacts download "$ref" --out "$work/ref_tree.json" >/dev/null
dagger=$(ctl -o json "${distill[@]}" | python3 -c "import json,sys; print(json.load(sys.stdin)['id'])")
kill_during "$dagger" distill 0.5 0.4 0.6
dkills=$kills
check '[[ $dkills -eq 3 ]]' "the distill was still running at each of the 3 kills (killed $dkills times)"
check 'await_done "$dagger" 300' "the killed DAgger distill ends"
ctl artifacts download "$dagger" --out "$work/dagger_tree.json" >/dev/null
check 'cmp -s "$work/ref_tree.json" "$work/dagger_tree.json"' "its tree file is byte-identical to the uninterrupted distill's (after $dkills kills)"
check 'grep -q "job $dagger: resumed from its checkpoint at [0-9]* rollout steps" "$work/xrld.log"' "a restart resumed the DAgger rounds"
python3 - "$t0" "$t1" "$t2" "$t3" "$tkills" <<'PY'
import sys
t0, t1, t2, t3, kills = map(float, sys.argv[1:])
print(f"uninterrupted {t1 - t0:.1f} s; with {kills:.0f} kills {t3 - t2:.1f} s")
PY
kill -TERM "$server_pid"
wait "$server_pid" 2>/dev/null
[[ $failures -eq 0 ]] || { cat "$work/xrld.log"; }
finish
