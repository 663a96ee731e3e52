"""`Pipeline`: one process's connection to an EDM pipeline, without knowing iceoryx2.

    with Pipeline.join(prefix="lab") as p:
        info = p.model_info()
        p.publish_command(q, qd, qdd)          # sequence, stamp and wake-up handled
        for report in p.reports(timeout_s=1.0):
            print(report.sigma_max)

Topics live under `edm/<prefix>/…`; `ipc_prefix` / `ipc_root` select the iceoryx2 domain
(see `Domain`). Streams are opened on first use with the exact QoS of the interface.
"""

from __future__ import annotations

import gc
import math
import re
from typing import Iterator, Optional, Sequence

from . import _generated as gen
from ._ipc import Domain, RpcClient, StreamPublisher, StreamSubscriber, create_node, monotonic_ns
from .errors import ClosedError, InvalidArgument

_PREFIX = re.compile(r"^[A-Za-z0-9_.\-/]{1,64}$")

SERVICE_OUTPUTS = ("disturbance_report", "wheel_command", "saturation_warning", "event", "health")
"""The streams `edm-disturbance` publishes."""


def _check_prefix(prefix: str) -> str:
    if not _PREFIX.match(prefix) or prefix.startswith("/") or prefix.endswith("/"):
        raise InvalidArgument(
            f"prefix {prefix!r} is not valid: use 1 to 64 characters from a-z, A-Z, 0-9, '_', '-', "
            "'.' and '/' (not at either end)"
        )
    return prefix


class Pipeline:
    """Ports of one pipeline (topic prefix) in one iceoryx2 domain; `close()` (or leaving the
    `with` block) drops them all and, if this was the domain's last node, removes iceoryx2's
    node counter from /dev/shm, so nothing is left behind whichever side exits first."""

    def __init__(self, prefix: str, domain: Domain, node_name: str, subscribe: Sequence[str]) -> None:
        self.prefix = _check_prefix(prefix)
        self.domain = domain
        self._node = create_node(domain, node_name)
        self._publishers: dict[str, StreamPublisher] = {}
        self._subscribers: dict[str, StreamSubscriber] = {}
        self._rpc: dict[str, RpcClient] = {}
        self._sequence = 0
        self._closed = False
        try:
            for topic in subscribe:
                self.subscriber(topic)
        except BaseException:
            self.close()
            raise

    @classmethod
    def join(
        cls,
        prefix: str = "default",
        ipc_prefix: Optional[str] = None,
        ipc_root: Optional[str] = None,
        config_file: Optional[str] = None,
        node_name: str = "edm-python",
        subscribe: Sequence[str] = (),
    ) -> "Pipeline":
        """Joins pipeline `prefix` in the iceoryx2 domain (`ipc_prefix`, `ipc_root`; default:
        `EDM_IPC_PREFIX` / `EDM_IPC_ROOT`, else the built-in config's `edm_`,
        `/tmp/edm-iceoryx2/`). `subscribe` opens those streams now, so that nothing published
        from here on is missed; other streams open on first use."""
        return cls(prefix, Domain(ipc_prefix, ipc_root, config_file), node_name, subscribe)

    # -- plumbing ------------------------------------------------------------------------

    def _live(self) -> None:
        if self._closed:
            raise ClosedError("the pipeline connection is closed")

    def service_name(self, topic: str) -> str:
        """The iceoryx2 service name of `topic`: `edm/<prefix>/<topic>`."""
        return gen.SERVICE_NAME_PATTERN.replace("{namespace}", self.prefix).replace("<topic>", topic)

    def _stream(self, topic: str):
        if topic not in gen.STREAMS:
            raise InvalidArgument(f"unknown stream {topic!r}; the streams are {sorted(gen.STREAMS)}")
        return gen.STREAMS[topic]

    def publisher(self, topic: str) -> StreamPublisher:
        """The publisher of `topic` (opened on first use)."""
        self._live()
        if topic not in self._publishers:
            payload, qos, events = self._stream(topic)
            self._publishers[topic] = StreamPublisher(self._node, self.service_name(topic), payload, qos, events)
        return self._publishers[topic]

    def subscriber(self, topic: str) -> StreamSubscriber:
        """The subscriber of `topic` (opened on first use)."""
        self._live()
        if topic not in self._subscribers:
            payload, qos, events = self._stream(topic)
            self._subscribers[topic] = StreamSubscriber(self._node, self.service_name(topic), payload, qos, events)
        return self._subscribers[topic]

    # -- commands ------------------------------------------------------------------------

    @property
    def last_sequence(self) -> int:
        """Sequence number of the last command `publish_command` sent (0: none yet)."""
        return self._sequence

    def publish_command(
        self,
        q: Sequence[float],
        qd: Optional[Sequence[float]] = None,
        qdd: Optional[Sequence[float]] = None,
        stamp_ns: Optional[int] = None,
    ) -> int:
        """Publishes a joint command (rad or m, per s, per s², model joint order; `qd`, `qdd`
        default to zero) with the next sequence number (1, 2, …) and a `CLOCK_MONOTONIC`
        stamp, and wakes the consumers; returns the sequence. Values are sent as given: the
        service validates them (finite, joint count, limits) and counts what it rejects."""
        n = len(q)
        qd = [0.0] * n if qd is None else qd
        qdd = [0.0] * n if qdd is None else qdd
        if not (len(qd) == n and len(qdd) == n):
            raise InvalidArgument(f"q, qd, qdd have {n}, {len(qd)}, {len(qdd)} values: they must be equal")
        if n > gen.MAX_JOINTS:
            raise InvalidArgument(f"{n} joints: a command carries at most {gen.MAX_JOINTS}")
        command = gen.JointCommand()
        command.sequence = self._sequence + 1
        command.stamp_ns = monotonic_ns() if stamp_ns is None else stamp_ns
        command.dof = n
        for j in range(n):
            command.q[j], command.qd[j], command.qdd[j] = q[j], qd[j], qdd[j]
        self.publish_raw(command)
        self._sequence = command.sequence
        return command.sequence

    def publish_raw(self, command) -> int:
        """Publishes a prepared `JointCommand` exactly as it is (sequence and stamp included:
        for tests of the service's checks); returns the subscribers reached."""
        return self.publisher("joint_command").publish(command)

    def publish_wheel_telemetry(self, speed_rad_s: Sequence[float], momentum_nms: Sequence[float]) -> int:
        """Publishes measured rotor speeds (rad/s, relative to the spacecraft) and momenta
        (N·m·s), cluster order, stamped now (what a wheel driver does after each step)."""
        m = len(speed_rad_s)
        if len(momentum_nms) != m or m > gen.MAX_WHEELS:
            raise InvalidArgument(
                f"{m} speeds and {len(momentum_nms)} momenta: they must be equal and at most {gen.MAX_WHEELS}"
            )
        t = gen.WheelTelemetry()
        t.stamp_ns = monotonic_ns()
        t.wheel_count = m
        for i in range(m):
            t.speed_rad_s[i], t.momentum_nms[i] = speed_rad_s[i], momentum_nms[i]
        return self.publisher("wheel_telemetry").publish(t)

    # -- streams -------------------------------------------------------------------------

    def receive(self, topic: str, timeout_s: float = 1.0) -> list:
        """Every queued sample of `topic` (oldest first); if none, waits up to `timeout_s`."""
        _check_timeout(timeout_s)
        return self.subscriber(topic).receive(timeout_s)

    def iterate(self, topic: str, timeout_s: float = 1.0) -> Iterator:
        """Yields the samples of `topic` as they arrive; stops when none came for `timeout_s`."""
        _check_timeout(timeout_s)
        while True:
            got = self.subscriber(topic).receive(timeout_s)
            if not got:
                return
            yield from got

    def latest(self, topic: str, timeout_s: float = 1.0):
        """The newest sample of `topic` (waiting up to `timeout_s` if none is queued), or None."""
        got = self.receive(topic, timeout_s)
        return got[-1] if got else None

    def reports(self, timeout_s: float = 1.0) -> Iterator:
        """`DisturbanceReport`s as they arrive (see `iterate`)."""
        return self.iterate("disturbance_report", timeout_s)

    def wheel_commands(self, timeout_s: float = 1.0) -> Iterator:
        """`WheelCommand`s as they arrive (see `iterate`)."""
        return self.iterate("wheel_command", timeout_s)

    def warnings(self, timeout_s: float = 1.0) -> Iterator:
        """`SaturationWarning`s as they arrive (see `iterate`)."""
        return self.iterate("saturation_warning", timeout_s)

    def events(self, timeout_s: float = 1.0) -> Iterator:
        """`Event`s as they arrive (see `iterate`)."""
        return self.iterate("event", timeout_s)

    def health(self, timeout_s: float = 1.0):
        """The newest `Health` (waiting up to `timeout_s`), or None."""
        return self.latest("health", timeout_s)

    def wait_for(self, topic: str, predicate, timeout_s: float):
        """The first sample of `topic` for which `predicate(sample)` is true, or None after
        `timeout_s` seconds."""
        _check_timeout(timeout_s)
        deadline = monotonic_ns() + int(timeout_s * 1e9)
        while True:
            remaining = (deadline - monotonic_ns()) / 1e9
            if remaining <= 0:
                return None
            for sample in self.subscriber(topic).receive(remaining):
                if predicate(sample):
                    return sample

    # -- queries -------------------------------------------------------------------------

    def model_info(self, timeout_s: float = 2.0):
        """Asks the disturbance service for its model: a `ModelInfoResponse` (use
        `joint_names(info)` and `model_name(info)` for the names)."""
        _check_timeout(timeout_s)
        return self._rpc_client("model_info").call(gen.ModelInfoRequest(), timeout_s)

    def plan(self, request, timeout_s: float = 60.0):
        """Asks `edm-planner` to plan `request` (a `PlanRequest`): its `PlanResponse`, whose
        `status` is a `PlanStatus` code and whose note (`plan_note(response)`) says why a plan
        failed. Planning takes milliseconds to seconds (a refused 7-DOF search ≈ 10 s);
        `QueryError` when no planner answers within `timeout_s`."""
        _check_timeout(timeout_s)
        if not isinstance(request, gen.PlanRequest):
            raise InvalidArgument(f"plan: a PlanRequest is needed, got {type(request).__name__}")
        return self._rpc_client("plan").call(request, timeout_s)

    def servers(self, rpc: str) -> int:
        """How many servers of `rpc` (`"model_info"`, `"plan"`) are up."""
        return self._rpc_client(rpc).server_count()

    def _rpc_client(self, rpc: str) -> RpcClient:
        self._live()
        if rpc not in gen.RPCS:
            raise InvalidArgument(f"{rpc!r}: not a request-response service ({', '.join(gen.RPCS)})")
        if rpc not in self._rpc:
            request, response, qos, events = gen.RPCS[rpc]
            self._rpc[rpc] = RpcClient(self._node, self.service_name(rpc), request, response, qos, events)
        return self._rpc[rpc]

    # -- lifetime ------------------------------------------------------------------------

    def close(self) -> None:
        """Drops every port and the node; the domain's node counter goes too when this was
        its last node. Idempotent."""
        if self._closed:
            return
        self._closed = True
        for ports in (self._publishers, self._subscribers, self._rpc):
            for port in ports.values():
                port.close()
            ports.clear()
        self._node = None
        gc.collect()
        self.domain.release_if_unused()

    def __enter__(self) -> "Pipeline":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _check_timeout(timeout_s: float) -> None:
    if not (isinstance(timeout_s, (int, float)) and math.isfinite(timeout_s) and timeout_s >= 0):
        raise InvalidArgument(f"timeout {timeout_s!r} s: a finite number >= 0 is needed")


def decode_name(raw) -> str:
    """A zero-padded UTF-8 name field as text."""
    data = bytes(raw)
    return data.split(b"\0", 1)[0].decode("utf-8", errors="replace")


def plan_note(response) -> str:
    """The note of a `PlanResponse`: why it failed, or a short summary."""
    return decode_name(response.note)


def model_name(info) -> str:
    """The model name of a `ModelInfoResponse`."""
    return decode_name(info.model_name)


def joint_names(info) -> list[str]:
    """The joint names of a `ModelInfoResponse`, in `q` order."""
    return [decode_name(info.joint_names[j]) for j in range(min(info.dof, gen.MAX_JOINTS))]
