//! Everything this crate does with iceoryx2 logs no warning (in particular not iceoryx2's
//! "No config file was loaded" warning). iceoryx2's log output is captured with a logger
//! installed before iceoryx2 logs anything; this binary has only this one test so that
//! nothing else runs in between.

// Test code: a failed unwrap is a failed test (clippy.toml allows it only inside #[test]).
#![allow(clippy::unwrap_used)]

use std::sync::Mutex;

use edm_ipc::testing::TestDomain;
use edm_ipc::{
    IpcNode, IpcSettings, RpcClient, RpcServer, RpcSettings, StreamPublisher, StreamSettings,
    StreamSubscriber,
};
use iceoryx2_log::{Log, LogLevel};

struct Capture(Mutex<Vec<(LogLevel, String)>>);

impl Log for Capture {
    fn log(
        &self,
        log_level: LogLevel,
        origin: core::fmt::Arguments,
        formatted_message: core::fmt::Arguments,
    ) {
        if let Ok(mut captured) = self.0.lock() {
            captured.push((log_level, format!("{origin}: {formatted_message}")));
        }
    }
}

static CAPTURE: Capture = Capture(Mutex::new(Vec::new()));

#[test]
fn no_iceoryx2_warning_and_no_config_lookup() {
    assert!(iceoryx2_log::set_logger(&CAPTURE));
    iceoryx2::prelude::set_log_level(LogLevel::Trace);

    let domain = TestDomain::new().unwrap();
    let file = domain.settings().root_path().join("copy.toml");
    std::fs::create_dir_all(domain.settings().root_path()).unwrap();
    std::fs::write(&file, edm_ipc::settings::EMBEDDED_CONFIG_TOML).unwrap();
    let from_file = IpcSettings::builder()
        .config_file(&file)
        .prefix(domain.settings().prefix())
        .root_path(domain.settings().root_path())
        .build()
        .unwrap();

    for settings in [domain.settings(), &from_file] {
        let node = IpcNode::create("quiet", settings).unwrap();
        let stream = StreamSettings::latest_value();
        let publisher = StreamPublisher::<u64>::create(&node, "edm/test/quiet", &stream).unwrap();
        let subscriber = StreamSubscriber::<u64>::create(&node, "edm/test/quiet", &stream).unwrap();
        publisher.publish(42).unwrap();
        assert_eq!(subscriber.take_latest().unwrap(), Some(42));
        let server =
            RpcServer::<u64, u64>::create(&node, "edm/test/rpc", &RpcSettings::default()).unwrap();
        let client =
            RpcClient::<u64, u64>::create(&node, "edm/test/rpc", &RpcSettings::default()).unwrap();
        let pending = client.send(1).unwrap();
        assert_eq!(server.serve(|x| x + 1).unwrap(), 1);
        assert_eq!(pending.try_receive().unwrap(), Some(2));
    }

    let captured = CAPTURE.0.lock().unwrap();
    assert!(!captured.is_empty(), "the capture logger saw nothing");
    let bad: Vec<_> = captured
        .iter()
        .filter(|(level, message)| {
            *level >= LogLevel::Warn
                || message.contains("Config::global_config")
                || message.contains("config file")
        })
        .collect();
    assert!(bad.is_empty(), "iceoryx2 logged: {bad:#?}");
}
