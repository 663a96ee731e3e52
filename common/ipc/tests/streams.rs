//! Streams over real shared memory: two nodes in one process, each test in its own domain.

// Test code: a failed unwrap is a failed test (clippy.toml allows it only inside #[test]).
#![allow(clippy::unwrap_used)]

mod common;

use std::time::Duration;

use common::{Large, Sample, eventually};
use edm_ipc::stream::event_ids;
use edm_ipc::testing::TestDomain;
use edm_ipc::{
    CallbackProgression, IpcNode, StreamPublisher, StreamSettings, StreamSubscriber, new_waitset,
};

const TOPIC: &str = "edm/test/samples";

fn nodes(domain: &TestDomain) -> (IpcNode, IpcNode) {
    (
        IpcNode::create("producer", domain.settings()).unwrap(),
        IpcNode::create("consumer", domain.settings()).unwrap(),
    )
}

#[test]
fn round_trip_between_two_nodes() {
    let domain = TestDomain::new().unwrap();
    let (producer, consumer) = nodes(&domain);
    let settings = StreamSettings::latest_value().with_buffer(4);
    let publisher = StreamPublisher::<Sample>::create(&producer, TOPIC, &settings).unwrap();
    let subscriber = StreamSubscriber::<Sample>::create(&consumer, TOPIC, &settings).unwrap();

    for seq in 1..=3 {
        let published = publisher.publish(Sample::new(seq)).unwrap();
        assert_eq!(published.subscribers, 1);
        assert!(!published.deadline_missed);
    }
    let mut seen = Vec::new();
    assert_eq!(subscriber.take_all(|s| seen.push(s.seq)).unwrap(), 3);
    assert_eq!(seen, vec![1, 2, 3]);
    assert_eq!(subscriber.take_latest().unwrap(), None);
    assert_eq!(publisher.subscriber_count(), 1);
    assert_eq!(subscriber.publisher_count(), 1);
    assert_eq!(subscriber.name(), TOPIC);

    drop((publisher, subscriber, producer, consumer));
    assert!(domain.leftovers().unwrap().is_empty());
}

#[test]
fn take_latest_returns_only_the_newest_sample() {
    let domain = TestDomain::new().unwrap();
    let (producer, consumer) = nodes(&domain);
    let settings = StreamSettings::latest_value().with_buffer(4);
    let publisher = StreamPublisher::<Sample>::create(&producer, TOPIC, &settings).unwrap();
    let subscriber = StreamSubscriber::<Sample>::create(&consumer, TOPIC, &settings).unwrap();

    assert_eq!(subscriber.take_latest().unwrap(), None);
    publisher.publish(Sample::new(1)).unwrap();
    assert_eq!(subscriber.take_latest().unwrap().map(|s| s.seq), Some(1));
    assert_eq!(subscriber.take_latest().unwrap(), None);

    // More samples than the queue holds: the oldest are overwritten, the newest wins.
    for seq in 10..20 {
        publisher.publish(Sample::new(seq)).unwrap();
    }
    assert!(subscriber.has_samples().unwrap());
    assert_eq!(subscriber.take_latest_with(|s| s.seq).unwrap(), Some(19));
    assert!(!subscriber.has_samples().unwrap());

    // take_all sees at most the queue length, oldest first.
    for seq in 20..30 {
        publisher.publish(Sample::new(seq)).unwrap();
    }
    let mut seen = Vec::new();
    subscriber.take_all(|s| seen.push(s.seq)).unwrap();
    assert_eq!(seen, vec![26, 27, 28, 29]);
}

#[test]
fn subscriber_may_start_before_the_publisher() {
    let domain = TestDomain::new().unwrap();
    let (producer, consumer) = nodes(&domain);
    let settings = StreamSettings::latest_value();
    let subscriber = StreamSubscriber::<Sample>::create(&consumer, TOPIC, &settings).unwrap();
    assert_eq!(subscriber.publisher_count(), 0);
    let publisher = StreamPublisher::<Sample>::create(&producer, TOPIC, &settings).unwrap();
    assert_eq!(subscriber.publisher_count(), 1);
    publisher.publish(Sample::new(7)).unwrap();
    assert_eq!(subscriber.take_latest().unwrap().map(|s| s.seq), Some(7));
    let wakeups = subscriber.take_wakeups();
    assert!(wakeups.samples >= 1);
    assert_eq!(wakeups.publishers_created, 1);

    drop(publisher);
    assert_eq!(subscriber.publisher_count(), 0);
    subscriber.drain_wakeups().unwrap();
    assert_eq!(subscriber.take_wakeups().publishers_dropped, 1);
}

#[test]
fn late_subscriber_gets_the_last_value() {
    let domain = TestDomain::new().unwrap();
    let (producer, consumer) = nodes(&domain);
    let settings = StreamSettings::latest_value();
    let publisher = StreamPublisher::<Sample>::create(&producer, TOPIC, &settings).unwrap();
    publisher.publish(Sample::new(1)).unwrap();
    publisher.publish(Sample::new(2)).unwrap();

    let subscriber = StreamSubscriber::<Sample>::create(&consumer, TOPIC, &settings).unwrap();
    assert_eq!(subscriber.take_latest().unwrap(), None);
    // The publisher hands out its history when it notices the new subscriber.
    publisher.deliver_history().unwrap();
    assert_eq!(subscriber.take_latest().unwrap().map(|s| s.seq), Some(2));
    assert!(subscriber.take_wakeups().samples >= 1);
}

#[test]
fn mismatched_payload_type_is_rejected() {
    let domain = TestDomain::new().unwrap();
    let (producer, consumer) = nodes(&domain);
    let settings = StreamSettings::latest_value();
    let _publisher = StreamPublisher::<Sample>::create(&producer, TOPIC, &settings).unwrap();
    let wrong = StreamSubscriber::<u64>::create(&consumer, TOPIC, &settings);
    assert!(matches!(
        wrong,
        Err(edm_ipc::StreamCreateError::PubSub { .. })
    ));
    assert!(matches!(
        StreamSubscriber::<Sample>::create(&consumer, "", &settings),
        Err(edm_ipc::StreamCreateError::InvalidName { .. })
    ));
}

#[test]
fn publish_with_writes_large_payloads_in_place() {
    let domain = TestDomain::new().unwrap();
    let (producer, consumer) = nodes(&domain);
    let mut settings = StreamSettings::latest_value();
    settings.max_subscribers = 2;
    settings.max_publishers = 1;
    let publisher =
        StreamPublisher::<Large>::create(&producer, "edm/test/large", &settings).unwrap();
    let subscriber =
        StreamSubscriber::<Large>::create(&consumer, "edm/test/large", &settings).unwrap();
    publisher
        .publish_with(|large| {
            large.seq = 5;
            large.data[65535] = 2.5;
        })
        .unwrap();
    let got = subscriber
        .take_latest_with(|large| (large.seq, large.data[0], large.data[65535]))
        .unwrap();
    assert_eq!(got, Some((5, 0.0, 2.5)));
}

#[test]
fn publish_ref_copies_every_byte_of_a_large_payload() {
    let domain = TestDomain::new().unwrap();
    let (producer, consumer) = nodes(&domain);
    let mut settings = StreamSettings::latest_value();
    settings.max_subscribers = 2;
    settings.max_publishers = 1;
    let publisher =
        StreamPublisher::<Large>::create(&producer, "edm/test/large-ref", &settings).unwrap();
    let subscriber =
        StreamSubscriber::<Large>::create(&consumer, "edm/test/large-ref", &settings).unwrap();
    let mut value = Box::new(Large {
        seq: 9,
        data: [0.0; 65536],
    });
    for (i, x) in value.data.iter_mut().enumerate() {
        *x = i as f64 * 0.5 - 7.0;
    }
    publisher.publish_ref(&value).unwrap();
    let same = subscriber
        .take_latest_with(|got| got.seq == 9 && got.data == value.data)
        .unwrap();
    assert_eq!(same, Some(true));
}

/// A prepared sample is the one the next publish sends, whichever publish it is: every
/// byte is the published value's (not the zeros it was prepared with), in order; repeated
/// `prepare_next` calls before a publish hold one loan, not more (a publisher has two: a
/// third call would fail to loan).
#[test]
fn a_prepared_sample_carries_the_next_publish_whichever_it_is() {
    let domain = TestDomain::new().unwrap();
    let (producer, consumer) = nodes(&domain);
    let mut settings = StreamSettings::latest_value().with_buffer(8);
    settings.max_subscribers = 2;
    settings.max_publishers = 1;
    let topic = "edm/test/prepared";
    let publisher = StreamPublisher::<Large>::create(&producer, topic, &settings).unwrap();
    let subscriber = StreamSubscriber::<Large>::create(&consumer, topic, &settings).unwrap();
    let mut value = Box::new(Large {
        seq: 1,
        data: [0.0; 65536],
    });
    for (i, x) in value.data.iter_mut().enumerate() {
        *x = i as f64 * 0.25 + 1.0;
    }
    for _ in 0..3 {
        publisher.prepare_next().unwrap();
    }
    publisher.publish_ref(&value).unwrap();
    publisher.prepare_next().unwrap();
    value.seq = 2;
    value.data[65535] = -3.0;
    publisher.publish_ref(&value).unwrap();
    publisher.prepare_next().unwrap();
    // A prepared sample and a second loan at once: publish_with takes the prepared one.
    publisher
        .publish_with(|large| {
            large.seq = 3;
            large.data[7] = 9.5;
        })
        .unwrap();
    publisher.prepare_next().unwrap();
    let mut seen = Vec::new();
    subscriber
        .take_all(|got| {
            seen.push((
                got.seq,
                got.data[0],
                got.data[7],
                got.data[65535],
                got.data[1..65535] == value.data[1..65535],
            ));
        })
        .unwrap();
    let last = 65535.0 * 0.25 + 1.0;
    assert_eq!(
        seen,
        vec![
            (1, 1.0, 2.75, last, true),
            (2, 1.0, 2.75, -3.0, true),
            (3, 0.0, 9.5, 0.0, false),
        ]
    );
    // A publisher that holds a prepared sample when it goes leaves nothing behind.
    drop((publisher, subscriber, producer, consumer));
    assert!(domain.leftovers().unwrap().is_empty());
}

/// `publish_onto_zeroed` sends exactly what its closure wrote over zeros, whether the sample
/// was prepared ahead or loaned then, and into slots that carried other data before.
#[test]
fn publish_onto_zeroed_sends_zeros_but_what_it_writes() {
    let domain = TestDomain::new().unwrap();
    let (producer, consumer) = nodes(&domain);
    let mut settings = StreamSettings::latest_value().with_buffer(2);
    settings.max_subscribers = 2;
    settings.max_publishers = 1;
    let topic = "edm/test/onto-zeroed";
    let publisher = StreamPublisher::<Large>::create(&producer, topic, &settings).unwrap();
    let subscriber = StreamSubscriber::<Large>::create(&consumer, topic, &settings).unwrap();
    let dirty = Box::new(Large {
        seq: 7,
        data: [5.5; 65536],
    });
    // Every slot of the publisher's pool has carried nonzero data.
    for _ in 0..16 {
        publisher.publish_ref(&dirty).unwrap();
        subscriber.take_all(|_| {}).unwrap();
    }
    let check = |seq: u64| {
        let got = subscriber
            .take_latest_with(|got| {
                let zeros = got.data.iter().enumerate().all(|(i, &x)| match i {
                    3 => x == seq as f64,
                    _ => x == 0.0,
                });
                (got.seq, zeros)
            })
            .unwrap();
        assert_eq!(got, Some((seq, true)), "sample {seq}");
    };
    for seq in 1..=6 {
        if seq % 2 == 0 {
            publisher.prepare_next().unwrap();
        }
        publisher
            .publish_onto_zeroed(|large| {
                large.seq = seq;
                large.data[3] = seq as f64;
            })
            .unwrap();
        check(seq);
        publisher.publish_ref(&dirty).unwrap();
        subscriber.take_all(|_| {}).unwrap();
    }
}

#[test]
fn waitset_wakes_on_publish_and_reports_a_missed_deadline() {
    let domain = TestDomain::new().unwrap();
    let (producer, consumer) = nodes(&domain);
    let settings = StreamSettings::latest_value().with_deadline(Duration::from_millis(20));
    let subscriber = StreamSubscriber::<Sample>::create(&consumer, TOPIC, &settings).unwrap();
    assert_eq!(subscriber.deadline(), Some(Duration::from_millis(20)));
    let publisher = StreamPublisher::<Sample>::create(&producer, TOPIC, &settings).unwrap();
    let waitset = new_waitset().unwrap();
    let guard = subscriber.attach(&waitset).unwrap();

    // A publish wakes the waitset with an event from the subscriber.
    publisher.publish(Sample::new(1)).unwrap();
    let mut got = None;
    waitset
        .wait_and_process_once_with_timeout(
            |id| {
                if id.has_event_from(&guard) {
                    got = subscriber.take_latest().unwrap();
                }
                CallbackProgression::Continue
            },
            Duration::from_secs(5),
        )
        .unwrap();
    assert_eq!(got.map(|s| s.seq), Some(1));

    // No publish: the waitset reports the missed deadline.
    let mut missed = false;
    assert!(eventually(|| {
        waitset
            .wait_and_process_once_with_timeout(
                |id| {
                    if id.has_missed_deadline(&guard) {
                        missed = true;
                    } else if id.has_event_from(&guard) {
                        subscriber.drain_wakeups().unwrap();
                    }
                    CallbackProgression::Continue
                },
                Duration::from_secs(1),
            )
            .unwrap();
        missed
    }));

    // The publisher side learns it was late, the sample is still delivered.
    std::thread::sleep(Duration::from_millis(25));
    let published = publisher.publish(Sample::new(2)).unwrap();
    assert!(published.deadline_missed);
    assert_eq!(subscriber.take_latest().unwrap().map(|s| s.seq), Some(2));
}

#[test]
fn a_consumer_chosen_deadline_fires_without_a_service_deadline() {
    let domain = TestDomain::new().unwrap();
    let (_producer, consumer) = nodes(&domain);
    let settings = StreamSettings::latest_value();
    let subscriber = StreamSubscriber::<Sample>::create(&consumer, TOPIC, &settings).unwrap();
    assert_eq!(subscriber.deadline(), None);
    let waitset = new_waitset().unwrap();
    let guard = subscriber
        .attach_with_deadline(&waitset, Duration::from_millis(5))
        .unwrap();
    let mut missed = false;
    assert!(eventually(|| {
        waitset
            .wait_and_process_once_with_timeout(
                |id| {
                    missed |= id.has_missed_deadline(&guard);
                    CallbackProgression::Continue
                },
                Duration::from_secs(1),
            )
            .unwrap();
        missed
    }));
}

#[test]
fn event_ids_are_distinct() {
    let ids = [
        event_ids::SAMPLE,
        event_ids::PUBLISHER_CREATED,
        event_ids::PUBLISHER_DROPPED,
        event_ids::PUBLISHER_DEAD,
    ];
    for (i, a) in ids.iter().enumerate() {
        for b in &ids[i + 1..] {
            assert_ne!(a, b);
        }
    }
    // The embedded config uses the same ids as the code.
    let config = edm_ipc::IpcSettings::embedded().unwrap();
    let event = &config.config().defaults.event;
    assert_eq!(
        event.notifier_created_event,
        Some(event_ids::PUBLISHER_CREATED.as_value())
    );
    assert_eq!(
        event.notifier_dropped_event,
        Some(event_ids::PUBLISHER_DROPPED.as_value())
    );
    assert_eq!(
        event.notifier_dead_event,
        Some(event_ids::PUBLISHER_DEAD.as_value())
    );
}

#[test]
fn poll_reads_samples_but_leaves_the_wakeups() {
    let domain = TestDomain::new().unwrap();
    let (producer, consumer) = nodes(&domain);
    let settings = StreamSettings::latest_value().with_buffer(4);
    let publisher = StreamPublisher::<Sample>::create(&producer, TOPIC, &settings).unwrap();
    let subscriber = StreamSubscriber::<Sample>::create(&consumer, TOPIC, &settings).unwrap();
    subscriber.drain_wakeups().unwrap();
    subscriber.take_wakeups();

    publisher.publish(Sample::new(1)).unwrap();
    publisher.publish(Sample::new(2)).unwrap();
    assert_eq!(subscriber.poll_latest().unwrap().map(|s| s.seq), Some(2));
    assert_eq!(subscriber.poll_latest().unwrap(), None);
    publisher.publish(Sample::new(3)).unwrap();
    let mut seen = Vec::new();
    assert_eq!(subscriber.poll_all(|s| seen.push(s.seq)).unwrap(), 1);
    assert_eq!(seen, vec![3]);
    // The wake-ups are still pending (coalesced into one notification).
    assert_eq!(subscriber.take_wakeups(), edm_ipc::Wakeups::default());
    assert!(subscriber.drain_wakeups().unwrap().samples >= 1);
}
