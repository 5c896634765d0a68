//! The gel's textured skin: where the gel is pressed, the weave of its fabric cover is printed
//! into the reflective coating, so a contact shows even where the gel is pushed in uniformly.
//!
//! A retrographic sensor images the *normals* of its coating. A flat face pressed over the whole
//! gel indents it uniformly and leaves the normals flat: the frame equals the background and a
//! full contact cannot be told from no contact (in session 20, 413 of 3,000 training grasps were
//! blank on both pads and 59 % of them held; `docs/notebook/2026-12-18-session-20-choice-diagnostics.md`).
//! GelSlim covers its gel with a stretchy textured fabric (Donlon et al. 2018); squeezed between
//! the object and the soft gel, the weave dents the coating, and the camera sees the weave over
//! exactly the pressed patch. This module models that as a height relief added to the indentation
//! before shading:
//!
//! `w(x, y) = d(x, y) + a · m(p(d)) · cos(2πx/P) · cos(2πy/P)`, with `m(p) = 1 − exp(−p/p_s)`,
//!
//! `d` the smoothed indentation, `p(d)` the layer's pressure law, `a` the relief amplitude
//! ([`GelModel::skin_relief_m`]), `P` the weave pitch ([`GelModel::skin_pitch_m`]) and `p_s` the
//! pressure at which the weave is 63 % printed ([`GelModel::skin_saturation_pa`]). The weave is
//! fixed to the gel (pad frame, pixel centres), so it stays put when the object moves. Outside
//! the contact (`p = 0`) the relief is zero and the image is the background, as before. The
//! relief changes the optics only: the contact mechanics (`sim::pad_contact`) use the smooth
//! indentation.
//!
//! ```
//! use regrasp_tactile::render::{GapField, GelModel, ImprintRenderer};
//! use regrasp_tactile::SensorGeometry;
//!
//! // A flat face covering the whole pad, 0.1 mm inside the undeformed gel.
//! let geometry = SensorGeometry::default();
//! let flat = GapField::from_ray_casts(&geometry, 1, |_| Some(-1e-4)).unwrap();
//! let with_skin = ImprintRenderer::new(GelModel::default(), geometry, 3).unwrap();
//! let bare = ImprintRenderer::new(GelModel { skin_relief_m: 0.0, ..GelModel::default() }, geometry, 3).unwrap();
//! let differs = |r: &ImprintRenderer| {
//!     let frame = r.render(&flat, 30.0, 5).unwrap();
//!     let bg = r.background();
//!     frame.as_bytes().iter().zip(bg.as_bytes()).filter(|(a, b)| a.abs_diff(**b) > 6).count()
//! };
//! assert!(differs(&with_skin) > 3000); // the weave shows over the whole pad
//! assert!(differs(&bare) < 10); // only sensor noise: a blank imprint
//! ```

use super::GelModel;
use crate::SensorGeometry;

/// The weave's unit pattern `cos(2πx/P)·cos(2πy/P)` at every pixel centre, row-major; empty
/// when the model has no relief.
pub(crate) fn weave_pattern(model: &GelModel, geometry: &SensorGeometry) -> Vec<f32> {
    if model.skin_relief_m == 0.0 {
        return Vec::new();
    }
    let [rows, cols] = geometry.resolution_px;
    let [extent_v_m, extent_u_m] = geometry.active_area_m;
    let k = std::f64::consts::TAU / model.skin_pitch_m;
    let along_v: Vec<f64> = (0..rows)
        .map(|v| (k * (v as f64 + 0.5 - rows as f64 / 2.0) * extent_v_m / rows as f64).cos())
        .collect();
    let along_u: Vec<f64> = (0..cols)
        .map(|u| (k * (u as f64 + 0.5 - cols as f64 / 2.0) * extent_u_m / cols as f64).cos())
        .collect();
    along_v
        .iter()
        .flat_map(|cv| along_u.iter().map(move |cu| (cv * cu) as f32))
        .collect()
}

/// The printed surface `w = d + a·m(p(d))·weave` over the whole image (`depth_m` and `weave`
/// row-major of the same length).
pub(crate) fn printed_surface(model: &GelModel, depth_m: &[f32], weave: &[f32]) -> Vec<f32> {
    let relief_m = model.skin_relief_m;
    let saturation_pa = model.skin_saturation_pa;
    depth_m
        .iter()
        .zip(weave)
        .map(|(&d, &pattern)| {
            if d <= 0.0 {
                return d;
            }
            let printed = 1.0 - (-model.pressure_pa(f64::from(d)) / saturation_pa).exp();
            d + (relief_m * printed) as f32 * pattern
        })
        .collect()
}
