#!/usr/bin/env bash
# Issue 25 defects 5 and 6 against one build, for before/after runs (bench/RESULTS.md,
# "Hostile clients and faults"): bench/hardening_probe.sh BUILD_BIN_DIR
# 5: 15 `jobs watch` streams under --max-rpc-threads 16, then GetJob, ListJobs and CancelJob.
# 6: 16 slowloris sockets on --http (headers never finished), then 8 GET /healthz.
set -u
probe5() {
  local B=$1 W; W=$(mktemp -d)
$B/xrld --listen 127.0.0.1:0 --port-file $W/port --data-dir $W/d --workers 1 --max-rpc-threads 16 >$W/log 2>&1 &
S=$!
for _ in $(seq 1 100); do [[ -s $W/port ]] && break; sleep 0.05; done
C="$B/xrlctl --server 127.0.0.1:$(cat $W/port)"
id() { /usr/bin/python3 -c "import json,sys;print(json.load(sys.stdin)['id'])"; }
blk=$($C -o json submit train --env CartPole-v1 --timesteps 5000000 | id)
q=$($C -o json submit train --env CartPole-v1 --timesteps 5120 | id)
for i in $(seq 1 15); do $C jobs watch $q >/dev/null 2>$W/w$i.err & done
sleep 3
timeout 10 $C jobs get $q >$W/get.out 2>&1; echo "get exit $? $(head -1 $W/get.out)"
timeout 10 $C jobs list >/dev/null 2>$W/list.err; echo "list exit $? $(head -c 200 $W/list.err)"
timeout 10 $C jobs cancel $blk >$W/c.out 2>&1; echo "cancel exit $? $(head -1 $W/c.out)"
echo "watch streams refused: $(grep -l RESOURCE $W/w*.err | wc -l) of 15"
kill $S; sleep 0.5; pkill -f "xrlctl --server 127.0.0.1:$(cat $W/port)"; wait 2>/dev/null
}
probe6() {
  local B=$1 W; W=$(mktemp -d)
$B/xrld --listen 127.0.0.1:0 --port-file $W/port --data-dir $W/d --workers 1 --http 127.0.0.1:0 >$W/log 2>&1 &
S=$!
sleep 1.5
hp=$(grep -o "http://127.0.0.1:[0-9]*" $W/log | head -1 | sed 's/.*://')
[[ -z "$hp" ]] && hp=$(ss -ltnp | grep "pid=$S," | grep -o "127.0.0.1:[0-9]*" | sed 's/.*://' | while read p; do [[ "$p" != "$(cat $W/port)" ]] && echo $p; done | head -1)
echo "http port $hp"
/usr/bin/python3 - "$hp" <<'PY' &
import socket, sys, time
socks = []
for i in range(16):
    s = socket.create_connection(("127.0.0.1", int(sys.argv[1])))
    s.send(b"GET /healthz HTTP/1.1\r\nHost: x\r\n")
    socks.append(s)
for _ in range(30):
    time.sleep(1)
    for s in socks:
        try: s.send(b"X-a: b\r\n")
        except OSError: pass
PY
L=$!
sleep 2
ok=0; for i in $(seq 1 8); do curl -s -m 2 "http://127.0.0.1:$hp/healthz" >/dev/null && ok=$((ok+1)); done
echo "healthz answered $ok of 8 during the attack"
kill $L $S; wait 2>/dev/null
}
probe5 "$1"
probe6 "$1"
