//! Numbers in messages a person reads.

/// `v` in plain decimals when that is short (0, or |v| in [1e-3, 1e6)), else in scientific
/// notation: a value of 1e300 a user typed would otherwise print as 301 digits, and 1e-300 as
/// 302.
pub fn readable(v: f64) -> String {
    if v == 0.0 || (1e-3..1e6).contains(&v.abs()) || !v.is_finite() {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::readable;

    #[test]
    fn short_values_stay_plain_and_extreme_ones_turn_scientific() {
        assert_eq!(readable(0.0), "0");
        assert_eq!(readable(-4.0), "-4");
        assert_eq!(readable(2.71), "2.71");
        assert_eq!(readable(0.001), "0.001");
        assert_eq!(readable(999_999.5), "999999.5");
        assert_eq!(readable(1e6), "1e6");
        assert_eq!(readable(1e300), "1e300");
        assert_eq!(readable(-1e-300), "-1e-300");
        assert_eq!(readable(f64::NAN), "NaN");
        assert_eq!(readable(f64::INFINITY), "inf");
    }
}
