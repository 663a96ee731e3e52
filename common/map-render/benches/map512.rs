//! A 512×512 two-joint map of the Table 1 arm: σmax field, the evenly spaced family of
//! zero-disturbance lines, and the PNG rendering (in memory), together and apart.

use criterion::{Criterion, criterion_group, criterion_main};
use edm_lines::{MapSlice, TraceOptions};
use edm_map::{FamilyOptions, NoProgress, compute_field2, trace_family};
use edm_map_render::render::{AxisUnit, MapPicture, color_scale, render_rgb};

fn bench(c: &mut Criterion) {
    let model = edm_testkit::shipped_model("table1_two_link");
    let slice = MapSlice::within_limits(&model, &[0, 1], vec![0.0; 2], std::f64::consts::PI)
        .expect("slice");
    let mut g = c.benchmark_group("map512");
    g.sample_size(10);
    g.bench_function("field_lines_render", |b| {
        b.iter(|| {
            let field = compute_field2(&model, &slice, 512, 512, &NoProgress).expect("field");
            let lines = trace_family(
                &model,
                &slice,
                FamilyOptions::default(),
                TraceOptions::for_slice(&slice),
                None,
                &NoProgress,
            )
            .expect("lines");
            let pic = MapPicture {
                field: &field,
                lines: &lines,
                paths: &[],
                markers: &[],
                title: "bench",
                axis_names: ["joint1", "joint2"],
                axis_units: [AxisUnit::Degrees; 2],
                scale: color_scale(&field),
            };
            render_rgb(&pic, (1100, 900)).expect("render")
        })
    });
    g.bench_function("field_only", |b| {
        b.iter(|| compute_field2(&model, &slice, 512, 512, &NoProgress).expect("field"))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
