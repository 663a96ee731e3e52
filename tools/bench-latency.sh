#!/usr/bin/env bash
# Command-to-report latency of edm-disturbance (release build) in each loop mode: a
# commander (`edm bench latency`) publishes stamped joint commands at RATE Hz for DURATION s
# and times each until the matching disturbance report arrives over iceoryx2.
# Usage: tools/bench-latency.sh [DURATION_S] [MODEL] [RATE]   (default 20, arm7_large_spacecraft, 1000)
# Prints one table row per mode. Runs in its own iceoryx2 domain and removes it afterwards.
set -euo pipefail
cd "$(dirname "$0")/.."
duration="${1:-20}"
model="${2:-arm7_large_spacecraft}"
rate="${3:-1000}"
cargo build --release --quiet --bin edm-disturbance --bin edm
bin=target/release
out=$(mktemp -d)
export EDM_IPC_PREFIX="edmlat$$_"
export EDM_IPC_ROOT="$out/ipc/"
mkdir -p "$EDM_IPC_ROOT"
printf '| mode | sent / received | p50 / p90 / p99 / p99.9 / max (µs) |\n|---|---:|---|\n'
for mode in on-command busy-poll timer; do
  "$bin/edm-disturbance" --model "$model" --prefix lat --mode "$mode" 2>"$out/svc-$mode.log" &
  svc=$!
  sleep 1
  "$bin/edm" bench latency --prefix lat --model "$model" --rate "$rate" --duration "$duration" \
    --format json >"$out/lat-$mode.json"
  kill -TERM "$svc"
  wait "$svc"
  python3 - "$out/lat-$mode.json" "$mode" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
l = s["latency_us"]
print(f"| {sys.argv[2]} | {s['sent']} / {s['received']} | " + " / ".join(f"{l[k]:.1f}" for k in ("p50", "p90", "p99", "p999", "max")) + " |")
PY
done
rm -rf "$out"
