//! Parsing of comma-separated joint vectors such as `--q -0.5,1`.

use anyhow::{Context, bail};

/// Parses `"a,b,c"` into exactly `n` finite numbers; `what` names the option in errors.
pub(crate) fn parse_joint_vector(
    what: &str,
    text: &str,
    n: usize,
    names: &[&str],
) -> anyhow::Result<Vec<f64>> {
    let values: Vec<f64> = text
        .split(',')
        .map(str::trim)
        .enumerate()
        .map(|(i, s)| {
            s.parse::<f64>()
                .with_context(|| format!("{what}: value {} ('{s}') is not a number", i + 1))
        })
        .collect::<anyhow::Result<_>>()?;
    if values.len() != n {
        bail!(
            "{what}: {} values given, the model has {n} joints ({})",
            values.len(),
            names.join(", ")
        );
    }
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        bail!(
            "{what}: value {} for joint '{}' is not finite",
            i + 1,
            names[i]
        );
    }
    Ok(values)
}

/// Fails if a result is not finite, naming it and the inputs that produced it: no command
/// prints a NaN or an infinity as if it were a result. `inputs` names the options (and, when
/// useful, their largest magnitude), e.g. "--qd (largest |value| 1e200)".
pub(crate) fn ensure_finite<'a>(
    results: impl IntoIterator<Item = (&'a str, f64)>,
    inputs: &str,
) -> anyhow::Result<()> {
    for (what, value) in results {
        if !value.is_finite() {
            bail!(
                "the {what} is not finite ({value}): the computation overflowed double \
                 precision; {inputs} are out of range"
            );
        }
    }
    Ok(())
}

/// "--qd (largest |value| 1e200)": an option with its largest magnitude, for error messages.
pub(crate) fn largest(option: &str, values: &[f64]) -> String {
    let m = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    format!("{option} (largest |value| {m:e})")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_negative_values_and_rejects_bad_ones() {
        let names = ["a", "b"];
        assert_eq!(
            parse_joint_vector("--q", "-0.5,1", 2, &names).unwrap(),
            vec![-0.5, 1.0]
        );
        assert_eq!(
            parse_joint_vector("--q", " 2e-1 , -3 ", 2, &names).unwrap(),
            vec![0.2, -3.0]
        );
        assert!(
            parse_joint_vector("--q", "1", 2, &names)
                .unwrap_err()
                .to_string()
                .contains("1 values given")
        );
        assert!(
            parse_joint_vector("--q", "1,x", 2, &names)
                .unwrap_err()
                .to_string()
                .contains("not a number")
        );
        assert!(
            parse_joint_vector("--q", "1,inf", 2, &names)
                .unwrap_err()
                .to_string()
                .contains("not finite")
        );
    }

    #[test]
    fn non_finite_results_are_errors_naming_the_result_and_the_inputs() {
        assert!(ensure_finite([("a", 1.0), ("b", -1e300)], "--q").is_ok());
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let e = ensure_finite([("a", 1.0), ("wheel torque", bad)], "--qd")
                .unwrap_err()
                .to_string();
            assert!(e.contains("wheel torque") && e.contains("--qd"), "{e}");
        }
        assert_eq!(
            largest("--qd", &[1.0, -1e200]),
            "--qd (largest |value| 1e200)"
        );
    }

    #[test]
    fn generated_vectors_round_trip_and_generated_garbage_fails_cleanly() {
        let names = ["a", "b", "c"];
        let mut state = edm_testkit::random::Seeded::new(0x5eed_0016);
        for _ in edm_testkit::fuzz::cases(2000) {
            // Finite values of any magnitude, printed as Rust prints them, parse back exactly.
            let v: Vec<f64> = (0..3)
                .map(|_| f64::from_bits(state.word()))
                .map(|x| if x.is_finite() { x } else { 1.5 })
                .collect();
            let text = v
                .iter()
                .map(|x| format!("{x:?}"))
                .collect::<Vec<_>>()
                .join(",");
            assert_eq!(parse_joint_vector("--q", &text, 3, &names).unwrap(), v);
            // Random pieces: either exactly three finite numbers or an error naming --q.
            const PIECES: &[&str] = &[
                "1", "-2.5", "1e308", "1e309", "nan", "inf", "-inf", "", " ", ",", "x", "0x1",
                "1e", "--1", "+3", "1_0", "١", "1.0.0", "5e-324",
            ];
            let count = 1 + (state.word() % 6) as usize;
            let text: String = (0..count)
                .map(|_| PIECES[(state.word() % PIECES.len() as u64) as usize])
                .collect::<Vec<_>>()
                .join(if state.word().is_multiple_of(2) {
                    ","
                } else {
                    ""
                });
            match parse_joint_vector("--q", &text, 3, &names) {
                Ok(v) => assert!(v.len() == 3 && v.iter().all(|x| x.is_finite()), "{text}"),
                Err(e) => assert!(e.to_string().starts_with("--q"), "{text}: {e}"),
            }
        }
    }
}
