"""Fixtures: the real binaries, one isolated iceoryx2 domain per test, and a leak check.

`EDM_BIN_DIR` names the directory of `edm-disturbance`, `edm-sim`, `edm-planner` and `edm` (default
`<repo>/target/debug`); a missing binary fails the test with the build command.
"""

from __future__ import annotations

import itertools
import json
import os
import shutil
import signal
import subprocess
import tempfile
import time
from pathlib import Path

import pytest

from edm_client import Domain, Pipeline

REPO = Path(__file__).resolve().parents[3]
BINARIES = ("edm-disturbance", "edm-sim", "edm-planner", "edm")
_COUNTER = itertools.count()


def bin_dir() -> Path:
    return Path(os.environ.get("EDM_BIN_DIR") or REPO / "target" / "debug")


@pytest.fixture(scope="session")
def bins() -> dict[str, Path]:
    d = bin_dir()
    missing = [b for b in BINARIES if not (d / b).is_file()]
    if missing:
        pytest.fail(
            f"{', '.join(missing)} not found in {d} (EDM_BIN_DIR): build them with "
            f"`cargo build --bins` in {REPO}",
            pytrace=False,
        )
    return {b: d / b for b in BINARIES}


class Processes:
    """Service binaries started in one domain; `stop()` sends SIGTERM and waits."""

    def __init__(self, bins: dict[str, Path], domain: Domain, logs: Path) -> None:
        self.bins = bins
        self.domain = domain
        self.logs = logs
        self.children: list[tuple[str, subprocess.Popen, Path]] = []

    def env(self) -> dict[str, str]:
        return dict(
            os.environ,
            EDM_IPC_PREFIX=self.domain.prefix,
            EDM_IPC_ROOT=self.domain.root,
            RUST_LOG=os.environ.get("RUST_LOG", "warn"),
        )

    def start(self, binary: str, *args: str) -> subprocess.Popen:
        log = self.logs / f"{binary}-{len(self.children)}.log"
        child = subprocess.Popen(
            [str(self.bins[binary]), *args],
            env=self.env(),
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=open(log, "wb"),
        )
        self.children.append((binary, child, log))
        return child

    def log_text(self) -> str:
        return "\n".join(f"--- {name} ---\n{log.read_text(errors='replace')}" for name, _c, log in self.children)

    def stop(self) -> list[int]:
        """Stops every child (SIGTERM; SIGKILL after 10 s); returns their exit codes."""
        codes = []
        for _name, child, _log in self.children:
            if child.poll() is None:
                child.send_signal(signal.SIGTERM)
        for _name, child, _log in self.children:
            try:
                codes.append(child.wait(timeout=10))
            except subprocess.TimeoutExpired:
                child.kill()
                codes.append(child.wait())
        return codes


@pytest.fixture
def domain():
    """A fresh domain (`edmpy<pid>x<n>_`, root under a new /tmp directory); afterwards no file
    of it may remain in /dev/shm or below the root (the test fails otherwise)."""
    base = tempfile.mkdtemp(prefix="edmpy", dir="/tmp")
    d = Domain(ipc_prefix=f"edmpy{os.getpid()}x{next(_COUNTER)}_", ipc_root=os.path.join(base, "ipc"))
    yield d
    shm, root = d.shm_files(), d.root_files()
    for path in shm:
        os.unlink(path)
    shutil.rmtree(base, ignore_errors=True)
    assert not shm and not root, f"left behind: {shm + root}"


@pytest.fixture
def procs(bins, domain, tmp_path):
    p = Processes(bins, domain, tmp_path)
    yield p
    p.stop()


def join(domain: Domain, prefix: str, **kw) -> Pipeline:
    return Pipeline.join(prefix, ipc_prefix=domain.prefix, ipc_root=domain.root, **kw)


def wait_until(what: str, predicate, timeout_s: float, procs: Processes):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.005)
    pytest.fail(f"{what} did not happen within {timeout_s} s\n{procs.log_text()}")


def edm_json(bins, *args: str) -> dict:
    out = subprocess.run([str(bins["edm"]), *args], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)
