# Sourced by the tools/bench-*.sh scripts that time one busy-poll service at a time: starts
# SERVICE (an edm-disturbance binary) in busy-poll mode on CPU $service_cpu in the domain
# prefix PREFIX, runs the pinned, spinning commander `edm bench latency --transport iceoryx2
# --mode poll` against it at RATE (0: back to back) for SAMPLES commands, writes the
# commander's JSON to JSON and stops the service. On any failure prints the service's log
# and exits. Needs `bin` and `out` (bench-binaries.sh, bench-domain.sh), `model`, `pin`,
# `service_cpu`.
# Usage: busy_poll_latency SERVICE PREFIX RATE SAMPLES JSON [MORE SERVICE ARGUMENTS…]
busy_poll_latency() {
  local service_bin="$1" prefix="$2" rate="$3" samples="$4" json="$5"
  shift 5
  taskset -c "$service_cpu" "$service_bin" --prefix "$prefix" --model "$model" \
    --mode busy-poll "$@" >"$out/service.log" 2>&1 &
  local service=$!
  sleep 1.5
  "$bin/edm" bench latency --transport iceoryx2 --prefix "$prefix" --mode poll --rate "$rate" \
    --pin "$pin" --samples "$samples" --warmup $((samples / 50 + 10)) --format json \
    >"$json" || { kill -INT "$service"; wait "$service" || true; cat "$out/service.log" >&2; exit 1; }
  kill -INT "$service"
  wait "$service" || { cat "$out/service.log" >&2; exit 1; }
}
