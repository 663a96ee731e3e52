//! Every binary, started with bad input, exits non-zero with one error message that names
//! the file or path at fault and says each cause once: a missing model file, a malformed
//! model file, an unusable iceoryx2 root path.
#![allow(clippy::unwrap_used)]

use std::path::PathBuf;
use std::time::Duration;

use edm_integration_tests::Pipeline;

/// The services and the arguments that give each its model.
const SERVICES: [&str; 3] = ["edm-disturbance", "edm-sim", "edm-planner"];

/// An unusable root path: /proc does not let anyone create directories.
const BAD_ROOT: &str = "/proc/nonexistent/";

/// The clauses of an error message (`a: b: c`), trimmed; the message starts after
/// `<program>: error: `.
fn clauses(message: &str) -> Vec<&str> {
    message
        .split(": ")
        .map(str::trim)
        .filter(|c| !c.is_empty())
        .collect()
}

/// The first clause that appears twice, if any.
fn repeated(message: &str) -> Option<&str> {
    let all = clauses(message);
    all.iter()
        .enumerate()
        .find(|(i, c)| all[..*i].contains(c))
        .map(|(_, c)| *c)
}

/// Runs `bin args` in `pipeline`'s domain; returns its error message (stderr from
/// `<bin>: error: ` on) after checking the exit code and that the message exists.
fn error_of(pipeline: &mut Pipeline, bin: &str, args: &[&str]) -> String {
    let i = pipeline.spawn(bin, args);
    let p = pipeline.process(i);
    let code = p.wait(Duration::from_secs(60));
    let stderr = p.stderr();
    assert!(
        code.is_some_and(|c| c != 0),
        "{bin} {args:?} exited with {code:?}; stderr:\n{stderr}"
    );
    let marker = format!("{bin}: error: ");
    let at = stderr
        .find(&marker)
        .unwrap_or_else(|| panic!("{bin} {args:?}: no '{marker}' in stderr:\n{stderr}"));
    stderr[at + marker.len()..].trim_end().to_owned()
}

fn check(bin: &str, args: &[&str], message: &str, must_name: &str) {
    if let Some(c) = repeated(message) {
        panic!("{bin} {args:?}: the clause {c:?} appears twice in:\n{message}");
    }
    assert!(
        message.contains(must_name),
        "{bin} {args:?}: the message does not name {must_name:?}:\n{message}"
    );
}

/// A missing file, a malformed TOML file and a malformed URDF file in the test's own
/// directory.
fn bad_models(pipeline: &Pipeline) -> Vec<(String, &'static str)> {
    let dir: PathBuf = pipeline.settings().root_path().join("models");
    std::fs::create_dir_all(&dir).unwrap();
    let toml = dir.join("malformed.toml");
    std::fs::write(&toml, "[[link]]\nname = \"base\"\nmass = [\n").unwrap();
    let urdf = dir.join("malformed.urdf");
    std::fs::write(&urdf, "<robot name=\"r\"><link name=\"a\">").unwrap();
    let missing = dir.join("missing.toml");
    [
        (missing, "missing"),
        (toml, "malformed TOML"),
        (urdf, "malformed URDF"),
    ]
    .into_iter()
    .map(|(p, what)| (p.display().to_string(), what))
    .collect()
}

#[test]
fn the_checker_flags_a_repeated_cause() {
    // What the services printed before the fix.
    let before = "creating the iceoryx2 node: creating iceoryx2 node \"edm-sim\" failed: \
                  NodeCreationFailure::InternalError: creating iceoryx2 node \"edm-sim\" \
                  failed: NodeCreationFailure::InternalError: \
                  NodeCreationFailure::InternalError";
    assert_eq!(
        repeated(before),
        Some("creating iceoryx2 node \"edm-sim\" failed")
    );
    assert_eq!(repeated("a: b: c"), None);
}

#[test]
fn a_bad_model_file_is_named_once_by_every_binary() {
    let mut pipeline = Pipeline::new("errors-model");
    for (path, what) in bad_models(&pipeline) {
        for bin in SERVICES {
            let args = ["--model", path.as_str()];
            let message = error_of(&mut pipeline, bin, &args);
            check(bin, &args, &message, &path);
            assert!(!message.is_empty(), "{what}");
        }
        let args = ["model", "check", path.as_str()];
        let message = error_of(&mut pipeline, "edm", &args);
        check("edm", &args, &message, &path);
    }
    assert!(
        pipeline.all_files().shm.is_empty(),
        "{:?}",
        pipeline.all_files()
    );
}

#[test]
fn an_unusable_root_path_is_named_once_with_what_to_check() {
    let mut pipeline = Pipeline::new("errors-root");
    for bin in SERVICES {
        let args = ["--ipc-root", BAD_ROOT];
        let message = error_of(&mut pipeline, bin, &args);
        check(bin, &args, &message, BAD_ROOT);
        let prefix = pipeline.settings().prefix().to_owned();
        assert!(
            message.contains(&prefix),
            "{bin}: the iceoryx2 prefix {prefix:?} is not named:\n{message}"
        );
        assert!(
            message.contains("check that"),
            "{bin}: the message does not say what to check:\n{message}"
        );
    }
    // Nothing of the domain's prefix stays in /dev/shm, not even iceoryx2's node counter.
    assert!(
        pipeline.all_files().shm.is_empty(),
        "{:?}",
        pipeline.all_files()
    );
}

#[test]
fn sizes_and_rates_out_of_range_are_refused_naming_the_argument() {
    // Before: `edm bench kernel --iterations 99999999999999` aborted on an 800 TB
    // allocation, and a rate of 1e-300 Hz (`edm bench latency`, `edm command`,
    // `edm-disturbance`) waited forever for its first tick.
    let mut pipeline = Pipeline::new("errors-sizes");
    let cases: [(&str, &[&str], &str); 8] = [
        (
            "edm",
            &["bench", "kernel", "--iterations", "99999999999999"],
            "--iterations",
        ),
        (
            "edm",
            &["bench", "kernel", "--warmup", "99999999999999"],
            "--warmup",
        ),
        (
            "edm",
            &["bench", "latency", "--transport", "uds", "--rate", "1e-300"],
            "--rate 1e-300",
        ),
        (
            "edm",
            &["bench", "latency", "--transport", "uds", "--rate", "0.5"],
            "--rate 0.5",
        ),
        (
            "edm",
            &[
                "bench",
                "latency",
                "--transport",
                "uds",
                "--samples",
                "999999999999999",
            ],
            "--samples",
        ),
        (
            "edm",
            &[
                "command",
                "--model",
                "table2_three_link",
                "--rate",
                "1e-300",
            ],
            "--rate 1e-300",
        ),
        (
            "edm",
            &["command", "--model", "table2_three_link", "--rate", "1e300"],
            "--rate 1e300",
        ),
        ("edm-disturbance", &["--rate", "1e-300"], "--rate 1e-300"),
    ];
    for (bin, args, names) in cases {
        let message = error_of(&mut pipeline, bin, args);
        check(bin, args, &message, names);
        assert!(
            message.contains("must be in")
                || message.contains("give 0")
                || message.contains("at most"),
            "{bin} {args:?}: the message does not give the allowed range:\n{message}"
        );
    }
    assert!(
        pipeline.all_files().shm.is_empty(),
        "{:?}",
        pipeline.all_files()
    );
}
