#!/usr/bin/env bash
# Busy-poll's keep-warm on and off, side by side: PAIRS pairs of runs, in alternating order, of
# a fresh `edm-disturbance --mode busy-poll` (on the second CPU of PIN) with the default
# settings and `loop.keep_warm_us` = KEEP_WARM_US or 0, against the pinned, spinning commander
# `edm bench latency --transport iceoryx2 --mode poll --rate RATE`; prints each run's
# end-to-end p50 / p90 / p99, the compute part's p50 / p90 / p99 and the service's whole-cycle
# p50 / p99 (its --stats-json), then the medians over the pairs (BENCHMARKS.md §3b).
# Usage: tools/bench-keep-warm.sh [PAIRS] [MODEL] [RATE] [SAMPLES] [PIN] [KEEP_WARM_US]
#        (default 8, arm7_large_spacecraft, 1000, 10000, 0,1, 20)
# Set EDM_BENCH_DEBUG=1 to use the debug binaries (smoke). Runs in its own iceoryx2 domain
# and removes it afterwards.
set -euo pipefail
cd "$(dirname "$0")/.."
pairs="${1:-8}"
model="${2:-arm7_large_spacecraft}"
rate="${3:-1000}"
samples="${4:-10000}"
pin="${5:-0,1}"
warm_us="${6:-20}"
service_cpu="${pin#*,}"
. tools/lib/bench-binaries.sh
bench_binaries edm-disturbance edm
. tools/lib/bench-domain.sh
. tools/lib/bench-busy-poll.sh
bench_domain kw
trap 'rm -rf "$out"' EXIT
wheels="$(pwd)/configs/wheels/pyramid4.toml"
for us in 0 "$warm_us"; do
  grep -q '^keep_warm_us = ' configs/disturbance/default.toml \
    || { echo "bench-keep-warm: no keep_warm_us line in configs/disturbance/default.toml" >&2; exit 2; }
  sed -e "s|^keep_warm_us = .*|keep_warm_us = $us.0|" \
    -e "s|^file = \"../wheels/pyramid4.toml\"|file = \"$wheels\"|" \
    configs/disturbance/default.toml >"$out/keep-warm-$us.toml"
done
printf '| pair | keep_warm_us | p50 / p90 / p99 (µs) | compute p50 / p90 / p99 (µs) | whole cycle p50 / p99 (µs) |\n|---|---:|---|---|---|\n'
for pair in $(seq 1 "$pairs"); do
  order=(0 "$warm_us")
  if [ $((pair % 2)) = 0 ]; then order=("$warm_us" 0); fi
  for us in "${order[@]}"; do
    prefix="kw$$p${pair}u$us"
    busy_poll_latency "$bin/edm-disturbance" "$prefix" "$rate" "$samples" "$out/lat.json" \
      --config "$out/keep-warm-$us.toml" --stats-json "$out/stats.json"
    python3 - "$out/lat.json" "$out/stats.json" "$pair" "$us" >>"$out/rows.tsv" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))["iceoryx2"]
e = json.load(open(sys.argv[2]))["exec_ns"]
l, c = s["latency_us"], s["parts_us"]["compute"]
print("\t".join([sys.argv[3], sys.argv[4]] + [f"{v:.2f}" for v in (
    l["p50"], l["p90"], l["p99"], c["p50"], c["p90"], c["p99"], e["p50"] / 1e3, e["p99"] / 1e3)]))
PY
    tail -n 1 "$out/rows.tsv" | awk -F'\t' '{printf "| %s | %s | %s / %s / %s | %s / %s / %s | %s / %s |\n", $1, $2, $3, $4, $5, $6, $7, $8, $9, $10}'
  done
done
python3 - "$out/rows.tsv" "$warm_us" <<'PY'
import statistics, sys
rows = [line.split("\t") for line in open(sys.argv[1]).read().splitlines()]
def med(us, col):
    return statistics.median(float(r[col]) for r in rows if r[1] == us)
print("\nmedians over the pairs (µs):")
for us in ("0", sys.argv[2]):
    print(f"  keep_warm_us = {us}: p50 {med(us, 2):.2f}, compute p50 {med(us, 5):.2f} / "
          f"p99 {med(us, 7):.2f}, whole cycle p99 {med(us, 9):.2f}")
by_pair = {}
for r in rows:
    by_pair.setdefault(r[0], {})[r[1]] = r
lower = sum(1 for p in by_pair.values() if float(p[sys.argv[2]][2]) < float(p["0"][2]))
print(f"  p50 lower with keep-warm in {lower} of {len(by_pair)} pairs")
PY
