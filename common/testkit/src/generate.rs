//! Generated models of any size, written as native TOML and loaded through the real loader.

use std::fmt::Write;

use edm_model::Model;

use crate::random::{rng, symmetric};

/// A generic spatial serial chain of `n` joints on a 1000 kg spacecraft: axes cycle through
/// z, y, x and skewed directions, origins carry small rotations and offsets, every seventh
/// joint is prismatic, inertias are full (with products). Deterministic for a seed.
pub fn spatial_chain_toml(n: usize, seed: u64) -> String {
    let mut r = rng(seed);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "[model]\nname = \"chain{n}\"\nend_effector = \"link{n}\"\n"
    );
    let _ = writeln!(
        s,
        "[[link]]\nname = \"spacecraft\"\nmass_kg = 1000.0\ncom_m = [0.03, -0.02, 0.01]\n\
         inertia_kg_m2 = {{ xx = 500.0, yy = 620.0, zz = 710.0, xy = 5.0, xz = -3.0, yz = 2.0 }}\n"
    );
    for i in 1..=n {
        let m = 2.0 + 3.0 * (1.0 - i as f64 / (n as f64 + 1.0));
        let (a, b, c) = (
            0.05 + 0.01 * symmetric(&mut r, 1.0).abs(),
            0.08 + 0.02 * symmetric(&mut r, 1.0).abs(),
            0.09 + 0.02 * symmetric(&mut r, 1.0).abs(),
        );
        let (xy, xz, yz) = (
            0.002 * symmetric(&mut r, 1.0),
            0.002 * symmetric(&mut r, 1.0),
            0.002 * symmetric(&mut r, 1.0),
        );
        let _ = writeln!(
            s,
            "[[link]]\nname = \"link{i}\"\nmass_kg = {m:?}\ncom_m = [{:?}, {:?}, {:?}]\n\
             inertia_kg_m2 = {{ xx = {a:?}, yy = {b:?}, zz = {c:?}, xy = {xy:?}, xz = {xz:?}, yz = {yz:?} }}\n",
            0.05 * symmetric(&mut r, 1.0),
            0.05 * symmetric(&mut r, 1.0),
            0.15 + 0.05 * symmetric(&mut r, 1.0)
        );
    }
    for i in 1..=n {
        let parent = if i == 1 {
            "spacecraft".to_string()
        } else {
            format!("link{}", i - 1)
        };
        let axis = match i % 4 {
            0 => "[0.0, 0.0, 1.0]".to_string(),
            1 => "[0.0, 1.0, 0.0]".to_string(),
            2 => "[1.0, 0.0, 0.0]".to_string(),
            _ => format!(
                "[{:?}, {:?}, 1.0]",
                0.3 * symmetric(&mut r, 1.0),
                0.3 * symmetric(&mut r, 1.0)
            ),
        };
        let (kind, limits) = if i % 7 == 0 {
            ("prismatic", "position_min = -0.2\nposition_max = 0.2")
        } else {
            ("revolute", "position_min = -3.0\nposition_max = 3.0")
        };
        let xyz = if i == 1 {
            "[0.8, 0.1, 0.6]".to_string()
        } else {
            format!(
                "[{:?}, {:?}, {:?}]",
                0.05 * symmetric(&mut r, 1.0),
                0.05 * symmetric(&mut r, 1.0),
                0.3 + 0.05 * symmetric(&mut r, 1.0)
            )
        };
        let _ = writeln!(
            s,
            "[[joint]]\nname = \"joint{i}\"\ntype = \"{kind}\"\nparent = \"{parent}\"\nchild = \"link{i}\"\n\
             origin_xyz_m = {xyz}\norigin_rpy_rad = [{:?}, {:?}, {:?}]\naxis = {axis}\n{limits}\n",
            0.2 * symmetric(&mut r, 1.0),
            0.2 * symmetric(&mut r, 1.0),
            0.2 * symmetric(&mut r, 1.0)
        );
    }
    s
}

/// [`spatial_chain_toml`] loaded.
pub fn spatial_chain(n: usize, seed: u64) -> Model {
    load(&spatial_chain_toml(n, seed), &format!("chain{n}"))
}

fn load(text: &str, name: &str) -> Model {
    match edm_model::load_toml_str(text, &format!("<generated {name}>")) {
        Ok(out) => out.model,
        Err(e) => panic!("generated model does not load: {e}"),
    }
}
