#!/usr/bin/env bash
# Two or more builds of the simulator's step benchmark, timed in interleaved rounds on one
# CPU (BENCHMARKS.md §4): each round runs every binary once (criterion's short settings, then
# the benchmark's three 60 s simulated runs per mode, thread CPU time), and the table gives
# per mode and binary the median over the rounds, the real-time factor and the min–max.
# On this VM's noise only a comparison inside one such run means anything.
# Usage: tools/sim-step-rounds.sh ROUNDS CPU BINARY...
#   BINARY: a build of `cargo bench -p edm-simulation --bench step --no-run` (the path it
#   prints); for an earlier commit, build it in a worktree with its own CARGO_TARGET_DIR.
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "usage: $0 ROUNDS CPU BINARY..." >&2
  exit 2
fi
rounds="$1"; cpu="$2"; shift 2
case "$rounds" in ""|0|*[!0-9]*) echo "ROUNDS must be a whole number of at least 1, not '$rounds'" >&2; exit 2;; esac
for b in "$@"; do
  [ -x "$b" ] || { echo "not an executable benchmark binary: $b" >&2; exit 2; }
done
out=$(mktemp)
trap 'rm -f "$out"' EXIT
for _ in $(seq "$rounds"); do
  for b in "$@"; do
    # `=` forms: a bare value would be taken for the benchmark's name filter.
    taskset -c "$cpu" "$b" --bench --warm-up-time=0.2 --measurement-time=1 2>&1 \
      | awk -v b="$b" '/µs\/step/ {print b, $1, $(NF-2)}' >>"$out"
  done
done
python3 - "$out" "$@" <<'PY'
import collections, statistics, sys
path, binaries = sys.argv[1], sys.argv[2:]
runs = collections.defaultdict(list)
modes = []
for line in open(path):
    b, mode, us = line.split()
    runs[(mode, b)].append(float(us))
    if mode not in modes:
        modes.append(mode)
print("µs per step (CPU time), median over the rounds; real-time factor; [min–max]")
for i, b in enumerate(binaries):
    print(f"  [{i}] {b}")
print("mode".ljust(24) + "".join(f"{'[' + str(i) + ']':>30}" for i in range(len(binaries))))
for mode in modes:
    cells = []
    for b in binaries:
        v = runs[(mode, b)]
        m = statistics.median(v)
        cells.append(f"{m:6.2f} {1000 / m:5.0f}x [{min(v):.2f}-{max(v):.2f}]".rjust(30))
    print(mode.ljust(24) + "".join(cells))
PY
