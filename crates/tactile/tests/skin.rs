//! The gel's printed fabric weave (`render::skin`): a flat face pressed over the whole gel must
//! image differently from no contact, only where the gel is pressed, and leave the contact
//! mechanics alone.

use regrasp_tactile::render::{GapField, GelModel, ImprintRenderer};
use regrasp_tactile::{Image, SensorGeometry};

const PAD_SEED: u64 = 5;
const FRAME_SEED: u64 = 9;

fn bare() -> GelModel {
    GelModel {
        skin_relief_m: 0.0,
        ..GelModel::default()
    }
}

/// RMS difference of two images over the pixels `keep(v, u)` selects, DN.
fn rms_dn(a: &Image, b: &Image, keep: impl Fn(usize, usize) -> bool) -> f64 {
    let [rows, cols, _] = a.shape();
    let (mut sum, mut n) = (0.0, 0usize);
    for v in 0..rows {
        for u in 0..cols {
            if keep(v, u) {
                for c in 0..3 {
                    sum += (f64::from(a.get(v, u, c)) - f64::from(b.get(v, u, c))).powi(2);
                    n += 1;
                }
            }
        }
    }
    (sum / n.max(1) as f64).sqrt()
}

#[test]
fn a_flat_face_over_the_whole_gel_shows_with_the_skin_and_not_without() {
    let geometry = SensorGeometry::default();
    let flat = GapField::from_ray_casts(&geometry, 1, |_| Some(0.0)).unwrap();
    for (model, visible) in [(GelModel::default(), true), (bare(), false)] {
        let renderer = ImprintRenderer::new(model, geometry, PAD_SEED).unwrap();
        let frame = renderer.render(&flat, 30.0, FRAME_SEED).unwrap();
        let no_contact = renderer.no_contact(FRAME_SEED);
        let rms = rms_dn(&frame, &no_contact, |_, _| true);
        if visible {
            assert!(
                rms > 3.0,
                "the weave must show over the pad: RMS {rms:.2} DN"
            );
        } else {
            assert!(
                rms < 0.01,
                "a bare gel images a uniform press as the background: {rms}"
            );
        }
    }
}

#[test]
fn the_weave_shows_only_where_the_gel_is_pressed_and_deepens_with_the_force() {
    // A flat face over the half of the pad at x_pad > 0.
    let geometry = SensorGeometry::default();
    let cols = geometry.resolution_px[1];
    let half = GapField::from_ray_casts(&geometry, 1, |p| (p[0] > 0.0).then_some(0.0)).unwrap();
    let renderer = ImprintRenderer::new(GelModel::default(), geometry, PAD_SEED).unwrap();
    let no_contact = renderer.no_contact(FRAME_SEED);
    let mut inside_rms = Vec::new();
    for force_n in [1.0, 30.0] {
        let frame = renderer.render(&half, force_n, FRAME_SEED).unwrap();
        // Far from the face's edge (the spreading kernel reaches a few pixels).
        let outside = rms_dn(&frame, &no_contact, |_, u| u + 12 < cols / 2);
        let inside = rms_dn(&frame, &no_contact, |_, u| u > cols / 2 + 12);
        assert!(
            outside < 0.01,
            "{force_n} N: the free gel stays the background ({outside})"
        );
        inside_rms.push(inside);
    }
    assert!(
        inside_rms[1] > 1.5 * inside_rms[0] && inside_rms[1] > 3.0,
        "the weave prints more under more pressure: {inside_rms:?}"
    );
}

#[test]
fn the_skin_changes_the_optics_not_the_indentation() {
    let geometry = SensorGeometry::default();
    let radius_m = 0.02f64;
    let sphere = GapField::from_ray_casts(&geometry, 1, |p| {
        let r2 = p[0].powi(2) + p[1].powi(2);
        (r2 < radius_m * radius_m).then(|| radius_m - (radius_m * radius_m - r2).sqrt())
    })
    .unwrap();
    let with = GelModel::default()
        .indentation(&sphere, &geometry, 30.0)
        .unwrap();
    let without = bare().indentation(&sphere, &geometry, 30.0).unwrap();
    assert_eq!(with, without);
}

#[test]
fn a_weave_finer_than_two_pixels_or_a_bad_skin_parameter_is_refused() {
    let geometry = SensorGeometry::default(); // 0.25 mm pixels
    for (model, name) in [
        (
            GelModel {
                skin_pitch_m: 0.0004,
                ..GelModel::default()
            },
            "skin_pitch_m",
        ),
        (
            GelModel {
                skin_relief_m: f64::NAN,
                ..GelModel::default()
            },
            "skin_relief_m",
        ),
        (
            GelModel {
                skin_saturation_pa: 0.0,
                ..GelModel::default()
            },
            "skin_saturation_pa",
        ),
    ] {
        let e = ImprintRenderer::new(model, geometry, 0)
            .unwrap_err()
            .to_string();
        assert!(e.contains(name), "{e}");
    }
    // Without relief the pitch does not matter.
    let bare_fine = GelModel {
        skin_pitch_m: 0.0001,
        ..bare()
    };
    assert!(ImprintRenderer::new(bare_fine, geometry, 0).is_ok());
}

#[test]
fn the_contact_detector_reads_a_flat_face_through_the_weave() {
    // At the cell's 30 N grip: the whole pad, half of it, a 6 mm strip at the pad's +u edge.
    let geometry = SensorGeometry::default();
    let [rows, cols] = geometry.resolution_px;
    let cases: [(&str, f64, usize); 3] = [
        ("whole", -1.0, cols),
        ("half", 0.0, cols / 2),
        ("6 mm strip", 0.010, 24),
    ];
    let renderer = ImprintRenderer::new(GelModel::default(), geometry, PAD_SEED).unwrap();
    let bare_renderer = ImprintRenderer::new(bare(), geometry, PAD_SEED).unwrap();
    let mask = regrasp_tactile::ContactMask::default();
    for (name, from_m, true_cols) in cases {
        let gap =
            GapField::from_ray_casts(&geometry, 1, |p| (p[0] > from_m).then_some(0.0)).unwrap();
        let frame = renderer.render(&gap, 30.0, FRAME_SEED).unwrap();
        let map = regrasp_tactile::contact_map(frame.view(), renderer.background().view(), &mask)
            .unwrap();
        let truth = (rows * true_cols) as f64;
        let ratio = map.area_px() as f64 / truth;
        assert!(
            (0.9..1.3).contains(&ratio),
            "{name}: area {} px vs {truth}",
            map.area_px()
        );
        // A bare gel shows only the face's edge, and nothing of a face over the whole pad.
        let bare_frame = bare_renderer.render(&gap, 30.0, FRAME_SEED).unwrap();
        let bare_map = regrasp_tactile::contact_map(
            bare_frame.view(),
            bare_renderer.background().view(),
            &mask,
        )
        .unwrap();
        assert!(
            bare_map.area_px() as f64 <= 0.5 * truth,
            "{name}: bare {}",
            bare_map.area_px()
        );
    }
}
