#!/usr/bin/env bash
# The kernel against Pinocchio, side by side, in one run on one machine (BENCHMARKS.md §1).
#
# 1. A virtual environment under target/ with the pin wheel (Pinocchio 4.1.0: its C++ headers
#    ship under the wheel's cmeel prefix) and cmeel-eigen (Eigen's headers).
# 2. Pinocchio's own URDF parser reads the model (tools/pinocchio/dump_model.py); a small C++
#    program (tools/pinocchio/bench_pinocchio.cpp, -O3 -march=native, header-only) rebuilds it,
#    checks it against the parsed one, and times crba + the 6x6 Cholesky solve for Z, and
#    rnea, nonLinearEffects and aba on the floating base.
# 3. Z2 from both sides at one joint state must agree (relative 1e-10) before anything is timed.
# 4. ROUNDS rounds, interleaved: Pinocchio, then `edm bench kernel`, each round; the medians
#    of the per-round medians are printed with the ratios.
#
# Usage: tools/bench-pinocchio.sh [--smoke] [URDF]   (default configs/models/arm7_large_spacecraft.urdf)
#   --smoke: one round of a few hundred samples with the debug `edm` (CI: proves the binaries
#            run and agree; no timing is asserted or meaningful).
# Environment: ROUNDS (default 3), ITERATIONS (default 200000), PIN_CPU (default 0: both
#   sides run on CPU 0; empty: not pinned).
set -euo pipefail
cd "$(dirname "$0")/.."

smoke=0
if [ "${1:-}" = "--smoke" ]; then
  smoke=1
  shift
fi
urdf="${1:-configs/models/arm7_large_spacecraft.urdf}"
[ -f "$urdf" ] || { echo "bench-pinocchio: no such URDF: $urdf" >&2; exit 2; }
if [ "$smoke" = 1 ]; then
  rounds=1 iterations=300 warmup=30
else
  rounds="${ROUNDS:-3}" iterations="${ITERATIONS:-200000}" warmup=20000
fi

work=target/bench-pinocchio
venv="$work/venv"
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c 'import pinocchio' 2>/dev/null; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet pin==4.1.0 cmeel-eigen==3.4.1
fi
prefix="$("$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')/cmeel.prefix"
[ -d "$prefix/include/pinocchio" ] && [ -d "$prefix/include/eigen3" ] ||
  { echo "bench-pinocchio: no Pinocchio or Eigen headers under $prefix" >&2; exit 2; }
pin_version=$("$venv/bin/python" -c 'import pinocchio; print(pinocchio.__version__)')

# The C++ program, rebuilt only when its source changed (the header-only build takes minutes).
bin="$work/bench_pinocchio"
src=tools/pinocchio/bench_pinocchio.cpp
if [ ! -x "$bin" ] || [ "$src" -nt "$bin" ]; then
  echo "compiling $src (Pinocchio $pin_version, header-only, -O3 -march=native; takes minutes)" >&2
  "${CXX:-g++}" -std=c++17 -O3 -march=native -DNDEBUG \
    -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 \
    -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12 \
    -I"$prefix/include" -I"$prefix/include/eigen3" "$src" -o "$bin.tmp"
  mv "$bin.tmp" "$bin"
fi

stem=$(basename "$urdf" .urdf)
model_txt="$work/$stem.pinocchio.txt"
"$venv/bin/python" tools/pinocchio/dump_model.py "$urdf" "$model_txt"

if [ "$smoke" = 1 ]; then
  cargo build --quiet -p edm-cli --bin edm
  edm=target/debug/edm
else
  cargo build --quiet --release -p edm-cli --bin edm
  edm=target/release/edm
fi

# Cross-check: Z2 from Pinocchio and from edm at one joint state (joint names must match).
n=$(grep -c '^joint ' "$model_txt")
q=$(python3 -c "import sys; n=int(sys.argv[1]); print(','.join(f'{0.2 - 0.13 * j:.3f}' for j in range(n)))" "$n")
"$bin" "$model_txt" --z2 "$q" > "$work/z2-pinocchio.json"
"$edm" z2 --model "$urdf" --q "$q" --format json > "$work/z2-edm.json"
python3 - "$work/z2-pinocchio.json" "$work/z2-edm.json" <<'PY'
import json, math, sys
pin, edm = (json.load(open(p)) for p in sys.argv[1:3])
if pin["joint_names"] != edm["joint_names"]:
    sys.exit(f"bench-pinocchio: joint orders differ: {pin['joint_names']} vs {edm['joint_names']}")
num = sum((a - b) ** 2 for ra, rb in zip(pin["z2"], edm["z2"]) for a, b in zip(ra, rb))
den = sum(a * a for r in pin["z2"] for a in r)
err = math.sqrt(num / den)
print(f"Z2 cross-check at q = [{', '.join(f'{x:g}' for x in edm['q'])}]: |Z2_edm - Z2_pin| / |Z2_pin| = {err:.1e}")
if not err <= 1e-10:
    sys.exit("bench-pinocchio: Z2 differs between edm and Pinocchio")
PY

# Both sides on one CPU (PIN_CPU, default 0; empty: no pinning): on these VMs the two vCPUs
# run at different speeds from minute to minute: three unpinned runs gave edm medians of
# 1 012-1 593 ns against Pinocchio's 1 222-1 253; pinned, three runs agreed within 4 %.
pin_cpu="${PIN_CPU-0}"
on_cpu=()
if [ -n "$pin_cpu" ] && command -v taskset >/dev/null; then on_cpu=(taskset -c "$pin_cpu"); fi
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg); $rounds round(s) of $iterations samples, interleaved${on_cpu:+, both on CPU $pin_cpu}"
results="$work/results.jsonl"
: > "$results"
for round in $(seq 1 "$rounds"); do
  "${on_cpu[@]}" "$bin" "$model_txt" "$iterations" "$warmup" | sed "s/^{/{\"round\": $round, /" >> "$results"
  "${on_cpu[@]}" "$edm" bench kernel --model "$urdf" --iterations "$iterations" --warmup "$warmup" --format json |
    python3 -c "
import json, sys
d = json.load(sys.stdin)
for what, s in d['stages'].items():
    print(json.dumps({**s, 'round': $round, 'peer': 'edm', 'what': what, 'dof': d['dof'], 'build': d['build']}))
" >> "$results"
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"

python3 - "$results" "$stem" "$pin_version" "$smoke" <<'PY'
import json, statistics, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
stem, pin_version, smoke = sys.argv[2], sys.argv[3], sys.argv[4] == "1"
def med(peer, what, key="median_ns"):
    v = [r[key] for r in rows if r["peer"] == peer and r["what"] == what]
    return statistics.median(v), v
def line(label, peer, what):
    m, v = med(peer, what)
    p99, _ = med(peer, what, "p99_ns")
    print(f"  {label:<58} {m:>8.0f} ns   (rounds: {', '.join(str(x) for x in v)}; p99 {p99:.0f})")
    return m
n = rows[0]["dof"]
print(f"\nmodel {stem} (n = {n}); Pinocchio {pin_version} C++ -O3 -march=native; edm {rows[-1].get('build', '?')} build")
print("per-call medians (median over rounds; each call timed with two clock reads, ~20 ns, on both sides)")
print(" edm")
cycle = line("cycle: evaluate (A, B, Z, SVD, null basis, wheel terms)", "edm", "cycle")
z = line("z: forward kinematics + A, B + Z = -A^-1 B", "edm", "z")
mm = line("mass_matrix: full H (crba::mass_matrix)", "edm", "mass_matrix")
bias = line("bias: C(q, nu) nu (rnea::bias_forces)", "edm", "bias")
aba = line("aba: forward dynamics, floating base, O(n) (articulated)", "edm", "aba")
line("hybrid: base acceleration + efforts from qdd (articulated)", "edm", "hybrid")
print(" Pinocchio")
local = line("crba (LOCAL) + 6x6 LLT solve for Z", "pinocchio", "crba_z_local")
world = line("crba (WORLD) + 6x6 LLT solve for Z", "pinocchio", "crba_z_world")
line("rnea(q, v, a), floating base", "pinocchio", "rnea")
nle = line("nonLinearEffects(q, v): C(q, v) v", "pinocchio", "nle")
pin_aba = line("aba(q, v, tau), floating base", "pinocchio", "aba")
peer = min(local, world)
print("\nratios (Pinocchio / edm; > 1: edm faster), against the faster crba variant:")
print(f"  full cycle vs crba + Z:       {peer / cycle:.2f}x")
print(f"  Z stage    vs crba + Z:       {peer / z:.2f}x")
print(f"  bias       vs nonLinearEffects: {nle / bias:.2f}x")
print(f"  aba        vs aba:            {pin_aba / aba:.2f}x")
if smoke:
    print("(smoke run: a few hundred samples of a debug build; the numbers mean nothing)")
PY
