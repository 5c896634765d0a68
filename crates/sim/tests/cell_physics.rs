//! The load cells read the physics: weight at rest, and the impact of a dropped object at the
//! time free fall predicts.

use rapier3d::math::{Pose, Vector};
use regrasp_sim::cell::{Cell, CellConfig, GRAVITY_M_S2};
use regrasp_sim::label::{detect, DetectorConfig};
use regrasp_sim::objects::ObjectLibrary;
use regrasp_sim::record::HandPose;

const PARK: HandPose = HandPose {
    position_m: [0.6, 0.0, 0.4],
    yaw_rad: 0.0,
};

#[test]
fn load_cells_at_rest_read_bin_plus_object_weight_within_2_percent() {
    let cfg = CellConfig::builtin().unwrap();
    let lib = ObjectLibrary::builtin().unwrap();
    let obj = lib.get("tomato_can").unwrap();
    let mut cell = Cell::new(&cfg, PARK).unwrap();
    cell.run_for(0.3);
    let empty: f64 = cell.read_load_cells().iter().sum();
    let expected_empty = cfg.bin.mass_kg * GRAVITY_M_S2;
    assert!(
        (empty - expected_empty).abs() < 0.02 * expected_empty,
        "empty bin: {empty} N vs {expected_empty} N"
    );
    // Place the can off-centre so that the two cells carry different shares.
    cell.add_object(obj, Pose::from_translation(Vector::new(0.08, 0.02, 0.06)));
    cell.run_for(1.0);
    let f = cell.read_load_cells();
    let total = f[0] + f[1];
    let expected = (cfg.bin.mass_kg + obj.mass_kg) * GRAVITY_M_S2;
    assert!(
        (total - expected).abs() < 0.02 * expected,
        "{total} N vs {expected} N"
    );
    // The cell nearer the object (x > 0) carries more.
    assert!(f[1] > f[0], "{f:?}");
    // The recorded stream (≥ 200 Hz) agrees.
    let s = cell.loadcell_streams();
    let dt = s[0][1].t_s - s[0][0].t_s;
    assert!(dt <= 1.0 / 200.0 + 1e-9, "sample period {dt}");
    let last = s[0].last().unwrap().force_n + s[1].last().unwrap().force_n;
    assert!((last - expected).abs() < 0.02 * expected);
}

#[test]
fn dropped_object_gives_an_impact_at_the_free_fall_time() {
    let cfg = CellConfig::builtin().unwrap();
    let lib = ObjectLibrary::builtin().unwrap();
    let obj = lib.get("staples_box").unwrap();
    let mut cell = Cell::new(&cfg, PARK).unwrap();
    // Resting in the bin first (the detector's reference weight).
    cell.add_object(obj, Pose::from_translation(Vector::new(0.0, 0.0, 0.022)));
    cell.run_for(0.6);
    let t_pre = cell.time_s();
    // Lift it 0.25 m instantly (the "grasp"), let it fall.
    let (body, _) = cell.object_handles().unwrap();
    let height_m = 0.25;
    let p = *cell.world.bodies[body].position();
    cell.world.bodies[body].set_position(
        Pose::from_parts(
            p.translation + Vector::new(0.0, 0.0, height_m as f32),
            p.rotation,
        ),
        true,
    );
    cell.world.bodies[body].set_linvel(Vector::ZERO, true);
    let t_release = cell.time_s();
    cell.run_for(0.08);
    let t0 = cell.time_s(); // "shake start", during the fall
    cell.run_for(0.6);
    let d = detect(
        cell.loadcell_streams(),
        t_pre,
        t0,
        cell.time_s(),
        height_m,
        &DetectorConfig::default(),
    );
    assert!(d.lifted, "{d:?}");
    let expected_impact = t_release + (2.0 * height_m / GRAVITY_M_S2).sqrt();
    let impact = d.impact_s.expect("impact detected");
    assert!(
        (impact - expected_impact).abs() < 0.012,
        "impact at {impact}, free fall predicts {expected_impact}"
    );
    // By default ti is the impact; back-dated by the fall time it is the release (clamped to t0).
    assert_eq!(d.ti_s, Some(impact));
    let back_dated = detect(
        cell.loadcell_streams(),
        t_pre,
        t0,
        cell.time_s(),
        height_m,
        &DetectorConfig {
            back_date_fall: true,
            ..DetectorConfig::default()
        },
    );
    let ti = back_dated.ti_s.unwrap();
    assert!((ti - t_release.max(t0)).abs() < 0.015, "ti {ti}");
}
