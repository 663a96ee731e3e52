#![allow(clippy::unwrap_used)]
//! Single traced lines checked against the map's box.

use edm_lines::{LineTracer, MapSlice, StopReason, TraceOptions};
use edm_testkit::shipped_model;

/// Every end of a traced line is on the box's edge or the line closes on its seed; none stops
/// for another reason in this regular map (no singular point inside the Table 1 box away from
/// the stretched arm). Several seeds, so the edge case is certainly exercised (asserted).
#[test]
fn a_traced_line_ends_on_the_edge_or_closes() {
    let m = shipped_model("table1_two_link");
    let slice = MapSlice::within_limits(&m, &[0, 1], vec![0.0; 2], std::f64::consts::PI).unwrap();
    let r = slice.ranges();
    let mut tr = LineTracer::new(&m, &slice, TraceOptions::for_slice(&slice)).unwrap();
    let mut edge_ends = 0;
    for seed in [[0.4, 1.2], [-1.0, 2.0], [2.0, -1.5], [0.0, 0.5]] {
        let line = tr.trace_line(seed).unwrap();
        println!(
            "seed {seed:?}: stops {:?}, length {:.4}",
            line.stops,
            line.length()
        );
        assert!(line.points.len() >= 2, "{seed:?}");
        let (first, last) = (line.points[0], *line.points.last().unwrap());
        for (end, p) in [(0, first), (1, last)] {
            match line.stops[end] {
                StopReason::Edge => {
                    let on = (0..2)
                        .any(|i| (p[i] - r[i].0).abs() < 1e-6 || (p[i] - r[i].1).abs() < 1e-6);
                    assert!(on, "seed {seed:?}: an Edge stop at {p:?}, inside {r:?}");
                    edge_ends += 1;
                }
                StopReason::Closed => {
                    let gap = ((first[0] - last[0]).powi(2) + (first[1] - last[1]).powi(2)).sqrt();
                    assert!(
                        gap < 1e-12 && line.closed,
                        "seed {seed:?}: closed with a gap of {gap}"
                    );
                }
                other => panic!("seed {seed:?}: end {end} stopped by {other:?}"),
            }
            assert!((0..2).all(|i| p[i] >= r[i].0 - 1e-9 && p[i] <= r[i].1 + 1e-9));
        }
    }
    assert!(edge_ends >= 1, "no traced line reached the edge");
}
