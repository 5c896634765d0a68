//! Contact detection against a no-contact reference and the contact-patch centroid, for the
//! centroid-centering baseline policy, the planner's contact check and the failure diagnostics.
//!
//! # The contact mask
//! Every function here goes through one detector, [`contact_map`] (the [`detect`] module): it
//! divides out a smooth per-channel gain field between the frame and its reference (exposure,
//! white balance, illumination drift, vignetting: what changes between a real sensor's
//! background and its press frames), thresholds the residual's magnitude
//! `m = max_c |residual_c|` at `T = max(threshold, k·σ)` (`σ` the residual's robust noise level),
//! drops specks, peels the gel's elastic halo off the press's outline ([`halo`]: the slope of
//! the change outside its ridge, where the gel bends toward the object without touching it) and
//! fills the holes the press's flat top leaves. Where the gain field is flat within the noise
//! (the simulator's own imprints: exact backgrounds, 1 DN noise) and the image is small (no
//! smoothing), the residual is exactly `img − bg` and the mask is the global threshold's,
//! `m > threshold`, less the halo. The centroid is the mask's area centroid, filled holes
//! included: the centre of the patch the object indents (until session 26 each pixel weighed
//! `m − T`, which pulled the centroid toward the steep rim of a press: 0.09 of the contact
//! radius off on the simulator's own imprints against 0.01 for the area). An image with fewer
//! than `min_pixels` contact pixels has no contact: [`contact_centroid`] returns `None` (never
//! NaN).
//!
//! ```
//! use regrasp_tactile::{contact_centroid, ContactMask, Image, PadSide, SensorGeometry};
//! let geometry = SensorGeometry::new([4, 4], [0.004, 0.004]).unwrap(); // 1 px per mm
//! let bg = Image::zeros(4, 4, 1);
//! let mut img = Image::zeros(4, 4, 1);
//! img.as_bytes_mut()[4 + 3] = 200; // row 1, column 3
//! let mask = ContactMask { threshold: 10, min_pixels: 1, ..ContactMask::default() };
//! let c = contact_centroid(&geometry, PadSide::Left, img.view(), bg.view(), &mask)
//!     .unwrap()
//!     .unwrap();
//! assert_eq!(c.pixel_uv, [3.0, 1.0]);
//! assert_eq!(c.area_px, 1);
//! // Column 3 is 1.5 mm right of the centre (+y on the left pad); row 1 is 0.5 mm up (+z).
//! assert!((c.in_hand_m[0] - 0.0015).abs() < 1e-12 && (c.in_hand_m[1] - 0.0005).abs() < 1e-12);
//! assert!(contact_centroid(&geometry, PadSide::Left, bg.view(), bg.view(), &mask).unwrap().is_none());
//! ```

pub mod cases;
pub mod detect;
pub mod halo;

pub use detect::ContactMap;

use crate::{ImageView, PadSide, SensorGeometry, TactileError};

/// Parameters of the contact detector (see the [module docs](self) and [`detect`]).
///
/// [`ContactMask::default`] is the detector for real and simulated sensors alike;
/// [`ContactMask::global_threshold`] is the plain global threshold `max_c |img − bg| > threshold`
/// (the detector before 2026-12-18), for comparisons.
///
/// ```
/// use regrasp_tactile::ContactMask;
/// let json = r#"{ "threshold": 12, "min_pixels": 8 }"#; // older configs still read
/// let mask: ContactMask = serde_json::from_str(json).unwrap();
/// assert_eq!(mask, ContactMask::default());
/// assert!(!ContactMask::global_threshold().robust);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct ContactMask {
    /// The smallest threshold on the residual magnitude, DN (0–255): a pixel is in contact when
    /// its largest absolute channel residual exceeds `max(threshold, noise_sigmas·σ)`.
    pub threshold: u8,
    /// Fewer contact pixels than this means no contact (guards against isolated noisy pixels).
    pub min_pixels: usize,
    /// `k` of the noise threshold `k·σ`, `σ` the residual's robust (MAD) noise level. 0 turns it
    /// off. Used only when `robust`.
    pub noise_sigmas: f32,
    /// Estimate and divide out the smooth gain field, smooth large images, estimate the noise,
    /// drop specks ([`detect`]). False: the plain global threshold.
    pub robust: bool,
    /// Count the regions the mask encloses (the press's flat top) as contact, with weight 0.
    pub fill_holes: bool,
    /// Peel the gel's elastic halo off the mask: the outer slope of the change beyond its ridge,
    /// where the gel bends toward the object without touching it ([`halo`]). Used only when
    /// `robust`.
    pub peel_halo: bool,
}

impl Default for ContactMask {
    /// `threshold = 12` (≈ 5 % of full scale), `min_pixels = 8`, `noise_sigmas = 5`, robust,
    /// the halo peeled, holes filled.
    fn default() -> Self {
        Self {
            threshold: 12,
            min_pixels: 8,
            noise_sigmas: 5.0,
            robust: true,
            fill_holes: true,
            peel_halo: true,
        }
    }
}

impl ContactMask {
    /// The plain global threshold at the default `threshold` and `min_pixels`:
    /// `max_c |img − bg| > 12`, no compensation, no halo peel, no hole filling (the contact mask
    /// before 2026-12-18).
    pub fn global_threshold() -> Self {
        Self {
            robust: false,
            fill_holes: false,
            peel_halo: false,
            ..Self::default()
        }
    }
}

/// The contact detector's result for one image against its no-contact reference (see
/// [`detect`]): the mask, the centroid weights, the threshold and noise level it used.
///
/// ```
/// use regrasp_tactile::{contact_map, ContactMask, Image};
/// let bg = Image::zeros(20, 20, 3);
/// let mut img = bg.clone();
/// for v in 5..10 {
///     for u in 5..10 {
///         img.as_bytes_mut()[(v * 20 + u) * 3] = 90;
///     }
/// }
/// let map = contact_map(img.view(), bg.view(), &ContactMask::default()).unwrap();
/// assert_eq!(map.area_px(), 25);
/// assert!(map.is_contact(7, 7) && !map.is_contact(12, 7));
/// assert!(!map.compensated());
/// ```
pub fn contact_map(
    image: ImageView<'_>,
    background: ImageView<'_>,
    mask: &ContactMask,
) -> Result<ContactMap, TactileError> {
    detect::detect(image, background, mask)
}

/// The contact patch of one pad.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactCentroid {
    /// Area centroid of the contact mask in pixel coordinates `(u, v)` (pixel indices,
    /// fractional).
    pub pixel_uv: [f64; 2],
    /// The same point in the pad frame `(x_pad, y_pad)`, metres.
    pub in_pad_m: [f64; 2],
    /// The same point as `(y_hand, z_hand)`, metres.
    pub in_hand_m: [f64; 2],
    /// Number of contact pixels.
    pub area_px: usize,
}

/// The per-pixel raw difference magnitude `max_c |img − bg|`, `H×W` row-major (before any
/// compensation: the contact functions use [`contact_map`]).
///
/// ```
/// use regrasp_tactile::{contact_magnitude, ImageView};
/// let img = [10u8, 0, 200, 50];
/// let bg = [0u8, 30, 100, 50];
/// let m = contact_magnitude(ImageView::new(1, 2, 2, &img).unwrap(), ImageView::new(1, 2, 2, &bg).unwrap());
/// assert_eq!(m.unwrap(), vec![30, 100]);
/// ```
pub fn contact_magnitude(
    image: ImageView<'_>,
    background: ImageView<'_>,
) -> Result<Vec<u8>, TactileError> {
    if image.shape() != background.shape() {
        return Err(TactileError::ShapeMismatch(
            image.shape(),
            background.shape(),
        ));
    }
    let channels = image.channels().max(1);
    Ok(image
        .as_bytes()
        .chunks_exact(channels)
        .zip(background.as_bytes().chunks_exact(channels))
        .map(|(px, bg)| {
            px.iter()
                .zip(bg)
                .map(|(&a, &b)| a.abs_diff(b))
                .max()
                .unwrap_or(0)
        })
        .collect())
}

/// The first and last image columns (`u`, pixel indices) that hold a contact pixel of
/// [`contact_map`] (see the [module docs](self)), or `None` when the image has fewer than `mask.min_pixels` contact
/// pixels. A contact that stops short of a lateral image border shows where an object ends
/// along the pad's `u` axis.
///
/// ```
/// use regrasp_tactile::{contact_column_span, ContactMask, Image};
/// let bg = Image::zeros(2, 6, 1);
/// let mut img = Image::zeros(2, 6, 1);
/// img.as_bytes_mut()[2] = 200; // row 0, column 2
/// img.as_bytes_mut()[6 + 4] = 200; // row 1, column 4
/// let mask = ContactMask { threshold: 10, min_pixels: 1, ..ContactMask::default() };
/// assert_eq!(contact_column_span(img.view(), bg.view(), &mask).unwrap(), Some((2, 4)));
/// assert_eq!(contact_column_span(bg.view(), bg.view(), &mask).unwrap(), None);
/// ```
pub fn contact_column_span(
    image: ImageView<'_>,
    background: ImageView<'_>,
    mask: &ContactMask,
) -> Result<Option<(usize, usize)>, TactileError> {
    let map = contact_map(image, background, mask)?;
    if map.area_px() == 0 || map.area_px() < mask.min_pixels {
        return Ok(None);
    }
    let width = map.width_px().max(1);
    let (mut first, mut last) = (usize::MAX, 0usize);
    for row in map.mask().chunks_exact(width) {
        if let Some(u) = row.iter().position(|&c| c) {
            first = first.min(u);
        }
        if let Some(u) = row.iter().rposition(|&c| c) {
            last = last.max(u);
        }
    }
    Ok(Some((first, last)))
}

/// The contact-patch centroid of one pad's image against its no-contact reference (the area
/// centroid of [`contact_map`]'s mask), or `None` without contact. The image must have the
/// geometry's resolution.
pub fn contact_centroid(
    geometry: &SensorGeometry,
    pad: PadSide,
    image: ImageView<'_>,
    background: ImageView<'_>,
    mask: &ContactMask,
) -> Result<Option<ContactCentroid>, TactileError> {
    geometry.validate()?;
    let [height, width] = geometry.resolution_px;
    if [image.height_px(), image.width_px()] != [height, width] {
        return Err(TactileError::ShapeMismatch(
            image.shape(),
            [height, width, image.channels()],
        ));
    }
    let map = contact_map(image, background, mask)?;
    let area = map.area_px();
    if area == 0 || area < mask.min_pixels {
        return Ok(None);
    }
    let (mut sum_u, mut sum_v) = (0.0f64, 0.0f64);
    for (v, row) in map.mask().chunks_exact(width).enumerate() {
        for (u, _) in row.iter().enumerate().filter(|(_, &c)| c) {
            sum_u += u as f64;
            sum_v += v as f64;
        }
    }
    let pixel_uv = [sum_u / area as f64, sum_v / area as f64];
    let in_pad_m = geometry.pixel_to_pad_m(pixel_uv);
    Ok(Some(ContactCentroid {
        pixel_uv,
        in_pad_m,
        in_hand_m: geometry.pad_m_to_hand(pad, in_pad_m),
        area_px: area,
    }))
}

/// The hand motion `(dy, dz)` in metres that brings the mean of the pads' contact centroids to
/// the pad centre (the centroid-centering baseline). Moving the hand by `d` moves a contact at
/// `c` (hand frame) to `c − d`, so the motion is the mean centroid itself. A pad without contact
/// is left out of the mean; `None` when neither pad has contact.
///
/// ```
/// use regrasp_tactile::{centering_motion, ContactCentroid};
/// let at = |y, z| ContactCentroid { pixel_uv: [0.0; 2], in_pad_m: [0.0; 2], in_hand_m: [y, z], area_px: 10 };
/// assert_eq!(centering_motion(Some(&at(0.002, 0.0)), Some(&at(0.004, -0.002))), Some([0.003, -0.001]));
/// assert_eq!(centering_motion(None, Some(&at(0.004, -0.002))), Some([0.004, -0.002]));
/// assert_eq!(centering_motion(None, None), None);
/// ```
pub fn centering_motion(
    left: Option<&ContactCentroid>,
    right: Option<&ContactCentroid>,
) -> Option<[f64; 2]> {
    let present: Vec<[f64; 2]> = [left, right]
        .into_iter()
        .flatten()
        .map(|c| c.in_hand_m)
        .collect();
    if present.is_empty() {
        return None;
    }
    let n = present.len() as f64;
    Some([
        present.iter().map(|p| p[0]).sum::<f64>() / n,
        present.iter().map(|p| p[1]).sum::<f64>() / n,
    ])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Image;

    fn disc(h: usize, w: usize, centre_uv: [f64; 2], radius_px: f64, value: u8) -> Image {
        let mut img = Image::zeros(h, w, 3);
        for v in 0..h {
            for u in 0..w {
                let (du, dv) = (u as f64 - centre_uv[0], v as f64 - centre_uv[1]);
                if du * du + dv * dv <= radius_px * radius_px {
                    for c in 0..3 {
                        img.as_bytes_mut()[(v * w + u) * 3 + c] = value / (c as u8 + 1);
                    }
                }
            }
        }
        img
    }

    #[test]
    fn centroid_of_a_disc_is_its_centre_and_noise_below_threshold_is_ignored() {
        let g = SensorGeometry::default();
        let mut img = disc(96, 128, [30.0, 60.0], 6.0, 120);
        // Low-level noise everywhere (below the threshold).
        for (i, b) in img.as_bytes_mut().iter_mut().enumerate() {
            *b = b.saturating_add((i % 7) as u8);
        }
        let bg = Image::zeros(96, 128, 3);
        let c = contact_centroid(
            &g,
            PadSide::Right,
            img.view(),
            bg.view(),
            &ContactMask::default(),
        )
        .unwrap()
        .unwrap();
        assert!(
            (c.pixel_uv[0] - 30.0).abs() < 0.15 && (c.pixel_uv[1] - 60.0).abs() < 0.15,
            "{c:?}"
        );
        assert!(c.area_px > 100 && c.area_px < 130, "{}", c.area_px);
        // Right pad: a contact left of the image centre (u < 63.5) is at +y_hand; below the
        // centre (v > 47.5) is at −z_hand.
        assert!(c.in_hand_m[0] > 0.0 && c.in_hand_m[1] < 0.0);
        assert!((c.in_hand_m[0] - (63.5 - 30.0) * 0.00025).abs() < 2e-5);
    }

    #[test]
    fn no_contact_is_none_and_shapes_are_checked() {
        let g = SensorGeometry::default();
        let bg = disc(96, 128, [64.0, 48.0], 80.0, 90); // a non-uniform reference
        let mask = ContactMask::default();
        assert!(
            contact_centroid(&g, PadSide::Left, bg.view(), bg.view(), &mask)
                .unwrap()
                .is_none()
        );
        // A few isolated pixels are not a contact.
        let mut img = bg.clone();
        img.as_bytes_mut()[0] = 255;
        assert!(
            contact_centroid(&g, PadSide::Left, img.view(), bg.view(), &mask)
                .unwrap()
                .is_none()
        );
        let small = Image::zeros(10, 10, 3);
        assert!(contact_centroid(&g, PadSide::Left, small.view(), small.view(), &mask).is_err());
        assert!(contact_magnitude(img.view(), small.view()).is_err());
    }

    #[test]
    fn centering_motion_moves_the_contact_to_the_centre() {
        // A contact at the same hand point seen by both pads: the centering motion, applied as a
        // pixel shift, brings each imprint's centroid to the image centre.
        let g = SensorGeometry::default();
        let bg = Image::zeros(96, 128, 3);
        let left = disc(96, 128, [90.0, 30.0], 5.0, 150);
        // The right pad sees y mirrored: u ↦ 127 − u.
        let right = disc(96, 128, [127.0 - 90.0, 30.0], 5.0, 150);
        let mask = ContactMask::default();
        let cl = contact_centroid(&g, PadSide::Left, left.view(), bg.view(), &mask).unwrap();
        let cr = contact_centroid(&g, PadSide::Right, right.view(), bg.view(), &mask).unwrap();
        let (cl, cr) = (cl.unwrap(), cr.unwrap());
        assert!((cl.in_hand_m[0] - cr.in_hand_m[0]).abs() < 1e-9);
        let d = centering_motion(Some(&cl), Some(&cr)).unwrap();
        for (pad, c) in [(PadSide::Left, cl), (PadSide::Right, cr)] {
            let [du, dv] = g.pixel_shift_for_hand_motion_f64(pad, d);
            assert!((c.pixel_uv[0] + du - 63.5).abs() < 1e-6, "{pad:?}");
            assert!((c.pixel_uv[1] + dv - 47.5).abs() < 1e-6, "{pad:?}");
        }
    }
}
