//! What `edm map` writes, checked by content (not by size): picture dimensions and text,
//! every CSV row's σ values and null directions against the kernel recomputed here, the
//! mesh files' counts and indices against `map.json`.

use std::path::Path;

use edm_dynamics::{JointState, Workspace, evaluate};
use serde_json::Value;

fn model(name: &str) -> edm_model::Model {
    edm_model::builtin::resolve(name).unwrap().model
}

/// `(width, height)` from a PNG's IHDR chunk (after the 8-byte signature).
pub fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(
        &bytes[..8],
        b"\x89PNG\r\n\x1a\n",
        "{} is not a PNG",
        path.display()
    );
    assert_eq!(&bytes[12..16], b"IHDR");
    let be = |k: usize| u32::from_be_bytes(bytes[k..k + 4].try_into().unwrap());
    // Image data follows, and the file ends with an IEND chunk.
    assert!(bytes.windows(4).any(|w| w == b"IDAT"));
    assert_eq!(&bytes[bytes.len() - 8..bytes.len() - 4], b"IEND");
    (be(16), be(20))
}

fn csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// The kernel at rest at `q` (Z2, its singular values), recomputed here.
fn disturbance_matrix(m: &edm_model::Model, ws: &mut Workspace, q: &[f64]) -> Result<(), ()> {
    let zero = vec![0.0; q.len()];
    evaluate(
        m,
        ws,
        JointState {
            q,
            qd: &zero,
            qdd: &zero,
        },
    )
    .map_err(|_| ())
}

/// σmax and σmin of `Z2` at `q`.
fn kernel_2(m: &edm_model::Model, ws: &mut Workspace, q: &[f64]) -> (f64, f64) {
    disturbance_matrix(m, ws, q).unwrap();
    let s = ws.singular_values();
    (s[0], s[s.len() - 1])
}

/// The two-joint map of `model_name` in `dir` (written with `--resolution res`).
pub fn check_map2(dir: &Path, model_name: &str, res: usize, json: &Value) {
    let m = model(model_name);
    let mut ws = Workspace::new(&m);
    assert_eq!(png_size(&dir.join("map.png")), (1100, 900));
    let svg = std::fs::read_to_string(dir.join("map.svg")).unwrap();
    assert!(
        svg.starts_with("<svg") || svg.contains("<svg "),
        "not an SVG"
    );
    assert!(
        svg.contains(&format!("Enhanced Disturbance Map — {model_name}")),
        "the SVG has no title"
    );
    for axis in json["axes"].as_array().unwrap() {
        assert!(
            svg.contains(axis.as_str().unwrap()),
            "the SVG does not name axis {axis}"
        );
    }
    // field.csv: one row per grid node, each σ recomputed by the kernel here.
    let (header, rows) = csv(&dir.join("field.csv"));
    assert_eq!(header[..2], ["ix", "iy"]);
    assert_eq!(header[4..6], ["sigma_max", "sigma_min"]);
    assert_eq!(rows.len(), res * res);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for row in &rows {
        let q = [row[2], row[3]];
        let (smax, smin) = kernel_2(&m, &mut ws, &q);
        assert!(
            (row[4] - smax).abs() <= 1e-9 * smax.max(1e-12),
            "σmax at {q:?}: {} vs {smax}",
            row[4]
        );
        assert!(
            (row[5] - smin).abs() <= 1e-9 * smax.max(1e-12),
            "σmin at {q:?}"
        );
        // The null direction is a unit vector that Z2 shrinks the most: |Z2 n| = σmin.
        let n = [row[6], row[7]];
        let norm = (n[0] * n[0] + n[1] * n[1]).sqrt();
        assert!((norm - 1.0).abs() < 1e-9, "null direction {n:?} at {q:?}");
        disturbance_matrix(&m, &mut ws, &q).unwrap();
        let z2 = ws.z2();
        let image: f64 = (0..3)
            .map(|r| (z2[(r, 0)] * n[0] + z2[(r, 1)] * n[1]).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(
            image <= 1e-9 * smax.max(1e-12) + smin,
            "|Z2 n| = {image} at {q:?}"
        );
        lo = lo.min(row[4]);
        hi = hi.max(row[4]);
    }
    let range = json["sigma_max_range"].as_array().unwrap();
    assert_eq!(
        (range[0].as_f64().unwrap(), range[1].as_f64().unwrap()),
        (lo, hi)
    );
    // lines.csv: the lines and point counts of map.json; each point's σmax is the kernel's.
    let (header, rows) = csv(&dir.join("lines.csv"));
    assert_eq!(header[0], "line");
    let lines = json["lines"].as_array().unwrap();
    assert!(!lines.is_empty());
    for (l, line) in lines.iter().enumerate() {
        let count = rows.iter().filter(|r| r[0] as usize == l).count() as u64;
        assert_eq!(count, line["points"].as_u64().unwrap(), "line {l}");
    }
    assert_eq!(
        rows.len() as u64,
        lines
            .iter()
            .map(|l| l["points"].as_u64().unwrap())
            .sum::<u64>()
    );
    for row in rows.iter().step_by(25) {
        let (smax, _) = kernel_2(&m, &mut ws, &[row[2], row[3]]);
        assert!(
            (row[5] - smax).abs() <= 1e-9 * smax.max(1e-12),
            "line point σmax"
        );
    }
}

/// The three-joint map (surface) of `model_name` in `dir`.
pub fn check_map3(dir: &Path, model_name: &str, res: usize, json: &Value) {
    let m = model(model_name);
    let mut ws = Workspace::new(&m);
    let (_, rows) = csv(&dir.join("field3.csv"));
    assert_eq!(rows.len(), res * res * res);
    for row in rows.iter().step_by(17) {
        disturbance_matrix(&m, &mut ws, &row[3..6]).unwrap();
        let s = ws.singular_values();
        for k in 0..3 {
            assert!(
                (row[6 + k] - s[k]).abs() <= 1e-9 * s[0].max(1e-12),
                "σ{k} at {:?}",
                &row[3..6]
            );
        }
    }
    let surface = &json["surface"];
    let (vertices, triangles) = (
        surface["vertices"].as_u64().unwrap() as usize,
        surface["triangles"].as_u64().unwrap() as usize,
    );
    assert!(vertices > 100 && triangles > 100, "{surface}");
    let obj = std::fs::read_to_string(dir.join("surface.obj")).unwrap();
    let v: Vec<Vec<f64>> = obj
        .lines()
        .filter_map(|l| l.strip_prefix("v "))
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    let f: Vec<Vec<usize>> = obj
        .lines()
        .filter_map(|l| l.strip_prefix("f "))
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!((v.len(), f.len()), (vertices, triangles));
    assert!(
        f.iter().flatten().all(|&i| (1..=vertices).contains(&i)),
        "OBJ indices are 1-based"
    );
    assert!(
        f.iter()
            .all(|t| t.len() == 3 && t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
    );
    // PLY: the same vertices with each one's σmax, which the kernel recomputes.
    let ply = std::fs::read_to_string(dir.join("surface.ply")).unwrap();
    assert!(ply.contains(&format!("element vertex {vertices}\n")));
    assert!(ply.contains(&format!("element face {triangles}\n")));
    let body = ply.split("end_header\n").nth(1).unwrap();
    let vrows: Vec<Vec<f64>> = body
        .lines()
        .take(vertices)
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    for (k, row) in vrows.iter().enumerate().step_by(97) {
        assert_eq!(&row[..3], v[k].as_slice(), "PLY and OBJ vertex {k}");
        disturbance_matrix(&m, &mut ws, &row[..3]).unwrap();
        let smax = ws.singular_values()[0];
        assert!(
            (row[3] - smax).abs() <= 1e-9 * smax.max(1e-12),
            "vertex {k} σmax"
        );
    }
    for view in json["views"].as_array().unwrap() {
        assert_eq!(
            png_size(Path::new(view.as_str().unwrap())),
            (1000, 900),
            "{view}"
        );
    }
}
