"""Nothing of a domain stays in /dev/shm or below its root, whichever side exits first."""

from __future__ import annotations

from conftest import join, wait_until

import edm_client as ec


def use_everything(p, procs):
    wait_until("the service's health", lambda: p.health(0.05) is not None, 15, procs)
    p.model_info()
    seq = p.publish_command([0.1, 0.2, 0.3])
    assert p.wait_for("disturbance_report", lambda r: r.command_sequence == seq, 5.0) is not None
    p.publish_wheel_telemetry([0.0] * 4, [0.0] * 4)


def test_client_closes_first(procs, domain):
    procs.start("edm-disturbance", "--prefix", "c1", "--mode", "on-command")
    with join(domain, "c1", subscribe=ec.SERVICE_OUTPUTS) as p:
        use_everything(p, procs)
    assert domain.node_count() == 1  # the service's node only
    assert procs.stop() == [0]
    assert domain.shm_files() == [] and domain.root_files() == []


def test_service_exits_first(procs, domain):
    procs.start("edm-disturbance", "--prefix", "c2", "--mode", "on-command")
    p = join(domain, "c2", subscribe=ec.SERVICE_OUTPUTS)
    try:
        use_everything(p, procs)
        assert procs.stop() == [0]
        # The client still holds its ports (and iceoryx2's node counter stays with them).
        assert domain.shm_files() and domain.node_count() == 1
    finally:
        p.close()
    assert domain.node_count() == 0
    assert domain.shm_files() == [] and domain.root_files() == []
    p.close()  # idempotent
