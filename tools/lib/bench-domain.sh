# Sourced by the tools/bench-*.sh scripts: a scratch directory and an iceoryx2 domain of the
# script's own (so a benchmark never joins, or leaves files in, another pipeline's domain).
# Usage: bench_domain TAG   sets `out` (a new temporary directory: the caller removes it, in
#        its EXIT trap) and exports EDM_IPC_PREFIX=edm<TAG><pid>_ and EDM_IPC_ROOT=$out/ipc/.
bench_domain() {
  out=$(mktemp -d)
  export EDM_IPC_PREFIX="edm$1$$_"
  export EDM_IPC_ROOT="$out/ipc/"
  mkdir -p "$EDM_IPC_ROOT"
}
