"""iceoryx2 plumbing, the Python twin of the Rust `edm-ipc` crate.

Every number (QoS, event ids, RPC limits, listener names) comes from the generated module
(`_generated.py`, itself generated from `docs/interface.json`), never typed here. A stream
`S` is a publish-subscribe service `S` plus an event service of the same name that wakes its
consumers; an RPC `X` is a request-response service `X` plus an event service `X`.

Received samples are copied out of shared memory at once and released, so no Python object
keeps a port, a service or the node alive after `close()`.
"""

from __future__ import annotations

import ctypes
import gc
import os
import time
from importlib import resources
from typing import Callable, Generic, Optional, Type, TypeVar

import iceoryx2 as iox

from . import _generated as gen
from .errors import ConnectError, InvalidArgument, PublishError, QueryError, ReceiveError

T = TypeVar("T", bound=ctypes.Structure)

SHM_DIR = gen.SHM_DIR
"""Where POSIX shared memory objects live on Linux."""

GLOBAL_MGMT_SUFFIX = gen.GLOBAL_MGMT_SUFFIX
"""iceoryx2's per-domain node counter in /dev/shm, kept on purpose after the last node."""


def monotonic_ns() -> int:
    """`CLOCK_MONOTONIC` in nanoseconds, the clock of every `*_stamp_ns` field."""
    return time.clock_gettime_ns(time.CLOCK_MONOTONIC)


def bundled_config_path() -> str:
    """The package's copy of the repository's `configs/iceoryx2.toml`."""
    return str(resources.files(__package__).joinpath("iceoryx2.toml"))


class Domain:
    """The iceoryx2 settings of one pipeline's processes: config file, file prefix, root path.

    `ipc_prefix` (default: the config's, `edm_`) starts every /dev/shm segment and file;
    `ipc_root` (an absolute directory, default `/tmp/edm-iceoryx2/`) holds iceoryx2's files and
    sockets. Both must equal those of the services (`--ipc-prefix`, `--ipc-root` or
    `EDM_IPC_PREFIX`, `EDM_IPC_ROOT`): a different root makes a disconnected twin pipeline.
    """

    def __init__(
        self,
        ipc_prefix: Optional[str] = None,
        ipc_root: Optional[str] = None,
        config_file: Optional[str] = None,
    ) -> None:
        prefix = ipc_prefix if ipc_prefix is not None else os.environ.get(gen.IPC_PREFIX_ENV) or None
        root = ipc_root if ipc_root is not None else os.environ.get(gen.IPC_ROOT_ENV) or None
        path = config_file or os.environ.get(gen.IPC_CONFIG_ENV) or bundled_config_path()
        if not os.path.isfile(path):
            raise InvalidArgument(f"iceoryx2 config file {path!r} does not exist")
        try:
            self.config = iox.config.from_file(iox.FilePath.new(path))
        except Exception as e:
            raise InvalidArgument(f"iceoryx2 config file {path!r} is not a valid iceoryx2 0.10 config") from e
        self.config_file = path
        g = self.config.global_cfg
        if prefix is not None:
            if not prefix or "/" in prefix:
                raise InvalidArgument(f"ipc prefix {prefix!r}: a non-empty file name without '/' is needed")
            try:
                g.prefix = iox.FileName.new(prefix)
            except Exception as e:
                raise InvalidArgument(f"ipc prefix {prefix!r} is not a valid iceoryx2 file name") from e
        if root is not None:
            if not root.startswith("/"):
                raise InvalidArgument(f"ipc root {root!r} must be an absolute path")
            if not root.endswith("/"):
                root += "/"
            try:
                g.root_path = iox.Path.new(root)
            except Exception as e:
                raise InvalidArgument(f"ipc root {root!r} is not a valid iceoryx2 path") from e
        self.prefix = _semantic_text(self.config.global_cfg.prefix)
        self.root = _semantic_text(self.config.global_cfg.root_path)
        if len(self.prefix) + len(self.root) > gen.MAX_ROOT_AND_PREFIX_LEN:
            raise InvalidArgument(
                f"ipc root {self.root!r} + prefix {self.prefix!r} are "
                f"{len(self.prefix) + len(self.root)} bytes, at most {gen.MAX_ROOT_AND_PREFIX_LEN} fit "
                "(iceoryx2 puts unix sockets there)"
            )

    def node_count(self) -> int:
        """Nodes (alive, dead or inaccessible) that exist in this domain now."""
        return len(iox.Node.list(iox.ServiceType.Ipc, self.config))

    def shm_files(self) -> list[str]:
        """This domain's entries in /dev/shm (the node counter included)."""
        try:
            names = os.listdir(SHM_DIR)
        except FileNotFoundError:
            return []
        return sorted(os.path.join(SHM_DIR, n) for n in names if n.startswith(self.prefix))

    def root_files(self) -> list[str]:
        """This domain's files below the root path (directories are shared and not listed)."""
        found = []
        for dirpath, _dirs, files in os.walk(self.root):
            found.extend(os.path.join(dirpath, f) for f in files if f.startswith(self.prefix))
        return sorted(found)

    def release_if_unused(self) -> bool:
        """Removes iceoryx2's node counter from /dev/shm when no node of the domain is left
        (as the Rust processes do at exit); True if it removed it. Call after closing."""
        gc.collect()
        if self.node_count() != 0:
            return False
        removed = False
        for path in self.shm_files():
            if path.endswith(GLOBAL_MGMT_SUFFIX):
                try:
                    os.unlink(path)
                    removed = True
                except FileNotFoundError:
                    pass
        return removed


def _semantic_text(value: object) -> str:
    """The text of an iceoryx2 FileName / Path (the binding only offers its debug form)."""
    text = str(value)
    marker = 'data: "'
    start = text.find(marker)
    if start < 0:
        return text
    start += len(marker)
    return text[start : text.rfind('"')]


def create_node(domain: Domain, name: str) -> iox.Node:
    """A node in `domain`; it does not touch the process's signal handlers."""
    try:
        return (
            iox.NodeBuilder.new()
            .name(iox.NodeName.new(name))
            .config(domain.config)
            .signal_handling_mode(iox.SignalHandlingMode.Disabled)
            .create(iox.ServiceType.Ipc)
        )
    except Exception as e:
        raise ConnectError(f"creating iceoryx2 node {name!r} in domain {domain.prefix!r} at {domain.root!r}") from e


def _service_name(name: str) -> iox.ServiceName:
    try:
        return iox.ServiceName.new(name)
    except Exception as e:
        raise InvalidArgument(f"{name!r} is not a valid iceoryx2 service name") from e


def copy_payload(cls: Type[T], ptr: int) -> T:
    """A Python-owned copy of the `cls` at `ptr` (shared memory)."""
    value = cls()
    ctypes.memmove(ctypes.addressof(value), ptr, ctypes.sizeof(cls))
    return value


def _event_service(node: iox.Node, service_name: iox.ServiceName, events: dict):
    """The event service `service_name` opened (or created) with exactly `events` (an event
    QoS of the generated module: None disables a notifier event or the deadline)."""
    builder = (
        node.service_builder(service_name)
        .event()
        .max_notifiers(events["max_notifiers"])
        .max_listeners(events["max_listeners"])
        .max_nodes(events["max_nodes"])
        .event_id_max_value(events["event_id_max_value"])
    )
    if events["deadline_ns"] is None:
        builder = builder.disable_deadline()
    else:
        builder = builder.deadline(iox.Duration.from_nanos(events["deadline_ns"]))
    for key, enable, disable in (
        ("notifier_created_event", "notifier_created_event", "disable_notifier_created_event"),
        ("notifier_dropped_event", "notifier_dropped_event", "disable_notifier_dropped_event"),
        ("notifier_dead_event", "notifier_dead_event", "disable_notifier_dead_event"),
    ):
        if events[key] is None:
            builder = getattr(builder, disable)()
        else:
            builder = getattr(builder, enable)(iox.EventId.new(events[key]))
    return builder.open_or_create()


class _StreamServices(Generic[T]):
    """Both services of stream `name`, opened (or created) with the stream's exact QoS."""

    def __init__(self, node: iox.Node, name: str, payload: Type[T], qos: dict, events: dict) -> None:
        self.name = name
        self.payload = payload
        self.qos = qos
        service_name = _service_name(name)
        try:
            self.pubsub = (
                node.service_builder(service_name)
                .publish_subscribe(payload)
                .enable_safe_overflow(qos["enable_safe_overflow"])
                .subscriber_max_buffer_size(qos["subscriber_max_buffer_size"])
                .history_size(qos["history_size"])
                .subscriber_max_borrowed_samples(qos["subscriber_max_borrowed_samples"])
                .max_publishers(qos["max_publishers"])
                .max_subscribers(qos["max_subscribers"])
                .max_nodes(qos["max_nodes"])
                .open_or_create()
            )
        except Exception as e:
            raise ConnectError(
                f"stream {name!r}: publish-subscribe service of {payload.type_name()} "
                "(another payload version or other QoS?)"
            ) from e
        try:
            self.event = _event_service(node, service_name, events)
        except Exception as e:
            raise ConnectError(f"stream {name!r}: event service") from e


class StreamPublisher(Generic[T]):
    """The producing end of a stream: publish copies a value into shared memory, sends it and
    notifies the stream's event service (event id `sample`), which wakes on-command consumers."""

    def __init__(self, node: iox.Node, name: str, payload: Type[T], qos: dict, events: dict) -> None:
        self._services = _StreamServices(node, name, payload, qos, events)
        try:
            self._publisher = (
                self._services.pubsub.publisher_builder().max_loaned_samples(qos["publisher_max_loaned_samples"]).create()
            )
            self._notifier = (
                self._services.event.notifier_builder()
                .default_event_id(iox.EventId.new(gen.STREAM_EVENT_IDS["sample"]))
                .create()
            )
        except Exception as e:
            raise ConnectError(f"stream {name!r}: publisher") from e
        self.name = name
        self.payload = payload

    def publish(self, value: T) -> int:
        """Sends `value` and wakes the consumers; returns how many subscribers received it."""
        if not isinstance(value, self.payload):
            raise InvalidArgument(f"stream {self.name!r} carries {self.payload.__name__}, not {type(value).__name__}")
        try:
            sample = self._publisher.loan_uninit()
            ctypes.memmove(sample.payload_ptr, ctypes.addressof(value), ctypes.sizeof(value))
            receivers = sample.assume_init().send()
        except Exception as e:
            raise PublishError(f"stream {self.name!r}: sending a sample") from e
        try:
            self._notifier.notify()
        except Exception as e:
            raise PublishError(f"stream {self.name!r}: sample sent, wake-up failed") from e
        return receivers

    def subscriber_count(self) -> int:
        return self._services.pubsub.dynamic_config.number_of_subscribers

    def close(self) -> None:
        for port in (self._publisher, self._notifier):
            port.delete()
        self._services = None  # type: ignore[assignment]


class StreamSubscriber(Generic[T]):
    """The consuming end of a stream, with the listener its publishers wake."""

    def __init__(self, node: iox.Node, name: str, payload: Type[T], qos: dict, events: dict) -> None:
        self._services = _StreamServices(node, name, payload, qos, events)
        try:
            # Listener first: a publisher that appears in between wakes it.
            self._listener = self._services.event.listener_builder().create()
            self._subscriber = (
                self._services.pubsub.subscriber_builder().buffer_size(qos["subscriber_buffer_size"]).create()
            )
        except Exception as e:
            raise ConnectError(f"stream {name!r}: subscriber") from e
        self.name = name
        self.payload = payload

    def poll(self) -> list[T]:
        """Every queued sample (copied), oldest first, without waiting; drains the wake-ups."""
        try:
            self._listener.try_wait()
            out = []
            while True:
                sample = self._subscriber.receive()
                if sample is None:
                    return out
                out.append(copy_payload(self.payload, sample.payload_ptr))
                sample.delete()
        except Exception as e:
            raise ReceiveError(f"stream {self.name!r}: receiving") from e

    def receive(self, timeout_s: float) -> list[T]:
        """The queued samples; if there are none, waits up to `timeout_s` for some."""
        deadline = time.monotonic() + timeout_s
        while True:
            got = self.poll()
            if got:
                return got
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return []
            try:
                self._listener.timed_wait(iox.Duration.from_secs_f64(min(remaining, 0.05)))
            except Exception as e:
                raise ReceiveError(f"stream {self.name!r}: waiting for a wake-up") from e

    def publisher_count(self) -> int:
        return self._services.pubsub.dynamic_config.number_of_publishers

    def close(self) -> None:
        for port in (self._subscriber, self._listener):
            port.delete()
        self._services = None  # type: ignore[assignment]


class _U128(ctypes.Union):
    """Rust's `u128` as iceoryx2 describes it (name `u128`, 16 bytes, alignment 16): the RPC
    request user header holding the asking client's listener id."""

    _fields_ = [("_align", ctypes.c_longdouble), ("words", ctypes.c_uint64 * 2)]

    @staticmethod
    def type_name() -> str:
        return gen.RPC_REQUEST_HEADER["type_name"]

    def set(self, value: int) -> None:
        self.words[0] = value & 0xFFFF_FFFF_FFFF_FFFF
        self.words[1] = value >> 64


class RpcClient(Generic[T]):
    """The asking end of RPC `name`: the request carries this client's listener id in its
    user header, the server answers and wakes only that listener."""

    def __init__(self, node: iox.Node, name: str, request: Type, response: Type[T], qos: dict, events: dict) -> None:
        self.name = name
        self.request_type = request
        self.response_type = response
        service_name = _service_name(name)
        try:
            self._rpc = (
                node.service_builder(service_name)
                .request_response(request, response)
                .request_header(_U128)
                .max_clients(qos["max_clients"])
                .max_servers(qos["max_servers"])
                .max_nodes(qos["max_nodes"])
                .max_active_requests_per_client(qos["max_active_requests_per_client"])
                .max_response_buffer_size(qos["max_response_buffer_size"])
                .max_loaned_requests(qos["max_loaned_requests"])
                .max_borrowed_responses_per_pending_response(qos["max_borrowed_responses_per_pending_response"])
                .enable_safe_overflow_for_requests(qos["enable_safe_overflow_for_requests"])
                .enable_safe_overflow_for_responses(qos["enable_safe_overflow_for_responses"])
                .enable_fire_and_forget_requests(qos["enable_fire_and_forget_requests"])
                .open_or_create()
            )
        except Exception as e:
            raise ConnectError(f"RPC {name!r}: request-response service") from e
        try:
            self._event = _event_service(node, service_name, events)
            self._listener = (
                self._event.listener_builder().name(iox.PortName.new(gen.RPC_CLIENT_LISTENER_NAME)).create()
            )
            self._notifier = self._event.notifier_builder().create()
            self._client = self._rpc.client_builder().create()
        except Exception as e:
            raise ConnectError(f"RPC {name!r}: client ports") from e

    def server_count(self) -> int:
        return self._rpc.dynamic_config.number_of_servers

    def call(self, request, timeout_s: float) -> T:
        """Sends `request`, wakes the server and waits up to `timeout_s` for the answer."""
        if not isinstance(request, self.request_type):
            raise InvalidArgument(f"RPC {self.name!r} takes {self.request_type.__name__}")
        try:
            loaned = self._client.loan_uninit()
            header = ctypes.cast(loaned.user_header_ptr, ctypes.POINTER(_U128)).contents
            header.set(self._listener.id.value)
            ctypes.memmove(loaned.payload_ptr, ctypes.addressof(request), ctypes.sizeof(request))
            pending = loaned.assume_init().send()
        except Exception as e:
            raise QueryError(f"RPC {self.name!r}: sending the request") from e
        try:
            if pending.number_of_server_connections == 0:
                raise QueryError(f"RPC {self.name!r}: no server is running")
            try:
                # Python's notifier cannot pick listeners: it wakes every port of the RPC;
                # other clients ignore the spurious wake-up.
                self._notifier.notify()
            except Exception as e:
                raise QueryError(f"RPC {self.name!r}: waking the server") from e
            deadline = time.monotonic() + timeout_s
            while True:
                response = self._take(pending)
                if response is not None:
                    return response
                if not pending.is_connected:
                    response = self._take(pending)
                    if response is None:
                        raise QueryError(f"RPC {self.name!r}: the server disconnected without answering")
                    return response
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    raise QueryError(f"RPC {self.name!r}: no response within {timeout_s} s")
                try:
                    self._listener.timed_wait(iox.Duration.from_secs_f64(min(remaining, 0.05)))
                except Exception as e:
                    raise QueryError(f"RPC {self.name!r}: waiting for the response") from e
        finally:
            pending.delete()

    def _take(self, pending) -> Optional[T]:
        try:
            response = pending.receive()
        except Exception as e:
            raise QueryError(f"RPC {self.name!r}: receiving the response") from e
        if response is None:
            return None
        value = copy_payload(self.response_type, response.payload_ptr)
        response.delete()
        return value

    def close(self) -> None:
        for port in (self._client, self._listener, self._notifier):
            port.delete()
        self._rpc = None
        self._event = None


Closer = Callable[[], None]
