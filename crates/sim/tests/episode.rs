//! Grasp episodes: outcomes depend on where the fingers hold the object; empty grasps score 0;
//! the same (seed, object, index) gives the same bytes; the regrasp API moves the hand.

use regrasp_sim::cell::CellConfig;
use regrasp_sim::episode::{run_episode, run_episode_with_outcome, Episode};
use regrasp_sim::objects::ObjectLibrary;

fn cfg_with_offset(offset_m: f64) -> CellConfig {
    let mut cfg = CellConfig::builtin().unwrap();
    cfg.noise.fixed_offset_m = Some(offset_m);
    cfg
}

#[test]
fn centred_grasp_of_a_light_object_holds() {
    let lib = ObjectLibrary::builtin().unwrap();
    let obj = lib.get("staples_box").unwrap();
    let cfg = cfg_with_offset(0.0);
    for index in 0..2 {
        let (_, out, offset) = run_episode_with_outcome(&cfg, obj, 11, index).unwrap();
        assert!(out.lifted, "index {index}: {out:?}");
        assert_eq!(out.label, 1.0, "index {index}: {out:?}, offset {offset:?}");
        assert_eq!(out.ground_truth_label, 1.0);
    }
}

#[test]
fn far_from_com_grasps_of_a_heavy_object_fail_more_often() {
    let lib = ObjectLibrary::builtin().unwrap();
    let obj = lib.get("tennis_container").unwrap();
    let score = |offset_m: f64| -> f64 {
        let cfg = cfg_with_offset(offset_m);
        (0..3)
            .map(|i| {
                let (_, out, _) = run_episode_with_outcome(&cfg, obj, 5, i).unwrap();
                out.label
            })
            .sum::<f64>()
    };
    let centred = score(0.0);
    let far = score(0.085);
    assert!(
        centred > far + 0.9,
        "summed labels: centred {centred}, 85 mm off {far}"
    );
}

#[test]
fn empty_grasp_gives_label_zero() {
    let lib = ObjectLibrary::builtin().unwrap();
    let obj = lib.get("tomato_can").unwrap();
    // 11 cm to the side of a 74 mm can: the fingers close on nothing.
    let cfg = cfg_with_offset(0.11);
    let (record, out, _) = run_episode_with_outcome(&cfg, obj, 3, 0).unwrap();
    assert!(!out.lifted, "{out:?}");
    assert_eq!(out.label, 0.0);
    assert_eq!(record.info.label, 0.0);
    assert!(record.validate().is_ok());
}

#[test]
fn same_triple_gives_the_same_record_bytes() {
    let lib = ObjectLibrary::builtin().unwrap();
    let obj = lib.get("dawn_soap").unwrap();
    let cfg = CellConfig::builtin().unwrap();
    let a = run_episode(&cfg, obj, 42, 7).unwrap();
    let b = run_episode(&cfg, obj, 42, 7).unwrap();
    assert_eq!(a.imprints.left.as_bytes(), b.imprints.left.as_bytes());
    assert_eq!(a.imprints.right.as_bytes(), b.imprints.right.as_bytes());
    assert_eq!(a, b);
    // A different index is a different grasp.
    let c = run_episode(&cfg, obj, 42, 8).unwrap();
    assert_ne!(a.info.noise_offset_m, c.info.noise_offset_m);
    // Streams at ≥ 200 Hz, imprints differ from the background (the object is in contact).
    let s = &a.loadcells[0];
    assert!(s.len() > 200 && s[1].t_s - s[0].t_s <= 0.005 + 1e-9);
    assert_ne!(a.imprints.left.as_bytes(), a.background.left.as_bytes());
}

#[test]
fn regrasp_moves_the_hand_and_takes_new_imprints() {
    let lib = ObjectLibrary::builtin().unwrap();
    let obj = lib.get("speed_stick").unwrap();
    let cfg = cfg_with_offset(0.0);
    let mut ep = Episode::new(&cfg, obj, 9, 0).unwrap();
    assert!(ep.imprints().is_err());
    assert!(ep.lift_and_shake().is_err());
    ep.grasp_initial().unwrap();
    let before = ep.grasp_pose();
    let first = ep.imprints().unwrap().clone();
    ep.regrasp(0.015, 0.0).unwrap();
    let after = ep.grasp_pose();
    let moved = ((after.position_m[0] - before.position_m[0]).powi(2)
        + (after.position_m[1] - before.position_m[1]).powi(2))
    .sqrt();
    assert!((moved - 0.015).abs() < 1e-6, "moved {moved}");
    assert_ne!(
        first.left.as_bytes(),
        ep.imprints().unwrap().left.as_bytes()
    );
    assert!(ep.regrasp(0.0, 0.0).is_err(), "only one regrasp");
    let out = ep.lift_and_shake().unwrap();
    assert!(ep.into_record().is_err(), "needs the first outcome");
    let _ = out;
}
