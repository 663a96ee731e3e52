#!/usr/bin/env bash
# Poll-mode command → report latency against the gap between commands: one busy-poll
# edm-disturbance (started here, on the second CPU of PIN) and the pinned, spinning commander
# `edm bench latency --transport iceoryx2 --mode poll`, at back to back and at each of
# RATES; prints p50 / p90 / p99 and the p50 of the three parts per rate (BENCHMARKS.md §3b).
# Usage: tools/bench-latency-rates.sh [SAMPLES] [MODEL] [PIN] [RATES]
#        (default 20000, table2_three_link, 0,1, "100000 20000 10000 5000 2000 1000")
# Set EDM_BENCH_DEBUG=1 to use the debug binaries (smoke). Runs in its own iceoryx2 domain
# and removes it afterwards.
set -euo pipefail
cd "$(dirname "$0")/.."
samples="${1:-20000}"
model="${2:-table2_three_link}"
pin="${3:-0,1}"
rates="${4:-100000 20000 10000 5000 2000 1000}"
service_cpu="${pin#*,}"
. tools/lib/bench-binaries.sh
bench_binaries edm-disturbance edm
. tools/lib/bench-domain.sh
bench_domain rates
prefix="rates$$"
taskset -c "$service_cpu" "$bin/edm-disturbance" --prefix "$prefix" --model "$model" \
  --mode busy-poll >"$out/service.log" 2>&1 &
service=$!
trap 'kill -INT "$service" 2>/dev/null; wait "$service" 2>/dev/null; rm -rf "$out"' EXIT
sleep 1.5
printf '| rate | p50 / p90 / p99 (µs) | to service / compute / back p50 (µs) |\n|---|---|---|\n'
for rate in 0 $rates; do
  "$bin/edm" bench latency --transport iceoryx2 --prefix "$prefix" --mode poll --rate "$rate" \
    --pin "$pin" --samples "$samples" --warmup $((samples / 100 + 10)) --format json \
    >"$out/lat-$rate.json"
  python3 - "$out/lat-$rate.json" "$rate" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))["iceoryx2"]
rate = "back to back" if float(sys.argv[2]) == 0 else f"{float(sys.argv[2])/1000:g} kHz"
l, p = s["latency_us"], s["parts_us"]
print(f"| {rate} | " + " / ".join(f"{l[k]:.2f}" for k in ("p50", "p90", "p99")) + " | "
      + " / ".join(f"{p[k]['p50']:.2f}" for k in ("to_service", "compute", "back")) + " |")
PY
done
