#!/usr/bin/env bash
# Does recording slow a live pipeline? Runs edm-disturbance (release build) for DURATION
# seconds at RATE with a commander streaming at the same rate, once without and once with
# edm-record writing every topic, and prints the service's slips and execution-time
# percentiles of both runs (from --stats-json), what the recorder received, dropped and
# missed per topic, and the file size per minute (BENCHMARKS.md §7).
# Usage: tools/bench-recording.sh [DURATION_S] [RATES] [MODEL]
#        (default 60, "1000 10000", arm7_large_spacecraft). EDM_BENCH_DEBUG=1: debug binaries.
#        EDM_BENCH_PIN="0:1": the service on CPU list 0, the commander and the recorder on 1
#        (taskset; default: not pinned). EDM_BENCH_MONITOR=1: also a run with `edm monitor`
#        (a consumer that records nothing: what one more subscriber costs the service).
set -euo pipefail
cd "$(dirname "$0")/.."
duration="${1:-60}"
rates="${2:-1000 10000}"
model="${3:-arm7_large_spacecraft}"
. tools/lib/bench-binaries.sh
bench_binaries edm-disturbance edm edm-record
pin_svc=() pin_other=()
if [ -n "${EDM_BENCH_PIN:-}" ]; then
  pin_svc=(taskset -c "${EDM_BENCH_PIN%%:*}")
  pin_other=(taskset -c "${EDM_BENCH_PIN##*:}")
fi
. tools/lib/bench-domain.sh
bench_domain rec
trap 'rm -rf "$out"' EXIT

run() { # rate, label, record (0/1/monitor)
  local rate="$1" label="$2" record="$3" stats="$out/stats-$1-$2.json" rec=""
  echo "$rate Hz $label: load average at the start $(cut -d' ' -f1-3 /proc/loadavg)" >>"$out/load.txt"
  "${pin_svc[@]}" "$bin/edm-disturbance" --model "$model" --prefix bench --rate "$rate" --stats-json "$stats" 2>"$out/svc.log" &
  local svc=$!
  if [ "$record" = monitor ]; then
    "${pin_other[@]}" "$bin/edm" monitor --prefix bench >/dev/null 2>"$out/mon-$rate.log" &
    rec=$!
  elif [ "$record" = 1 ]; then
    "${pin_other[@]}" "$bin/edm-record" --prefix bench --model "$model" --out "$out/run-$rate.mcap" --quiet 2>"$out/rec-$rate.log" &
    rec=$!
  fi
  sleep 1
  "${pin_other[@]}" "$bin/edm" command --prefix bench --model "$model" --demo sine --rate "$rate" --duration "$duration" 2>"$out/cmd.log"
  sleep 0.5
  if [ -n "$rec" ]; then kill -INT "$rec"; wait "$rec"; fi
  kill -TERM "$svc"
  wait "$svc"
  python3 - "$stats" "$rate" "$label" "$out/run-$rate.mcap" "$duration" <<'PY'
import json, os, sys
s = json.load(open(sys.argv[1]))
e = s["exec_ns"]
us = lambda x: f"{x/1000:.1f}"
slips = s["cycle_slips"]
size = ""
if sys.argv[3] == "recorded" and os.path.exists(sys.argv[4]):
    mb = os.path.getsize(sys.argv[4]) / 1e6
    size = f"{mb:.1f} MB ({mb * 60 / float(sys.argv[5]):.0f} MB/min)"
print(f"| {int(sys.argv[2])/1000:g} kHz | {sys.argv[3]} | {s['cycles']} | {slips} ({100*slips/max(s['cycles']+slips,1):.3f} %) | "
      f"{us(e['p50'])} / {us(e['p99'])} / {us(e['p999'])} / {us(e['max'])} | {size} |")
PY
}

printf '| rate | run | cycles | slips | exec p50 / p99 / p99.9 / max (µs) | file |\n|---|---|---:|---:|---|---|\n'
for rate in $rates; do
  run "$rate" "not recorded" 0
  if [ "${EDM_BENCH_MONITOR:-0}" = 1 ]; then run "$rate" "monitored" monitor; fi
  run "$rate" recorded 1
done
echo
cat "$out/load.txt"
for rate in $rates; do
  echo
  echo "edm-record at $rate Hz (its summary):"
  cat "$out/rec-$rate.log"
done
