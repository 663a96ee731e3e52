#![allow(clippy::unwrap_used)]
//! Single traced lines checked against the map's box.

use edm_lines::{LineTracer, MapSlice, StopReason, TraceOptions};
use edm_testkit::shipped_model;

#[test]
fn a_traced_line_ends_on_the_edge_or_closes() {
    let m = shipped_model("table1_two_link");
    let slice = MapSlice::within_limits(&m, &[0, 1], vec![0.0; 2], std::f64::consts::PI).unwrap();
    let mut tr = LineTracer::new(&m, &slice, TraceOptions::for_slice(&slice)).unwrap();
    let line = tr.trace_line([0.4, 1.2]).unwrap();
    println!("stops {:?}, length {:.4}", line.stops, line.length());
    for (end, p) in [(0, line.points[0]), (1, *line.points.last().unwrap())] {
        if line.stops[end] == StopReason::Edge {
            let r = slice.ranges();
            let on = (0..2).any(|i| (p[i] - r[i].0).abs() < 1e-6 || (p[i] - r[i].1).abs() < 1e-6);
            assert!(on, "{p:?}");
        }
    }
}
