#!/usr/bin/env bash
# The container image's runtime stage, checked without a container engine: builds a Debian 12 root
# file system with mmdebstrap (--variant=minbase plus exactly docker/runtime-packages.txt, the list
# docker/Dockerfile installs), copies xrld and xrlctl into /usr/local/bin as the Dockerfile does,
# and under chroot runs `xrld --version`, starts xrld (with --http), runs a small pipeline with
# xrlctl (its report is rendered by the image's gnuplot and Graphviz) and fetches /metrics, the
# dashboard and its Chart.js over HTTP from outside the root.
#
# Needs root (chroot, mount) and the Debian archive: the mirrors are the ones this machine's apt
# uses (/etc/apt/sources.list(.d)), falling back to deb.debian.org. The root file system's tarball
# is cached under XRL_IMAGE_CACHE (default ~/.cache/xrl-image), keyed by the package list and the
# mirrors, so reruns skip the download; with an empty cache the test builds it from nothing.
# Usage: image_test.sh XRLD XRLCTL PACKAGE_LIST DOCKERFILE
set -uo pipefail

XRLD=$1
XRLCTL=$2
PACKAGES=$3
DOCKERFILE=$4
DATA=""
# shellcheck source=tests/integration/lib.sh
source "$(dirname "$0")/../integration/lib.sh"
root="$work/root"
unshare_pid=""
# Invariant: nothing is mounted under $root when lib.sh's cleanup removes $work: the only mounts
# live in the private mount namespaces of `in_root`, which end with their processes (xrld's is
# stopped here first).
stop_image() {
  if [[ -n "$unshare_pid" ]] && kill -0 "$unshare_pid" 2>/dev/null; then
    kill -TERM "$unshare_pid"
    wait "$unshare_pid"
  fi
}
trap 'stop_image; cleanup' EXIT

[[ $(id -u) -eq 0 ]] || { echo "FAIL: the image test needs root (chroot and mount)"; exit 1; }
command -v mmdebstrap >/dev/null || { echo "FAIL: mmdebstrap missing (scripts/bootstrap.sh installs it)"; exit 1; }

# The package list, comments and blank lines dropped.
mapfile -t pkgs < <(grep -v '^[[:space:]]*#' "$PACKAGES" | grep -v '^[[:space:]]*$' | tr -d '[:blank:]')
check '((${#pkgs[@]} > 0))' "the package list $PACKAGES names packages"
check 'grep -q "^COPY docker/runtime-packages.txt" "$DOCKERFILE"' "the Dockerfile installs from docker/runtime-packages.txt"
check '[[ $(sed -n "/^FROM debian:12\$/,\$p" "$DOCKERFILE" | grep -c "apt-get install") -eq 1 ]]' \
  "the runtime stage installs packages in one place only"

# mirror SUITE: the URI this machine's apt uses for SUITE (deb822 .sources or one-line .list).
mirror() {
  local suite=$1 uri=""
  uri=$(cat /etc/apt/sources.list.d/*.sources 2>/dev/null | awk -v s="$suite" '
    /^URIs:/ {u = $2} /^Suites:/ {for (i = 2; i <= NF; i++) if ($i == s) {print u; exit}}')
  if [[ -z "$uri" ]]; then
    uri=$(cat /etc/apt/sources.list /etc/apt/sources.list.d/*.list 2>/dev/null |
      awk -v s="$suite" '$1 == "deb" {for (i = 2; i <= NF; i++) if ($i ~ /^\[/) continue; else {if ($(i + 1) == s) {print $i; exit} break}}')
  fi
  echo "${uri:-$2}"
}
main_uri=$(mirror bookworm http://deb.debian.org/debian)
security_uri=$(mirror bookworm-security http://deb.debian.org/debian-security)
sources=("deb $main_uri bookworm main" "deb $main_uri bookworm-updates main"
  "deb $security_uri bookworm-security main")

cache=${XRL_IMAGE_CACHE:-$HOME/.cache/xrl-image}
mkdir -p "$cache"
key=$(printf '%s\n' "${pkgs[@]}" "${sources[@]}" | sha256sum | cut -c1-16)
tarball="$cache/bookworm-minbase-$key.tar"
t0=$(date +%s)
if [[ ! -s "$tarball" ]]; then
  echo "image: building the root file system ($main_uri, ${#pkgs[*]} packages)"
  if ! mmdebstrap --quiet --variant=minbase --include="$(IFS=,; echo "${pkgs[*]}")" bookworm \
    "$work/rootfs.tar" "${sources[@]}" >"$work/mmdebstrap.log" 2>&1; then
    echo "FAIL: mmdebstrap"; tail -30 "$work/mmdebstrap.log"; exit 1
  fi
  mv "$work/rootfs.tar" "$tarball.tmp" && mv "$tarball.tmp" "$tarball"
else
  echo "image: cached root file system $tarball"
fi
mkdir -p "$root"
tar -C "$root" -xf "$tarball" || { echo "FAIL: cannot unpack $tarball"; exit 1; }
echo "image: root file system ready in $(($(date +%s) - t0)) s"

# As the Dockerfile does: the binaries in /usr/local/bin, the data directory /var/lib/xrl.
install -m 755 "$XRLD" "$XRLCTL" "$root/usr/local/bin/"
mkdir -p "$root/var/lib/xrl" "$root/tmp"
# in_root CMD...: runs CMD under chroot in a private mount namespace with /proc mounted (the
# mount vanishes with the namespace); where no mount namespace can be made (a container without
# CAP_SYS_ADMIN), under plain chroot without /proc.
if unshare --mount --propagation private true 2>/dev/null; then
  in_root() {
    unshare --mount --propagation private --fork --kill-child=TERM \
      bash -c 'mount -t proc proc "$0/proc" && exec chroot "$0" "$@"' "$root" "$@"
  }
else
  echo "image: no mount namespace here; chroot without /proc"
  in_root() { chroot "$root" "$@"; }
fi

check 'in_root /usr/local/bin/xrld --version >"$work/version.txt" 2>&1' "xrld --version runs in the image ($(head -c 300 "$work/version.txt" 2>/dev/null))"
check 'grep -qi "xrld" "$work/version.txt"' "xrld --version names itself"
check 'in_root /usr/local/bin/xrlctl --help >/dev/null 2>&1' "xrlctl --help runs in the image"
missing=$(in_root /usr/bin/ldd /usr/local/bin/xrld 2>&1 | grep "not found")
check '[[ -z "$missing" ]]' "every library xrld needs is in the image: missing $missing"

free_port() { /usr/bin/python3 -c "import socket; s=socket.socket(); s.bind(('127.0.0.1', 0)); print(s.getsockname()[1])"; }
hport=$(free_port)
in_root /usr/local/bin/xrld --listen 127.0.0.1:0 --port-file /tmp/port --data-dir /var/lib/xrl \
  --workers 2 --http "127.0.0.1:$hport" >>"$work/xrld.log" 2>&1 &
unshare_pid=$!
for _ in $(seq 1 200); do [[ -s "$root/tmp/port" ]] && break; sleep 0.05; done
[[ -s "$root/tmp/port" ]] || { echo "FAIL: xrld did not start in the image"; cat "$work/xrld.log"; exit 1; }
port=$(cat "$root/tmp/port")
ictl() { in_root /usr/local/bin/xrlctl --server "127.0.0.1:$port" "$@"; }

# A small pipeline: train, collect, a depth-1 tree, evaluation and its report (gnuplot, Graphviz).
ictl -o json pipeline --env CartPole-v1 --timesteps 2048 --steps 400 --episodes 2 --depths 1 \
  --no-logreg >"$work/pipeline.json" 2>"$work/pipeline.err"
pipeline=$(json "$work/pipeline.json" "d['id']" 2>/dev/null)
check '[[ -n "$pipeline" ]]' "xrlctl submits a pipeline in the image ($(head -c 300 "$work/pipeline.err"))"
ictl jobs watch "$pipeline" >"$work/watch.txt" 2>&1
ictl -o json jobs get "$pipeline" >"$work/done.json" 2>&1
state=$(json "$work/done.json" "d['state']" 2>/dev/null)
check '[[ "$state" == SUCCEEDED ]]' "the pipeline succeeds in the image ($state; $(tail -c 400 "$work/done.json"))"

base="http://127.0.0.1:$hport"
get() { local p=$1; shift; curl -s -o "$work/body" -w '%{http_code}' "$@" "$base$p"; }
check '[[ "$(get /healthz)" == 200 ]]' "/healthz answers"
check '[[ "$(get /metrics)" == 200 ]] && grep -q "^xrl_jobs{kind=\"pipeline\",state=\"SUCCEEDED\"} 1$" "$work/body"' \
  "/metrics counts the finished pipeline"
check '[[ "$(get /)" == 200 ]] && grep -qi "<html" "$work/body" && grep -q "/static/app.js" "$work/body"' "the dashboard page is served"
check '[[ "$(get /static/app.js)" == 200 ]] && [[ -s "$work/body" ]]' "the dashboard's script is served"
check '[[ "$(get /static/chart.min.js)" == 200 ]] && grep -q "Chart.js v3" "$work/body"' \
  "the dashboard's Chart.js is served from the image's libjs-chart.js"
check '[[ "$(get "/api/v1/jobs/$pipeline/report")" == 200 ]] && grep -q "<svg\|\.svg" "$work/body" && grep -q CartPole-v1 "$work/body"' \
  "the pipeline's report, rendered in the image, is served"
check '! grep -q "charts off" "$work/xrld.log"' "xrld found Chart.js"
if ((failures)); then echo "--- xrld log"; tail -30 "$work/xrld.log"; fi
echo "image: done in $(($(date +%s) - t0)) s"
finish
