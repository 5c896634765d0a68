//! The paper's image transformation: translate a tactile image and fill the exposed pixels by
//! mirroring the content next to the exposed edge.
//!
//! # The mirror fold, exactly
//! For each axis separately (columns first, then rows; the map is separable, so the order does not
//! change the result): content moves by `shift` pixels (`+` = right/down). The exposed pixels are
//! filled by taking the band of `mirror_width` content pixels next to the exposed edge, reflecting
//! it across that edge, then reflecting the reflected band across its own outer edge, and so on
//! until the exposed region is covered. The `k`-th exposed pixel (`k = 0` next to the content)
//! therefore copies band pixel `b = fold(k)`, counted from the edge into the content, where
//! `m = k mod 2·width` and `fold(k) = m` if `m < width`, else `2·width − 1 − m` (a symmetric fold
//! with period `2·width`; the edge pixel is repeated). If fewer than `mirror_width` content pixels
//! remain, the band is all the remaining content. A shift that leaves no content is an error.
//!
//! ```
//! use regrasp_tactile::{shift_mirror, ImageView};
//! let row: Vec<u8> = (0..8).collect();
//! let img = ImageView::new(1, 8, 1, &row).unwrap();
//! assert_eq!(shift_mirror(img, 3, 0, 2).unwrap().as_bytes(), &[1, 1, 0, 0, 1, 2, 3, 4]);
//! assert_eq!(shift_mirror(img, -3, 0, 2).unwrap().as_bytes(), &[3, 4, 5, 6, 7, 7, 6, 6]);
//! ```

use crate::{Image, ImageView, TactileError};

/// The paper's mirror width: 15 pixels.
pub const DEFAULT_MIRROR_WIDTH_PX: usize = 15;

/// Which image axis a 1-D index map runs along (used in error messages).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    /// Columns (`u`, the `dx` shift).
    Column,
    /// Rows (`v`, the `dy` shift).
    Row,
}

impl Axis {
    fn name(self) -> &'static str {
        match self {
            Axis::Column => "column",
            Axis::Row => "row",
        }
    }
}

/// A validated 1-D shift + mirror map: output index → source index along one axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct MirrorAxis {
    len: usize,
    shift: i64,
    /// Mirror band width actually used: `min(mirror_width, remaining content)`.
    band: usize,
}

impl MirrorAxis {
    pub(crate) fn new(
        axis: Axis,
        len_px: usize,
        shift_px: i64,
        mirror_width_px: usize,
    ) -> Result<Self, TactileError> {
        if mirror_width_px == 0 {
            return Err(TactileError::InvalidParameter {
                name: "mirror_width_px",
                reason: "must be at least 1 pixel".into(),
            });
        }
        let magnitude = shift_px.unsigned_abs();
        if magnitude >= len_px as u64 {
            return Err(TactileError::NoContentLeft {
                axis: axis.name(),
                shift_px,
                len_px,
            });
        }
        let remaining = len_px - magnitude as usize;
        Ok(Self {
            len: len_px,
            shift: shift_px,
            band: mirror_width_px.min(remaining),
        })
    }

    /// The source index of output index `o` (`o < len`); always `< len`.
    #[inline]
    pub(crate) fn source(&self, o: usize) -> usize {
        let fold = |k: usize| {
            let m = k % (2 * self.band);
            if m < self.band {
                m
            } else {
                2 * self.band - 1 - m
            }
        };
        if self.shift >= 0 {
            let d = self.shift as usize;
            if o >= d {
                o - d
            } else {
                fold(d - 1 - o)
            }
        } else {
            let keep = self.len - self.shift.unsigned_abs() as usize;
            if o < keep {
                o + (self.len - keep)
            } else {
                self.len - 1 - fold(o - keep)
            }
        }
    }
}

/// The 1-D index map of a shift by `shift_px` with the mirror fold: entry `o` is the source index
/// whose value lands at output index `o`.
///
/// ```
/// use regrasp_tactile::shift::{mirror_index_map, Axis};
/// assert_eq!(mirror_index_map(Axis::Column, 8, 3, 2).unwrap(), [1, 1, 0, 0, 1, 2, 3, 4]);
/// assert!(mirror_index_map(Axis::Row, 8, -8, 2).is_err());
/// ```
pub fn mirror_index_map(
    axis: Axis,
    len_px: usize,
    shift_px: i64,
    mirror_width_px: usize,
) -> Result<Vec<usize>, TactileError> {
    let map = MirrorAxis::new(axis, len_px, shift_px, mirror_width_px)?;
    Ok((0..len_px).map(|o| map.source(o)).collect())
}

/// Translates an HWC image by `dx_px` columns (+ = right) and `dy_px` rows (+ = down), filling
/// the exposed pixels with the mirror fold of `mirror_width_px` pixels described in the
/// [module docs](self). Use [`DEFAULT_MIRROR_WIDTH_PX`] for the paper's 15.
///
/// Errors when a shift leaves no content along an axis, or when `mirror_width_px` is 0.
///
/// Note: the batch kernel shifts the *background-subtracted* image; to reproduce it with single
/// calls, shift the image and its background reference alike (see
/// [`candidate_batch`](crate::candidate_batch)).
pub fn shift_mirror(
    image: ImageView<'_>,
    dx_px: i64,
    dy_px: i64,
    mirror_width_px: usize,
) -> Result<Image, TactileError> {
    let [height, width, channels] = image.shape();
    let cols = mirror_index_map(Axis::Column, width, dx_px, mirror_width_px)?;
    let rows = mirror_index_map(Axis::Row, height, dy_px, mirror_width_px)?;
    let src = image.as_bytes();
    let mut out = Vec::with_capacity(src.len());
    for &v in &rows {
        let src_row = &src[v * width * channels..(v + 1) * width * channels];
        for &u in &cols {
            out.extend_from_slice(&src_row[u * channels..(u + 1) * channels]);
        }
    }
    Image::from_vec(height, width, channels, out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn fold_reference(k: usize, band: usize) -> usize {
        // Walk the reflections one band at a time, as the definition reads.
        let mut pos = 0usize;
        let mut forward = true;
        for _ in 0..k {
            if forward && pos + 1 == band {
                forward = false; // reflect: repeat the band's outer pixel
            } else if !forward && pos == 0 {
                forward = true;
            } else if forward {
                pos += 1;
            } else {
                pos -= 1;
            }
        }
        pos
    }

    #[test]
    fn issue_examples() {
        let row: Vec<u8> = (0..8).collect();
        let img = ImageView::new(1, 8, 1, &row).unwrap();
        assert_eq!(
            shift_mirror(img, 3, 0, 2).unwrap().as_bytes(),
            &[1, 1, 0, 0, 1, 2, 3, 4]
        );
        assert_eq!(
            shift_mirror(img, -3, 0, 2).unwrap().as_bytes(),
            &[3, 4, 5, 6, 7, 7, 6, 6]
        );
        // The same along rows.
        let col = ImageView::new(8, 1, 1, &row).unwrap();
        assert_eq!(
            shift_mirror(col, 0, 3, 2).unwrap().as_bytes(),
            &[1, 1, 0, 0, 1, 2, 3, 4]
        );
    }

    #[test]
    fn long_shift_folds_repeatedly_and_short_content_is_the_band() {
        // 10 px, width 3, shift +7: content 0 1 2 remains (band = 3), 7 exposed pixels.
        // k = 0..6 → b = 0 1 2 2 1 0 0, written right to left from the edge.
        assert_eq!(
            mirror_index_map(Axis::Column, 10, 7, 3).unwrap(),
            [0, 0, 1, 2, 2, 1, 0, 0, 1, 2]
        );
        // Only 2 px of content remain with width 15: the band is those 2 pixels.
        assert_eq!(
            mirror_index_map(Axis::Column, 6, -4, 15).unwrap(),
            [4, 5, 5, 4, 4, 5]
        );
        // A one-pixel remainder fills everything with that pixel.
        assert_eq!(mirror_index_map(Axis::Row, 4, 3, 15).unwrap(), [0, 0, 0, 0]);
    }

    #[test]
    fn shifts_leaving_no_content_are_errors() {
        let data = vec![0u8; 4 * 5 * 3];
        let img = ImageView::new(4, 5, 3, &data).unwrap();
        for (dx, dy) in [
            (5, 0),
            (-5, 0),
            (0, 4),
            (0, -4),
            (i64::MIN, 0),
            (0, i64::MAX),
        ] {
            let err = shift_mirror(img, dx, dy, 15).unwrap_err();
            assert!(
                matches!(err, TactileError::NoContentLeft { .. }),
                "{dx},{dy}: {err}"
            );
        }
        assert!(shift_mirror(img, 4, 3, 15).is_ok());
        assert!(matches!(
            shift_mirror(img, 0, 0, 0),
            Err(TactileError::InvalidParameter { .. })
        ));
    }

    fn image_strategy() -> impl Strategy<Value = (usize, usize, usize, Vec<u8>)> {
        (1usize..24, 1usize..24, 1usize..4).prop_flat_map(|(h, w, c)| {
            (
                Just(h),
                Just(w),
                Just(c),
                proptest::collection::vec(any::<u8>(), h * w * c),
            )
        })
    }

    proptest! {
        #[test]
        fn zero_shift_is_identity((h, w, c, data) in image_strategy(), width in 1usize..20) {
            let img = ImageView::new(h, w, c, &data).unwrap();
            let out = shift_mirror(img, 0, 0, width).unwrap();
            prop_assert_eq!(out.as_bytes(), &data[..]);
        }

        #[test]
        fn kept_content_is_shifted_and_fill_is_its_mirror(
            (h, w, c, data) in image_strategy(),
            sx in -1.0f64..1.0,
            sy in -1.0f64..1.0,
            width in 1usize..20,
        ) {
            // Shifts strictly inside (−len, len).
            let dx = (sx * (w as f64 - 1.0)).round() as i64;
            let dy = (sy * (h as f64 - 1.0)).round() as i64;
            let img = ImageView::new(h, w, c, &data).unwrap();
            let out = shift_mirror(img, dx, dy, width).unwrap();
            // Per-axis source, straight from the definition.
            let source = |o: usize, len: usize, d: i64| -> usize {
                let keep_lo = d.max(0) as usize;
                let keep_hi = (len as i64 + d.min(0)) as usize; // exclusive
                let band = width.min(keep_hi - keep_lo);
                if o < keep_lo {
                    // exposed on the low side: band runs from the edge (keep_lo) upwards
                    let b = fold_reference(keep_lo - 1 - o, band);
                    (keep_lo + b) as i64 - d
                } else if o >= keep_hi {
                    let b = fold_reference(o - keep_hi, band);
                    (keep_hi - 1 - b) as i64 - d
                } else {
                    o as i64 - d
                }
                .try_into()
                .unwrap()
            };
            for v in 0..h {
                for u in 0..w {
                    let (sv, su) = (source(v, h, dy), source(u, w, dx));
                    for ch in 0..c {
                        prop_assert_eq!(out.get(v, u, ch), img.get(sv, su, ch), "at v={} u={}", v, u);
                    }
                }
            }
        }

        #[test]
        fn every_filled_pixel_equals_its_mirror_source(
            len in 2usize..60,
            s in -1.0f64..1.0,
            width in 1usize..20,
        ) {
            // On a ramp image (value = index), the output equals the index map, and each filled
            // pixel equals the output pixel it mirrors: the exposed pixel k reflects to
            // the output pixel on the other side of the nearest fold edge.
            let d = (s * (len as f64 - 1.0)).round() as i64;
            let map = mirror_index_map(Axis::Column, len, d, width).unwrap();
            let keep_lo = d.max(0) as usize;
            let keep_hi = (len as i64 + d.min(0)) as usize;
            let band = width.min(keep_hi - keep_lo);
            for o in 0..len {
                if o < keep_lo {
                    // Reflection across the edge at keep_lo − ½ … and the folds further out.
                    let k = keep_lo - 1 - o;
                    let mirror = if k < band { keep_lo + k } else {
                        // within the exposed area: the pixel mirrored across the fold edge
                        let fold_edge = keep_lo - (k / band) * band; // edge at fold_edge − ½
                        2 * fold_edge - 1 - o
                    };
                    prop_assert_eq!(map[o], map[mirror], "o={}", o);
                } else if o >= keep_hi {
                    let k = o - keep_hi;
                    let mirror = if k < band { keep_hi - 1 - k } else {
                        let fold_edge = keep_hi + (k / band) * band;
                        2 * fold_edge - 1 - o
                    };
                    prop_assert_eq!(map[o], map[mirror], "o={}", o);
                }
            }
        }
    }
}
