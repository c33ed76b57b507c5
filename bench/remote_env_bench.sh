#!/usr/bin/env bash
# The environment bridge's throughput against the same Python environment stepped in a plain
# Python loop, in the same run: a pure-Python CartPole-v1 (tests/integration/envs/py_cartpole.py)
# served by `python -m xrl.env_server`, stepped by bench/remote_env_bench through the bridge at
# N = 1, 16, 64 sub-environments, and by a plain loop calling env.step directly (random actions,
# reset when an episode ends). Prints one JSON line per measurement.
# Usage: bench/remote_env_bench.sh BUILD_DIR [SECONDS]   (default 5 s per measurement)
set -euo pipefail
build=$(realpath "$1")
seconds=${2:-5}
repo=$(cd "$(dirname "$0")/.." && pwd)
venv="$build/python-venv"
bash "$repo/scripts/python_client.sh" "$venv" >/dev/null
work=$(mktemp -d)
env_pid=""
trap '[[ -n "$env_pid" ]] && kill "$env_pid" 2>/dev/null; rm -rf "$work"' EXIT
export PYTHONPATH="$repo/tests/integration/envs"
"$venv/bin/python" - "$seconds" <<'PY'
import random, sys, time
import py_cartpole
env = py_cartpole.PyCartPole()
env.reset(seed=0)
rng = random.Random(0)
steps, start, seconds = 0, time.perf_counter(), float(sys.argv[1])
while time.perf_counter() - start < seconds:
    for _ in range(1000):
        _, _, term, trunc, _ = env.step(rng.randrange(2))
        steps += 1
        if term or trunc:
            env.reset()
elapsed = time.perf_counter() - start
print(f'{{"bench": "plain_python_loop", "steps": {steps}, "seconds": {elapsed:.3f}, '
      f'"steps_per_second": {steps / elapsed:.0f}}}')
PY
"$venv/bin/python" -m xrl.env_server py_cartpole:PyCartPole --id PyCartPole-v1 \
  --listen 127.0.0.1:0 --port-file "$work/port" >"$work/env.log" 2>&1 &
env_pid=$!
for _ in $(seq 1 200); do [[ -s "$work/port" ]] && break; sleep 0.05; done
"$build/bin/remote_env_bench" PyCartPole-v1 "127.0.0.1:$(cat "$work/port")" "$seconds" 1 16 64
