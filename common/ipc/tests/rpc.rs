//! Request-response with wake-ups, two nodes in one process.

// Test code: a failed unwrap is a failed test (clippy.toml allows it only inside #[test]).
#![allow(clippy::unwrap_used)]

use std::time::Duration;

use edm_ipc::testing::TestDomain;
use edm_ipc::{
    CallbackProgression, IpcNode, RpcCallError, RpcClient, RpcServer, RpcSettings, ZeroCopySend,
    new_waitset,
};

#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("edm.test.Query.v1")]
struct Query {
    joint: u32,
}

#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("edm.test.Answer.v1")]
struct Answer {
    joint: u32,
    limit_rad: f64,
}

const RPC: &str = "edm/test/model-info";

fn answer(query: &Query) -> Answer {
    Answer {
        joint: query.joint,
        limit_rad: f64::from(query.joint) * 0.25,
    }
}

#[test]
fn a_request_wakes_the_server_and_the_answer_wakes_the_client() {
    let domain = TestDomain::new().unwrap();
    let server_node = IpcNode::create("server", domain.settings()).unwrap();
    let client_node = IpcNode::create("client", domain.settings()).unwrap();
    let settings = RpcSettings::default();
    // Client first: any start order works.
    let client = RpcClient::<Query, Answer>::create(&client_node, RPC, &settings).unwrap();
    let other = RpcClient::<Query, Answer>::create(&client_node, RPC, &settings).unwrap();
    let server = RpcServer::<Query, Answer>::create(&server_node, RPC, &settings).unwrap();
    assert_eq!(client.server_count(), 1);
    assert_eq!(server.client_count(), 2);

    let waitset = new_waitset().unwrap();
    let guard = waitset.attach_notification(&server).unwrap();
    let pending = client.send(Query { joint: 3 }).unwrap();

    let mut answered = 0;
    waitset
        .wait_and_process_once_with_timeout(
            |id| {
                if id.has_event_from(&guard) {
                    answered += server.serve(answer).unwrap();
                }
                CallbackProgression::Continue
            },
            Duration::from_secs(5),
        )
        .unwrap();
    assert_eq!(answered, 1);

    // The asking client was woken, the other one was not.
    assert!(
        client
            .listener()
            .timed_wait(|_| {}, Duration::from_secs(5))
            .unwrap()
            >= 1
    );
    assert_eq!(other.listener().try_wait(|_| {}).unwrap(), 0);
    assert_eq!(
        pending.try_receive().unwrap(),
        Some(Answer {
            joint: 3,
            limit_rad: 0.75
        })
    );
}

#[test]
fn blocking_call_against_a_server_thread() {
    let domain = TestDomain::new().unwrap();
    let settings = RpcSettings::default();
    let ready = std::sync::Barrier::new(2);
    let done = std::sync::atomic::AtomicBool::new(false);
    std::thread::scope(|scope| {
        scope.spawn(|| {
            let node = IpcNode::create("server", domain.settings()).unwrap();
            let server = RpcServer::<Query, Answer>::create(&node, RPC, &settings).unwrap();
            let waitset = new_waitset().unwrap();
            let _guard = waitset.attach_notification(&server).unwrap();
            ready.wait();
            while !done.load(std::sync::atomic::Ordering::Relaxed) {
                waitset
                    .wait_and_process_once_with_timeout(
                        |_| {
                            server.serve(answer).unwrap();
                            CallbackProgression::Continue
                        },
                        Duration::from_millis(10),
                    )
                    .unwrap();
            }
        });
        ready.wait();
        let node = IpcNode::create("client", domain.settings()).unwrap();
        let client = RpcClient::<Query, Answer>::create(&node, RPC, &settings).unwrap();
        for joint in 0..5 {
            let got = client
                .call(Query { joint }, Duration::from_secs(5))
                .unwrap();
            assert_eq!(got, answer(&Query { joint }));
        }
        done.store(true, std::sync::atomic::Ordering::Relaxed);
    });
    assert!(domain.leftovers().unwrap().is_empty());
}

#[test]
fn calling_without_a_server_fails_fast() {
    let domain = TestDomain::new().unwrap();
    let node = IpcNode::create("client", domain.settings()).unwrap();
    let client = RpcClient::<Query, Answer>::create(&node, RPC, &RpcSettings::default()).unwrap();
    assert!(matches!(
        client.call(Query { joint: 1 }, Duration::from_millis(10)),
        Err(RpcCallError::NoServer)
    ));
}

#[test]
fn an_unanswered_call_times_out() {
    let domain = TestDomain::new().unwrap();
    let node = IpcNode::create("both", domain.settings()).unwrap();
    let settings = RpcSettings::default();
    let _server = RpcServer::<Query, Answer>::create(&node, RPC, &settings).unwrap();
    let client = RpcClient::<Query, Answer>::create(&node, RPC, &settings).unwrap();
    assert!(matches!(
        client.call(Query { joint: 1 }, Duration::from_millis(20)),
        Err(RpcCallError::Timeout(_))
    ));
}
