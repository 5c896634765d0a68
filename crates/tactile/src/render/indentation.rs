//! The elastic layer: solve the rigid offset for the measured force, then spread the indentation.

use super::gap::check_geometry;
use super::{GapField, GelModel};
use crate::{SensorGeometry, TactileError};

/// How an [`Indentation`] was obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactState {
    /// No contact: the force is zero, or no pixel of the object is within the gel thickness of
    /// the gel (the force is then carried outside the imaged area). The depth map is all zeros and
    /// the image is the background.
    NoContact,
    /// The offset was solved: the integrated pressure equals the measured force (to 10⁻⁷ relative).
    Solved,
    /// Even pressing the object in by the whole gel thickness does not give the measured force: the
    /// offset is clamped to the thickness and the integrated pressure is less than the force.
    Saturated,
}

/// The deformation of one pad's gel: the smoothed indentation depth per pixel and how it was
/// solved.
#[derive(Clone, Debug, PartialEq)]
pub struct Indentation {
    rows: usize,
    cols: usize,
    depth_m: Vec<f32>,
    /// Half-open `[v0, v1, u0, u1]` box outside which `depth_m` is zero; `None` when all zero.
    support: Option<[usize; 4]>,
    offset_m: f64,
    force_n: f64,
    requested_force_n: f64,
    contact_px: usize,
    pixel_area_m2: f64,
    state: ContactState,
}

impl Indentation {
    /// Rows (`H`).
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Columns (`W`).
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// The smoothed indentation (how far the gel surface is pushed in along `−z_pad`) at row `v`,
    /// column `u`, metres (`≥ 0`).
    ///
    /// # Panics
    /// If the index is out of bounds.
    pub fn depth_m(&self, v: usize, u: usize) -> f32 {
        assert!(u < self.cols, "column {u} out of bounds ({})", self.cols);
        self.depth_m[v * self.cols + u]
    }

    /// The smoothed indentation, row-major, metres.
    pub fn as_slice(&self) -> &[f32] {
        &self.depth_m
    }

    /// The solved rigid offset `δ`, metres: how far the object was pressed along `−z_pad` beyond
    /// the pose of the gap field (negative when the gap field already penetrated too deep for the
    /// force). 0 for [`ContactState::NoContact`]; the gel thickness when saturated.
    pub fn offset_m(&self) -> f64 {
        self.offset_m
    }

    /// The integrated pressure `Σ p·pixel_area` at the solved offset, newtons (before spreading).
    pub fn force_n(&self) -> f64 {
        self.force_n
    }

    /// The measured normal force the solve was asked to match, newtons.
    pub fn requested_force_n(&self) -> f64 {
        self.requested_force_n
    }

    /// Pixels in contact (local indentation `> 0`, before spreading).
    pub fn contact_px(&self) -> usize {
        self.contact_px
    }

    /// Contact area, square metres (`contact_px` times the pixel area).
    pub fn contact_area_m2(&self) -> f64 {
        self.contact_px as f64 * self.pixel_area_m2
    }

    /// How the indentation was obtained.
    pub fn state(&self) -> ContactState {
        self.state
    }

    /// True when the offset was clamped to the gel thickness ([`ContactState::Saturated`]).
    pub fn is_saturated(&self) -> bool {
        self.state == ContactState::Saturated
    }

    /// Half-open `[v0, v1, u0, u1]` pixel box outside which the depth is zero.
    pub(crate) fn support(&self) -> Option<[usize; 4]> {
        self.support
    }
}

impl GelModel {
    /// Solves the gel deformation for one pad: the rigid offset `δ` such that the integrated
    /// pressure `Σ p(min(max(0, δ − gap), h))·pixel_area` equals `normal_force_n`, found by
    /// safeguarded Newton iteration (to 10⁻⁷ of the force), then spread with the Gaussian kernel of width
    /// [`spread_sigma_m`](GelModel::spread_sigma_m) (replicating the image border).
    ///
    /// Zero force, or no pixel closer than the gel thickness, gives [`ContactState::NoContact`].
    ///
    /// # Errors
    /// [`TactileError::InvalidParameter`] for a bad model, geometry or force (negative, NaN, ∞);
    /// [`TactileError::ShapeMismatch`] when the gap field is not the geometry's resolution.
    pub fn indentation(
        &self,
        gap: &GapField,
        geometry: &SensorGeometry,
        normal_force_n: f64,
    ) -> Result<Indentation, TactileError> {
        self.validate()?;
        solve(self, gap, geometry, normal_force_n)
    }
}

/// [`GelModel::indentation`] without re-validating the model.
pub(crate) fn solve(
    model: &GelModel,
    gap: &GapField,
    geometry: &SensorGeometry,
    normal_force_n: f64,
) -> Result<Indentation, TactileError> {
    check_geometry(geometry)?;
    let [rows, cols] = geometry.resolution_px;
    if gap.rows() != rows || gap.cols() != cols {
        return Err(TactileError::ShapeMismatch(
            [gap.rows(), gap.cols(), 1],
            [rows, cols, 1],
        ));
    }
    if !(normal_force_n.is_finite() && normal_force_n >= 0.0) {
        return Err(TactileError::InvalidParameter {
            name: "normal_force_n",
            reason: format!("{normal_force_n} must be finite and non-negative"),
        });
    }
    let pitch_v_m = geometry.active_area_m[0] / rows as f64;
    let pitch_u_m = geometry.active_area_m[1] / cols as f64;
    let pixel_area_m2 = pitch_v_m * pitch_u_m;
    let h = model.thickness_m;
    let mut result = Indentation {
        rows,
        cols,
        depth_m: vec![0.0; rows * cols],
        support: None,
        offset_m: 0.0,
        force_n: 0.0,
        requested_force_n: normal_force_n,
        contact_px: 0,
        pixel_area_m2,
        state: ContactState::NoContact,
    };
    // Only pixels closer than the thickness can ever touch (δ ≤ h).
    let mut candidate_px: Vec<u32> = Vec::new();
    let mut candidate_gap_m: Vec<f64> = Vec::new();
    for (i, g) in gap.as_slice().iter().enumerate() {
        if (*g as f64) < h {
            candidate_px.push(i as u32);
            candidate_gap_m.push(*g as f64);
        }
    }
    if normal_force_n == 0.0 || candidate_gap_m.is_empty() {
        return Ok(result);
    }
    // Pressure law p = k·d·(1 + s·d/h) over the candidates: the force and its derivative in δ.
    let k_area = model.effective_modulus_pa / h * pixel_area_m2;
    let s_over_h = model.stiffening / h;
    let force_and_slope = |delta: f64| -> (f64, f64) {
        let (mut force, mut slope) = (0.0f64, 0.0f64);
        for &g in &candidate_gap_m {
            let d = (delta - g).clamp(0.0, h);
            force += d * (1.0 + s_over_h * d);
            let moving = if d > 0.0 && d < h { 1.0 } else { 0.0 };
            slope += moving * (1.0 + 2.0 * s_over_h * d);
        }
        (force * k_area, slope * k_area)
    };
    let min_gap = candidate_gap_m
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let (force_hi, slope_hi) = force_and_slope(h);
    let (delta, state) = if force_hi <= normal_force_n {
        (h, ContactState::Saturated)
    } else {
        // Safeguarded Newton from the top of the bracket [min_gap, h]: F is increasing (and
        // convex until pixels bottom out), so Newton steps from above rarely leave the bracket;
        // a step that would is replaced by bisection.
        let (mut lo, mut hi) = (min_gap, h);
        let (mut delta, mut force, mut slope) = (h, force_hi, slope_hi);
        for _ in 0..100 {
            if (force - normal_force_n).abs() <= 1e-7 * normal_force_n || hi - lo <= 1e-12 {
                break;
            }
            if force < normal_force_n {
                lo = delta;
            } else {
                hi = delta;
            }
            let newton = delta - (force - normal_force_n) / slope;
            delta = if slope > 0.0 && newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            (force, slope) = force_and_slope(delta);
        }
        (delta, ContactState::Solved)
    };
    result.offset_m = delta;
    result.force_n = force_and_slope(delta).0;
    result.state = state;
    let mut raw = vec![0.0f32; rows * cols];
    let (mut v0, mut v1, mut u0, mut u1) = (rows, 0, cols, 0);
    for (&i, &g) in candidate_px.iter().zip(&candidate_gap_m) {
        let d = (delta - g).clamp(0.0, h);
        if d > 0.0 {
            let i = i as usize;
            raw[i] = d as f32;
            result.contact_px += 1;
            let (v, u) = (i / cols, i % cols);
            v0 = v0.min(v);
            v1 = v1.max(v + 1);
            u0 = u0.min(u);
            u1 = u1.max(u + 1);
        }
    }
    if result.contact_px == 0 {
        // Possible only at a vanishing force: treat as no contact.
        result.state = ContactState::NoContact;
        return Ok(result);
    }
    let box_raw = [v0, v1, u0, u1];
    if model.spread_sigma_m > 0.0 {
        let (depth, support) = spread(
            &raw,
            rows,
            cols,
            box_raw,
            model.spread_sigma_m,
            [pitch_v_m, pitch_u_m],
        );
        result.depth_m = depth;
        result.support = Some(support);
    } else {
        result.depth_m = raw;
        result.support = Some(box_raw);
    }
    Ok(result)
}

/// Normalised Gaussian taps `w[0..=2r]` for a standard deviation of `sigma_px` pixels, `r = ⌈3σ⌉`.
fn gaussian_taps(sigma_px: f64) -> Vec<f32> {
    let r = (3.0 * sigma_px).ceil().max(1.0) as i64;
    let taps: Vec<f64> = (-r..=r)
        .map(|k| (-0.5 * (k as f64 / sigma_px).powi(2)).exp())
        .collect();
    let total: f64 = taps.iter().sum();
    taps.iter().map(|t| (t / total) as f32).collect()
}

/// Separable Gaussian blur of `raw` (non-zero only inside `box_raw`), computed only where the result
/// can be non-zero; the image border is replicated. Returns the blurred field and its support box.
fn spread(
    raw: &[f32],
    rows: usize,
    cols: usize,
    box_raw: [usize; 4],
    sigma_m: f64,
    pitch_m: [f64; 2],
) -> (Vec<f32>, [usize; 4]) {
    let taps_u = gaussian_taps(sigma_m / pitch_m[1]);
    let taps_v = gaussian_taps(sigma_m / pitch_m[0]);
    let ru = taps_u.len() / 2;
    let rv = taps_v.len() / 2;
    let [v0, v1, u0, u1] = box_raw;
    let (eu0, eu1) = (u0.saturating_sub(ru), (u1 + ru).min(cols));
    let (ev0, ev1) = (v0.saturating_sub(rv), (v1 + rv).min(rows));
    // Horizontal pass on the rows that hold contact.
    let mut tmp = vec![0.0f32; rows * cols];
    for v in v0..v1 {
        let row = &raw[v * cols..(v + 1) * cols];
        let out = &mut tmp[v * cols..(v + 1) * cols];
        for u in eu0..eu1 {
            let mut acc = 0.0f32;
            if u >= ru && u + ru < cols {
                for (w, x) in taps_u.iter().zip(&row[u - ru..=u + ru]) {
                    acc += w * x;
                }
            } else {
                for (k, w) in taps_u.iter().enumerate() {
                    let j = (u + k).saturating_sub(ru).min(cols - 1);
                    acc += w * row[j];
                }
            }
            out[u] = acc;
        }
    }
    // Vertical pass on the expanded box.
    let mut depth = vec![0.0f32; rows * cols];
    for v in ev0..ev1 {
        for (k, w) in taps_v.iter().enumerate() {
            let src = (v + k).saturating_sub(rv).min(rows - 1);
            if src < v0 || src >= v1 {
                continue;
            }
            let (dst_row, src_row) = (v * cols, src * cols);
            for u in eu0..eu1 {
                depth[dst_row + u] += w * tmp[src_row + u];
            }
        }
    }
    (depth, [ev0, ev1, eu0, eu1])
}
