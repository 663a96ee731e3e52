#!/usr/bin/env bash
# The machine's own stalls of each CPU, one CPU after the other: `edm bench stalls` spins on
# it for SECONDS reading the clock and records every gap (time the thread did not run: the
# hypervisor's steal, which the guest's /proc/stat mostly does not see, or an interrupt).
# One table row per CPU, with the fewest slips those stalls force on a loop at each rate
# that keeps the CPU busy: the floor under tools/bench-service.sh's slips in the same
# minutes (run this before and after it; a loop that sleeps also waits for the host to give
# its halted vCPU back, which a spinning meter cannot see). BENCHMARKS.md §3a.
# Usage: tools/bench-stalls.sh [SECONDS] [RATES] [RT_PRIORITY] [CPUS]
#        (default 60, "1000,10000", 50 — SCHED_FIFO as the service's loop, needs
#        CAP_SYS_NICE; 0 = ordinary scheduler —, every online CPU). EDM_BENCH_DEBUG=1 uses
#        the debug binary (CI smoke: a short SECONDS, no timing asserted).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
rates="${2:-1000,10000}"
rt="${3:-50}"
cpus="${4:-$(seq 0 $(($(nproc) - 1)))}"
. tools/lib/bench-binaries.sh
bench_binaries edm
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
header=0
for cpu in $cpus; do
  start=$(date -u +%H:%M:%S)
  "$bin/edm" bench stalls --cpu "$cpu" --seconds "$seconds" --rate "$rates" --rt-priority "$rt" \
    --format json >"$out/$cpu.json" 2>"$out/$cpu.log" || { cat "$out/$cpu.log" >&2; exit 1; }
  python3 - "$out/$cpu.json" "$start" "$header" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
if sys.argv[3] == "0":
    rates = " | ".join(f"{r['hz']/1000:g} kHz: fewest slips" for r in s["rates"])
    print(f"| start (UTC) | CPU | s | stalls ≥ 10 µs: count, total (ms) | ≥ 100 µs | ≥ 1 ms | p50 / p99 / max (µs) | guest CPU time | steal (ms) | {rates} |")
    print("|---|---:|---:|---|---:|---:|---|---:|---:|" + "---:|" * len(s["rates"]))
o = s["over"]
st = s["stalls_us"]
steal = "—" if s["steal_ms"] is None else f"{s['steal_ms']:.0f}"
floors = " | ".join(f"{r['min_slips']} ({r['min_slip_percent']:.3f} %)" for r in s["rates"])
print(f"| {sys.argv[2]} | {s['cpu']} | {s['seconds']:.1f} | {o[0]['count']}, {o[0]['total_ms']:.1f} | {o[1]['count']} | {o[2]['count']} | "
      f"{st['p50']:.1f} / {st['p99']:.1f} / {st['max']:.0f} | {100*s['cpu_time_fraction']:.2f} % | {steal} | {floors} |")
PY
  header=1
done
