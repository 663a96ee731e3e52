#!/usr/bin/env bash
# Command → report latency, iceoryx2 against the socket baseline, in one run:
# `edm bench latency --transport both` (it starts the real edm-disturbance and the same
# cycle behind a Unix datagram socket itself, one after the other) for event and poll mode,
# at 1 kHz and back to back, SAMPLES commands each.
# Usage: tools/bench-latency.sh [SAMPLES] [MODEL] [PIN]   (default 100000, arm7_large_spacecraft,
#        0,1 = commander on CPU 0, services on CPU 1; "none" = not pinned)
# Set EDM_BENCH_DEBUG=1 to use the debug binaries (CI smoke: a few hundred samples, no timing
# asserted). Runs in its own iceoryx2 domain and removes it afterwards.
set -euo pipefail
cd "$(dirname "$0")/.."
samples="${1:-100000}"
model="${2:-arm7_large_spacecraft}"
pin="${3:-0,1}"
pin_args=()
if [ "$pin" != none ]; then pin_args=(--pin "$pin"); fi
. tools/lib/bench-binaries.sh
bench_binaries edm-disturbance edm
. tools/lib/bench-domain.sh
bench_domain lat
trap 'rm -rf "$out"' EXIT
printf '| mode | rate | transport | received / sent | min / p50 / p90 / p99 / p99.9 / max (µs) | to service / compute / back p50 (µs) |\n|---|---|---|---:|---|---|\n'
for mode in poll event; do
  for rate in 1000 0; do
    json="$out/lat-$mode-$rate.json"
    "$bin/edm" bench latency --transport both --mode "$mode" --rate "$rate" --samples "$samples" \
      --warmup $((samples / 100 + 10)) --model "$model" "${pin_args[@]}" --format json >"$json"
    python3 - "$json" "$mode" "$rate" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
rate = "back to back" if float(sys.argv[3]) == 0 else f"{float(sys.argv[3])/1000:g} kHz"
for t in ("iceoryx2", "uds"):
    l, p = s[t]["latency_us"], s[t]["parts_us"]
    print(f"| {sys.argv[2]} | {rate} | {t} | {s[t]['received']} / {s[t]['sent']} | "
          + " / ".join(f"{l[k]:.1f}" for k in ("min", "p50", "p90", "p99", "p999", "max"))
          + " | " + " / ".join(f"{p[k]['p50']:.1f}" for k in ("to_service", "compute", "back")) + " |")
r = s["ratio_uds_over_iceoryx2"]
print(f"| {sys.argv[2]} | {rate} | **uds / iceoryx2** | | "
      + " / ".join(f"{r[k]:.2f}×" for k in ("min", "p50", "p90", "p99", "p999", "max")) + " | |")
PY
  done
done
