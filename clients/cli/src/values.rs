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
}
