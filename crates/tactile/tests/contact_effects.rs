//! Contact detection on real-sensor effects (`regrasp_tactile::contact::cases`: presses rendered
//! by the crate's own renderer at four resolutions, then exposure, white balance, drift,
//! vignetting and noise applied with `SensorEffects::catalogue(5)`), against the ground truth
//! of what the object indents. Targets: centroid within 10 % of the contact radius, area within
//! ±30 %.

use regrasp_tactile::contact::cases::{self, Scene, Score};
use regrasp_tactile::render::{GelModel, SensorEffects};
use regrasp_tactile::{
    contact_centroid, contact_column_span, contact_map, ContactMask, Image, PadSide, SensorGeometry,
};

fn scores(scenes: &[Scene], effects: &SensorEffects, mask: &ContactMask) -> Vec<Score> {
    scenes
        .iter()
        .map(|s| {
            let frame = effects.apply(s.frame.view()).unwrap();
            cases::score(s, &frame, mask).unwrap()
        })
        .collect()
}

fn median(mut x: Vec<f64>) -> f64 {
    x.sort_by(f64::total_cmp);
    x[x.len() / 2]
}

#[test]
fn the_detector_follows_the_press_where_the_global_threshold_follows_the_lighting() {
    let scenes = cases::scenes().unwrap();
    assert_eq!(scenes.len(), 32);
    for (effect, effects) in SensorEffects::catalogue(5) {
        let new = scores(&scenes, &effects, &ContactMask::default());
        let old = scores(&scenes, &effects, &ContactMask::global_threshold());
        let met = |s: &[Score]| s.iter().filter(|s| s.meets_targets()).count();
        let err = median(new.iter().map(|s| s.centroid_error_over_radius).collect());
        let area = median(new.iter().map(|s| s.area_ratio).collect());
        // The detector: the typical press meets both targets under every effect, and so do all
        // of the 32 cases (one spared against a platform's rounding; see BENCHMARKS.md).
        assert!(err < 0.02, "{effect}: median centroid error {err}");
        assert!(
            (area - 1.0).abs() < 0.1,
            "{effect}: median area ratio {area}"
        );
        assert!(
            met(&new) >= 31,
            "{effect}: {} of 32 meet the targets",
            met(&new)
        );
        // The global threshold meets none of them where the gain changes.
        if effect != "none" && effect != "drift" && effect != "noise" {
            assert_eq!(met(&old), 0, "{effect}: the global threshold met some");
            let old_area = median(old.iter().map(|s| s.area_ratio).collect());
            assert!(old_area > 2.0, "{effect}: old median area ratio {old_area}");
        }
    }
}

#[test]
fn flat_faces_lose_their_halo() {
    // Regression (session 26): the gel's elastic halo around a box face's sharp edge was counted
    // as contact, 1.5x the 12 x 8 mm face's area and 2.0x the 6 x 6 mm one's, at every
    // resolution.
    let scenes = cases::scenes().unwrap();
    let faces: Vec<_> = scenes
        .iter()
        .filter(|s| s.label.starts_with("BoxFace"))
        .collect();
    assert_eq!(faces.len(), 8);
    for scene in faces {
        let peeled = cases::score(scene, &scene.frame, &ContactMask::default()).unwrap();
        let kept = ContactMask {
            peel_halo: false,
            ..ContactMask::default()
        };
        let unpeeled = cases::score(scene, &scene.frame, &kept).unwrap();
        assert!(unpeeled.area_ratio > 1.4, "{}: {unpeeled:?}", scene.label);
        assert!(peeled.meets_targets(), "{}: {peeled:?}", scene.label);
        assert!(
            (peeled.area_ratio - 1.0).abs() < 0.15,
            "{}: {peeled:?}",
            scene.label
        );
    }
}

#[test]
fn on_a_bare_gel_the_edges_of_a_broad_press_are_not_peeled() {
    // Regression (session 26): without the fabric skin a cylinder lying across the pad images
    // as its two edges only (the flat top shows nothing and, cut by the image border, is no
    // hole to fill); the first halo peel took each edge line for a press with a halo and kept
    // 1-16 % of the contact. Lines thinner than twice their halo are now left whole. The box
    // faces' halo still goes (their flat top is enclosed).
    let mut bare = GelModel::default();
    bare.set_skin(false);
    let scenes = cases::scenes_with(&bare, &cases::RESOLUTIONS_PX).unwrap();
    for scene in &scenes {
        let score = cases::score(scene, &scene.frame, &ContactMask::default()).unwrap();
        if scene.label.starts_with("Cylinder") {
            assert!(score.area_ratio > 0.6, "{}: {score:?}", scene.label);
        }
        if scene.label.starts_with("BoxFace") {
            assert!(score.meets_targets(), "{}: {score:?}", scene.label);
        }
        assert!(
            score.centroid_error_over_radius < 0.1,
            "{}: {score:?}",
            scene.label
        );
    }
}

#[test]
fn simulated_imprints_keep_the_global_threshold_mask_less_the_halo() {
    // At the simulator's resolution with exact backgrounds the detector is the global threshold,
    // less the peeled halo, plus filled holes: no gain field, no smoothing, and the span within
    // the global threshold's.
    for scene in cases::scenes_at(&[[96, 128]]).unwrap() {
        let (img, bg) = (scene.frame.view(), scene.background.view());
        let (old, new) = (ContactMask::global_threshold(), ContactMask::default());
        let map = contact_map(img, bg, &new).unwrap();
        assert!(
            !map.compensated() && map.smoothing_radius_px() == 0,
            "{}",
            scene.label
        );
        let unpeeled = ContactMask {
            peel_halo: false,
            ..new
        };
        let (old_map, unpeeled_map) = (
            contact_map(img, bg, &old).unwrap(),
            contact_map(img, bg, &unpeeled).unwrap(),
        );
        // Without the peel: the global threshold's mask plus its holes.
        assert!(old_map
            .mask()
            .iter()
            .zip(unpeeled_map.mask())
            .all(|(&o, &n)| !o || n));
        // The centroid: the area centroid of the peeled, filled mask, near the truth's.
        let c = contact_centroid(&scene.geometry, PadSide::Left, img, bg, &new)
            .unwrap()
            .unwrap()
            .pixel_uv;
        let t = scene.truth_centroid_uv;
        let error = (c[0] - t[0]).hypot(c[1] - t[1]) / scene.radius_px();
        assert!(error < 0.05, "{}: centroid {error} radii off", scene.label);
        // The peel only takes pixels away (the holes it fills are the unpeeled mask's).
        assert!(map
            .mask()
            .iter()
            .zip(unpeeled_map.mask())
            .all(|(&n, &u)| !n || u));
        let (Some(o), Some(n)) = (
            contact_column_span(img, bg, &old).unwrap(),
            contact_column_span(img, bg, &new).unwrap(),
        ) else {
            panic!("{}: no contact", scene.label);
        };
        assert!(n.0 >= o.0 && n.1 <= o.1, "{}: {o:?} -> {n:?}", scene.label);
    }
}

#[test]
fn a_pure_lighting_change_is_no_contact() {
    let scenes = cases::scenes_at(&[[240, 320], [96, 128]]).unwrap();
    for scene in &scenes[..2] {
        for (effect, effects) in SensorEffects::catalogue(9) {
            let frame = effects.apply(scene.background.view()).unwrap();
            let map = contact_map(
                frame.view(),
                scene.background.view(),
                &ContactMask::default(),
            )
            .unwrap();
            assert!(map.area_px() < 8, "{effect}: {} px", map.area_px());
        }
    }
}

#[test]
fn odd_inputs_give_results_or_errors_never_panics() {
    let mask = ContactMask::default();
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut byte = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 24) as u8
    };
    for &(h, w, c) in &[
        (0, 0, 3),
        (1, 1, 3),
        (1, 200, 1),
        (200, 1, 4),
        (3, 5, 2),
        (17, 33, 3),
        (64, 48, 3),
    ] {
        for kind in 0..3 {
            let fill = |f: &mut dyn FnMut() -> u8| {
                Image::from_vec(h, w, c, (0..h * w * c).map(|_| f()).collect()).unwrap()
            };
            let (img, bg) = match kind {
                0 => (fill(&mut byte), fill(&mut byte)),
                1 => (fill(&mut || 255), fill(&mut || 0)),
                _ => (fill(&mut || 0), fill(&mut || 0)),
            };
            let map = contact_map(img.view(), bg.view(), &mask).unwrap();
            assert_eq!(map.mask().len(), h * w);
            contact_column_span(img.view(), bg.view(), &mask).unwrap();
            if h > 0 && w > 0 {
                let g = SensorGeometry::new([h, w], [0.024, 0.032]).unwrap();
                contact_centroid(&g, PadSide::Right, img.view(), bg.view(), &mask).unwrap();
            }
        }
    }
    let a = Image::zeros(4, 4, 3);
    let b = Image::zeros(4, 5, 3);
    assert!(contact_map(a.view(), b.view(), &mask).is_err());
    let nan = ContactMask {
        noise_sigmas: f32::NAN,
        ..mask
    };
    assert!(contact_map(a.view(), a.view(), &nan).is_err());
}
