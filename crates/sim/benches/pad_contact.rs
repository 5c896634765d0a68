//! Cost of the soft pad contact per physics step.
//!
//! ```text
//! cargo bench -p regrasp-sim --bench pad_contact
//! ```
//!
//! * `solve_patch`: one pad's pressure field over the built-in 24 × 32 mm gel face at 1 mm cells from a
//!   cached gap field (what a step costs when the pad's normal force changed by over 2 %).
//! * `cast_face_{box,cylinder}`: the face's gap field ray cast every 2nd cell (what a step costs
//!   when the object moved across the face or turned).
//! * `hold_step_{soft,rigid}`: one step of the cell holding metal_bar squeezed at 30 N in the air
//!   (the whole step: contacts, joints, the soft model's bookkeeping).

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use rapier3d::math::{Pose, Vector};
use rapier3d::prelude::SharedShape;
use regrasp_sim::cell::{Cell, CellConfig, FingerCommand};
use regrasp_sim::episode::gap_field_in_pad;
use regrasp_sim::objects::ObjectLibrary;
use regrasp_sim::pad_contact::{PadContactModel, PadFace, PressurePatch};
use regrasp_sim::record::HandPose;
use regrasp_tactile::render::GelModel;

fn bench_pad_contact(c: &mut Criterion) {
    let gel = GelModel::default();
    let face = PadFace::centred([0.024, 0.032], 0.001).expect("face");
    let mut group = c.benchmark_group("pad_contact");
    // A box face pressed flat against the gel 0.1 mm deep, and a cylinder lying across it.
    let shapes = [
        ("box", SharedShape::cuboid(0.05, 0.05, 0.01), 0.0099_f32),
        ("cylinder", SharedShape::cylinder(0.05, 0.02), 0.0199),
    ];
    for (name, shape, depth) in &shapes {
        let pad_from_shape = Pose::from_translation(Vector::new(0.0, 0.0, *depth));
        group.bench_function(format!("cast_face_{name}"), |b| {
            b.iter(|| {
                gap_field_in_pad(
                    shape.as_ref(),
                    black_box(&pad_from_shape),
                    face.geometry(),
                    [0.0, 0.0],
                    2,
                    gel.thickness_m,
                )
                .expect("gap field")
            })
        });
    }
    let gap = gap_field_in_pad(
        shapes[1].1.as_ref(),
        &Pose::from_translation(Vector::new(0.0, 0.0, shapes[1].2)),
        face.geometry(),
        [0.0, 0.0],
        2,
        gel.thickness_m,
    )
    .expect("gap field");
    group.bench_function("solve_patch", |b| {
        b.iter(|| PressurePatch::solve(&gel, &face, black_box(&gap), 30.0).expect("solve"))
    });
    let library = ObjectLibrary::builtin().expect("objects");
    let bar = library.get("metal_bar").expect("metal_bar");
    for model in [PadContactModel::Soft, PadContactModel::Rigid] {
        let mut cfg = CellConfig::builtin().expect("cell");
        cfg.pad_contact = model;
        let hand = HandPose {
            position_m: [0.0, 0.0, 0.3],
            yaw_rad: std::f64::consts::FRAC_PI_2,
        };
        let mut cell = Cell::new(&cfg, hand).expect("cell");
        cell.add_object(bar, Pose::from_translation(Vector::new(0.0, 0.0, 0.3)));
        // Close with gravity off (the open fingers take longer to close than the bar takes to
        // fall out of them: until session 26 this bench stepped a bar lying in the bin), then
        // hold it against gravity.
        let gravity = cell.world.gravity;
        cell.world.gravity = Vector::ZERO;
        cell.command_fingers(FingerCommand::Squeeze(30.0));
        cell.run_for(0.5);
        cell.world.gravity = gravity;
        cell.run_for(0.5);
        let z_m = cell.object_com_m().expect("object")[2];
        assert!(
            (z_m - 0.3).abs() < 0.005 && cell.object_touches_gripper(),
            "{}: the bar is not held (z = {z_m} m)",
            model.name()
        );
        group.bench_function(format!("hold_step_{}", model.name()), |b| {
            b.iter(|| cell.step())
        });
    }
    group.finish();
}

criterion_group!(benches, bench_pad_contact);
criterion_main!(benches);
