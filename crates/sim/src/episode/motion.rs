//! The episode's hand motion profile and the ground-truth drop tracker.

use crate::cell::Cell;
use crate::record::HandPose;

/// Ground truth of a drop from the physics' contacts: after t0, the first time the object hits
/// the bin with a contact force over [`GT_IMPACT_N`] (a graze does not count) marks a failure;
/// the drop time is the last time before it that the object touched the gripper.
#[derive(Default)]
pub(super) struct DropTracker {
    last_touch: Option<f64>,
    /// When the object left the gripper before the impact (the drop), seconds.
    pub(super) drop_time: Option<f64>,
}

/// Object–bin contact force that counts as an impact for the ground truth, newtons.
const GT_IMPACT_N: f64 = 0.3;

impl DropTracker {
    /// Updates the tracker after a step; `armed` once the shake has started.
    pub(super) fn track(&mut self, cell: &Cell, armed: bool) {
        if cell.object_touches_gripper() {
            self.last_touch = Some(cell.time_s());
        }
        if armed && self.drop_time.is_none() && cell.object_bin_force_n() > GT_IMPACT_N {
            self.drop_time = Some(self.last_touch.unwrap_or(cell.time_s()));
        }
    }
}

/// The smooth ramp `3s² − 2s³` on `[0, 1]` (clamped): hand moves start and stop at rest.
pub(super) fn smoothstep(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * (3.0 - 2.0 * s)
}

/// The pose a fraction `s` of the way from `a` to `b`.
pub(super) fn lerp_pose(a: &HandPose, b: &HandPose, s: f64) -> HandPose {
    HandPose {
        position_m: std::array::from_fn(|k| {
            a.position_m[k] + (b.position_m[k] - a.position_m[k]) * s
        }),
        yaw_rad: a.yaw_rad + (b.yaw_rad - a.yaw_rad) * s,
    }
}
