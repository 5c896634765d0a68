//! Optics: background image, shading of the deformed gel by three coloured lights, sensor noise.

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::gap::check_geometry;
use super::indentation::solve;
use super::skin::{printed_surface, weave_pattern};
use super::{GapField, GelModel, Indentation};
use crate::{Image, SensorGeometry, TactileError};

/// ChaCha stream of the background texture (per pad seed).
const BACKGROUND_STREAM: u64 = 1;
/// ChaCha stream of the sensor noise (per frame seed).
const NOISE_STREAM: u64 = 2;

/// A light in the form the shader uses.
#[derive(Clone, Copy, Debug)]
struct Light {
    /// `cos(elevation)·cos(azimuth)`.
    horizontal_u: f32,
    /// `cos(elevation)·sin(azimuth)`.
    horizontal_v: f32,
    /// `sin(elevation)`: the Lambertian term of the flat gel.
    vertical: f32,
    colour_dn: [f32; 3],
}

/// The renderer of one pad: a validated [`GelModel`], the sensor geometry and the pad's
/// no-contact background (fixed by the pad seed), ready to turn gap fields into RGB imprints.
///
/// Build it once per pad and reuse it: construction draws the background; a render then costs
/// well under a millisecond at 96 × 128 px (see `BENCHMARKS.md`). It is `Send + Sync`.
#[derive(Clone, Debug)]
pub struct ImprintRenderer {
    model: GelModel,
    geometry: SensorGeometry,
    lights: [Light; 3],
    /// The skin's weave pattern per pixel (`render::skin`); empty without a skin.
    weave: Vec<f32>,
    background_dn: Vec<f32>,
    background: Image,
}

impl ImprintRenderer {
    /// Validates the model and geometry and draws the pad's background from `pad_seed`.
    ///
    /// # Errors
    /// [`TactileError::InvalidParameter`] for a bad model or geometry.
    pub fn new(
        model: GelModel,
        geometry: SensorGeometry,
        pad_seed: u64,
    ) -> Result<Self, TactileError> {
        model.validate()?;
        check_geometry(&geometry)?;
        let lights = model.lights.map(|l| Light {
            horizontal_u: (l.elevation_rad.cos() * l.azimuth_rad.cos()) as f32,
            horizontal_v: (l.elevation_rad.cos() * l.azimuth_rad.sin()) as f32,
            vertical: l.elevation_rad.sin() as f32,
            colour_dn: l.colour_dn.map(|c| c as f32),
        });
        let [rows, cols] = geometry.resolution_px;
        let finest_pitch_m =
            (geometry.active_area_m[0] / rows as f64).min(geometry.active_area_m[1] / cols as f64);
        if model.texture_cell_m < finest_pitch_m {
            return Err(TactileError::InvalidParameter {
                name: "texture_cell_m",
                reason: format!(
                    "{} m is finer than the pixel pitch ({finest_pitch_m} m); use the grain for \
                     per-pixel texture",
                    model.texture_cell_m
                ),
            });
        }
        if model.skin_relief_m > 0.0 && model.skin_pitch_m < 2.0 * finest_pitch_m {
            return Err(TactileError::InvalidParameter {
                name: "skin_pitch_m",
                reason: format!(
                    "{} m is less than two pixel pitches ({} m): the weave would alias",
                    model.skin_pitch_m,
                    2.0 * finest_pitch_m
                ),
            });
        }
        let weave = weave_pattern(&model, &geometry);
        let background_dn = draw_background(&model, &geometry, pad_seed);
        let bytes = background_dn.iter().map(|x| quantise(*x)).collect();
        let background = Image::from_vec(rows, cols, 3, bytes)?;
        Ok(Self {
            model,
            geometry,
            lights,
            weave,
            background_dn,
            background,
        })
    }

    /// The model this renderer uses.
    pub fn model(&self) -> &GelModel {
        &self.model
    }

    /// The sensor geometry this renderer uses.
    pub fn geometry(&self) -> &SensorGeometry {
        &self.geometry
    }

    /// The pad's no-contact image without sensor noise: the reference for background subtraction.
    pub fn background(&self) -> &Image {
        &self.background
    }

    /// Solves the gel deformation; see [`GelModel::indentation`].
    ///
    /// # Errors
    /// As [`GelModel::indentation`].
    pub fn indentation(
        &self,
        gap: &GapField,
        normal_force_n: f64,
    ) -> Result<Indentation, TactileError> {
        solve(&self.model, gap, &self.geometry, normal_force_n)
    }

    /// Renders one frame: gap field + measured normal force → RGB (`H × W × 3`), with the sensor
    /// noise of `frame_seed`. Zero force or no object in view gives the background (plus noise).
    ///
    /// # Errors
    /// As [`GelModel::indentation`].
    pub fn render(
        &self,
        gap: &GapField,
        normal_force_n: f64,
        frame_seed: u64,
    ) -> Result<Image, TactileError> {
        let indentation = self.indentation(gap, normal_force_n)?;
        self.render_indentation(&indentation, frame_seed)
    }

    /// Renders a solved [`Indentation`] (use it when the solve's [`state`](Indentation::state) or
    /// offset is wanted too).
    ///
    /// # Errors
    /// [`TactileError::ShapeMismatch`] when the indentation is not the geometry's resolution.
    pub fn render_indentation(
        &self,
        indentation: &Indentation,
        frame_seed: u64,
    ) -> Result<Image, TactileError> {
        let [rows, cols] = self.geometry.resolution_px;
        if indentation.rows() != rows || indentation.cols() != cols {
            return Err(TactileError::ShapeMismatch(
                [indentation.rows(), indentation.cols(), 1],
                [rows, cols, 1],
            ));
        }
        let mut value_dn = self.background_dn.clone();
        if let Some(support) = indentation.support() {
            if self.weave.is_empty() {
                self.shade(indentation.as_slice(), support, &mut value_dn);
            } else {
                let surface_m = printed_surface(&self.model, indentation.as_slice(), &self.weave);
                self.shade(&surface_m, support, &mut value_dn);
            }
        }
        let bytes = self.add_noise_and_quantise(&value_dn, frame_seed);
        Image::from_vec(rows, cols, 3, bytes)
    }

    /// The no-contact frame for `frame_seed`: the background plus that frame's sensor noise, the
    /// same bytes as [`render`](Self::render) gives with zero force.
    pub fn no_contact(&self, frame_seed: u64) -> Image {
        let [rows, cols] = self.geometry.resolution_px;
        let bytes = self.add_noise_and_quantise(&self.background_dn, frame_seed);
        Image::from_vec(rows, cols, 3, bytes).unwrap_or_else(|_| unreachable!("shape is fixed"))
    }

    /// Adds the Lambertian change of the three lights, `colour·(n·l − n₀·l)`, to the pixels whose
    /// surface normal can differ from flat (the support box grown by one pixel).
    fn shade(&self, depth_m: &[f32], support: [usize; 4], value_dn: &mut [f32]) {
        let [rows, cols] = self.geometry.resolution_px;
        let pitch_v_m = (self.geometry.active_area_m[0] / rows as f64) as f32;
        let pitch_u_m = (self.geometry.active_area_m[1] / cols as f64) as f32;
        let [v0, v1, u0, u1] = support;
        let (v0, v1) = (v0.saturating_sub(1), (v1 + 1).min(rows));
        let (u0, u1) = (u0.saturating_sub(1), (u1 + 1).min(cols));
        let at = |v: usize, u: usize| depth_m[v * cols + u];
        for v in v0..v1 {
            let (va, vb) = (v.saturating_sub(1), (v + 1).min(rows - 1));
            let inv_dv = 1.0 / ((vb - va).max(1) as f32 * pitch_v_m);
            for u in u0..u1 {
                let (ua, ub) = (u.saturating_sub(1), (u + 1).min(cols - 1));
                let inv_du = 1.0 / ((ub - ua).max(1) as f32 * pitch_u_m);
                // Slopes of the indentation w; the surface (seen from the camera inside the
                // finger) has the normal −(w_u, w_v, 1)/|·| and the lights sit on the camera side.
                let w_u = (at(v, ub) - at(v, ua)) * inv_du;
                let w_v = (at(vb, u) - at(va, u)) * inv_dv;
                if w_u == 0.0 && w_v == 0.0 {
                    continue;
                }
                let inv_norm = 1.0 / (1.0 + w_u * w_u + w_v * w_v).sqrt();
                let px = &mut value_dn[(v * cols + u) * 3..(v * cols + u) * 3 + 3];
                for light in &self.lights {
                    let n_dot_l =
                        (light.vertical - light.horizontal_u * w_u - light.horizontal_v * w_v)
                            * inv_norm;
                    let change = n_dot_l - light.vertical;
                    for (p, c) in px.iter_mut().zip(light.colour_dn) {
                        *p += c * change;
                    }
                }
            }
        }
    }

    /// Adds approximately Gaussian noise (a centred sum of four uniform bytes, scaled to
    /// `noise_std_dn`) from the frame seed's ChaCha8 stream, then rounds and clamps to 8 bits.
    fn add_noise_and_quantise(&self, value_dn: &[f32], frame_seed: u64) -> Vec<u8> {
        let std_dn = self.model.noise_std_dn as f32;
        if std_dn == 0.0 {
            return value_dn.iter().map(|x| quantise(*x)).collect();
        }
        // A byte is uniform on 0..=255 (variance (256² − 1)/12); four of them sum to mean 510.
        let scale = std_dn / (4.0f32 * (65535.0 / 12.0)).sqrt();
        let mut rng = ChaCha8Rng::seed_from_u64(frame_seed);
        rng.set_stream(NOISE_STREAM);
        // Two samples per u64: each 32-bit half contributes the sum of its four bytes, computed
        // with lane-wise adds (8-bit pairs into 16-bit lanes, then into 32-bit lanes).
        let sums = |bits: u64| {
            let s = (bits & 0x00ff_00ff_00ff_00ff) + ((bits >> 8) & 0x00ff_00ff_00ff_00ff);
            let s = (s & 0x0000_ffff_0000_ffff) + ((s >> 16) & 0x0000_ffff_0000_ffff);
            [(s & 0xffff_ffff) as f32 - 510.0, (s >> 32) as f32 - 510.0]
        };
        let mut out = vec![0u8; value_dn.len()];
        let mut pairs_out = out.chunks_exact_mut(2);
        let mut pairs_in = value_dn.chunks_exact(2);
        for (o, x) in (&mut pairs_out).zip(&mut pairs_in) {
            let [n0, n1] = sums(rng.next_u64());
            o[0] = quantise(x[0] + n0 * scale);
            o[1] = quantise(x[1] + n1 * scale);
        }
        if let ([o], [x]) = (pairs_out.into_remainder(), pairs_in.remainder()) {
            *o = quantise(x + sums(rng.next_u64())[0] * scale);
        }
        out
    }
}

impl GelModel {
    /// One-call render: builds an [`ImprintRenderer`] with `seed` as the pad seed and renders with
    /// `seed` as the frame seed. Prefer one [`ImprintRenderer`] per pad in loops (faster, and lets
    /// the background stay fixed while the noise changes).
    ///
    /// # Errors
    /// As [`ImprintRenderer::new`] and [`GelModel::indentation`].
    pub fn render(
        &self,
        gap: &GapField,
        geometry: &SensorGeometry,
        normal_force_n: f64,
        seed: u64,
    ) -> Result<Image, TactileError> {
        ImprintRenderer::new(self.clone(), *geometry, seed)?.render(gap, normal_force_n, seed)
    }

    /// The pad's no-contact image for pad seed `seed`, without sensor noise (the image
    /// [`GelModel::render`] adds contact shading and noise to).
    ///
    /// # Errors
    /// As [`ImprintRenderer::new`].
    pub fn background(&self, geometry: &SensorGeometry, seed: u64) -> Result<Image, TactileError> {
        Ok(ImprintRenderer::new(self.clone(), *geometry, seed)?.background)
    }
}

/// Rounds to the nearest 8-bit value (halves up), clamping to `0..=255`. Truncating `x + 0.5`
/// avoids a libm `roundf` call per value on baseline x86-64.
fn quantise(x: f32) -> u8 {
    (x + 0.5).clamp(0.0, 255.0) as u8
}

/// A uniform value in `[−1, 1)` from the top 24 bits of a `u32`.
fn symmetric_uniform(bits: u32) -> f32 {
    (bits >> 8) as f32 * (2.0 / 16_777_216.0) - 1.0
}

/// The noise-free background in DN, HWC: base colour, each light's illumination gradient towards
/// its side, vignetting, a smooth value-noise texture and a per-pixel grain (both grey, seeded).
fn draw_background(model: &GelModel, geometry: &SensorGeometry, pad_seed: u64) -> Vec<f32> {
    let [rows, cols] = geometry.resolution_px;
    let [extent_v_m, extent_u_m] = geometry.active_area_m;
    let mut rng = ChaCha8Rng::seed_from_u64(pad_seed);
    rng.set_stream(BACKGROUND_STREAM);
    // Texture lattice covering the pad, one node per `texture_cell_m`, with a node beyond each edge.
    let nodes_u = (extent_u_m / model.texture_cell_m).ceil() as usize + 2;
    let nodes_v = (extent_v_m / model.texture_cell_m).ceil() as usize + 2;
    let lattice: Vec<f32> = (0..nodes_u * nodes_v)
        .map(|_| symmetric_uniform(rng.next_u32()) * model.texture_dn as f32)
        .collect();
    let smooth = |t: f64| t * t * (3.0 - 2.0 * t);
    // Illumination gradient per channel: each light brightens the side it shines from.
    let (mut gradient_u_dn, mut gradient_v_dn) = ([0.0f64; 3], [0.0f64; 3]);
    for light in &model.lights {
        for c in 0..3 {
            let amplitude = model.illumination_gradient * light.colour_dn[c];
            gradient_u_dn[c] += amplitude * light.azimuth_rad.cos();
            gradient_v_dn[c] += amplitude * light.azimuth_rad.sin();
        }
    }
    let mut out = Vec::with_capacity(rows * cols * 3);
    for v in 0..rows {
        let y_m = (v as f64 + 0.5 - rows as f64 / 2.0) * extent_v_m / rows as f64;
        let y_norm = y_m / (extent_v_m / 2.0);
        let lv = (y_m + extent_v_m / 2.0) / model.texture_cell_m;
        let iv = lv as usize; // lv ≥ 0: truncation is floor
        let tv = smooth(lv - iv as f64);
        for u in 0..cols {
            let x_m = (u as f64 + 0.5 - cols as f64 / 2.0) * extent_u_m / cols as f64;
            let x_norm = x_m / (extent_u_m / 2.0);
            let lu = (x_m + extent_u_m / 2.0) / model.texture_cell_m;
            let iu = lu as usize;
            let tu = smooth(lu - iu as f64);
            let node = |i: usize, j: usize| {
                lattice[i.min(nodes_v - 1) * nodes_u + j.min(nodes_u - 1)] as f64
            };
            let texture = (node(iv, iu) * (1.0 - tu) + node(iv, iu + 1) * tu) * (1.0 - tv)
                + (node(iv + 1, iu) * (1.0 - tu) + node(iv + 1, iu + 1) * tu) * tv;
            let grain = symmetric_uniform(rng.next_u32()) as f64 * model.grain_dn;
            let vignette = -model.vignetting_dn * 0.5 * (x_norm * x_norm + y_norm * y_norm);
            let grey = texture + grain + vignette;
            for c in 0..3 {
                let value = model.base_rgb_dn[c]
                    + grey
                    + gradient_u_dn[c] * x_norm
                    + gradient_v_dn[c] * y_norm;
                out.push(value as f32);
            }
        }
    }
    out
}
