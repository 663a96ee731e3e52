//! A thin typed request-response pair (planning requests, model-info queries) whose server
//! and client can sleep in a `WaitSet`.
//!
//! iceoryx2 request-response has no wake-up of its own, so RPC `X` uses, beside the
//! request-response service `X`, the event service of the **same name** `X` (services are
//! keyed by name *and* pattern). The server's listener is named [`SERVER_LISTENER_NAME`],
//! each client's [`CLIENT_LISTENER_NAME`]. A client notifies only listeners with the server
//! name; the server answers and notifies only the listener of the client that asked (its id
//! travels in the request's user header) — the upstream `request_response_with_events`
//! pattern with one event service instead of two.
//!
//! Not for the real-time path: notifying walks the listener list.

use core::fmt::Debug;
use core::time::Duration;

use iceoryx2::active_request::ActiveRequest;
use iceoryx2::pending_response::PendingResponse;
use iceoryx2::port::client::{Client, RequestSendError};
use iceoryx2::port::listener::{Listener, ListenerCreateError, ListenerWaitError};
use iceoryx2::port::notifier::{Notifier, NotifierCreateError};
use iceoryx2::port::server::Server;
use iceoryx2::port::{LoanError, ReceiveError, SendError};
use iceoryx2::prelude::{
    CallbackProgression, FileDescriptor, FileDescriptorBased, PortFactory, PortName, ServiceName,
    SynchronousMultiplexing, ZeroCopySend,
};
use iceoryx2::service::builder::event::EventOpenOrCreateError;
use iceoryx2::service::builder::request_response::RequestResponseOpenOrCreateError;
use iceoryx2::service::port_factory::client::ClientCreateError;
use iceoryx2::service::port_factory::server::ServerCreateError;
use iceoryx2::service::port_factory::{event, request_response};

use crate::Ipc;
use crate::node::IpcNode;
use edm_os::now_ns;

/// Port name of an RPC server's listener.
pub const SERVER_LISTENER_NAME: &str = "edm-rpc-server";
/// Port name of an RPC client's listener.
pub const CLIENT_LISTENER_NAME: &str = "edm-rpc-client";

/// Limits of one RPC service; both ends must use the same values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RpcSettings {
    /// Clients at the same time.
    pub max_clients: usize,
    /// Servers at the same time.
    pub max_servers: usize,
    /// Nodes (≈ processes) at the same time.
    pub max_nodes: usize,
    /// Requests one client may have in flight.
    pub max_active_requests_per_client: usize,
    /// Responses buffered per request (progress reports + result).
    pub max_response_buffer: usize,
}

impl Default for RpcSettings {
    fn default() -> Self {
        Self {
            max_clients: 16,
            max_servers: 2,
            max_nodes: 32,
            max_active_requests_per_client: 4,
            max_response_buffer: 4,
        }
    }
}

/// Why an RPC end could not be created.
#[derive(Debug, thiserror::Error)]
pub enum RpcCreateError {
    /// Not a valid iceoryx2 service name.
    #[error("invalid RPC name {name:?}")]
    InvalidName {
        /// The rejected name.
        name: String,
    },
    /// The request-response service could not be opened or created.
    #[error("RPC {name:?}: request-response service")]
    Service {
        /// The RPC name.
        name: String,
        /// iceoryx2's reason.
        source: RequestResponseOpenOrCreateError,
    },
    /// The event service could not be opened or created.
    #[error("RPC {name:?}: event service")]
    Event {
        /// The RPC name.
        name: String,
        /// iceoryx2's reason.
        source: EventOpenOrCreateError,
    },
    /// The server port could not be created.
    #[error("RPC {name:?}: server")]
    Server {
        /// The RPC name.
        name: String,
        /// iceoryx2's reason.
        source: ServerCreateError,
    },
    /// The client port could not be created.
    #[error("RPC {name:?}: client")]
    Client {
        /// The RPC name.
        name: String,
        /// iceoryx2's reason.
        source: ClientCreateError,
    },
    /// The listener could not be created.
    #[error("RPC {name:?}: listener")]
    Listener {
        /// The RPC name.
        name: String,
        /// iceoryx2's reason.
        source: ListenerCreateError,
    },
    /// The notifier could not be created.
    #[error("RPC {name:?}: notifier")]
    Notifier {
        /// The RPC name.
        name: String,
        /// iceoryx2's reason.
        source: NotifierCreateError,
    },
}

/// Why serving requests failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum RpcServeError {
    /// Draining the wake-ups failed.
    #[error("draining wake-ups failed")]
    Wake(#[source] ListenerWaitError),
    /// Taking a request failed.
    #[error("receiving a request failed")]
    Receive(#[source] ReceiveError),
    /// Sending the response failed.
    #[error("sending a response failed")]
    Respond(#[source] SendError),
}

/// Why a call failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum RpcCallError {
    /// Loaning the request failed.
    #[error("loaning a request failed")]
    Loan(#[source] LoanError),
    /// Sending the request failed.
    #[error("sending the request failed")]
    Send(#[source] RequestSendError),
    /// No server was connected when the request was sent.
    #[error("no RPC server is running")]
    NoServer,
    /// Taking the response failed.
    #[error("receiving the response failed")]
    Receive(#[source] ReceiveError),
    /// Waiting for the response failed.
    #[error("waiting for the response failed")]
    Wait(#[source] ListenerWaitError),
    /// The server went away without answering.
    #[error("the RPC server disconnected without answering")]
    Disconnected,
    /// No response within the timeout.
    #[error("no RPC response within {0:?}")]
    Timeout(Duration),
}

/// How often a waiting [`RpcClient::call`] checks that its server is still there.
pub const DISCONNECT_CHECK: Duration = Duration::from_millis(20);

#[derive(Debug)]
struct RpcServices<Req: Debug + ZeroCopySend + 'static, Resp: Debug + ZeroCopySend + 'static> {
    rpc: request_response::PortFactory<Ipc, Req, u128, Resp, ()>,
    event: event::PortFactory<Ipc>,
}

impl<Req: Debug + ZeroCopySend + 'static, Resp: Debug + ZeroCopySend + 'static>
    RpcServices<Req, Resp>
{
    fn open_or_create(
        node: &IpcNode,
        name: &str,
        settings: &RpcSettings,
    ) -> Result<Self, RpcCreateError> {
        let service_name = ServiceName::new(name).map_err(|_| RpcCreateError::InvalidName {
            name: name.to_owned(),
        })?;
        let rpc = node
            .node()
            .service_builder(&service_name)
            .request_response::<Req, Resp>()
            .request_user_header::<u128>()
            .max_clients(settings.max_clients)
            .max_servers(settings.max_servers)
            .max_nodes(settings.max_nodes)
            .max_active_requests_per_client(settings.max_active_requests_per_client)
            .max_response_buffer_size(settings.max_response_buffer)
            .open_or_create()
            .map_err(|source| RpcCreateError::Service {
                name: name.to_owned(),
                source,
            })?;
        let ports = settings.max_clients + settings.max_servers;
        let event = node
            .node()
            .service_builder(&service_name)
            .event()
            .max_listeners(ports)
            .max_notifiers(ports)
            .max_nodes(settings.max_nodes)
            // Only targeted wake-ups: no "notifier created/dropped/dead" broadcasts that
            // would wake every client.
            .disable_notifier_created_event()
            .disable_notifier_dropped_event()
            .disable_notifier_dead_event()
            .open_or_create()
            .map_err(|source| RpcCreateError::Event {
                name: name.to_owned(),
                source,
            })?;
        Ok(Self { rpc, event })
    }

    fn ports(
        &self,
        name: &str,
        listener_name: &str,
    ) -> Result<(Listener<Ipc>, Notifier<Ipc>), RpcCreateError> {
        let port_name = port_name(listener_name);
        let listener = self
            .event
            .listener_builder()
            .name(&port_name)
            .create()
            .map_err(|source| RpcCreateError::Listener {
                name: name.to_owned(),
                source,
            })?;
        let notifier =
            self.event
                .notifier_builder()
                .create()
                .map_err(|source| RpcCreateError::Notifier {
                    name: name.to_owned(),
                    source,
                })?;
        Ok((listener, notifier))
    }
}

fn port_name(name: &str) -> PortName {
    // Both names are short ASCII constants; an empty name only loses the filtering.
    PortName::new(name).unwrap_or_else(|_| PortName::new_empty())
}

/// A request taken from an [`RpcServer`] and not answered yet.
#[derive(Debug)]
pub struct HeldRequest<Req: Debug + ZeroCopySend + 'static, Resp: Debug + ZeroCopySend + 'static> {
    request: ActiveRequest<Ipc, Req, u128, Resp, ()>,
}

impl<Req: Debug + ZeroCopySend + 'static, Resp: Debug + ZeroCopySend + 'static>
    HeldRequest<Req, Resp>
{
    /// The request's payload.
    pub fn payload(&self) -> &Req {
        self.request.payload()
    }
}

/// The answering end of RPC service `name`.
#[derive(Debug)]
pub struct RpcServer<Req: Debug + ZeroCopySend + 'static, Resp: Debug + ZeroCopySend + 'static> {
    server: Server<Ipc, Req, u128, Resp, ()>,
    listener: Listener<Ipc>,
    notifier: Notifier<Ipc>,
    services: RpcServices<Req, Resp>,
}

impl<Req: Debug + ZeroCopySend + 'static, Resp: Debug + ZeroCopySend + 'static>
    RpcServer<Req, Resp>
{
    /// Opens or creates RPC service `name` and a server on it.
    pub fn create(
        node: &IpcNode,
        name: &str,
        settings: &RpcSettings,
    ) -> Result<Self, RpcCreateError> {
        let services = RpcServices::open_or_create(node, name, settings)?;
        let (listener, notifier) = services.ports(name, SERVER_LISTENER_NAME)?;
        let server =
            services
                .rpc
                .server_builder()
                .create()
                .map_err(|source| RpcCreateError::Server {
                    name: name.to_owned(),
                    source,
                })?;
        Ok(Self {
            server,
            listener,
            notifier,
            services,
        })
    }

    /// The listener clients wake; attach the server itself to a WaitSet instead.
    pub fn listener(&self) -> &Listener<Ipc> {
        &self.listener
    }

    /// Answers every pending request with `handle(request)` and wakes each asking client;
    /// returns how many requests were answered. Call it when the WaitSet reports the
    /// server (it also drains the wake-ups).
    pub fn serve<F: FnMut(&Req) -> Resp>(&self, mut handle: F) -> Result<usize, RpcServeError> {
        let mut answered = 0;
        while let Some(request) = self.take()? {
            let response = handle(request.payload());
            self.answer(request, response)?;
            answered += 1;
        }
        Ok(answered)
    }

    /// The next pending request, to be answered later with [`RpcServer::answer`] (a server
    /// that plans on a worker thread answers when the work is done); `None` when none is
    /// pending. Drains the wake-ups too. A request never answered is released unanswered
    /// when dropped (its client sees the call fail).
    pub fn take(&self) -> Result<Option<HeldRequest<Req, Resp>>, RpcServeError> {
        self.listener
            .try_wait(|_| {})
            .map_err(RpcServeError::Wake)?;
        Ok(self
            .server
            .receive()
            .map_err(RpcServeError::Receive)?
            .map(|request| HeldRequest { request }))
    }

    /// Answers a request taken with [`RpcServer::take`] and wakes the client that asked.
    pub fn answer(
        &self,
        held: HeldRequest<Req, Resp>,
        response: Resp,
    ) -> Result<(), RpcServeError> {
        let request = held.request;
        request
            .send_copy(response)
            .map_err(RpcServeError::Respond)?;
        let client_listener = *request.user_header();
        self.notifier.for_each_listener(|monofier, details| {
            if details.listener_id.value() == client_listener {
                // A client that just left cannot be woken; nothing to do about it.
                let _ = monofier.notify();
                CallbackProgression::Stop
            } else {
                CallbackProgression::Continue
            }
        });
        Ok(())
    }

    /// Clients currently connected.
    pub fn client_count(&self) -> usize {
        self.services.rpc.dynamic_config().number_of_clients()
    }
}

impl<Req: Debug + ZeroCopySend + 'static, Resp: Debug + ZeroCopySend + 'static> FileDescriptorBased
    for RpcServer<Req, Resp>
{
    fn file_descriptor(&self) -> &FileDescriptor {
        self.listener.file_descriptor()
    }
}

impl<Req: Debug + ZeroCopySend + 'static, Resp: Debug + ZeroCopySend + 'static>
    SynchronousMultiplexing for RpcServer<Req, Resp>
{
}

/// The asking end of RPC service `name`.
#[derive(Debug)]
pub struct RpcClient<Req: Debug + ZeroCopySend + 'static, Resp: Debug + ZeroCopySend + 'static> {
    client: Client<Ipc, Req, u128, Resp, ()>,
    listener: Listener<Ipc>,
    notifier: Notifier<Ipc>,
    server_port: PortName,
    services: RpcServices<Req, Resp>,
}

/// A request in flight; dropping it tells the server the answer is no longer wanted.
#[derive(Debug)]
pub struct PendingCall<Req: Debug + ZeroCopySend + 'static, Resp: Debug + ZeroCopySend + 'static> {
    pending: PendingResponse<Ipc, Req, u128, Resp, ()>,
}

impl<Req: Debug + ZeroCopySend + 'static, Resp: Debug + ZeroCopySend + 'static>
    PendingCall<Req, Resp>
{
    /// Takes the next response without blocking, passing it to `read` in shared memory.
    pub fn try_receive_with<R, F: FnOnce(&Resp) -> R>(
        &self,
        read: F,
    ) -> Result<Option<R>, RpcCallError> {
        Ok(self
            .pending
            .receive()
            .map_err(RpcCallError::Receive)?
            .map(|response| read(response.payload())))
    }

    /// Takes the next response without blocking (copied out).
    pub fn try_receive(&self) -> Result<Option<Resp>, RpcCallError>
    where
        Resp: Copy,
    {
        self.try_receive_with(|response| *response)
    }

    /// False once no server is left that could still answer.
    pub fn is_connected(&self) -> bool {
        self.pending.is_connected()
    }
}

impl<Req: Debug + ZeroCopySend + 'static, Resp: Debug + ZeroCopySend + 'static>
    RpcClient<Req, Resp>
{
    /// Opens or creates RPC service `name` and a client on it.
    pub fn create(
        node: &IpcNode,
        name: &str,
        settings: &RpcSettings,
    ) -> Result<Self, RpcCreateError> {
        let services = RpcServices::open_or_create(node, name, settings)?;
        let (listener, notifier) = services.ports(name, CLIENT_LISTENER_NAME)?;
        let client =
            services
                .rpc
                .client_builder()
                .create()
                .map_err(|source| RpcCreateError::Client {
                    name: name.to_owned(),
                    source,
                })?;
        Ok(Self {
            client,
            listener,
            notifier,
            server_port: port_name(SERVER_LISTENER_NAME),
            services,
        })
    }

    /// The listener the server wakes when it answered; attach the client to a WaitSet.
    pub fn listener(&self) -> &Listener<Ipc> {
        &self.listener
    }

    /// Sends `request` and wakes the servers; collect the answer from the [`PendingCall`].
    pub fn send(&self, request: Req) -> Result<PendingCall<Req, Resp>, RpcCallError> {
        let mut loaned = self.client.loan_uninit().map_err(RpcCallError::Loan)?;
        *loaned.user_header_mut() = self.listener.id().value();
        let pending = loaned
            .write_payload(request)
            .send()
            .map_err(RpcCallError::Send)?;
        if pending.number_of_server_connections() == 0 {
            return Err(RpcCallError::NoServer);
        }
        self.notifier.for_each_listener(|monofier, details| {
            if details.listener_name == self.server_port {
                // A server that just left cannot be woken; `is_connected` reports it.
                let _ = monofier.notify();
            }
            CallbackProgression::Continue
        });
        Ok(PendingCall { pending })
    }

    /// Sends `request` and blocks until the first response arrives or `timeout` passes.
    pub fn call(&self, request: Req, timeout: Duration) -> Result<Resp, RpcCallError>
    where
        Resp: Copy,
    {
        let pending = self.send(request)?;
        let timeout_ns = u64::try_from(timeout.as_nanos()).unwrap_or(u64::MAX);
        let deadline = now_ns().saturating_add(timeout_ns);
        loop {
            if let Some(response) = pending.try_receive()? {
                return Ok(response);
            }
            if !pending.is_connected() {
                // The server sends before it releases the request: a response that raced
                // with the disconnect is already queued.
                return pending.try_receive()?.ok_or(RpcCallError::Disconnected);
            }
            let now = now_ns();
            if now >= deadline {
                return Err(RpcCallError::Timeout(timeout));
            }
            // A server that goes away does not wake the client: look again at least every
            // DISCONNECT_CHECK so that a dead server is noticed long before the timeout.
            let wait = Duration::from_nanos(deadline - now).min(DISCONNECT_CHECK);
            self.listener
                .timed_wait(|_| {}, wait)
                .map_err(RpcCallError::Wait)?;
        }
    }

    /// Servers currently connected.
    pub fn server_count(&self) -> usize {
        self.services.rpc.dynamic_config().number_of_servers()
    }
}

impl<Req: Debug + ZeroCopySend + 'static, Resp: Debug + ZeroCopySend + 'static> FileDescriptorBased
    for RpcClient<Req, Resp>
{
    fn file_descriptor(&self) -> &FileDescriptor {
        self.listener.file_descriptor()
    }
}

impl<Req: Debug + ZeroCopySend + 'static, Resp: Debug + ZeroCopySend + 'static>
    SynchronousMultiplexing for RpcClient<Req, Resp>
{
}
