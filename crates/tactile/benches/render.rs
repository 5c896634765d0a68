//! Imprint rendering throughput (gap field → RGB) at the default 96 × 128 px.
//!
//! ```text
//! cargo bench -p regrasp-tactile --bench render
//! ```
//!
//! Two groups: `imprint_render_96x128` measures wall-clock time; `imprint_render_96x128_cpu`
//! measures the benchmark thread's CPU time (`CLOCK_THREAD_CPUTIME_ID`), which is the "per core"
//! figure and does not count time the thread spent descheduled on a shared machine.

use criterion::measurement::{Measurement, ValueFormatter, WallTime};
use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion, Throughput};
use regrasp_tactile::render::{GapField, GelModel, ImprintRenderer};
use regrasp_tactile::SensorGeometry;
use std::hint::black_box;

/// CPU time of the calling thread, in nanoseconds.
struct ThreadCpuTime;

fn thread_cpu_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; the clock id is a constant the kernel knows.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID) failed");
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

static WALL_TIME: WallTime = WallTime;

impl Measurement for ThreadCpuTime {
    type Intermediate = u64;
    type Value = u64;
    fn start(&self) -> u64 {
        thread_cpu_ns()
    }
    fn end(&self, start: u64) -> u64 {
        thread_cpu_ns() - start
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, value: &u64) -> f64 {
        *value as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        // Nanoseconds, formatted like durations.
        WALL_TIME.formatter()
    }
}

fn sphere(geometry: &SensorGeometry, radius_m: f64) -> GapField {
    GapField::from_ray_casts(geometry, 1, |p| {
        let r2 = p[0] * p[0] + p[1] * p[1];
        (r2 < radius_m * radius_m).then(|| radius_m - (radius_m * radius_m - r2).sqrt())
    })
    .expect("analytic field")
}

fn cylinder(geometry: &SensorGeometry, radius_m: f64) -> GapField {
    GapField::from_ray_casts(geometry, 1, |p| {
        (p[1].abs() < radius_m).then(|| radius_m - (radius_m * radius_m - p[1] * p[1]).sqrt())
    })
    .expect("analytic field")
}

fn flat_half(geometry: &SensorGeometry) -> GapField {
    GapField::from_ray_casts(geometry, 1, |p| (p[0] > 0.0).then_some(0.0)).expect("analytic field")
}

fn render_cases<M: Measurement>(group: &mut BenchmarkGroup<'_, M>) {
    let geometry = SensorGeometry::default();
    let renderer = ImprintRenderer::new(GelModel::default(), geometry, 1).expect("valid model");
    let cases = [
        ("sphere_r20mm_30n", sphere(&geometry, 0.02)),
        ("cylinder_r15mm_30n", cylinder(&geometry, 0.015)),
        ("flat_half_pad_30n", flat_half(&geometry)),
        ("no_contact", GapField::no_contact(&geometry)),
    ];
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
    // The same sphere on a bare gel (no printed weave, `render::skin`): the skin's cost.
    let bare = ImprintRenderer::new(
        GelModel {
            skin_relief_m: 0.0,
            ..GelModel::default()
        },
        geometry,
        1,
    )
    .expect("valid model");
    let mut frame_seed = 0u64;
    group.bench_function("sphere_r20mm_30n_bare_gel", |b| {
        b.iter(|| {
            frame_seed += 1;
            black_box(
                bare.render(black_box(&cases[0].1), 30.0, frame_seed)
                    .expect("render"),
            )
        })
    });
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
}

fn bench_wall(c: &mut Criterion) {
    let mut group = c.benchmark_group("imprint_render_96x128");
    render_cases(&mut group);
    group.finish();
}

fn bench_cpu(c: &mut Criterion<ThreadCpuTime>) {
    let mut group = c.benchmark_group("imprint_render_96x128_cpu");
    render_cases(&mut group);
    group.finish();
}

criterion_group!(wall, bench_wall);
criterion_group! {
    name = cpu;
    config = Criterion::default().with_measurement(ThreadCpuTime);
    targets = bench_cpu
}
criterion_main!(wall, cpu);
