#!/usr/bin/env bash
# Real-time benchmark of edm-sim (release build), in an isolated iceoryx2 domain:
#  1. the pipeline at 1 kHz: edm command --demo sine → edm-disturbance (timer, 1 kHz) →
#     edm-sim --mode realtime (wheels from the service), for DURATION s;
#  2. edm-sim alone (--start now, wheels with the kernel feedforward and attitude PD, and
#     jets: every controller runs), paced at SPEEDS× real time: the real-time factor it
#     sustains.
# Usage: services/simulator/bench/realtime.sh [MODEL] [DURATION_S] [OUT_DIR]
# Prints each run's summary (the --stats-json of edm-sim).
set -euo pipefail
cd "$(dirname "$0")/../../.."
MODEL=${1:-arm7_large_spacecraft}
DURATION=${2:-20}
OUT=${3:-target/sim-bench}
SPEEDS=${SPEEDS:-"1 10 50 100"}
mkdir -p "$OUT"
cargo build --release --bin edm-sim --bin edm-disturbance --bin edm >&2
BIN=target/release
export EDM_IPC_PREFIX="edmbench$$_" EDM_IPC_ROOT="/tmp/edm-bench-$$/"
export RUST_LOG=${RUST_LOG:-warn}
trap 'rm -rf "$EDM_IPC_ROOT"' EXIT

summary() {
  python3 - "$1" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
c = s["counters"]
print(f"  steps {c['steps']}, sim {s['sim_time_s']:.3f} s in {s['wall_s']:.3f} s wall: "
      f"real-time factor {s['real_time_factor']:.4f} (speed asked {s['speed']})")
for k in ("step_ns", "tick_ns", "lag_ns"):
    p = s[k]
    print(f"  {k:8s} p50 {p['p50']:>9} p90 {p['p90']:>9} p99 {p['p99']:>9} p99.9 {p['p999']:>9} max {p['max']:>10}")
print(f"  overruns {s['overruns']} (slipped periods {s['slipped_periods']}), deferred steps {s['deferred_steps']}")
print(f"  commands accepted {c['commands_accepted']} rejected {sum(c['rejected_by_reason'])}; "
      f"wheel commands used {c['wheel_latest']} (safe-zero {c['wheel_safe_zero']}), missing {c['wheel_missing']}")
PY
}

echo "== $(nproc) CPUs, load average $(cut -d' ' -f1-3 /proc/loadavg), model $MODEL, step 1 ms"
echo "== 1. pipeline at 1 kHz for $DURATION s: edm command → edm-disturbance → edm-sim --mode realtime"
$BIN/edm-disturbance --model "$MODEL" --prefix bench &
SVC=$!
$BIN/edm-sim --model "$MODEL" --prefix bench --mode realtime --control wheels \
  --feedforward external --feedback off --wheels pyramid4 --stats-json "$OUT/pipeline.json" &
SIM=$!
sleep 1
$BIN/edm command --model "$MODEL" --prefix bench --demo sine --rate 1000 --duration "$DURATION" 2>/dev/null
kill -TERM $SIM; wait $SIM
kill -TERM $SVC; wait $SVC
summary "$OUT/pipeline.json"

for speed in $SPEEDS; do
  echo "== 2. edm-sim alone at ${speed}× real time for $DURATION s of wall time (wheels+jets, kernel feedforward, PD)"
  cfg="$OUT/tumble.toml"
  printf '[initial]\nangular_velocity_b_rad_s = [0.01, -0.02, 0.03]\n' > "$cfg"
  RUST_LOG=error $BIN/edm-sim --model "$MODEL" --prefix bench --mode realtime --start now --speed "$speed" \
    --max-catchup 1000 --control wheels+jets --feedforward kernel --feedback on \
    --config "$cfg" --stats-json "$OUT/speed-$speed.json" &
  SIM=$!
  sleep "$DURATION"
  kill -TERM $SIM; wait $SIM
  summary "$OUT/speed-$speed.json"
done
left=$(ls /dev/shm | grep "^$EDM_IPC_PREFIX" || true)
[ -z "$left" ] || { echo "shared memory left: $left"; exit 1; }
