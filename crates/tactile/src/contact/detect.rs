//! The contact detector behind every contact function: the press, not the lighting.
//!
//! A frame is modelled as `img_c(p) = g_c(p)·bg_c(p) + press + noise`: a smooth per-channel gain
//! field `g` (exposure, white balance, illumination drift, vignetting changes) times the
//! no-contact reference, plus the press, plus sensor noise. The detector
//!
//! 1. estimates `g` per channel as a polynomial of degree [`GAIN_DEGREE`] in the image
//!    coordinates (scaled to `[−1, 1]` along each axis: any resolution and aspect ratio), fitted
//!    by least squares to the ratio `(img + 1)/(bg + 1)`, refitted without the outliers beyond
//!    2.5 σ, then fitted again with the press candidates (the first fit's residual above
//!    `threshold`, grown by `min(H, W) / `[`DILATE_DIVISOR`] px) left out;
//! 2. but only where the lighting changed (the compensation is **off** otherwise, and the
//!    residual exactly `img − bg`, as for the simulator's own imprints): among the pixels whose
//!    raw difference stays within `threshold` (and farther than `min(H, W) / `[`QUIET_DIVISOR`] px
//!    from one that does not), the difference's median exceeds the noise, or its
//!    robust spread exceeds twice the noise (the noise measured from neighbouring pixels'
//!    differences, which a smooth field leaves alone), or fewer than a tenth of the pixels are
//!    left;
//! 3. smooths the residual with a box filter of radius `min(H, W) / `[`SMOOTHING_DIVISOR`] px
//!    (0 below 160 px: off at the simulator's 96 × 128), so that the noise of large real frames
//!    does not fray the mask;
//! 4. estimates the noise level `σ` as 1.4826 × the median absolute deviation of the residual
//!    outside the press candidates, and thresholds the magnitude `m = max_c |residual_c|` at
//!    `T = max(threshold, k·σ)`;
//! 5. when the compensation or the smoothing is on, drops connected pieces of the mask smaller
//!    than `max(min_pixels, (min(H, W) / 48)²)` pixels (specks of noise, not a press);
//! 6. peels the gel's elastic halo off each piece's outline: the rings outside the ridge of the
//!    change ([`super::halo`]);
//! 7. fills holes: background regions the mask encloses (not touching the image border) are
//!    contact with weight 0 (the flat top of a press, where the gel's surface normal, hence the
//!    image, does not change). Holes never change the column span.

use super::{halo, ContactMask};
use crate::{ImageView, TactileError};

/// Degree of the gain field's polynomial in the image coordinates.
pub const GAIN_DEGREE: usize = 3;
/// The press candidates are grown by `min(H, W) / DILATE_DIVISOR` pixels before the second fit.
pub const DILATE_DIVISOR: usize = 24;
/// The residual's smoothing radius is `min(H, W) / SMOOTHING_DIVISOR` pixels.
pub const SMOOTHING_DIVISOR: usize = 160;
/// Pieces smaller than `(min(H, W) / SPECK_DIVISOR)²` pixels are dropped (robust mode only).
pub const SPECK_DIVISOR: usize = 48;
/// The lighting test leaves out pixels within `min(H, W) / QUIET_DIVISOR` px of a raw difference
/// above the threshold (the press and the gel's halo around it).
pub const QUIET_DIVISOR: usize = 12;
/// 1 / Φ⁻¹(3/4): the MAD of a Gaussian times this is its standard deviation.
const MAD_TO_SIGMA: f32 = 1.4826;
/// Rounds of the gain fit, each without the samples beyond 2.5 σ of the previous one.
const FIT_ROUNDS: usize = 5;

/// The detector's per-pixel result for one image (see the [module docs](self)).
#[derive(Clone, Debug, PartialEq)]
pub struct ContactMap {
    height_px: usize,
    width_px: usize,
    /// Per pixel, `m − T` for contact pixels above the threshold, 0 elsewhere (and in holes).
    weight: Vec<f32>,
    in_contact: Vec<bool>,
    area_px: usize,
    threshold_dn: f32,
    noise_sigma_dn: f32,
    compensated: bool,
    smoothing_radius_px: usize,
}

impl ContactMap {
    /// Rows.
    pub fn height_px(&self) -> usize {
        self.height_px
    }

    /// Columns.
    pub fn width_px(&self) -> usize {
        self.width_px
    }

    /// Whether pixel `(u, v)` is in contact (false out of bounds).
    pub fn is_contact(&self, u: usize, v: usize) -> bool {
        u < self.width_px && v < self.height_px && self.in_contact[v * self.width_px + u]
    }

    /// The contact mask, `H×W` row-major.
    pub fn mask(&self) -> &[bool] {
        &self.in_contact
    }

    /// Per pixel, how far the magnitude rose above the threshold, `m − T` (0 outside the mask
    /// and in filled holes), `H×W` row-major: the press's strength, not its area
    /// ([`contact_centroid`](crate::contact_centroid) uses the mask's area).
    pub fn weights(&self) -> &[f32] {
        &self.weight
    }

    /// Contact pixels (filled holes included).
    pub fn area_px(&self) -> usize {
        self.area_px
    }

    /// The threshold `T` the magnitude was compared with, DN.
    pub fn threshold_dn(&self) -> f32 {
        self.threshold_dn
    }

    /// The robust noise estimate `σ` of the (smoothed) residual, DN (0 when not estimated).
    pub fn noise_sigma_dn(&self) -> f32 {
        self.noise_sigma_dn
    }

    /// Whether a gain field was divided out (false: the field was flat within the noise, or the
    /// mask is not [`robust`](ContactMask::robust)).
    pub fn compensated(&self) -> bool {
        self.compensated
    }

    /// The residual's box-smoothing radius, pixels (0: none).
    pub fn smoothing_radius_px(&self) -> usize {
        self.smoothing_radius_px
    }

    /// Takes the pixels `indices` out of the mask (weight 0).
    pub(crate) fn remove(&mut self, indices: &[usize]) {
        for &i in indices {
            self.in_contact[i] = false;
            self.weight[i] = 0.0;
        }
    }
}

/// Runs the detector (the one code path behind every contact function).
pub(crate) fn detect(
    image: ImageView<'_>,
    background: ImageView<'_>,
    mask: &ContactMask,
) -> Result<ContactMap, TactileError> {
    if image.shape() != background.shape() {
        return Err(TactileError::ShapeMismatch(
            image.shape(),
            background.shape(),
        ));
    }
    if !(mask.noise_sigmas.is_finite() && mask.noise_sigmas >= 0.0) {
        return Err(TactileError::InvalidParameter {
            name: "noise_sigmas",
            reason: format!("must be finite and non-negative, got {}", mask.noise_sigmas),
        });
    }
    let [height, width, channels] = image.shape();
    let n = height * width;
    let empty = ContactMap {
        height_px: height,
        width_px: width,
        weight: vec![0.0; n],
        in_contact: vec![false; n],
        area_px: 0,
        threshold_dn: f32::from(mask.threshold),
        noise_sigma_dn: 0.0,
        compensated: false,
        smoothing_radius_px: 0,
    };
    if n == 0 || channels == 0 {
        return Ok(empty);
    }
    let (img, bg) = (image.as_bytes(), background.as_bytes());
    let raw: Vec<f32> = img
        .iter()
        .zip(bg)
        .map(|(&a, &b)| f32::from(a) - f32::from(b))
        .collect();
    let fixed_dn = f32::from(mask.threshold);
    if !mask.robust {
        let mut map = finish(empty, &magnitude(&raw, channels), fixed_dn);
        if mask.fill_holes {
            fill_holes(&mut map);
        }
        map.area_px = map.in_contact.iter().filter(|&&c| c).count();
        return Ok(map);
    }
    let compensated = lighting_changed(&raw, [height, width, channels], fixed_dn);
    let mut residual = raw;
    if compensated {
        let shape = [height, width, channels];
        // Pass 1: the gain field from every pixel; its residual marks the press candidates.
        let first = Field::fit(img, bg, shape, None).residual(img, bg, channels);
        let candidates = dilate(
            &above(&first, channels, fixed_dn),
            height,
            width,
            (height.min(width) / DILATE_DIVISOR).max(1),
        );
        // Pass 2: the field again without the press.
        residual = Field::fit(img, bg, shape, Some(&candidates)).residual(img, bg, channels);
    }
    let radius = height.min(width) / SMOOTHING_DIVISOR;
    if radius > 0 {
        box_smooth(&mut residual, height, width, channels, radius);
    }
    let candidates = dilate(
        &above(&residual, channels, fixed_dn),
        height,
        width,
        (height.min(width) / DILATE_DIVISOR).max(1),
    );
    let sigma = noise_sigma(&residual, channels, Some(&candidates));
    let threshold_dn = fixed_dn.max(mask.noise_sigmas * sigma);
    let magnitude = magnitude(&residual, channels);
    let mut map = finish(empty, &magnitude, threshold_dn);
    map.noise_sigma_dn = sigma;
    map.compensated = compensated;
    map.smoothing_radius_px = radius;
    if compensated || radius > 0 {
        let speck = (height.min(width) / SPECK_DIVISOR)
            .pow(2)
            .max(mask.min_pixels);
        drop_specks(&mut map, speck);
    }
    if mask.peel_halo {
        halo::peel(&mut map, &magnitude, halo::max_rings(height, width));
    }
    if mask.fill_holes {
        fill_holes(&mut map);
    }
    map.area_px = map.in_contact.iter().filter(|&&c| c).count();
    Ok(map)
}

/// The residual's magnitude `max_c |r_c|` per pixel.
fn magnitude(residual: &[f32], channels: usize) -> Vec<f32> {
    residual
        .chunks_exact(channels)
        .map(|px| px.iter().fold(0.0f32, |acc, r| acc.max(r.abs())))
        .collect()
}

/// Thresholds the residual's magnitude `max_c |r_c|` ([`magnitude`]) at `threshold_dn` into
/// `map`.
fn finish(mut map: ContactMap, magnitude: &[f32], threshold_dn: f32) -> ContactMap {
    map.threshold_dn = threshold_dn;
    for (i, &m) in magnitude.iter().enumerate() {
        if m > threshold_dn {
            map.in_contact[i] = true;
            map.weight[i] = m - threshold_dn;
        }
    }
    map
}

/// Whether the frame differs from its reference by more than the press and the noise: among the
/// pixels farther than `min(H, W) / QUIET_DIVISOR` px from a raw difference above `threshold_dn`
/// (the background, for the simulator's
/// imprints), the difference's median or robust spread in some channel exceeds what the noise
/// explains (the noise measured from neighbouring pixels' differences, which a smooth field does
/// not change), or fewer than a tenth of the pixels are left.
fn lighting_changed(raw: &[f32], [height, width, channels]: [usize; 3], threshold_dn: f32) -> bool {
    let quiet = dilate(
        &above(raw, channels, threshold_dn),
        height,
        width,
        (height.min(width) / QUIET_DIVISOR).max(1),
    );
    let kept = quiet.iter().filter(|&&q| !q).count();
    if kept * 10 < height * width {
        return true;
    }
    for c in 0..channels {
        let mut steps: Vec<f32> = Vec::new();
        for v in 0..height {
            for u in 1..width {
                let (a, b) = (v * width + u - 1, v * width + u);
                if !quiet[a] && !quiet[b] {
                    steps.push(raw[b * channels + c] - raw[a * channels + c]);
                }
            }
        }
        let noise_dn = (mad_sigma(&mut steps) / std::f32::consts::SQRT_2).max(1.0);
        let mut values: Vec<f32> = raw
            .chunks_exact(channels)
            .zip(&quiet)
            .filter(|(_, &q)| !q)
            .map(|(px, _)| px[c])
            .collect();
        let centre = median(&mut values.clone()).unwrap_or(0.0);
        if centre.abs() > noise_dn || mad_sigma(&mut values) > 2.0 * noise_dn {
            return true;
        }
    }
    false
}

/// 1.4826 × the median absolute deviation of `values` (0 when empty). Reorders `values`.
fn mad_sigma(values: &mut [f32]) -> f32 {
    let Some(centre) = median(values) else {
        return 0.0;
    };
    for v in values.iter_mut() {
        *v = (*v - centre).abs();
    }
    median(values).unwrap_or(0.0) * MAD_TO_SIGMA
}

/// Pixels whose residual magnitude exceeds `threshold_dn`.
fn above(residual: &[f32], channels: usize, threshold_dn: f32) -> Vec<bool> {
    residual
        .chunks_exact(channels)
        .map(|px| px.iter().any(|r| r.abs() > threshold_dn))
        .collect()
}

/// 1.4826 × the median absolute deviation of the residual (all channels), outside `exclude`.
fn noise_sigma(residual: &[f32], channels: usize, exclude: Option<&[bool]>) -> f32 {
    let mut values: Vec<f32> = residual
        .chunks_exact(channels)
        .enumerate()
        .filter(|(i, _)| exclude.is_none_or(|e| !e[*i]))
        .flat_map(|(_, px)| px.iter().copied())
        .collect();
    let Some(centre) = median(&mut values) else {
        return 0.0;
    };
    for v in &mut values {
        *v = (*v - centre).abs();
    }
    median(&mut values).unwrap_or(0.0) * MAD_TO_SIGMA
}

/// The median (upper median for an even count), `None` when empty. Reorders `values`.
fn median(values: &mut [f32]) -> Option<f32> {
    if values.is_empty() {
        return None;
    }
    let mid = values.len() / 2;
    let (_, m, _) = values.select_nth_unstable_by(mid, f32::total_cmp);
    Some(*m)
}

/// Terms of the gain polynomial: `x^i·y^j` with `i + j ≤ GAIN_DEGREE`.
const GAIN_TERMS: usize = (GAIN_DEGREE + 1) * (GAIN_DEGREE + 2) / 2;

/// The smooth gain field: per channel, a polynomial of degree [`GAIN_DEGREE`] in the pixel
/// coordinates scaled to `[−1, 1]`, fitted by least squares to `(img + 1)/(bg + 1)` on a subsample
/// of the pixels, in [`FIT_ROUNDS`] rounds, each without the samples more than 2.5 σ (MAD) from the
/// previous round's fit.
struct Field {
    height: usize,
    width: usize,
    /// `channels × GAIN_TERMS` coefficients.
    coefficients: Vec<f64>,
}

/// The powers `1, t, t², …` of the scaled coordinate of pixel `k` of `len`.
fn powers(k: usize, len: usize) -> [f64; GAIN_DEGREE + 1] {
    let t = if len > 1 {
        2.0 * k as f64 / (len - 1) as f64 - 1.0
    } else {
        0.0
    };
    let mut out = [1.0; GAIN_DEGREE + 1];
    for i in 1..=GAIN_DEGREE {
        out[i] = out[i - 1] * t;
    }
    out
}

/// The basis at `(x, y)` powers.
fn basis(px: &[f64; GAIN_DEGREE + 1], py: &[f64; GAIN_DEGREE + 1]) -> [f64; GAIN_TERMS] {
    let mut out = [0.0; GAIN_TERMS];
    let mut k = 0;
    for total in 0..=GAIN_DEGREE {
        for j in 0..=total {
            out[k] = px[total - j] * py[j];
            k += 1;
        }
    }
    out
}

impl Field {
    fn fit(
        img: &[u8],
        bg: &[u8],
        [height, width, channels]: [usize; 3],
        exclude: Option<&[bool]>,
    ) -> Self {
        let stride = ((height * width) as f64 / 20_000.0).sqrt().floor().max(1.0) as usize;
        let mut samples: Vec<(usize, [f64; GAIN_TERMS])> = Vec::new();
        for v in (0..height).step_by(stride) {
            let py = powers(v, height);
            for u in (0..width).step_by(stride) {
                let i = v * width + u;
                if exclude.is_none_or(|e| !e[i]) {
                    samples.push((i, basis(&powers(u, width), &py)));
                }
            }
        }
        let mut coefficients = vec![0.0; channels * GAIN_TERMS];
        for c in 0..channels {
            let ratio = |i: usize| {
                (f64::from(img[i * channels + c]) + 1.0) / (f64::from(bg[i * channels + c]) + 1.0)
            };
            let mut keep = vec![true; samples.len()];
            let mut fit = constant(samples.iter().map(|(i, _)| ratio(*i)));
            for _ in 0..FIT_ROUNDS {
                if let Some(solved) = least_squares(
                    samples
                        .iter()
                        .zip(&keep)
                        .filter(|(_, &k)| k)
                        .map(|((i, b), _)| (b, ratio(*i))),
                ) {
                    fit = solved;
                }
                let residuals: Vec<f64> = samples
                    .iter()
                    .map(|(i, b)| ratio(*i) - dot(&fit, b))
                    .collect();
                let mut abs: Vec<f32> = residuals.iter().map(|r| r.abs() as f32).collect();
                let limit =
                    2.5 * f64::from(median(&mut abs).unwrap_or(0.0)) * f64::from(MAD_TO_SIGMA);
                for (k, r) in keep.iter_mut().zip(&residuals) {
                    *k = r.abs() <= limit.max(2e-3);
                }
            }
            coefficients[c * GAIN_TERMS..(c + 1) * GAIN_TERMS].copy_from_slice(&fit);
        }
        Self {
            height,
            width,
            coefficients,
        }
    }

    /// `img − (ĝ·(bg + 1) − 1)` per pixel and channel.
    fn residual(&self, img: &[u8], bg: &[u8], channels: usize) -> Vec<f32> {
        let xs: Vec<_> = (0..self.width).map(|u| powers(u, self.width)).collect();
        let mut out = vec![0.0f32; img.len()];
        for v in 0..self.height {
            let py = powers(v, self.height);
            for (u, px) in xs.iter().enumerate() {
                let b = basis(px, &py);
                for c in 0..channels {
                    let gain = dot(&self.coefficients[c * GAIN_TERMS..(c + 1) * GAIN_TERMS], &b);
                    let k = (v * self.width + u) * channels + c;
                    out[k] = (f64::from(img[k]) - (gain * (f64::from(bg[k]) + 1.0) - 1.0)) as f32;
                }
            }
        }
        out
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The constant polynomial at the median of `values` (1 without values).
fn constant(values: impl Iterator<Item = f64>) -> [f64; GAIN_TERMS] {
    let mut all: Vec<f32> = values.map(|v| v as f32).collect();
    let mut out = [0.0; GAIN_TERMS];
    out[0] = f64::from(median(&mut all).unwrap_or(1.0));
    out
}

/// Least squares by the normal equations (Gaussian elimination with partial pivoting); `None`
/// with fewer samples than terms or a singular system.
fn least_squares<'a>(
    samples: impl Iterator<Item = (&'a [f64; GAIN_TERMS], f64)>,
) -> Option<[f64; GAIN_TERMS]> {
    let mut a = [[0.0f64; GAIN_TERMS + 1]; GAIN_TERMS];
    let mut count = 0usize;
    for (b, y) in samples {
        count += 1;
        for r in 0..GAIN_TERMS {
            for c in 0..GAIN_TERMS {
                a[r][c] += b[r] * b[c];
            }
            a[r][GAIN_TERMS] += b[r] * y;
        }
    }
    if count < 4 * GAIN_TERMS {
        return None;
    }
    for col in 0..GAIN_TERMS {
        let pivot =
            (col..GAIN_TERMS).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        a.swap(col, pivot);
        if a[col][col].abs() < 1e-12 * count as f64 {
            return None;
        }
        let pivot_row = a[col];
        for (r, row) in a.iter_mut().enumerate() {
            if r != col {
                let f = row[col] / pivot_row[col];
                for (x, p) in row.iter_mut().zip(&pivot_row).skip(col) {
                    *x -= f * p;
                }
            }
        }
    }
    let mut out = [0.0; GAIN_TERMS];
    for (k, slot) in out.iter_mut().enumerate() {
        *slot = a[k][GAIN_TERMS] / a[k][k];
    }
    out.iter().all(|x| x.is_finite()).then_some(out)
}

/// Grows `mask` by `radius` pixels (a square neighbourhood), separably.
fn dilate(mask: &[bool], height: usize, width: usize, radius: usize) -> Vec<bool> {
    let mut rows = vec![false; mask.len()];
    for v in 0..height {
        let row = &mask[v * width..(v + 1) * width];
        let mut last = None;
        for (u, &m) in row.iter().enumerate() {
            if m {
                last = Some(u);
            }
            rows[v * width + u] = last.is_some_and(|l| u - l <= radius);
        }
        let mut next = None;
        for u in (0..width).rev() {
            if row[u] {
                next = Some(u);
            }
            rows[v * width + u] |= next.is_some_and(|n| n - u <= radius);
        }
    }
    let mut out = vec![false; mask.len()];
    for u in 0..width {
        let mut last = None;
        for v in 0..height {
            if rows[v * width + u] {
                last = Some(v);
            }
            out[v * width + u] = last.is_some_and(|l| v - l <= radius);
        }
        let mut next = None;
        for v in (0..height).rev() {
            if rows[v * width + u] {
                next = Some(v);
            }
            out[v * width + u] |= next.is_some_and(|n| n - v <= radius);
        }
    }
    out
}

/// In-place box mean of radius `radius` (clipped at the borders) per channel, separably.
fn box_smooth(values: &mut [f32], height: usize, width: usize, channels: usize, radius: usize) {
    let mut pass = |len: usize, lines: usize, index: &dyn Fn(usize, usize) -> usize| {
        let mut line = vec![0.0f32; len];
        let mut prefix = vec![0.0f32; len + 1];
        for l in 0..lines {
            for ch in 0..channels {
                for (x, slot) in line.iter_mut().enumerate() {
                    *slot = values[index(l, x) * channels + ch];
                }
                for x in 0..len {
                    prefix[x + 1] = prefix[x] + line[x];
                }
                for x in 0..len {
                    let (a, b) = (x.saturating_sub(radius), (x + radius + 1).min(len));
                    values[index(l, x) * channels + ch] = (prefix[b] - prefix[a]) / (b - a) as f32;
                }
            }
        }
    };
    pass(width, height, &|v, u| v * width + u);
    pass(height, width, &|u, v| v * width + u);
}

/// Drops the 8-connected pieces of the mask smaller than `min_px`.
fn drop_specks(map: &mut ContactMap, min_px: usize) {
    let (labels, pieces) = pieces(&map.in_contact, map.height_px, map.width_px, true);
    let mut size = vec![0usize; pieces];
    for piece in labels.iter().flatten() {
        size[*piece] += 1;
    }
    let specks: Vec<usize> = (0..labels.len())
        .filter(|&i| labels[i].is_some_and(|piece| size[piece] < min_px))
        .collect();
    map.remove(&specks);
}

/// The connected pieces of `mask` (8-connected with `diagonal`, else 4-connected): a label per
/// pixel (`None` outside the mask) and their number.
pub(super) fn pieces(
    mask: &[bool],
    h: usize,
    w: usize,
    diagonal: bool,
) -> (Vec<Option<usize>>, usize) {
    let mut labels = vec![None; h * w];
    let mut count = 0;
    let mut stack = Vec::new();
    for start in 0..h * w {
        if !mask[start] || labels[start].is_some() {
            continue;
        }
        labels[start] = Some(count);
        stack.push(start);
        while let Some(i) = stack.pop() {
            let (v, u) = (i / w, i % w);
            for dv in -1i64..=1 {
                for du in -1i64..=1 {
                    if (dv == 0 && du == 0) || (!diagonal && dv != 0 && du != 0) {
                        continue;
                    }
                    let (nv, nu) = (v as i64 + dv, u as i64 + du);
                    if nv < 0 || nu < 0 || nv >= h as i64 || nu >= w as i64 {
                        continue;
                    }
                    let j = nv as usize * w + nu as usize;
                    if mask[j] && labels[j].is_none() {
                        labels[j] = Some(count);
                        stack.push(j);
                    }
                }
            }
        }
        count += 1;
    }
    (labels, count)
}

/// Marks the 4-connected non-contact regions that do not touch the image border as contact
/// (weight 0).
fn fill_holes(map: &mut ContactMap) {
    let outside = outside(&map.in_contact, map.height_px, map.width_px);
    for (c, o) in map.in_contact.iter_mut().zip(&outside) {
        *c |= !o;
    }
}

/// The pixels outside `mask` that a 4-connected path outside it joins to the image border: the
/// outside of the press, not the holes it encloses.
pub(super) fn outside(mask: &[bool], h: usize, w: usize) -> Vec<bool> {
    let mut outside = vec![false; h * w];
    let mut stack: Vec<usize> = (0..h * w)
        .filter(|&i| {
            let (v, u) = (i / w, i % w);
            (v == 0 || u == 0 || v + 1 == h || u + 1 == w) && !mask[i]
        })
        .collect();
    for &i in &stack {
        outside[i] = true;
    }
    while let Some(i) = stack.pop() {
        let (v, u) = (i / w, i % w);
        let mut visit = |j: usize| {
            if !mask[j] && !outside[j] {
                outside[j] = true;
                stack.push(j);
            }
        };
        if v > 0 {
            visit(i - w);
        }
        if v + 1 < h {
            visit(i + w);
        }
        if u > 0 {
            visit(i - 1);
        }
        if u + 1 < w {
            visit(i + 1);
        }
    }
    outside
}
