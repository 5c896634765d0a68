//! Sensor geometry: image resolution, active area, and the paper's linear hand ↔ pixel map per pad.
//!
//! The map is `x_px = r_x / w_x · x_hand` (Hogan, Bauza et al. 2018, Eq. 2), applied per image axis
//! with each pad's orientation relative to the hand. The orientation is the one fixed in
//! `ARCHITECTURE.md` ("Frames and naming"), reproduced here:
//!
//! | pad | finger at | gel faces | `u` (columns) along | `v` (rows) along |
//! |---|---|---|---|---|
//! | left | −x_hand | +x_hand | +y_hand | −z_hand |
//! | right | +x_hand | −x_hand | −y_hand | −z_hand |
//!
//! The pad frame's `x_pad`/`y_pad` axes run along `u`/`v`. A hand motion `d = (dy, dz)` moves the
//! object by `−d` relative to the hand, so its imprint moves by `Δu = −(d·û)·W/w_u` and
//! `Δv = −(d·v̂)·H/w_v` pixels: moving the hand +y shifts the left imprint left (−u) and the right
//! imprint right (+u); moving the hand up (+z) shifts both imprints down (+v).
//!
//! ```
//! use regrasp_tactile::{PadSide, SensorGeometry};
//! let g = SensorGeometry::default(); // 96 × 128 px over 24 × 32 mm: 4 px per mm
//! // Hand 2 mm along +y and 1 mm up:
//! assert_eq!(g.pixel_shift_for_hand_motion(PadSide::Left, [0.002, 0.001]), [-8, 4]);
//! assert_eq!(g.pixel_shift_for_hand_motion(PadSide::Right, [0.002, 0.001]), [8, 4]);
//! ```

use crate::TactileError;

/// Which finger a pad sits on. The left finger is at −x of the hand frame, the right at +x.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PadSide {
    /// The pad on the finger at −x_hand (gel facing +x_hand).
    Left,
    /// The pad on the finger at +x_hand (gel facing −x_hand).
    Right,
}

impl PadSide {
    /// Both pads, left first: the order of the pad axis in the batch tensor.
    pub const BOTH: [PadSide; 2] = [PadSide::Left, PadSide::Right];

    /// `(y_hand, z_hand)` components of the pad's `u` (column) direction: `(+1, 0)` for the left
    /// pad, `(−1, 0)` for the right one.
    pub fn u_in_hand(self) -> [f64; 2] {
        match self {
            PadSide::Left => [1.0, 0.0],
            PadSide::Right => [-1.0, 0.0],
        }
    }

    /// `(y_hand, z_hand)` components of the pad's `v` (row) direction: `(0, −1)` for both pads.
    pub fn v_in_hand(self) -> [f64; 2] {
        [0.0, -1.0]
    }
}

/// Resolution and active-area size of one GelSlim-like sensor (both pads share it).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SensorGeometry {
    /// Image rows (v, along −z_hand) and columns (u, along ±y_hand), in pixels.
    pub resolution_px: [usize; 2],
    /// Physical extent of the imaged gel along rows and columns, in metres.
    pub active_area_m: [f64; 2],
}

impl Default for SensorGeometry {
    /// 96 × 128 px over 24 × 32 mm: 0.25 mm per pixel.
    fn default() -> Self {
        Self {
            resolution_px: [96, 128],
            active_area_m: [0.024, 0.032],
        }
    }
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

impl SensorGeometry {
    /// A validated geometry: every resolution must be at least one pixel and every active-area
    /// size finite and positive.
    ///
    /// ```
    /// use regrasp_tactile::SensorGeometry;
    /// assert!(SensorGeometry::new([96, 128], [0.024, 0.032]).is_ok());
    /// assert!(SensorGeometry::new([0, 128], [0.024, 0.032]).is_err());
    /// assert!(SensorGeometry::new([96, 128], [f64::NAN, 0.032]).is_err());
    /// ```
    pub fn new(resolution_px: [usize; 2], active_area_m: [f64; 2]) -> Result<Self, TactileError> {
        let geometry = Self {
            resolution_px,
            active_area_m,
        };
        geometry.validate()?;
        Ok(geometry)
    }

    /// Checks the invariants [`SensorGeometry::new`] enforces (useful after deserialising).
    pub fn validate(&self) -> Result<(), TactileError> {
        if self.resolution_px.contains(&0) {
            return Err(TactileError::InvalidParameter {
                name: "resolution_px",
                reason: format!(
                    "must be at least 1 px per axis, got {:?}",
                    self.resolution_px
                ),
            });
        }
        if !self.active_area_m.iter().all(|w| w.is_finite() && *w > 0.0) {
            return Err(TactileError::InvalidParameter {
                name: "active_area_m",
                reason: format!("must be finite and positive, got {:?}", self.active_area_m),
            });
        }
        Ok(())
    }

    /// Pixels per metre along rows (`v`) and columns (`u`): `[H / w_v, W / w_u]`.
    pub fn px_per_m(&self) -> [f64; 2] {
        [
            self.resolution_px[0] as f64 / self.active_area_m[0],
            self.resolution_px[1] as f64 / self.active_area_m[1],
        ]
    }

    /// The imprint shift `(Δu, Δv)` in pixels, unrounded, that a hand motion `(dy, dz)` in metres
    /// produces on `pad` (see the module docs for the sign convention).
    pub fn pixel_shift_for_hand_motion_f64(
        &self,
        pad: PadSide,
        motion_in_hand_m: [f64; 2],
    ) -> [f64; 2] {
        let [px_per_m_v, px_per_m_u] = self.px_per_m();
        [
            -dot(motion_in_hand_m, pad.u_in_hand()) * px_per_m_u,
            -dot(motion_in_hand_m, pad.v_in_hand()) * px_per_m_v,
        ]
    }

    /// The imprint shift `(Δu, Δv)` (columns right, rows down) that a hand motion `(dy, dz)` in
    /// metres produces on `pad`, rounded to the nearest pixel (halves away from zero, so that the
    /// two pads always get opposite `Δu`). This is the `(dx, dy)` to give
    /// [`shift_mirror`](crate::shift_mirror). Non-finite or huge motions saturate.
    pub fn pixel_shift_for_hand_motion(
        &self,
        pad: PadSide,
        motion_in_hand_m: [f64; 2],
    ) -> [i64; 2] {
        let [du, dv] = self.pixel_shift_for_hand_motion_f64(pad, motion_in_hand_m);
        // `as` saturates (and maps NaN to 0); callers validate motions before trusting this.
        [du.round() as i64, dv.round() as i64]
    }

    /// The pad-frame point `(x_pad, y_pad)` in metres at (possibly fractional) pixel coordinates
    /// `(u, v)`, where integer coordinates are pixel indices: pixel `(u, v)` has its centre at
    /// `((u + 0.5 − W/2)·w_u/W, (v + 0.5 − H/2)·w_v/H)`.
    ///
    /// ```
    /// let g = regrasp_tactile::SensorGeometry::default();
    /// // The image centre lies between pixels 63 and 64, 47 and 48.
    /// assert_eq!(g.pixel_to_pad_m([63.5, 47.5]), [0.0, 0.0]);
    /// ```
    pub fn pixel_to_pad_m(&self, pixel_uv: [f64; 2]) -> [f64; 2] {
        let [h, w] = self.resolution_px.map(|r| r as f64);
        let [w_v, w_u] = self.active_area_m;
        [
            (pixel_uv[0] + 0.5 - w / 2.0) * w_u / w,
            (pixel_uv[1] + 0.5 - h / 2.0) * w_v / h,
        ]
    }

    /// Inverse of [`SensorGeometry::pixel_to_pad_m`].
    pub fn pad_m_to_pixel(&self, point_in_pad_m: [f64; 2]) -> [f64; 2] {
        let [h, w] = self.resolution_px.map(|r| r as f64);
        let [w_v, w_u] = self.active_area_m;
        [
            point_in_pad_m[0] * w / w_u + w / 2.0 - 0.5,
            point_in_pad_m[1] * h / w_v + h / 2.0 - 0.5,
        ]
    }

    /// The `(y_hand, z_hand)` coordinates, in metres, of a point `(x_pad, y_pad)` on `pad`'s gel
    /// surface. (The surface's `x_hand` depends on the gripper opening, which this crate does not
    /// know; the hand origin lies midway between the pads at their centre height, so the pad
    /// centre is at `y = z = 0`.)
    ///
    /// ```
    /// use regrasp_tactile::{PadSide, SensorGeometry};
    /// let g = SensorGeometry::default();
    /// assert_eq!(g.pad_m_to_hand(PadSide::Left, [0.001, 0.002]), [0.001, -0.002]);
    /// assert_eq!(g.pad_m_to_hand(PadSide::Right, [0.001, 0.002]), [-0.001, -0.002]);
    /// ```
    pub fn pad_m_to_hand(&self, pad: PadSide, point_in_pad_m: [f64; 2]) -> [f64; 2] {
        let u = pad.u_in_hand();
        let v = pad.v_in_hand();
        [
            point_in_pad_m[0] * u[0] + point_in_pad_m[1] * v[0],
            point_in_pad_m[0] * u[1] + point_in_pad_m[1] * v[1],
        ]
    }

    /// The pixel coordinates `(u, v)` on `pad` of a contact point at `(y_hand, z_hand)` metres.
    pub fn hand_to_pixel(&self, pad: PadSide, point_in_hand_m: [f64; 2]) -> [f64; 2] {
        let in_pad = [
            dot(point_in_hand_m, pad.u_in_hand()),
            dot(point_in_hand_m, pad.v_in_hand()),
        ];
        self.pad_m_to_pixel(in_pad)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn new_rejects_bad_values() {
        for res in [[0, 1], [1, 0]] {
            assert!(SensorGeometry::new(res, [0.01, 0.01]).is_err());
        }
        for area in [
            [0.0, 0.01],
            [0.01, -0.01],
            [f64::NAN, 0.01],
            [0.01, f64::INFINITY],
        ] {
            assert!(SensorGeometry::new([4, 4], area).is_err(), "{area:?}");
        }
        assert_eq!(
            SensorGeometry::new([96, 128], [0.024, 0.032]).unwrap(),
            SensorGeometry::default()
        );
    }

    #[test]
    fn sign_conventions_follow_architecture_table() {
        let g = SensorGeometry::default();
        let mm = 0.001;
        // Hand +y: left imprint moves left, right imprint moves right, no vertical motion.
        assert_eq!(
            g.pixel_shift_for_hand_motion(PadSide::Left, [mm, 0.0]),
            [-4, 0]
        );
        assert_eq!(
            g.pixel_shift_for_hand_motion(PadSide::Right, [mm, 0.0]),
            [4, 0]
        );
        // Hand up (+z): both imprints move down (+v).
        for pad in PadSide::BOTH {
            assert_eq!(g.pixel_shift_for_hand_motion(pad, [0.0, mm]), [0, 4]);
            assert_eq!(g.pixel_shift_for_hand_motion(pad, [0.0, -mm]), [0, -4]);
        }
    }

    #[test]
    fn shift_uses_per_axis_scale_and_rounds_to_nearest() {
        // 10 px over 10 mm along rows (1 px/mm), 40 px over 10 mm along columns (4 px/mm).
        let g = SensorGeometry::new([10, 40], [0.010, 0.010]).unwrap();
        assert_eq!(
            g.pixel_shift_for_hand_motion(PadSide::Left, [0.001, 0.002]),
            [-4, 2]
        );
        // 0.3 mm → 1.2 px → 1 px; 0.4 mm along z → 0.4 px → 0.
        assert_eq!(
            g.pixel_shift_for_hand_motion(PadSide::Right, [0.0003, 0.0004]),
            [1, 0]
        );
        // Halves round away from zero on both pads, so the pads stay antisymmetric
        // (8 px per metre: 1/16 m is exactly half a pixel).
        let g = SensorGeometry::new([8, 8], [1.0, 1.0]).unwrap();
        let left = g.pixel_shift_for_hand_motion(PadSide::Left, [0.0625, 0.0]);
        let right = g.pixel_shift_for_hand_motion(PadSide::Right, [0.0625, 0.0]);
        assert_eq!(left, [-1, 0]);
        assert_eq!(right, [1, 0]);
    }

    #[test]
    fn pixel_pad_and_hand_maps_agree() {
        let g = SensorGeometry::default();
        // Pixel (0, 0) centre: half a pixel in from the top-left corner.
        let corner = g.pixel_to_pad_m([0.0, 0.0]);
        assert!((corner[0] - (-0.016 + 0.000125)).abs() < 1e-12);
        assert!((corner[1] - (-0.012 + 0.000125)).abs() < 1e-12);
        for pad in PadSide::BOTH {
            let p = [17.25, 80.5];
            let back = g.hand_to_pixel(pad, g.pad_m_to_hand(pad, g.pixel_to_pad_m(p)));
            assert!((back[0] - p[0]).abs() < 1e-9 && (back[1] - p[1]).abs() < 1e-9);
        }
        // The top rows of the image are at the top of the pad (+z_hand): v runs along −z.
        for pad in PadSide::BOTH {
            assert!(g.pad_m_to_hand(pad, g.pixel_to_pad_m([63.5, 0.0]))[1] > 0.0);
        }
        // Column 0 is at −y_hand on the left pad, +y_hand on the right one.
        assert!(g.pad_m_to_hand(PadSide::Left, g.pixel_to_pad_m([0.0, 47.5]))[0] < 0.0);
        assert!(g.pad_m_to_hand(PadSide::Right, g.pixel_to_pad_m([0.0, 47.5]))[0] > 0.0);
    }

    #[test]
    fn hand_motion_to_a_contact_brings_it_to_the_pad_centre() {
        // Moving the hand by a contact's hand coordinates moves its imprint to the image centre.
        let g = SensorGeometry::default();
        for pad in PadSide::BOTH {
            let pixel = [20.0, 70.0];
            let contact_in_hand = g.pad_m_to_hand(pad, g.pixel_to_pad_m(pixel));
            let [du, dv] = g.pixel_shift_for_hand_motion_f64(pad, contact_in_hand);
            assert!((pixel[0] + du - 63.5).abs() < 1e-9, "{pad:?}");
            assert!((pixel[1] + dv - 47.5).abs() < 1e-9, "{pad:?}");
        }
    }
}
