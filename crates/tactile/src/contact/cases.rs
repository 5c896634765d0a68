//! A test set for contact detection on real-sensor effects, built in code.
//!
//! [`scenes`] renders presses with the crate's own renderer ([`GapField`] →
//! [`ImprintRenderer`], [`GelModel::default`], pad seed 11, frame seed 29): spheres (radius 10,
//! 20, 40 mm and one cut by the image border), cylinders (along the columns and along the rows)
//! and flat box faces (axis-aligned and rotated 30°), at 480 × 640, 240 × 320, 96 × 128 and a
//! portrait 320 × 240, all on a 24 × 32 mm (portrait 32 × 24 mm) active area, at 10–30 N.
//! Positions are fractions of the half active area, so every resolution sees the same presses.
//! The ground truth is what the object indents: the pixels whose local indentation
//! `δ − gap` is positive (before the gel's elastic spreading; [`Indentation::contact_px`]
//! counts them) and their centroid. [`SensorEffects::catalogue`] (seed 5) then turns each press
//! frame into a real sensor's, relative to its background; [`score`] compares a detector's
//! centroid and area with the truth.
//!
//! [`Indentation::contact_px`]: crate::render::Indentation::contact_px
//! [`SensorEffects::catalogue`]: crate::render::SensorEffects::catalogue
//!
//! ```
//! use regrasp_tactile::contact::cases;
//! use regrasp_tactile::ContactMask;
//! let scenes = cases::scenes_at(&[[96, 128]]).unwrap();
//! let score = cases::score(&scenes[0], &scenes[0].frame, &ContactMask::default()).unwrap();
//! assert!(score.centroid_error_over_radius < 0.1 && (score.area_ratio - 1.0).abs() < 0.3);
//! ```

use crate::render::{GapField, GelModel, ImprintRenderer};
use crate::{contact_centroid, ContactMask, Image, PadSide, SensorGeometry, TactileError};

/// The resolutions of [`scenes`] (rows, columns).
pub const RESOLUTIONS_PX: [[usize; 2]; 4] = [[480, 640], [240, 320], [96, 128], [320, 240]];

/// A press of [`scenes`]: pad-frame positions are fractions of the half active area.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Press {
    /// A sphere touching the gel at `centre`.
    Sphere {
        /// `(x, y)` as fractions of the half active area.
        centre: [f64; 2],
        /// Radius, metres.
        radius_m: f64,
    },
    /// A cylinder lying on the gel, its axis along the image columns (`along_u`) or rows.
    Cylinder {
        /// Its axis runs along `u` (a band across the image's width) when true.
        along_u: bool,
        /// Offset of the axis across it, a fraction of the half active area.
        offset: f64,
        /// Radius, metres.
        radius_m: f64,
    },
    /// A flat rectangular face parallel to the gel.
    BoxFace {
        /// `(x, y)` as fractions of the half active area.
        centre: [f64; 2],
        /// Half sizes along the face's own axes, metres.
        half_size_m: [f64; 2],
        /// Rotation of the face about the pad normal, radians.
        angle_rad: f64,
    },
}

/// One rendered press with its ground truth.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Short description (press and resolution).
    pub label: String,
    /// The sensor geometry it was rendered for.
    pub geometry: SensorGeometry,
    /// The no-contact reference (the renderer's background).
    pub background: Image,
    /// The press frame as the simulator renders it (1 DN sensor noise).
    pub frame: Image,
    /// Per pixel (row-major): the object indents it.
    pub truth: Vec<bool>,
    /// Centroid `(u, v)` of the truth, pixels.
    pub truth_centroid_uv: [f64; 2],
    /// Pixels of the truth.
    pub truth_area_px: usize,
}

impl Scene {
    /// `sqrt(area / π)`, pixels: the contact radius the centroid error is measured against.
    pub fn radius_px(&self) -> f64 {
        (self.truth_area_px as f64 / std::f64::consts::PI).sqrt()
    }
}

/// The presses of [`scenes`] with their normal forces, newtons.
pub fn presses() -> Vec<(Press, f64)> {
    vec![
        (
            Press::Sphere {
                centre: [0.0, 0.0],
                radius_m: 0.02,
            },
            30.0,
        ),
        (
            Press::Sphere {
                centre: [0.4, -0.35],
                radius_m: 0.01,
            },
            10.0,
        ),
        (
            Press::Sphere {
                centre: [-0.3, 0.2],
                radius_m: 0.04,
            },
            25.0,
        ),
        (
            Press::Sphere {
                centre: [-0.95, 0.1],
                radius_m: 0.015,
            },
            15.0,
        ),
        (
            Press::Cylinder {
                along_u: true,
                offset: 0.2,
                radius_m: 0.015,
            },
            25.0,
        ),
        (
            Press::Cylinder {
                along_u: false,
                offset: -0.3,
                radius_m: 0.025,
            },
            25.0,
        ),
        (
            Press::BoxFace {
                centre: [0.0, 0.0],
                half_size_m: [0.006, 0.004],
                angle_rad: 0.0,
            },
            20.0,
        ),
        (
            Press::BoxFace {
                centre: [0.4, -0.3],
                half_size_m: [0.003, 0.003],
                angle_rad: 30f64.to_radians(),
            },
            15.0,
        ),
    ]
}

/// Every press of [`presses`] at every resolution of [`RESOLUTIONS_PX`].
///
/// # Errors
/// As the renderer (never for these inputs).
pub fn scenes() -> Result<Vec<Scene>, TactileError> {
    scenes_at(&RESOLUTIONS_PX)
}

/// Every press of [`presses`] at the given resolutions (rows, columns; portrait when rows >
/// columns, on a 32 × 24 mm area, else 24 × 32 mm), on the default gel (with its fabric skin).
///
/// # Errors
/// As the renderer, e.g. for a resolution so coarse that the texture cell is finer than a pixel.
pub fn scenes_at(resolutions_px: &[[usize; 2]]) -> Result<Vec<Scene>, TactileError> {
    scenes_with(&GelModel::default(), resolutions_px)
}

/// [`scenes_at`] rendered with `gel`, e.g. a bare gel (`GelModel::set_skin(false)`: a sensor
/// without a fabric skin, whose flat presses image as their edges only).
///
/// # Errors
/// As [`scenes_at`].
pub fn scenes_with(
    gel: &GelModel,
    resolutions_px: &[[usize; 2]],
) -> Result<Vec<Scene>, TactileError> {
    let mut out = Vec::new();
    for &[rows, cols] in resolutions_px {
        let area_m = if rows > cols {
            [0.032, 0.024]
        } else {
            [0.024, 0.032]
        };
        let geometry = SensorGeometry::new([rows, cols], area_m)?;
        let renderer = ImprintRenderer::new(gel.clone(), geometry, 11)?;
        let half = [area_m[1] / 2.0, area_m[0] / 2.0]; // (x, y) half extents
        for (press, force_n) in presses() {
            let gap = GapField::from_ray_casts(&geometry, 1, |p| press_gap_m(press, half, p))?;
            let indentation = renderer.indentation(&gap, force_n)?;
            let frame = renderer.render_indentation(&indentation, 29)?;
            let offset_m = indentation.offset_m() as f32;
            let truth: Vec<bool> = gap.as_slice().iter().map(|&g| offset_m - g > 0.0).collect();
            let (mut su, mut sv, mut n) = (0.0, 0.0, 0usize);
            for (i, _) in truth.iter().enumerate().filter(|(_, &t)| t) {
                su += (i % cols) as f64;
                sv += (i / cols) as f64;
                n += 1;
            }
            out.push(Scene {
                label: format!("{press:?} {force_n} N @ {rows}x{cols}"),
                geometry,
                background: renderer.background().clone(),
                frame,
                truth,
                truth_centroid_uv: [su / n.max(1) as f64, sv / n.max(1) as f64],
                truth_area_px: n,
            });
        }
    }
    Ok(out)
}

/// The gap from the undeformed gel at `p` (pad frame, metres) to the press, `None` for a miss.
fn press_gap_m(press: Press, half_m: [f64; 2], p: [f64; 3]) -> Option<f64> {
    let cap = |r: f64, d2: f64| (d2 < r * r).then(|| r - (r * r - d2).sqrt());
    match press {
        Press::Sphere { centre, radius_m } => {
            let (dx, dy) = (p[0] - centre[0] * half_m[0], p[1] - centre[1] * half_m[1]);
            cap(radius_m, dx * dx + dy * dy)
        }
        Press::Cylinder {
            along_u,
            offset,
            radius_m,
        } => {
            let d = if along_u {
                p[1] - offset * half_m[1]
            } else {
                p[0] - offset * half_m[0]
            };
            cap(radius_m, d * d)
        }
        Press::BoxFace {
            centre,
            half_size_m,
            angle_rad,
        } => {
            let (dx, dy) = (p[0] - centre[0] * half_m[0], p[1] - centre[1] * half_m[1]);
            let (s, c) = angle_rad.sin_cos();
            let (a, b) = (c * dx + s * dy, -s * dx + c * dy);
            (a.abs() <= half_size_m[0] && b.abs() <= half_size_m[1]).then_some(0.0)
        }
    }
}

/// How a detector did on one frame of a scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Score {
    /// Distance from the detected to the true centroid over the contact radius
    /// ([`Scene::radius_px`]); infinite when nothing was detected.
    pub centroid_error_over_radius: f64,
    /// Detected over true contact area (0 when nothing was detected).
    pub area_ratio: f64,
}

impl Score {
    /// Centroid within 10 % of the contact radius and area within ±30 %.
    pub fn meets_targets(&self) -> bool {
        self.centroid_error_over_radius <= 0.1 && (self.area_ratio - 1.0).abs() <= 0.3
    }
}

/// Scores `mask`'s centroid and area on `frame` (the scene's frame, possibly with
/// [`SensorEffects`](crate::render::SensorEffects)) against the scene's truth.
///
/// # Errors
/// A frame of another shape than the scene's background.
pub fn score(scene: &Scene, frame: &Image, mask: &ContactMask) -> Result<Score, TactileError> {
    let found = contact_centroid(
        &scene.geometry,
        PadSide::Left,
        frame.view(),
        scene.background.view(),
        mask,
    )?;
    Ok(match found {
        None => Score {
            centroid_error_over_radius: f64::INFINITY,
            area_ratio: 0.0,
        },
        Some(c) => {
            let (du, dv) = (
                c.pixel_uv[0] - scene.truth_centroid_uv[0],
                c.pixel_uv[1] - scene.truth_centroid_uv[1],
            );
            Score {
                centroid_error_over_radius: du.hypot(dv) / scene.radius_px().max(1e-9),
                area_ratio: c.area_px as f64 / scene.truth_area_px.max(1) as f64,
            }
        }
    })
}
