"""A client that creates a pipeline topic first, with the official binding's own defaults,
does not stop the real `edm-disturbance` from starting (issue 10, item 4)."""

from __future__ import annotations

import ctypes
import gc

import iceoryx2 as iox
from conftest import join, wait_until

import edm_client as ec
from edm_client import _ipc


def create_joint_command_with_binding_defaults(node, prefix: str):
    """`edm/<prefix>/joint_command` as a client that ignores the documented QoS creates it:
    iceoryx2's built-in numbers (buffer 2 instead of 32, history 0, 2 publishers, 8
    subscribers) and no lifecycle events."""
    name = iox.ServiceName.new(f"edm/{prefix}/joint_command")
    pubsub = (
        node.service_builder(name)
        .publish_subscribe(ec.JointCommand)
        .subscriber_max_buffer_size(2)
        .history_size(0)
        .max_publishers(2)
        .max_subscribers(8)
        .create()
    )
    event = (
        node.service_builder(name)
        .event()
        .max_notifiers(2)
        .max_listeners(2)
        .disable_notifier_created_event()
        .disable_notifier_dropped_event()
        .disable_notifier_dead_event()
        .create()
    )
    return pubsub, event


def test_a_client_that_creates_joint_command_first_does_not_stop_the_service(procs, domain):
    prefix = "first"
    node = _ipc.create_node(domain, "foreign-client")
    pubsub, event = create_joint_command_with_binding_defaults(node, prefix)
    publisher = pubsub.publisher_builder().create()
    notifier = event.notifier_builder().default_event_id(iox.EventId.new(0)).create()
    service = procs.start("edm-disturbance", "--model", "table2_three_link", "--prefix", prefix)
    with join(domain, prefix, subscribe=ec.SERVICE_OUTPUTS) as p:
        wait_until("the service's health", lambda: p.health(0.05) is not None, 15, procs)
        assert service.poll() is None, procs.log_text()
        # A command through the client's own services is computed.
        cmd = ec.JointCommand()
        cmd.sequence, cmd.stamp_ns, cmd.dof = 5, ec.monotonic_ns(), 3
        for j, q in enumerate((0.3, 0.8, -0.6)):
            cmd.q[j] = q
        sample = publisher.loan_uninit()
        ctypes.memmove(sample.payload_ptr, ctypes.addressof(cmd), ctypes.sizeof(cmd))
        sample.assume_init().send()
        notifier.notify()
        report = p.wait_for("disturbance_report", lambda r: r.command_sequence == 5, 5.0)
        assert report is not None, procs.log_text()
        health = p.wait_for("health", lambda h: h.commands_accepted >= 1, 5.0)
        assert health is not None and sum(health.rejected_by_reason) == 0
    del publisher, notifier, pubsub, event, node, sample
    gc.collect()
    assert procs.stop() == [0]
    domain.release_if_unused()
