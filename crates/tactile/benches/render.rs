//! Imprint rendering throughput (gap field → RGB) at the default 96 × 128 px.
//!
//! `cargo bench -p regrasp-tactile --bench render`

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use regrasp_tactile::render::{GapField, GelModel, ImprintRenderer};
use regrasp_tactile::SensorGeometry;
use std::hint::black_box;

fn sphere(geometry: &SensorGeometry, radius_m: f64) -> GapField {
    GapField::from_ray_casts(geometry, 1, |p| {
        let r2 = p[0] * p[0] + p[1] * p[1];
        (r2 < radius_m * radius_m).then(|| radius_m - (radius_m * radius_m - r2).sqrt())
    })
    .expect("analytic field")
}

fn flat_half(geometry: &SensorGeometry) -> GapField {
    GapField::from_ray_casts(geometry, 1, |p| (p[0] > 0.0).then_some(0.0)).expect("analytic field")
}

fn bench_render(c: &mut Criterion) {
    let geometry = SensorGeometry::default();
    let renderer = ImprintRenderer::new(GelModel::default(), geometry, 1).expect("valid model");
    let cases = [
        ("sphere_r20mm_30n", sphere(&geometry, 0.02)),
        ("flat_half_pad_30n", flat_half(&geometry)),
        ("no_contact", GapField::no_contact(&geometry)),
    ];
    let mut group = c.benchmark_group("imprint_render_96x128");
    group.throughput(Throughput::Elements(1));
    for (name, gap) in &cases {
        let mut frame_seed = 0u64;
        group.bench_function(*name, |b| {
            b.iter(|| {
                frame_seed += 1;
                black_box(
                    renderer
                        .render(black_box(gap), 30.0, frame_seed)
                        .expect("render"),
                )
            })
        });
    }
    let gap = &cases[0].1;
    group.bench_function("one_call_gel_model_render_sphere", |b| {
        let model = GelModel::default();
        b.iter(|| {
            black_box(
                model
                    .render(black_box(gap), &geometry, 30.0, 7)
                    .expect("render"),
            )
        })
    });
    group.bench_function("ray_cast_gap_field_stride1", |b| {
        b.iter(|| black_box(sphere(&geometry, black_box(0.02))))
    });
    group.finish();
}

criterion_group!(benches, bench_render);
criterion_main!(benches);
