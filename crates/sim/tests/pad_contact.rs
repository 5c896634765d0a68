//! The soft pad contact against physics: slip torques and forces measured in the simulated cell
//! (gravity off, an object squeezed between the pads, a slow load ramp) against the analytic
//! soft-finger limits of the pressure field the model computed, and the model's patches against
//! closed-form patches.

use std::f64::consts::PI;
use std::path::Path;

use rapier3d::math::{Pose, Vector};
use regrasp_sim::cell::{Cell, CellConfig, FingerCommand};
use regrasp_sim::objects::ObjectSpec;
use regrasp_sim::pad_contact::{PadContactModel, PadFace, PressurePatch};
use regrasp_sim::record::{HandPose, ObjectSet};
use regrasp_tactile::render::{GapField, GelModel};

/// Hand pose of every trial: 0.4 m above the bin, hand axes = world axes (x closes, y lateral).
const HAND: HandPose = HandPose {
    position_m: [0.0, 0.0, 0.4],
    yaw_rad: 0.0,
};

/// Half the pad's lateral extent (the gel face is 32 mm along y_hand), metres.
const PAD_HALF_WIDTH_M: f64 = 0.016;

/// Friction of the test objects; with the gel's 2.0, μ = 0.7 (metal_bar's).
const OBJECT_FRICTION: f64 = 0.35;

fn object(name: &str, geometry: &str, rpy: &str, mass_kg: f64) -> ObjectSpec {
    let urdf = format!(
        r#"<?xml version="1.0"?>
<robot name="{name}"><link name="{name}">
  <inertial><origin xyz="0 0 0"/><mass value="{mass_kg}"/>
    <inertia ixx="2e-4" ixy="0" ixz="0" iyy="2e-4" iyz="0" izz="2e-4"/></inertial>
  <collision><origin xyz="0 0 0" rpy="{rpy}"/><geometry>{geometry}</geometry></collision>
</link></robot>"#
    );
    ObjectSpec::from_urdf_str(
        &urdf,
        Path::new(name),
        Path::new("."),
        ObjectSet::User,
        OBJECT_FRICTION,
    )
    .unwrap()
}

/// A 26 × 200 × 20 mm bar (thickness along the closing axis, long along y_hand), 255 g.
fn bar() -> ObjectSpec {
    object("bar", r#"<box size="0.026 0.2 0.02"/>"#, "0 0 0", 0.255)
}

/// A cylinder of radius 12 mm and length 26 mm whose caps face the pads.
fn puck() -> ObjectSpec {
    object(
        "puck",
        r#"<cylinder radius="0.012" length="0.026"/>"#,
        "0 1.5707963 0",
        0.1,
    )
}

/// A cell with `pad` contact, gravity off, `object` centred `lateral_m` along y_hand from the
/// pads' centre and squeezed with `force_n` until at rest.
fn squeezed(
    pad: PadContactModel,
    object: &ObjectSpec,
    lateral_m: f64,
    force_n: f64,
) -> (Cell, CellConfig) {
    let mut cfg = CellConfig::builtin().unwrap();
    cfg.pad_contact = pad;
    cfg.grip_force_n = force_n;
    let mut cell = Cell::new(&cfg, HAND).unwrap();
    cell.world.gravity = Vector::ZERO;
    cell.run_for(0.05);
    let p = HAND.position_m;
    cell.add_object(
        object,
        Pose::from_translation(Vector::new(
            p[0] as f32,
            (p[1] + lateral_m) as f32,
            p[2] as f32,
        )),
    );
    cell.command_fingers(FingerCommand::Squeeze(force_n));
    cell.run_for(0.6);
    (cell, cfg)
}

/// Soft-finger limits of both pads now: `(Σ μ·N, Σ μ·Σ p·A·|r − c|)`.
fn limits(cell: &Cell) -> (f64, f64) {
    let mu = cell.pad_friction_coefficient().unwrap();
    let mut out = (0.0, 0.0);
    for k in 0..2 {
        let patch = cell.pad_patch(k).expect("both pads in contact");
        out.0 += patch.sliding_limit_n(mu);
        out.1 += patch.torsion_limit_n_m(mu);
    }
    out
}

/// Ramps an external torque about the closing axis (plus a constant force along z_hand) on the
/// object at `rate` N·m/s until it has turned 1° about that axis relative to the hand; returns
/// the torque at slip onset: the last moment before it turned so far at which the object was
/// still turning slower than 2 mrad/s (the zero-speed intercept; a load moving from one pad to
/// the other gives a brief spin that stops again, and the model has no tangential compliance,
/// so the object does not creep before it slips).
fn slip_torque(cell: &mut Cell, rate_n_m_s: f64, force_z_n: f64, max_n_m: f64) -> f64 {
    let (body, _) = cell.object_handles().unwrap();
    let start = *cell.world.bodies[body].rotation();
    let dt = cell.config().dt_s;
    let (mut t, mut onset) = (0.0, 0.0);
    loop {
        t += dt;
        let tau = rate_n_m_s * t;
        assert!(tau < max_n_m, "no slip up to {max_n_m} N m");
        let rb = cell.world.bodies.get_mut(body).unwrap();
        rb.reset_torques(true);
        rb.reset_forces(true);
        rb.add_torque(Vector::new(tau as f32, 0.0, 0.0), true);
        rb.add_force(Vector::new(0.0, 0.0, force_z_n as f32), true);
        cell.step();
        let rb = &cell.world.bodies[body];
        if rb.angvel().x.abs() < 0.002 {
            onset = tau;
        }
        let turned = (start.inverse() * *rb.rotation()).to_scaled_axis().x.abs();
        if turned > 1f32.to_radians() {
            return onset;
        }
    }
}

fn assert_within(measured: f64, expected: f64, tol: f64, what: &str) {
    let rel = (measured - expected).abs() / expected;
    assert!(
        rel <= tol,
        "{what}: measured {measured:.4}, analytic {expected:.4} ({:+.1} %)",
        100.0 * (measured / expected - 1.0)
    );
}

#[test]
fn torque_ramp_slips_at_the_pressure_field_limit_on_a_box_and_a_cylinder() {
    // (object, lateral offset of its centre): full pad, and partial overlaps at the bar's end.
    let cases: Vec<(&str, ObjectSpec, f64)> = vec![
        ("bar, full pad", bar(), 0.0),
        (
            "bar, 12 mm on its end",
            bar(),
            -(0.1 + PAD_HALF_WIDTH_M - 0.012),
        ),
        (
            "bar, 6 mm on its end",
            bar(),
            -(0.1 + PAD_HALF_WIDTH_M - 0.006),
        ),
        (
            "bar, 3 mm on its end",
            bar(),
            -(0.1 + PAD_HALF_WIDTH_M - 0.003),
        ),
        ("cylinder cap, centred", puck(), 0.0),
        ("cylinder cap, half on", puck(), PAD_HALF_WIDTH_M),
    ];
    // Regression: a cylinder's cap keeps a fifth manifold point outside the solver whose stale
    // impulse `total_impulse` summed (one pad read 6.9 N of a 5 N squeeze, and the limit with it).
    for force_n in [5.0, 15.0, 30.0, 40.0] {
        for (name, obj, lateral) in &cases {
            let (mut cell, _) = squeezed(PadContactModel::Soft, obj, *lateral, force_n);
            let (_, tau_max) = limits(&cell);
            let measured = slip_torque(&mut cell, tau_max, 0.0, 3.0 * tau_max);
            eprintln!("{name} at {force_n} N: slip {measured:.4} N m, limit {tau_max:.4} N m");
            assert_within(measured, tau_max, 0.10, &format!("{name} at {force_n} N"));
            // The bar's flat face presses uniformly: the limit is the closed form of a uniform
            // 20 mm tall rectangle as wide as the overlap (the facts note's and Drake's
            // 0.461 N m for the full pad and 0.215 N m for 3 mm at 30 N).
            if let Some(width_m) = bar_overlap_m(name) {
                let uniform = 0.7 * force_n * 2.0 * mean_lever_m(width_m, 0.020);
                assert_within(
                    tau_max,
                    uniform,
                    0.05,
                    &format!("{name} vs uniform rectangle"),
                );
            }
        }
    }
}

/// The overlap of the bar's face with the pad in a named case, metres.
fn bar_overlap_m(case: &str) -> Option<f64> {
    if !case.starts_with("bar") {
        return None;
    }
    if case.contains("full") {
        return Some(2.0 * PAD_HALF_WIDTH_M);
    }
    let mm: f64 = case.split(' ').nth(1)?.parse().ok()?;
    Some(mm * 1e-3)
}

/// Mean distance from the centre of a uniform `w × h` rectangle, by a 400 × 400 midpoint sum.
fn mean_lever_m(w_m: f64, h_m: f64) -> f64 {
    let n = 400;
    let mut sum = 0.0;
    for i in 0..n {
        for j in 0..n {
            let x = ((i as f64 + 0.5) / n as f64 - 0.5) * w_m;
            let y = ((j as f64 + 0.5) / n as f64 - 0.5) * h_m;
            sum += (x * x + y * y).sqrt();
        }
    }
    sum / (n * n) as f64
}

#[test]
fn rigid_pads_resist_about_twice_the_soft_torque_on_the_full_bar() {
    let (mut soft, _) = squeezed(PadContactModel::Soft, &bar(), 0.0, 30.0);
    let (_, tau_soft) = limits(&soft);
    let measured_soft = slip_torque(&mut soft, 1.0, 0.0, 3.0);
    let (mut rigid, _) = squeezed(PadContactModel::Rigid, &bar(), 0.0, 30.0);
    let measured_rigid = slip_torque(&mut rigid, 1.0, 0.0, 3.0);
    eprintln!(
        "full bar: soft {measured_soft:.3} (limit {tau_soft:.3}), rigid {measured_rigid:.3} N m"
    );
    assert!(measured_rigid > 1.6 * measured_soft);
}

#[test]
fn combined_force_and_torque_slip_on_the_limit_ellipse() {
    for fraction in [0.0f64, 0.3, 0.6, 0.8] {
        let (mut cell, _) = squeezed(PadContactModel::Soft, &bar(), 0.0, 30.0);
        let (slide, tau_max) = limits(&cell);
        let expected = tau_max * (1.0 - fraction * fraction).sqrt();
        let measured = slip_torque(&mut cell, tau_max, fraction * slide, 3.0 * tau_max);
        eprintln!(
            "force {:.0} % of μN: slip {measured:.4}, ellipse {expected:.4}",
            fraction * 100.0
        );
        assert_within(
            measured,
            expected,
            0.10,
            &format!("force at {fraction} of μN"),
        );
    }
}

#[test]
fn sliding_force_slips_at_mu_n() {
    let (mut cell, _) = squeezed(PadContactModel::Soft, &bar(), 0.0, 30.0);
    let (slide, _) = limits(&cell);
    let (body, _) = cell.object_handles().unwrap();
    let z0 = cell.world.bodies[body].translation().z;
    let dt = cell.config().dt_s;
    let rate = slide / 0.5;
    let mut t = 0.0;
    let measured = loop {
        t += dt;
        let f = rate * t;
        assert!(f < 3.0 * slide, "no slip");
        let rb = cell.world.bodies.get_mut(body).unwrap();
        rb.reset_forces(true);
        rb.add_force(Vector::new(0.0, 0.0, -f as f32), true);
        cell.step();
        if z0 - cell.world.bodies[body].translation().z > 0.0005 {
            break f;
        }
    };
    eprintln!("sliding: slip at {measured:.2} N, μN {slide:.2} N");
    assert_within(measured, slide, 0.10, "sliding");
}

/// Face of the built-in pad at 0.5 mm cells.
fn face() -> PadFace {
    PadFace::centred([0.024, 0.032], 0.0005).unwrap()
}

#[test]
fn analytic_patches_uniform_rectangle_uniform_disc_and_hertzian_disc() {
    let face = face();
    let mu = 0.7;
    let n = 30.0;
    // Uniform band of length L = 24 mm and 2 mm width: μ N L / 4 for a thin band.
    let band: Vec<f64> = (0..face.cells())
        .map(|i| f64::from(face.cell_in_pad_m(i)[0].abs() < 0.001))
        .collect();
    let p = PressurePatch::from_pressure(&face, &band, n).unwrap();
    assert_within(
        p.torsion_limit_n_m(mu),
        mu * n * 0.024 / 4.0,
        0.01,
        "uniform band",
    );
    // Uniform disc of radius a: 2/3 μ N a; Hertzian disc: 3π/16 μ N a.
    let a = 0.010;
    let r = |i: usize| {
        let [x, y] = face.cell_in_pad_m(i);
        (x * x + y * y).sqrt()
    };
    let disc: Vec<f64> = (0..face.cells()).map(|i| f64::from(r(i) < a)).collect();
    let p = PressurePatch::from_pressure(&face, &disc, n).unwrap();
    assert_within(
        p.torsion_limit_n_m(mu),
        2.0 / 3.0 * mu * n * a,
        0.01,
        "uniform disc",
    );
    let hertz: Vec<f64> = (0..face.cells())
        .map(|i| (1.0 - (r(i) / a).powi(2)).max(0.0).sqrt())
        .collect();
    let p = PressurePatch::from_pressure(&face, &hertz, n).unwrap();
    assert_within(
        p.torsion_limit_n_m(mu),
        3.0 * PI / 16.0 * mu * n * a,
        0.01,
        "Hertzian disc",
    );
}

#[test]
fn sphere_contact_radius_and_torsion_grow_as_powers_of_the_force() {
    // A sphere of radius 20 mm pressed into the gel: the Winkler layer gives a ~ N^γ with γ = 1/4
    // for a linear layer, a little less with the stiffening; torsion ~ N^(γ+1).
    let face = face();
    let gel = GelModel::default();
    let radius_m: f64 = 0.02;
    let gap = GapField::from_ray_casts(face.geometry(), 1, |p| {
        let r2 = p[0] * p[0] + p[1] * p[1];
        (r2 < radius_m * radius_m).then(|| radius_m - (radius_m * radius_m - r2).sqrt())
    })
    .unwrap();
    let forces = [5.0, 10.0, 20.0, 40.0];
    let patches: Vec<PressurePatch> = forces
        .iter()
        .map(|&n| PressurePatch::solve(&gel, &face, &gap, n).unwrap().unwrap())
        .collect();
    let slope = |y: &dyn Fn(&PressurePatch) -> f64| {
        let (x0, x1) = (forces[0].ln(), forces[3].ln());
        (y(&patches[3]).ln() - y(&patches[0]).ln()) / (x1 - x0)
    };
    let gamma = slope(&|p| p.equivalent_radius_m());
    let torsion_exponent = slope(&|p| p.torsion_limit_n_m(1.0));
    eprintln!("sphere: gamma {gamma:.3}, torsion exponent {torsion_exponent:.3}");
    assert!((0.0..=1.0 / 3.0).contains(&gamma), "gamma {gamma}");
    assert!(
        (torsion_exponent - (gamma + 1.0)).abs() < 0.05,
        "{torsion_exponent} vs {gamma} + 1"
    );
}

#[test]
fn sphere_in_the_cell_gets_its_torsional_friction() {
    // One rapier contact point, which rapier's twist term cannot use: the soft model still
    // gives the sphere the torsion of its pressure patch.
    let ball = object("ball", r#"<sphere radius="0.02"/>"#, "0 0 0", 0.1);
    let (mut cell, _) = squeezed(PadContactModel::Soft, &ball, 0.0, 30.0);
    let (_, tau_max) = limits(&cell);
    let measured = slip_torque(&mut cell, tau_max, 0.0, 3.0 * tau_max);
    eprintln!("sphere: slip {measured:.4}, limit {tau_max:.4} N m");
    assert_within(measured, tau_max, 0.10, "sphere in the cell");
}

#[test]
fn an_episode_grasp_holds_the_object_by_the_soft_friction() {
    // Regression: a gap field cast while the pads were still open (every cell out of reach) was
    // kept through the approach, so the soft friction never engaged and rapier's stayed on.
    let cfg = CellConfig::builtin().unwrap();
    let library = regrasp_sim::objects::ObjectLibrary::builtin().unwrap();
    let object = library.get("metal_bar").unwrap();
    let mut episode = regrasp_sim::episode::Episode::new(&cfg, object, 1, 0).unwrap();
    episode.grasp_initial().unwrap();
    let cell = episode.cell();
    assert!(cell.pad_patch(0).is_some() && cell.pad_patch(1).is_some());
    let (slide, twist) = limits(cell);
    // The limits in force: on the limit surface's scale of the full ones (the grasp's own loads
    // use some of them), never zero, never more.
    let (_, applied) = cell.pad_friction().unwrap();
    for (a, full) in applied.iter().zip([slide, slide, twist]) {
        assert!(
            *a > 0.04 * full && *a <= full * 1.0001,
            "{applied:?} vs {slide}, {twist}"
        );
    }
}

#[test]
fn the_cell_record_names_the_pad_contact_and_older_records_read_as_rigid() {
    let cfg = CellConfig::builtin().unwrap();
    let library = regrasp_sim::objects::ObjectLibrary::builtin().unwrap();
    let object = library.get("metal_bar").unwrap();
    let soft = regrasp_sim::episode::Episode::new(&cfg, object, 1, 0)
        .unwrap()
        .cell_calibration();
    assert_eq!(soft.pad_contact, PadContactModel::Soft);
    let json = serde_json::to_value(soft).unwrap();
    assert_eq!(json["pad_contact"], "soft", "{json}");
    // Rigid records leave the field out, as every record written before it existed.
    let mut rigid_cfg = cfg.clone();
    rigid_cfg.pad_contact = PadContactModel::Rigid;
    let rigid = regrasp_sim::episode::Episode::new(&rigid_cfg, object, 1, 0)
        .unwrap()
        .cell_calibration();
    let json = serde_json::to_value(rigid).unwrap();
    assert!(json.get("pad_contact").is_none(), "{json}");
    let mut older = serde_json::to_value(soft).unwrap();
    older.as_object_mut().unwrap().remove("pad_contact");
    let read: regrasp_sim::record::CellCalibration = serde_json::from_value(older).unwrap();
    assert_eq!(read.pad_contact, PadContactModel::Rigid);
    assert_eq!(read, rigid);
}

#[test]
fn the_cell_record_names_the_gel_skin_and_older_records_read_as_bare() {
    let cfg = CellConfig::builtin().unwrap();
    let library = regrasp_sim::objects::ObjectLibrary::builtin().unwrap();
    let object = library.get("metal_bar").unwrap();
    let fabric = regrasp_sim::episode::Episode::new(&cfg, object, 1, 0)
        .unwrap()
        .cell_calibration();
    assert_eq!(fabric.skin_relief_m, Some(cfg.gel.skin_relief_m));
    let mut bare_cfg = cfg.clone();
    bare_cfg.gel.skin_relief_m = 0.0;
    let bare = regrasp_sim::episode::Episode::new(&bare_cfg, object, 1, 0)
        .unwrap()
        .cell_calibration();
    let json = serde_json::to_value(bare).unwrap();
    assert!(json.get("skin_relief_m").is_none(), "{json}");
    let mut older = serde_json::to_value(fabric).unwrap();
    older.as_object_mut().unwrap().remove("skin_relief_m");
    let read: regrasp_sim::record::CellCalibration = serde_json::from_value(older).unwrap();
    assert_eq!(read, bare);
}

/// Regression: an object of several shapes under a pad gives the pair several manifolds, which
/// rapier clusters and solves as clusters, leaving the plain manifolds without solver contacts.
/// The pads' normal force read from the plain manifolds was 0 N under a 30 N squeeze (a blank
/// imprint and no soft friction for every compound grasp, 43 % of the training objects' border
/// failures); it must read the squeeze in both pad models, and the soft pads get their patch.
#[test]
fn compound_object_under_a_pad_carries_the_squeeze() {
    let urdf = r#"<?xml version="1.0"?>
<robot name="two_halves"><link name="two_halves">
  <inertial><origin xyz="0 0 0"/><mass value="0.25"/>
    <inertia ixx="2e-4" ixy="0" ixz="0" iyy="2e-4" iyz="0" izz="2e-4"/></inertial>
  <collision><origin xyz="0 -0.05 0"/><geometry><box size="0.026 0.1 0.02"/></geometry></collision>
  <collision><origin xyz="0 0.05 0"/><geometry><box size="0.026 0.1 0.02"/></geometry></collision>
</link></robot>"#;
    let halves = ObjectSpec::from_urdf_str(
        urdf,
        Path::new("two_halves"),
        Path::new("."),
        ObjectSet::User,
        OBJECT_FRICTION,
    )
    .unwrap();
    for model in [PadContactModel::Soft, PadContactModel::Rigid] {
        // The seam between the halves under the pads' centres: both shapes touch each pad.
        let (cell, _) = squeezed(model, &halves, 0.0, 30.0);
        let forces_n = cell.pad_normal_forces_n();
        eprintln!("{} pads, two halves: {forces_n:?} N", model.name());
        for f in forces_n {
            assert_within(f, 30.0, 0.05, &format!("{} pad force", model.name()));
        }
        if model == PadContactModel::Soft {
            let (_, tau_max) = limits(&cell);
            assert!(
                tau_max > 0.3,
                "soft torsion limit {tau_max} N m on the halves"
            );
        }
    }
}
