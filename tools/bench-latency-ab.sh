#!/usr/bin/env bash
# Two builds of the disturbance service side by side: PAIRS pairs of runs, in alternating
# order, of `edm-disturbance --mode busy-poll` (on the second CPU of PIN) built at revision
# A and at revision B, each against this checkout's pinned, spinning commander `edm bench
# latency --transport iceoryx2 --mode poll --rate RATE --samples SAMPLES`; prints each run's
# end-to-end p50 / p90 / p99 and the parts' p50 (to the service, compute, back), then the
# medians over the pairs and in how many pairs B was lower (BENCHMARKS.md §3b). Short runs,
# many pairs: the VM's crossing speed changes from minute to minute, so only interleaved
# pairs compare two builds.
# Usage: tools/bench-latency-ab.sh [PAIRS] [RATE] [SAMPLES] [A] [B] [MODEL] [PIN]
#        (default 16, 1000, 3000, HEAD~1, HEAD, arm7_large_spacecraft, 0,1; RATE 0 = back to
#        back). A and B are git revisions, built in a scratch worktree each under
#        target/bench-ab/ (a few minutes each, the first time); "." is this checkout's build
#        as it is. Set EDM_BENCH_DEBUG=1 to use debug binaries (CI smoke: `. .`).
set -euo pipefail
cd "$(dirname "$0")/.."
pairs="${1:-16}"
rate="${2:-1000}"
samples="${3:-3000}"
rev_a="${4:-HEAD~1}"
rev_b="${5:-HEAD}"
model="${6:-arm7_large_spacecraft}"
pin="${7:-0,1}"
service_cpu="${pin#*,}"
. tools/lib/bench-binaries.sh
bench_binaries edm-disturbance edm
. tools/lib/bench-domain.sh
. tools/lib/bench-busy-poll.sh
bench_domain ab
trap 'rm -rf "$out"' EXIT
profile=release
if [ "${EDM_BENCH_DEBUG:-0}" = 1 ]; then profile=debug; fi

# The service binary of revision $1, copied to $2.
service_of() {
  if [ "$1" = . ]; then
    cp "$bin/edm-disturbance" "$2"
    return
  fi
  local commit tree
  commit=$(git rev-parse --verify "$1^{commit}") \
    || { echo "bench-latency-ab: '$1' is not a revision of this repository" >&2; exit 2; }
  tree="target/bench-ab/tree-$commit"
  if [ ! -d "$tree" ]; then
    git worktree add --quiet --detach "$tree" "$commit"
  fi
  local flags=(--quiet -p edm-disturbance --bin edm-disturbance)
  if [ "$profile" = release ]; then flags+=(--release); fi
  echo "bench-latency-ab: building edm-disturbance at $1 (${commit:0:10})" >&2
  (cd "$tree" && CARGO_TARGET_DIR="$(pwd)/../target" cargo build "${flags[@]}")
  cp "target/bench-ab/target/$profile/edm-disturbance" "$2"
}
service_of "$rev_a" "$out/service-A"
service_of "$rev_b" "$out/service-B"

printf '| pair | build | p50 / p90 / p99 (µs) | to service / compute / back p50 (µs) |\n|---|---|---|---|\n'
for pair in $(seq 1 "$pairs"); do
  order=(A B)
  if [ $((pair % 2)) = 0 ]; then order=(B A); fi
  for build in "${order[@]}"; do
    prefix="ab$$p${pair}$build"
    busy_poll_latency "$out/service-$build" "$prefix" "$rate" "$samples" "$out/lat.json"
    python3 - "$out/lat.json" "$pair" "$build" >>"$out/rows.tsv" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))["iceoryx2"]
l, p = s["latency_us"], s["parts_us"]
print("\t".join(sys.argv[2:4] + [f"{v:.3f}" for v in (
    l["p50"], l["p90"], l["p99"], p["to_service"]["p50"], p["compute"]["p50"], p["back"]["p50"])]))
PY
    tail -n 1 "$out/rows.tsv" | awk -F'\t' '{printf "| %s | %s | %s / %s / %s | %s / %s / %s |\n", $1, $2, $3, $4, $5, $6, $7, $8}'
  done
done
python3 - "$out/rows.tsv" "$rev_a" "$rev_b" <<'PY'
import statistics, sys
rows = [line.split("\t") for line in open(sys.argv[1]).read().splitlines()]
names = ["p50", "p90", "p99", "to service", "compute", "back"]
print(f"\nmedians over the pairs (µs; A = {sys.argv[2]}, B = {sys.argv[3]}):")
for build in "AB":
    cells = [statistics.median(float(r[2 + i]) for r in rows if r[1] == build) for i in range(6)]
    print(f"  {build}: " + ", ".join(f"{n} {c:.2f}" for n, c in zip(names, cells)))
by_pair = {}
for r in rows:
    by_pair.setdefault(r[0], {})[r[1]] = r
for i, n in ((0, "p50"), (2, "p99"), (5, "back")):
    lower = sum(1 for p in by_pair.values() if float(p["B"][2 + i]) < float(p["A"][2 + i]))
    print(f"  {n} lower with B in {lower} of {len(by_pair)} pairs")
PY
