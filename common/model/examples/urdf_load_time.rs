//! Times loading a generated URDF chain (parse + build), to show that loading is linear in
//! the file size. Run in release:
//! `cargo run --release -p edm-model --example urdf_load_time -- 1000 5000 10000 100000`
//! (links per chain; every 11th joint revolute, the rest fixed). A chain beyond
//! `edm_model::MAX_LINKS` is refused after the parse; the time to refuse it is printed too.

use std::time::Instant;

fn chain(links: usize) -> String {
    let inertial = r#"<inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>"#;
    let mut s = format!(
        "<robot name=\"chain\">\n<link name=\"l0\">{inertial}<visual><geometry><mesh filename=\"package://m.dae\"/></geometry></visual></link>\n"
    );
    for i in 1..links {
        let kind = if i % 11 == 0 || i == 1 {
            "revolute"
        } else {
            "fixed"
        };
        s += &format!(
            "<link name=\"l{i}\">{inertial}<visual><geometry><mesh filename=\"package://m.dae\"/></geometry></visual></link>\n<joint name=\"j{i}\" type=\"{kind}\"><parent link=\"l{}\"/><child link=\"l{i}\"/><origin xyz=\"1 0 0\" rpy=\"0 0 0.1\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n",
            i - 1
        );
    }
    s + "</robot>\n"
}

fn main() {
    let sizes: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let sizes = if sizes.is_empty() {
        vec![1_000, 5_000, 10_000, 20_000, 100_000]
    } else {
        sizes
    };
    for n in sizes {
        let text = chain(n);
        let start = Instant::now();
        let result = edm_model::load_urdf_str(&text, "chain.urdf");
        let seconds = start.elapsed().as_secs_f64();
        let outcome = match result {
            Ok(out) => format!("loaded, {} joints", out.model.dof()),
            Err(e) => format!("refused: {e}"),
        };
        println!(
            "{n:>7} links, {:>6.1} MB: {:>8.3} ms  {outcome}",
            text.len() as f64 / 1e6,
            seconds * 1e3
        );
    }
}
