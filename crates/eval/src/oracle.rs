//! The oracles' choice: the candidate nearest to the object's true centre of mass.

use regrasp_planner::HandMotion;

/// `oracle_visible` (and the report's `end visible`): a contact that stops more than this short
/// of a lateral image border shows an object end (2 px = 0.5 mm at the default 4 px/mm).
pub const END_MARGIN_PX: usize = 2;

/// The oracle's choice: the candidate that brings the hand nearest to the centre of mass
/// laterally (`offset_m`: the hand's signed offset from it along `y_hand`, so the ideal motion is
/// `dy = -offset_m`), preferring no vertical motion and then the smaller motion; the zero motion
/// when there is no candidate.
pub fn oracle_motion(candidates: &[HandMotion], offset_m: f64) -> HandMotion {
    let cost = |m: &HandMotion| ((m.dy_m + offset_m).abs(), m.dz_m.abs(), m.norm_m());
    candidates
        .iter()
        .copied()
        .min_by(|a, b| {
            cost(a)
                .partial_cmp(&cost(b))
                .unwrap_or(std::cmp::Ordering::Equal)
        })
        .unwrap_or(HandMotion::ZERO)
}
