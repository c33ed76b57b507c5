#!/usr/bin/env bash
# A throw-away PostgreSQL 15 server for the tests: a fresh cluster in DIR, Unix socket only
# (DIR/sock, no TCP), trust authentication, no fsync. Commits still wait for their WAL write
# (synchronous_commit stays on), so `kill` (a server crash, not a machine crash) loses no
# committed transaction, as with a production server. Nothing is installed as a service and
# nothing outside DIR is touched.
#   pg_server.sh start DIR   initdb (if needed) + start; prints the socket dir and the user
#   pg_server.sh stop DIR    fast stop, then removes DIR
#   pg_server.sh kill DIR    immediate stop (a crash), keeps DIR
#   pg_server.sh restart DIR start again after kill/stop
# DIR must be enterable by the postgres user (so not under root's home): use /tmp.
# XRL_PG_DURABLE=1 runs it as production would (fsync and full-page writes on), for benchmarks.
# Runs the server as `postgres` when called as root (PostgreSQL refuses root), else as the caller.
set -euo pipefail
cmd=${1:?usage: pg_server.sh start|stop|kill|restart DIR}
dir=${2:?usage: pg_server.sh start|stop|kill|restart DIR}
bin=$(ls -d /usr/lib/postgresql/*/bin 2>/dev/null | sort -V | tail -1)
if [[ -z "$bin" || ! -x "$bin/initdb" ]]; then
  echo "pg_server.sh: PostgreSQL server binaries not found (apt-get install postgresql-15)" >&2
  exit 1
fi
as=()
user=$(id -un)
if [[ $(id -u) -eq 0 ]]; then
  as=(runuser -u postgres --)
  user=postgres
fi

start() {
  if [[ -f "$dir/data/postmaster.pid" ]] && "${as[@]}" "$bin/pg_ctl" -D "$dir/data" status >/dev/null 2>&1; then
    echo "host=$dir/sock user=$user (already running)"
    return
  fi
  mkdir -p "$dir"
  if [[ $(id -u) -eq 0 ]]; then chown postgres: "$dir"; fi
  chmod 700 "$dir"
  if [[ ! -f "$dir/data/PG_VERSION" ]]; then
    "${as[@]}" "$bin/initdb" -D "$dir/data" -U "$user" --auth=trust -E UTF8 --no-sync \
      --no-instructions >"$dir/initdb.log" 2>&1 || { cat "$dir/initdb.log" >&2; exit 1; }
    "${as[@]}" mkdir -p "$dir/sock"
  fi
  local durability="-c fsync=off -c full_page_writes=off"
  if [[ "${XRL_PG_DURABLE:-0}" == 1 ]]; then durability="-c fsync=on -c full_page_writes=on"; fi
  "${as[@]}" "$bin/pg_ctl" -D "$dir/data" -l "$dir/server.log" -w -t 60 \
    -o "-c listen_addresses='' -c unix_socket_directories='$dir/sock' $durability \
-c max_connections=200" start >/dev/null \
    || { cat "$dir/server.log" >&2; exit 1; }
  echo "host=$dir/sock user=$user"
}

case "$cmd" in
  start|restart) start ;;
  stop)
    if [[ -f "$dir/data/postmaster.pid" ]]; then
      "${as[@]}" "$bin/pg_ctl" -D "$dir/data" -m fast -w stop >/dev/null || true
    fi
    rm -rf "$dir"
    ;;
  kill)
    "${as[@]}" "$bin/pg_ctl" -D "$dir/data" -m immediate -w stop >/dev/null
    ;;
  *) echo "pg_server.sh: unknown command '$cmd'" >&2; exit 2 ;;
esac
