#!/usr/bin/env bash
# Where the per-cycle evaluation spends its time, by kernel source file (BENCHMARKS.md §1a):
# criterion's `kernel/cycle/chain7` (the 7-DOF arm) alone under `perf record`, each sampled
# instruction attributed through its inlined call chain (`addr2line -i`) to the innermost
# file of common/dynamics/src other than the arithmetic helpers (arith.rs), whose lines are
# counted for their caller. Prints the shares by file and the ten largest source lines.
# Usage: tools/profile-cycle.sh [SECONDS] [BENCH-FILTER]  (default 8, kernel/cycle/chain7)
# Needs perf and binutils' addr2line; release build with debug info (the workspace default).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-8}"
filter="${2:-kernel/cycle/chain7}"
bench=$(cargo bench -p edm-dynamics --bench kernel --no-run --message-format=json 2>/dev/null \
  | python3 -c 'import json,sys
for l in sys.stdin:
    m = json.loads(l)
    if m.get("reason") == "compiler-artifact" and m.get("executable") and m["target"]["name"] == "kernel":
        print(m["executable"])')
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
perf record -q -o "$out/perf.data" -F 10000 -- "$bench" --bench --profile-time "$seconds" "$filter" \
  >/dev/null 2>&1
# Everything of the cycle is inlined into one function: annotate the hottest symbol only.
perf report -i "$out/perf.data" --no-children --sort symbol --stdio >"$out/report.txt" 2>/dev/null
hot=$(awk '/^ +[0-9.]+% +\[\.\]/ {print $3; exit}' "$out/report.txt")
echo "hottest symbol: $hot"
perf annotate -i "$out/perf.data" --stdio -s "$hot" 2>/dev/null \
  | awk '/^ +[0-9]+\.[0-9]+ :/ {a=$3; sub(":", "", a); print a, $1}' >"$out/addrs.txt"
python3 - "$bench" "$out/addrs.txt" <<'PY'
import collections, subprocess, sys
binary, path = sys.argv[1], sys.argv[2]
rows = [line.split() for line in open(path)]
# One addr2line for all addresses: with -a each address's inline chain follows its address.
out = subprocess.run(["addr2line", "-e", binary, "-a", "-i", "-f", "-C"] + ["0x" + a for a, _ in rows],
                     capture_output=True, text=True).stdout.split("\n")
chains, current = [], None
for line in out:
    if line.startswith("0x"):
        current = []
        chains.append(current)
    elif current is not None and line:
        current.append(line)
by_file, by_line, total = collections.Counter(), collections.Counter(), 0.0
for (addr, pct), chain in zip(rows, chains):
    pct = float(pct)
    total += pct
    frames = [loc for loc in chain[1::2] if "common/dynamics/src" in loc and "arith.rs" not in loc]
    if frames:
        where = frames[0].split("/src/")[-1].split(" ")[0]
        by_file[where.split(":")[0]] += pct
        by_line[where] += pct
    else:
        by_file["(outside the kernel)"] += pct
print(f"{total:.1f} % of the hottest symbol's samples; by kernel source file:")
for f, p in by_file.most_common():
    print(f"  {p:5.1f} %  {f}")
print("largest source lines:")
for f, p in by_line.most_common(10):
    print(f"  {p:5.1f} %  {f}")
PY
