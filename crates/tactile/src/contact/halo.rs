//! The gel's elastic halo: the ring outside a press where the gel bends down toward the object
//! without touching it.
//!
//! Around a sharp edge (a box face) the image change peaks one or two pixels outside the edge,
//! where the gel's surface is steepest, and decays outward over several more; a threshold just
//! above the noise floor takes that whole slope into the mask, and a 6 × 6 mm face came out twice
//! its area. What the object indents lies inside the ridge of the change, so the halo is peeled
//! (robust mode only, before the holes are filled): per piece of the mask (with its holes), the
//! pixels are sorted into rings by their city-block distance to the outside (1: the boundary;
//! the image border is not outside, so a press cut by it keeps its cut edge), and the rings
//! outside the **ridge**, the first ring from the outside whose mean change is not lower than
//! that of the ring inside it, leave the mask (at most [`max_rings`] of them). Inside the ridge
//! the change falls again (a face's flat top, a sphere's cap), so the inside is never peeled;
//! a ring's mean over the whole outline is what makes the ridge stand out of the fabric weave
//! and the sensor noise, which vary from pixel to pixel. A piece that would keep fewer rings
//! inside its ridge than it loses outside it is left whole: a thin line is no press with a halo
//! (on a gel without a skin, a cylinder lying across the pad images as its two edges only).
//!
//! On a gel without a skin the image cannot tell a smooth press's edge from its halo: a
//! sphere's change peaks a few pixels inside the overlap, and the peel reads it small
//! (BENCHMARKS.md, "Contact detection on real-sensor effects"; `ContactMask::peel_halo` turns
//! it off).
//!
//! ```
//! use regrasp_tactile::{contact_map, ContactMask, Image};
//! // A 9 × 9 px press of 20 DN in rings of 60, 40 and 20 DN decaying outward.
//! let bg = Image::zeros(48, 48, 1);
//! let mut img = bg.clone();
//! for v in 0..48usize {
//!     for u in 0..48usize {
//!         let ring = u.abs_diff(24).max(v.abs_diff(24)) as i64 - 5;
//!         img.as_bytes_mut()[v * 48 + u] = match ring {
//!             ..0 => 20,
//!             0 => 60,
//!             1 => 40,
//!             2 => 20,
//!             _ => 0,
//!         };
//!     }
//! }
//! let kept = ContactMask { peel_halo: false, ..ContactMask::default() };
//! let unpeeled = contact_map(img.view(), bg.view(), &kept).unwrap();
//! assert_eq!(unpeeled.area_px(), 15 * 15); // the press and its whole halo
//! let peeled = contact_map(img.view(), bg.view(), &ContactMask::default()).unwrap();
//! assert_eq!(peeled.area_px(), 11 * 11); // the press and the ridge
//! assert!(peeled.is_contact(19, 24) && !peeled.is_contact(18, 24));
//! ```

use super::detect::{outside, pieces, ContactMap};

/// At most `min(H, W) / MAX_RINGS_DIVISOR` rings are peeled ([`max_rings`]).
pub const MAX_RINGS_DIVISOR: usize = 12;

/// The most rings peeled off a press in an image of `height × width` px: the widest halo the
/// renderer draws (4–6 px at 96 × 128, scaling with the resolution) with room to spare.
pub fn max_rings(height_px: usize, width_px: usize) -> usize {
    (height_px.min(width_px) / MAX_RINGS_DIVISOR).max(1)
}

/// Peels the halo off `map` (see the [module docs](self)); `magnitude` is the change magnitude
/// per pixel (row-major).
pub(crate) fn peel(map: &mut ContactMap, magnitude: &[f32], max_rings: usize) {
    let (h, w) = (map.height_px(), map.width_px());
    // The press with the holes its flat top leaves (peeled from its outer edge only).
    let solid: Vec<bool> = outside(map.mask(), h, w).iter().map(|&o| !o).collect();
    let depth = depth_px(&solid, h, w);
    let (labels, pieces) = pieces(&solid, h, w, false);
    // Per piece, the mean magnitude of each ring (depth 1 = the boundary), up to one past the
    // deepest ring that may be peeled, and the piece's deepest ring.
    let rings = max_rings + 1;
    let mut sum = vec![0.0f64; pieces * rings];
    let mut count = vec![0usize; pieces * rings];
    let mut deepest = vec![0usize; pieces];
    for i in 0..h * w {
        let (Some(piece), d) = (labels[i], depth[i]) else {
            continue;
        };
        if d != usize::MAX {
            deepest[piece] = deepest[piece].max(d);
        }
        if (1..=rings).contains(&d) {
            sum[piece * rings + d - 1] += f64::from(magnitude[i]);
            count[piece * rings + d - 1] += 1;
        }
    }
    // The ridge: the first ring, from the outside, not darker than the ring inside it; a piece
    // that would keep fewer rings inside its ridge than it loses outside it (a thin line: the
    // two edges of a broad flat press cut by the image border on a bare gel) is not a press
    // with a halo, and keeps them all.
    let ridge: Vec<usize> = (0..pieces)
        .map(|piece| {
            let mean = |k: usize| {
                let n = count[piece * rings + k];
                (n > 0).then(|| sum[piece * rings + k] / n as f64)
            };
            (0..max_rings)
                .find(|&k| match (mean(k), mean(k + 1)) {
                    (Some(outer), Some(inner)) => outer >= inner,
                    _ => true,
                })
                .unwrap_or(max_rings)
        })
        .zip(&deepest)
        .map(|(ridge, &deepest)| if 2 * ridge < deepest { ridge } else { 0 })
        .collect();
    let mask = map.mask();
    let leave: Vec<usize> = (0..h * w)
        .filter(|&i| mask[i] && labels[i].is_some_and(|piece| depth[i] <= ridge[piece]))
        .collect();
    map.remove(&leave);
}

/// Per mask pixel, its city-block distance to the nearest pixel outside the mask (1 on the
/// mask's boundary; the image border does not count as outside, so a press cut by it is peeled
/// only where its edge is in view); 0 outside the mask, `usize::MAX` for a mask without outside.
fn depth_px(mask: &[bool], h: usize, w: usize) -> Vec<usize> {
    let mut d: Vec<usize> = mask
        .iter()
        .map(|&m| if m { usize::MAX } else { 0 })
        .collect();
    for v in 0..h {
        for u in 0..w {
            let i = v * w + u;
            if d[i] == 0 {
                continue;
            }
            if v > 0 {
                d[i] = d[i].min(d[i - w].saturating_add(1));
            }
            if u > 0 {
                d[i] = d[i].min(d[i - 1].saturating_add(1));
            }
        }
    }
    for v in (0..h).rev() {
        for u in (0..w).rev() {
            let i = v * w + u;
            if d[i] == 0 {
                continue;
            }
            if v + 1 < h {
                d[i] = d[i].min(d[i + w].saturating_add(1));
            }
            if u + 1 < w {
                d[i] = d[i].min(d[i + 1].saturating_add(1));
            }
        }
    }
    d
}
