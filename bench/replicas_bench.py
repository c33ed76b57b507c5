"""Job throughput and claim latency: one SQLite xrld, one replica on PostgreSQL, three replicas on
one PostgreSQL (issue 12). N tiny evaluate jobs (1 episode of a small CartPole-v1 teacher) are
submitted through one gRPC channel per server, round-robin over the replicas, as fast as the
server accepts them; throughput = jobs / (first submission .. last SUCCEEDED); claim latency =
start_time - create_time of each job (the replicas' clocks, one machine). Then the paper's
pipeline through one replica vs three.
Usage: replicas_bench.py BUILD_DIR PG_SERVER_SH [N] [--no-pipeline]
(run with the venv of scripts/python_client.sh; XRL_PG_DURABLE=1 runs PostgreSQL with fsync on)
"""
import os
import statistics
import subprocess
import sys
import tempfile
import time

import xrl

args = [a for a in sys.argv[1:] if a != "--no-pipeline"]
run_pipelines = "--no-pipeline" not in sys.argv
build, pg_script = args[0], args[1]
n = int(args[2]) if len(args) > 2 else 1000
xrld = os.path.join(build, "bin", "xrld")
work = tempfile.mkdtemp(prefix="xrl-replicas-bench-")
procs = []


def start(name, store=None):
    port_file = os.path.join(work, name + ".port")
    args = [xrld, "--listen", "127.0.0.1:0", "--port-file", port_file,
            "--data-dir", os.path.join(work, name), "--workers", "2", "--log-level", "warn"]
    if store:
        args += ["--store", store]
    log = open(os.path.join(work, name + ".log"), "w")
    p = subprocess.Popen(args, stdout=log, stderr=log)
    procs.append(p)
    for _ in range(200):
        if os.path.exists(port_file) and open(port_file).read().strip():
            break
        time.sleep(0.05)
    return xrl.Client(f"127.0.0.1:{open(port_file).read().strip()}")


def stop_all():
    for p in procs:
        p.terminate()
    for p in procs:
        p.wait()
    procs.clear()


def throughput(clients):
    teacher = clients[0].train("CartPole-v1", timesteps=2048)
    teacher.wait()
    t0 = time.monotonic()
    jobs = [clients[i % len(clients)].evaluate(teacher, episodes=1) for i in range(n)]
    submitted = time.monotonic() - t0
    for j in jobs:
        j.wait()
    wall = time.monotonic() - t0
    lat = [j.message.start_time_ms - j.message.create_time_ms
           for j in clients[0].jobs(kind="evaluate")]
    return wall, submitted, lat


def fresh_db(pgdir, user, name):
    subprocess.run(["psql", "-q", f"postgresql://{user}@/postgres?host={pgdir}/sock", "-c",
                    f"CREATE DATABASE {name}"], check=True)
    return f"postgresql://{user}@/{name}?host={pgdir}/sock"


pgdir = tempfile.mkdtemp(prefix="xrl-pg-bench-", dir="/tmp")
info = subprocess.run(["bash", pg_script, "start", pgdir], check=True, capture_output=True,
                      text=True).stdout
user = info.split("user=")[1].split()[0]
try:
    rows = []
    for label, count, use_pg in (("SQLite, 1 server", 1, False), ("PostgreSQL, 1 replica", 1, True),
                                 ("PostgreSQL, 3 replicas", 3, True)):
        store = fresh_db(pgdir, user, f"bench{len(rows)}") if use_pg else None
        clients = [start(f"{label[:3]}{i}{len(rows)}", store) for i in range(count)]
        wall, submitted, lat = throughput(clients)
        stop_all()
        rows.append((label, n / wall, n / submitted, lat))
    durable = os.environ.get("XRL_PG_DURABLE") == "1"
    print(f"{n} evaluate jobs (1 episode each), 2 workers per server, one 2-core machine, "
          f"PostgreSQL fsync {'on' if durable else 'off'}")
    print("| store | jobs/s submitted-to-succeeded | submissions/s | claim latency p50 / p99 ms |")
    print("|---|---|---|---|")
    for label, tput, subs, lat in rows:
        q = statistics.quantiles(lat, n=100) if len(lat) > 1 else [float("nan")] * 99
        print(f"| {label} | {tput:.0f} | {subs:.0f} | {statistics.median(lat) if lat else float('nan'):.0f} / {q[98]:.0f} |")

    for label, count in (("1 replica", 1), ("3 replicas", 3)) if run_pipelines else ():
        store = fresh_db(pgdir, user, f"pipe{count}")
        clients = [start(f"p{count}{i}", store) for i in range(count)]
        t0 = time.monotonic()
        clients[0].pipeline().wait()
        print(f"paper pipeline through {label}: {time.monotonic() - t0:.1f} s")
        stop_all()
finally:
    stop_all()
    subprocess.run(["bash", pg_script, "stop", pgdir])
