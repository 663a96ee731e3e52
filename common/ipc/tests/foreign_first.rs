//! A stream that another process created first with other numbers (a client in another
//! language, iceoryx2's defaults): our ends open it when it serves their needs and name the
//! one setting that does not otherwise. The "foreign" creator is iceoryx2's own builder.

// Test code: a failed unwrap is a failed test (clippy.toml allows it only inside #[test]).
#![allow(clippy::unwrap_used)]

mod common;

use common::Sample;
use edm_ipc::iceoryx2::prelude::{EventId, PortFactory, ServiceName};
use edm_ipc::iceoryx2::service::port_factory::{event, publish_subscribe};
use edm_ipc::testing::TestDomain;
use edm_ipc::{
    Incompatibility, Ipc, IpcNode, PolledSubscriber, StreamCreateError, StreamPublisher,
    StreamSettings, StreamSubscriber,
};

const TOPIC: &str = "edm/test/foreign";

/// What the pipeline's topic table asks for `joint_command`.
fn ours() -> StreamSettings {
    StreamSettings::latest_value().with_buffer(32)
}

/// The numbers a foreign creator picks.
struct Foreign {
    buffer: usize,
    history: usize,
    publishers: usize,
    subscribers: usize,
    borrowed: usize,
    safe_overflow: bool,
    dead_event: Option<usize>,
}

impl Foreign {
    /// iceoryx2 0.10's built-in defaults: smaller than ours in every count.
    fn iceoryx2_defaults() -> Self {
        Foreign {
            buffer: 2,
            history: 0,
            publishers: 2,
            subscribers: 8,
            borrowed: 2,
            safe_overflow: true,
            dead_event: None,
        }
    }

    fn create(
        &self,
        node: &IpcNode,
    ) -> (
        publish_subscribe::PortFactory<Ipc, Sample, ()>,
        event::PortFactory<Ipc>,
    ) {
        let name = ServiceName::new(TOPIC).unwrap();
        let pubsub = node
            .node()
            .service_builder(&name)
            .publish_subscribe::<Sample>()
            .subscriber_max_buffer_size(self.buffer)
            .history_size(self.history)
            .max_publishers(self.publishers)
            .max_subscribers(self.subscribers)
            .subscriber_max_borrowed_samples(self.borrowed)
            .enable_safe_overflow(self.safe_overflow)
            .max_nodes(4)
            .create()
            .unwrap();
        let mut ev = node
            .node()
            .service_builder(&name)
            .event()
            .max_notifiers(2)
            .max_listeners(2)
            .max_nodes(4);
        ev = match self.dead_event {
            Some(id) => ev.notifier_dead_event(EventId::new(id)),
            None => ev.disable_notifier_dead_event(),
        };
        let ev = ev
            .disable_notifier_created_event()
            .disable_notifier_dropped_event()
            .create()
            .unwrap();
        (pubsub, ev)
    }
}

fn incompatibility(e: StreamCreateError) -> Incompatibility {
    match e {
        StreamCreateError::Incompatible { what, .. } => *what,
        other => panic!("expected an incompatibility, got {other:?}"),
    }
}

#[test]
fn a_stream_created_first_with_smaller_numbers_is_opened_and_used() {
    let domain = TestDomain::new().unwrap();
    let client = IpcNode::create("foreign-client", domain.settings()).unwrap();
    let service = IpcNode::create("service", domain.settings()).unwrap();
    let foreign = Foreign::iceoryx2_defaults().create(&client);

    // Before: asking iceoryx2 for the topic table's numbers is refused.
    let refused = service
        .node()
        .service_builder(&ServiceName::new(TOPIC).unwrap())
        .publish_subscribe::<Sample>()
        .subscriber_max_buffer_size(32)
        .open();
    assert!(refused.is_err());

    let subscriber = StreamSubscriber::<Sample>::create(&service, TOPIC, &ours()).unwrap();
    let publisher = StreamPublisher::<Sample>::create(&client, TOPIC, &ours()).unwrap();
    // The ends report what the service really has, not what they asked for.
    let real = subscriber.service_settings();
    assert_eq!((real.buffer, real.history, real.max_publishers), (2, 0, 2));
    assert_eq!(real.max_subscribers, 8);
    assert_eq!(publisher.service_settings(), real);
    assert_ne!(real, ours());

    // And the stream works: two samples, the subscriber's queue is the service's 2.
    for seq in 1..=3 {
        assert_eq!(publisher.publish(Sample::new(seq)).unwrap().subscribers, 1);
    }
    let mut seen = Vec::new();
    subscriber.take_all(|s| seen.push(s.seq)).unwrap();
    assert_eq!(seen, vec![2, 3], "latest value wins in a queue of 2");

    drop((publisher, subscriber, foreign, service, client));
    assert!(domain.leftovers().unwrap().is_empty());
}

#[test]
fn a_setting_that_does_not_serve_the_end_is_named_with_both_values() {
    let domain = TestDomain::new().unwrap();
    let client = IpcNode::create("foreign-client", domain.settings()).unwrap();
    let service = IpcNode::create("service", domain.settings()).unwrap();

    // Safe overflow off: a publisher could block on a slow consumer. Both ends refuse.
    let blocking = (Foreign {
        safe_overflow: false,
        ..Foreign::iceoryx2_defaults()
    })
    .create(&client);
    let e = StreamSubscriber::<Sample>::create(&service, TOPIC, &ours()).unwrap_err();
    let text = e.to_string();
    let what = incompatibility(e);
    assert_eq!(what.setting, "enable_safe_overflow");
    assert_eq!(what.existing, "false");
    assert!(text.contains(TOPIC), "{text}");
    assert!(
        text.contains("publish-subscribe service has enable_safe_overflow = false"),
        "{text}"
    );
    let e = StreamPublisher::<Sample>::create(&service, TOPIC, &ours()).unwrap_err();
    assert_eq!(incompatibility(e).setting, "enable_safe_overflow");
    drop(blocking);

    // One borrowed sample: a subscriber cannot hold the newest and the one before it; a
    // publisher does not borrow and opens the stream.
    let one_borrowed = (Foreign {
        borrowed: 1,
        ..Foreign::iceoryx2_defaults()
    })
    .create(&client);
    let what =
        incompatibility(StreamSubscriber::<Sample>::create(&service, TOPIC, &ours()).unwrap_err());
    assert_eq!(
        (what.setting, what.existing.as_str()),
        ("subscriber_max_borrowed_samples", "1")
    );
    assert!(what.needed.starts_with("at least 2"), "{}", what.needed);
    let publisher = StreamPublisher::<Sample>::create(&service, TOPIC, &ours()).unwrap();
    drop((publisher, one_borrowed));

    // Another id for "publisher dead": our consumers would misread the wake-ups.
    let other_ids = (Foreign {
        dead_event: Some(7),
        ..Foreign::iceoryx2_defaults()
    })
    .create(&client);
    let what =
        incompatibility(StreamSubscriber::<Sample>::create(&service, TOPIC, &ours()).unwrap_err());
    assert_eq!(what.service, "event");
    assert_eq!(
        (what.setting, what.existing.as_str()),
        ("notifier_dead_event", "7")
    );
    assert!(what.needed.starts_with("3 or none"), "{}", what.needed);
    drop(other_ids);

    // A different payload type is still iceoryx2's own error, not an incompatibility.
    let typed = Foreign::iceoryx2_defaults().create(&client);
    let e = StreamSubscriber::<[u8; 3]>::create(&service, TOPIC, &ours()).unwrap_err();
    assert!(matches!(e, StreamCreateError::PubSub { .. }), "{e:?}");

    drop((typed, service, client));
    assert!(domain.leftovers().unwrap().is_empty());
}

#[test]
fn a_deep_subscriber_queues_the_services_max_buffer_and_the_others_their_buffer() {
    let domain = TestDomain::new().unwrap();
    let node = IpcNode::create("deep", domain.settings()).unwrap();
    let settings = StreamSettings::latest_value()
        .with_buffer(2)
        .with_max_buffer(16);
    let ordinary = StreamSubscriber::<Sample>::create(&node, TOPIC, &settings).unwrap();
    let deep = StreamSubscriber::<Sample>::create_with_buffer(&node, TOPIC, &settings, 16).unwrap();
    // Asking for more than the service allows gets the service's maximum.
    let capped =
        StreamSubscriber::<Sample>::create_with_buffer(&node, TOPIC, &settings, 99).unwrap();
    // A polled subscriber (a recorder's) has no listener: three listeners for four
    // subscribers, so a publish notifies only the three.
    let polled =
        PolledSubscriber::<Sample>::create_with_buffer(&node, TOPIC, &settings, 16).unwrap();
    let listeners = node
        .node()
        .service_builder(&ServiceName::new(TOPIC).unwrap())
        .event()
        .open()
        .unwrap()
        .dynamic_config()
        .number_of_listeners();
    assert_eq!(listeners, 3);
    let publisher = StreamPublisher::<Sample>::create(&node, TOPIC, &settings).unwrap();
    assert_eq!(ordinary.service_settings().max_buffer, 16);
    for seq in 1..=20 {
        publisher.publish(Sample::new(seq)).unwrap();
    }
    let taken = |s: &StreamSubscriber<Sample>| {
        let mut seen = Vec::new();
        s.take_all(|x| seen.push(x.seq)).unwrap();
        seen
    };
    assert_eq!(taken(&ordinary), vec![19, 20]);
    assert_eq!(taken(&deep), (5..=20).collect::<Vec<_>>());
    assert_eq!(taken(&capped), (5..=20).collect::<Vec<_>>());
    let mut polled_seen = Vec::new();
    assert_eq!(polled.poll_all(|x| polled_seen.push(x.seq)).unwrap(), 16);
    assert_eq!(polled_seen, (5..=20).collect::<Vec<_>>());
    assert_eq!(polled.publisher_count(), 1);
    // with_max_buffer never goes below the buffer.
    assert_eq!(settings.with_max_buffer(1).max_buffer, 2);
}
