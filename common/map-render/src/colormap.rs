//! The sequential colour map of σmax: orange (cool) → red → dark red (hot).
//!
//! ColorBrewer's `YlOrRd` (monotone in lightness), without its palest yellows (they would
//! vanish on the white page). Hot is red and dark, as in the paper: its colour figures drew
//! hot spots red and its printed ones shaded them dark.

use plotters::style::RGBColor;

/// `YlOrRd` from `#feb24c` to `#800026`, evenly spaced anchors.
const YLORRD: [(u8, u8, u8); 6] = [
    (254, 178, 76),
    (253, 141, 60),
    (252, 78, 42),
    (227, 26, 28),
    (189, 0, 38),
    (128, 0, 38),
];

/// The colour of `value` on the scale `[lo, hi]` (clamped; `lo == hi` gives the middle).
pub fn sigma_color(value: f64, lo: f64, hi: f64) -> RGBColor {
    let u = if hi > lo && value.is_finite() {
        ((value - lo) / (hi - lo)).clamp(0.0, 1.0)
    } else {
        0.5
    };
    ylorrd(u)
}

/// The scale at `t ∈ [0, 1]`, linear between anchors.
pub fn ylorrd(t: f64) -> RGBColor {
    let last = YLORRD.len() - 1;
    let x = t.clamp(0.0, 1.0) * last as f64;
    let i = (x.floor() as usize).min(last - 1);
    let f = x - i as f64;
    let (a, b) = (YLORRD[i], YLORRD[i + 1]);
    let mix = |p: u8, q: u8| (p as f64 + f * (q as f64 - p as f64)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// `c` blended towards white by `amount ∈ [0, 1]` (the pale background tint of the field).
pub fn tint(c: RGBColor, amount: f64) -> RGBColor {
    let a = amount.clamp(0.0, 1.0);
    let m = |v: u8| (v as f64 + a * (255.0 - v as f64)).round() as u8;
    RGBColor(m(c.0), m(c.1), m(c.2))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Relative luminance must fall as σ grows (hot is dark): the map is sequential.
    #[test]
    fn lightness_is_monotone() {
        let lum = |c: RGBColor| 0.2126 * c.0 as f64 + 0.7152 * c.1 as f64 + 0.0722 * c.2 as f64;
        let mut last = -1.0;
        for k in 0..=100 {
            let l = lum(sigma_color(k as f64, 0.0, 100.0));
            assert!(last < 0.0 || l <= last + 0.5, "k={k}: {l} > {last}");
            last = l;
        }
    }
}
