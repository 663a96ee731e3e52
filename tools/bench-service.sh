#!/usr/bin/env bash
# Runs edm-disturbance (release build) for DURATION seconds at 1 kHz and at 10 kHz, each time
# with a commander streaming at the same rate, and prints the slip counts, the execution-time
# distribution and the resident memory from the service's --stats-json.
# Usage: tools/bench-service.sh [DURATION_S] [MODEL] [WAIT] [RT_PRIORITY]
#        (default 60, arm7_large_spacecraft, waitset, 0 = ordinary scheduler; a priority 1-99
#        runs the loop at SCHED_FIFO with its memory locked and needs CAP_SYS_NICE/CAP_IPC_LOCK)
set -euo pipefail
cd "$(dirname "$0")/.."
duration="${1:-60}"
model="${2:-arm7_large_spacecraft}"
wait="${3:-waitset}"
rt="${4:-0}"
cargo build --release --quiet --bin edm-disturbance --bin edm
bin=target/release
out=$(mktemp -d)
export EDM_IPC_PREFIX="edmbench$$_"
export EDM_IPC_ROOT="$out/ipc/"
mkdir -p "$EDM_IPC_ROOT"
printf '| rate | wait (rt priority) | cycles | slips | exec p50 / p99 / p99.9 / max (µs) | wake late p50 / p99 (µs) | RSS first / max / last (MiB) |\n'
printf '|---|---|---|---|---|---|---|\n'
for rate in 1000 10000; do
  stats="$out/stats-$rate.json"
  "$bin/edm-disturbance" --model "$model" --prefix bench --rate "$rate" --wait "$wait" --rt-priority "$rt" --stats-json "$stats" 2>"$out/svc-$rate.log" &
  svc=$!
  sleep 1
  "$bin/edm" command --prefix bench --model "$model" --demo sine --rate "$rate" --duration "$duration" 2>"$out/cmd-$rate.log"
  kill -TERM "$svc"
  wait "$svc"
  python3 - "$stats" "$rate" "$wait ($rt)" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
e, w, r = s["exec_ns"], s["wake_late_ns"], s["rss_kib"]
us = lambda x: f"{x/1000:.1f}"
mib = lambda x: f"{x/1024:.1f}"
print(f"| {int(sys.argv[2])/1000:g} kHz | {sys.argv[3]} | {s['cycles']} | {s['cycle_slips']} | "
      f"{us(e['p50'])} / {us(e['p99'])} / {us(e['p999'])} / {us(e['max'])} | {us(w['p50'])} / {us(w['p99'])} | "
      f"{mib(r['first'])} / {mib(r['max'])} / {mib(r['last'])} |")
PY
done
rm -rf "$out"
