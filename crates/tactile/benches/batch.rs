//! Criterion benches of the candidate batch kernel at 11 and 121 candidates, 224×224×3 per pad
//! (output 224×224), against a plain copy of the same output bytes.
//!
//! `RAYON_NUM_THREADS=1 cargo bench -p regrasp-tactile --bench batch` for the one-core figures.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use regrasp_tactile::{
    BackgroundMode, CandidateBatch, Image, PadImages, Preprocess, SensorGeometry,
};
use std::hint::black_box;

fn image(seed: u32) -> Image {
    let data = (0..224 * 224 * 3)
        .map(|i: u32| (i.wrapping_mul(2_654_435_761).wrapping_add(seed) >> 24) as u8)
        .collect();
    Image::from_vec(224, 224, 3, data).unwrap()
}

/// `n` motions on a grid up to ±8 mm (±56 px on a 224 px / 32 mm pad).
fn motions(n: usize) -> Vec<[f64; 2]> {
    (0..n)
        .map(|k| {
            let t = k as f64 / n.max(2) as f64 - 0.5;
            [0.016 * t, 0.008 * ((k % 3) as f64 - 1.0)]
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let geometry = SensorGeometry::new([224, 224], [0.032, 0.032]).unwrap();
    let (left, right) = (image(1), image(2));
    let (bg_l, bg_r) = (image(3), image(4));
    let pads = PadImages {
        left: left.view(),
        right: right.view(),
    };
    let bgs = PadImages {
        left: bg_l.view(),
        right: bg_r.view(),
    };
    let mean = vec![0.485, 0.456, 0.406];
    let std = vec![0.229, 0.224, 0.225];
    let plain = Preprocess::new(
        [224, 224],
        mean.clone(),
        std.clone(),
        BackgroundMode::None,
        15,
    )
    .unwrap();
    let subtract = Preprocess::new([224, 224], mean, std, BackgroundMode::Subtract, 15).unwrap();
    let mut group = c.benchmark_group("candidate_batch_224");
    for n in [11usize, 121] {
        let m = motions(n);
        let batch = CandidateBatch::new(&geometry, &plain, pads, None).unwrap();
        let mut out = vec![0.0f32; batch.output_len(n)];
        group.throughput(Throughput::Bytes((out.len() * 4) as u64));
        group.bench_with_input(BenchmarkId::new("no_background", n), &n, |b, _| {
            b.iter(|| {
                CandidateBatch::new(&geometry, &plain, pads, None)
                    .unwrap()
                    .write_into(black_box(&m), &mut out)
                    .unwrap()
            })
        });
        group.bench_with_input(BenchmarkId::new("background", n), &n, |b, _| {
            b.iter(|| {
                CandidateBatch::new(&geometry, &subtract, pads, Some(bgs))
                    .unwrap()
                    .write_into(black_box(&m), &mut out)
                    .unwrap()
            })
        });
        group.bench_with_input(BenchmarkId::new("prepared_no_background", n), &n, |b, _| {
            b.iter(|| batch.write_into(black_box(&m), &mut out).unwrap())
        });
        group.bench_with_input(BenchmarkId::new("prepared_allocating", n), &n, |b, _| {
            b.iter(|| batch.write(black_box(&m)).unwrap())
        });
        let src = vec![1.0f32; out.len()];
        group.bench_with_input(BenchmarkId::new("copy_output_bytes", n), &n, |b, _| {
            b.iter(|| out.copy_from_slice(black_box(&src)))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
