//! Generated command lines against the real `edm` binary (issue 14): joint vectors of any
//! text and number, plan durations and sample periods of any magnitude. Every run ends with
//! exit 0 and only finite numbers in its JSON, or with exit 1 and a one-line error naming the
//! option — never a panic (exit 101), a signal, or a NaN printed as a result. CI runs a
//! hundred or so command lines; `EDM_LONG_FUZZ_SECS=S` runs for S seconds.
#![allow(clippy::unwrap_used)]

use std::process::Command;

use edm_testkit::fuzz::cases;
use edm_testkit::random::Seeded;
use serde_json::Value;

const PIECES: &[&str] = &[
    "0", "1", "-0.5", "2.5", "1e200", "-1e200", "1e308", "1e309", "nan", "inf", "-inf", "", " ",
    "x", "0x1", "1e", "5e-324", "1,", ",1", "1,,1",
];

fn number(rng: &mut Seeded) -> String {
    match rng.below(4) {
        0 => format!("{:e}", f64::from_bits(rng.word())),
        1 => PIECES[rng.below(PIECES.len())].to_owned(),
        2 => format!("1e{}", rng.below(617) as i32 - 308),
        _ => format!("{}", (rng.word() % 4001) as f64 / 1000.0 - 2.0),
    }
}

fn vector(rng: &mut Seeded) -> String {
    let n = rng.below(4);
    (0..n).map(|_| number(rng)).collect::<Vec<_>>().join(",")
}

/// Every number in a JSON document is finite (serde_json writes a non-finite f64 as null,
/// so a null where a number belongs is what a NaN looks like).
fn all_finite(v: &Value) -> bool {
    match v {
        Value::Number(n) => n.as_f64().is_some_and(f64::is_finite),
        Value::Array(a) => a.iter().all(all_finite),
        Value::Object(o) => o.values().all(all_finite),
        _ => true,
    }
}

fn has_null(v: &Value) -> bool {
    match v {
        Value::Null => true,
        Value::Array(a) => a.iter().any(has_null),
        Value::Object(o) => o.values().any(has_null),
        _ => false,
    }
}

/// Runs `edm args`; checks the outcome; returns whether it succeeded. `nulls`: the output
/// may hold nulls of its own (optional fields), so only numbers are checked.
fn check(args: &[String], option: &str, nulls: bool) -> bool {
    let out = Command::new(env!("CARGO_BIN_EXE_edm"))
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    match out.status.code() {
        Some(0) => {
            let json: Value = serde_json::from_slice(&out.stdout)
                .unwrap_or_else(|e| panic!("{args:?}: stdout is not JSON ({e})"));
            assert!(all_finite(&json), "{args:?}: non-finite output");
            assert!(nulls || !has_null(&json), "{args:?}: a null in {json}");
            true
        }
        Some(1) => {
            let line = stderr.trim();
            assert!(line.starts_with("edm: error:"), "{args:?}: {stderr}");
            assert_eq!(line.lines().count(), 1, "{args:?}: one line: {stderr}");
            assert!(line.contains(option), "{args:?}: names {option}: {stderr}");
            false
        }
        // clap's usage error (a value parser refused the text).
        Some(2) => {
            assert!(stderr.starts_with("error:"), "{args:?}: {stderr}");
            assert!(
                stderr.contains(option),
                "{args:?}: names {option}: {stderr}"
            );
            false
        }
        other => panic!("{args:?}: exit {other:?} (a crash); stderr:\n{stderr}"),
    }
}

#[test]
fn generated_joint_vectors_give_a_finite_z2_or_an_error_naming_the_option() {
    let mut rng = Seeded::new(0x5eed_0019);
    let mut ok = 0;
    for _ in cases(60) {
        let which = ["--q", "--qd", "--qdd"][rng.below(3)];
        let mut args: Vec<String> = ["z2", "--model", "table1_two_link", "--format", "json"]
            .map(str::to_owned)
            .to_vec();
        for option in ["--q", "--qd", "--qdd"] {
            let text = if option == which {
                vector(&mut rng)
            } else {
                "0.1,0.2".to_owned()
            };
            args.push(format!("{option}={text}"));
        }
        ok += u32::from(check(&args, which, false));
    }
    assert!(ok > 0, "some generated vectors are valid");
}

#[test]
fn generated_plan_durations_and_periods_give_a_finite_plan_or_an_error_naming_the_option() {
    let mut rng = Seeded::new(0x5eed_001a);
    for _ in cases(40) {
        let (option, value) = if rng.below(2) == 0 {
            ("--duration", number(&mut rng))
        } else {
            ("--sample-period", number(&mut rng))
        };
        let args: Vec<String> = [
            "plan",
            "--model",
            "table1_two_link",
            "--method",
            "straight",
            "--from=0,0",
            "--to=0.1,0.1",
            "--format",
            "json",
        ]
        .map(str::to_owned)
        .into_iter()
        .chain([format!("{option}={value}")])
        .collect();
        check(&args, option, true);
    }
}
