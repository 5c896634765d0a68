//! The planner's own cost, without a neural network: candidate motions → shift + mirror batch →
//! preprocessing → contact check → scoring by a trivial Rust model, for the paper's 11 lateral
//! candidates and the 121-candidate grid, each also with `--smooth-mm 5`.
//!
//! ```text
//! cargo bench -p regrasp-planner --bench plan
//! ```
//!
//! The model here is an [`FnModel`] (mean of the left input), so what is timed is what the
//! planner adds around any model; `examples/plan_latency.rs` times the TorchScript bridge and
//! the shipped network. Imprints are synthetic (a Gaussian contact on a noisy background) at the
//! default 96 × 128 px sensor, preprocessed as the shipped model's metadata says (background
//! subtraction, 96 × 128 input, 15-px mirror fill).

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use regrasp_planner::{CandidateLayout, FnModel, GraspImprints, ModelSpec, Planner, Policy};
use regrasp_tactile::{BackgroundMode, Preprocess, SensorGeometry};

mod common;
use common::synthetic;

fn bench_plan(c: &mut Criterion) {
    let sensor = SensorGeometry::default();
    let [h, w] = sensor.resolution_px;
    let preprocess = Preprocess::new(
        [h, w],
        vec![0.0; 3],
        vec![0.04; 3],
        BackgroundMode::Subtract,
        15,
    )
    .expect("valid preprocessing");
    let model = FnModel::new(
        ModelSpec::new(preprocess, sensor),
        |left: &[f32], _: &[f32]| (left.iter().sum::<f32>() / left.len() as f32).clamp(0.0, 1.0),
    );
    let (left, right) = (synthetic(h, w, 1, true), synthetic(h, w, 2, true));
    let (bg_left, bg_right) = (synthetic(h, w, 1, false), synthetic(h, w, 2, false));
    let imprints = GraspImprints::new(&left, &right).with_backgrounds(&bg_left, &bg_right);

    let mut group = c.benchmark_group("plan_without_network");
    for layout in [CandidateLayout::Lateral11, CandidateLayout::Grid11x11] {
        let planner = Planner::new(&model, layout.motions()).expect("valid candidates");
        group.throughput(Throughput::Elements(planner.candidates().len() as u64));
        group.bench_function(format!("tactile_{layout}"), |b| {
            b.iter(|| {
                planner
                    .plan(Policy::Tactile, black_box(&imprints))
                    .expect("plan")
            })
        });
        // The same with the candidates ranked by qualities smoothed over the motions.
        let smoothed = Planner::new(&model, layout.motions())
            .and_then(|p| p.with_smoothing(0.005))
            .expect("valid candidates");
        group.bench_function(format!("tactile_{layout}_smooth5mm"), |b| {
            b.iter(|| {
                smoothed
                    .plan(Policy::Tactile, black_box(&imprints))
                    .expect("plan")
            })
        });
    }
    let planner =
        Planner::new(&model, CandidateLayout::Lateral11.motions()).expect("valid candidates");
    group.throughput(Throughput::Elements(1));
    group.bench_function("centroid_lateral", |b| {
        b.iter(|| {
            planner
                .plan(Policy::Centroid, black_box(&imprints))
                .expect("plan")
        })
    });
    group.finish();
}

criterion_group!(benches, bench_plan);
criterion_main!(benches);
