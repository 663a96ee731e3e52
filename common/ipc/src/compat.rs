//! Opening a stream's two services, and what one end needs of services that another
//! process created first.
//!
//! Both ends of a stream `open_or_create` its services with the topic table's numbers
//! ([`StreamSettings`]). A client in another language may create a stream first with other
//! numbers (for instance iceoryx2's defaults: a smaller buffer, fewer publishers). iceoryx2
//! then refuses an opener that asks for more than the service has. Instead of refusing, an
//! end opens what exists when it serves the end's needs, and otherwise names the one setting
//! that does not ([`Incompatibility`]).
//!
//! The needs are the least an end can work with, not the numbers it would create:
//! - publish-subscribe: safe overflow as [`SAFE_OVERFLOW`] (both ends: latest value wins, a
//!   publisher never blocks on a full queue); a publisher needs one publisher slot; a
//!   subscriber one subscriber slot and [`SUBSCRIBER_MAX_BORROWED_SAMPLES`] borrowed samples
//!   (`take_latest` holds the newest and the one before it), and it takes the service's
//!   buffer when that is smaller than its own;
//! - event: a publisher needs one notifier and event id [`event_ids::SAMPLE`]; a subscriber
//!   one listener; the lifecycle event ids (publisher created / dropped / dead) must be ours
//!   or absent (absent: a dead publisher is found by the dead-node scan only); a stream with
//!   a deadline needs exactly that deadline.
//!
//! [`StreamSettings`]: crate::StreamSettings
//! [`SAFE_OVERFLOW`]: crate::stream::SAFE_OVERFLOW
//! [`SUBSCRIBER_MAX_BORROWED_SAMPLES`]: crate::stream::SUBSCRIBER_MAX_BORROWED_SAMPLES
//! [`event_ids::SAMPLE`]: crate::stream::event_ids::SAMPLE

use core::fmt;
use core::fmt::Debug;

use iceoryx2::prelude::{PortFactory, ServiceName, ZeroCopySend};
use iceoryx2::service::builder::event::EventOpenOrCreateError;
use iceoryx2::service::builder::publish_subscribe::PublishSubscribeOpenOrCreateError;
use iceoryx2::service::port_factory::{event, publish_subscribe};

use iceoryx2::prelude::EventId;
use iceoryx2::service::builder::event::EventOpenError;
use iceoryx2::service::builder::publish_subscribe::PublishSubscribeOpenError;
use iceoryx2::service::static_config::event::StaticConfig as EventConfig;
use iceoryx2::service::static_config::publish_subscribe::StaticConfig as PubSubConfig;

use crate::Ipc;
use crate::node::IpcNode;
use crate::stream::{
    SAFE_OVERFLOW, SUBSCRIBER_MAX_BORROWED_SAMPLES, StreamCreateError, StreamSettings, event_ids,
};

/// Which end of a stream is being opened.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StreamEnd {
    Publisher,
    Subscriber,
}

/// The one setting of an existing service that does not serve the end opening it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Incompatibility {
    /// `"publish-subscribe"` or `"event"`.
    pub service: &'static str,
    /// The iceoryx2 setting, as its builder method is named (e.g. `enable_safe_overflow`).
    pub setting: &'static str,
    /// Its value in the existing service.
    pub existing: String,
    /// What this end needs, and why.
    pub needed: String,
}

impl fmt::Display for Incompatibility {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "the existing {} service has {} = {}, this end needs {}",
            self.service, self.setting, self.existing, self.needed
        )
    }
}

/// The two services of a stream: publish-subscribe and the wake-up event of the same name.
pub(crate) struct Services<T: Debug + ZeroCopySend + 'static> {
    pub(crate) name: ServiceName,
    pub(crate) pubsub: publish_subscribe::PortFactory<Ipc, T, ()>,
    pub(crate) event: event::PortFactory<Ipc>,
}

impl<T: Debug + ZeroCopySend + 'static> Debug for Services<T> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Services")
            .field("name", &self.name.as_str())
            .finish_non_exhaustive()
    }
}

impl<T: Debug + ZeroCopySend + 'static> Services<T> {
    pub(crate) fn open_or_create(
        node: &IpcNode,
        name: &str,
        settings: &StreamSettings,
        end: StreamEnd,
    ) -> Result<Self, StreamCreateError> {
        let service_name = ServiceName::new(name).map_err(|_| StreamCreateError::InvalidName {
            name: name.to_owned(),
        })?;
        let pubsub_error = |source| StreamCreateError::PubSub {
            name: name.to_owned(),
            source,
        };
        let incompatible = |what| StreamCreateError::Incompatible {
            name: name.to_owned(),
            what: Box::new(what),
        };
        let pubsub = match node
            .node()
            .service_builder(&service_name)
            .publish_subscribe::<T>()
            .enable_safe_overflow(SAFE_OVERFLOW)
            .subscriber_max_buffer_size(settings.max_buffer.max(settings.buffer))
            .history_size(settings.history)
            .subscriber_max_borrowed_samples(SUBSCRIBER_MAX_BORROWED_SAMPLES)
            .max_publishers(settings.max_publishers)
            .max_subscribers(settings.max_subscribers)
            .max_nodes(settings.max_nodes)
            .open_or_create()
        {
            Ok(pubsub) => pubsub,
            Err(PublishSubscribeOpenOrCreateError::PublishSubscribeOpenError(e))
                if pubsub_settings_differ(&e) =>
            {
                // Created by someone else with other numbers: open it as it is (only the
                // payload type is checked), then check what this end needs.
                let pubsub = node
                    .node()
                    .service_builder(&service_name)
                    .publish_subscribe::<T>()
                    .open()
                    .map_err(|e| pubsub_error(e.into()))?;
                check_pubsub(pubsub.static_config(), end).map_err(incompatible)?;
                pubsub
            }
            Err(source) => return Err(pubsub_error(source)),
        };
        let event_error = |source| StreamCreateError::Event {
            name: name.to_owned(),
            source,
        };
        let mut event = node
            .node()
            .service_builder(&service_name)
            .event()
            .max_notifiers(settings.max_publishers)
            .max_listeners(settings.max_subscribers)
            .max_nodes(settings.max_nodes)
            .notifier_created_event(event_ids::PUBLISHER_CREATED)
            .notifier_dropped_event(event_ids::PUBLISHER_DROPPED)
            .notifier_dead_event(event_ids::PUBLISHER_DEAD);
        if let Some(deadline) = settings.deadline {
            event = event.deadline(deadline);
        }
        let event = match event.open_or_create() {
            Ok(event) => event,
            Err(EventOpenOrCreateError::EventOpenError(e)) if event_settings_differ(&e) => {
                let event = node
                    .node()
                    .service_builder(&service_name)
                    .event()
                    .open()
                    .map_err(|e| event_error(e.into()))?;
                check_event(event.static_config(), settings, end).map_err(incompatible)?;
                event
            }
            Err(source) => return Err(event_error(source)),
        };
        Ok(Self {
            name: service_name,
            pubsub,
            event,
        })
    }

    /// What the stream's services really have (another process may have created them).
    pub(crate) fn settings(&self) -> StreamSettings {
        settings_of(self.pubsub.static_config(), self.event.static_config())
    }
}

/// True for the open errors that only say "the existing service was created with other
/// numbers": then the end opens the service as it is and checks its needs.
pub(crate) fn pubsub_settings_differ(e: &PublishSubscribeOpenError) -> bool {
    use PublishSubscribeOpenError as E;
    matches!(
        e,
        E::DoesNotSupportRequestedMinBufferSize
            | E::DoesNotSupportRequestedMinHistorySize
            | E::DoesNotSupportRequestedMinSubscriberBorrowedSamples
            | E::DoesNotSupportRequestedAmountOfPublishers
            | E::DoesNotSupportRequestedAmountOfSubscribers
            | E::DoesNotSupportRequestedAmountOfNodes
            | E::IncompatibleOverflowBehavior
    )
}

/// As [`pubsub_settings_differ`], for the event service.
pub(crate) fn event_settings_differ(e: &EventOpenError) -> bool {
    use EventOpenError as E;
    matches!(
        e,
        E::DoesNotSupportRequestedAmountOfNotifiers
            | E::DoesNotSupportRequestedAmountOfListeners
            | E::DoesNotSupportRequestedMaxEventId
            | E::DoesNotSupportRequestedAmountOfNodes
            | E::IncompatibleNotifierCreatedEvent
            | E::IncompatibleNotifierDroppedEvent
            | E::IncompatibleNotifierDeadEvent
            | E::IncompatibleDeadline
    )
}

fn at_least(
    service: &'static str,
    setting: &'static str,
    existing: usize,
    needed: usize,
    why: &str,
) -> Result<(), Incompatibility> {
    if existing >= needed {
        return Ok(());
    }
    Err(Incompatibility {
        service,
        setting,
        existing: existing.to_string(),
        needed: format!("at least {needed} ({why})"),
    })
}

const PUBSUB: &str = "publish-subscribe";
const EVENT: &str = "event";

/// Checks an existing publish-subscribe service against the needs of `end`.
pub(crate) fn check_pubsub(c: &PubSubConfig, end: StreamEnd) -> Result<(), Incompatibility> {
    if c.has_safe_overflow() != SAFE_OVERFLOW {
        return Err(Incompatibility {
            service: PUBSUB,
            setting: "enable_safe_overflow",
            existing: c.has_safe_overflow().to_string(),
            needed: format!(
                "{SAFE_OVERFLOW} (latest value wins: a full queue drops its oldest sample, a \
                 publisher never blocks on a slow consumer)"
            ),
        });
    }
    match end {
        StreamEnd::Publisher => at_least(
            PUBSUB,
            "max_publishers",
            c.max_publishers(),
            1,
            "its own publisher",
        ),
        StreamEnd::Subscriber => {
            at_least(
                PUBSUB,
                "max_subscribers",
                c.max_subscribers(),
                1,
                "its own subscriber",
            )?;
            at_least(
                PUBSUB,
                "subscriber_max_buffer_size",
                c.subscriber_max_buffer_size(),
                1,
                "a queue of one sample",
            )?;
            at_least(
                PUBSUB,
                "subscriber_max_borrowed_samples",
                c.subscriber_max_borrowed_samples(),
                SUBSCRIBER_MAX_BORROWED_SAMPLES,
                "reading the newest sample holds it and the one before it",
            )
        }
    }
}

fn lifecycle_id(
    setting: &'static str,
    existing: Option<EventId>,
    ours: EventId,
) -> Result<(), Incompatibility> {
    match existing {
        None => Ok(()),
        Some(id) if id == ours => Ok(()),
        Some(id) => Err(Incompatibility {
            service: EVENT,
            setting,
            existing: id.as_value().to_string(),
            needed: format!(
                "{} or none (the pipeline's event ids: 0 new sample, 1 publisher created, 2 \
                 dropped, 3 dead)",
                ours.as_value()
            ),
        }),
    }
}

/// Checks an existing event service against the needs of `end` of a stream with `settings`.
pub(crate) fn check_event(
    c: &EventConfig,
    settings: &StreamSettings,
    end: StreamEnd,
) -> Result<(), Incompatibility> {
    match end {
        StreamEnd::Publisher => {
            at_least(
                EVENT,
                "max_notifiers",
                c.max_notifiers(),
                1,
                "its own notifier",
            )?;
            at_least(
                EVENT,
                "event_id_max_value",
                c.event_id_max_value(),
                event_ids::SAMPLE.as_value(),
                "the new-sample event id",
            )?;
        }
        StreamEnd::Subscriber => {
            at_least(
                EVENT,
                "max_listeners",
                c.max_listeners(),
                1,
                "its own listener",
            )?;
        }
    }
    lifecycle_id(
        "notifier_created_event",
        c.notifier_created_event(),
        event_ids::PUBLISHER_CREATED,
    )?;
    lifecycle_id(
        "notifier_dropped_event",
        c.notifier_dropped_event(),
        event_ids::PUBLISHER_DROPPED,
    )?;
    lifecycle_id(
        "notifier_dead_event",
        c.notifier_dead_event(),
        event_ids::PUBLISHER_DEAD,
    )?;
    if let Some(wanted) = settings.deadline
        && c.deadline() != Some(wanted)
    {
        return Err(Incompatibility {
            service: EVENT,
            setting: "deadline",
            existing: format!("{:?}", c.deadline()),
            needed: format!("{wanted:?} (the stream's heartbeat)"),
        });
    }
    Ok(())
}

/// The settings an existing stream really has (what [`StreamSettings`] would create it with).
pub(crate) fn settings_of(pubsub: &PubSubConfig, event: &EventConfig) -> StreamSettings {
    StreamSettings {
        buffer: pubsub.subscriber_max_buffer_size(),
        max_buffer: pubsub.subscriber_max_buffer_size(),
        history: pubsub.history_size(),
        max_publishers: pubsub.max_publishers(),
        max_subscribers: pubsub.max_subscribers(),
        max_nodes: pubsub.max_nodes(),
        deadline: event.deadline(),
    }
}
