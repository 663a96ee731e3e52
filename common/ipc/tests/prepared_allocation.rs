//! `StreamPublisher::prepare_next` takes the loan off the publish: the publish that follows
//! sends the prepared sample and allocates nothing, where a plain publish allocates
//! iceoryx2 0.10's 48-byte loan state. A binary of its own, for the counting allocator.

// Test code: a failed unwrap is a failed test (clippy.toml allows it only inside #[test]).
#![allow(clippy::unwrap_used)]

mod common;

use common::Sample;
use edm_ipc::testing::TestDomain;
use edm_ipc::{IpcNode, StreamPublisher, StreamSettings, StreamSubscriber};
use edm_testkit::alloc::{CountingAllocator, allocations_in};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn a_publish_after_prepare_next_sends_the_prepared_sample_without_allocating() {
    let domain = TestDomain::new().unwrap();
    let producer = IpcNode::create("producer", domain.settings()).unwrap();
    let consumer = IpcNode::create("consumer", domain.settings()).unwrap();
    let settings = StreamSettings::latest_value().with_buffer(8);
    let topic = "edm/test/prepared-alloc";
    let publisher = StreamPublisher::<Sample>::create(&producer, topic, &settings).unwrap();
    let subscriber = StreamSubscriber::<Sample>::create(&consumer, topic, &settings).unwrap();
    // Connections are set up on the first publishes (that may allocate): warm up first.
    for seq in 1..=3 {
        publisher.publish(Sample::new(seq)).unwrap();
    }
    subscriber.poll_all(|_| {}).unwrap();

    // The counter sees the loan of a plain publish.
    let plain = allocations_in(|| {
        publisher.publish(Sample::new(4)).unwrap();
    });
    assert!(
        plain > 0,
        "a plain publish loans (and allocates) in the call"
    );
    for seq in 5..=8 {
        publisher.prepare_next().unwrap();
        let prepared = allocations_in(|| {
            publisher.publish(Sample::new(seq)).unwrap();
        });
        assert_eq!(
            prepared, 0,
            "the publish of sample {seq} after prepare_next"
        );
    }
    let mut seen = Vec::new();
    subscriber.poll_all(|s| seen.push(s.seq)).unwrap();
    assert_eq!(seen, vec![4, 5, 6, 7, 8]);

    drop((publisher, subscriber, producer, consumer));
    assert!(domain.leftovers().unwrap().is_empty());
}
