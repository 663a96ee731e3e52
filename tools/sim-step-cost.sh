#!/usr/bin/env bash
# Instructions per simulator step, per mode of `cargo bench -p edm-simulation --bench step`
# (the 7-DOF arm, 1 ms RK4 step), counted by callgrind inside `Simulator::step` and its
# callees. A count, not a time: the machine's noise (20–50 % between runs here) does not move
# it, so it compares two builds exactly; it does not weigh cache misses or instruction
# latency, so the real-time factor still needs the benchmark (BENCHMARKS.md §4).
# Usage: tools/sim-step-cost.sh [STEPS] [BINARY]  (default 2000 steps; the example built
# from this checkout unless BINARY, another build of examples/step_cost, is given).
# Needs valgrind.
set -euo pipefail
cd "$(dirname "$0")/.."
steps="${1:-2000}"
binary="${2:-}"
if [ -z "$binary" ]; then
  cargo build --release --quiet -p edm-simulation --example step_cost
  binary=target/release/examples/step_cost
fi
command -v valgrind >/dev/null || { echo "sim-step-cost: valgrind is not installed" >&2; exit 2; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
printf '%-24s %12s\n' mode "instr/step"
for mode in free/prescribed wheels/prescribed jets/prescribed wheels+jets/prescribed wheels+jets/tracking; do
  valgrind --tool=callgrind --callgrind-out-file="$out/cg" --toggle-collect='*Simulator*step' \
    "$binary" "$mode" "$steps" >"$out/stdout" 2>"$out/stderr" \
    || { cat "$out/stderr" >&2; exit 1; }
  refs=$(awk '/Collected :/ {print $NF}' "$out/stderr")
  printf '%-24s %12d\n' "$mode" $((refs / steps))
done
