"""Round-trip time from Python: publish a joint command, receive its disturbance report.

Starts `edm-disturbance --mode on-command` in a private iceoryx2 domain (binaries from
EDM_BIN_DIR, default <repo>/target/debug), sends N commands one at a time and prints the
p50 / p99 / max of command → report (µs, CLOCK_MONOTONIC). A measurement, not a test.

    python clients/python/bench/roundtrip.py --count 2000
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import subprocess
import tempfile
import time
from pathlib import Path

from edm_client import Domain, Pipeline, monotonic_ns

REPO = Path(__file__).resolve().parents[3]


def percentile(sorted_values, p):
    return sorted_values[min(len(sorted_values) - 1, int(round(p / 100 * (len(sorted_values) - 1))))]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--count", type=int, default=2000)
    ap.add_argument("--warmup", type=int, default=100)
    ap.add_argument("--model", default="table2_three_link")
    ap.add_argument("--wait", choices=("wake", "spin"), default="wake",
                    help="wake: sleep on the report's event service; spin: poll without sleeping")
    args = ap.parse_args()
    bins = Path(os.environ.get("EDM_BIN_DIR") or REPO / "target" / "debug")
    service_bin = bins / "edm-disturbance"
    if not service_bin.is_file():
        raise SystemExit(f"{service_bin} not found: build it with `cargo build --bins` in {REPO}")
    base = tempfile.mkdtemp(prefix="edmbench", dir="/tmp")
    domain = Domain(ipc_prefix=f"edmbench{os.getpid()}_", ipc_root=os.path.join(base, "ipc"))
    env = dict(os.environ, EDM_IPC_PREFIX=domain.prefix, EDM_IPC_ROOT=domain.root, RUST_LOG="warn")
    service = subprocess.Popen([str(service_bin), "--model", args.model, "--prefix", "bench", "--mode", "on-command"], env=env)
    rtts = []
    try:
        with Pipeline.join("bench", ipc_prefix=domain.prefix, ipc_root=domain.root, subscribe=("health", "disturbance_report")) as p:
            if p.health(15.0) is None:
                raise SystemExit("edm-disturbance did not start")
            n = p.model_info().dof
            reports = p.subscriber("disturbance_report")
            for k in range(args.warmup + args.count):
                q = [0.1 + 1e-4 * (k % 100)] * n
                t0 = monotonic_ns()
                seq = p.publish_command(q)
                while True:
                    got = reports.poll() if args.wait == "spin" else reports.receive(5.0)
                    if any(r.command_sequence == seq for r in got):
                        break
                    if args.wait == "wake" and not got:
                        raise SystemExit(f"no report for command {seq}")
                if k >= args.warmup:
                    rtts.append((monotonic_ns() - t0) / 1e3)
    finally:
        service.send_signal(signal.SIGTERM)
        service.wait(timeout=10)
        domain.release_if_unused()
        shutil.rmtree(base, ignore_errors=True)
    rtts.sort()
    print(f"command -> report round trip from Python ({args.count} commands, wait={args.wait}, model {args.model}):")
    print(f"  p50 {percentile(rtts, 50):.1f} us   p99 {percentile(rtts, 99):.1f} us   max {rtts[-1]:.1f} us")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
