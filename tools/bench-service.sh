#!/usr/bin/env bash
# Runs edm-disturbance (release build) for DURATION seconds at 1 kHz and at 10 kHz with each
# loop wait, each time with a commander streaming at the same rate, and prints the slip
# counts, the execution-time and wake-up distributions, the loop thread's CPU use and the
# resident memory from the service's --stats-json (with the hybrid wait: its slips by where
# the loop lost the time — its cycle overran, the sleep woke late, or it stalled while it
# spun), and the hypervisor's steal time on each
# CPU during the run (/proc/stat: time a vCPU wanted to run and was not given the host's
# CPU; a slip that coincides with steal is the host's, not the loop's) — one table, one run.
# Usage: tools/bench-service.sh [DURATION_S] [MODEL] [WAITS] [RT_PRIORITY] [RATES]
#        (default 60, arm7_large_spacecraft, "waitset timerfd hybrid", 0 = ordinary scheduler,
#        "1000 10000"; a priority 1-99 runs the loop at SCHED_FIFO with its memory locked and
#        needs CAP_SYS_NICE/CAP_IPC_LOCK). Set EDM_BENCH_DEBUG=1 to use the debug binaries
#        (CI smoke: a short DURATION, no timing asserted).
set -euo pipefail
cd "$(dirname "$0")/.."
duration="${1:-60}"
model="${2:-arm7_large_spacecraft}"
waits="${3:-waitset timerfd hybrid}"
rt="${4:-0}"
rates="${5:-1000 10000}"
. tools/lib/bench-binaries.sh
bench_binaries edm-disturbance edm
. tools/lib/bench-domain.sh
bench_domain bench
trap 'rm -rf "$out"' EXIT
# Each CPU's steal time so far, in ms, space separated (cpu0 first).
steal_ms() {
  awk -v hz="$(getconf CLK_TCK)" '/^cpu[0-9]/ { printf "%s%d", sep, $9 * 1000 / hz; sep = " " }' /proc/stat
}
printf '| rate | wait (rt priority) | cycles | slips | hybrid slips: overran / woke late / stalled in spin | exec p50 / p99 / p99.9 / max (µs) | wake late p50 / p99 / p99.9 (µs) | loop CPU | hybrid margin last (µs), spin p50 / p99 (µs) | RSS first / max / last (MiB) | steal per CPU (ms) |\n'
printf '|---|---|---:|---:|---|---|---|---:|---|---|---|\n'
for rate in $rates; do
  for wait in $waits; do
    stats="$out/stats-$rate-$wait.json"
    "$bin/edm-disturbance" --model "$model" --prefix bench --rate "$rate" --wait "$wait" --rt-priority "$rt" --stats-json "$stats" 2>"$out/svc.log" &
    svc=$!
    sleep 1
    steal_before=$(steal_ms)
    "$bin/edm" command --prefix bench --model "$model" --demo sine --rate "$rate" --duration "$duration" 2>"$out/cmd.log"
    kill -TERM "$svc"
    wait "$svc"
    python3 - "$stats" "$rate" "$wait ($rt)" "$steal_before" "$(steal_ms)" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
e, w, r, c = s["exec_ns"], s["wake_late_ns"], s["rss_kib"], s["loop_cpu"]
us = lambda x: f"{x/1000:.1f}"
mib = lambda x: f"{x/1024:.1f}"
h = s.get("hybrid")
hy = f"{us(h['margin_ns']['last'])}, {us(h['spin_ns']['p50'])} / {us(h['spin_ns']['p99'])}" if h else "—"
by = " / ".join(str(h["slips_by_cause"][k]["slips"]) for k in ("overran", "woke_late", "stalled_in_spin")) if h else "—"
slips = s["cycle_slips"]
periods = s["cycles"] + slips
steal = " / ".join(str(int(b) - int(a)) for a, b in zip(sys.argv[4].split(), sys.argv[5].split()))
print(f"| {int(sys.argv[2])/1000:g} kHz | {sys.argv[3]} | {s['cycles']} | {slips} ({100*slips/max(periods,1):.3f} %) | {by} | "
      f"{us(e['p50'])} / {us(e['p99'])} / {us(e['p999'])} / {us(e['max'])} | {us(w['p50'])} / {us(w['p99'])} / {us(w['p999'])} | "
      f"{100*c['fraction']:.1f} % | {hy} | {mib(r['first'])} / {mib(r['max'])} / {mib(r['last'])} | {steal} |")
PY
  done
done
