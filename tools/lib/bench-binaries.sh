# Sourced by the tools/bench-*.sh scripts: builds the named binaries (release, or debug
# with EDM_BENCH_DEBUG=1 for CI smokes) and sets `bin` to their directory.
# Usage: bench_binaries edm-disturbance edm [more…]
bench_binaries() {
  local args=()
  for b in "$@"; do args+=(--bin "$b"); done
  if [ "${EDM_BENCH_DEBUG:-0}" = 1 ]; then
    cargo build --quiet "${args[@]}"
    bin=target/debug
  else
    cargo build --release --quiet "${args[@]}"
    bin=target/release
  fi
}
