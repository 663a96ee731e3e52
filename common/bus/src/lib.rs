//! The pipeline's typed ports.
//!
//! Every stream's payload type implements [`Message`]: it knows its [`Topic`] and the
//! stream's quality of service, so every process opens a stream with the same settings
//! (iceoryx2 refuses mismatched ends) and nobody can publish a type on the wrong topic.
//! [`Bus`] opens ports under one namespace prefix.

use core::fmt::Debug;
use core::time::Duration;

use edm_ipc::{
    IpcNode, PolledSubscriber, RpcClient, RpcCreateError, RpcServer, RpcSettings,
    StreamCreateError, StreamPublisher, StreamSettings, StreamSubscriber, ZeroCopySend,
};
use edm_msgs::{
    DisturbanceReport, Event, Health, JointCommand, ModelInfoRequest, ModelInfoResponse,
    PlanRequest, PlanResponse, SaturationWarning, SimState, Topic, Topics, TopicsError,
    WheelCommand, WheelTelemetry,
};

/// A payload that travels on one stream of the topic table.
pub trait Message: Debug + Copy + ZeroCopySend + 'static {
    const TOPIC: Topic;
    /// Quality of service; every end of the stream uses exactly this.
    fn stream_settings() -> StreamSettings;
}

const LATEST: StreamSettings = StreamSettings::latest_value();
/// The queue a recorder asks for on a small payload's stream ([`Bus::deep_subscriber`]):
/// 256 ms at 1 kHz, 25.6 ms at 10 kHz without being scheduled before a sample is missed.
pub const DEEP_BUFFER: usize = 256;
/// The same for the ≈ 9 KiB reports (each publisher preallocates
/// `max_subscribers · (max_buffer + 2)` samples: ≈ 9.6 MB at 64): 64 ms at 1 kHz.
pub const DEEP_REPORT_BUFFER: usize = 64;

macro_rules! message {
    ($t:ty, $topic:expr, $settings:expr, $why:literal) => {
        #[doc = $why]
        impl Message for $t {
            const TOPIC: Topic = $topic;
            fn stream_settings() -> StreamSettings {
                $settings
            }
        }
    };
}

message!(
    JointCommand,
    Topic::JointCommand,
    LATEST.with_buffer(32).with_max_buffer(DEEP_BUFFER),
    "Commands: 32 queued, so a 10 kHz consumer validates every one (sequence checks) even \
     when several arrive between two of its cycles; a recorder queues 256."
);
message!(
    DisturbanceReport,
    Topic::DisturbanceReport,
    LATEST.with_buffer(4).with_max_buffer(DEEP_REPORT_BUFFER),
    "Reports (≈9 KiB each): latest value wins, 4 queued for monitors that read in bursts; a \
     recorder queues 64."
);
message!(
    WheelCommand,
    Topic::WheelCommand,
    LATEST.with_buffer(4).with_max_buffer(DEEP_BUFFER),
    "Wheel commands: latest value wins; a recorder queues 256."
);
message!(
    SaturationWarning,
    Topic::SaturationWarning,
    StreamSettings {
        history: 8,
        ..LATEST.with_buffer(64).with_max_buffer(DEEP_BUFFER)
    },
    "Warnings: none may be lost between a monitor's reads; a late monitor sees the last 8; a \
     recorder queues 256."
);
message!(
    Event,
    Topic::Event,
    StreamSettings {
        history: 16,
        ..LATEST.with_buffer(64).with_max_buffer(DEEP_BUFFER)
    },
    "Events: none may be lost between a monitor's reads; a late monitor sees the last 16; a \
     recorder queues 256."
);
message!(Health, Topic::Health, LATEST, "Health: latest value wins.");
message!(
    SimState,
    Topic::SimState,
    LATEST.with_buffer(4).with_max_buffer(DEEP_BUFFER),
    "Simulator state: latest value wins; a recorder queues 256."
);
message!(
    WheelTelemetry,
    Topic::WheelTelemetry,
    LATEST.with_buffer(4).with_max_buffer(DEEP_BUFFER),
    "Wheel telemetry: latest value wins; a recorder queues 256."
);

/// Errors opening a port.
#[derive(Debug, thiserror::Error)]
pub enum BusError {
    #[error(transparent)]
    Prefix(#[from] TopicsError),
    #[error("opening {topic}")]
    Stream {
        topic: String,
        #[source]
        source: StreamCreateError,
    },
    #[error("opening {topic}")]
    Rpc {
        topic: String,
        #[source]
        source: RpcCreateError,
    },
}

/// How often [`Bus::open`] tries when a service hangs in creation.
pub const OPEN_ATTEMPTS: u32 = 4;

/// Whether opening failed because a service hangs in creation (iceoryx2's open errors of
/// every messaging pattern carry a `HangsInCreation` variant; its Debug names it).
fn hangs_in_creation(e: &BusError) -> bool {
    format!("{e:?}").contains("HangsInCreation")
}

/// Ports of one pipeline (one namespace prefix) on one node.
#[derive(Debug)]
pub struct Bus<'n> {
    node: &'n IpcNode,
    topics: Topics,
}

impl<'n> Bus<'n> {
    /// Ports under `prefix` (validated: see [`Topics::new`]).
    pub fn new(node: &'n IpcNode, prefix: &str) -> Result<Bus<'n>, BusError> {
        Ok(Bus {
            node,
            topics: Topics::new(prefix)?,
        })
    }

    pub fn topics(&self) -> &Topics {
        &self.topics
    }

    pub fn node(&self) -> &IpcNode {
        self.node
    }

    /// Opens ports with `open`, surviving a service left half-made.
    ///
    /// A process SIGKILLed while it created a service leaves that service half-made, and
    /// iceoryx2 0.10 then answers every open of it with `HangsInCreation` (after waiting its
    /// creation timeout) for ever. Then the hung static configs of the domain are removed
    /// ([`edm_ipc::dead_domain::remove_hung_services`]: still mode 0600 and older than the
    /// creation timeout) and `open` is called again, up to [`OPEN_ATTEMPTS`] times; ports it
    /// opened before the failure were dropped with it.
    pub fn open<P>(
        &self,
        mut open: impl FnMut(&Bus<'n>) -> Result<P, BusError>,
    ) -> Result<P, BusError> {
        let settings = self.node.settings();
        let hung_age = settings.config().global.creation_timeout;
        let mut attempt = 1;
        loop {
            match open(self) {
                Err(e) if attempt < OPEN_ATTEMPTS && hangs_in_creation(&e) => {
                    let removed = edm_ipc::dead_domain::remove_hung_services(settings, hung_age);
                    tracing::warn!(
                        "a service hangs in creation (its creator was killed): removed {removed:?}, \
                         opening the ports again"
                    );
                    attempt += 1;
                }
                other => return other,
            }
        }
    }

    /// A publisher of `T` on its topic.
    pub fn publisher<T: Message>(&self) -> Result<StreamPublisher<T>, BusError> {
        let name = self.topics.name(T::TOPIC);
        StreamPublisher::create(self.node, &name, &T::stream_settings()).map_err(|source| {
            BusError::Stream {
                topic: name,
                source,
            }
        })
    }

    /// A subscriber of `T` on its topic.
    pub fn subscriber<T: Message>(&self) -> Result<StreamSubscriber<T>, BusError> {
        let name = self.topics.name(T::TOPIC);
        StreamSubscriber::create(self.node, &name, &T::stream_settings()).map_err(|source| {
            BusError::Stream {
                topic: name,
                source,
            }
        })
    }

    /// A subscriber of `T` that queues the deepest queue its stream allows
    /// ([`StreamSettings::max_buffer`]) and has no listener: for a recorder, which reads on
    /// its own timer, must not miss samples while it is not scheduled for a few periods, and
    /// must not cost the producer a wake-up per publish.
    pub fn deep_subscriber<T: Message>(&self) -> Result<PolledSubscriber<T>, BusError> {
        let name = self.topics.name(T::TOPIC);
        let settings = T::stream_settings();
        PolledSubscriber::create_with_buffer(self.node, &name, &settings, settings.max_buffer)
            .map_err(|source| BusError::Stream {
                topic: name,
                source,
            })
    }

    /// The model-information server (one per disturbance service).
    pub fn model_info_server(
        &self,
    ) -> Result<RpcServer<ModelInfoRequest, ModelInfoResponse>, BusError> {
        self.rpc_server(Topic::ModelInfo)
    }

    /// A model-information client.
    pub fn model_info_client(
        &self,
    ) -> Result<RpcClient<ModelInfoRequest, ModelInfoResponse>, BusError> {
        self.rpc_client(Topic::ModelInfo)
    }

    /// The planning server (the planner process).
    pub fn plan_server(&self) -> Result<RpcServer<PlanRequest, PlanResponse>, BusError> {
        self.rpc_server(Topic::Plan)
    }

    /// A planning client.
    pub fn plan_client(&self) -> Result<RpcClient<PlanRequest, PlanResponse>, BusError> {
        self.rpc_client(Topic::Plan)
    }

    /// A request-response server on `topic` (for the planner's own request types).
    pub fn rpc_server<Req, Resp>(&self, topic: Topic) -> Result<RpcServer<Req, Resp>, BusError>
    where
        Req: Debug + ZeroCopySend + 'static,
        Resp: Debug + ZeroCopySend + 'static,
    {
        let name = self.topics.name(topic);
        RpcServer::create(self.node, &name, &RpcSettings::default()).map_err(|source| {
            BusError::Rpc {
                topic: name,
                source,
            }
        })
    }

    /// A request-response client on `topic`.
    pub fn rpc_client<Req, Resp>(&self, topic: Topic) -> Result<RpcClient<Req, Resp>, BusError>
    where
        Req: Debug + ZeroCopySend + 'static,
        Resp: Debug + ZeroCopySend + 'static,
    {
        let name = self.topics.name(topic);
        RpcClient::create(self.node, &name, &RpcSettings::default()).map_err(|source| {
            BusError::Rpc {
                topic: name,
                source,
            }
        })
    }
}

/// How long a query client waits for a server by default.
pub const DEFAULT_QUERY_TIMEOUT: Duration = Duration::from_secs(2);

/// Why the service's model could not be asked for.
#[derive(Debug, thiserror::Error)]
pub enum QueryError {
    #[error(transparent)]
    Open(#[from] BusError),
    /// No server appeared on the topic within the timeout.
    #[error("no disturbance service answers {topic} (waited {timeout:?})")]
    NoServer { topic: String, timeout: Duration },
    #[error("asking {topic}")]
    Call {
        topic: String,
        #[source]
        source: edm_ipc::RpcCallError,
    },
}

/// Asks the pipeline's disturbance service for its model, wheels and limits
/// ([`ModelInfoResponse`]), waiting up to `timeout` for the service to appear (it may be
/// starting at the same time) and for its answer. A service that goes away while it is asked
/// (it died or is being restarted) is asked again, within the same `timeout`.
pub fn query_model_info(bus: &Bus<'_>, timeout: Duration) -> Result<ModelInfoResponse, QueryError> {
    let topic = bus.topics().name(Topic::ModelInfo);
    let start = std::time::Instant::now();
    let client = bus.open(Bus::model_info_client)?;
    loop {
        while client.server_count() == 0 {
            if start.elapsed() >= timeout {
                return Err(QueryError::NoServer { topic, timeout });
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        let left = timeout
            .saturating_sub(start.elapsed())
            .max(Duration::from_millis(100));
        match client.call(ModelInfoRequest { reserved: 0 }, left) {
            Ok(info) => return Ok(info),
            // The server went between the count and the answer: wait for the next one.
            Err(edm_ipc::RpcCallError::Disconnected | edm_ipc::RpcCallError::NoServer)
                if start.elapsed() < timeout =>
            {
                std::thread::sleep(Duration::from_millis(10));
            }
            Err(source) => return Err(QueryError::Call { topic, source }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use edm_ipc::testing::TestDomain;

    #[test]
    fn a_message_published_on_the_bus_arrives_on_its_topic() {
        let domain = TestDomain::new().unwrap();
        let node = IpcNode::create("bus-test", domain.settings()).unwrap();
        let bus = Bus::new(&node, "t1").unwrap();
        let sub = bus.subscriber::<JointCommand>().unwrap();
        let publisher = bus.publisher::<JointCommand>().unwrap();
        let cmd = JointCommand::new(7, 11, &[0.5, -0.5], &[0.0; 2], &[0.0; 2]).unwrap();
        publisher.publish(cmd).unwrap();
        assert_eq!(sub.poll_latest().unwrap(), Some(cmd));
        // Another prefix is another pipeline.
        let other = Bus::new(&node, "t2")
            .unwrap()
            .subscriber::<JointCommand>()
            .unwrap();
        assert_eq!(other.poll_latest().unwrap(), None);
        assert!(Bus::new(&node, "bad prefix").is_err());
    }

    #[test]
    fn the_model_query_waits_for_a_server_and_says_when_there_is_none() {
        let domain = TestDomain::new().unwrap();
        let node = IpcNode::create("bus-test", domain.settings()).unwrap();
        let bus = Bus::new(&node, "q1").unwrap();
        let e = query_model_info(&bus, Duration::from_millis(50)).unwrap_err();
        assert!(matches!(e, QueryError::NoServer { .. }), "{e:?}");
        assert_eq!(
            e.to_string(),
            "no disturbance service answers edm/q1/model_info (waited 50ms)"
        );
        let server = bus.model_info_server().unwrap();
        let mut answer = ModelInfoResponse::ZERO;
        answer.dof = 3;
        std::thread::scope(|s| {
            let asker = s.spawn(|| {
                let node = IpcNode::create("bus-asker", domain.settings()).unwrap();
                let bus = Bus::new(&node, "q1").unwrap();
                query_model_info(&bus, Duration::from_secs(5)).map(|r| r.dof)
            });
            while !asker.is_finished() {
                server.serve(|_| answer).unwrap();
                std::thread::sleep(Duration::from_millis(1));
            }
            assert_eq!(asker.join().unwrap().unwrap(), 3);
        });
    }

    #[test]
    fn a_service_that_goes_away_while_asked_is_asked_again() {
        // The first server takes the question and goes without answering (a service killed
        // or restarted mid-answer); the asker waits for the next server and gets its answer.
        let domain = TestDomain::new().unwrap();
        let node = IpcNode::create("bus-test", domain.settings()).unwrap();
        let bus = Bus::new(&node, "q2").unwrap();
        let mut answer = ModelInfoResponse::ZERO;
        answer.dof = 5;
        std::thread::scope(|s| {
            let first = bus.model_info_server().unwrap();
            let asker = s.spawn(|| {
                let node = IpcNode::create("bus-asker", domain.settings()).unwrap();
                let bus = Bus::new(&node, "q2").unwrap();
                query_model_info(&bus, Duration::from_secs(20)).map(|r| r.dof)
            });
            let held = loop {
                if let Some(held) = first.take().unwrap() {
                    break held;
                }
                assert!(
                    !asker.is_finished(),
                    "the asker gave up: {:?}",
                    asker.join()
                );
                std::thread::sleep(Duration::from_millis(1));
            };
            drop(held);
            drop(first);
            let second = bus.model_info_server().unwrap();
            while !asker.is_finished() {
                second.serve(|_| answer).unwrap();
                std::thread::sleep(Duration::from_millis(1));
            }
            assert_eq!(asker.join().unwrap().unwrap(), 5);
        });
    }
}
