//! Golden-image tests of the imprint renderer (as facebookresearch/tacto does): fixed analytic gap
//! fields and seeds, compared with stored PNGs under `tests/golden/` by RMS over all bytes.
//!
//! Regenerate the stored images after an intended change of the renderer with
//!
//! ```text
//! REGRASP_BLESS=1 cargo test -p regrasp-tactile --test render_golden
//! ```
//!
//! and look at the new PNGs before committing them.

use std::path::PathBuf;

use regrasp_tactile::render::{GapField, GelModel, ImprintRenderer};
use regrasp_tactile::{Image, SensorGeometry};

/// RMS tolerance in 8-bit DN: room for last-bit differences of `sin`/`cos`/`exp` across
/// platforms (a real change of the model moves hundreds of pixels by tens of DN).
const RMS_TOLERANCE_DN: f64 = 0.5;
const PAD_SEED: u64 = 2018;
const FRAME_SEED: u64 = 7;
const FORCE_N: f64 = 30.0;

fn golden_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(format!("{name}.png"))
}

fn check_golden(name: &str, image: &Image) {
    let path = golden_path(name);
    let [rows, cols, channels] = image.shape();
    assert_eq!(channels, 3);
    if std::env::var_os("REGRASP_BLESS").is_some_and(|v| v == "1") {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        image::RgbImage::from_raw(cols as u32, rows as u32, image.as_bytes().to_vec())
            .unwrap()
            .save(&path)
            .unwrap();
        eprintln!("blessed {}", path.display());
        return;
    }
    let stored = image::open(&path)
        .unwrap_or_else(|e| {
            panic!(
                "cannot read {} ({e}); create it with REGRASP_BLESS=1 cargo test -p regrasp-tactile \
                 --test render_golden",
                path.display()
            )
        })
        .to_rgb8();
    assert_eq!(
        (stored.height() as usize, stored.width() as usize),
        (rows, cols),
        "{}",
        path.display()
    );
    let sum_sq: f64 = stored
        .as_raw()
        .iter()
        .zip(image.as_bytes())
        .map(|(a, b)| (*a as f64 - *b as f64).powi(2))
        .sum();
    let rms = (sum_sq / image.as_bytes().len() as f64).sqrt();
    assert!(
        rms <= RMS_TOLERANCE_DN,
        "{name}: RMS {rms:.3} DN against {} exceeds {RMS_TOLERANCE_DN}; if the change is intended, \
         regenerate with REGRASP_BLESS=1",
        path.display()
    );
}

fn render(gap: &GapField) -> Image {
    ImprintRenderer::new(GelModel::default(), SensorGeometry::default(), PAD_SEED)
        .unwrap()
        .render(gap, FORCE_N, FRAME_SEED)
        .unwrap()
}

#[test]
fn golden_sphere() {
    // A 20 mm-radius sphere centred 2 mm along +u and 1 mm along −v from the pad centre.
    let radius_m = 0.02f64;
    let gap = GapField::from_ray_casts(&SensorGeometry::default(), 1, |p| {
        let r2 = (p[0] - 0.002).powi(2) + (p[1] + 0.001).powi(2);
        (r2 < radius_m * radius_m).then(|| radius_m - (radius_m * radius_m - r2).sqrt())
    })
    .unwrap();
    check_golden("sphere_r20mm_30n", &render(&gap));
}

#[test]
fn golden_cylinder_along_columns() {
    // A 15 mm-radius cylinder whose axis runs along u (the columns), touching at y_pad = 0.
    let radius_m = 0.015f64;
    let gap = GapField::from_ray_casts(&SensorGeometry::default(), 1, |p| {
        (p[1].abs() < radius_m).then(|| radius_m - (radius_m * radius_m - p[1] * p[1]).sqrt())
    })
    .unwrap();
    check_golden("cylinder_r15mm_30n", &render(&gap));
}

#[test]
fn golden_box_edge_half_pad() {
    // A flat box face over the half of the pad at x_pad > 0, tilted by 1° about y_pad so that it
    // leans in towards its edge.
    let tilt = 1f64.to_radians().tan();
    let gap = GapField::from_ray_casts(&SensorGeometry::default(), 1, |p| {
        (p[0] > 0.0).then(|| p[0] * tilt)
    })
    .unwrap();
    check_golden("box_edge_half_pad_30n", &render(&gap));
}

#[test]
fn golden_background() {
    check_golden(
        "background",
        &render(&GapField::no_contact(&SensorGeometry::default())),
    );
}

#[test]
fn golden_flat_face_over_whole_pad() {
    // A flat face covering the whole pad, parallel to the gel: uniformly indented, so only the
    // printed weave of the skin (`render::skin`) tells it from no contact.
    let gap = GapField::from_ray_casts(&SensorGeometry::default(), 1, |_| Some(0.0)).unwrap();
    check_golden("flat_face_whole_pad_30n", &render(&gap));
}
