//! The gap field of a pad: parry ray casts from the gel face to an object's surface, in the pad
//! frame. It feeds both the imprint renderer (what the sensor shows) and the soft pad contact's
//! pressure field (what the contact carries), so that both see the same patch.

use rapier3d::math::{Pose, Vector};
use rapier3d::parry::query::Ray;
use regrasp_tactile::render::GapField;

/// Rays start this far behind the undeformed gel surface so that penetration shows as a negative
/// gap, metres.
const GAP_BACK_OFF_M: f64 = 0.004;
/// Gaps beyond this are reported as misses (the gel cannot image farther), metres.
const GAP_MAX_M: f64 = 0.01;

/// Ray casts a gap field for one pad against a shape given in the pad frame.
///
/// Pixel points `(x, y)` of the tactile grid (ARCHITECTURE.md) map to `(x, −y, 0)` of the pad
/// link frame (rows run along −y of the pad link, see [`crate::gripper`]). Rays start
/// 4 mm behind the gel surface along `+z`, so penetration gives a negative gap; hits beyond
/// 10 mm are misses.
///
/// # Errors
/// [`regrasp_tactile::TactileError`] for a bad geometry or stride.
pub fn gap_field_for(
    shape: &dyn rapier3d::parry::shape::Shape,
    pad_from_shape: &Pose,
    geometry: &regrasp_tactile::SensorGeometry,
    stride_px: usize,
) -> Result<GapField, regrasp_tactile::TactileError> {
    gap_field_in_pad(
        shape,
        pad_from_shape,
        geometry,
        [0.0, 0.0],
        stride_px,
        GAP_MAX_M,
    )
}

/// Ray casts a gap field on a grid (`geometry`) centred at `centre_in_pad_m` (pad link `x`,
/// `y`) instead of the pad origin, every `stride` cells bilinearly upsampled
/// ([`GapField::from_ray_casts`]), with hits beyond `max_gap_m` counted as misses (the soft pad
/// contact's face grid, [`crate::pad_contact::PadFace`]).
///
/// # Errors
/// [`regrasp_tactile::TactileError`] for a bad geometry.
pub fn gap_field_in_pad(
    shape: &dyn rapier3d::parry::shape::Shape,
    pad_from_shape: &Pose,
    geometry: &regrasp_tactile::SensorGeometry,
    centre_in_pad_m: [f64; 2],
    stride: usize,
    max_gap_m: f64,
) -> Result<GapField, regrasp_tactile::TactileError> {
    GapField::from_ray_casts(geometry, stride, |p| {
        let origin = Vector::new(
            (centre_in_pad_m[0] + p[0]) as f32,
            (centre_in_pad_m[1] - p[1]) as f32,
            -(GAP_BACK_OFF_M as f32),
        );
        let ray = Ray::new(origin, Vector::Z);
        shape
            .cast_ray(
                pad_from_shape,
                &ray,
                (GAP_BACK_OFF_M + max_gap_m) as f32,
                true,
            )
            .map(|toi| toi as f64 - GAP_BACK_OFF_M)
    })
}
